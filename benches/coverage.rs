//! Coverage benchmark: θ-subsumption tests of 4–8-literal contexts with 1–3
//! deictic references against 10,000 states of 10-box chains in the chain
//! vocabulary of docs/experiments.md §3.2 (primitive and derived literals), as the
//! learner's covering test runs them (action variable bound, unique mode with
//! "dref ≠ action object" constraints, stop at the second solution). The
//! workload is [`relkin::lab::workloads::coverage`] (shared with `relkin bench`).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use relkin::lab::workloads::coverage::{RULES, SEED, STATES, Workload};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let w = Workload::build(STATES, RULES, SEED).expect("coverage workload");
    let tests = w.num_tests();
    eprintln!(
        "coverage workload: {} states, {:.0} facts per state on average, {} rules, {} tests, {} unique",
        w.pool().len(),
        w.mean_facts(),
        w.num_rules(),
        tests,
        w.run()
    );
    let mut g = c.benchmark_group("coverage");
    g.throughput(Throughput::Elements(tests as u64));
    g.sample_size(10);
    g.bench_function("10-box chains, 16 rules x 10k states", |b| {
        b.iter(|| black_box(w.run()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
