//! Planning time and online success rates on the reference's planner demo
//! (against the best policy's 0.336 within 4 steps and 0.969 within 8) and
//! on blocks worlds of 10, 20 and 50 objects (`relkin bench plan`).

use crate::workloads::WorkloadError;
use crate::workloads::plan::{Problem, SIZES, blocks, fixture, planners};
use relkin_plan::online::{OnlineConfig, OnlineReport, simulate};
use relkin_plan::{Domain, Expectimax, Planner, Request, Semantics, show_step};
use serde_json::{Value, json};
use std::time::Duration;

fn failed(what: &str) -> impl Fn(WorkloadError) -> WorkloadError + '_ {
    move |e| format!("{what}: {e}").into()
}

fn plan_error(what: &str) -> impl Fn(relkin_plan::PlanError) -> WorkloadError + '_ {
    move |e| format!("{what}: {e}").into()
}

/// The first call from the start: mean seconds over `reps`, and its answer.
fn first_call(
    p: &mut dyn Planner,
    d: &Domain<'_>,
    problem: &Problem,
    horizon: usize,
    reps: usize,
) -> Result<Value, WorkloadError> {
    let mut total = 0.0;
    let mut last = None;
    for rep in 0..reps {
        p.reset();
        let r = p
            .plan(
                d,
                &Request::new(&problem.start, horizon, rep as u64 + 1).without_evaluation(),
            )
            .map_err(plan_error(p.name()))?;
        total += r.seconds;
        last = Some(r);
    }
    let r = last.expect("one call");
    Ok(json!({
        "seconds": total / reps as f64,
        "first_action": r.first_action.map(|a| show_step(&problem.vocab, &relkin_plan::Step::Act(a))),
        "stop_reason": r.stop.name(),
        "work": r.work,
    }))
}

fn online_json(o: &OnlineReport, horizon: usize, max_steps: usize) -> Value {
    let rate = o.success_rate().unwrap_or(0.0);
    json!({
        "horizon": horizon,
        "max_steps": max_steps,
        "runs": o.runs,
        "success_rate": rate,
        "success_se": (rate * (1.0 - rate) / o.runs.max(1) as f64).sqrt(),
        "mean_steps": o.steps.mean(),
        "mean_reward": o.reward.mean(),
        "seconds_per_call": o.call_seconds.mean(),
        "max_call_seconds": o.max_call_seconds,
        "calls": o.call_seconds.count(),
    })
}

/// Run the plan workloads (`quick`: 10 online runs, the 10-object world
/// only); `log` receives one line per measurement as it is taken.
pub fn plan(quick: bool, log: &mut dyn FnMut(String)) -> Result<Value, WorkloadError> {
    let sem = Semantics::default();
    let demo = fixture().map_err(failed("fixture"))?;
    let d = demo.domain(sem).map_err(failed("fixture"))?;
    let mut optimum = serde_json::Map::new();
    for h in [4, 8] {
        let r = Expectimax::default()
            .plan(&d, &Request::new(&demo.start, h, 0))
            .map_err(plan_error("expectimax"))?;
        let g = r.estimate.goal_probability.unwrap_or(0.0);
        log(format!(
            "plan fixture: best policy reaches the goal within {h} steps with {g:.4} (expectimax, {:.3} s)",
            r.seconds
        ));
        optimum.insert(h.to_string(), json!(g));
    }
    let runs = if quick { 10 } else { 1000 };
    let mut rows = Vec::new();
    for mut p in planners(None) {
        let first = first_call(p.as_mut(), &d, &demo, 4, if quick { 1 } else { 5 })?;
        let mut online = Vec::new();
        for max_steps in [4, 8] {
            let cfg = OnlineConfig {
                runs,
                max_steps,
                horizon: 4,
                seed: 1,
            };
            let o =
                simulate(p.as_mut(), &d, &d, &demo.start, &cfg).map_err(plan_error(p.name()))?;
            let v = online_json(&o, 4, max_steps);
            {
                log(format!(
                    "plan fixture {:<7} within {max_steps} steps: success {:.3} ± {:.3} over {runs} runs (best {:.3}), mean steps {:.2}, {:.4} s per call (max {:.4}); first call {:.4} s",
                    p.name(),
                    v["success_rate"].as_f64().unwrap_or(0.0),
                    v["success_se"].as_f64().unwrap_or(0.0),
                    optimum[&max_steps.to_string()].as_f64().unwrap_or(0.0),
                    v["mean_steps"].as_f64().unwrap_or(0.0),
                    v["seconds_per_call"].as_f64().unwrap_or(0.0),
                    v["max_call_seconds"].as_f64().unwrap_or(0.0),
                    first["seconds"].as_f64().unwrap_or(0.0),
                ));
            }
            online.push(v);
        }
        rows.push(json!({"planner": p.name(), "first_call": first, "online": online}));
    }
    let sizes: &[usize] = if quick { &SIZES[..1] } else { &SIZES };
    let mut block_rows = Vec::new();
    for &n in sizes {
        for seed in 0..if quick { 1 } else { 3 } {
            let problem = blocks(n, seed).map_err(failed("blocks"))?;
            let d = problem.domain(sem).map_err(failed("blocks"))?;
            let runs = match (quick, n) {
                (true, _) => 2,
                (false, 50) => 10,
                _ => 20,
            };
            // The first call with a generous limit (its time is measured), the
            // online calls with 1 s each.
            let pairs = planners(Some(Duration::from_secs(5)))
                .into_iter()
                .zip(planners(Some(Duration::from_secs(1))));
            for (mut p, mut limited) in pairs {
                let first = first_call(p.as_mut(), &d, &problem, 4, 1)?;
                let cfg = OnlineConfig {
                    runs,
                    max_steps: 8,
                    horizon: 4,
                    seed: 1,
                };
                let o = simulate(limited.as_mut(), &d, &d, &problem.start, &cfg)
                    .map_err(plan_error(p.name()))?;
                let v = online_json(&o, 4, 8);
                {
                    log(format!(
                        "plan blocks n={n:<2} seed {seed} {:<7}: first call {:.4} s ({}, {}); online within 8 steps: success {:.2} over {runs} runs, {:.4} s per call (max {:.4})",
                        p.name(),
                        first["seconds"].as_f64().unwrap_or(0.0),
                        first["first_action"].as_str().unwrap_or("no action"),
                        first["stop_reason"].as_str().unwrap_or(""),
                        v["success_rate"].as_f64().unwrap_or(0.0),
                        v["seconds_per_call"].as_f64().unwrap_or(0.0),
                        v["max_call_seconds"].as_f64().unwrap_or(0.0),
                    ));
                }
                block_rows.push(json!({"n": n, "seed": seed, "planner": p.name(), "first_call": first, "online": v}));
            }
        }
    }
    Ok(json!({"fixture": {"optimum": optimum, "planners": rows}, "blocks": block_rows}))
}
