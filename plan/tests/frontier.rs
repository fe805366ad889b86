//! PRADA's factored frontier against an independent, straightforward
//! computation of the same approximation: an interpreter over the rules'
//! literals and the vocabulary's definitions, with beliefs keyed by atom
//! names, every grounding enumerated by brute force and the update written
//! as in Lang & Toussaint. And one step from a known state the frontier's
//! marginals are exact.

mod common;
use common::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_engine::{
    Definition, GroundAtom, Literal, ObjectId, Quantifier, SymbolKind, Term, Vocabulary,
};
use relkin_plan::ground::Grounding;
use relkin_plan::prada::{Frontier, frontier_value};
use relkin_plan::{Domain, Objective, Semantics, Space, Step};
use relkin_rules::RuleSet;
use std::collections::BTreeMap;

type Key = (String, Vec<String>);

struct Naive<'a> {
    vocab: &'a Vocabulary,
    rules: &'a RuleSet,
    objects: Vec<ObjectId>,
    b: BTreeMap<Key, f64>,
}

impl Naive<'_> {
    fn key(&self, sym: relkin_engine::SymbolId, args: &[ObjectId]) -> Key {
        (
            self.vocab.symbol(sym).name.clone(),
            args.iter()
                .map(|o| self.vocab.object_name(*o).to_string())
                .collect(),
        )
    }

    fn obj(t: Term, bind: &[ObjectId]) -> ObjectId {
        t.as_var()
            .map_or_else(|| t.as_obj().unwrap(), |v| bind[v.index()])
    }

    /// The belief that a literal holds under `bind`.
    fn lit(&self, l: &Literal, bind: &[ObjectId]) -> f64 {
        match l {
            Literal::Pred { atom, positive } => {
                let args: Vec<ObjectId> = atom.args.iter().map(|&t| Self::obj(t, bind)).collect();
                let p = self.atom(atom.symbol, &args);
                if *positive { p } else { 1.0 - p }
            }
            Literal::Distinct(a, b) => {
                f64::from(u8::from(Self::obj(*a, bind) != Self::obj(*b, bind)))
            }
            other => panic!("not in the fixture: {other:?}"),
        }
    }

    fn atom(&self, sym: relkin_engine::SymbolId, args: &[ObjectId]) -> f64 {
        let s = self.vocab.symbol(sym);
        if s.kind != SymbolKind::Derived {
            return self.b.get(&self.key(sym, args)).copied().unwrap_or(0.0);
        }
        let Some(Definition::Conjunction { quantifier, body }) = &s.definition else {
            panic!("not in the fixture")
        };
        let arity = args.len();
        let nv = body
            .iter()
            .flat_map(|l| l.vars())
            .map(|v| v.index() + 1)
            .max()
            .unwrap_or(0)
            .max(arity);
        let mut assignments = vec![args.to_vec()];
        for _ in arity..nv {
            assignments = assignments
                .into_iter()
                .flat_map(|a| {
                    self.objects
                        .iter()
                        .map(move |&o| [a.clone(), vec![o]].concat())
                })
                .collect();
        }
        let conj = |a: &Vec<ObjectId>| body.iter().map(|l| self.lit(l, a)).product::<f64>();
        match quantifier {
            Quantifier::All => assignments.iter().map(conj).product(),
            Quantifier::Exists => 1.0 - assignments.iter().map(|a| 1.0 - conj(a)).product::<f64>(),
        }
    }

    /// Every grounding of every rule of `action`: (rule, binding, φ).
    fn groundings(&self, action: &GroundAtom) -> Vec<Vec<(usize, Vec<ObjectId>, f64)>> {
        let mut out = Vec::new();
        for (i, r) in self.rules.rules_for(action.symbol) {
            let mut bind = vec![ObjectId::NONE; r.num_vars()];
            for (t, o) in r.action.args.iter().zip(&action.args) {
                bind[t.as_var().unwrap().index()] = *o;
            }
            let mut all = vec![bind];
            for d in r.deictic_vars() {
                all = all
                    .into_iter()
                    .flat_map(|b| {
                        self.objects
                            .iter()
                            .filter(|o| !action.args.contains(o))
                            .map(move |&o| {
                                let mut b = b.clone();
                                b[d.index()] = o;
                                b
                            })
                    })
                    .collect();
            }
            let group = all
                .into_iter()
                .map(|b| {
                    let phi = r.context.iter().map(|l| self.lit(l, &b)).product();
                    (i, b, phi)
                })
                .collect();
            out.push(group);
        }
        out
    }

    /// One factored-frontier step.
    fn step(&mut self, action: &GroundAtom) {
        let groups = self.groundings(action);
        let others = |xs: &[f64], i: usize| -> f64 {
            xs.iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, x)| 1.0 - x)
                .product()
        };
        let u: Vec<f64> = groups
            .iter()
            .map(|g| {
                let phis: Vec<f64> = g.iter().map(|x| x.2).collect();
                (0..phis.len()).map(|i| phis[i] * others(&phis, i)).sum()
            })
            .collect();
        let mut psi = Vec::new();
        for (r, g) in groups.iter().enumerate() {
            let phis: Vec<f64> = g.iter().map(|x| x.2).collect();
            for (k, (rule, bind, phi)) in g.iter().enumerate() {
                let p = phi * others(&phis, k) * others(&u, r);
                psi.push((*rule, bind.clone(), p));
            }
        }
        let w: f64 = psi.iter().map(|x| x.2).sum();
        // Impacts I_g(v, true) and I_g(v) per ground rule.
        let mut impacts: Vec<BTreeMap<Key, (f64, f64)>> = Vec::new();
        for (rule, bind, _) in &psi {
            let mut m: BTreeMap<Key, (f64, f64)> = BTreeMap::new();
            for o in &self.rules.rules[*rule].outcomes {
                for l in &o.literals {
                    let Literal::Pred { atom, positive } = l else {
                        panic!()
                    };
                    let args: Vec<ObjectId> =
                        atom.args.iter().map(|&t| Self::obj(t, bind)).collect();
                    let e = m.entry(self.key(atom.symbol, &args)).or_default();
                    if *positive {
                        e.0 += o.probability;
                    }
                    e.1 += o.probability;
                }
            }
            impacts.push(m);
        }
        let vars: Vec<Key> = impacts.iter().flat_map(|m| m.keys().cloned()).collect();
        let mut next = self.b.clone();
        for v in vars {
            let bv = self.b.get(&v).copied().unwrap_or(0.0);
            let mut x = (1.0 - w) * bv;
            for ((_, _, p), m) in psi.iter().zip(&impacts) {
                let (it, i) = m.get(&v).copied().unwrap_or((0.0, 0.0));
                x += p * (it + (1.0 - i) * bv);
            }
            next.insert(v, x);
        }
        self.b = next;
    }

    fn goal(&self, goal: &[Literal]) -> f64 {
        goal.iter().map(|l| self.lit(l, &[])).product()
    }
}

fn naive_value(
    demo: &Demo,
    steps: &[GroundAtom],
    horizon: usize,
    gamma: f64,
    absorbing: bool,
) -> (f64, f64) {
    let relkin_engine::io::Goal::All(goal) = &demo.goal else {
        panic!()
    };
    let mut objects: Vec<ObjectId> = demo
        .start
        .iter()
        .flat_map(|f| f.atom.args.iter().copied())
        .collect();
    objects.sort();
    objects.dedup();
    let mut n = Naive {
        vocab: &demo.vocab,
        rules: &demo.rules,
        objects,
        b: BTreeMap::new(),
    };
    for f in &demo.start {
        if demo.vocab.symbol(f.atom.symbol).is_predicate() {
            let k = n.key(f.atom.symbol, &f.atom.args);
            n.b.insert(k, 1.0);
        }
    }
    let (mut v, mut best) = (0.0, 0.0);
    let mut disc = 1.0;
    for t in 0..=horizon {
        if t > 0 {
            if let Some(a) = steps.get(t - 1) {
                n.step(a);
            }
            disc *= gamma;
        }
        let r = n.goal(goal);
        if absorbing {
            v += disc * (r - best).max(0.0);
            best = f64::max(best, r);
        } else {
            v += disc * r;
        }
    }
    (v, n.goal(goal))
}

fn all_ground_actions(demo: &Demo) -> Vec<GroundAtom> {
    let mut objects: Vec<ObjectId> = demo
        .start
        .iter()
        .flat_map(|f| f.atom.args.iter().copied())
        .collect();
    objects.sort();
    objects.dedup();
    demo.vocab
        .actions()
        .flat_map(|a| objects.iter().map(move |&o| GroundAtom::new(a, [o])))
        .collect()
}

#[test]
fn frontier_values_match_a_naive_computation() {
    let demo = Demo::load();
    let actions = all_ground_actions(&demo);
    let mut rng = ChaCha8Rng::seed_from_u64(2010);
    let mut sequences: Vec<Vec<GroundAtom>> = vec![
        demo.steps(&DEMO_PLAN)
            .into_iter()
            .map(|s| s.action().unwrap().clone())
            .collect(),
    ];
    for _ in 0..25 {
        let len = rng.random_range(1..=5);
        sequences.push(
            (0..len)
                .map(|_| actions[rng.random_range(0..actions.len())].clone())
                .collect(),
        );
    }
    for objective in [Objective::Cumulative, Objective::Absorbing] {
        let sem = Semantics {
            objective,
            ..Semantics::default()
        };
        let domain = demo.domain(sem);
        for seq in &sequences {
            let steps: Vec<Step> = seq.iter().cloned().map(Step::Act).collect();
            let ours = frontier_value(&domain, &demo.start, &steps, 5).unwrap();
            let (v, g) = naive_value(&demo, seq, 5, 0.95, objective == Objective::Absorbing);
            assert!(
                (ours.value - v).abs() < 1e-9,
                "{objective:?} {seq:?}: {} vs {v}",
                ours.value
            );
            if objective == Objective::Cumulative {
                assert!(
                    (ours.goal - g).abs() < 1e-9,
                    "{seq:?}: {} vs {g}",
                    ours.goal
                );
            }
        }
    }
    // The demo plan: the reference's 0.194153 (goal belief 0.2384).
    let (v, g) = naive_value(&demo, &sequences[0], 4, 0.95, false);
    assert!(
        (v - 0.194153).abs() < 5e-6 && (g - 0.23837).abs() < 1e-5,
        "{v} {g}"
    );
}

#[test]
fn one_step_marginals_are_exact() {
    let demo = Demo::load();
    let domain = Domain::new(
        &demo.vocab,
        &demo.rules,
        Some(&demo.goal),
        Semantics::default(),
    )
    .unwrap();
    let mut space = Space::new(&domain);
    let s0 = space.add(&demo.start).unwrap();
    // The start state and a few states reached by random explained actions.
    let mut states = vec![s0];
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut s = s0;
    for _ in 0..6 {
        let acts = space.actions(s);
        let a = acts[rng.random_range(0..acts.len())].clone();
        let b = space.step(s, &Step::Act(a)).unwrap();
        s = relkin_plan::Space::sample(&b, &mut rng).next;
        states.push(s);
    }
    let mut checked = 0;
    for &s in &states {
        let g = Grounding::new(&domain, space.view(s));
        let mut f = Frontier::new(&g, &domain);
        for a in space.actions(s).iter() {
            let step = Step::Act(a.clone());
            let mut bel = f.initial();
            let mut psi = Vec::new();
            f.psi_of(&bel, &step, &mut psi);
            f.apply(&mut bel, &step, &psi);
            let branches = space.step(s, &step).unwrap();
            for id in g.atoms.ids() {
                if g.atoms.kind(id) != relkin_plan::ground::AtomKind::Predicate {
                    continue;
                }
                let atom = g.atoms.atom(id);
                let exact: f64 = branches
                    .iter()
                    .filter(|b| space.view(b.next).contains(atom.symbol, &atom.args))
                    .map(|b| b.prob)
                    .sum();
                assert!(
                    (bel.b[id.index()] - exact).abs() < 1e-12,
                    "{a:?} {atom:?}: {} vs {exact}",
                    bel.b[id.index()]
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 500, "{checked}");
}
