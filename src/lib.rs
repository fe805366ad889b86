#![doc = include_str!("../README.md")]
//!
//! ## This crate
//!
//! The facade re-exports the workspace's crates; the `relkin` binary is its
//! command-line interface.
#![warn(missing_docs)]

pub use relkin_agents as agents;
pub use relkin_engine as engine;
pub use relkin_lab as lab;
pub use relkin_pddl as pddl;
pub use relkin_plan as plan;
pub use relkin_rules as rules;
pub use relkin_sim as sim;
