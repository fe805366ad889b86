//! `relkin.plan`: planning with a rule set (relkin-plan), as `relkin plan`.

use crate::errors::value_error;
use crate::rules::RuleSet;
use crate::vocab::{Vocabulary, ground_literals};
use pyo3::prelude::*;
use relkin_engine::io::Goal;
use relkin_plan::replan::Search;
use relkin_plan::{
    Budget, BudgetError, Domain, NoiseModel, Objective, PlannerKind, Request, Semantics, Step,
    show_step,
};
use relkin_rules::options;

/// What a planning call returned: the plan (actions in the native syntax,
/// `wait` for a no-op), the action to execute now, the planner's estimate,
/// the exact value and goal probability of what it returned, why it
/// stopped and what it cost.
#[pyclass(module = "relkin", frozen, get_all)]
pub struct PlanReport {
    /// The planner's name.
    pub planner: String,
    /// The plan's steps.
    pub plan: Vec<String>,
    /// The action to execute now (None: wait).
    pub first_action: Option<String>,
    /// The planner's estimate of the expected discounted reward.
    pub value: f64,
    /// Its estimate of the goal probability, if any.
    pub goal_probability: Option<f64>,
    /// The estimate's standard error, if a sample mean.
    pub std_error: Option<f64>,
    /// The exact value of the returned plan or policy.
    pub exact_value: Option<f64>,
    /// Its exact goal probability.
    pub exact_goal_probability: Option<f64>,
    /// `budget`, `time_limit`, `solved`, `exhausted`, `goal_holds`,
    /// `no_plan` or `reused`.
    pub stop_reason: String,
    /// Samples, episodes or nodes used.
    pub work: usize,
    /// States generated.
    pub states: usize,
    /// Planning time in seconds.
    pub seconds: f64,
}

#[pymethods]
impl PlanReport {
    fn __repr__(&self) -> String {
        format!(
            "<relkin.PlanReport {}: [{}], value {:.4}, stop {}>",
            self.planner,
            self.plan.join(" "),
            self.value,
            self.stop_reason
        )
    }
}

/// Plan from `state` towards `goal` (literals that must all hold, e.g.
/// `"on(a, b), -clear(b)"`; None: only the rules' outcome rewards count)
/// with the rules, as `relkin plan` does. `planner` is one of `prada`,
/// `aprada`, `uct`, `replan`, `expectimax`; `samples` PRADA's sequences,
/// UCT's episodes or the replanner's estimate runs; `noise` one of
/// `no-change`, `fail`, `renormalise`; `objective` `absorbing` or
/// `cumulative`. With `planner="replan"`, `search` is its search (`astar`,
/// the default; `astar:W`, weighted A*; `greedy`; `anytime`: greedy's first
/// plan, then A* within the same budget for a cheaper one) and `max_nodes`
/// its expanded states per search (default 10000). `actions` (strings,
/// tuples or pddlgym Literals) are the actions the planner chooses among,
/// e.g. a PDDL problem's `PddlDomain.ground_actions(path)` (None: every
/// grounding of the rules). Runs with the interpreter released.
#[pyfunction]
#[pyo3(
    signature = (vocab, rules, state, goal = None, *, planner = None, horizon = 4, samples = None,
                 time_limit = None, seed = 1, discount = 0.95, noise = None, kappa = 1.0,
                 objective = None, outcome_rewards = true, search = None, max_nodes = None,
                 actions = None),
    text_signature = "(vocab, rules, state, goal=None, *, planner='prada', horizon=4, samples=None, time_limit=None, seed=1, discount=0.95, noise='no-change', kappa=1.0, objective='absorbing', outcome_rewards=True, search=None, max_nodes=None, actions=None)"
)]
#[allow(clippy::too_many_arguments)]
pub fn plan(
    py: Python<'_>,
    vocab: Py<Vocabulary>,
    rules: &RuleSet,
    state: &Bound<'_, PyAny>,
    goal: Option<&Bound<'_, PyAny>>,
    planner: Option<String>,
    horizon: usize,
    samples: Option<usize>,
    time_limit: Option<f64>,
    seed: u64,
    discount: f64,
    noise: Option<String>,
    kappa: f64,
    objective: Option<String>,
    outcome_rewards: bool,
    search: Option<String>,
    max_nodes: Option<usize>,
    actions: Option<&Bound<'_, PyAny>>,
) -> PyResult<PlanReport> {
    if !rules.vocab.is(&vocab) {
        return Err(value_error("the rules belong to another vocabulary"));
    }
    if horizon == 0 {
        return Err(value_error("horizon must be at least 1"));
    }
    let name = planner.as_deref().unwrap_or("prada");
    let kind = PlannerKind::from_name(name).ok_or_else(|| {
        value_error(format!(
            "planner must be one of prada, aprada, uct, replan, expectimax, got {name:?}"
        ))
    })?;
    let noise = match noise.as_deref().unwrap_or("no-change") {
        "no-change" => NoiseModel::NoChange { kappa },
        "fail" => NoiseModel::Fail,
        "renormalise" => NoiseModel::Renormalise,
        other => {
            return Err(value_error(format!(
                "noise must be no-change, fail or renormalise, got {other:?}"
            )));
        }
    };
    let objective = match objective.as_deref().unwrap_or("absorbing") {
        "absorbing" => Objective::Absorbing,
        "cumulative" => Objective::Cumulative,
        other => {
            return Err(value_error(format!(
                "objective must be absorbing or cumulative, got {other:?}"
            )));
        }
    };
    let search = match search {
        None => None,
        Some(s) => Some(
            s.parse::<Search>()
                .map_err(|e| value_error(format!("search: {e}")))?,
        ),
    };
    let limit = options::time_limit(time_limit).map_err(value_error)?;
    let budget = Budget {
        samples,
        max_nodes,
        time_limit: limit,
        search,
    };
    budget.check(kind).map_err(|e| {
        value_error(match e {
            BudgetError::NotReplanner => {
                "search and max_nodes are the replanner's: use them with planner=\"replan\""
            }
            BudgetError::NoNodes => "max_nodes must be at least 1",
        })
    })?;
    let goal = match goal {
        None => None,
        Some(g) => {
            let mut v = vocab.get().write();
            Some(Goal::All(ground_literals(py, &mut v, g)?))
        }
    };
    let facts = {
        let mut v = vocab.get().write();
        crate::vocab::facts(py, &mut v, &vocab, state, crate::vocab::Unknown::Refuse)?
    };
    let allowed = match actions {
        None => None,
        Some(xs) => {
            let mut v = vocab.get().write();
            let mut out = Vec::new();
            for x in xs.try_iter()? {
                out.push(crate::vocab::action(
                    py,
                    &mut v,
                    &x?,
                    crate::vocab::Unknown::Refuse,
                )?);
            }
            Some(out)
        }
    };
    let v = vocab.get().read().clone();
    let r = rules.inner.clone();
    let sem = Semantics {
        noise,
        discount,
        objective,
        outcome_rewards,
    };
    let report = py.detach(|| {
        let mut domain = Domain::new(&v, &r, goal.as_ref(), sem)?;
        if let Some(a) = allowed {
            domain = domain.with_actions(a);
        }
        let mut p = kind.build(budget);
        p.plan(&domain, &Request::new(&facts, horizon, seed))
    });
    let report = report.map_err(value_error)?;
    Ok(PlanReport {
        planner: report.planner.to_string(),
        plan: report.plan.iter().map(|s| show_step(&v, s)).collect(),
        first_action: report
            .first_action
            .as_ref()
            .map(|a| show_step(&v, &Step::Act(a.clone()))),
        value: report.estimate.value,
        goal_probability: report.estimate.goal_probability,
        std_error: report.estimate.std_error,
        exact_value: report.exact.map(|e| e.value),
        exact_goal_probability: report.exact.and_then(|e| e.goal_probability),
        stop_reason: report.stop.name().to_string(),
        work: report.work,
        states: report.states,
        seconds: report.seconds,
    })
}
