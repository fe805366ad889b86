//! The task "reveal the prismatic joint" (docs/experiments.md §10) with
//! each planner inside the planning agent, beside the greedy agent, on the
//! symbolic chain world: success, actions to the goal and time per
//! planning call. This is how the planning agent's default planner was
//! chosen.
//!
//! ```text
//! cargo run --release -p relkin-lab --example prismatic_planners -- [runs] [episodes] [seed]
//! ```
//!
//! With `RELKIN_EXAMPLE_QUICK=1` (CI) it runs 1 run × 2 episodes, greedy
//! and the default planner only.

use relkin_agents::{PlannerKind, PlanningConfig};
use relkin_lab::experiment::Backend;
use relkin_lab::reproduce::task_summary;
use relkin_lab::task::{TaskAgent, TaskProtocol, TaskRecord, run_task};
use std::time::Instant;

fn main() {
    let quick = std::env::var_os("RELKIN_EXAMPLE_QUICK").is_some();
    let arg = |i: usize, default: u64| -> u64 {
        match std::env::args().nth(i) {
            Some(a) => a.parse().unwrap_or_else(|_| {
                eprintln!("error: argument {i} must be a number, got `{a}`");
                std::process::exit(2)
            }),
            None => default,
        }
    };
    let (runs, episodes) = if quick {
        (1, 2)
    } else {
        (arg(1, 3), arg(2, 15))
    };
    let seed = arg(3, 2014);
    println!("symbolic chains, seed {seed}, {runs} runs x {episodes} episodes, budget 10");
    println!(
        "{:<10} {:>8} {:>14} {:>16} {:>10} {:>8}  planned/fallback (illegal, errors)",
        "agent", "success", "final success", "actions to goal", "ms/call", "wall s"
    );
    let mut configs: Vec<(String, TaskAgent, PlanningConfig)> = vec![(
        "ts (greedy)".into(),
        TaskAgent::Greedy,
        PlanningConfig::default(),
    )];
    for k in PlannerKind::BUDGETED {
        if quick && k != PlannerKind::Replan {
            continue;
        }
        configs.push((
            k.name().into(),
            TaskAgent::Planning,
            PlanningConfig::default().with_planner(k),
        ));
    }
    for (name, agent, planning) in configs {
        let mut t = TaskProtocol::prismatic(seed);
        t.base.backend = Backend::Symbolic;
        t.base.runs = runs as usize;
        t.base.episodes = episodes as usize;
        t.agents = vec![agent];
        t.planning = planning;
        let start = Instant::now();
        let recs = run_task(&t, &|_, _| {}).unwrap_or_else(|e| {
            eprintln!("error: {e}");
            std::process::exit(2)
        });
        let secs = start.elapsed().as_secs_f64();
        let refs: Vec<&TaskRecord> = recs.iter().collect();
        let s = task_summary(&refs);
        println!(
            "{name:<10} {:>8.2} {:>8.2} ± {:.2} {:>9.2} ± {:.2} {:>10.2} {secs:>8.1}  {}/{} ({}, {}) {}",
            s.success_rate,
            s.final_success_mean,
            s.final_success_sd,
            s.steps_to_goal_mean,
            s.steps_to_goal_sd,
            s.ms_per_plan_call,
            s.planned,
            s.fallbacks,
            s.illegal,
            s.plan_errors,
            s.first_plan_error.as_deref().unwrap_or(""),
        );
    }
}
