//! Forward search in a determinisation of the rules, over concrete states
//! (so an action's precondition is exactly "a non-default rule explains
//! it", checked in each state): greedy best-first or weighted A*.

use super::heuristic::Relaxed;
use crate::domain::Step;
use crate::error::PlanError;
use crate::report::Clock;
use crate::space::{NodeId, Space, Successors};
use hashbrown::HashMap;
use relkin_engine::GroundAtom;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// How outcomes become deterministic operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Determinisation {
    /// Each (state, action) keeps its most likely outcome that is not noise
    /// and changes the state.
    MostLikely,
    /// Every non-noise outcome that changes the state is an operator.
    #[default]
    AllOutcomes,
}

/// What a plan step costs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Cost {
    /// 1 per step: the shortest plan.
    Unit,
    /// `−ln p` of the outcome plus [`STEP_COST`]: the most likely plan, the
    /// shortest among equally likely ones.
    #[default]
    NegLogProb,
}

/// What every step costs on top of `−ln p` under [`Cost::NegLogProb`]
/// (as much as an outcome of probability 0.999). Without it a
/// deterministic outcome costs 0, so on a deterministic domain every plan
/// and every relaxed plan costs 0: `g` and `h_FF` are 0 in every state and
/// A* searches blind (pddlgym's ferry: no plan within 1,000 expansions).
pub const STEP_COST: f64 = 1e-3;

impl Cost {
    /// The cost of a step whose outcome has probability `prob`.
    pub fn of(self, prob: f64) -> f64 {
        match self {
            Cost::Unit => 1.0,
            Cost::NegLogProb => -prob.max(1e-300).ln() + STEP_COST,
        }
    }
}

/// The search algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Search {
    /// Greedy best-first: expand the state with the lowest heuristic value
    /// (ties: lower cost so far, then first generated).
    #[default]
    Greedy,
    /// Weighted A*: expand the lowest `g + w·h`.
    AStar {
        /// The weight `w` of the heuristic.
        weight: f64,
    },
}

impl std::fmt::Display for Search {
    /// `astar:W` or `greedy` (what its `FromStr` reads back).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Search::AStar { weight } => write!(f, "astar:{weight}"),
            Search::Greedy => f.write_str("greedy"),
        }
    }
}

impl std::str::FromStr for Search {
    type Err = String;

    /// `astar` (weight 1), `astar:W` (W a finite number ≥ 0) or `greedy`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.split_once(':') {
            None if s == "astar" => Ok(Search::AStar { weight: 1.0 }),
            None if s == "greedy" => Ok(Search::Greedy),
            Some(("astar", w)) => match w.parse::<f64>() {
                Ok(w) if w.is_finite() && w >= 0.0 => Ok(Search::AStar { weight: w }),
                _ => Err(format!("the A* weight `{w}` is not a number >= 0")),
            },
            _ => Err(format!("`{s}` is not astar, astar:W or greedy")),
        }
    }
}

/// One step of a determinised plan: the action, the outcome's probability,
/// and the state it leads to.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanStep {
    /// The action.
    pub action: GroundAtom,
    /// The probability of the planned outcome.
    pub prob: f64,
    /// The predicted successor.
    pub next: NodeId,
}

/// How a search ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Found {
    /// A plan to a goal state (empty if the start is one).
    Plan(Vec<PlanStep>),
    /// No plan exists in the determinisation.
    Exhausted,
    /// The node budget ran out.
    Budget,
    /// The time limit ran out.
    TimeLimit,
}

/// The search parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SearchConfig {
    /// Determinisation.
    pub determinisation: Determinisation,
    /// Step costs.
    pub cost: Cost,
    /// Algorithm.
    pub search: Search,
    /// Largest number of expanded states.
    pub max_nodes: usize,
    /// Largest number of states the space may hold (the search's memory and
    /// the heuristic evaluations grow with the generated states, not the
    /// expanded ones: on wide domains one expansion generates dozens).
    pub max_states: usize,
    /// Longest plan searched for (`usize::MAX`: no bound).
    pub max_depth: usize,
}

#[derive(PartialEq)]
struct Entry {
    f: f64,
    h: f64,
    order: u64,
    node: NodeId,
    depth: u32,
    g: f64,
}

impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    /// Reversed, for a min-heap on `(f, h, order)`.
    fn cmp(&self, o: &Self) -> Ordering {
        (o.f, o.h)
            .partial_cmp(&(self.f, self.h))
            .unwrap_or(Ordering::Equal)
            .then(o.order.cmp(&self.order))
    }
}

/// The determinised successors of `node`: `(action, prob, next, cost)`,
/// the actions taken in order until the space holds `cfg.max_states`
/// states (counted as they are generated: one expansion of a state where
/// learned rules explain every object tuple generates thousands).
pub fn successors(
    space: &mut Space<'_, '_>,
    node: NodeId,
    cfg: &SearchConfig,
) -> Result<Vec<(GroundAtom, f64, NodeId, f64)>, PlanError> {
    let mut out = Vec::new();
    // Nothing of the expansion is kept in the space but the successors: a
    // search expands a state once, or again only when it reaches it in fewer
    // steps or at a lower cost.
    let mut memo = Successors::default();
    for a in space.actions_uncached(node).iter() {
        let branches = space.step_with(node, &Step::Act(a.clone()), &mut memo)?;
        let useful = branches
            .iter()
            .filter(|b| !b.noise && !b.fail && b.next != node);
        let chosen: Vec<_> = match cfg.determinisation {
            Determinisation::AllOutcomes => useful.collect(),
            Determinisation::MostLikely => useful
                .fold(None::<&crate::space::Branch>, |m, b| match m {
                    Some(m) if m.prob >= b.prob => Some(m),
                    _ => Some(b),
                })
                .into_iter()
                .collect(),
        };
        for b in chosen {
            let c = cfg.cost.of(b.prob);
            out.push((a.clone(), b.prob, b.next, c));
        }
        if space.len() >= cfg.max_states {
            break;
        }
    }
    Ok(out)
}

/// The `(depth, cost)` pairs a state was reached with that no other pair
/// beats in both.
#[derive(Default)]
struct Front(Vec<(u32, f64)>);

impl Front {
    /// Is `(d, g)` beaten (or matched) by a pair already kept?
    fn dominated(&self, d: u32, g: f64) -> bool {
        self.0.iter().any(|&(d2, g2)| d2 <= d && g2 <= g + 1e-12)
    }
    /// Keep `(d, g)`, dropping the pairs it beats.
    fn insert(&mut self, d: u32, g: f64) {
        self.0.retain(|&(d2, g2)| !(d <= d2 && g <= g2 + 1e-12));
        self.0.push((d, g));
    }
}

/// Search from `start` to a goal state in at most `cfg.max_depth` steps. A
/// state is searched again only when reached with fewer steps or at a
/// lower cost than every time before (with a bounded depth, a state reached
/// late may be useless where the same state reached early is not).
pub fn search(
    space: &mut Space<'_, '_>,
    relaxed: &mut Relaxed<'_>,
    start: NodeId,
    cfg: &SearchConfig,
    clock: &Clock,
) -> Result<(Found, usize), PlanError> {
    type Key = (NodeId, u32);
    let bounded = cfg.max_depth != usize::MAX;
    let depth_of = |d: u32| if bounded { d } else { 0 };
    let mut seen: HashMap<NodeId, Front> = HashMap::new();
    let mut parent: HashMap<Key, (Key, GroundAtom, f64)> = HashMap::new();
    let mut h_cache: HashMap<NodeId, f64> = HashMap::new();
    let mut heap = BinaryHeap::new();
    let mut order = 0u64;
    let h0 = relaxed.value(space, start);
    if !h0.is_finite() {
        return Ok((Found::Exhausted, 0));
    }
    h_cache.insert(start, h0);
    let f = |g: f64, h: f64| match cfg.search {
        Search::Greedy => h,
        Search::AStar { weight } => g + weight * h,
    };
    seen.entry(start).or_default().insert(0, 0.0);
    heap.push(Entry {
        f: f(0.0, h0),
        h: h0,
        order,
        node: start,
        depth: 0,
        g: 0.0,
    });
    let mut expanded = 0;
    let mut closed: HashMap<NodeId, Front> = HashMap::new();
    while let Some(e) = heap.pop() {
        let k = (e.node, depth_of(e.depth));
        let c = closed.entry(e.node).or_default();
        if c.dominated(depth_of(e.depth), e.g) {
            continue;
        }
        c.insert(depth_of(e.depth), e.g);
        if space.goal(e.node) {
            let mut steps = Vec::new();
            let mut at = k;
            while let Some((p, a, prob)) = parent.get(&at) {
                steps.push(PlanStep {
                    action: a.clone(),
                    prob: *prob,
                    next: at.0,
                });
                at = *p;
            }
            steps.reverse();
            return Ok((Found::Plan(steps), expanded));
        }
        if e.depth as usize >= cfg.max_depth {
            continue;
        }
        if expanded >= cfg.max_nodes || space.len() >= cfg.max_states {
            return Ok((Found::Budget, expanded));
        }
        if expanded.is_multiple_of(16) && clock.expired() {
            return Ok((Found::TimeLimit, expanded));
        }
        expanded += 1;
        // A cut-short expansion is pushed as far as it went; the next
        // expansion stops at the budget (a goal among these states is
        // still found first).
        for (a, prob, next, c) in successors(space, e.node, cfg)? {
            let (g, d) = (e.g + c, depth_of(e.depth + 1));
            if seen.get(&next).is_some_and(|fr| fr.dominated(d, g)) {
                continue;
            }
            let h = match h_cache.get(&next) {
                Some(&h) => h,
                None => {
                    let h = relaxed.value(space, next);
                    h_cache.insert(next, h);
                    // Most generated states are never expanded: keep only
                    // their facts (the heuristic reads nothing else).
                    space.release(next);
                    h
                }
            };
            if !h.is_finite() {
                continue;
            }
            seen.entry(next).or_default().insert(d, g);
            parent.insert((next, d), (k, a, prob));
            order += 1;
            heap.push(Entry {
                f: f(g, h),
                h,
                order,
                node: next,
                depth: e.depth + 1,
                g,
            });
        }
    }
    Ok((Found::Exhausted, expanded))
}

#[cfg(test)]
mod tests {
    use super::Search;

    #[test]
    fn a_search_reads_back_what_it_prints() {
        for s in [
            Search::Greedy,
            Search::AStar { weight: 1.0 },
            Search::AStar { weight: 0.0 },
            Search::AStar { weight: 2.5 },
        ] {
            assert_eq!(s.to_string().parse::<Search>(), Ok(s));
        }
        assert_eq!("astar".parse(), Ok(Search::AStar { weight: 1.0 }));
        for bad in [
            "bfs",
            "astar:",
            "astar:-1",
            "astar:inf",
            "astar:x",
            "greedy:2",
            "",
        ] {
            assert!(bad.parse::<Search>().is_err(), "{bad}");
        }
    }
}
