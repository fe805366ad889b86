//! From a PDDL domain to a plan with learned rules.
//!
//! Reads the tire world of `tests/fixtures/pddl` (moving flattens the tire
//! with probability 0.8; a spare waits at `l2`) and its problem, generates
//! random-exploration transitions with the exact simulator, learns NID
//! rules from them with Pasula's score, prints the learned `movecar` rules
//! beside the domain's exact ones, and then plans for the problem's goal
//! with both rule sets, acting in the domain's exact rules — what
//! `relkin gen`, `relkin learn` and `relkin plan --domain D --problem P
//! --rules learned.rk --simulate K` do on the command line.
//!
//! Run it with
//!
//! ```sh
//! cargo run --release --example pddl
//! ```

use relkin::pddl::explore::{self, GenConfig, Policy};
use relkin::pddl::sim::Simulator;
use relkin::pddl::{Domain, Instance};
use relkin::plan::online::{OnlineConfig, simulate};
use relkin::plan::{Domain as PlanDomain, Replan, Semantics};
use relkin::rules::{LearnConfig, RuleSet, ScoreParams, learn};
use std::error::Error;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn Error>> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/pddl");
    let mut domain = Domain::load(&dir.join("tire.pddl"))?;
    let problem = Instance::load(&mut domain, &dir.join("tire-p1.pddl"))?;
    let exact: RuleSet = domain.rules().map_err(|e| e.to_string())?.clone();

    // Random exploration (invalid actions are no-ops), episodes of 10 steps.
    let quick = std::env::var_os("RELKIN_EXAMPLE_QUICK").is_some();
    let cfg = GenConfig {
        n: if quick { 100 } else { 400 },
        policy: Policy::Random,
        horizon: Some(10),
        seed: 7,
        ..GenConfig::default()
    };
    let (transitions, report) = explore::generate(&domain, &problem, &cfg)?;
    let data = explore::to_experiences(&domain, &transitions)?;
    println!(
        "{} transitions ({} no-ops) in {} episodes",
        report.transitions, report.no_ops, report.episodes
    );
    let learned = learn(
        &domain.vocab,
        &data,
        // α 0.5, p_min 1e-8: the benchmark's settings (docs/benchmarks.md §4.1).
        &LearnConfig::with_score(ScoreParams::pasula(0.5, 1e-8)).with_seed(1),
    )?;
    println!(
        "learned {} rules (score {:.3}, {})",
        learned.rules.rules.len(),
        learned.parts.score,
        learned.stop_reason
    );
    let movecar = domain.vocab.lookup("movecar").ok_or("no movecar")?;
    for (name, rules) in [("exact", &exact), ("learned", &learned.rules)] {
        println!("{name} movecar rules:");
        for r in rules.rules.iter().filter(|r| r.action.symbol == movecar) {
            let mut text = String::new();
            relkin::rules::io::native::write_rule(&domain.vocab, r, None, &mut text);
            print!("{text}");
        }
    }

    // Plan for the goal among the problem's ground actions; act in the
    // exact rules.
    let goal = problem
        .goal
        .to_engine()
        .ok_or("the goal is not a conjunction")?;
    let actions = Simulator::new(&domain, &problem).ground_actions();
    let world = PlanDomain::new(&domain.vocab, &exact, Some(&goal), Semantics::default())?;
    let online = OnlineConfig {
        runs: 50,
        max_steps: 6,
        horizon: 6,
        seed: 3,
    };
    for (name, rules) in [("exact", &exact), ("learned", &learned.rules)] {
        let model = PlanDomain::new(&domain.vocab, rules, Some(&goal), Semantics::default())?
            .with_actions(actions.clone());
        let o = simulate(
            &mut Replan::default(),
            &model,
            &world,
            &problem.init.facts(),
            &online,
        )?;
        let reached = o.successes.ok_or("the goal is a conjunction")?;
        println!(
            "replanning with the {name} rules: {reached} of {} runs reach the goal within {} steps",
            o.runs, online.max_steps
        );
    }
    Ok(())
}
