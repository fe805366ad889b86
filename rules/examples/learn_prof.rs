//! Profiling helper: learn on chain-world data and print time, rules, scores
//! and per-operator statistics.
//!
//! `cargo run --release -p relkin-rules --example learn_prof -- N ts|pasula [ops]`
//!
//! Environment: `REPS=k` repeats the learn k times in one process (median and
//! CPU per repetition); `CONFIG=default` uses the library's default budget
//! ([`LearnConfig::with_score`]) instead of one classic run; `THREADS=t`
//! (default 1).

use relkin_rules::synthetic::chain::Chain;
use relkin_rules::{LearnConfig, LogTarget, RoundLog, ScoreParams, learn, score_rules};
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(800);
    let which = args.get(2).map_or("ts", |s| s.as_str());
    let ops = args.get(3).is_some_and(|s| s == "ops");
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let world = Chain::new(false);
    let data = world.generate(n, 1);
    let score = if which == "ts" {
        ScoreParams::paper_ts()
    } else {
        ScoreParams::paper_pasula()
    };
    let mut cfg = if std::env::var("CONFIG").is_ok_and(|c| c == "default") {
        LearnConfig::with_score(score)
    } else {
        LearnConfig::classic(score)
    };
    cfg.threads = Some(
        std::env::var("THREADS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(1),
    );
    cfg.seed = 1;
    let buf: Arc<Mutex<Vec<u8>>> = Arc::new(Mutex::new(Vec::new()));
    if ops || std::env::var("DUMP").is_ok() {
        cfg.log = Some(RoundLog::new(
            relkin_rules::LogFormat::Csv,
            LogTarget::Writer(buf.clone()),
        ));
    }
    let mut times = Vec::new();
    let mut last = None;
    let cpu0 = cpu_seconds();
    for _ in 0..reps {
        let r = learn(&world.vocab, &data, &cfg).expect("learn");
        times.push(r.seconds);
        last = Some(r);
    }
    let cpu = (cpu_seconds() - cpu0) / reps as f64;
    let r = last.expect("one run");
    let ts = score_rules(&world.vocab, &data, &r.rules, &ScoreParams::paper_ts());
    let pa = score_rules(&world.vocab, &data, &r.rules, &ScoreParams::paper_pasula());
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!(
        "n={n} {which}: median {:.4} s (min {:.4}, cpu {cpu:.4}), {} rules, {} rounds, learner {:.9}, TS {:.9}, Pasula {:.9}",
        times[times.len() / 2],
        times[0],
        r.rules.rules.len(),
        r.rounds,
        r.parts.score,
        ts.score,
        pa.score
    );
    if let Ok(path) = std::env::var("DUMP") {
        std::fs::write(path, buf.lock().unwrap().as_slice()).unwrap();
    }
    if ops {
        let text = String::from_utf8(buf.lock().unwrap().clone()).unwrap();
        let mut stat: BTreeMap<String, (usize, usize, usize, f64)> = BTreeMap::new();
        let mut prev = (String::new(), 0.0);
        for line in text.lines().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            let secs: f64 = f[9].parse().unwrap();
            let key = (f[0].to_string(), f[1].to_string());
            let dt = if prev.0 == format!("{}{}", key.0, key.1) {
                secs - prev.1
            } else {
                secs
            };
            prev = (format!("{}{}", key.0, key.1), secs);
            let e = stat.entry(f[3].to_string()).or_default();
            e.0 += 1;
            e.1 += f[4].parse::<usize>().unwrap();
            e.2 += (f[7] == "true") as usize;
            e.3 += dt;
        }
        for (k, (rounds, cands, imp, t)) in stat {
            println!("{k:45} rounds {rounds:6} cands {cands:8} improved {imp:5} time {t:.3}");
        }
    }
}

/// Process CPU time (user + system) from /proc/self/stat, in seconds.
fn cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = s.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let t = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    (t(11) + t(12)) / 100.0
}
