//! Every planner on the planner fixture: it reaches the goal, reports the
//! exact value of what it returns, its estimate agrees with that value, it
//! is deterministic for a seed and only ever returns explained actions.

mod common;
use common::*;
use relkin_plan::{
    APrada, Domain, Expectimax, Method, PlanReport, Planner, Prada, Replan, Request, Semantics,
    StopReason, Uct, show_step,
};

fn planners() -> Vec<Box<dyn Planner>> {
    vec![
        Box::new(Prada::default()),
        Box::new(APrada::default()),
        Box::new(Uct::default()),
        Box::new(Replan::default()),
        Box::new(Expectimax::default()),
    ]
}

fn names(demo: &Demo, r: &PlanReport) -> Vec<String> {
    r.plan.iter().map(|s| show_step(&demo.vocab, s)).collect()
}

#[test]
fn each_planner_reaches_the_demo_goal_and_reports_the_exact_value() {
    let demo = Demo::load();
    let domain = demo.domain(Semantics::default());
    for mut p in planners() {
        let r = p.plan(&domain, &Request::new(&demo.start, 4, 7)).unwrap();
        assert_eq!(names(&demo, &r), DEMO_PLAN, "{}", r.planner);
        assert_eq!(
            r.first_action
                .as_ref()
                .map(|a| show_step(&demo.vocab, &relkin_plan::Step::Act(a.clone()))),
            Some("grab(69)".to_string())
        );
        let exact = r.exact.expect("evaluated");
        assert!(matches!(exact.method, Method::Enumeration { .. }));
        // The best 4-step policy: 0.71 · 0.666 · 0.71, discounted 0.95^4.
        let g = exact.goal_probability.unwrap();
        assert!((g - 0.33573).abs() < 1e-4, "{}: {g}", r.planner);
        assert!((exact.value - 0.95f64.powi(4) * g).abs() < 1e-9);
        assert!(r.seconds >= 0.0 && r.states > 0);
        assert!(
            matches!(
                r.stop,
                StopReason::Budget | StopReason::Solved | StopReason::Exhausted
            ),
            "{}: {:?}",
            r.planner,
            r.stop
        );
    }
}

#[test]
fn sampled_estimates_agree_with_the_exact_value_within_sampling_error() {
    let demo = Demo::load();
    let domain = demo.domain(Semantics::default());
    for h in [4, 6] {
        let mut uct = Uct::default();
        let mut replan = Replan::default();
        for p in [&mut uct as &mut dyn Planner, &mut replan] {
            for seed in [1, 2, 3] {
                let r = p
                    .plan(&domain, &Request::new(&demo.start, h, seed))
                    .unwrap();
                let exact = r.exact.unwrap().value;
                let se = r.estimate.std_error.expect("a sample mean");
                assert!(se > 0.0);
                let z = (r.estimate.value - exact) / se;
                assert!(
                    z.abs() < 4.0,
                    "{} h={h} seed {seed}: estimate {} exact {exact} se {se}",
                    r.planner,
                    r.estimate.value
                );
            }
        }
    }
}

#[test]
fn prada_reports_its_biased_approximation_beside_the_exact_value() {
    let demo = Demo::load();
    let domain = demo.domain(Semantics::default());
    let r = Prada::default()
        .plan(&domain, &Request::new(&demo.start, 4, 3))
        .unwrap();
    // The factored frontier treats on(66 69) and on(69 67) as independent.
    assert!((r.estimate.goal_probability.unwrap() - 0.2384).abs() < 1e-3);
    assert!((r.exact.unwrap().goal_probability.unwrap() - 0.3357).abs() < 1e-3);
}

fn key(r: &PlanReport) -> String {
    format!(
        "{:?} {:?} {:?} {:?} {:?} {} {}",
        r.plan, r.first_action, r.estimate, r.exact, r.stop, r.work, r.states
    )
}

#[test]
fn every_planner_is_deterministic_for_a_seed() {
    let demo = Demo::load();
    let domain = demo.domain(Semantics::default());
    for mut p in planners() {
        let a = p.plan(&domain, &Request::new(&demo.start, 4, 11)).unwrap();
        p.reset();
        let b = p.plan(&domain, &Request::new(&demo.start, 4, 11)).unwrap();
        assert_eq!(key(&a), key(&b), "{}", a.planner);
    }
    // Different seeds draw different samples.
    let mut p = Uct {
        episodes: 200,
        ..Uct::default()
    };
    let runs: Vec<String> = (0..4)
        .map(|s| key(&p.plan(&domain, &Request::new(&demo.start, 4, s)).unwrap()))
        .collect();
    assert!(runs.iter().any(|k| *k != runs[0]));
}

#[test]
fn a_goal_that_holds_needs_no_action() {
    let demo = Demo::load();
    let mut vocab = demo.vocab.clone();
    let goal = relkin_engine::io::read_goal(
        "1\non(66 72)\n",
        relkin_engine::io::Syntax::LibPrada,
        &mut vocab,
        None,
    )
    .unwrap();
    let domain = Domain::new(&vocab, &demo.rules, Some(&goal), Semantics::default()).unwrap();
    for mut p in planners() {
        let r = p.plan(&domain, &Request::new(&demo.start, 4, 1)).unwrap();
        assert_eq!(r.first_action, None, "{}", r.planner);
        assert_eq!(r.stop, StopReason::GoalHolds, "{}", r.planner);
        assert_eq!(r.exact.unwrap().goal_probability, Some(1.0));
    }
}

#[test]
fn the_replanner_continues_its_plan_only_while_it_holds() {
    let demo = Demo::load();
    let domain = demo.domain(Semantics::default());
    let mut replan = Replan::default();
    let r = replan
        .plan(&domain, &Request::new(&demo.start, 4, 1))
        .unwrap();
    assert_eq!(r.stop, StopReason::Solved);
    // The predicted outcome of grab(69): the plan goes on without a search.
    let mut space = relkin_plan::Space::new(&domain);
    let s0 = space.add(&demo.start).unwrap();
    let grab = relkin_plan::Step::Act(r.first_action.clone().unwrap());
    let next = space
        .step(s0, &grab)
        .unwrap()
        .iter()
        .find(|b| !b.noise)
        .unwrap()
        .next;
    let facts = space.primitives(next);
    let r2 = replan.plan(&domain, &Request::new(&facts, 3, 1)).unwrap();
    assert_eq!(r2.stop, StopReason::Reused);
    assert_eq!(names(&demo, &r2), DEMO_PLAN[1..]);
    // An unexpected outcome (noise: nothing changed) means a new search.
    let r3 = replan
        .plan(&domain, &Request::new(&demo.start, 4, 1))
        .unwrap();
    assert_eq!(r3.stop, StopReason::Solved);
    // Other rules, under which the remembered next action is not explained:
    // plan again instead of reusing it.
    replan
        .plan(&domain, &Request::new(&demo.start, 4, 1))
        .unwrap();
    let mut rules = demo.rules.clone();
    let puton = demo.vocab.lookup("puton").unwrap();
    rules.rules.retain(|r| r.action.symbol != puton);
    let other = Domain::new(&demo.vocab, &rules, Some(&demo.goal), Semantics::default()).unwrap();
    let r4 = replan.plan(&other, &Request::new(&facts, 3, 1)).unwrap();
    assert_ne!(r4.stop, StopReason::Reused);
    assert_eq!(r4.first_action, None);
    replan.reset();
    let r5 = replan.plan(&domain, &Request::new(&facts, 3, 1)).unwrap();
    assert_eq!(r5.stop, StopReason::Solved);
}
