//! Learning NID rules with the task-sensitive and with Pasula's score.
//!
//! Loads the task-sensitive demo of the reference
//! (`tests/fixtures/libprada/tasksensitive_example`: a 3-box chain, four
//! push_right / push_forward experiences with rewards), learns one rule set
//! with the task-sensitive score and one with Pasula's score (both with the
//! ICRA 2014 parameters, `ScoreParams::paper_ts` / `paper_pasula`), prints
//! the rules in the native syntax, and scores each rule set under both
//! scores.
//!
//! Run it with
//!
//! ```sh
//! cargo run --release --example learn
//! ```

use relkin::engine::io::{self, Syntax};
use relkin::rules::io::write_rules;
use relkin::rules::{LearnConfig, ScoreParams, learn, score_rules};
use std::error::Error;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn Error>> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/libprada/tasksensitive_example");
    let mut vocab = io::load_symbols(&dir.join("symbols.dat"), None)?;
    let data = io::load_experiences(&dir.join("data.dat"), None, &mut vocab, None)?.experiences;
    println!("{} experiences", data.len());
    for (i, e) in data.iter().enumerate() {
        let act = &e.action;
        let args: Vec<&str> = act.args.iter().map(|&o| vocab.object_name(o)).collect();
        println!(
            "  #{i} {}({}) reward {}",
            vocab.symbol(act.symbol).name,
            args.join(" "),
            e.reward()
        );
    }

    let ts = ScoreParams::paper_ts();
    let pasula = ScoreParams::paper_pasula();
    for (name, params) in [("task-sensitive", &ts), ("Pasula", &pasula)] {
        let mut cfg = LearnConfig::with_score(params.clone());
        cfg.seed = 1;
        let report = learn(&vocab, &data, &cfg)?;
        println!(
            "\n== {name} score: {} rules, score {:.4} (log-likelihood {:.4}, penalty {:.2e}, variance {:.4}), {} rounds, {:?}, {:.3} s",
            report.rules.rules.len(),
            report.parts.score,
            report.parts.log_likelihood,
            report.parts.penalty,
            report.parts.variance,
            report.rounds,
            report.stop_reason,
            report.seconds
        );
        // The native syntax is self-contained; skip its symbols section.
        let text = write_rules(&vocab, &report.rules, Syntax::Native)?;
        let rules_part = text.find("rules:").map_or(text.as_str(), |i| &text[i..]);
        for line in rules_part.lines() {
            println!("  {line}");
        }
        // Both scores of the learned rules: each score prefers its own rules.
        let under_ts = score_rules(&vocab, &data, &report.rules, &ts);
        let under_pasula = score_rules(&vocab, &data, &report.rules, &pasula);
        println!(
            "  scored with TS: {:.4}; with Pasula: {:.4}",
            under_ts.score, under_pasula.score
        );
    }
    Ok(())
}
