//! Planning with NID rules.
//!
//! Loads the reference's planner demo (`tests/fixtures/libprada/planner`:
//! nine objects, three rules, the goal `on(66 69) on(69 67)`), plans with
//! every planner and prints each plan with the planner's own estimate and
//! the exact value of what it returned; computes the best policy by
//! expectimax; runs the replanner online; and plans for outcome rewards
//! alone (no goal) in a small hand-written rule set.
//!
//! Run it with
//!
//! ```sh
//! cargo run --release --example plan
//! ```

use relkin::engine::io::{self, Syntax};
use relkin::plan::online::{OnlineConfig, simulate};
use relkin::plan::{
    APrada, Domain, Expectimax, Objective, Planner, Prada, Replan, Request, Semantics, Uct,
    show_step,
};
use std::error::Error;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn Error>> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/libprada/planner");
    let mut vocab = io::load_symbols(&dir.join("symbols.dat"), None)?;
    let rules = relkin::rules::io::load_rules(&dir.join("rules.dat"), None, &mut vocab)?;
    let start = io::load_state(&dir.join("state.dat"), None, &mut vocab)?;
    let goal = io::load_goal(&dir.join("reward.dat"), None, &mut vocab)?;

    // Noise = no change, discount 0.95, a goal state ends the episode.
    let domain = Domain::new(&vocab, &rules, Some(&goal), Semantics::default())?;
    let mut planners: Vec<Box<dyn Planner>> = vec![
        Box::new(Prada::default()),
        Box::new(APrada::default()),
        Box::new(Uct::default()),
        Box::new(Replan::default()),
    ];
    println!("The demo goal, horizon 4:");
    for p in &mut planners {
        let r = p.plan(&domain, &Request::new(&start, 4, 1234))?;
        let plan: Vec<String> = r.plan.iter().map(|s| show_step(&vocab, s)).collect();
        let exact = r.exact.expect("evaluated by default");
        println!(
            "  {:<7} {:<40} estimate {:.4} (goal {:.4}), exact {:.4} (goal {:.4}), {:.1} ms",
            r.planner,
            plan.join(" "),
            r.estimate.value,
            r.estimate.goal_probability.unwrap_or(0.0),
            exact.value,
            exact.goal_probability.unwrap_or(0.0),
            r.seconds * 1e3
        );
    }
    // PRADA's estimate (0.194, goal 0.238) treats on(66 69) and on(69 67)
    // as independent; the exact goal probability is 0.71 · 0.666 · 0.71.

    // The best policy, with γ = 1 so that values are goal probabilities.
    let certain = Semantics {
        discount: 1.0,
        ..Semantics::default()
    };
    let exact = Domain::new(&vocab, &rules, Some(&goal), certain)?;
    for h in [4, 8] {
        let r = Expectimax::default().plan(&exact, &Request::new(&start, h, 0))?;
        println!(
            "Best policy within {h} steps: goal probability {:.4} ({} nodes)",
            r.estimate.goal_probability.unwrap_or(0.0),
            r.work
        );
    }

    // The replanner online: plan, act, observe, replan, 500 times.
    let cfg = OnlineConfig {
        runs: 500,
        max_steps: 8,
        horizon: 4,
        seed: 1,
    };
    let o = simulate(&mut Replan::default(), &domain, &domain, &start, &cfg)?;
    println!(
        "Replanner online, 500 runs of 8 steps: success rate {:.3}, mean steps {:.2}, {:.2} ms per call",
        o.success_rate().unwrap_or(0.0),
        o.steps.mean(),
        o.call_seconds.mean() * 1e3
    );

    // Outcome rewards and no goal: a button pays 1 when it lights up (p 0.5)
    // but can be pressed only while a lever is down; pulling the lever
    // costs 0.1. Over 6 steps, pull once, then press.
    let symbols = "press 1 action binary\npull 1 action binary\nbutton 1 primitive binary\nlever 1 primitive binary\ndown 1 primitive binary\nlit 1 primitive binary\n";
    let rules_text = "ACTION:\n  default()\nCONTEXT:\n  --\nOUTCOMES:\n  1 <no-change>\n  0 <noise>\n\n\
        ACTION:\n  pull(X)\nCONTEXT:\n  lever(X) -down(X)\nOUTCOMES:\n  1 down(X)\nR -0.1\n  0 <noise>\n\n\
        ACTION:\n  press(X)\nCONTEXT:\n  button(X) down(Y)\nOUTCOMES:\n  0.5 lit(X)\nR 1\n  0.5 <no-change>\n  0 <noise>\n";
    let mut v2 = io::read_symbols(symbols, Syntax::LibPrada, None)?;
    let r2 = relkin::rules::io::read_rules(rules_text, Syntax::LibPrada, &mut v2, None)?;
    let s2 = io::read_state("button(1) lever(2)", Syntax::LibPrada, &mut v2, None)?;
    let sem = Semantics {
        objective: Objective::Cumulative,
        ..Semantics::default()
    };
    let d2 = Domain::new(&v2, &r2, None, sem)?;
    let r = Uct::default().plan(&d2, &Request::new(&s2, 6, 7))?;
    let best = Expectimax::default().plan(&d2, &Request::new(&s2, 6, 0))?;
    println!(
        "Rewards only: UCT plans {} (estimate {:.3}, exact {:.3}); the optimum is {:.3}",
        r.plan
            .iter()
            .map(|s| show_step(&v2, s))
            .collect::<Vec<_>>()
            .join(" "),
        r.estimate.value,
        r.exact.map_or(f64::NAN, |e| e.value),
        best.estimate.value
    );
    Ok(())
}
