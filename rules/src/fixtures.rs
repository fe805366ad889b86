//! Seeded test-data generators for tests and benchmarks (feature
//! `fixtures`, which this crate's own dev-dependency and the root crate's
//! benchmark workloads turn on). Not a stable API: the generators change with
//! the tests.
//!
//! - [`chain`]: random-exploration experiences in the symbolic chain world
//!   of experiments.md §2.

pub mod chain;
