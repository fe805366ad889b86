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
//!
//! ```
//! use relkin_pddl::{Domain, Instance, Simulator};
//!
//! let mut domain = Domain::from_text(
//!     "(define (domain coin) (:requirements :probabilistic-effects)
//!        (:predicates (heads ?c) (tails ?c))
//!        (:action flip :parameters (?c)
//!          :precondition (tails ?c)
//!          :effect (probabilistic 0.5 (and (heads ?c) (not (tails ?c))))))",
//! )?;
//! let problem = Instance::from_text(
//!     &mut domain,
//!     "(define (problem one) (:domain coin) (:objects c1) (:init (tails c1)) (:goal (heads c1)))",
//! )?;
//! // One exact NID rule: flip(X) with outcomes 0.5 heads / 0.5 no change.
//! let rules = domain.rules().expect("exact rules");
//! assert_eq!(rules.rules.len(), 1);
//! let sim = Simulator::new(&domain, &problem);
//! let flip = sim.applicable(&problem.init).pop().expect("flip(c1)");
//! let outcomes = sim.outcomes(&problem.init, &flip)?;
//! assert_eq!(outcomes.len(), 2);
//! assert!(outcomes.iter().all(|(p, _)| (p - 0.5).abs() < 1e-12));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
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
