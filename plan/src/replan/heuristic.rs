//! Relaxed-plan heuristics on the grounded rules: `h_add` and `h_FF`
//! (Hoffmann & Nebel 2001) over literals of both polarities, so negated
//! preconditions and goals are ordinary relaxed facts (`¬p` is added by
//! deleting `p`). A derived atom's cost comes from its formula: a
//! conjunction costs the sum of its literals' costs, a disjunction the
//! cheapest term, and the negation of either by De Morgan.

use crate::ground::{AtomKind, Combine, GoalForm, Grounding, Lit};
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

/// The relaxed problem of a grounding.
pub struct Relaxed<'g> {
    g: &'g Grounding,
    ops: Vec<Op>,
    kind: Heuristic,
    /// Per literal slot `2·atom + polarity`: cost and best supporter.
    cost: Vec<f64>,
    support: Vec<u32>,
    /// Per atom: the index of its formula (derived atoms).
    formula: Vec<u32>,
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
        let mut formula = vec![NONE; g.atoms.len()];
        for (i, f) in g.atoms.formulas.iter().enumerate() {
            formula[f.atom.index()] = i as u32;
        }
        Relaxed {
            g,
            ops,
            kind,
            formula,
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

    /// The heuristic value of `node` (∞: the goal is unreachable even
    /// relaxed).
    pub fn value(&mut self, space: &Space<'_, '_>, node: NodeId) -> f64 {
        let goal: &[Lit] = match &self.g.goal {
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
    fn relaxed_plan(&self, goal: &[Lit]) -> f64 {
        let mut used = vec![false; self.ops.len()];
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
                total += self.ops[k as usize].cost;
                stack.extend(self.ops[k as usize].pre.iter().copied());
            }
        }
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
    use relkin_engine::io;
    use std::path::PathBuf;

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
