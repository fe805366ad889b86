//! An incremental model: learning from a growing experience set.
//!
//! Loads the 29 blocks-world experiences of the reference's learning demo
//! (`tests/fixtures/libprada/relational_learn`), feeds them to a
//! [`relkin::rules::Model`] in three batches (each update re-learns only the
//! actions that occur in the new batch), then uses the model: which rule and
//! outcome explain an experience, the predicted successors of an action in a
//! state, and the value of each action taken in the data.
//!
//! Run it with
//!
//! ```sh
//! cargo run --release --example model
//! ```

use relkin::engine::io::{self, Syntax};
use relkin::rules::{LearnConfig, Model, ScoreParams};
use std::error::Error;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn Error>> {
    let dir =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/libprada/relational_learn");
    let mut vocab = io::load_symbols(&dir.join("symbols.dat"), None)?;
    let data = io::load_experiences(&dir.join("data.dat"), None, &mut vocab, None)?.experiences;
    let n = data.len();

    // The reference's parameters for this demo (Pasula's score).
    let mut params = ScoreParams::pasula(0.5, 1e-10);
    params.p_min_nid = 1e-11;
    let mut cfg = LearnConfig::with_score(params);
    cfg.seed = 1;
    let mut model = Model::new(cfg);

    // `data` holds every experience; each update takes the next batch into
    // account (experiences already seen keep their indices).
    let mut start = 0;
    for end in [n / 3, 2 * n / 3, n] {
        let report = model.update(&vocab, &data, start..end)?;
        let relearned: Vec<&str> = report
            .relearned
            .iter()
            .map(|&a| vocab.symbol(a).name.as_str())
            .collect();
        println!(
            "update with experiences {start}..{end}: re-learned [{}]; {} rules, score {:.3}, {} rounds, {:.3} s",
            relearned.join(", "),
            model.rules().rules.len(),
            report.parts.score,
            report.rounds,
            report.seconds
        );
        start = end;
    }

    // Explanation: which rule (and which of its outcomes) explains each of
    // the first experiences.
    let name_of = |a: &relkin::engine::GroundAtom| {
        let args: Vec<&str> = a.args.iter().map(|&o| vocab.object_name(o)).collect();
        format!("{}({})", vocab.symbol(a.symbol).name, args.join(" "))
    };
    println!();
    for i in 0..n.min(5) {
        let e = model.explain(&vocab, &data, i);
        println!(
            "experience #{i} {}: explained by {}, outcome {}",
            name_of(&data.get(i).action),
            e.rule
                .map_or("the default rule".into(), |r| format!("rule {r}")),
            e.outcome.map_or("noise".into(), |o| o.to_string())
        );
    }

    // Prediction: the successors of the last experience's action in its
    // pre-state, with their probabilities.
    let last = n - 1;
    let action = &data.get(last).action;
    let p = model.predict(&vocab, data.pre(last), action);
    println!(
        "\npredict {} in the pre-state of #{last}: rule {}, noise {:.3}",
        name_of(action),
        p.rule.map_or("default".into(), |r| r.to_string()),
        p.noise
    );
    for (q, facts) in &p.outcomes {
        let text = io::write_state(&vocab, facts, Syntax::LibPrada)?;
        println!("  {q:.3}  {}", text.trim());
    }

    // Value: the value of the explaining rule of each distinct action in
    // the data, taken in the first state.
    let mut seen = Vec::new();
    // (This blocks-world data has no rewards, so every value is 0 here;
    // see `learn` for rules with reward-carrying outcomes.)
    println!("\nvalues in the pre-state of #0 (all rewards in this data are 0):");
    for e in data.iter() {
        if seen.contains(&e.action) {
            continue;
        }
        seen.push(e.action.clone());
        let v = model.value(&vocab, data.pre(0), &e.action);
        println!("  {:<16} {v:+.4}", name_of(&e.action));
    }
    Ok(())
}
