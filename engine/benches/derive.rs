//! Derivation benchmarks on the chain world with 10 boxes (the vocabulary of
//! the reference's `tasksensitive_example/symbols.dat`: a transitive closure,
//! two counts, two conjunctions over counts, plus 21 pair conjunctions;
//! ≈ 300 facts per derived state), over 64 states:
//!
//! * `derive/chain-10`: [`Deriver::derive`] of one state's primitive facts;
//! * `derive/push-chain-10`: [`StatePool::push_sorted`] of one derived state
//!   (the indexes the matcher reads);
//! * `derive/experience-chain-10`: [`ExperienceSet::push`] of one experience
//!   (two derivations, two indexed states, the change set).
//!
//! Run with `cargo bench -p relkin-engine --bench derive`.

mod common;

use common::{BOXES, STATES, push_experiences, world};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use relkin_engine::{ExperienceSet, StatePool};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let w = world();
    let facts = w.derived.iter().map(Vec::len).sum::<usize>() / w.derived.len();
    eprintln!(
        "chain world, {BOXES} boxes: {facts} facts per derived state, {} levels",
        w.deriver.num_levels()
    );
    let mut g = c.benchmark_group("derive");
    g.throughput(Throughput::Elements(u64::from(STATES)));
    g.bench_function("chain-10", |b| {
        b.iter(|| {
            for s in &w.states {
                black_box(w.deriver.derive(&w.voc, s.clone()).expect("derivation"));
            }
        })
    });
    g.bench_function("push-chain-10", |b| {
        b.iter(|| {
            let mut pool = StatePool::new();
            for s in &w.derived {
                black_box(pool.push_sorted(s).expect("state"));
            }
            pool
        })
    });
    g.bench_function("experience-chain-10", |b| {
        b.iter(|| {
            let mut set = ExperienceSet::new();
            push_experiences(&w, &mut set);
            set
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
