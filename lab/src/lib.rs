//! # relkin-lab: experiments with relkin
//!
//! The paper's protocols on the worlds of `relkin-sim` with the agents of
//! `relkin-agents` ([`experiment`]), their per-episode records, summaries and
//! learning-curve figures ([`report`]), the paper's suite with its
//! `REPORT.md` ([`reproduce`]), task experiments with a planning agent
//! ([`task`]), sweeps over many cells run locally or on Slurm ([`sweep`]),
//! the benchmark workloads shared
//! by `benches/` and `relkin bench` ([`workloads`], timed by [`mod@bench`]),
//! and the benchmark on PDDL/PPDDL domains with GLIB's protocol
//! ([`domains`], `relkin bench-domains`).
//!
//! ```
//! use relkin_lab::experiment::{Backend, Learner, Protocol, run_protocol};
//! use relkin_lab::report::summarize;
//! use relkin_sim::world::WorldKind;
//!
//! // Two episodes of the chain protocol on the symbolic twin.
//! let mut p = Protocol::paper(WorldKind::Chain, 7);
//! p.backend = Backend::Symbolic;
//! p.runs = 1;
//! p.episodes = 2;
//! p.learners = vec![Learner::Random, Learner::Nn];
//! let out = run_protocol(&p, &|_done, _total| {})?;
//! assert_eq!(out.records.len(), 2 * 2);
//! let s = summarize(&out.records, 1);
//! assert!(s["nn"].model_size_mean > 0.0, "NN stored experiences");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

pub mod bench;
pub mod domains;
pub mod experiment;
pub mod report;
pub mod reproduce;
pub mod sweep;
pub mod task;
pub mod workloads;
