//! Hand-made rule sets whose optimal policy is known: expectimax computes
//! its value exactly and every planner chooses it.

use relkin_engine::io::{self, Goal, Syntax};
use relkin_engine::{Fact, Vocabulary};
use relkin_plan::{
    APrada, Domain, Expectimax, NoiseModel, Planner, Prada, Replan, Request, Semantics, Uct,
    show_step,
};
use relkin_rules::RuleSet;

struct World {
    vocab: Vocabulary,
    rules: RuleSet,
    start: Vec<Fact>,
    goal: Goal,
}

fn world(symbols: &str, rules: &str, state: &str, goal: &str) -> World {
    let mut vocab = io::read_symbols(symbols, Syntax::LibPrada, None).unwrap();
    let rules = relkin_rules::io::read_rules(rules, Syntax::LibPrada, &mut vocab, None).unwrap();
    let start = io::read_state(state, Syntax::LibPrada, &mut vocab, None).unwrap();
    let goal = io::read_goal(goal, Syntax::LibPrada, &mut vocab, None).unwrap();
    World {
        vocab,
        rules,
        start,
        goal,
    }
}

const DEFAULT_RULE: &str =
    "ACTION:\n  default()\nCONTEXT:\n  --\nOUTCOMES:\n  1 <no-change>\n  0 <noise>\n\n";

/// A door that must be unlocked (p 0.9) before it can be pulled open (p 0.8).
fn lock() -> World {
    let symbols = "unlock 1 action binary\npull 1 action binary\ndoor 1 primitive binary\nlocked 1 primitive binary\nopen 1 primitive binary\n";
    let rules = format!(
        "{DEFAULT_RULE}ACTION:\n  unlock(X)\nCONTEXT:\n  door(X) locked(X)\nOUTCOMES:\n  0.9 -locked(X)\n  0.1 <noise>\n\n\
         ACTION:\n  pull(X)\nCONTEXT:\n  door(X) -locked(X) -open(X)\nOUTCOMES:\n  0.8 open(X)\n  0.2 <noise>\n"
    );
    world(symbols, &rules, "door(1) locked(1)", "1\nopen(1)\n")
}

/// From 1, a jump reaches the goal 3 with p 0.5 (else the pit 4, where
/// nothing applies); two walks through 2 reach it with 0.975² ≈ 0.95.
fn shortcut() -> World {
    let symbols = "jump 1 action binary\nwalk 1 action binary\nat 1 primitive binary\nstart 1 primitive binary\nmid 1 primitive binary\ntarget 1 primitive binary\npit 1 primitive binary\n";
    let rules = format!(
        "{DEFAULT_RULE}ACTION:\n  jump(X)\nCONTEXT:\n  at(X) start(X) target(Y) pit(Z)\nOUTCOMES:\n  0.5 -at(X) at(Y)\n  0.5 -at(X) at(Z)\n  0 <noise>\n\n\
         ACTION:\n  walk(X)\nCONTEXT:\n  at(X) start(X) mid(Y) pit(Z)\nOUTCOMES:\n  0.975 -at(X) at(Y)\n  0.025 -at(X) at(Z)\n  0 <noise>\n\n\
         ACTION:\n  walk(X)\nCONTEXT:\n  at(X) mid(X) target(Y) pit(Z)\nOUTCOMES:\n  0.975 -at(X) at(Y)\n  0.025 -at(X) at(Z)\n  0 <noise>\n"
    );
    world(
        symbols,
        &rules,
        "at(1) start(1) mid(2) target(3) pit(4)",
        "1\nat(3)\n",
    )
}

/// `a` succeeds with 0.5 and is noise otherwise; `b` succeeds with 0.45 and
/// otherwise explicitly changes nothing.
fn noisy() -> World {
    let symbols =
        "a 1 action binary\nb 1 action binary\nthing 1 primitive binary\ndone 1 primitive binary\n";
    let rules = format!(
        "{DEFAULT_RULE}ACTION:\n  a(X)\nCONTEXT:\n  thing(X) -done(X)\nOUTCOMES:\n  0.5 done(X)\n  0.5 <noise>\n\n\
         ACTION:\n  b(X)\nCONTEXT:\n  thing(X) -done(X)\nOUTCOMES:\n  0.45 done(X)\n  0.55 <no-change>\n  0 <noise>\n"
    );
    world(symbols, &rules, "thing(1)", "1\ndone(1)\n")
}

fn all_planners() -> Vec<Box<dyn Planner>> {
    vec![
        Box::new(Prada::default()),
        Box::new(APrada::default()),
        Box::new(Uct::default()),
        Box::new(Replan::default()),
        Box::new(Expectimax::default()),
    ]
}

fn first(w: &World, p: &mut dyn Planner, d: &Domain<'_>, h: usize) -> String {
    let r = p.plan(d, &Request::new(&w.start, h, 5)).unwrap();
    r.plan
        .first()
        .map_or("wait".into(), |s| show_step(&w.vocab, s))
}

fn optimum(w: &World, d: &Domain<'_>, h: usize) -> (f64, f64) {
    let r = Expectimax::default()
        .plan(d, &Request::new(&w.start, h, 0))
        .unwrap();
    (r.estimate.value, r.estimate.goal_probability.unwrap())
}

#[test]
fn two_step_lock() {
    let w = lock();
    let sem = Semantics {
        discount: 1.0,
        ..Semantics::default()
    };
    let d = Domain::new(&w.vocab, &w.rules, Some(&w.goal), sem).unwrap();
    let (v, g) = optimum(&w, &d, 2);
    assert!(
        (v - 0.72).abs() < 1e-5 && (g - 0.72).abs() < 1e-5,
        "{v} {g}"
    );
    // Three steps: one retry of either action, 0.9·0.8 + 0.1·0.9·0.8 + 0.9·0.2·0.8.
    let (v3, _) = optimum(&w, &d, 3);
    assert!((v3 - (0.72 + 0.072 + 0.144)).abs() < 1e-5, "{v3}");
    for mut p in all_planners() {
        assert_eq!(first(&w, p.as_mut(), &d, 2), "unlock(1)", "{}", p.name());
        // Pulling a locked door is the default rule's: never returned.
        let r = p.plan(&d, &Request::new(&w.start, 3, 9)).unwrap();
        assert_eq!(
            r.first_action
                .map(|a| w.vocab.symbol(a.symbol).name.clone())
                .as_deref(),
            Some("unlock")
        );
    }
}

#[test]
fn risky_shortcut_or_safe_detour() {
    let w = shortcut();
    let d = Domain::new(&w.vocab, &w.rules, Some(&w.goal), Semantics::default()).unwrap();
    // One step: only the jump can reach the goal (0.95 · 0.5).
    let (v1, g1) = optimum(&w, &d, 1);
    assert!(
        (v1 - 0.95 * 0.5).abs() < 1e-5 && (g1 - 0.5).abs() < 1e-5,
        "{v1} {g1}"
    );
    // Two steps: the detour, 0.95² · 0.975².
    let (v2, g2) = optimum(&w, &d, 2);
    assert!(
        (v2 - 0.9025 * 0.950625).abs() < 1e-5 && (g2 - 0.950625).abs() < 1e-5,
        "{v2} {g2}"
    );
    for mut p in all_planners() {
        assert_eq!(first(&w, p.as_mut(), &d, 1), "jump(1)", "{} h=1", p.name());
        assert_eq!(first(&w, p.as_mut(), &d, 2), "walk(1)", "{} h=2", p.name());
    }
}

#[test]
fn a_noise_driven_action_loses_when_kappa_is_below_one() {
    let w = noisy();
    for (kappa, want) in [(1.0, "a(1)"), (0.5, "b(1)")] {
        let sem = Semantics {
            discount: 1.0,
            noise: NoiseModel::NoChange { kappa },
            ..Semantics::default()
        };
        let d = Domain::new(&w.vocab, &w.rules, Some(&w.goal), sem).unwrap();
        let (v, _) = optimum(&w, &d, 2);
        let expect = if kappa == 1.0 {
            0.5 + 0.5 * 0.5
        } else {
            0.45 + 0.55 * 0.5
        };
        assert!((v - expect).abs() < 1e-5, "kappa {kappa}: {v}");
        for mut p in [
            Box::new(Uct::default()) as Box<dyn Planner>,
            Box::new(Expectimax::default()),
        ] {
            assert_eq!(
                first(&w, p.as_mut(), &d, 2),
                want,
                "{} kappa {kappa}",
                p.name()
            );
        }
    }
}

#[test]
fn noise_models_change_the_value_of_retrying() {
    let w = lock();
    let value = |noise| {
        let sem = Semantics {
            discount: 1.0,
            noise,
            ..Semantics::default()
        };
        let d = Domain::new(&w.vocab, &w.rules, Some(&w.goal), sem).unwrap();
        optimum(&w, &d, 3).1
    };
    // Noise = no change: retries help; noise = failure: no retry; noise
    // dropped: both actions always succeed.
    assert!((value(NoiseModel::NoChange { kappa: 1.0 }) - 0.936).abs() < 1e-5);
    assert!((value(NoiseModel::Fail) - 0.72).abs() < 1e-5);
    assert!((value(NoiseModel::Renormalise) - 1.0).abs() < 1e-5);
}

/// A button pays 1 each time it lights up (p 0.5), but works only while a
/// lever is down; pulling the lever costs 0.1. No goal: outcome rewards only.
fn button() -> (Vocabulary, RuleSet, Vec<Fact>) {
    let symbols = "press 1 action binary\npull 1 action binary\nbutton 1 primitive binary\nlever 1 primitive binary\ndown 1 primitive binary\nlit 1 primitive binary\n";
    let rules = format!(
        "{DEFAULT_RULE}ACTION:\n  pull(X)\nCONTEXT:\n  lever(X) -down(X)\nOUTCOMES:\n  1 down(X)\nR -0.1\n  0 <noise>\n\n\
         ACTION:\n  press(X)\nCONTEXT:\n  button(X) down(Y)\nOUTCOMES:\n  0.5 lit(X)\nR 1\n  0.5 <no-change>\n  0 <noise>\n"
    );
    let mut vocab = io::read_symbols(symbols, Syntax::LibPrada, None).unwrap();
    let rules = relkin_rules::io::read_rules(&rules, Syntax::LibPrada, &mut vocab, None).unwrap();
    let start = io::read_state("button(1) lever(2)", Syntax::LibPrada, &mut vocab, None).unwrap();
    (vocab, rules, start)
}

#[test]
fn outcome_rewards_alone_are_maximised_with_a_discount() {
    let (vocab, rules, start) = button();
    let sem = Semantics {
        objective: relkin_plan::Objective::Cumulative,
        ..Semantics::default()
    };
    let d = Domain::new(&vocab, &rules, None, sem).unwrap();
    // Pull now (−0.1), then press at t = 1..H−1, each worth 0.5 in expectation.
    for h in [1usize, 2, 4] {
        let r = Expectimax::default()
            .plan(&d, &Request::new(&start, h, 0))
            .unwrap();
        let want = if h == 1 {
            0.0
        } else {
            -0.1 + (1..h).map(|t| 0.95f64.powi(t as i32) * 0.5).sum::<f64>()
        };
        // (A noise probability of 0 is read as 1e-6.)
        assert!(
            (r.estimate.value - want).abs() < 1e-5,
            "h={h}: {}",
            r.estimate.value
        );
        assert_eq!(r.estimate.goal_probability, None);
    }
    for mut p in [
        Box::new(Prada::default()) as Box<dyn Planner>,
        Box::new(APrada::default()),
        Box::new(Uct::default()),
    ] {
        let r = p.plan(&d, &Request::new(&start, 4, 3)).unwrap();
        assert_eq!(
            r.first_action
                .map(|a| vocab.symbol(a.symbol).name.clone())
                .as_deref(),
            Some("pull"),
            "{}",
            p.name()
        );
        assert!(
            (r.exact.unwrap().value - (-0.1 + 0.5 * (0.95 + 0.9025 + 0.857375))).abs() < 1e-5,
            "{}",
            p.name()
        );
        assert_eq!(r.exact.unwrap().goal_probability, None);
    }
    // With one step left, pulling only costs: wait.
    let r = Uct::default()
        .plan(&d, &Request::new(&start, 1, 3))
        .unwrap();
    assert_eq!(r.first_action, None);
    // Determinised replanning needs a goal.
    let e = Replan::default()
        .plan(&d, &Request::new(&start, 4, 3))
        .unwrap_err();
    assert!(
        matches!(e, relkin_plan::PlanError::Unsupported { .. }),
        "{e}"
    );
    // Without outcome rewards nothing is worth doing.
    let off = Domain::new(
        &vocab,
        &rules,
        None,
        Semantics {
            outcome_rewards: false,
            ..sem
        },
    )
    .unwrap();
    let r = Expectimax::default()
        .plan(&off, &Request::new(&start, 4, 0))
        .unwrap();
    assert_eq!((r.first_action, r.estimate.value), (None, 0.0));
}

#[test]
fn negated_goal_literals_are_goals_too() {
    let w = lock();
    let mut vocab = w.vocab.clone();
    let goal = io::read_goal("1\n-locked(1)\n", Syntax::LibPrada, &mut vocab, None).unwrap();
    let d = Domain::new(
        &vocab,
        &w.rules,
        Some(&goal),
        Semantics {
            discount: 1.0,
            ..Semantics::default()
        },
    )
    .unwrap();
    for mut p in all_planners() {
        let r = p.plan(&d, &Request::new(&w.start, 1, 1)).unwrap();
        assert_eq!(
            r.plan.first().map(|s| show_step(&vocab, s)).as_deref(),
            Some("unlock(1)"),
            "{}",
            p.name()
        );
        assert!((r.exact.unwrap().goal_probability.unwrap() - 0.9).abs() < 1e-9);
    }
}
