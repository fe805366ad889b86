//! # relkin-rules
//!
//! NID rules, their scores (Pasula's and the task-sensitive one), outcome
//! learning, the search operators and the hill-climbing learner, plus rule
//! file I/O.
#![warn(missing_docs)]

pub mod rule;

pub use rule::{DefaultRule, Outcome, Rule, RuleSet};
