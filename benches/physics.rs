//! One action in the rapier worlds: a 10-box chain and a 4-element cupboard.
//! Target: ≥ 150 actions/s per core. The cases are
//! [`relkin::lab::workloads::physics`] (shared with `relkin bench`).

use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin::lab::workloads::physics::{cases, random_cases};
use relkin::sim::Simulator;
use relkin::sim::physics::{PhysicsConfig, PhysicsSim};

fn benches(c: &mut Criterion) {
    for case in cases().expect("physics cases") {
        c.bench_function(case.name, |b| {
            b.iter_batched(
                || {
                    let mut sim = PhysicsSim::new(&case.spec, PhysicsConfig::default());
                    for a in &case.prefix {
                        sim.step(a).unwrap();
                    }
                    sim
                },
                |mut sim| black_box(sim.step(&case.action).unwrap()),
                BatchSize::SmallInput,
            )
        });
    }
    // Mean over uniformly random legal actions (what a random policy costs).
    for (name, spec) in random_cases().expect("physics objects") {
        let mut sim = PhysicsSim::new(&spec, PhysicsConfig::default());
        let legal = sim.legal_actions();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        c.bench_function(name, |bch| {
            bch.iter(|| {
                if sim.done() {
                    sim.reset(&spec);
                }
                let a = legal[rng.random_range(0..legal.len())];
                black_box(sim.step(&a).unwrap())
            })
        });
    }
}

criterion_group! {
    name = physics;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(physics);
