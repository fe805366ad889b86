//! Seeded synthetic data sets: experiences from small relational worlds
//! whose true rules are known, for tests, benchmarks and experiments with
//! the learner without a simulator.
//!
//! - [`chain`]: random-exploration experiences in a symbolic kinematic-chain
//!   world (docs/experiments.md §3 describes the full chain world).

pub mod chain;
