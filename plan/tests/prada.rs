//! PRADA and A-PRADA on the planner fixture.

mod common;
use common::*;
use relkin_plan::prada::frontier_value;
use relkin_plan::{APrada, Planner, Prada, Request, Semantics, show_step};

#[test]
fn demo_plan_frontier_value_matches_the_reference() {
    let demo = Demo::load();
    let domain = demo.domain(Semantics::default());
    let v = frontier_value(&domain, &demo.start, &demo.steps(&DEMO_PLAN), 4).unwrap();
    eprintln!("{v:?}");
    assert!((v.value - 0.194153).abs() < 5e-5, "{v:?}");
    assert!((v.goal - 0.2384).abs() < 1e-3);
}

#[test]
fn prada_and_aprada_find_the_demo_plan() {
    let demo = Demo::load();
    let domain = demo.domain(Semantics::default());
    for p in [
        &mut Prada::default() as &mut dyn Planner,
        &mut APrada::default(),
    ] {
        let r = p
            .plan(&domain, &Request::new(&demo.start, 4, 1234))
            .unwrap();
        let plan: Vec<String> = r.plan.iter().map(|s| show_step(&demo.vocab, s)).collect();
        eprintln!(
            "{}: {plan:?} {:?} exact {:?} {:.4}s",
            r.planner, r.estimate, r.exact, r.seconds
        );
        assert_eq!(plan, DEMO_PLAN);
    }
}
