//! The nearest-neighbour agent's greedy choice with a filled memory
//! (docs/experiments.md, the NN agent): chain memories of 50–400 unique
//! experiences and a furniture memory of 570 (the paper's size). The
//! workload is [`relkin::lab::workloads::nn`] (shared with `relkin bench nn`).

use criterion::{Criterion, criterion_group, criterion_main};
use relkin::lab::workloads::nn::{Workload, World};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("nn_greedy_choice");
    g.sample_size(10);
    for (world, memory) in [
        (World::Chain, 50),
        (World::Chain, 200),
        (World::Chain, 400),
        (World::Furniture, 570),
    ] {
        let mut w = Workload::build(world, memory, 20, 1).expect("nn workload");
        g.bench_function(format!("{}/{memory}", world.name()), |b| {
            b.iter(|| w.choose_all())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
