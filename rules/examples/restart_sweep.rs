//! Measurement harness for the learner's default search budget: learns every
//! data set with single runs (`restarts = 1`) at many seeds and with the
//! candidate configurations, and prints one CSV row per run (data set,
//! score, data seed, configuration, learner seed, learner score, both
//! scores, seconds, CPU seconds, rounds).
//!
//! `cargo run --release -p relkin-rules --example restart_sweep -- [options]`
//!
//! * `--sizes 100,400` chain-world sizes (default `100`);
//! * `--data-seeds 1-20` seeds of the chain data (default `1`);
//! * `--single 8` single runs per (data set, score), seeds 1..=N (default 8);
//! * `--configs default,r8,r16` configurations: `default` (the library's
//!   `LearnConfig::default` budget), `rK` (K restarts, seed 0);
//! * `--fixtures` also the libPRADA fixture data sets;
//! * `--scores ts,pasula` (default both);
//! * `--threads T` worker threads (default 1: CPU time = wall time).
//!
//! With no options it runs a few seconds (n = 100, one data seed).

use relkin_engine::io::{load_experiences, load_symbols};
use relkin_engine::{ExperienceSet, Vocabulary};
use relkin_rules::synthetic::chain::Chain;
use relkin_rules::{LearnConfig, ScoreParams, learn, score_rules};
use std::path::Path;
use std::time::Instant;

mod common;
use common::{FIXTURE_DATA, FIXTURES, arg, list};

fn cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = s.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let t = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    (t(11) + t(12)) / 100.0
}

struct DataSet {
    name: String,
    seed: u64,
    vocab: Vocabulary,
    data: ExperienceSet,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let sizes = list(&arg(&args, "--sizes").unwrap_or_else(|| "100".into()));
    let data_seeds = list(&arg(&args, "--data-seeds").unwrap_or_else(|| "1".into()));
    let single: u64 = arg(&args, "--single").map_or(8, |s| s.parse().unwrap());
    let configs: Vec<String> = arg(&args, "--configs")
        .unwrap_or_else(|| "default".into())
        .split(',')
        .map(str::to_string)
        .collect();
    let threads: usize = arg(&args, "--threads").map_or(1, |s| s.parse().unwrap());
    let score_names = arg(&args, "--scores").unwrap_or_else(|| "ts,pasula".into());
    let mut sets = Vec::new();
    if args.iter().any(|a| a == "--fixtures") {
        for (name, syms, data) in FIXTURE_DATA {
            let mut vocab = load_symbols(&Path::new(FIXTURES).join(syms), None).unwrap();
            let data = load_experiences(&Path::new(FIXTURES).join(data), None, &mut vocab, None)
                .unwrap()
                .experiences;
            sets.push(DataSet {
                name: name.into(),
                seed: 0,
                vocab,
                data,
            });
        }
    }
    let world = Chain::new(false);
    for &n in &sizes {
        for &s in &data_seeds {
            sets.push(DataSet {
                name: format!("chain{n}"),
                seed: s,
                vocab: world.vocab.clone(),
                data: world.generate(n as usize, s),
            });
        }
    }
    println!("data,score,data_seed,config,seed,learned,ts,pasula,seconds,cpu,rounds");
    for set in &sets {
        for sname in score_names.split(',') {
            let score = match sname {
                "ts" => ScoreParams::paper_ts(),
                _ => ScoreParams::paper_pasula(),
            };
            let mut runs: Vec<(String, LearnConfig)> = Vec::new();
            for seed in 1..=single {
                let cfg = LearnConfig::with_score(score.clone())
                    .with_seed(seed)
                    .with_restarts(1);
                runs.push(("single".into(), cfg));
            }
            for c in &configs {
                let cfg = LearnConfig::with_score(score.clone());
                // `r8k3`: 8 restarts, 3 kicks.
                let mut cfg = cfg;
                let mut rest = c.as_str();
                while let Some(ch) = rest.chars().next() {
                    let digits: String = rest[1..]
                        .chars()
                        .take_while(|d| d.is_ascii_digit())
                        .collect();
                    let v: usize = digits.parse().unwrap_or(0);
                    cfg = match ch {
                        'r' => cfg.with_restarts(v),
                        'k' => cfg.with_kicks(v),
                        _ => cfg,
                    };
                    rest = &rest[1 + digits.len()..];
                    if ch != 'r' && ch != 'k' {
                        break;
                    }
                }
                runs.push((c.clone(), cfg));
            }
            for (label, cfg) in runs {
                let cfg = cfg.with_threads(Some(threads));
                let (t0, c0) = (Instant::now(), cpu_seconds());
                let r = learn(&set.vocab, &set.data, &cfg).unwrap();
                let (secs, cpu) = (t0.elapsed().as_secs_f64(), cpu_seconds() - c0);
                let ts = score_rules(&set.vocab, &set.data, &r.rules, &ScoreParams::paper_ts());
                let pa = score_rules(
                    &set.vocab,
                    &set.data,
                    &r.rules,
                    &ScoreParams::paper_pasula(),
                );
                println!(
                    "{},{sname},{},{label},{},{:.9},{:.9},{:.9},{secs:.4},{cpu:.2},{}",
                    set.name, set.seed, cfg.seed, r.parts.score, ts.score, pa.score, r.rounds
                );
            }
        }
    }
}
