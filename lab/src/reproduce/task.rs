//! The task experiment "reveal the prismatic joint" (docs/experiments.md
//! §10): its records, summary, report section and success-rate figure.

use super::{Progress, Results, SuiteOptions};
use crate::experiment::ExperimentError;
use crate::report::{Figure, Series, mean_sd};
use crate::task::{TaskAgent, TaskProtocol, TaskRecord, prismatic_from, run_task};
use relkin_sim::world::WorldKind;
use serde::Serialize;
use serde_json::Value as Json;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

/// Episodes at the end of a run that the final success rate averages.
const FINAL: usize = 5;

/// One agent's summary in a task experiment (the keys of `summary.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TaskSummary {
    /// Episodes in all (runs × episodes).
    pub episodes: usize,
    /// Fraction of all episodes that reached the goal within the budget.
    pub success_rate: f64,
    /// Mean over runs of the success rate of the last 5 episodes, and its sd.
    pub final_success_mean: f64,
    /// See `final_success_mean`.
    pub final_success_sd: f64,
    /// Actions until the goal, over every successful episode (mean, sd).
    pub steps_to_goal_mean: f64,
    /// See `steps_to_goal_mean`.
    pub steps_to_goal_sd: f64,
    /// Actions of the last 5 episodes (the budget where it ran out), mean.
    pub final_actions_mean: f64,
    /// Planning calls in all.
    pub plan_calls: usize,
    /// Choices that took the planner's action.
    pub planned: usize,
    /// Choices that fell back to the greedy rule choice.
    pub fallbacks: usize,
    /// Fallbacks because the planner's action was not legal.
    pub illegal: usize,
    /// Fallbacks because planning failed.
    pub plan_errors: usize,
    /// The first planning error, if any.
    pub first_plan_error: Option<String>,
    /// Milliseconds per planning call (mean; 0 without calls).
    pub ms_per_plan_call: f64,
}

/// The summary of one agent's records.
pub fn task_summary(recs: &[&TaskRecord]) -> TaskSummary {
    let mut runs: BTreeMap<usize, Vec<&TaskRecord>> = BTreeMap::new();
    for r in recs {
        runs.entry(r.episode.run).or_default().push(r);
    }
    let finals: Vec<&TaskRecord> = runs
        .values()
        .flat_map(|rs| rs[rs.len().saturating_sub(FINAL)..].iter().copied())
        .collect();
    let per_run: Vec<f64> = runs
        .values()
        .map(|rs| {
            let tail = &rs[rs.len().saturating_sub(FINAL)..];
            tail.iter().filter(|r| r.reached).count() as f64 / tail.len() as f64
        })
        .collect();
    let (fm, fsd) = mean_sd(&per_run);
    let steps: Vec<f64> = recs
        .iter()
        .filter_map(|r| r.steps_to_goal())
        .map(|s| s as f64)
        .collect();
    let (sm, ssd) = mean_sd(&steps);
    let calls: usize = recs.iter().map(|r| r.plan_calls).sum();
    let secs: f64 = recs.iter().map(|r| r.plan_seconds).sum();
    TaskSummary {
        episodes: recs.len(),
        success_rate: steps.len() as f64 / recs.len().max(1) as f64,
        final_success_mean: fm,
        final_success_sd: fsd,
        steps_to_goal_mean: sm,
        steps_to_goal_sd: ssd,
        final_actions_mean: mean_sd(
            &finals
                .iter()
                .map(|r| r.episode.actions as f64)
                .collect::<Vec<_>>(),
        )
        .0,
        plan_calls: calls,
        planned: recs.iter().map(|r| r.planned).sum(),
        fallbacks: recs.iter().map(|r| r.fallbacks).sum(),
        illegal: recs.iter().map(|r| r.illegal).sum(),
        plan_errors: recs.iter().map(|r| r.plan_errors).sum(),
        first_plan_error: recs.iter().find_map(|r| r.plan_error.clone()),
        ms_per_plan_call: if calls == 0 {
            0.0
        } else {
            1000.0 * secs / calls as f64
        },
    }
}

/// The success rate per episode (mean ± σ over runs) of every agent.
fn success_figure(name: &str, budget: usize, by: &BTreeMap<&str, Vec<&TaskRecord>>) -> Figure {
    let series = TaskAgent::ALL
        .iter()
        .filter_map(|a| by.get(a.name()).map(|rs| (a, rs)))
        .map(|(a, rs)| {
            let mut per: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
            for r in rs {
                per.entry(r.episode.episode)
                    .or_default()
                    .push(f64::from(u8::from(r.reached)));
            }
            let (mean, sd) = per.values().map(|xs| mean_sd(xs)).unzip();
            Series {
                name: match a {
                    TaskAgent::Random => "random".into(),
                    TaskAgent::Greedy => "task-sensitive, greedy".into(),
                    TaskAgent::Planning => "task-sensitive, planning".into(),
                },
                mean,
                sd,
                dashed: false,
            }
        })
        .collect();
    Figure {
        title: format!("{name}: prismatic joint revealed within {budget} actions"),
        y_label: "success rate (mean ± σ over runs)".into(),
        series,
        references: vec![("always".to_string(), 1.0)],
        ..Figure::default()
    }
}

/// Run the task experiment under the suite's chain settings and add its
/// records (to `episodes.csv`, experiment `prismatic`), its per-episode
/// task records (`prismatic.json`), summary, report section and figure.
pub(super) fn run(
    opts: &SuiteOptions,
    res: &mut Results,
    progress: Progress<'_>,
) -> Result<TaskProtocol, ExperimentError> {
    let t = prismatic_from(&opts.protocol(WorldKind::Chain));
    let start = Instant::now();
    let recs = run_task(&t, &|d, n| progress(&t.base.name, d, n))?;
    let secs = start.elapsed().as_secs_f64();
    let mut by: BTreeMap<&str, Vec<&TaskRecord>> = BTreeMap::new();
    for r in &recs {
        by.entry(r.episode.learner.as_str()).or_default().push(r);
    }
    let mut rows = String::from(
        "| agent | success (all episodes) | success (final 5, mean ± σ over runs) | actions to the goal (mean ± σ over successes) | actions (final 5) | planned / greedy choices | ms per planning call |\n|---|---|---|---|---|---|---|\n",
    );
    let mut js = serde_json::Map::new();
    for a in TaskAgent::ALL {
        let Some(rs) = by.get(a.name()) else {
            continue;
        };
        let s = task_summary(rs);
        let (plan, ms) = if s.plan_calls == 0 {
            ("—".to_string(), "—".to_string())
        } else {
            (
                format!("{} / {}", s.planned, s.fallbacks),
                format!("{:.2}", s.ms_per_plan_call),
            )
        };
        rows.push_str(&format!(
            "| {} | {:.2} | {:.2} ± {:.2} | {:.2} ± {:.2} | {:.2} | {plan} | {ms} |\n",
            a.name(),
            s.success_rate,
            s.final_success_mean,
            s.final_success_sd,
            s.steps_to_goal_mean,
            s.steps_to_goal_sd,
            s.final_actions_mean,
        ));
        js.insert(
            a.name().into(),
            serde_json::to_value(&s).unwrap_or(Json::Null),
        );
    }
    let name = t.base.name.clone();
    js.insert("budget".into(), Json::from(t.budget));
    js.insert("planner".into(), Json::from(t.planning.planner.name()));
    js.insert("horizon".into(), Json::from(t.planning.horizon));
    js.insert("seconds".into(), Json::from(secs));
    res.summary.insert(name.clone(), Json::Object(js));
    res.report.push_str(&format!(
        "## {name} (task: reveal the prismatic joint within {} actions, {} runs × {} episodes, {:?}, {:.0} s)\n\nEvery episode's goal is `prismatic(Lk, Lk+1)` believed, which needs the revolute joint turned first (optimum: 2 actions). `ts` is the chain experiment's greedy task-sensitive learner; `ts+plan` is the same learner acting by planning towards the goal with the rules it has learned so far (planner `{}`, horizon {}), greedy where no plan is found; both ε-greedy with the same schedule, on the same chains, learning from every step. Records: `episodes.csv` (experiment `{name}`), `{name}.json`.\n\n{rows}\n![{name}]({name}.png)\n\n",
        t.budget,
        t.base.runs,
        t.base.episodes,
        t.base.backend,
        secs,
        t.planning.planner.name(),
        t.planning.horizon,
    ));
    let episodes: Vec<_> = recs.iter().map(|r| r.episode.clone()).collect();
    res.report.push_str(&super::learn_errors_note(&episodes));
    res.figures.push((
        PathBuf::from(format!("{name}.png")),
        success_figure(&name, t.budget, &by),
    ));
    let json =
        serde_json::to_string_pretty(&recs).map_err(|e| ExperimentError::Io(e.to_string()))?;
    res.files
        .push((PathBuf::from(format!("{name}.json")), json + "\n"));
    res.records.extend(episodes);
    Ok(t)
}
