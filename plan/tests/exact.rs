//! Exact values on the planner fixture: the optimum by expectimax and the
//! demo plan by enumeration.

mod common;
use common::*;
use relkin_plan::{EvalConfig, Expectimax, Method, Planner, Request, Sequence, Space, evaluate};

#[test]
fn best_policy_reaches_the_demo_goal_with_the_documented_probabilities() {
    let demo = Demo::load();
    let domain = demo.domain(probability_semantics());
    for (h, want) in [(3, 0.0), (4, 0.336), (8, 0.969)] {
        let r = Expectimax::default()
            .plan(&domain, &Request::new(&demo.start, h, 1))
            .unwrap();
        let g = r.estimate.goal_probability.unwrap();
        assert!((g - want).abs() < 5e-4, "horizon {h}: {g}");
        let exact = r.exact.unwrap();
        assert!((exact.goal_probability.unwrap() - g).abs() < 1e-12);
        assert!(matches!(exact.method, Method::Enumeration { .. }));
        eprintln!("h={h}: {g:.6} ({} nodes, {:.3}s)", r.work, r.seconds);
    }
}

#[test]
fn demo_plan_exact_probability() {
    let demo = Demo::load();
    let domain = demo.domain(probability_semantics());
    let mut space = Space::new(&domain);
    let s0 = space.add(&demo.start).unwrap();
    let e = evaluate(
        &mut space,
        s0,
        4,
        &Sequence(demo.steps(&DEMO_PLAN)),
        &EvalConfig::default(),
    )
    .unwrap();
    let want = 0.71 * 0.666 * 0.71 * 0.999999;
    assert!((e.goal_probability.unwrap() - want).abs() < 1e-9, "{e:?}");
    assert!((e.value - want).abs() < 1e-9);
}
