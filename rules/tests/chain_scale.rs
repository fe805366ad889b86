//! Chain-world scaling runs (ignored by default; run with `--ignored`).

mod common;

use relkin_rules::synthetic::chain::Chain;
use relkin_rules::{LearnConfig, ScoreParams, learn, score_rules};

#[test]
#[ignore]
fn chain_scale() {
    let sizes: Vec<usize> = std::env::var("CHAIN_SIZES")
        .unwrap_or_else(|_| "100,400,800".into())
        .split(',')
        .map(|s| s.parse().unwrap())
        .collect();
    let markers = std::env::var("CHAIN_MARKERS").is_ok();
    let restarts: usize = std::env::var("CHAIN_RESTARTS")
        .ok()
        .map_or(1, |s| s.parse().unwrap());
    let threads: usize = std::env::var("CHAIN_THREADS")
        .ok()
        .map_or(1, |s| s.parse().unwrap());
    let chain = Chain::new(markers);
    for &n in &sizes {
        let data = chain.generate(n, 1);
        for (name, score) in [
            ("ts", ScoreParams::paper_ts()),
            ("pasula", ScoreParams::paper_pasula()),
        ] {
            let mut cfg = if std::env::var("CHAIN_REF").is_ok() {
                LearnConfig::reference(score.clone())
            } else {
                LearnConfig::with_score(score.clone())
            };
            cfg.restarts = restarts;
            cfg.threads = Some(threads);
            if let Ok(p) = std::env::var("CHAIN_LOG") {
                cfg.log = Some(relkin_rules::RoundLog::file(format!("{p}.{name}.{n}.csv")));
            }
            let r = learn(&chain.vocab, &data, &cfg).unwrap();
            let ts = score_rules(&chain.vocab, &data, &r.rules, &ScoreParams::paper_ts());
            let pa = score_rules(&chain.vocab, &data, &r.rules, &ScoreParams::paper_pasula());
            println!(
                "n={n} {name}: {:.3}s rules={} rounds={} ts={:.5} pasula={:.5} stop={}",
                r.seconds,
                r.rules.rules.len(),
                r.rounds,
                ts.score,
                pa.score,
                r.stop_reason
            );
            if std::env::var("CHAIN_SHOW").is_ok() {
                println!("{}", common::show(&chain.vocab, &r.rules));
            }
        }
    }
}
