//! Forward search in a determinisation of the rules, over concrete states
//! (so an action's precondition is exactly "a non-default rule explains
//! it", checked in each state): greedy best-first, weighted A*, or both in
//! turn ([`Search::Anytime`]).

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

/// The search algorithm. Two are equal when their A* weights are equal bit
/// for bit (so that a search can key a configuration: `Eq` and `Hash`).
#[derive(Clone, Copy, Debug)]
pub enum Search {
    /// Greedy best-first: expand the state with the lowest heuristic value
    /// (ties: the first generated).
    Greedy,
    /// Weighted A*: expand the lowest `g + w·h`.
    AStar {
        /// The weight `w` of the heuristic.
        weight: f64,
    },
    /// Greedy best-first until it finds a plan, then A* (weight 1) with
    /// the expansions and states left of the same budget, for a plan
    /// cheaper than greedy's: a state is kept only if its cost so far is
    /// below the plan's (on `g` alone: `h_FF` overestimates, so `g + h`
    /// would prune cheaper plans). The cheaper plan found, else greedy's.
    Anytime,
}

impl Search {
    /// The variant and the weight's bits: what equality and hashing compare.
    fn key(self) -> (u8, u64) {
        match self {
            Search::Greedy => (0, 0),
            Search::AStar { weight } => (1, weight.to_bits()),
            Search::Anytime => (2, 0),
        }
    }
}

impl Default for Search {
    /// A* with weight 1, the replanner's default ([`ReplanConfig`](super::ReplanConfig)).
    fn default() -> Self {
        Search::AStar { weight: 1.0 }
    }
}

impl PartialEq for Search {
    fn eq(&self, other: &Self) -> bool {
        self.key() == other.key()
    }
}

impl Eq for Search {}

impl std::hash::Hash for Search {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.key().hash(state);
    }
}

impl std::fmt::Display for Search {
    /// `astar:W`, `greedy` or `anytime` (what its `FromStr` reads back).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Search::AStar { weight } => write!(f, "astar:{weight}"),
            Search::Greedy => f.write_str("greedy"),
            Search::Anytime => f.write_str("anytime"),
        }
    }
}

impl std::str::FromStr for Search {
    type Err = String;

    /// `astar` (weight 1), `astar:W` (W a finite number ≥ 0), `greedy` or
    /// `anytime`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.split_once(':') {
            None if s == "astar" => Ok(Search::AStar { weight: 1.0 }),
            None if s == "greedy" => Ok(Search::Greedy),
            None if s == "anytime" => Ok(Search::Anytime),
            Some(("astar", w)) => match w.parse::<f64>() {
                Ok(w) if w.is_finite() && w >= 0.0 => Ok(Search::AStar { weight: w }),
                _ => Err(format!("the A* weight `{w}` is not a number >= 0")),
            },
            _ => Err(format!("`{s}` is not astar, astar:W, greedy or anytime")),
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
/// late may be useless where the same state reached early is not). The
/// budgets (`cfg.max_nodes`, `cfg.max_states`, `clock`) hold for the whole
/// call, both passes of [`Search::Anytime`] together; the count returned is
/// the states expanded.
pub fn search(
    space: &mut Space<'_, '_>,
    relaxed: &mut Relaxed<'_>,
    start: NodeId,
    cfg: &SearchConfig,
    clock: &Clock,
) -> Result<(Found, usize), PlanError> {
    let mut work = Work::default();
    let mut pass = |order: Order, bound: f64, work: &mut Work| {
        best_first(space, relaxed, start, cfg, clock, order, bound, work)
    };
    let found = match cfg.search {
        Search::Greedy => pass(Order::Greedy, f64::INFINITY, &mut work)?,
        Search::AStar { weight } => pass(Order::AStar(weight), f64::INFINITY, &mut work)?,
        Search::Anytime => match pass(Order::Greedy, f64::INFINITY, &mut work)? {
            Found::Plan(first) if !first.is_empty() => {
                let bound = first.iter().map(|s| cfg.cost.of(s.prob)).sum();
                match pass(Order::AStar(1.0), bound, &mut work)? {
                    Found::Plan(cheaper) => Found::Plan(cheaper),
                    _ => Found::Plan(first),
                }
            }
            other => other,
        },
    };
    Ok((found, work.expanded))
}

/// What the passes of one search share: the expansions so far and the
/// heuristic values computed.
#[derive(Default)]
struct Work {
    expanded: usize,
    h: HashMap<NodeId, f64>,
}

/// The order in which one pass expands states.
#[derive(Clone, Copy)]
enum Order {
    /// Lowest `h`.
    Greedy,
    /// Lowest `g + w·h`.
    AStar(f64),
}

impl Order {
    fn f(self, g: f64, h: f64) -> f64 {
        match self {
            Order::Greedy => h,
            Order::AStar(w) => g + w * h,
        }
    }
}

/// One best-first pass in `order`, keeping only states reached at a cost
/// below `bound` (so with a finite bound, only plans cheaper than it), and
/// counting its expansions on `work.expanded` against `cfg.max_nodes`.
#[allow(clippy::too_many_arguments)]
fn best_first(
    space: &mut Space<'_, '_>,
    relaxed: &mut Relaxed<'_>,
    start: NodeId,
    cfg: &SearchConfig,
    clock: &Clock,
    order_by: Order,
    bound: f64,
    work: &mut Work,
) -> Result<Found, PlanError> {
    type Key = (NodeId, u32);
    let bounded = cfg.max_depth != usize::MAX;
    let depth_of = |d: u32| if bounded { d } else { 0 };
    // Equal costs summed along another path may differ in the last bits.
    let below = |g: f64| g + 1e-12 < bound;
    let mut seen: HashMap<NodeId, Front> = HashMap::new();
    let mut parent: HashMap<Key, (Key, GroundAtom, f64)> = HashMap::new();
    let h_cache = &mut work.h;
    let mut heap = BinaryHeap::new();
    let mut order = 0u64;
    let h0 = match h_cache.get(&start) {
        Some(&h) => h,
        None => relaxed.value(space, start),
    };
    if !h0.is_finite() || !below(0.0) {
        return Ok(Found::Exhausted);
    }
    h_cache.insert(start, h0);
    let f = |g: f64, h: f64| order_by.f(g, h);
    seen.entry(start).or_default().insert(0, 0.0);
    heap.push(Entry {
        f: f(0.0, h0),
        h: h0,
        order,
        node: start,
        depth: 0,
        g: 0.0,
    });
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
            return Ok(Found::Plan(steps));
        }
        if e.depth as usize >= cfg.max_depth {
            continue;
        }
        if work.expanded >= cfg.max_nodes || space.len() >= cfg.max_states {
            return Ok(Found::Budget);
        }
        if work.expanded.is_multiple_of(16) && clock.expired() {
            return Ok(Found::TimeLimit);
        }
        work.expanded += 1;
        // A cut-short expansion is pushed as far as it went; the next
        // expansion stops at the budget (a goal among these states is
        // still found first).
        for (a, prob, next, c) in successors(space, e.node, cfg)? {
            let (g, d) = (e.g + c, depth_of(e.depth + 1));
            if !below(g) || seen.get(&next).is_some_and(|fr| fr.dominated(d, g)) {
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
    Ok(Found::Exhausted)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Domain;
    use crate::ground::Grounding;
    use crate::replan::Heuristic;
    use crate::semantics::Semantics;
    use relkin_engine::io::{self, Syntax};

    #[test]
    fn a_search_reads_back_what_it_prints() {
        for s in [
            Search::Greedy,
            Search::AStar { weight: 1.0 },
            Search::AStar { weight: 0.0 },
            Search::AStar { weight: 2.5 },
            Search::Anytime,
        ] {
            assert_eq!(s.to_string().parse::<Search>(), Ok(s));
        }
        assert_eq!("astar".parse(), Ok(Search::AStar { weight: 1.0 }));
        assert_eq!("anytime".parse(), Ok(Search::Anytime));
        assert_eq!(Search::default(), crate::ReplanConfig::default().search);
        // Equality (and so hashing) tells the variants and weights apart.
        assert_ne!(Search::AStar { weight: 1.0 }, Search::AStar { weight: 2.0 });
        assert_ne!(Search::Greedy, Search::Anytime);
        let set: std::collections::HashSet<Search> = [
            Search::Greedy,
            Search::AStar { weight: 1.0 },
            Search::AStar { weight: 1.0 },
            Search::Anytime,
        ]
        .into_iter()
        .collect();
        assert_eq!(set.len(), 3);
        for bad in [
            "bfs",
            "astar:",
            "astar:-1",
            "astar:inf",
            "astar:x",
            "greedy:2",
            "anytime:1",
            "",
        ] {
            assert!(bad.parse::<Search>().is_err(), "{bad}");
        }
    }

    /// From 1, a jump reaches the goal 3 with p 0.3 (else the pit 4, where
    /// nothing applies: `h` is infinite there); two walks through 2 reach
    /// it with 0.975² ≈ 0.95 (tireworld's risky road against the safe one).
    const SYMBOLS: &str = "jump 1 action binary\nwalk 1 action binary\nat 1 primitive binary\nstart 1 primitive binary\nmid 1 primitive binary\ntarget 1 primitive binary\npit 1 primitive binary\n";
    const RULES: &str = "ACTION:\n  default()\nCONTEXT:\n  --\nOUTCOMES:\n  1 <no-change>\n  0 <noise>\n\n\
        ACTION:\n  jump(X)\nCONTEXT:\n  at(X) start(X) target(Y) pit(Z)\nOUTCOMES:\n  0.3 -at(X) at(Y)\n  0.7 -at(X) at(Z)\n  0 <noise>\n\n\
        ACTION:\n  walk(X)\nCONTEXT:\n  at(X) start(X) mid(Y) pit(Z)\nOUTCOMES:\n  0.975 -at(X) at(Y)\n  0.025 -at(X) at(Z)\n  0 <noise>\n\n\
        ACTION:\n  walk(X)\nCONTEXT:\n  at(X) mid(X) target(Y) pit(Z)\nOUTCOMES:\n  0.975 -at(X) at(Y)\n  0.025 -at(X) at(Z)\n  0 <noise>\n";

    /// The plan `search` finds from 1, as action names, and the states it
    /// expanded.
    fn plan(search: Search, max_nodes: usize) -> (Option<Vec<String>>, usize) {
        let mut vocab = io::read_symbols(SYMBOLS, Syntax::LibPrada, None).unwrap();
        let rules =
            relkin_rules::io::read_rules(RULES, Syntax::LibPrada, &mut vocab, None).unwrap();
        let state = "at(1) start(1) mid(2) target(3) pit(4)";
        let start = io::read_state(state, Syntax::LibPrada, &mut vocab, None).unwrap();
        let goal = io::read_goal("1\nat(3)\n", Syntax::LibPrada, &mut vocab, None).unwrap();
        let d = Domain::new(&vocab, &rules, Some(&goal), Semantics::default()).unwrap();
        let mut space = Space::new(&d).lazy();
        let s0 = space.add(&start).unwrap();
        let g = Grounding::new(&d, space.view(s0));
        let mut relaxed = Relaxed::new(&g, Heuristic::FF, true, true);
        let cfg = SearchConfig {
            determinisation: Determinisation::AllOutcomes,
            cost: Cost::NegLogProb,
            search,
            max_nodes,
            max_states: 1_000,
            max_depth: usize::MAX,
        };
        let (found, n) =
            super::search(&mut space, &mut relaxed, s0, &cfg, &Clock::start(None)).unwrap();
        let names = match found {
            Found::Plan(p) => Some(
                p.iter()
                    .map(|s| vocab.symbol(s.action.symbol).name.clone())
                    .collect(),
            ),
            _ => None,
        };
        (names, n)
    }

    #[test]
    fn anytime_search_finds_the_cheaper_plan_greedy_misses() {
        let (jump, walk) = (vec!["jump".to_string()], vec!["walk".to_string(); 2]);
        // Greedy takes the first goal it generates: the jump (p 0.3).
        let (greedy, n_greedy) = plan(Search::Greedy, 100);
        assert_eq!(greedy.as_ref(), Some(&jump));
        // A* and the anytime search's second pass walk (p 0.95).
        assert_eq!(
            plan(Search::AStar { weight: 1.0 }, 100).0,
            Some(walk.clone())
        );
        let (anytime, n) = plan(Search::Anytime, 100);
        assert_eq!(anytime, Some(walk));
        assert!(n > n_greedy, "{n} vs {n_greedy}");
    }

    #[test]
    fn anytime_search_keeps_greedys_plan_when_the_budget_is_spent() {
        let (jump, walk) = (vec!["jump".to_string()], vec!["walk".to_string(); 2]);
        // One expansion: greedy's pass spends it and plans the jump; A*
        // alone stops at the budget before it reaches the goal.
        assert_eq!(plan(Search::AStar { weight: 1.0 }, 1), (None, 1));
        assert_eq!(plan(Search::Anytime, 1), (Some(jump.clone()), 1));
        // Two: enough for A* alone, not for A* after greedy's expansion
        // (the passes share the budget).
        assert_eq!(plan(Search::AStar { weight: 1.0 }, 2), (Some(walk), 2));
        assert_eq!(plan(Search::Anytime, 2), (Some(jump), 2));
    }
}
