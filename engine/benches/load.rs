//! Loading benchmarks: `io::read_experiences` on SAS_SAS text of 10⁴
//! generated chain-world experiences (4 boxes; the symbols `relkin gen
//! --world chain` writes, with their 23 derived predicates):
//!
//! * `load/chain-10k-repeating`: the same four objects in every episode, so
//!   few distinct states (as in `relkin gen` output);
//! * `load/chain-10k-fresh-objects`: fresh objects in every episode, so five
//!   times as many distinct states (derived and indexed once each).
//!
//! Run with `cargo bench -p relkin-engine --bench load`; for a whole file
//! use `cargo run --release -p relkin-engine --example load -- SYMBOLS DATA`.

#[path = "common/transitions.rs"]
mod transitions;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use relkin_engine::io::{self, Syntax};
use std::hint::black_box;
use transitions::{SYMBOLS, transitions};

const EXPERIENCES: usize = 10_000;

fn bench(c: &mut Criterion) {
    let vocab = io::read_symbols(SYMBOLS, Syntax::LibPrada, None).expect("symbols");
    let mut g = c.benchmark_group("load");
    g.sample_size(10);
    for (name, fresh) in [
        ("chain-10k-repeating", false),
        ("chain-10k-fresh-objects", true),
    ] {
        let text = transitions(EXPERIENCES, fresh, 5);
        let mut v = vocab.clone();
        let d =
            io::read_experiences(&text, Syntax::LibPrada, &mut v, None, None).expect("transitions");
        eprintln!(
            "{name}: {:.1} MB, {} experiences, {} states stored",
            text.len() as f64 / 1e6,
            d.experiences.len(),
            d.experiences.pool().len()
        );
        g.throughput(Throughput::Bytes(text.len() as u64));
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut v = vocab.clone();
                black_box(
                    io::read_experiences(&text, Syntax::LibPrada, &mut v, None, None)
                        .expect("transitions"),
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
