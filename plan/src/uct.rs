//! UCT (Kocsis & Szepesvári 2006): Monte-Carlo tree search over sampled
//! outcomes, with the rules' outcome distributions, the tree keyed by
//! `(state, depth)` as fits a finite horizon (the reference keys it by the
//! state alone).
//!
//! An episode starts at the root; in a tree node it tries every choice once
//! (in a seeded random order) and then picks the one maximising
//! `Q + c √(ln N / n)`; it samples an outcome and continues until the horizon
//! or a terminal state. Values are backed up the path by Bellman backups
//! over the outcomes sampled so far (`Q(s,a) = Σ_o p_o (ρ_o + γ w_o V(s_o))
//! / Σ_o p_o` over the sampled `o`, `V` the best child's `Q` plus `R(s)`;
//! Keller & Helmert's DP-UCT), since the outcome probabilities are known:
//! with running means of returns, an action whose subtree was explored late
//! stays undervalued, and UCT kept waiting where acting was better (the
//! demo's online success within 8 steps was 0.948 against the best 0.969).
//! The root's answer is its best choice (ties: more visits, then the
//! first). The returned policy is the tree's best choice in every visited
//! node, waiting elsewhere. UCT's estimate of it is the mean return of
//! [`Uct::estimate_runs`] further episodes that follow it without
//! exploring; calls that skip the exact evaluation (online use) report the
//! root's value instead.

use crate::domain::{Domain, Step};
use crate::error::PlanError;
use crate::policy::Table;
use crate::report::{Clock, Estimate, Outcome, PlanReport, Planner, Request, StopReason, finish};
use crate::space::{NodeId, Space};
use hashbrown::HashMap;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Duration;

/// UCT with an episode budget.
#[derive(Clone, Debug, PartialEq)]
pub struct Uct {
    /// Episodes per call.
    pub episodes: usize,
    /// The exploration constant `c`.
    pub exploration: f64,
    /// Time limit per call.
    pub time_limit: Option<Duration>,
    /// Episodes that estimate the returned policy's value.
    pub estimate_runs: usize,
    /// Stop when this many states have been generated (memory bound).
    pub max_states: usize,
}

impl Default for Uct {
    /// 10,000 episodes (the reference demo: 2,000, with which the demo's
    /// plan is found for 18 seeds in 20) and `c = 1`, no time limit,
    /// 1,000 estimate runs, at most 20,000 states.
    fn default() -> Self {
        Uct {
            episodes: 10_000,
            exploration: 1.0,
            time_limit: None,
            estimate_runs: 1000,
            max_states: 20_000,
        }
    }
}

#[derive(Clone, Debug)]
struct Arm {
    step: Step,
    n: u32,
    /// The Bellman value over the outcomes sampled so far.
    q: f64,
    /// The goal probability likewise.
    g: f64,
    /// Which outcomes have been sampled.
    seen: Vec<bool>,
}

#[derive(Clone, Debug)]
struct TreeNode {
    n: u32,
    /// R(s) and whether the goal holds.
    reward: f64,
    goal: bool,
    arms: Vec<Arm>,
    untried: Vec<usize>,
}

impl TreeNode {
    fn new(choices: Vec<Step>, reward: f64, goal: bool) -> TreeNode {
        TreeNode {
            n: 0,
            reward,
            goal,
            untried: (0..choices.len()).collect(),
            arms: choices
                .into_iter()
                .map(|step| Arm {
                    step,
                    n: 0,
                    q: 0.0,
                    g: 0.0,
                    seen: Vec::new(),
                })
                .collect(),
        }
    }

    /// The best arm: highest value among tried arms, ties by more visits,
    /// then the first.
    fn greedy(&self) -> Option<usize> {
        let mut best: Option<usize> = None;
        for (i, a) in self.arms.iter().enumerate() {
            if a.n == 0 {
                continue;
            }
            best = match best {
                Some(b) => {
                    let x = &self.arms[b];
                    if a.q > x.q + 1e-12 || (a.q > x.q - 1e-12 && a.n > x.n) {
                        Some(i)
                    } else {
                        Some(b)
                    }
                }
                None => Some(i),
            };
        }
        best
    }

    /// `(V, G)` of the node: its reward plus the best arm's value.
    fn value(&self) -> (f64, f64) {
        let best = self.greedy().map(|i| &self.arms[i]);
        let v = self.reward + best.map_or(0.0, |a| a.q);
        let g = if self.goal {
            1.0
        } else {
            best.map_or(0.0, |a| a.g)
        };
        (v, g)
    }

    fn ucb(&self, c: f64) -> usize {
        let ln = f64::from(self.n.max(1)).ln();
        let mut best = 0;
        let mut bv = f64::NEG_INFINITY;
        for (i, a) in self.arms.iter().enumerate() {
            let v = a.q + c * (ln / f64::from(a.n.max(1))).sqrt();
            if v > bv {
                bv = v;
                best = i;
            }
        }
        best
    }
}

struct Visit {
    key: (NodeId, u32),
    arm: usize,
    branch: usize,
}

impl Uct {
    /// Run one episode and back its values up the path.
    #[allow(clippy::too_many_arguments)]
    fn episode(
        &self,
        space: &mut Space<'_, '_>,
        tree: &mut HashMap<(NodeId, u32), TreeNode>,
        start: NodeId,
        horizon: usize,
        gamma: f64,
        rng: &mut ChaCha8Rng,
        path: &mut Vec<Visit>,
    ) -> Result<(), PlanError> {
        path.clear();
        let (mut node, mut t) = (start, 0usize);
        while !space.terminal(node, t, horizon) {
            let key = (node, t as u32);
            if !tree.contains_key(&key) {
                let choices = space.choices(node);
                tree.insert(
                    key,
                    TreeNode::new(choices, space.reward(node), space.goal(node)),
                );
            }
            let tn = tree.get_mut(&key).expect("inserted");
            let arm = if tn.untried.is_empty() {
                tn.ucb(self.exploration)
            } else {
                let k = rng.random_range(0..tn.untried.len());
                tn.untried.swap_remove(k)
            };
            let step = tn.arms[arm].step.clone();
            let branches = space.step(node, &step)?;
            let i = Space::sample_index(&branches, rng);
            path.push(Visit {
                key,
                arm,
                branch: i,
            });
            let b = branches[i];
            if b.fail {
                break;
            }
            node = b.next;
            t += 1;
        }
        // Back up: each arm's value is the Bellman backup over its outcomes
        // sampled so far (renormalised over their probability), with the
        // successors' current values.
        for v in path.iter().rev() {
            let (node, t) = (v.key.0, v.key.1 as usize);
            let step = tree[&v.key].arms[v.arm].step.clone();
            let branches = space.step(node, &step)?;
            let (mut q, mut g, mut mass) = (0.0, 0.0, 0.0);
            let seen = {
                let a = &mut tree.get_mut(&v.key).expect("visited").arms[v.arm];
                if a.seen.is_empty() {
                    a.seen = vec![false; branches.len()];
                }
                a.seen[v.branch] = true;
                a.seen.clone()
            };
            for (b, _) in branches.iter().zip(&seen).filter(|(_, s)| **s) {
                mass += b.prob;
                q += b.prob * b.reward;
                if b.fail {
                    continue;
                }
                let (cv, cg) = if space.terminal(b.next, t + 1, horizon) {
                    (
                        space.reward(b.next),
                        f64::from(u8::from(space.goal(b.next))),
                    )
                } else {
                    tree.get(&(b.next, t as u32 + 1))
                        .map_or((0.0, 0.0), TreeNode::value)
                };
                q += b.prob * gamma * b.weight * cv;
                g += b.prob * cg;
            }
            let tn = tree.get_mut(&v.key).expect("visited");
            tn.n += 1;
            let a = &mut tn.arms[v.arm];
            a.n += 1;
            a.q = q / mass;
            a.g = g / mass;
        }
        Ok(())
    }
}

impl Planner for Uct {
    fn name(&self) -> &'static str {
        "uct"
    }

    fn plan(
        &mut self,
        domain: &Domain<'_>,
        request: &Request<'_>,
    ) -> Result<PlanReport, PlanError> {
        if !(self.exploration.is_finite() && self.exploration >= 0.0) {
            return Err(PlanError::parameter(
                "the UCT exploration constant must be >= 0",
            ));
        }
        let clock = Clock::start(self.time_limit);
        let mut space = Space::new(domain);
        let start = space.add(request.start)?;
        let gamma = domain.semantics().discount;
        let mut rng = ChaCha8Rng::seed_from_u64(request.seed);
        let mut tree: HashMap<(NodeId, u32), TreeNode> = HashMap::new();
        let mut path = Vec::new();
        let mut stop = StopReason::Budget;
        let mut n = 0;
        if space.terminal(start, 0, request.horizon) {
            stop = if space.goal(start) {
                StopReason::GoalHolds
            } else {
                StopReason::NoPlan
            };
        } else {
            while n < self.episodes {
                if n.is_multiple_of(64) && clock.expired() {
                    stop = StopReason::TimeLimit;
                    break;
                }
                if space.len() >= self.max_states {
                    stop = StopReason::Budget;
                    break;
                }
                self.episode(
                    &mut space,
                    &mut tree,
                    start,
                    request.horizon,
                    gamma,
                    &mut rng,
                    &mut path,
                )?;
                n += 1;
            }
        }
        let has_goal = domain.reward().has_goal();
        let first = tree
            .get(&(start, 0))
            .and_then(|r| r.greedy().map(|i| r.arms[i].step.clone()))
            .unwrap_or(Step::Noop);
        if first == Step::Noop && stop != StopReason::GoalHolds && stop != StopReason::TimeLimit {
            stop = StopReason::NoPlan;
        }
        let table = Table::new(
            tree.iter()
                .filter_map(|(k, tn)| tn.greedy().map(|i| (*k, tn.arms[i].step.clone())))
                .collect(),
        );
        let estimate = if request.evaluation.is_some() && self.estimate_runs > 0 {
            let runs = crate::evaluate::simulate(
                &mut space,
                start,
                request.horizon,
                &table,
                self.estimate_runs,
                request.seed ^ 0x9e37_79b9_7f4a_7c15,
            )?;
            Estimate::of_runs(&runs, has_goal)
        } else {
            // Online calls: the root's mean return.
            let root = tree.get(&(start, 0));
            let arm = root.and_then(|r| r.greedy().map(|i| &r.arms[i]));
            Estimate {
                value: arm.map_or(space.reward(start), |a| a.q),
                goal_probability: has_goal.then_some(arm.map_or(0.0, |a| a.g)),
                std_error: None,
            }
        };
        let plan = table.principal(&mut space, start, 0, request.horizon)?;
        let out = Outcome {
            plan,
            first,
            policy: table,
            estimate,
            stop,
            work: n,
        };
        finish(self.name(), &mut space, start, request, &clock, out)
    }
}
