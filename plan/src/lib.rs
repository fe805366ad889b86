//! # relkin-plan
//!
//! Planning with NID rules: reach a goal (or collect rewards) several steps
//! away when actions have uncertain outcomes, with the rules a learner
//! produced (or hand-written ones), without external planners.
//!
//! * [`Domain`] reads a [`relkin_rules::RuleSet`] as a stochastic model: the
//!   ground actions of a state, the unique covering rule of each, its outcome
//!   distribution under the [`Semantics`] (what noise means, the discount,
//!   absorbing or cumulative rewards), successors with derived predicates
//!   recomputed.
//! * Planners implement [`Planner`]: [`Prada`] and [`APrada`] (sampled action
//!   sequences scored by a factored frontier), [`Uct`] (Monte-Carlo tree
//!   search keyed by state and depth), [`Replan`] (determinised replanning
//!   with a relaxed-plan heuristic) and [`Expectimax`] (the exact optimum).
//!   Each takes a budget and an explicit seed, is deterministic for a seed,
//!   and reports a typed [`StopReason`] and, beside its own estimate, the
//!   exact value of what it returns ([`mod@evaluate`]).
//! * [`online::simulate`] runs a planner online (plan, act, observe, replan)
//!   in a simulator of (possibly different) true rules.
//!
//! See `docs/planning.md` for the semantics, the planners and how they
//! differ from the reference libPRADA.
//!
//! ```
//! use relkin_engine::io::{load_goal, load_state, load_symbols};
//! use relkin_plan::{Domain, Planner, Replan, Request, Semantics, show_step};
//! use relkin_rules::io::load_rules;
//!
//! // The reference's planner demo: stack 66 on 69 on 67.
//! let demo = std::path::Path::new("../tests/fixtures/libprada/planner");
//! let mut vocab = load_symbols(&demo.join("symbols.dat"), None)?;
//! let rules = load_rules(&demo.join("rules.dat"), None, &mut vocab)?;
//! let start = load_state(&demo.join("state.dat"), None, &mut vocab)?;
//! let goal = load_goal(&demo.join("reward.dat"), None, &mut vocab)?;
//! let domain = Domain::new(&vocab, &rules, Some(&goal), Semantics::default())?;
//! let report = Replan::default().plan(&domain, &Request::new(&start, 4, 1))?;
//! let plan: Vec<String> = report.plan.iter().map(|s| show_step(&vocab, s)).collect();
//! assert_eq!(plan, ["grab(69)", "puton(67)", "grab(66)", "puton(69)"]);
//! // Beside its own estimate, the exact goal probability of the plan.
//! let exact = report.exact.expect("evaluated").goal_probability.unwrap();
//! assert!((exact - 0.3357).abs() < 1e-3, "{exact}");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

pub mod blocks;
pub mod domain;
pub mod error;
pub mod ground;
pub mod kind;
pub mod reward;
pub mod semantics;
pub mod space;
pub mod uct;

pub use domain::{Domain, Step, parse_step, show_step};
pub use error::PlanError;
pub use kind::{Budget, BudgetError, PlannerKind};
pub use reward::Reward;
pub use semantics::{NoiseModel, Objective, Semantics};
pub use space::{Branch, NodeId, Space, Successors};
pub use uct::Uct;
pub mod evaluate;
pub mod expectimax;
pub mod online;
pub mod policy;
pub mod prada;
pub mod replan;
pub mod report;

pub use evaluate::{EvalConfig, Evaluation, Method, evaluate};
pub use expectimax::Expectimax;
pub use policy::{Policy, Sequence, Table};
pub use prada::{APrada, Prada};
pub use replan::{Replan, ReplanConfig};
pub use report::{Estimate, PlanReport, Planner, Request, StopReason};

// Planners live inside agents, which runs move between threads.
const _: () = {
    const fn send<T: Send>() {}
    send::<Prada>();
    send::<APrada>();
    send::<Uct>();
    send::<Replan>();
    send::<Expectimax>();
};
