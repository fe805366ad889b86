//! Shared by the integration tests: the reference planner demo's files.
#![allow(dead_code)]

use relkin_engine::io::{self, Goal};
use relkin_engine::{Fact, Vocabulary};
use relkin_plan::{Domain, Semantics, Step, parse_step};
use relkin_rules::RuleSet;
use std::path::PathBuf;

/// A file of the planner fixture.
pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/libprada/planner")
        .join(name)
}

/// The planner demo: vocabulary, rules, start state and goal.
pub struct Demo {
    pub vocab: Vocabulary,
    pub rules: RuleSet,
    pub start: Vec<Fact>,
    pub goal: Goal,
}

impl Demo {
    /// Load the fixture.
    pub fn load() -> Demo {
        let mut vocab = io::load_symbols(&fixture("symbols.dat"), None).unwrap();
        let rules = relkin_rules::io::load_rules(&fixture("rules.dat"), None, &mut vocab).unwrap();
        let start = io::load_state(&fixture("state.dat"), None, &mut vocab).unwrap();
        let goal = io::load_goal(&fixture("reward.dat"), None, &mut vocab).unwrap();
        Demo {
            vocab,
            rules,
            start,
            goal,
        }
    }

    /// The domain under `semantics`.
    pub fn domain(&self, semantics: Semantics) -> Domain<'_> {
        Domain::new(&self.vocab, &self.rules, Some(&self.goal), semantics).unwrap()
    }

    /// Parse `grab(69)`-style steps.
    pub fn steps(&self, text: &[&str]) -> Vec<Step> {
        text.iter()
            .map(|t| parse_step(&self.vocab, t).unwrap())
            .collect()
    }
}

/// The reference demo's plan.
pub const DEMO_PLAN: [&str; 4] = ["grab(69)", "puton(67)", "grab(66)", "puton(69)"];

/// γ = 1, absorbing goals, noise = no change: values are goal probabilities.
pub fn probability_semantics() -> Semantics {
    Semantics {
        discount: 1.0,
        ..Semantics::default()
    }
}
