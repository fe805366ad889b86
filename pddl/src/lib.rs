//! # relkin-pddl
//!
//! PDDL and PPDDL for relkin (see `docs/pddl.md`):
//!
//! * **Readers** of domains and problems ([`parse`], [`Domain::load`],
//!   [`Instance::load`]) with located errors ([`PddlError`]); a construct
//!   relkin does not support is an error whose message starts with
//!   `unsupported:` and names it.
//! * **Exact NID rules** of a domain's actions ([`Domain::rules`], built by
//!   [`translate`]): one rule per operator, equality case and combination
//!   of `when` conditions, outcomes with their probabilities, no noise.
//! * **Problems** as relkin states and goals ([`Instance`], [`State`],
//!   [`Goal`]).
//! * **An exact simulator** ([`Simulator`]): applicable ground actions,
//!   every outcome of a ground action with its probability, sampling from an
//!   explicit seed; and transition generation for the learner ([`explore`]).
//! * **Distances** between the simulator's and a rule set's successor
//!   distributions ([`distance`]).
//! * **pddlgym's folder layout** ([`layout`]): a folder of domains with
//!   their training and test problems.
//! * **A printer** ([`mod@print`]) that writes the syntax tree back as PDDL.
//! * **Planning traces** in AMLGym's format ([`traces`]) as transitions, and
//!   learned rules as a **deterministic domain** ([`learned`]) with the
//!   input's operators, for AMLGym's metrics.
#![warn(missing_docs)]

pub mod ast;
pub mod changes;
pub mod distance;
pub mod domain;
pub mod error;
pub mod explore;
pub mod instance;
pub mod ir;
pub mod layout;
pub mod learned;
pub mod parse;
pub mod print;
pub(crate) mod resolve;
pub mod sexpr;
pub mod sim;
pub mod traces;
pub mod translate;

pub use distance::{Distribution, Predictor, total_variation};
pub use domain::{ActionMode, ActionSig, Domain};
pub use error::{ErrorKind, LoadError, PddlError};
pub use explore::{GenConfig, GenReport, Policy, generate};
pub use instance::{Goal, Instance, State};
pub use sim::{Applicability, SimError, Simulator};
