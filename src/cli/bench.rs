//! `relkin bench`: the workloads of the criterion benches in `benches/`
//! ([`relkin::workloads`]; planning in [`super::bench_plan`]), timed once
//! each without criterion's statistics,
//! with a description of the machine. Numbers only; nothing is asserted.

use super::{CliError, CliResult};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin::rules::{ScoreParams, learn, score_rules};
use relkin::sim::Simulator;
use relkin::sim::physics::{PhysicsConfig, PhysicsSim};
use relkin::workloads::{coverage, learn as wl_learn, physics};
use serde_json::{Value, json};
use std::time::Instant;

/// Which workloads.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum BenchTarget {
    /// The matcher's covering test: ns per (rule, state) test.
    Coverage,
    /// The rule learner on chain data: wall and CPU time, rules and score per size.
    Learn,
    /// One action in the rapier worlds: ms per action.
    Physics,
    /// Planning on the planner demo and on 10-, 20- and 50-object blocks
    /// worlds: time per planning call and online success rates.
    Plan,
    /// All four.
    All,
}

/// Arguments of `relkin bench`.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// The workloads to run.
    #[arg(value_enum)]
    pub target: BenchTarget,
    /// Small sizes and few repetitions (seconds instead of minutes).
    #[arg(long)]
    pub quick: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Learner sizes of a full run (the criterion bench's, and 800).
const LEARN_SIZES: [usize; 5] = [100, 400, 800, 1600, 6400];
/// Learner sizes of a quick run.
const LEARN_SIZES_QUICK: [usize; 2] = [100, 400];

fn failed(what: &str) -> impl Fn(relkin::workloads::WorkloadError) -> CliError + '_ {
    move |e| CliError::other(format!("bench {what}: {e}"))
}

/// The process's user + system CPU time in seconds, from `/proc/self/stat`
/// (clock ticks of 1/100 s, Linux's USER_HZ); `None` where unavailable.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are
    // fields 14 and 15 of the whole line, i.e. 12 and 13 after it.
    let rest = &stat[stat.rfind(')')? + 1..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

fn machine() -> Value {
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let loadavg: Option<Vec<f64>> = std::fs::read_to_string("/proc/loadavg").ok().and_then(|s| {
        s.split_whitespace()
            .take(3)
            .map(|x| x.parse().ok())
            .collect()
    });
    let cpu = std::fs::read_to_string("/proc/cpuinfo").ok().and_then(|s| {
        s.lines()
            .find(|l| l.starts_with("model name"))
            .and_then(|l| l.split_once(':'))
            .map(|(_, m)| m.trim().to_string())
    });
    json!({
        "cores": cores,
        "loadavg": loadavg,
        "cpu": cpu,
        "os": std::env::consts::OS,
        "arch": std::env::consts::ARCH,
    })
}

fn bench_coverage(quick: bool, text: bool) -> Result<Value, CliError> {
    let states = if quick { 1000 } else { coverage::STATES };
    let reps = if quick { 3 } else { 10 };
    let t = Instant::now();
    let w = coverage::Workload::build(states, coverage::RULES, coverage::SEED)
        .map_err(failed("coverage"))?;
    let build_seconds = t.elapsed().as_secs_f64();
    let unique = w.run(); // warm-up
    let mut best = f64::INFINITY;
    let mut total = 0.0;
    for _ in 0..reps {
        let t = Instant::now();
        std::hint::black_box(w.run());
        let s = t.elapsed().as_secs_f64();
        best = best.min(s);
        total += s;
    }
    let tests = w.num_tests();
    let per_test = |s: f64| s * 1e9 / tests.max(1) as f64;
    let v = json!({
        "states": w.pool().len(),
        "rules": w.num_rules(),
        "mean_facts_per_state": w.mean_facts(),
        "tests": tests,
        "unique": unique,
        "repetitions": reps,
        "build_seconds": build_seconds,
        "ns_per_test": per_test(total / reps as f64),
        "ns_per_test_min": per_test(best),
    });
    if text {
        println!(
            "coverage: {} states ({:.0} facts each), {} rules, {} tests ({unique} unique): {:.1} ns per test (min {:.1}; {reps} repetitions)",
            w.pool().len(),
            w.mean_facts(),
            w.num_rules(),
            tests,
            per_test(total / reps as f64),
            per_test(best)
        );
    }
    Ok(v)
}

fn bench_learn(quick: bool, text: bool) -> Result<Value, CliError> {
    let sizes: &[usize] = if quick {
        &LEARN_SIZES_QUICK
    } else {
        &LEARN_SIZES
    };
    let world = wl_learn::world();
    let (ts, pasula) = (ScoreParams::paper_ts(), ScoreParams::paper_pasula());
    let mut rows = Vec::new();
    for &n in sizes {
        let data = world.generate(n, 1);
        for (name, score) in wl_learn::scores() {
            let cfg = wl_learn::config(&score);
            let cpu0 = cpu_seconds();
            let t = Instant::now();
            let r = learn(&world.vocab, &data, &cfg)
                .map_err(|e| CliError::other(format!("bench learn: n={n} {name}: {e}")))?;
            let wall = t.elapsed().as_secs_f64();
            let cpu = cpu0.zip(cpu_seconds()).map(|(a, b)| b - a);
            let under_ts = score_rules(&world.vocab, &data, &r.rules, &ts).score;
            let under_pasula = score_rules(&world.vocab, &data, &r.rules, &pasula).score;
            if text {
                println!(
                    "learn n={n:<5} {name:<6}: {wall:8.3} s wall, {} CPU, {:3} rules, {:3} rounds, score {:.5} (TS {:.5}, Pasula {:.5})",
                    cpu.map_or("? s".to_string(), |c| format!("{c:.2} s")),
                    r.rules.rules.len(),
                    r.rounds,
                    r.parts.score,
                    under_ts,
                    under_pasula
                );
            }
            rows.push(json!({
                "n": n,
                "score_kind": name,
                "wall_seconds": wall,
                "cpu_seconds": cpu,
                "rules": r.rules.rules.len(),
                "rounds": r.rounds,
                "score": r.parts.score,
                "ts_score": under_ts,
                "pasula_score": under_pasula,
            }));
        }
    }
    Ok(Value::Array(rows))
}

fn bench_physics(quick: bool, text: bool) -> Result<Value, CliError> {
    let reps = if quick { 2 } else { 20 };
    let random_steps = if quick { 10 } else { 200 };
    let sim_error = |e: relkin::sim::SimError| CliError::other(format!("bench physics: {e}"));
    let mut rows = Vec::new();
    let mut row = |name: &str, times: &[f64]| {
        let mean = times.iter().sum::<f64>() / times.len().max(1) as f64 * 1e3;
        let min = times.iter().copied().fold(f64::INFINITY, f64::min) * 1e3;
        if text {
            println!(
                "physics {name:<36} {mean:7.2} ms per action (min {min:.2}; {} actions)",
                times.len()
            );
        }
        rows.push(json!({
            "name": name,
            "actions": times.len(),
            "ms_per_action": mean,
            "ms_min": min,
        }));
    };
    for case in physics::cases().map_err(sim_error)? {
        let mut times = Vec::with_capacity(reps);
        for _ in 0..reps {
            let mut sim = PhysicsSim::new(&case.spec, PhysicsConfig::default());
            for a in &case.prefix {
                sim.step(a).map_err(sim_error)?;
            }
            let t = Instant::now();
            std::hint::black_box(sim.step(&case.action).map_err(sim_error)?);
            times.push(t.elapsed().as_secs_f64());
        }
        row(case.name, &times);
    }
    for (name, spec) in physics::random_cases().map_err(sim_error)? {
        let mut sim = PhysicsSim::new(&spec, PhysicsConfig::default());
        let legal = sim.legal_actions();
        if legal.is_empty() {
            return Err(CliError::other(format!(
                "bench physics: {name}: no legal actions"
            )));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut times = Vec::with_capacity(random_steps);
        for _ in 0..random_steps {
            if sim.done() {
                sim.reset(&spec);
            }
            let a = legal[rng.random_range(0..legal.len())];
            let t = Instant::now();
            std::hint::black_box(sim.step(&a).map_err(sim_error)?);
            times.push(t.elapsed().as_secs_f64());
        }
        row(name, &times);
    }
    Ok(Value::Array(rows))
}

/// Run `relkin bench`.
pub fn run(a: &BenchArgs) -> CliResult {
    let text = !a.json;
    let m = machine();
    if text {
        println!(
            "machine: {} cores, load average {}, {} ({}/{}){}",
            m["cores"],
            m["loadavg"].as_array().map_or("unknown".to_string(), |l| l
                .iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(" ")),
            m["cpu"].as_str().unwrap_or("unknown CPU"),
            m["os"].as_str().unwrap_or(""),
            m["arch"].as_str().unwrap_or(""),
            if cfg!(debug_assertions) {
                "; DEBUG BUILD, numbers are not representative"
            } else {
                ""
            }
        );
    }
    let all = a.target == BenchTarget::All;
    let wants = |t: BenchTarget| all || a.target == t;
    let coverage = if wants(BenchTarget::Coverage) {
        bench_coverage(a.quick, text)?
    } else {
        Value::Null
    };
    let learn = if wants(BenchTarget::Learn) {
        bench_learn(a.quick, text)?
    } else {
        Value::Null
    };
    let physics = if wants(BenchTarget::Physics) {
        bench_physics(a.quick, text)?
    } else {
        Value::Null
    };
    let plan = if wants(BenchTarget::Plan) {
        super::bench_plan::run(a.quick, text)?
    } else {
        Value::Null
    };
    if a.json {
        println!(
            "{}",
            json!({
                "machine": m,
                "quick": a.quick,
                "debug_build": cfg!(debug_assertions),
                "coverage": coverage,
                "learn": learn,
                "physics": physics,
                "plan": plan,
            })
        );
    }
    Ok(())
}
