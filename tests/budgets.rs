//! Budgets: `relkin learn --time-limit L` on a data set that needs more than
//! 10 L stops within 10 % + 0.2 s of L (at L = 0.5 s and at 5 s), the rules
//! it writes at the limit are valid (they load back) and scored, and every
//! action of the data gets its share of the limit.
//!
//! The one timing assertion is that upper bound, which issue 17 asks for.
//! It is on the learner's own wall time (`seconds` of `--json`, the whole
//! `learn` call: every search run, then the final scoring), which is what
//! `--time-limit` limits; loading the data and writing the rules come on
//! top and are reported, not asserted. The search checks the deadline
//! before every round and inside a round before every rule evaluation and
//! candidate scoring, each action gets a fair share of the time left when it
//! starts, and the search caches are freed on a thread of their own (freeing
//! them once made a 20 s limit take 24 s); see the report printed with
//! `--nocapture` for the measured times and the machine's load.

use relkin::engine::io as engine_io;
use relkin::rules::io as rules_io;
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::Path;
use std::time::Instant;

mod support;
use support::{Scratch, chain_data, run_ok};

/// The limit L, in seconds.
const LIMIT: f64 = 0.5;

fn learn(data: &str, syms: &str, out: &str, limit: f64) -> (Value, f64) {
    learn_with(data, syms, out, limit, &["--restarts", "64"])
}

fn learn_with(data: &str, syms: &str, out: &str, limit: f64, extra: &[&str]) -> (Value, f64) {
    let t = Instant::now();
    let limit = limit.to_string();
    let mut args = vec![
        "learn",
        "--symbols",
        syms,
        "--data",
        data,
        "--seed",
        "1",
        "--time-limit",
        &limit,
        "--json",
        "-o",
        out,
    ];
    args.extend_from_slice(extra);
    let o = run_ok(&args);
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
    // The bound holds at 10 L (5 s) too.
    assert_within(&long, 10.0 * LIMIT);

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

/// The learner's seconds are within 10 % + 0.2 s of `limit`.
fn assert_within(r: &Value, limit: f64) {
    assert_eq!(r["stop_reason"], "TimeLimit", "{r}");
    let secs = r["seconds"].as_f64().unwrap();
    let bound = 1.1 * limit + 0.2;
    assert!(
        secs <= bound,
        "--time-limit {limit} took {secs:.3} s (more than {bound:.2} s)"
    );
}

/// The actions of the data without a non-default rule in the rules file.
fn actions_without_rules(syms: &str, data: &str, rules: &str) -> Vec<String> {
    let mut v = engine_io::load_symbols(Path::new(syms), None).unwrap();
    let d = engine_io::load_experiences(Path::new(data), None, &mut v, None).unwrap();
    let rs = rules_io::load_rules(Path::new(rules), None, &mut v).unwrap();
    let actions: BTreeSet<_> = d.experiences.iter().map(|x| x.action.symbol).collect();
    assert!(
        actions.len() >= 2,
        "the data set has {} actions",
        actions.len()
    );
    actions
        .into_iter()
        .filter(|&a| rs.rules_for(a).next().is_none())
        .map(|a| v.symbol(a).name.clone())
        .collect()
}

/// A search that never converges (`--kicks 100000`: iterated local search
/// until 10⁵ perturbations in a row fail) on one thread, so the actions are
/// learned one after the other: each gets its share of the limit (once the
/// first took all of it and the others kept only their default rules), the
/// run stops at the limit within 10 % + 0.2 s also at 5 s (it once overshot
/// a 20 s limit by 5 s), and every action has learned rules.
#[test]
fn every_action_gets_its_share_of_a_longer_limit() {
    let d = Scratch::new("budget-share");
    let (data, syms) = chain_data(&d, 30, 4);
    let out = d.path("rules.rk");
    let limit = 5.0;
    let (r, wall) = learn_with(
        &data,
        &syms,
        &out,
        limit,
        &["--kicks", "100000", "--threads", "1"],
    );
    eprintln!(
        "--time-limit {limit} --kicks 100000 --threads 1: learner {:.3} s (bound {:.2} s), \
         process {wall:.3} s; load {}",
        r["seconds"].as_f64().unwrap(),
        1.1 * limit + 0.2,
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .trim()
    );
    assert_within(&r, limit);
    let missing = actions_without_rules(&syms, &data, &out);
    assert!(
        missing.is_empty(),
        "actions with only their default rule: {missing:?}"
    );
}
