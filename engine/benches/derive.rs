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

use common::{BOXES, STATES, state, vocabulary};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use relkin_engine::{Deriver, ExperienceSet, Fact, GroundAtom, StatePool};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut voc = vocabulary();
    let states: Vec<Vec<Fact>> = (0..STATES).map(|t| state(&mut voc, t)).collect();
    let d = Deriver::new(&voc).expect("chain definitions");
    let full: Vec<Vec<Fact>> = states
        .iter()
        .map(|s| d.derive(&voc, s.clone()).expect("derivation"))
        .collect();
    let facts = full.iter().map(Vec::len).sum::<usize>() / full.len();
    eprintln!(
        "chain world, {BOXES} boxes: {facts} facts per derived state, {} levels",
        d.num_levels()
    );
    let mut g = c.benchmark_group("derive");
    g.throughput(Throughput::Elements(u64::from(STATES)));
    g.bench_function("chain-10", |b| {
        b.iter(|| {
            for s in &states {
                black_box(d.derive(&voc, s.clone()).expect("derivation"));
            }
        })
    });
    g.bench_function("push-chain-10", |b| {
        b.iter(|| {
            let mut pool = StatePool::new();
            for s in &full {
                black_box(pool.push_sorted(s).expect("state"));
            }
            pool
        })
    });
    let act = voc.lookup("push_left").expect("action");
    g.bench_function("experience-chain-10", |b| {
        b.iter(|| {
            let mut set = ExperienceSet::new();
            for (t, s) in states.iter().enumerate() {
                let next = states[(t + 1) % states.len()].clone();
                let a = GroundAtom::new(act, [s[0].atom.args[0]]);
                set.push(&voc, &d, s.clone(), a, next, [0.0], 1.0)
                    .expect("experience");
            }
            set
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
