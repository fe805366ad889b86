//! The planners by name ([`PlannerKind`]), built with their defaults and a
//! [`Budget`]: the one way the command line (`relkin plan --planner`), the
//! Python package (`relkin.plan(planner=…)`), the planning agents
//! (relkin-agents) and the lab choose a planner.

use crate::replan::Search;
use crate::{APrada, Expectimax, Planner, Prada, Replan, ReplanConfig, Uct};
use std::time::Duration;

/// One of the planners.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum PlannerKind {
    /// [`Prada`]: sampled action sequences scored by the factored frontier.
    Prada,
    /// [`APrada`]: PRADA, then action deletion.
    APrada,
    /// [`Uct`]: Monte-Carlo tree search keyed by state and depth.
    Uct,
    /// [`Replan`]: determinised replanning (A* with `h_FF` over the
    /// all-outcomes operators, PRADA when the search finds nothing). The
    /// default: on the chain task it had the highest success of the four
    /// budgeted planners on both measured seeds, at a few milliseconds per
    /// call like PRADA and a fifteenth of UCT's time or less
    /// (docs/experiments.md §10).
    #[default]
    Replan,
    /// [`Expectimax`]: the exact optimum (exponential in the horizon).
    Expectimax,
}

/// What a planner may spend per call. Each planner reads the fields that
/// apply to it; `None` everywhere is the planner's own default.
///
/// ```
/// use relkin_plan::{Budget, PlannerKind};
/// let b = Budget { samples: Some(50), ..Budget::default() };
/// assert_eq!(PlannerKind::Prada.build(b).name(), "prada");
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Budget {
    /// Samples: PRADA's and A-PRADA's sequences (default 2000), UCT's
    /// episodes (10000), the replanner's estimate runs (200); not used by
    /// expectimax. `relkin plan --samples`.
    pub samples: Option<usize>,
    /// The replanner's expanded states per search (its `max_nodes`); not
    /// used by the others. The planning agents' budget.
    pub max_nodes: Option<usize>,
    /// A time limit per call (also for the replanner's PRADA fallback).
    /// With one, a planner's answer depends on the machine.
    pub time_limit: Option<Duration>,
    /// The replanner's search (default A* with weight 1, see
    /// [`ReplanConfig`]); not used by the others. `relkin plan --search`.
    pub search: Option<Search>,
}

/// Why a [`Budget`] does not fit a planner ([`Budget::check`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BudgetError {
    /// `search` or `max_nodes` is set, and the planner is not the replanner.
    NotReplanner,
    /// `max_nodes` is 0: no search could expand a state.
    NoNodes,
}

impl Budget {
    /// Whether every field set applies to `kind` and is usable: the one
    /// check of the command line and the Python package, each of which
    /// words the error with its own names of the fields.
    ///
    /// ```
    /// use relkin_plan::{Budget, BudgetError, PlannerKind};
    /// let b = Budget { max_nodes: Some(0), ..Budget::default() };
    /// assert_eq!(b.check(PlannerKind::Replan), Err(BudgetError::NoNodes));
    /// assert_eq!(b.check(PlannerKind::Uct), Err(BudgetError::NotReplanner));
    /// ```
    pub fn check(&self, kind: PlannerKind) -> Result<(), BudgetError> {
        if kind != PlannerKind::Replan && (self.search.is_some() || self.max_nodes.is_some()) {
            return Err(BudgetError::NotReplanner);
        }
        if self.max_nodes == Some(0) {
            return Err(BudgetError::NoNodes);
        }
        Ok(())
    }
}

impl PlannerKind {
    /// Every kind, in the order the documentation lists them.
    pub const ALL: [PlannerKind; 5] = [
        PlannerKind::Prada,
        PlannerKind::APrada,
        PlannerKind::Uct,
        PlannerKind::Replan,
        PlannerKind::Expectimax,
    ];

    /// The planners whose cost per call a [`Budget`] bounds, fit to be
    /// called at every step of an episode: all but expectimax (exponential
    /// in the horizon). The planning agents' and the lab's choices.
    pub const BUDGETED: [PlannerKind; 4] = [
        PlannerKind::Prada,
        PlannerKind::APrada,
        PlannerKind::Uct,
        PlannerKind::Replan,
    ];

    /// The name (`prada`, `aprada`, `uct`, `replan`, `expectimax`).
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Prada => "prada",
            PlannerKind::APrada => "aprada",
            PlannerKind::Uct => "uct",
            PlannerKind::Replan => "replan",
            PlannerKind::Expectimax => "expectimax",
        }
    }

    /// One line on what the planner does (the command line's help).
    pub fn summary(self) -> &'static str {
        match self {
            PlannerKind::Prada => "PRADA: sampled action sequences scored by the factored frontier",
            PlannerKind::APrada => "A-PRADA: PRADA, then action deletion",
            PlannerKind::Uct => "UCT: Monte-Carlo tree search keyed by state and depth",
            PlannerKind::Replan => {
                "Determinised replanning (A* with h_FF in the all-outcomes determinisation)"
            }
            PlannerKind::Expectimax => "Expectimax: the exact optimum (exponential in the horizon)",
        }
    }

    /// The kind with this name.
    pub fn from_name(name: &str) -> Option<PlannerKind> {
        PlannerKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The planner with its defaults and `budget`.
    ///
    /// ```
    /// use relkin_plan::{Budget, PlannerKind};
    /// for k in PlannerKind::ALL {
    ///     let b = Budget { samples: Some(10), max_nodes: Some(100), ..Budget::default() };
    ///     assert_eq!(k.build(b).name(), k.name());
    ///     assert_eq!(PlannerKind::from_name(k.name()), Some(k));
    /// }
    /// ```
    pub fn build(self, budget: Budget) -> Box<dyn Planner + Send> {
        match self {
            PlannerKind::Prada => Box::new(prada(budget)),
            PlannerKind::APrada => Box::new(APrada {
                prada: prada(budget),
            }),
            PlannerKind::Uct => Box::new(Uct {
                episodes: budget.samples.unwrap_or(Uct::default().episodes),
                time_limit: budget.time_limit,
                ..Uct::default()
            }),
            PlannerKind::Replan => Box::new(Replan::new(replan(budget))),
            PlannerKind::Expectimax => Box::new(Expectimax {
                time_limit: budget.time_limit,
                ..Expectimax::default()
            }),
        }
    }
}

/// PRADA with `budget`.
fn prada(budget: Budget) -> Prada {
    Prada {
        samples: budget.samples.unwrap_or(Prada::default().samples),
        time_limit: budget.time_limit,
        ..Prada::default()
    }
}

/// The replanner's configuration with `budget`.
fn replan(budget: Budget) -> ReplanConfig {
    let d = ReplanConfig::default();
    ReplanConfig {
        estimate_runs: budget.samples.unwrap_or(d.estimate_runs),
        max_nodes: budget.max_nodes.unwrap_or(d.max_nodes),
        search: budget.search.unwrap_or(d.search),
        time_limit: budget.time_limit,
        fallback: d.fallback.map(|p| Prada {
            time_limit: budget.time_limit,
            ..p
        }),
        ..d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_budget_reaches_the_fields_it_names() {
        let limit = Some(Duration::from_secs(3));
        let greedy = Some(Search::Greedy);
        let b = Budget {
            samples: Some(7),
            max_nodes: Some(11),
            time_limit: limit,
            search: greedy,
        };
        let r = replan(b);
        assert_eq!((r.estimate_runs, r.max_nodes, r.time_limit), (7, 11, limit));
        assert_eq!(Some(r.search), greedy);
        assert_eq!(r.fallback.map(|p| p.time_limit), Some(limit));
        let p = prada(b);
        assert_eq!((p.samples, p.time_limit), (7, limit));
        // None: the defaults.
        let d = ReplanConfig::default();
        let r = replan(Budget::default());
        assert_eq!(
            (r.estimate_runs, r.max_nodes, r.search),
            (d.estimate_runs, d.max_nodes, d.search)
        );
        assert_eq!(prada(Budget::default()).samples, Prada::default().samples);
        // BUDGETED is ALL without expectimax; the default is the replanner.
        assert_eq!(
            PlannerKind::BUDGETED.to_vec(),
            PlannerKind::ALL
                .into_iter()
                .filter(|&k| k != PlannerKind::Expectimax)
                .collect::<Vec<_>>()
        );
        assert_eq!(PlannerKind::default(), PlannerKind::Replan);
    }
}
