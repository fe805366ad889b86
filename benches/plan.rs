//! Planning benchmarks ([`relkin::lab::workloads::plan`], shared with `relkin bench
//! plan`): one planning call (horizon 4, no exact evaluation) of PRADA,
//! A-PRADA, UCT and the replanner on the reference's planner demo and on
//! blocks worlds with 10, 20 and 50 objects, each call limited to 5 s.
//!
//! `PLAN_SIZES=10,20` restricts the blocks sizes (`PLAN_SIZES=` skips them).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use relkin::lab::workloads::plan::{Problem, SIZES, blocks, fixture, planners};
use relkin::plan::{Request, Semantics};
use std::time::Duration;

fn sizes() -> Vec<usize> {
    std::env::var("PLAN_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| SIZES.to_vec())
}

fn bench_problem(c: &mut Criterion, name: &str, problem: &Problem) {
    let d = problem.domain(Semantics::default()).expect("domain");
    let mut group = c.benchmark_group(format!("plan_{name}"));
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    for mut p in planners(Some(Duration::from_secs(5))) {
        let id = BenchmarkId::from_parameter(p.name());
        group.bench_function(id, |b| {
            let mut seed = 0;
            b.iter(|| {
                seed += 1;
                p.reset();
                let r = p
                    .plan(
                        &d,
                        &Request::new(&problem.start, 4, seed).without_evaluation(),
                    )
                    .expect("plan");
                std::hint::black_box(r.first_action)
            })
        });
    }
    group.finish();
}

fn bench(c: &mut Criterion) {
    bench_problem(c, "fixture", &fixture().expect("fixture"));
    for n in sizes() {
        bench_problem(c, &format!("blocks{n}"), &blocks(n, 0).expect("blocks"));
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
