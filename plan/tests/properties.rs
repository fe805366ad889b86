//! Properties every planner must have: invariance under object renaming,
//! and no returned action without a unique covering rule.

mod common;
use common::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_engine::io::{self, Goal, Syntax};
use relkin_engine::{Atom, Literal, Term};
use relkin_plan::{
    APrada, Domain, Expectimax, Planner, Prada, Replan, Request, Semantics, Space, Step, Uct,
    show_step,
};
use relkin_rules::coverage::explaining_rule;

fn planners(light: bool) -> Vec<Box<dyn Planner>> {
    let (samples, episodes) = if light { (300, 1000) } else { (2000, 10_000) };
    vec![
        Box::new(Prada {
            samples,
            ..Prada::default()
        }),
        Box::new(APrada {
            prada: Prada {
                samples,
                ..Prada::default()
            },
        }),
        Box::new(Uct {
            episodes,
            ..Uct::default()
        }),
        Box::new(Replan::default()),
        Box::new(Expectimax::default()),
    ]
}

/// The fixture with every object renamed (`o` ↦ `200 − o`) and the state's
/// facts listed in reverse, so objects are interned in another order.
fn renamed(demo: &Demo) -> (Demo, impl Fn(&str) -> String) {
    let rename = |text: &str| -> String {
        let mut out = String::new();
        let mut num = String::new();
        let flush = |num: &mut String, out: &mut String, in_args: bool| {
            if !num.is_empty() {
                if in_args {
                    let n: u32 = num.parse().unwrap();
                    out.push_str(&(200 - n).to_string());
                } else {
                    out.push_str(num);
                }
                num.clear();
            }
        };
        let mut depth = 0;
        for c in text.chars() {
            if c.is_ascii_digit() {
                num.push(c);
                continue;
            }
            flush(&mut num, &mut out, depth > 0);
            match c {
                '(' => depth += 1,
                ')' => depth -= 1,
                _ => {}
            }
            out.push(c);
        }
        flush(&mut num, &mut out, depth > 0);
        out
    };
    let state_text = std::fs::read_to_string(fixture("state.dat")).unwrap();
    let mut facts: Vec<&str> = state_text.split_whitespace().collect();
    facts.reverse();
    let state_text = rename(&facts.join(" "));
    let goal_text = rename(&std::fs::read_to_string(fixture("reward.dat")).unwrap());
    let mut vocab = io::load_symbols(&fixture("symbols.dat"), None).unwrap();
    let rules = relkin_rules::io::load_rules(&fixture("rules.dat"), None, &mut vocab).unwrap();
    let start = io::read_state(&state_text, Syntax::LibPrada, &mut vocab, None).unwrap();
    let goal = io::read_goal(&goal_text, Syntax::LibPrada, &mut vocab, None).unwrap();
    assert_ne!(
        vocab.object_name(relkin_engine::ObjectId(0)),
        demo.vocab.object_name(relkin_engine::ObjectId(0))
    );
    (
        Demo {
            vocab,
            rules,
            start,
            goal,
        },
        move |s: &str| rename(s),
    )
}

#[test]
fn plans_and_values_are_invariant_under_object_renaming() {
    let demo = Demo::load();
    let (other, rename) = renamed(&demo);
    let (d1, d2) = (
        demo.domain(Semantics::default()),
        other.domain(Semantics::default()),
    );
    // The demo's optimum is unique at horizon 4 (at 5, plans that differ
    // after the goal tie).
    for (mut p, mut q) in planners(false).into_iter().zip(planners(false)) {
        let h = 4;
        let a = p.plan(&d1, &Request::new(&demo.start, h, 21)).unwrap();
        let b = q.plan(&d2, &Request::new(&other.start, h, 21)).unwrap();
        let pa: Vec<String> = a
            .plan
            .iter()
            .map(|s| rename(&show_step(&demo.vocab, s)))
            .collect();
        let pb: Vec<String> = b.plan.iter().map(|s| show_step(&other.vocab, s)).collect();
        assert_eq!(pa, pb, "{} h={h}", a.planner);
        let (ea, eb) = (a.exact.unwrap(), b.exact.unwrap());
        assert!((ea.value - eb.value).abs() < 1e-12, "{}", a.planner);
        assert!((ea.goal_probability.unwrap() - eb.goal_probability.unwrap()).abs() < 1e-12);
        if matches!(a.planner, "prada" | "aprada" | "expectimax") {
            assert!(
                (a.estimate.value - b.estimate.value).abs() < 1e-12,
                "{}",
                a.planner
            );
        }
    }
}

/// A goal of one or two `on` facts of a state a random walk of 1–3 steps
/// from `node` reaches (false in `node` if possible).
fn random_goal(
    demo: &Demo,
    space: &mut Space<'_, '_>,
    node: relkin_plan::NodeId,
    rng: &mut ChaCha8Rng,
) -> Goal {
    let on = demo.vocab.lookup("on").unwrap();
    let mut s = node;
    for _ in 0..rng.random_range(1..=3) {
        let acts = space.actions(s);
        if acts.is_empty() {
            break;
        }
        let a = acts[rng.random_range(0..acts.len())].clone();
        let b = space.step(s, &Step::Act(a)).unwrap();
        s = b
            .iter()
            .max_by(|x, y| x.prob.total_cmp(&y.prob))
            .unwrap()
            .next;
    }
    let now = space.primitives(node);
    let mut cands: Vec<_> = space
        .primitives(s)
        .iter()
        .filter(|f| f.atom.symbol == on)
        .cloned()
        .collect();
    cands.sort_by_key(|f| now.contains(f));
    let n = rng.random_range(1..=2).min(cands.len());
    let lits = cands[..n]
        .iter()
        .map(|f| Literal::pos(Atom::new(on, f.atom.args.iter().map(|&o| Term::obj(o)))))
        .collect();
    Goal::All(lits)
}

#[test]
fn no_planner_returns_an_action_without_a_unique_covering_rule() {
    let demo = Demo::load();
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let plain = Domain::new(&demo.vocab, &demo.rules, None, Semantics::default()).unwrap();
    let mut space = Space::new(&plain);
    let s0 = space.add(&demo.start).unwrap();
    let mut node = s0;
    let mut returned = 0;
    for case in 0..20 {
        // Dead ends (nothing explained) restart the walk.
        if space.actions(node).is_empty() {
            node = s0;
        }
        // Wander: random explained actions (and sometimes unexplained ones).
        for _ in 0..rng.random_range(1..4) {
            let acts = space.actions(node);
            if acts.is_empty() {
                break;
            }
            let a = acts[rng.random_range(0..acts.len())].clone();
            let b = space.step(node, &Step::Act(a)).unwrap();
            node = Space::sample(&b, &mut rng).next;
        }
        let facts = space.primitives(node);
        let goal = random_goal(&demo, &mut space, node, &mut rng);
        let domain =
            Domain::new(&demo.vocab, &demo.rules, Some(&goal), Semantics::default()).unwrap();
        let state = domain.state(facts.clone()).unwrap();
        for mut p in planners(true) {
            let r = p
                .plan(&domain, &Request::new(&facts, 3, case).without_evaluation())
                .unwrap();
            if let Some(a) = &r.first_action {
                returned += 1;
                assert!(
                    explaining_rule(&demo.rules, state.view(), a).is_some(),
                    "{} returned {} in case {case}",
                    r.planner,
                    show_step(&demo.vocab, &Step::Act(a.clone()))
                );
            }
        }
    }
    // Most calls return an action (the goals are reachable).
    assert!(returned > 30, "{returned}");
}

/// Every argument tuple over `objects` of every action symbol of `vocab`.
fn all_tuples(demo: &Demo, objects: &[relkin_engine::ObjectId]) -> Vec<relkin_engine::GroundAtom> {
    let mut out = Vec::new();
    for (id, s) in demo.vocab.symbols() {
        if s.kind != relkin_engine::SymbolKind::Action {
            continue;
        }
        let n = s.arity as usize;
        let mut idx = vec![0usize; n];
        'tuples: loop {
            out.push(relkin_engine::GroundAtom::new(
                id,
                idx.iter().map(|&i| objects[i]),
            ));
            for k in (0..n).rev() {
                idx[k] += 1;
                if idx[k] < objects.len() {
                    continue 'tuples;
                }
                idx[k] = 0;
            }
            break;
        }
    }
    out
}

/// With an action set, [`Domain::applicable`] lists that set's actions
/// (not every tuple the rules generate) that a rule explains: on random
/// states of the demo and random action sets — some with an object the
/// state does not hold — it equals a brute-force filter of all tuples, and
/// the generated path; without a set it equals the brute-force filter of
/// all tuples.
#[test]
fn the_applicable_actions_of_an_action_set_equal_a_brute_force_filter() {
    let demo = Demo::load();
    let mut vocab = demo.vocab.clone();
    let stranger = vocab.intern_object("999");
    let plain = Domain::new(&vocab, &demo.rules, None, Semantics::default()).unwrap();
    let mut space = Space::new(&plain);
    let mut node = space.add(&demo.start).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let mut nonempty = 0;
    for case in 0..30 {
        let state = plain.state(space.primitives(node)).unwrap();
        let mut objects = state.view().objects().to_vec();
        let tuples = all_tuples(&demo, &objects);
        objects.push(stranger);
        let with_stranger = all_tuples(&demo, &objects);
        let set: Vec<_> = with_stranger
            .iter()
            .filter(|_| rng.random_bool(0.5))
            .cloned()
            .collect();
        let brute = |allowed: &dyn Fn(&relkin_engine::GroundAtom) -> bool| {
            let mut v: Vec<_> = tuples
                .iter()
                .filter(|a| allowed(a) && explaining_rule(&demo.rules, state.view(), a).is_some())
                .cloned()
                .collect();
            v.sort();
            v
        };
        assert_eq!(
            plain.applicable(state.view()),
            brute(&|_| true),
            "case {case}"
        );
        let limited = Domain::new(&vocab, &demo.rules, None, Semantics::default())
            .unwrap()
            .with_actions(set.iter().cloned());
        let got = limited.applicable(state.view());
        assert_eq!(got, brute(&|a| set.contains(a)), "case {case}");
        assert_eq!(
            got,
            limited.applicable_generated(state.view()),
            "case {case}"
        );
        nonempty += usize::from(!got.is_empty());
        // Walk on.
        let acts = space.actions(node);
        if acts.is_empty() {
            node = space.add(&demo.start).unwrap();
        } else {
            let a = acts[rng.random_range(0..acts.len())].clone();
            let b = space.step(node, &Step::Act(a)).unwrap();
            node = Space::sample(&b, &mut rng).next;
        }
    }
    assert!(nonempty > 10, "{nonempty}");
}

/// [`Space::step_uncached`], [`Space::step_with`] (successors looked up by
/// their changes) and [`Space::actions_uncached`] give what the cached
/// calls give, and interning through either leads to the same ids.
#[test]
fn uncached_steps_equal_cached_ones() {
    let demo = Demo::load();
    let domain = Domain::new(&demo.vocab, &demo.rules, None, Semantics::default()).unwrap();
    let mut a = Space::new(&domain);
    let mut b = Space::new(&domain).lazy();
    let (mut na, mut nb) = (a.add(&demo.start).unwrap(), b.add(&demo.start).unwrap());
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    for _ in 0..40 {
        let acts = a.actions(na);
        assert_eq!(acts, b.actions_uncached(nb));
        if acts.is_empty() {
            break;
        }
        let mut memo = relkin_plan::space::Successors::default();
        for act in acts.iter() {
            let s = Step::Act(act.clone());
            let cached = a.step(na, &s).unwrap();
            assert_eq!(cached, b.step_uncached(nb, &s).unwrap());
            assert_eq!(cached, b.step_with(nb, &s, &mut memo).unwrap());
        }
        let act = acts[rng.random_range(0..acts.len())].clone();
        let br = a.step(na, &Step::Act(act)).unwrap();
        let k = Space::sample_index(&br, &mut rng);
        na = br[k].next;
        nb = na;
        assert_eq!(a.len(), b.len());
        assert!(a.primitives(na) == b.primitives(nb));
    }
}

/// The replanner's state budget is counted while a state's successors are
/// generated, not only before it is expanded: a call never holds more than
/// the budget plus the outcomes of one action, and reports the budget as
/// its stop reason (before, one expansion of the demo's start overshot a
/// budget of 3 by all its successors).
#[test]
fn the_state_budget_holds_during_an_expansion() {
    let demo = Demo::load();
    let domain = demo.domain(Semantics::default());
    let widest = demo
        .rules
        .rules
        .iter()
        .map(|r| r.outcomes.len() + 1)
        .max()
        .unwrap();
    let mut space = Space::new(&domain);
    let s0 = space.add(&demo.start).unwrap();
    let first: usize = space
        .actions(s0)
        .iter()
        .map(|a| space.step(s0, &Step::Act(a.clone())).unwrap().len())
        .sum();
    assert!(
        first > 3 + widest,
        "the start's expansion is too small: {first}"
    );
    for budget in [2, 3, 5, 8] {
        let mut p = Replan::new(relkin_plan::ReplanConfig {
            max_states: budget,
            fallback: None,
            ..relkin_plan::ReplanConfig::default()
        });
        let r = p
            .plan(
                &domain,
                &Request::new(&demo.start, 4, 1).without_evaluation(),
            )
            .unwrap();
        assert!(
            r.states <= budget + widest,
            "budget {budget}: {} states",
            r.states
        );
        assert_eq!(r.stop, relkin_plan::StopReason::Budget, "budget {budget}");
    }
}
