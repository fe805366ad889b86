//! Relaxed-plan heuristics on the grounded rules: `h_add` and `h_FF`
//! (Hoffmann & Nebel 2001) over literals of both polarities, so negated
//! preconditions and goals are ordinary relaxed facts (`¬p` is added by
//! deleting `p`). A derived atom's cost comes from its formula: a
//! conjunction costs the sum of its literals' costs, a disjunction the
//! cheapest term, and the negation of either by De Morgan.

use crate::ground::{AtomId, AtomKind, Combine, GoalForm, Grounding, Lit};
use crate::space::{NodeId, Space};

/// Which heuristic.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Heuristic {
    /// The additive heuristic: the sum of the goal literals' relaxed costs.
    Add,
    /// The cost of a relaxed plan extracted with `h_add`'s best supporters.
    #[default]
    FF,
}

/// A relaxed operator: a ground rule with one of its outcomes.
#[derive(Clone, Debug)]
struct Op {
    pre: Vec<Lit>,
    eff: Vec<Lit>,
    cost: f64,
}

/// The part of the operators the fixpoint of [`Relaxed`] visits: the
/// operators (in their order) with the effects they can ever be the best
/// supporter of.
///
/// An effect `e` of operator `k` is dropped when an earlier operator `j`
/// without preconditions achieves `e` at a cost `c_j ≤ c_k`: from the
/// first pass on, the cost of `e` is at most `c_j + 1e-12` (set by `j`, or
/// already that low), and `k` offers at least `c_k ≥ c_j` (preconditions
/// cost ≥ 0), never the strict improvement of more than `1e-12` an update
/// needs. So the costs, the supporters and the relaxed plans are those of
/// the full fixpoint; on learned rules without contexts (every ground
/// action of every object tuple) this drops nearly all of them.
#[derive(Clone, Debug, Default)]
struct Live {
    /// `(operator, first effect in `effects`, end)`, by operator.
    ops: Vec<(u32, u32, u32)>,
    effects: Vec<Lit>,
}

impl Live {
    fn new(ops: &[Op], slots: usize) -> Live {
        let mut best_free = vec![f64::INFINITY; slots];
        let mut live = Live::default();
        for (k, op) in ops.iter().enumerate() {
            let from = live.effects.len() as u32;
            live.effects.extend(
                op.eff
                    .iter()
                    .copied()
                    .filter(|&e| best_free[slot(e)] > op.cost),
            );
            let to = live.effects.len() as u32;
            if to > from {
                live.ops.push((k as u32, from, to));
            }
            if op.pre.is_empty() {
                for &e in &op.eff {
                    let b = &mut best_free[slot(e)];
                    *b = b.min(op.cost);
                }
            }
        }
        live
    }
}

/// The relaxed problem of a grounding.
pub struct Relaxed<'g> {
    g: &'g Grounding,
    ops: Vec<Op>,
    live: Live,
    /// The predicate atoms (their truth comes from the state).
    predicates: Vec<AtomId>,
    kind: Heuristic,
    /// Per literal slot `2·atom + polarity`: cost and best supporter.
    cost: Vec<f64>,
    support: Vec<u32>,
    /// Per atom: the index of its formula (derived atoms).
    formula: Vec<u32>,
    /// Per operator: in the relaxed plan being extracted (all false
    /// between calls).
    used: Vec<bool>,
}

const NONE: u32 = u32::MAX;

fn slot((a, pos): Lit) -> usize {
    2 * a.index() + usize::from(pos)
}

impl<'g> Relaxed<'g> {
    /// Operators from the ground rules: every non-noise outcome that changes
    /// something (`all_outcomes`), or only each rule's most likely one;
    /// costs 1, or `−ln p` + [`super::search::STEP_COST`] with `log_costs`.
    pub fn new(
        g: &'g Grounding,
        kind: Heuristic,
        all_outcomes: bool,
        log_costs: bool,
    ) -> Relaxed<'g> {
        let mut ops = Vec::new();
        for r in &g.rules {
            let mut outs: Vec<_> = r
                .outcomes
                .iter()
                .filter(|o| !o.effects.is_empty())
                .collect();
            if !all_outcomes {
                let best = outs.iter().copied().fold(
                    None::<&crate::ground::GroundOutcome>,
                    |m, o| match m {
                        Some(m) if m.prob >= o.prob => Some(m),
                        _ => Some(o),
                    },
                );
                outs = best.into_iter().collect();
            }
            for o in outs {
                ops.push(Op {
                    pre: r.context.clone(),
                    eff: o.effects.clone(),
                    cost: if log_costs {
                        super::search::Cost::NegLogProb.of(o.prob)
                    } else {
                        1.0
                    },
                });
            }
        }
        let live = Live::new(&ops, 2 * g.atoms.len());
        let predicates = g
            .atoms
            .ids()
            .filter(|&id| g.atoms.kind(id) == AtomKind::Predicate)
            .collect();
        let mut formula = vec![NONE; g.atoms.len()];
        for (i, f) in g.atoms.formulas.iter().enumerate() {
            formula[f.atom.index()] = i as u32;
        }
        Relaxed {
            g,
            ops,
            live,
            predicates,
            kind,
            formula,
            used: Vec::new(),
            cost: vec![f64::INFINITY; 2 * g.atoms.len()],
            support: vec![NONE; 2 * g.atoms.len()],
        }
    }

    fn lit_cost(&self, l: Lit) -> f64 {
        self.cost[slot(l)]
    }

    /// Recompute the derived literals' costs (formulas in order); whether
    /// something got cheaper.
    fn derive(&mut self) -> bool {
        let mut changed = false;
        for f in &self.g.atoms.formulas {
            let c = |l: Lit| self.cost[slot(l)];
            let neg = |(a, p): Lit| (a, !p);
            let conj = |t: &Vec<Lit>| t.iter().map(|&l| c(l)).sum::<f64>();
            let (pos, negc) = match f.combine {
                Combine::All => (
                    f.terms.iter().map(conj).sum::<f64>(),
                    f.terms
                        .iter()
                        .flatten()
                        .map(|&l| c(neg(l)))
                        .fold(f64::INFINITY, f64::min),
                ),
                Combine::Any => (
                    f.terms.iter().map(conj).fold(f64::INFINITY, f64::min),
                    f.terms
                        .iter()
                        .map(|t| t.iter().map(|&l| c(neg(l))).fold(f64::INFINITY, f64::min))
                        .sum::<f64>(),
                ),
            };
            for (s, v) in [(slot((f.atom, true)), pos), (slot((f.atom, false)), negc)] {
                if v < self.cost[s] - 1e-12 {
                    self.cost[s] = v;
                    changed = true;
                }
            }
        }
        changed
    }

    /// Relaxed costs from the state `node` to a fixpoint.
    fn costs(&mut self, space: &Space<'_, '_>, node: NodeId) {
        // Every predicate atom false, then the state's primitive facts true
        // (a changing predicate's atom holds iff it is one of them).
        self.cost.fill(f64::INFINITY);
        self.support.fill(NONE);
        for &id in &self.predicates {
            self.cost[slot((id, false))] = 0.0;
        }
        for f in space.primitive_facts(node) {
            if let Some(id) = self.g.atoms.get(&f.atom)
                && self.g.atoms.kind(id) == AtomKind::Predicate
            {
                self.cost[slot((id, false))] = f64::INFINITY;
                self.cost[slot((id, true))] = 0.0;
            }
        }
        let mut first = true;
        loop {
            let mut changed = self.derive();
            for &(k, from, to) in &self.live.ops {
                let op = &self.ops[k as usize];
                // An operator without preconditions offers the same cost in
                // every pass: after the first it cannot improve anything.
                if !first && op.pre.is_empty() {
                    continue;
                }
                let pre: f64 = op.pre.iter().map(|&l| self.cost[slot(l)]).sum();
                if !pre.is_finite() {
                    continue;
                }
                let c = pre + op.cost;
                for &e in &self.live.effects[from as usize..to as usize] {
                    let s = slot(e);
                    if c < self.cost[s] - 1e-12 {
                        self.cost[s] = c;
                        self.support[s] = k;
                        changed = true;
                    }
                }
            }
            first = false;
            if !changed {
                break;
            }
        }
    }

    /// The heuristic value of `node` (∞: the goal is unreachable even
    /// relaxed).
    pub fn value(&mut self, space: &Space<'_, '_>, node: NodeId) -> f64 {
        let g = self.g;
        let goal: &[Lit] = match &g.goal {
            GoalForm::All(ls) => ls,
            GoalForm::Unreachable => return f64::INFINITY,
            _ => return 0.0,
        };
        self.costs(space, node);
        let h_add: f64 = goal.iter().map(|&l| self.lit_cost(l)).sum();
        if !h_add.is_finite() || self.kind == Heuristic::Add {
            return h_add;
        }
        self.relaxed_plan(goal)
    }

    /// The cost of a relaxed plan for `goal` through best supporters.
    fn relaxed_plan(&mut self, goal: &[Lit]) -> f64 {
        let mut used = std::mem::take(&mut self.used);
        used.resize(self.ops.len(), false);
        let mut used_list = Vec::new();
        let mut seen = vec![false; self.cost.len()];
        let mut stack: Vec<Lit> = goal.to_vec();
        let mut total = 0.0;
        while let Some(l) = stack.pop() {
            let s = slot(l);
            if seen[s] || self.cost[s] == 0.0 {
                continue;
            }
            seen[s] = true;
            if self.g.atoms.kind(l.0) == AtomKind::Derived {
                stack.extend(self.expand(l));
                continue;
            }
            let k = self.support[s];
            if k == NONE {
                continue;
            }
            if !used[k as usize] {
                used[k as usize] = true;
                used_list.push(k);
                total += self.ops[k as usize].cost;
                stack.extend(self.ops[k as usize].pre.iter().copied());
            }
        }
        for k in used_list {
            used[k as usize] = false;
        }
        self.used = used;
        total
    }

    /// The literals a derived literal's cheapest justification needs.
    fn expand(&self, (a, pos): Lit) -> Vec<Lit> {
        let Some(f) = self.g.atoms.formulas.get(self.formula[a.index()] as usize) else {
            return Vec::new();
        };
        let c = |l: Lit| self.cost[slot(l)];
        let cheapest = |t: &Vec<Lit>| {
            t.iter()
                .map(|&(x, p)| (x, !p))
                .min_by(|x, y| c(*x).total_cmp(&c(*y)))
        };
        match (f.combine, pos) {
            (Combine::All, true) => f.terms.iter().flatten().copied().collect(),
            (Combine::Any, true) => f
                .terms
                .iter()
                .min_by(|x, y| {
                    let (cx, cy): (f64, f64) =
                        (x.iter().map(|&l| c(l)).sum(), y.iter().map(|&l| c(l)).sum());
                    cx.total_cmp(&cy)
                })
                .cloned()
                .unwrap_or_default(),
            (Combine::All, false) => {
                let all: Vec<Lit> = f.terms.iter().flatten().copied().collect();
                cheapest(&all).into_iter().collect()
            }
            (Combine::Any, false) => f.terms.iter().filter_map(cheapest).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Domain, Semantics, Space};
    use rand::{RngExt, SeedableRng};
    use relkin_engine::io;
    use std::path::PathBuf;

    impl Relaxed<'_> {
        /// The straightforward fixpoint the optimised [`Relaxed::costs`]
        /// must equal: every operator with every effect in every pass, the
        /// predicate atoms read from the indexed state.
        fn reference_costs(&mut self, space: &Space<'_, '_>, node: NodeId) {
            let view = space.view(node);
            self.cost.fill(f64::INFINITY);
            self.support.fill(NONE);
            for id in self.g.atoms.ids() {
                if self.g.atoms.kind(id) == AtomKind::Predicate {
                    let a = self.g.atoms.atom(id);
                    let holds = view.contains(a.symbol, &a.args);
                    self.cost[slot((id, holds))] = 0.0;
                }
            }
            loop {
                let mut changed = self.derive();
                for (k, op) in self.ops.iter().enumerate() {
                    let pre: f64 = op.pre.iter().map(|&l| self.cost[slot(l)]).sum();
                    if !pre.is_finite() {
                        continue;
                    }
                    let c = pre + op.cost;
                    for &e in &op.eff {
                        let s = slot(e);
                        if c < self.cost[s] - 1e-12 {
                            self.cost[s] = c;
                            self.support[s] = k as u32;
                            changed = true;
                        }
                    }
                }
                if !changed {
                    break;
                }
            }
        }
    }

    /// The demo's rules, plus (`free`) a copy of each rule without its
    /// context whose outcomes keep the literals over the action's
    /// arguments: operators without preconditions for every object tuple,
    /// as rules learned without no-ops have them.
    fn demo(
        free: bool,
    ) -> (
        relkin_engine::Vocabulary,
        relkin_rules::RuleSet,
        Vec<relkin_engine::Fact>,
        io::Goal,
    ) {
        let dir =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/libprada/planner");
        let mut vocab = io::load_symbols(&dir.join("symbols.dat"), None).unwrap();
        let mut rules =
            relkin_rules::io::load_rules(&dir.join("rules.dat"), None, &mut vocab).unwrap();
        let start = io::load_state(&dir.join("state.dat"), None, &mut vocab).unwrap();
        let goal = io::load_goal(&dir.join("reward.dat"), None, &mut vocab).unwrap();
        if free {
            let copies: Vec<_> = rules
                .rules
                .iter()
                .map(|r| {
                    let mut c = r.clone();
                    let args: Vec<_> = r.action.vars().collect();
                    c.context.clear();
                    for o in &mut c.outcomes {
                        o.literals
                            .retain(|l| l.vars().iter().all(|v| args.contains(v)));
                    }
                    c
                })
                .collect();
            rules.rules.extend(copies);
        }
        (vocab, rules, start, goal)
    }

    /// The pruned fixpoint (dominated effects dropped, precondition-free
    /// operators visited once, predicate atoms read from the primitive
    /// facts) equals the straightforward one — every cost and every best
    /// supporter, so every `h_add` and `h_FF` value — on the states of
    /// random walks, with and without precondition-free operators, unit
    /// and `−ln p` costs.
    #[test]
    fn the_pruned_fixpoint_equals_the_straightforward_one_on_random_states() {
        for free in [false, true] {
            let (vocab, rules, start, goal) = demo(free);
            let d = Domain::new(&vocab, &rules, Some(&goal), Semantics::default()).unwrap();
            let mut space = Space::new(&d);
            let s0 = space.add(&start).unwrap();
            let g = Grounding::new(&d, space.view(s0));
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
            let mut states = vec![s0];
            for _ in 0..20 {
                let mut node = s0;
                for _ in 0..6 {
                    let acts = space.actions(node);
                    if acts.is_empty() {
                        break;
                    }
                    let a = acts[rng.random_range(0..acts.len())].clone();
                    let b = space.step(node, &crate::Step::Act(a)).unwrap();
                    for br in b.iter() {
                        states.push(br.next);
                    }
                    node = Space::sample(&b, &mut rng).next;
                }
            }
            let mut pruned_any = false;
            for log_costs in [false, true] {
                for kind in [Heuristic::FF, Heuristic::Add] {
                    let mut fast = Relaxed::new(&g, kind, true, log_costs);
                    let mut slow = Relaxed::new(&g, kind, true, log_costs);
                    let all: usize = fast.ops.iter().map(|o| o.eff.len()).sum();
                    pruned_any |= fast.live.effects.len() < all;
                    for &n in &states {
                        fast.costs(&space, n);
                        slow.reference_costs(&space, n);
                        assert_eq!(fast.cost, slow.cost, "costs, free {free}");
                        assert_eq!(fast.support, slow.support, "supporters, free {free}");
                        let goal: Vec<Lit> = match &g.goal {
                            GoalForm::All(ls) => ls.clone(),
                            _ => Vec::new(),
                        };
                        let (a, b) = (fast.relaxed_plan(&goal), slow.relaxed_plan(&goal));
                        assert_eq!(a, b);
                    }
                }
            }
            // Without the copies nothing is dominated; with them much is.
            assert_eq!(pruned_any, free, "free {free}");
            assert!(states.len() > 50, "{} states", states.len());
        }
    }

    #[test]
    fn relaxed_plans_on_the_demo() {
        let dir =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/libprada/planner");
        let mut vocab = io::load_symbols(&dir.join("symbols.dat"), None).unwrap();
        let rules = relkin_rules::io::load_rules(&dir.join("rules.dat"), None, &mut vocab).unwrap();
        let start = io::load_state(&dir.join("state.dat"), None, &mut vocab).unwrap();
        let goal = io::load_goal(&dir.join("reward.dat"), None, &mut vocab).unwrap();
        let d = Domain::new(&vocab, &rules, Some(&goal), Semantics::default()).unwrap();
        let mut space = Space::new(&d);
        let s0 = space.add(&start).unwrap();
        let g = Grounding::new(&d, space.view(s0));
        // Unit costs: the relaxed plan is the demo's four actions; h_add
        // counts on(69 67) (grab, puton) and on(66 69) (grab, puton) apart.
        assert_eq!(
            Relaxed::new(&g, Heuristic::FF, true, false).value(&space, s0),
            4.0
        );
        assert_eq!(
            Relaxed::new(&g, Heuristic::Add, true, false).value(&space, s0),
            4.0
        );
        // −ln p costs: grab(66) off a block costs −ln 0.666, each puton −ln 0.71,
        // and each of the four steps STEP_COST.
        let h = Relaxed::new(&g, Heuristic::FF, true, true).value(&space, s0);
        let want = -(0.666f64.ln()) - 2.0 * 0.71f64.ln() - (1.0f64 - 1e-6).ln()
            + 4.0 * super::super::search::STEP_COST;
        assert!((h - want).abs() < 1e-9, "{h} vs {want}");
        // A goal state costs nothing.
        let mut node = s0;
        for a in ["grab(69)", "puton(67)", "grab(66)", "puton(69)"] {
            let step = crate::parse_step(&vocab, a).unwrap();
            let b = space.step(node, &step).unwrap();
            node = b.iter().find(|b| !b.noise).unwrap().next;
        }
        assert!(space.goal(node));
        assert_eq!(
            Relaxed::new(&g, Heuristic::FF, true, true).value(&space, node),
            0.0
        );
    }
}
