//! # relkin-rules
//!
//! NID rules, their scores (Pasula's and the task-sensitive one), outcome
//! learning, the search operators and the hill-climbing learner, plus rule
//! file I/O.
//!
//! The learner follows `docs/algorithm.md` §3–§9: per action
//! symbol a rule set is searched by hill climbing over the operators of
//! [`operators`]; candidates are scored by decomposition ([`state`]) from
//! rule evaluations cached by canonical rule ([`eval`]). Entry points:
//! [`learner::learn`], [`score::score_rules`], [`coverage::cover`],
//! [`model::Model`] and [`ppddl::to_ppddl`]; [`conservative::learn_conservative`]
//! builds SAM-style rules without search; [`options`] documents the
//! options as the command line and the Python package show them.
#![warn(missing_docs)]

pub mod bits;
pub mod budget;
mod builder;
pub mod canon;
pub mod conservative;
pub mod coverage;
pub mod data;
pub mod eval;
pub mod hash128;
pub mod ids;
pub mod io;
pub mod learner;
pub mod model;
pub mod operators;
pub mod options;
pub mod outcomes;
pub mod ppddl;
pub mod progress;
pub mod rule;
pub mod score;
pub mod search;
pub mod state;
pub mod synthetic;

pub use conservative::{
    conservative_context, conservative_effect, conservative_rules, learn_conservative,
};
pub use coverage::{Cover, cover};
pub use learner::{
    ActionReport, LearnConfig, LearnError, LearnReport, LogFormat, LogTarget, Method, RoundLog,
    learn, learn_from_rules,
};
pub use model::{Explanation, Model, Prediction, UpdateMode, UpdateReport, ValueReading};
pub use operators::{OperatorKind, OperatorWeights};
pub use ppddl::{Effects, ExportOptions, Numbers, to_domain, to_ppddl};
pub use progress::{Cancel, Progress, ProgressEvent};
pub use rule::{DefaultRule, Outcome, Rule, RuleNumbers, RuleSet};
pub use score::{
    Pasula, Score, ScoreKind, ScoreParams, ScoreParts, TaskSensitive, TsParams, Variance,
    score_rules, score_rules_by_action,
};
pub use search::{StopReason, Strategy};
