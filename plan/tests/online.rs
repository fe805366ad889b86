//! Online execution: plan, act, observe, replan, in a simulator whose rules
//! may differ from the planner's.

mod common;
use common::*;
use relkin_plan::online::{OnlineConfig, mix_seed, simulate};
use relkin_plan::{Domain, Replan, Semantics};

/// Within sampling error: at most four standard errors of a proportion.
fn close(rate: f64, p: f64, runs: usize) -> bool {
    (rate - p).abs() <= 4.0 * (p * (1.0 - p) / runs as f64).sqrt() + 1e-9
}

#[test]
fn the_replanner_reaches_the_best_policy_success_rate_online() {
    let demo = Demo::load();
    let d = demo.domain(Semantics::default());
    for (max_steps, best) in [(4, 0.3357), (8, 0.9688)] {
        let cfg = OnlineConfig {
            runs: 200,
            max_steps,
            horizon: 4,
            seed: 9,
        };
        let o = simulate(&mut Replan::default(), &d, &d, &demo.start, &cfg).unwrap();
        let rate = o.success_rate().unwrap();
        assert!(
            close(rate, best, 200),
            "{max_steps} steps: {rate} vs {best}"
        );
        assert!(o.steps.mean() <= max_steps as f64 && o.steps.mean() >= 4.0);
        assert_eq!(
            o.call_seconds.count(),
            (o.steps.mean() * 200.0).round() as usize
        );
    }
}

#[test]
fn a_world_with_other_rules_decides_the_outcomes() {
    let demo = Demo::load();
    let model = demo.domain(Semantics::default());
    // In the world every puton succeeds: only grab(66) (0.666) is uncertain.
    let mut vocab = demo.vocab.clone();
    let text = std::fs::read_to_string(fixture("rules.dat")).unwrap();
    let sure = text.replace(
        "  0.71 on(Y X) upright(Y) -inhand(Y) \n  0.29 <noise>",
        "  1 on(Y X) upright(Y) -inhand(Y) \n  0 <noise>",
    );
    assert_ne!(sure, text);
    let rules =
        relkin_rules::io::read_rules(&sure, relkin_engine::io::Syntax::LibPrada, &mut vocab, None)
            .unwrap();
    let world = Domain::new(&vocab, &rules, Some(&demo.goal), Semantics::default()).unwrap();
    let cfg = OnlineConfig {
        runs: 300,
        max_steps: 4,
        horizon: 4,
        seed: 2,
    };
    // (The sampling planners' online rates are measured by `relkin bench
    // plan`; a debug build is too slow for them here.)
    let o = simulate(&mut Replan::default(), &model, &world, &demo.start, &cfg).unwrap();
    let rate = o.success_rate().unwrap();
    assert!(close(rate, 0.666, 300), "{rate}");
    // In the model's own world the same runs succeed less often (0.336).
    let o = simulate(&mut Replan::default(), &model, &model, &demo.start, &cfg).unwrap();
    assert!(close(o.success_rate().unwrap(), 0.3357, 300));
}

#[test]
fn seeds_are_mixed() {
    let seeds: std::collections::BTreeSet<u64> = (0..50)
        .flat_map(|r| (0..20).map(move |s| mix_seed(1, r, s)))
        .collect();
    assert_eq!(seeds.len(), 1000);
    assert_eq!(mix_seed(1, 2, 3), mix_seed(1, 2, 3));
}
