//! `relkin bench`: the workloads of the criterion benches in `benches/`,
//! timed once each by [`relkin::lab::bench`], printed as text or one JSON
//! object with a description of the machine. Numbers only; nothing is asserted.

use super::{CliError, CliResult};
use relkin::lab::bench;
use serde_json::{Value, json};

/// Which workloads.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum BenchTarget {
    /// The matcher's covering test: ns per (rule, state) test.
    Coverage,
    /// The rule learner on chain data: wall and CPU time, rules and score per size.
    Learn,
    /// One action in the rapier worlds: ms per action.
    Physics,
    /// The nearest-neighbour agent's greedy choice with a filled memory.
    Nn,
    /// Planning on the planner demo and on 10-, 20- and 50-object blocks
    /// worlds: time per planning call and online success rates.
    Plan,
    /// All of them.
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

fn failed(what: &str) -> impl Fn(relkin::lab::workloads::WorkloadError) -> CliError + '_ {
    move |e| CliError::other(format!("bench {what}: {e}"))
}

fn to_json<T: serde::Serialize>(x: &T) -> Value {
    serde_json::to_value(x).unwrap_or(Value::Null)
}

fn print_machine(m: &bench::Machine) {
    println!(
        "machine: {} cores, load average {}, {} ({}/{}){}",
        m.cores,
        m.loadavg.as_ref().map_or("unknown".to_string(), |l| l
            .iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(" ")),
        m.cpu.as_deref().unwrap_or("unknown CPU"),
        m.os,
        m.arch,
        if cfg!(debug_assertions) {
            "; DEBUG BUILD, numbers are not representative"
        } else {
            ""
        }
    );
}

/// Run `relkin bench`.
pub fn run(a: &BenchArgs) -> CliResult {
    let text = !a.json;
    let m = bench::machine();
    if text {
        print_machine(&m);
    }
    let wants = |t: BenchTarget| a.target == BenchTarget::All || a.target == t;
    let mut coverage = Value::Null;
    if wants(BenchTarget::Coverage) {
        let c = bench::coverage(a.quick).map_err(failed("coverage"))?;
        if text {
            println!(
                "coverage: {} states ({:.0} facts each), {} rules, {} tests ({} unique): {:.1} ns per test (min {:.1}; {} repetitions)",
                c.states,
                c.mean_facts_per_state,
                c.rules,
                c.tests,
                c.unique,
                c.ns_per_test,
                c.ns_per_test_min,
                c.repetitions
            );
        }
        coverage = to_json(&c);
    }
    let mut learn = Value::Null;
    if wants(BenchTarget::Learn) {
        let rows = bench::learn_rows(a.quick).map_err(failed("learn"))?;
        if text {
            for r in &rows {
                println!(
                    "learn n={:<5} {:<6}: {:8.3} s wall, {} CPU, {:3} rules, {:3} rounds, score {:.5} (TS {:.5}, Pasula {:.5})",
                    r.n,
                    r.score_kind,
                    r.wall_seconds,
                    r.cpu_seconds
                        .map_or("? s".to_string(), |c| format!("{c:.2} s")),
                    r.rules,
                    r.rounds,
                    r.score,
                    r.ts_score,
                    r.pasula_score
                );
            }
        }
        learn = to_json(&rows);
    }
    let mut physics = Value::Null;
    if wants(BenchTarget::Physics) {
        let rows = bench::physics_rows(a.quick).map_err(failed("physics"))?;
        if text {
            for r in &rows {
                println!(
                    "physics {:<36} {:7.2} ms per action (min {:.2}; {} actions)",
                    r.name, r.ms_per_action, r.ms_min, r.actions
                );
            }
        }
        physics = to_json(&rows);
    }
    let mut nn = Value::Null;
    if wants(BenchTarget::Nn) {
        let rows = bench::nn_rows(a.quick).map_err(failed("nn"))?;
        if text {
            for r in &rows {
                println!(
                    "nn {:<9} memory {:4} (from {} steps): {:7.2} ms per greedy choice, {:.0} actions, {:.0} matches",
                    r.world,
                    r.memory,
                    r.fill_steps,
                    r.ms_per_choice,
                    r.actions_per_choice,
                    r.matches_per_choice
                );
            }
        }
        nn = to_json(&rows);
    }
    let mut plan = Value::Null;
    if wants(BenchTarget::Plan) {
        plan = bench::plan(a.quick, &mut |line| {
            if text {
                println!("{line}");
            }
        })
        .map_err(failed("plan"))?;
    }
    if a.json {
        println!(
            "{}",
            json!({
                "machine": to_json(&m),
                "quick": a.quick,
                "debug_build": cfg!(debug_assertions),
                "coverage": coverage,
                "learn": learn,
                "physics": physics,
                "nn": nn,
                "plan": plan,
            })
        );
    }
    Ok(())
}
