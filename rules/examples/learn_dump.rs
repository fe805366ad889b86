//! Regression harness for speed work: learn chain-world data sets (and the
//! libPRADA fixtures) with the default budget and with single runs, and write
//! every learned rule set (native syntax, exact) with its score to a
//! directory, one file per (data set, score, configuration). Two builds are
//! compared by diffing their directories (`diff -r`): a change that is meant
//! to make learning faster must leave every file unchanged.
//!
//! `cargo run --release -p relkin-rules --example learn_dump -- [OUT_DIR] [options]`
//! (OUT_DIR defaults to `relkin-learn_dump` in the temporary directory;
//! with `RELKIN_EXAMPLE_QUICK=1` the default sizes are just `100`).
//!
//! * `--sizes 100,400,800` chain-world sizes (default `100,400,800,1600`);
//! * `--data-seeds 1-3` seeds of the chain data (default `1`);
//! * `--seeds 1-2` learner seeds of the single runs (default `1`);
//! * `--fixtures` also the libPRADA fixture data sets;
//! * `--threads T` worker threads (default 2; results do not depend on it).

use relkin_engine::io::{load_experiences, load_symbols};
use relkin_engine::{ExperienceSet, Vocabulary};
use relkin_rules::io::native;
use relkin_rules::synthetic::chain::Chain;
use relkin_rules::{LearnConfig, ScoreParams, learn};
use std::path::Path;
use std::time::Instant;

mod common;
use common::{FIXTURE_DATA, FIXTURES, arg, list};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let out = match args.get(1).filter(|a| !a.starts_with("--")) {
        Some(dir) => Path::new(dir).to_path_buf(),
        None => std::env::temp_dir().join("relkin-learn_dump"),
    };
    std::fs::create_dir_all(&out).unwrap();
    let quick = std::env::var_os("RELKIN_EXAMPLE_QUICK").is_some();
    let default_sizes = if quick { "100" } else { "100,400,800,1600" };
    let sizes = list(&arg(&args, "--sizes").unwrap_or_else(|| default_sizes.into()));
    let data_seeds = list(&arg(&args, "--data-seeds").unwrap_or_else(|| "1".into()));
    let seeds = list(&arg(&args, "--seeds").unwrap_or_else(|| "1".into()));
    let threads: usize = arg(&args, "--threads").map_or(2, |s| s.parse().unwrap());
    let mut sets: Vec<(String, Vocabulary, ExperienceSet)> = Vec::new();
    if args.iter().any(|a| a == "--fixtures") {
        for (name, syms, data) in FIXTURE_DATA {
            let mut vocab = load_symbols(&Path::new(FIXTURES).join(syms), None).unwrap();
            let data = load_experiences(&Path::new(FIXTURES).join(data), None, &mut vocab, None)
                .unwrap()
                .experiences;
            sets.push((name.to_string(), vocab, data));
        }
    }
    let world = Chain::new(false);
    for &n in &sizes {
        for &s in &data_seeds {
            let data = world.generate(n as usize, s);
            sets.push((format!("chain{n}-d{s}"), world.vocab.clone(), data));
        }
    }
    for (name, vocab, data) in &sets {
        for (sname, score) in [
            ("ts", ScoreParams::paper_ts()),
            ("pasula", ScoreParams::paper_pasula()),
        ] {
            let mut runs: Vec<(String, LearnConfig)> =
                vec![("default".into(), LearnConfig::with_score(score.clone()))];
            for &seed in &seeds {
                runs.push((
                    format!("classic-s{seed}"),
                    LearnConfig::classic(score.clone()).with_seed(seed),
                ));
            }
            for (label, cfg) in runs {
                let cfg = cfg.with_threads(Some(threads));
                let t0 = Instant::now();
                let r = learn(vocab, data, &cfg).unwrap();
                let secs = t0.elapsed().as_secs_f64();
                let mut text = format!(
                    "# score {:?} log_likelihood {:?} penalty {:?} variance {:?} rounds {} stop {}\n",
                    r.parts.score,
                    r.parts.log_likelihood,
                    r.parts.penalty,
                    r.parts.variance,
                    r.rounds,
                    r.stop_reason
                );
                for a in &r.per_action {
                    text += &format!(
                        "# action {} restart {} rounds {} total_rounds {} score {:?}\n",
                        a.name, a.restart, a.rounds, a.total_rounds, a.parts.score
                    );
                }
                text += &native::write_rules(vocab, &r.rules, false);
                let file = out.join(format!("{name}.{sname}.{label}.rules"));
                std::fs::write(&file, text).unwrap();
                println!(
                    "{name} {sname} {label}: {secs:.3} s, score {:.6}",
                    r.parts.score
                );
            }
        }
    }
    println!("rules files in {}", out.display());
}
