//! The simulator against hand-computed distributions, and the rules against
//! the simulator on the same cases.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use relkin_engine::GroundAtom;
use relkin_pddl::{
    Applicability, Distribution, Domain, Instance, Predictor, SimError, Simulator, State,
    total_variation,
};

/// A domain of 0-ary predicates `a b c … z` and one 0-ary action `go`
/// with the given effect (and precondition).
fn zero_ary(pre: &str, effect: &str) -> Domain {
    let preds: String = ('a'..='z').map(|c| format!(" ({c})")).collect();
    Domain::from_text(&format!(
        "(define (domain z) (:requirements :probabilistic-effects :conditional-effects)
           (:predicates{preds})
           (:action go :parameters () :precondition {pre} :effect {effect}))"
    ))
    .unwrap()
}

fn instance(d: &mut Domain, init: &str) -> Instance {
    Instance::from_text(
        d,
        &format!(
            "(define (problem p) (:domain {}) (:objects) (:init {init}) (:goal (and)))",
            d.name()
        ),
    )
    .unwrap()
}

fn action(d: &Domain, name: &str, args: &[&str]) -> GroundAtom {
    GroundAtom::new(
        d.vocab.lookup(name).unwrap(),
        args.iter().map(|a| d.vocab.lookup_object(a).unwrap()),
    )
}

/// The outcomes as (probability, sorted names of the true 0-ary atoms).
fn named(d: &Domain, outs: &[(f64, State)]) -> Vec<(f64, String)> {
    let mut v: Vec<(f64, String)> = outs
        .iter()
        .map(|(p, s)| {
            let mut names: Vec<String> = s
                .atoms()
                .iter()
                .map(|a| {
                    let args: Vec<&str> = a.args.iter().map(|&o| d.vocab.object_name(o)).collect();
                    if args.is_empty() {
                        d.vocab.symbol(a.symbol).name.clone()
                    } else {
                        format!("{}({})", d.vocab.symbol(a.symbol).name, args.join(" "))
                    }
                })
                .collect();
            names.sort();
            (*p, names.join(" "))
        })
        .collect();
    v.sort_by(|a, b| a.1.cmp(&b.1));
    v
}

fn assert_dist(got: &[(f64, String)], want: &[(f64, &str)]) {
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    let mut want = want.to_vec();
    want.sort_by(|a, b| a.1.cmp(b.1));
    for ((p, s), (q, t)) in got.iter().zip(&want) {
        assert_eq!(s, t, "{got:?} vs {want:?}");
        assert!((p - q).abs() < 1e-12, "{s}: {p} vs {q}");
    }
}

/// The rules predict exactly the simulator's distribution.
fn rules_agree(d: &Domain, inst: &Instance, state: &State, a: &GroundAtom) {
    let sim = Simulator::new(d, inst);
    let truth = Distribution::new(sim.outcomes(state, a).unwrap(), 0.0);
    let pred = Predictor::of(d).unwrap();
    let p = pred.predict(d.rules().unwrap(), state, a);
    assert!(total_variation(&truth, &p) < 1e-12, "{truth:?}\n{p:?}");
}

#[test]
fn a_branch_that_changes_several_atoms_is_one_outcome() {
    // pddlgym's issue #73 lists {p} 0.5, {q} 0.5, {r} 0.5 here.
    let mut d = zero_ary("(and)", "(probabilistic 0.5 (and (p) (q)) 0.5 (r))");
    let inst = instance(&mut d, "");
    let go = action(&d, "go", &[]);
    let outs = Simulator::new(&d, &inst).outcomes(&inst.init, &go).unwrap();
    assert_dist(&named(&d, &outs), &[(0.5, "p q"), (0.5, "r")]);
    rules_agree(&d, &inst, &inst.init, &go);
    let r = &d.rules().unwrap().rules;
    assert_eq!(r.len(), 1);
    assert_eq!(r[0].outcomes.len(), 2);
    assert_eq!(
        r[0].outcomes
            .iter()
            .map(|o| o.literals.len())
            .sum::<usize>(),
        3
    );
    assert_eq!(r[0].noise, 0.0);
}

#[test]
fn nested_probabilistic_effects_multiply_and_leave_the_rest_unchanged() {
    let mut d = zero_ary(
        "(and)",
        "(probabilistic 0.5 (probabilistic 0.4 (a) 0.6 (b)) 0.3 (c))",
    );
    let inst = instance(&mut d, "(z)");
    let go = action(&d, "go", &[]);
    let outs = Simulator::new(&d, &inst).outcomes(&inst.init, &go).unwrap();
    assert_dist(
        &named(&d, &outs),
        &[(0.2, "a z"), (0.3, "b z"), (0.3, "c z"), (0.2, "z")],
    );
    rules_agree(&d, &inst, &inst.init, &go);
}

#[test]
fn independent_probabilistic_effects_combine() {
    let mut d = zero_ary(
        "(and)",
        "(and (probabilistic 0.5 (a)) (probabilistic 1/4 (b) 3/4 (not (z))))",
    );
    let inst = instance(&mut d, "(z)");
    let go = action(&d, "go", &[]);
    let outs = Simulator::new(&d, &inst).outcomes(&inst.init, &go).unwrap();
    assert_dist(
        &named(&d, &outs),
        &[(0.375, ""), (0.375, "a"), (0.125, "a b z"), (0.125, "b z")],
    );
    rules_agree(&d, &inst, &inst.init, &go);
}

#[test]
fn when_inside_probabilistic_is_read_in_the_state_before() {
    let mut d = zero_ary(
        "(and)",
        "(probabilistic 0.8 (and (x) (when (p) (and (y) (not (p))))))",
    );
    let go = action(&d, "go", &[]);
    for (init, want) in [
        ("(p)", vec![(0.2, "p"), (0.8, "x y")]),
        ("", vec![(0.2, ""), (0.8, "x")]),
    ] {
        let inst = instance(&mut d, init);
        let outs = Simulator::new(&d, &inst).outcomes(&inst.init, &go).unwrap();
        assert_dist(&named(&d, &outs), &want);
        rules_agree(&d, &inst, &inst.init, &go);
    }
    // One rule per value of the condition.
    assert_eq!(d.rules().unwrap().rules.len(), 2);
}

#[test]
fn fractions_and_one_parse_and_an_added_and_deleted_atom_stays_true() {
    let mut d = zero_ary(
        "(and)",
        "(and (not (p)) (p) (probabilistic 1/3 (a) 1/3 (b) 1/3 (c)))",
    );
    let inst = instance(&mut d, "(p)");
    let go = action(&d, "go", &[]);
    let outs = Simulator::new(&d, &inst).outcomes(&inst.init, &go).unwrap();
    assert_dist(
        &named(&d, &outs),
        &[(1.0 / 3.0, "a p"), (1.0 / 3.0, "b p"), (1.0 / 3.0, "c p")],
    );
    rules_agree(&d, &inst, &inst.init, &go);
}

#[test]
fn an_inapplicable_action_changes_nothing() {
    let mut d = zero_ary("(p)", "(q)");
    let inst = instance(&mut d, "");
    let go = action(&d, "go", &[]);
    let sim = Simulator::new(&d, &inst);
    assert_eq!(
        sim.applicability(&inst.init, &go).unwrap(),
        Applicability::Inapplicable
    );
    assert_dist(
        &named(&d, &sim.outcomes(&inst.init, &go).unwrap()),
        &[(1.0, "")],
    );
    assert!(sim.applicable(&inst.init).is_empty());
    rules_agree(&d, &inst, &inst.init, &go);
}

/// A blocks world with a robot bound from the state (pddlgym's style) and
/// explosions, written for these tests.
const BLOCKS: &str = "
(define (domain boom)
  (:requirements :strips :typing :probabilistic-effects)
  (:types block robot)
  (:predicates (on ?x - block ?y - block) (ontable ?x - block) (clear ?x - block)
               (handempty ?r - robot) (holding ?x - block) (destroyed ?x - block)
               (table-destroyed)
               (pickup ?x - block) (putdown ?x - block) (stack ?x - block ?y - block))
  ; (:actions pickup putdown stack)
  (:action pick-up
    :parameters (?x - block ?r - robot)
    :precondition (and (pickup ?x) (clear ?x) (ontable ?x) (handempty ?r) (not (destroyed ?x)))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty ?r)) (holding ?x)))
  (:action put-down
    :parameters (?x - block ?r - robot)
    :precondition (and (putdown ?x) (holding ?x) (not (table-destroyed)))
    :effect (and (not (holding ?x)) (clear ?x) (handempty ?r) (ontable ?x)
                 (probabilistic 0.1 (table-destroyed))))
  (:action stack
    :parameters (?x - block ?y - block ?r - robot)
    :precondition (and (stack ?x ?y) (holding ?x) (clear ?y) (not (destroyed ?y)))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (handempty ?r) (on ?x ?y)
                 (probabilistic 0.1 (destroyed ?y)))))";

fn blocks(init: &str, robots: &str) -> (Domain, Instance) {
    let mut d = Domain::from_text(BLOCKS).unwrap();
    let inst = Instance::from_text(
        &mut d,
        &format!(
            "(define (problem p) (:domain boom) (:objects a b c - block {robots})
               (:init {init}) (:goal (and (on a b) (not (destroyed b)))))"
        ),
    )
    .unwrap();
    (d, inst)
}

#[test]
fn exploding_blocks_outcomes_are_the_hand_computed_ones() {
    let (d, inst) = blocks(
        "(holding a) (clear b) (clear c) (ontable b) (ontable c)",
        "r - robot",
    );
    let sim = Simulator::new(&d, &inst);
    let stack = action(&d, "stack", &["a", "b"]);
    let outs = named(&d, &sim.outcomes(&inst.init, &stack).unwrap());
    let base = "block(a) block(b) block(c) clear(a) clear(c) handempty(r) on(a b) ontable(b) ontable(c) robot(r)";
    let boom = "block(a) block(b) block(c) clear(a) clear(c) destroyed(b) handempty(r) on(a b) ontable(b) ontable(c) robot(r)";
    assert_dist(&outs, &[(0.1, boom), (0.9, base)]);
    for a in sim.applicable(&inst.init) {
        rules_agree(&d, &inst, &inst.init, &a);
    }
    // Stacking a block on itself: clear(a) is deleted and added: it stays.
    let (d, inst) = blocks("(holding a) (clear a)", "r - robot");
    let sim = Simulator::new(&d, &inst);
    let aa = action(&d, "stack", &["a", "a"]);
    let outs = named(&d, &sim.outcomes(&inst.init, &aa).unwrap());
    let base = "block(a) block(b) block(c) clear(a) handempty(r) on(a a) robot(r)";
    assert_dist(
        &outs,
        &[
            (0.9, base),
            (0.1, &base.replace("clear(a)", "clear(a) destroyed(a)")),
        ],
    );
    rules_agree(&d, &inst, &inst.init, &aa);
}

#[test]
fn two_bindings_of_a_free_parameter_are_ambiguous() {
    let (d, inst) = blocks("(holding a)", "r s - robot");
    let sim = Simulator::new(&d, &inst);
    let put = action(&d, "putdown", &["a"]);
    assert_eq!(
        sim.applicability(&inst.init, &put).unwrap(),
        Applicability::Ambiguous { count: 2 }
    );
    assert!(matches!(
        sim.outcomes(&inst.init, &put),
        Err(SimError::Ambiguous { .. })
    ));
    assert!(sim.applicable(&inst.init).is_empty());
    // With one robot it applies, binding the robot from the state.
    let (d, inst) = blocks("(holding a)", "r - robot");
    let sim = Simulator::new(&d, &inst);
    let put = action(&d, "putdown", &["a"]);
    assert!(matches!(
        sim.applicability(&inst.init, &put).unwrap(),
        Applicability::Applicable { .. }
    ));
    assert_eq!(sim.applicable(&inst.init), vec![put]);
}

#[test]
fn sampling_follows_the_enumerated_distribution_and_the_seed() {
    let (d, inst) = blocks("(holding a) (clear b) (ontable b)", "r - robot");
    let sim = Simulator::new(&d, &inst);
    let stack = action(&d, "stack", &["a", "b"]);
    let outs = sim.outcomes(&inst.init, &stack).unwrap();
    let n = 20_000;
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let draws: Vec<State> = (0..n)
        .map(|_| sim.sample(&inst.init, &stack, &mut rng).unwrap())
        .collect();
    for (p, s) in &outs {
        let k = draws.iter().filter(|x| *x == s).count() as f64;
        let sd = (p * (1.0 - p) / n as f64).sqrt();
        assert!((k / n as f64 - p).abs() < 5.0 * sd, "{k} of {n} for p {p}");
    }
    assert!(draws.iter().all(|s| outs.iter().any(|(_, t)| t == s)));
    let mut rng2 = ChaCha8Rng::seed_from_u64(3);
    let again: Vec<State> = (0..100)
        .map(|_| sim.sample(&inst.init, &stack, &mut rng2).unwrap())
        .collect();
    assert_eq!(again, draws[..100]);
}

#[test]
fn the_goal_is_a_conjunction_of_ground_literals() {
    let (d, inst) = blocks("(on a b)", "r - robot");
    let lits = inst.goal.literals.as_ref().unwrap();
    assert_eq!(lits.len(), 2);
    assert!(lits[0].is_positive_pred() && lits[1].is_negated_pred());
    let sim = Simulator::new(&d, &inst);
    assert!(sim.goal_reached(&inst.init));
    assert!(inst.goal.to_engine().is_some());
}

#[test]
fn a_distribution_samples_its_successors_and_its_noise() {
    let (d, inst) = blocks("(holding a) (clear b) (ontable b)", "r - robot");
    let sim = Simulator::new(&d, &inst);
    let stack = action(&d, "stack", &["a", "b"]);
    let mut dist = Distribution::new(sim.outcomes(&inst.init, &stack).unwrap(), 0.0);
    // Move 0.5 of the 0.9 outcome to noise.
    dist.outcomes.iter_mut().for_each(|(p, _)| {
        if *p > 0.5 {
            *p -= 0.5
        }
    });
    dist.noise = 0.5;
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let n = 10_000;
    let noise = (0..n).filter(|_| dist.sample(&mut rng).is_none()).count() as f64;
    assert!((noise / n as f64 - 0.5).abs() < 0.03, "{noise}");
}

#[test]
fn the_layout_lists_a_domains_problems_sorted() {
    let dir = std::env::temp_dir().join(format!("relkin-layout-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("d_test")).unwrap();
    std::fs::create_dir_all(dir.join("d")).unwrap();
    for f in [
        "d.pddl",
        "d/problem2.pddl",
        "d/problem10.pddl",
        "d_test/p.pddl",
        "d/notes.txt",
    ] {
        std::fs::write(dir.join(f), "").unwrap();
    }
    let ds = relkin_pddl::layout::domains_in(&dir).unwrap();
    assert_eq!(ds.len(), 1);
    assert_eq!(ds[0].name, "d");
    let names: Vec<_> = ds[0]
        .train
        .iter()
        .map(|p| p.file_name().unwrap().to_str().unwrap())
        .collect();
    assert_eq!(names, ["problem10.pddl", "problem2.pddl"]);
    assert_eq!(ds[0].test.len(), 1);
}
