//! Determinised replanning (FF-Replan, Yoon, Fern & Givan 2007): plan in a
//! deterministic version of the rules with a heuristic forward search,
//! execute the plan's first action, and plan again only when the observed
//! state is not the one the plan predicted.
//!
//! The search ([`search`]) runs over concrete states, with the
//! [`heuristic`] computed on the rules grounded over the start state's
//! objects. When the search finds no plan, the replanner can fall back to
//! PRADA ([`ReplanConfig::fallback`]).
//!
//! The replanner's estimate of what it returns — the replanning policy, not
//! just the current plan — is the mean of [`ReplanConfig::estimate_runs`]
//! seeded simulations of that policy in the model; the exact evaluation
//! enumerates the same policy's outcome tree. Calls that skip the exact
//! evaluation (online use) skip the simulations too and estimate the
//! determinised plan's own value (its outcomes' probability, discounted).

pub mod heuristic;
pub mod search;

pub use heuristic::Heuristic;
pub use search::{Cost, Determinisation, Found, PlanStep, STEP_COST, Search, SearchConfig};

use crate::domain::{Domain, Step};
use crate::error::PlanError;
use crate::ground::Grounding;
use crate::policy::Policy;
use crate::prada::Prada;
use crate::report::{Clock, Estimate, Outcome, PlanReport, Planner, Request, StopReason, finish};
use crate::space::{NodeId, Space};
use hashbrown::HashMap;
use heuristic::Relaxed;
use relkin_engine::{Fact, GroundAtom};
use std::cell::RefCell;
use std::rc::Rc;
use std::sync::Arc;
use std::time::Duration;

/// The determinised replanner: its configuration and the plan it is
/// executing.
#[derive(Clone, Debug, Default)]
pub struct Replan {
    /// The configuration.
    pub config: ReplanConfig,
    /// The plan being executed: its remaining steps, each with the primitive
    /// facts of the state it is expected to lead to, and the state expected
    /// now.
    memory: Option<Memory>,
}

/// The replanner's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplanConfig {
    /// How outcomes become operators.
    pub determinisation: Determinisation,
    /// The heuristic.
    pub heuristic: Heuristic,
    /// The search algorithm.
    pub search: Search,
    /// Step costs.
    pub cost: Cost,
    /// Expanded states per search.
    pub max_nodes: usize,
    /// States held per call (every search of the call and the estimate
    /// share one space): a search stops with [`Found::Budget`] once the
    /// space holds this many, which bounds the call's memory and time.
    pub max_states: usize,
    /// Search only for plans that fit in the steps left of the horizon
    /// (otherwise for any plan; its exact value still counts the horizon).
    pub within_horizon: bool,
    /// Time limit per call (searches, fallback and estimate).
    pub time_limit: Option<Duration>,
    /// Simulated runs of the replanning policy for the estimate.
    pub estimate_runs: usize,
    /// Run PRADA (with these settings) when the search finds no plan.
    pub fallback: Option<Prada>,
}

/// The plan being executed between calls (`Arc`, not `Rc`, so that a
/// replanner can live in an agent that moves between threads).
#[derive(Clone, Debug, PartialEq)]
struct Memory {
    expected: Arc<[Fact]>,
    rest: Vec<(GroundAtom, Arc<[Fact]>)>,
}

impl Default for ReplanConfig {
    /// All-outcomes determinisation, `−ln p` costs and A* (weight 1) with
    /// `h_FF`: the most likely plan, if the heuristic does not mislead;
    /// 10,000 expansions and 50,000 states held, plans within the horizon, 200 estimate runs, PRADA
    /// as the fallback.
    fn default() -> Self {
        ReplanConfig {
            determinisation: Determinisation::AllOutcomes,
            heuristic: Heuristic::FF,
            search: Search::AStar { weight: 1.0 },
            cost: Cost::NegLogProb,
            max_nodes: 10_000,
            max_states: 50_000,
            within_horizon: true,
            time_limit: None,
            estimate_runs: 200,
            fallback: Some(Prada::default()),
        }
    }
}

/// The plans found so far in one call, by start state and depth bound
/// (searches are deterministic, so one per pair suffices).
type Plans = HashMap<(NodeId, usize), Rc<[PlanStep]>>;

struct Shared<'g> {
    relaxed: Relaxed<'g>,
    plans: Plans,
    fallback: HashMap<(NodeId, usize), Step>,
    /// How the first search ended.
    first: Option<(Found, usize)>,
}

/// The replanning policy: follow the current plan while the observed states
/// are the predicted ones, replan otherwise.
#[derive(Clone)]
struct ReplanPolicy<'c, 'g> {
    cfg: &'c ReplanConfig,
    clock: &'c Clock,
    seed: u64,
    horizon: usize,
    shared: Rc<RefCell<Shared<'g>>>,
    plan: Rc<[PlanStep]>,
    pos: usize,
    expected: Option<NodeId>,
}

impl ReplanPolicy<'_, '_> {
    fn config(&self, t: usize) -> SearchConfig {
        SearchConfig {
            determinisation: self.cfg.determinisation,
            cost: self.cfg.cost,
            search: self.cfg.search,
            max_nodes: self.cfg.max_nodes,
            max_states: self.cfg.max_states,
            max_depth: if self.cfg.within_horizon {
                self.horizon.saturating_sub(t)
            } else {
                usize::MAX
            },
        }
    }

    /// The plan from `node` at step `t` (searched once per node and steps
    /// left).
    fn plan_from(
        &self,
        space: &mut Space<'_, '_>,
        node: NodeId,
        t: usize,
    ) -> Result<Rc<[PlanStep]>, PlanError> {
        let cfg = self.config(t);
        let mut sh = self.shared.borrow_mut();
        if let Some(p) = sh.plans.get(&(node, cfg.max_depth)) {
            return Ok(p.clone());
        }
        let (found, n) = search::search(space, &mut sh.relaxed, node, &cfg, self.clock)?;
        let plan: Rc<[PlanStep]> = match &found {
            Found::Plan(p) => p.clone().into(),
            _ => Rc::from(Vec::new()),
        };
        if sh.first.is_none() {
            sh.first = Some((found, n));
        }
        sh.plans.insert((node, cfg.max_depth), plan.clone());
        Ok(plan)
    }

    fn fallback(
        &self,
        space: &mut Space<'_, '_>,
        node: NodeId,
        t: usize,
    ) -> Result<Step, PlanError> {
        let Some(p) = &self.cfg.fallback else {
            return Ok(Step::Noop);
        };
        if let Some(s) = self.shared.borrow().fallback.get(&(node, t)) {
            return Ok(s.clone());
        }
        let facts = space.primitives(node);
        let req = Request {
            start: &facts,
            horizon: self.horizon.saturating_sub(t).max(1),
            seed: self.seed,
            evaluation: None,
        };
        let r = p.clone().plan(space.domain(), &req)?;
        let s = r.first_action.map_or(Step::Noop, Step::Act);
        self.shared
            .borrow_mut()
            .fallback
            .insert((node, t), s.clone());
        Ok(s)
    }
}

impl Policy for ReplanPolicy<'_, '_> {
    fn act(
        &mut self,
        space: &mut Space<'_, '_>,
        node: NodeId,
        t: usize,
    ) -> Result<Step, PlanError> {
        if self.expected != Some(node) || self.pos >= self.plan.len() {
            self.plan = self.plan_from(space, node, t)?;
            self.pos = 0;
        }
        match self.plan.get(self.pos) {
            Some(s) => {
                self.pos += 1;
                self.expected = Some(s.next);
                Ok(Step::Act(s.action.clone()))
            }
            None => {
                self.expected = None;
                if space.goal(node) {
                    Ok(Step::Noop)
                } else {
                    self.fallback(space, node, t)
                }
            }
        }
    }
}

impl Replan {
    /// A replanner with this configuration.
    pub fn new(config: ReplanConfig) -> Replan {
        Replan {
            config,
            memory: None,
        }
    }

    /// Forget the plan being executed.
    pub fn forget(&mut self) {
        self.memory = None;
    }
}

impl Planner for Replan {
    fn name(&self) -> &'static str {
        "replan"
    }

    fn reset(&mut self) {
        self.forget();
    }

    fn plan(
        &mut self,
        domain: &Domain<'_>,
        request: &Request<'_>,
    ) -> Result<PlanReport, PlanError> {
        if !domain.reward().has_goal() {
            return Err(PlanError::unsupported(
                "replan",
                "determinised replanning needs a goal conjunction",
            ));
        }
        let cfg = &self.config;
        if let Search::AStar { weight } = cfg.search
            && !(weight.is_finite() && weight >= 0.0)
        {
            return Err(PlanError::parameter("the A* weight must be >= 0"));
        }
        let clock = Clock::start(cfg.time_limit);
        let mut space = Space::new(domain).lazy();
        let start = space.add(request.start)?;
        let grounding = Grounding::new(domain, space.view(start));
        let all = cfg.determinisation == Determinisation::AllOutcomes;
        let relaxed = Relaxed::new(&grounding, cfg.heuristic, all, cfg.cost == Cost::NegLogProb);
        let shared = Rc::new(RefCell::new(Shared {
            relaxed,
            plans: HashMap::new(),
            fallback: HashMap::new(),
            first: None,
        }));
        let depth0 = if cfg.within_horizon {
            request.horizon
        } else {
            usize::MAX
        };
        // Continue the current plan if the last outcome was the predicted one
        // and the plan still holds under these rules (an agent's model may
        // have changed): every action explained where it is taken, every
        // predicted state one of its outcomes.
        let mut reused = false;
        let mut initial: Rc<[PlanStep]> = Rc::from(Vec::new());
        if let Some(m) = &self.memory
            && m.expected.iter().eq(space.primitive_facts(start))
            && !m.rest.is_empty()
            && (!cfg.within_horizon || m.rest.len() <= request.horizon)
            && let Some(steps) = replay(&mut space, start, &m.rest)?
        {
            initial = steps.into();
            shared
                .borrow_mut()
                .plans
                .insert((start, depth0), initial.clone());
            reused = true;
        }
        let policy = ReplanPolicy {
            cfg,
            clock: &clock,
            seed: request.seed,
            horizon: request.horizon,
            shared: shared.clone(),
            plan: initial,
            pos: 0,
            expected: None,
        };
        let goal_now = domain.absorbing() && space.goal(start);
        let first = if goal_now {
            Step::Noop
        } else {
            policy.clone().act(&mut space, start, 0)?
        };
        let plan_steps: Rc<[PlanStep]> = shared
            .borrow()
            .plans
            .get(&(start, depth0))
            .cloned()
            .unwrap_or_else(|| Rc::from(Vec::new()));
        let (found, nodes) = shared
            .borrow()
            .first
            .clone()
            .unwrap_or((Found::Plan(plan_steps.to_vec()), 0));
        let stop = if goal_now {
            StopReason::GoalHolds
        } else if reused {
            StopReason::Reused
        } else {
            match found {
                Found::Plan(_) if first != Step::Noop => StopReason::Solved,
                Found::Plan(_) => StopReason::NoPlan,
                Found::Exhausted if first != Step::Noop => StopReason::Solved,
                Found::Exhausted => StopReason::Exhausted,
                Found::Budget => StopReason::Budget,
                Found::TimeLimit => StopReason::TimeLimit,
            }
        };
        let has_goal = domain.reward().has_goal();
        let estimate = if request.evaluation.is_some() && cfg.estimate_runs > 0 {
            let runs = crate::evaluate::simulate(
                &mut space,
                start,
                request.horizon,
                &policy,
                cfg.estimate_runs,
                request.seed ^ 0x5851_f42d_4c95_7f2d,
            )?;
            Estimate::of_runs(&runs, has_goal)
        } else {
            // Online calls: the determinised plan's own value.
            let p: f64 = plan_steps.iter().map(|s| s.prob).product();
            let reached = !plan_steps.is_empty() || space.goal(start);
            let g = if reached { p } else { 0.0 };
            let gamma = domain.semantics().discount;
            Estimate {
                value: g * gamma.powi(plan_steps.len() as i32),
                goal_probability: has_goal.then_some(g),
                std_error: None,
            }
        };
        // Remember the plan for the next call.
        let memory = remember(&space, &plan_steps, &first);
        let plan: Vec<Step> = if plan_steps.is_empty() {
            vec![first.clone()]
                .into_iter()
                .filter(|s| *s != Step::Noop)
                .collect()
        } else {
            plan_steps
                .iter()
                .map(|s| Step::Act(s.action.clone()))
                .collect()
        };
        let out = Outcome {
            plan,
            first,
            policy: policy.clone(),
            estimate,
            stop,
            work: nodes,
        };
        let report = finish("replan", &mut space, start, request, &clock, out);
        drop(policy);
        self.memory = memory;
        report
    }
}

/// The remembered steps from `start` as plan steps, if each action is still
/// explained where it is taken and still leads (by a non-noise outcome) to
/// the state it was expected to.
fn replay(
    space: &mut Space<'_, '_>,
    start: NodeId,
    rest: &[(GroundAtom, Arc<[Fact]>)],
) -> Result<Option<Vec<PlanStep>>, PlanError> {
    let mut steps = Vec::new();
    let mut node = start;
    for (a, facts) in rest {
        if !space.actions(node).contains(a) {
            return Ok(None);
        }
        let next = space.add(facts)?;
        let prob: f64 = space
            .step(node, &Step::Act(a.clone()))?
            .iter()
            .filter(|b| b.next == next && !b.noise)
            .map(|b| b.prob)
            .sum();
        if prob <= 0.0 {
            return Ok(None);
        }
        steps.push(PlanStep {
            action: a.clone(),
            prob,
            next,
        });
        node = next;
    }
    Ok(Some(steps))
}

/// What to remember of a plan whose first step is being executed.
fn remember(space: &Space<'_, '_>, plan: &[PlanStep], first: &Step) -> Option<Memory> {
    let (head, rest) = plan.split_first()?;
    if Step::Act(head.action.clone()) != *first {
        return None;
    }
    Some(Memory {
        expected: space.primitives(head.next).into(),
        rest: rest
            .iter()
            .map(|s| (s.action.clone(), space.primitives(s.next).into()))
            .collect(),
    })
}
