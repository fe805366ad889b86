//! Budgets: `relkin learn --time-limit L` on a data set that needs more than
//! 10 L stops within 10 % + 0.2 s of L, and the rules it writes at the limit
//! are valid (they load back) and scored.
//!
//! The one timing assertion is that upper bound, which issue 17 asks for.
//! It is on the learner's own wall time (`seconds` of `--json`, the whole
//! `learn` call: every search run, then the final scoring), which is what
//! `--time-limit` limits; loading the data and writing the rules come on
//! top and are reported, not asserted. The search checks the deadline
//! before every round, so the overshoot is at most one round plus the final
//! scoring; on this data set that was measured well below 0.2 s even with
//! the 2 cores at a load of 16 (see the report printed with
//! `--nocapture`).

use serde_json::Value;
use std::time::Instant;

mod support;
use support::{Scratch, chain_data, run_ok};

/// The limit L, in seconds.
const LIMIT: f64 = 0.5;

fn learn(data: &str, syms: &str, out: &str, limit: f64) -> (Value, f64) {
    let t = Instant::now();
    let o = run_ok(&[
        "learn",
        "--symbols",
        syms,
        "--data",
        data,
        "--seed",
        "1",
        "--restarts",
        "64",
        "--time-limit",
        &limit.to_string(),
        "--json",
        "-o",
        out,
    ]);
    let wall = t.elapsed().as_secs_f64();
    (
        serde_json::from_slice(&o.stdout).expect("one JSON object"),
        wall,
    )
}

#[test]
fn time_limit_is_honoured_and_the_rules_at_the_limit_are_valid() {
    let d = Scratch::new("budget");
    // 30 episodes of random exploration of 4-box chains, 64 search runs per
    // action: one run of 2 took 1.5 s on 2 idle cores, so the 64 need about
    // 50 s of CPU, far more than 10 L even on a fast machine (with 2 runs
    // the long run finished before 10 L on an idle machine).
    let (data, syms) = chain_data(&d, 30, 4);
    // It needs more than 10 L: at 10 L the search is still running.
    let (long, long_wall) = learn(&data, &syms, &d.path("long.rk"), 10.0 * LIMIT);
    assert_eq!(long["stop_reason"], "TimeLimit", "{long}");

    let out = d.path("rules.rk");
    let (r, wall) = learn(&data, &syms, &out, LIMIT);
    assert_eq!(r["stop_reason"], "TimeLimit", "{r}");
    let secs = r["seconds"].as_f64().unwrap();
    let bound = 1.1 * LIMIT + 0.2;
    eprintln!(
        "--time-limit {LIMIT}: learner {secs:.3} s (bound {bound:.2} s), process {wall:.3} s; \
         --time-limit {}: learner {:.3} s, process {long_wall:.3} s; load {}",
        10.0 * LIMIT,
        long["seconds"].as_f64().unwrap(),
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .trim()
    );
    assert!(
        secs <= bound,
        "--time-limit {LIMIT} took {secs:.3} s (more than {bound:.2} s)"
    );

    // The rules written at the limit load back and score as reported.
    let check = run_ok(&["check", "--symbols", &syms, &out]);
    assert!(check.status.success());
    let scored = run_ok(&[
        "score",
        "--symbols",
        &syms,
        "--rules",
        &out,
        "--data",
        &data,
        "--json",
    ]);
    let s: Value = serde_json::from_slice(&scored.stdout).unwrap();
    let (a, b) = (r["score"].as_f64().unwrap(), s["score"].as_f64().unwrap());
    assert!(a.is_finite() && b.is_finite(), "{r} / {s}");
    assert!(
        (a - b).abs() <= 1e-9 * a.abs().max(1.0),
        "learn reported {a}, score says {b}"
    );
    assert_eq!(r["rules"], s["rules"]);
}
