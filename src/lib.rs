//! # relkin
//!
//! Learning kinematic background knowledge from interactions: relational
//! states, NID rules learned with Pasula's and the task-sensitive score, and
//! simulated worlds on rapier3d, and planning with the learned rules. This
//! facade re-exports the crates.
#![warn(missing_docs)]

pub use relkin_engine as engine;
pub use relkin_plan as plan;
pub use relkin_rules as rules;
pub use relkin_sim as sim;

pub mod workloads;
