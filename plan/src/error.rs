//! Errors of the planning crate.

use relkin_engine::{StateError, VocabError};
use thiserror::Error;

/// Why planning could not start or continue. Bad input (a goal over an
/// action symbol, a negative discount, …) is reported before any search.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum PlanError {
    /// The goal is not a list of ground state literals.
    #[error("bad goal: {0}")]
    BadGoal(String),
    /// A parameter is out of range.
    #[error("bad parameter: {0}")]
    BadParameter(String),
    /// A state could not be built (facts inconsistent with the vocabulary).
    #[error("state: {0}")]
    State(#[from] StateError),
    /// The vocabulary's definitions could not be compiled.
    #[error("vocabulary: {0}")]
    Vocab(#[from] VocabError),
    /// The planner cannot handle this domain or goal (e.g. PRADA with a
    /// transitive closure in a rule context).
    #[error("{planner}: {reason}")]
    Unsupported {
        /// The planner.
        planner: &'static str,
        /// What it cannot handle.
        reason: String,
    },
}

impl PlanError {
    /// A [`PlanError::BadParameter`].
    pub fn parameter(msg: impl Into<String>) -> PlanError {
        PlanError::BadParameter(msg.into())
    }
    /// A [`PlanError::Unsupported`].
    pub fn unsupported(planner: &'static str, reason: impl Into<String>) -> PlanError {
        PlanError::Unsupported {
            planner,
            reason: reason.into(),
        }
    }
}
