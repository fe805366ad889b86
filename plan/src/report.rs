//! The [`Planner`] trait, what a planning call is asked ([`Request`]) and
//! what it answers ([`PlanReport`]).

use crate::domain::{Domain, Step};
use crate::error::PlanError;
use crate::evaluate::{EvalConfig, Evaluation, evaluate};
use crate::policy::Policy;
use crate::space::{NodeId, Space};
use relkin_engine::{Fact, GroundAtom};
use std::time::{Duration, Instant};

/// One planning call.
#[derive(Clone, Copy, Debug)]
pub struct Request<'f> {
    /// The current state (its primitive facts count; derived facts are
    /// recomputed).
    pub start: &'f [Fact],
    /// The number of steps planned for.
    pub horizon: usize,
    /// The seed of every random choice of the call.
    pub seed: u64,
    /// Whether (and how) to evaluate the returned plan or policy exactly;
    /// `None` skips it (online use).
    pub evaluation: Option<EvalConfig>,
}

impl<'f> Request<'f> {
    /// A request with the default evaluation.
    pub fn new(start: &'f [Fact], horizon: usize, seed: u64) -> Request<'f> {
        Request {
            start,
            horizon,
            seed,
            evaluation: Some(EvalConfig::default()),
        }
    }

    /// The same request without exact evaluation.
    pub fn without_evaluation(mut self) -> Request<'f> {
        self.evaluation = None;
        self
    }
}

/// Why a planner stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StopReason {
    /// Its sample, episode or node budget was used up.
    Budget,
    /// The time limit was reached (results then depend on the machine).
    TimeLimit,
    /// The search finished: a plan was found, or the optimum computed.
    Solved,
    /// The search space was exhausted without reaching the goal.
    Exhausted,
    /// The goal already holds (absorbing objective): nothing to do.
    GoalHolds,
    /// Nothing found improves on waiting.
    NoPlan,
    /// The replanner continued its previous plan (the last outcome was the
    /// predicted one); no search was needed.
    Reused,
}

impl StopReason {
    /// A lower-case name (`budget`, `time_limit`, …).
    pub fn name(self) -> &'static str {
        match self {
            StopReason::Budget => "budget",
            StopReason::TimeLimit => "time_limit",
            StopReason::Solved => "solved",
            StopReason::Exhausted => "exhausted",
            StopReason::GoalHolds => "goal_holds",
            StopReason::NoPlan => "no_plan",
            StopReason::Reused => "reused",
        }
    }
}

/// A planner's own estimate of what it returns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Expected discounted reward.
    pub value: f64,
    /// Probability of reaching the goal within the horizon (`None` without
    /// a goal, or when the planner has no estimate of it).
    pub goal_probability: Option<f64>,
    /// The standard error of `value` when it is a sample mean (UCT, the
    /// replanner).
    pub std_error: Option<f64>,
}

impl Estimate {
    /// The estimate of simulated runs: their mean return, goal frequency
    /// (with a goal) and the return's standard error.
    pub fn of_runs(runs: &crate::evaluate::Runs, has_goal: bool) -> Estimate {
        Estimate {
            value: runs.value.mean(),
            goal_probability: has_goal.then_some(runs.goal.mean()),
            std_error: Some(runs.value.std_error()),
        }
    }
}

/// The answer of a planning call.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanReport {
    /// The planner's name.
    pub planner: &'static str,
    /// The plan: an action sequence for PRADA and the replanner, the steps
    /// along the most likely outcomes for UCT and expectimax (trailing waits
    /// dropped).
    pub plan: Vec<Step>,
    /// The action to execute now; always one that a non-default rule
    /// explains in the start state. `None`: wait.
    pub first_action: Option<GroundAtom>,
    /// The planner's estimate.
    pub estimate: Estimate,
    /// The exact value of what was returned (see [`mod@crate::evaluate`]),
    /// unless the request skipped it.
    pub exact: Option<Evaluation>,
    /// Why the planner stopped.
    pub stop: StopReason,
    /// Samples, episodes or search nodes used.
    pub work: usize,
    /// States interned.
    pub states: usize,
    /// Planning time (without the exact evaluation).
    pub seconds: f64,
    /// Time of the exact evaluation.
    pub eval_seconds: f64,
}

/// A planner: one type per algorithm, configured by its fields.
pub trait Planner {
    /// The planner's name (`prada`, `aprada`, `uct`, `replan`, `expectimax`).
    fn name(&self) -> &'static str;

    /// Plan from `request.start` with the rules of `domain`.
    fn plan(&mut self, domain: &Domain<'_>, request: &Request<'_>)
    -> Result<PlanReport, PlanError>;

    /// Forget state kept between calls (a new episode starts). Only the
    /// replanner keeps any (its current plan).
    fn reset(&mut self) {}
}

/// A time limit measured from its creation.
#[derive(Clone, Copy, Debug)]
pub struct Clock {
    start: Instant,
    limit: Option<Duration>,
}

impl Clock {
    /// Start a clock with an optional limit.
    pub fn start(limit: Option<Duration>) -> Clock {
        Clock {
            start: Instant::now(),
            limit,
        }
    }
    /// Is the limit reached?
    pub fn expired(&self) -> bool {
        self.limit.is_some_and(|l| self.start.elapsed() >= l)
    }
    /// Seconds since the start.
    pub fn seconds(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
}

/// What a planner hands to [`finish`].
pub(crate) struct Outcome<P> {
    pub plan: Vec<Step>,
    pub first: Step,
    pub policy: P,
    pub estimate: Estimate,
    pub stop: StopReason,
    pub work: usize,
}

/// Build the report: the first action (dropped, with [`StopReason::NoPlan`],
/// if no non-default rule explains it in the start state), the exact
/// evaluation of `policy` if requested, and the timings.
pub(crate) fn finish<P: Policy>(
    name: &'static str,
    space: &mut Space<'_, '_>,
    start: NodeId,
    request: &Request<'_>,
    clock: &Clock,
    out: Outcome<P>,
) -> Result<PlanReport, PlanError> {
    let seconds = clock.seconds();
    let mut stop = out.stop;
    let first_action = match out.first {
        Step::Act(a) if space.actions(start).contains(&a) => Some(a),
        Step::Act(_) => {
            stop = StopReason::NoPlan;
            None
        }
        Step::Noop => None,
    };
    let t = Instant::now();
    let exact = match &request.evaluation {
        Some(cfg) => Some(evaluate(space, start, request.horizon, &out.policy, cfg)?),
        None => None,
    };
    Ok(PlanReport {
        planner: name,
        plan: out.plan,
        first_action,
        estimate: out.estimate,
        exact,
        stop,
        work: out.work,
        states: space.len(),
        seconds,
        eval_seconds: t.elapsed().as_secs_f64(),
    })
}
