//! The planners by name ([`PlannerKind`]), built with their defaults and a
//! budget, as the command line (`relkin plan --planner`) and the Python
//! package (`relkin.plan(planner=…)`) choose them.

use crate::{APrada, Expectimax, Planner, Prada, Replan, ReplanConfig, Uct};
use std::time::Duration;

/// One of the planners.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PlannerKind {
    /// [`Prada`]: sampled action sequences scored by the factored frontier.
    Prada,
    /// [`APrada`]: PRADA, then action deletion.
    APrada,
    /// [`Uct`]: Monte-Carlo tree search keyed by state and depth.
    Uct,
    /// [`Replan`]: determinised replanning.
    Replan,
    /// [`Expectimax`]: the exact optimum (exponential in the horizon).
    Expectimax,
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

    /// The kind with this name.
    pub fn from_name(name: &str) -> Option<PlannerKind> {
        PlannerKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The planner with its defaults, `samples` (PRADA's and A-PRADA's
    /// sequences, UCT's episodes, the replanner's estimate runs; not used by
    /// expectimax; `None`: the planner's default) and a time limit per call.
    ///
    /// ```
    /// use relkin_plan::PlannerKind;
    /// for k in PlannerKind::ALL {
    ///     assert_eq!(k.build(Some(10), None).name(), k.name());
    ///     assert_eq!(PlannerKind::from_name(k.name()), Some(k));
    /// }
    /// ```
    pub fn build(self, samples: Option<usize>, time_limit: Option<Duration>) -> Box<dyn Planner> {
        let prada = || Prada {
            samples: samples.unwrap_or(Prada::default().samples),
            time_limit,
            ..Prada::default()
        };
        match self {
            PlannerKind::Prada => Box::new(prada()),
            PlannerKind::APrada => Box::new(APrada { prada: prada() }),
            PlannerKind::Uct => Box::new(Uct {
                episodes: samples.unwrap_or(Uct::default().episodes),
                time_limit,
                ..Uct::default()
            }),
            PlannerKind::Replan => {
                let d = ReplanConfig::default();
                Box::new(Replan::new(ReplanConfig {
                    estimate_runs: samples.unwrap_or(d.estimate_runs),
                    time_limit,
                    ..d
                }))
            }
            PlannerKind::Expectimax => Box::new(Expectimax {
                time_limit,
                ..Expectimax::default()
            }),
        }
    }
}
