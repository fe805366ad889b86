//! # relkin-lab: experiments with relkin
//!
//! The paper's protocols on the worlds of `relkin-sim` with the agents of
//! `relkin-agents` ([`experiment`]), their per-episode records, summaries and
//! learning-curve figures ([`report`]), the paper's suite with its
//! `REPORT.md` ([`reproduce`]), and the benchmark workloads shared
//! by `benches/` and `relkin bench` ([`workloads`], timed by [`bench`]),
//! and the benchmark on PDDL/PPDDL domains with GLIB's protocol
//! ([`domains`], `relkin bench-domains`).
#![warn(missing_docs)]

pub mod bench;
pub mod domains;
pub mod experiment;
pub mod report;
pub mod reproduce;
pub mod workloads;
