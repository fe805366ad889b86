//! The exact optimum by expectimax over the rules' outcome distributions,
//! memoised on `(state, t)`:
//!
//! ```text
//! V(s,t) = R(s) + [¬T(s,t)] max_a Σ_o p_o (ρ_o + [¬fail_o] γ w_o V(s_o, t+1))
//! ```
//!
//! The choices in a state are the actions a non-default rule explains and
//! waiting. Ties go to the higher goal probability, then to the first
//! action in ascending order; waiting wins only when no action does better.
//! Exponential in the horizon in general: for short horizons and as the
//! reference the other planners are tested against.

use crate::domain::{Domain, Step};
use crate::error::PlanError;
use crate::policy::Table;
use crate::report::{Clock, Estimate, Outcome, PlanReport, Planner, Request, StopReason, finish};
use crate::space::{NodeId, Space};
use hashbrown::HashMap;
use std::time::Duration;

/// Expectimax with a budget.
#[derive(Clone, Debug, PartialEq)]
pub struct Expectimax {
    /// Largest number of `(state, t)` nodes to solve.
    pub max_nodes: usize,
    /// Time limit.
    pub time_limit: Option<Duration>,
}

impl Default for Expectimax {
    /// 1,000,000 nodes, no time limit.
    fn default() -> Self {
        Expectimax {
            max_nodes: 1_000_000,
            time_limit: None,
        }
    }
}

/// Values within this distance are ties.
const EPS: f64 = 1e-12;

struct Solver<'c> {
    horizon: usize,
    gamma: f64,
    max_nodes: usize,
    clock: &'c Clock,
    memo: HashMap<(NodeId, u32), (f64, f64, Step)>,
    stopped: Option<StopReason>,
}

impl Solver<'_> {
    /// `(V, G, best step)` at `(node, t)`; `None` when stopped.
    fn solve(
        &mut self,
        space: &mut Space<'_, '_>,
        node: NodeId,
        t: usize,
    ) -> Result<Option<(f64, f64, Step)>, PlanError> {
        if let Some(r) = self.memo.get(&(node, t as u32)) {
            return Ok(Some(r.clone()));
        }
        if self.memo.len() >= self.max_nodes {
            self.stopped = Some(StopReason::Budget);
            return Ok(None);
        }
        if self.memo.len().is_multiple_of(256) && self.clock.expired() {
            self.stopped = Some(StopReason::TimeLimit);
            return Ok(None);
        }
        let goal = space.goal(node);
        let r = space.reward(node);
        let mut best = (r, f64::from(u8::from(goal)), Step::Noop);
        if !space.terminal(node, t, self.horizon) {
            let mut choices = space.choices(node);
            // Actions first (ascending), waiting last.
            choices.rotate_left(1);
            let mut found: Option<(f64, f64, Step)> = None;
            let mut noop = (f64::NEG_INFINITY, 0.0);
            for c in choices {
                let branches = space.step(node, &c)?;
                let (mut v, mut g) = (r, f64::from(u8::from(goal)));
                for b in branches.iter() {
                    v += b.prob * b.reward;
                    if b.fail {
                        continue;
                    }
                    let Some((cv, cg, _)) = self.solve(space, b.next, t + 1)? else {
                        return Ok(None);
                    };
                    v += b.prob * self.gamma * b.weight * cv;
                    if !goal {
                        g += b.prob * cg;
                    }
                }
                if c == Step::Noop {
                    noop = (v, g);
                }
                let better = match &found {
                    None => true,
                    Some((bv, bg, _)) => v > bv + EPS || (v > bv - EPS && g > bg + EPS),
                };
                if better {
                    found = Some((v, g, c));
                }
            }
            let (v, g, c) = found.expect("waiting is always a choice");
            // Acting for nothing: wait instead.
            best = if (v - noop.0).abs() <= EPS && g <= noop.1 + EPS && g <= EPS {
                (noop.0, noop.1, Step::Noop)
            } else {
                (v, g, c)
            };
        }
        self.memo.insert((node, t as u32), best.clone());
        Ok(Some(best))
    }
}

/// The optimal value and goal probability from `start` over `horizon`
/// steps, with the optimal policy; `Err(reason)` inside the `Ok` when the
/// budget or time ran out first.
pub fn solve(
    space: &mut Space<'_, '_>,
    start: NodeId,
    horizon: usize,
    max_nodes: usize,
    clock: &Clock,
) -> Result<Result<(f64, f64, Table), StopReason>, PlanError> {
    let mut s = Solver {
        horizon,
        gamma: space.domain().semantics().discount,
        max_nodes,
        clock,
        memo: HashMap::new(),
        stopped: None,
    };
    match s.solve(space, start, 0)? {
        Some((v, g, _)) => {
            let table = s
                .memo
                .into_iter()
                .map(|(k, (_, _, step))| (k, step))
                .collect();
            Ok(Ok((v, g, Table::new(table))))
        }
        None => Ok(Err(s.stopped.unwrap_or(StopReason::Budget))),
    }
}

impl Planner for Expectimax {
    fn name(&self) -> &'static str {
        "expectimax"
    }

    fn plan(
        &mut self,
        domain: &Domain<'_>,
        request: &Request<'_>,
    ) -> Result<PlanReport, PlanError> {
        let clock = Clock::start(self.time_limit);
        let mut space = Space::new(domain);
        let start = space.add(request.start)?;
        let has_goal = domain.reward().has_goal();
        let out = match solve(&mut space, start, request.horizon, self.max_nodes, &clock)? {
            Ok((v, g, table)) => {
                let plan = table.principal(&mut space, start, 0, request.horizon)?;
                let first = table.get(start, 0).cloned().unwrap_or(Step::Noop);
                let stop = if domain.absorbing() && space.goal(start) {
                    StopReason::GoalHolds
                } else if first == Step::Noop {
                    StopReason::NoPlan
                } else {
                    StopReason::Solved
                };
                Outcome {
                    plan,
                    first,
                    estimate: Estimate {
                        value: v,
                        goal_probability: has_goal.then_some(g),
                        std_error: None,
                    },
                    work: table.len(),
                    policy: table,
                    stop,
                }
            }
            Err(stop) => Outcome {
                plan: Vec::new(),
                first: Step::Noop,
                estimate: Estimate {
                    value: f64::NAN,
                    goal_probability: None,
                    std_error: None,
                },
                policy: Table::default(),
                stop,
                work: 0,
            },
        };
        finish(self.name(), &mut space, start, request, &clock, out)
    }
}
