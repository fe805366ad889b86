//! The exact rules of a domain against the simulator's direct
//! interpretation of the effect tree, on random states (differential), and
//! what the translation refuses.

use proptest::prelude::*;
use relkin_engine::GroundAtom;
use relkin_pddl::{
    Applicability, Distribution, Domain, Instance, Predictor, Simulator, State, total_variation,
};

/// Every construct the translation handles: types with inheritance, a
/// constant, equality, `or`, `imply`, `exists`, `forall`, a recursive
/// derived predicate, a free parameter, `when` (also on a derived
/// predicate), nested and independent `probabilistic`, an atom added and
/// deleted by one outcome, aliasing of action arguments and deictic
/// references.
const MIX: &str = "
(define (domain mix)
  (:requirements :typing :equality :negative-preconditions :disjunctive-preconditions
                 :quantified-preconditions :conditional-effects :probabilistic-effects
                 :derived-predicates)
  (:types thing - object box ball - thing)
  (:constants home - thing)
  (:predicates (at ?x - thing ?y - thing) (red ?x - thing) (open ?x - box) (held ?x - thing)
               (free) (above ?x - thing ?y - thing)
               (move ?x - thing ?y - thing) (toggle ?x - box) (paint ?x - thing)
               (swap ?x - thing ?y - thing))
  ; (:actions move toggle paint swap)
  (:derived (above ?x ?y) (or (at ?x ?y) (exists (?z - thing) (and (at ?x ?z) (above ?z ?y)))))
  (:action move
    :parameters (?x - thing ?y - thing ?from - thing)
    :precondition (and (move ?x ?y) (at ?x ?from) (not (= ?x ?y))
                       (or (red ?x) (open ?y) (= ?y home)))
    :effect (and (not (at ?x ?from)) (at ?x ?y)
                 (when (red ?y) (probabilistic 0.5 (and (red ?x) (not (free))) 0.25 (held ?x)))
                 (when (above ?y home) (probabilistic 0.5 (probabilistic 0.5 (not (red ?y)))))))
  (:action toggle
    :parameters (?x - box)
    :precondition (and (toggle ?x) (forall (?b - ball) (imply (at ?b ?x) (red ?b))))
    :effect (and (when (open ?x) (not (open ?x))) (when (not (open ?x)) (open ?x))
                 (probabilistic 0.3 (free))))
  (:action paint
    :parameters (?x - thing)
    :precondition (and (paint ?x) (exists (?y - thing) (above ?x ?y)) (not (held ?x)))
    :effect (and (red ?x) (when (at ?x home) (and (held ?x) (probabilistic 0.5 (not (red ?x)))))))
  (:action swap
    :parameters (?x - thing ?y - thing)
    :precondition (and (swap ?x ?y) (red ?x))
    :effect (and (not (red ?x)) (red ?y) (probabilistic 0.5 (and (not (held ?y)) (held ?x))))))";

const MIX_PROBLEM: &str = "
(define (problem p) (:domain mix) (:objects b1 b2 - box c1 c2 - ball) (:init) (:goal (red c1)))";

fn mix() -> (Domain, Instance) {
    let mut d = Domain::from_text(MIX).unwrap();
    let inst = Instance::from_text(&mut d, MIX_PROBLEM).unwrap();
    (d, inst)
}

/// Every primitive atom that a random state may hold (not the types).
fn candidates(d: &Domain, inst: &Instance) -> Vec<GroundAtom> {
    let sym = |n: &str| d.vocab.lookup(n).unwrap();
    let things: Vec<_> = inst.objects.iter().map(|x| x.0).collect();
    let boxes: Vec<_> = ["b1", "b2"]
        .iter()
        .map(|n| d.vocab.lookup_object(n).unwrap())
        .collect();
    let mut out = vec![GroundAtom::new(sym("free"), [])];
    for &x in &things {
        out.push(GroundAtom::new(sym("red"), [x]));
        out.push(GroundAtom::new(sym("held"), [x]));
        for &y in &things {
            out.push(GroundAtom::new(sym("at"), [x, y]));
        }
    }
    for &b in &boxes {
        out.push(GroundAtom::new(sym("open"), [b]));
    }
    out
}

/// Every ground action, repeated objects included (`swap(a, a)`: the
/// aliasing cases).
fn ground_actions(sim: &Simulator) -> Vec<GroundAtom> {
    let mut out = Vec::new();
    for sig in &sim.domain.actions {
        let doms: Vec<&[relkin_engine::ObjectId]> =
            sig.types.iter().map(|&t| sim.instance.of_type(t)).collect();
        for args in relkin_pddl::sim::product(&doms) {
            out.push(GroundAtom::new(sig.symbol, args));
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    /// On random states, for every ground action, the rules predict exactly
    /// the distribution the simulator computes from the effect tree.
    #[test]
    fn rules_predict_the_effect_trees_distribution(bits in prop::collection::vec(any::<bool>(), 38)) {
        let (d, inst) = mix();
        let cands = candidates(&d, &inst);
        prop_assert_eq!(cands.len(), 38);
        let mut atoms: Vec<GroundAtom> = inst.init.atoms().to_vec();
        atoms.extend(cands.iter().zip(&bits).filter(|(_, b)| **b).map(|(a, _)| a.clone()));
        let state = State::new(atoms);
        let sim = Simulator::new(&d, &inst);
        let pred = Predictor::of(&d).unwrap();
        let rules = d.rules().unwrap();
        let deriver = relkin_engine::Deriver::new(&d.vocab).unwrap();
        let mut data = relkin_engine::ExperienceSet::new();
        let mut log_p = 0.0;
        for a in ground_actions(&sim) {
            let applies = match sim.applicability(&state, &a).unwrap() {
                // Outside pddlgym's semantics (and NID's: no unique binding).
                Applicability::Ambiguous { .. } => continue,
                Applicability::Applicable { .. } => true,
                Applicability::Inapplicable => false,
            };
            let outs = sim.outcomes(&state, &a).unwrap();
            // (The default rule's term of Pasula's score is not a
            // probability: only applicable actions are compared.)
            if applies {
                for (q, post) in &outs {
                    data.push(&d.vocab, &deriver, state.facts(), a.clone(), post.facts(), [], 1.0).unwrap();
                    log_p += q.ln();
                }
            }
            let truth = Distribution::new(outs, 0.0);
            let p = pred.predict(rules, &state, &a);
            prop_assert!(total_variation(&truth, &p) < 1e-12, "{:?}\n{:?}\n{:?}", a, truth, p);
        }
        // NID semantics: the outcomes that cover a successor sum to its
        // probability, so the true rules' likelihood of every successor is
        // the simulator's probability.
        let parts = relkin_rules::score_rules(&d.vocab, &data, rules, &relkin_rules::ScoreParams::pasula(0.0, 1e-9));
        prop_assert!((parts.log_likelihood - log_p).abs() < 1e-9, "{} vs {}", parts.log_likelihood, log_p);
    }
}

#[test]
fn the_mixed_domain_uses_every_mechanism() {
    let (d, _) = mix();
    let rules = d.rules().unwrap();
    let vocab = &d.vocab;
    let names: Vec<&str> = vocab.symbols().map(|(_, s)| s.name.as_str()).collect();
    // Types and the constant's guard are predicates; `above` and the
    // auxiliary predicates are derived.
    for n in ["thing", "box", "ball", "is-home", "above"] {
        assert!(names.contains(&n), "{n} in {names:?}");
    }
    let derived = vocab
        .symbols()
        .filter(|(_, s)| s.kind == relkin_engine::SymbolKind::Derived)
        .count();
    assert!(derived >= 4, "{derived} derived symbols");
    // `move` splits by equality cases and `when` combinations; every rule
    // is exact: no noise, probabilities summing to 1.
    for r in &rules.rules {
        assert_eq!(r.noise, 0.0);
        let sum: f64 = r.outcomes.iter().map(|o| o.probability).sum();
        assert!((sum - 1.0).abs() < 1e-12, "{sum}");
    }
    let moves = rules
        .rules
        .iter()
        .filter(|r| vocab.symbol(r.action.symbol).name == "move")
        .count();
    assert!(moves >= 8, "{moves} move rules");
    assert!(rules.rules.iter().any(|r| {
        r.context
            .iter()
            .any(|l| matches!(l, relkin_engine::Literal::Distinct(..)))
    }));
}

#[test]
fn forall_in_an_effect_is_refused_for_rules_but_simulated() {
    let mut d = Domain::from_text(
        "(define (domain f) (:requirements :typing)
           (:types b)
           (:predicates (p ?x - b) (q))
           (:action clear-all :parameters ()
             :effect (and (q)
               (forall (?x - b) (not (p ?x))))))",
    )
    .unwrap();
    let e = d.rules().unwrap_err();
    assert!(e.is_unsupported());
    assert!(
        e.to_string()
            .starts_with("6:16: unsupported: forall in an effect"),
        "{e}"
    );
    let inst = Instance::from_text(
        &mut d,
        "(define (problem x) (:domain f) (:objects u v - b) (:init (p u) (p v)) (:goal (q)))",
    )
    .unwrap();
    let sim = Simulator::new(&d, &inst);
    let a = GroundAtom::new(d.vocab.lookup("clear-all").unwrap(), []);
    let outs = sim.outcomes(&inst.init, &a).unwrap();
    assert_eq!(outs.len(), 1);
    assert!(sim.goal_reached(&outs[0].1));
    let p = d.vocab.lookup("p").unwrap();
    assert!(outs[0].1.atoms().iter().all(|x| x.symbol != p));
}
