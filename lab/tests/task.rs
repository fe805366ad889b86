//! The task experiment "reveal the prismatic joint" (docs/experiments.md
//! §10) on the symbolic chain world: its records, its summary and report
//! section, and determinism across thread counts.

use relkin_lab::experiment::Backend;
use relkin_lab::reproduce::{self, Suite, SuiteOptions};
use relkin_lab::task::{TaskAgent, TaskProtocol, TaskRecord, run_task};

fn protocol(runs: usize, episodes: usize) -> TaskProtocol {
    let mut t = TaskProtocol::prismatic(7);
    t.base.backend = Backend::Symbolic;
    t.base.runs = runs;
    t.base.episodes = episodes;
    t.base.restarts = 1;
    t
}

/// Every record without its wall-clock fields.
fn timeless(mut recs: Vec<TaskRecord>) -> Vec<TaskRecord> {
    for r in &mut recs {
        r.plan_seconds = 0.0;
        r.episode.learn_seconds = 0.0;
    }
    recs
}

#[test]
fn task_records_count_the_goal_the_budget_and_the_planning_calls() {
    let t = protocol(2, 3);
    let recs = run_task(&t, &|_, _| {}).unwrap();
    assert_eq!(recs.len(), 3 * 2 * 3, "agents x runs x episodes");
    for a in TaskAgent::ALL {
        let mine: Vec<&TaskRecord> = recs
            .iter()
            .filter(|r| r.episode.learner == a.name())
            .collect();
        assert_eq!(mine.len(), 6, "{}", a.name());
        for r in &mine {
            let e = &r.episode;
            assert_eq!(e.experiment, "prismatic");
            assert!(e.actions >= 2 && e.actions <= t.budget, "{r:?}");
            // The goal needs the lock: reaching it means both joints found,
            // and the episode ends then (so never with the budget used up
            // and the goal missed at once).
            assert_eq!(r.reached, e.joints_found == e.joints, "{r:?}");
            assert_eq!(r.reached, !e.capped, "{r:?}");
            assert_eq!(r.planned + r.fallbacks, r.plan_calls, "{r:?}");
            assert!(r.plan_calls <= e.actions, "{r:?}");
            if a != TaskAgent::Planning {
                assert_eq!(r.plan_calls, 0, "{r:?}");
            }
        }
        // Records are sorted by (agent, run, episode).
        let keys: Vec<(usize, usize)> = mine
            .iter()
            .map(|r| (r.episode.run, r.episode.episode))
            .collect();
        let mut sorted = keys.clone();
        sorted.sort();
        assert_eq!(keys, sorted);
    }
    let plan: usize = recs.iter().map(|r| r.plan_calls).sum();
    assert!(plan > 0, "the planning agent plans");
    // Same chains for every agent of a run.
    for run in 0..2 {
        let parts = |a: TaskAgent| -> Vec<usize> {
            recs.iter()
                .filter(|r| r.episode.learner == a.name() && r.episode.run == run)
                .map(|r| r.episode.parts)
                .collect()
        };
        assert_eq!(parts(TaskAgent::Greedy), parts(TaskAgent::Planning));
    }
}

#[test]
fn task_records_do_not_depend_on_the_thread_count() {
    let t = protocol(1, 3);
    let with = |n: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap();
        pool.install(|| timeless(run_task(&t, &|_, _| {}).unwrap()))
    };
    assert_eq!(with(1), with(2));
}

#[test]
fn bad_task_protocols_are_refused() {
    let mut t = protocol(1, 1);
    t.budget = 0;
    assert!(run_task(&t, &|_, _| {}).is_err());
    let mut t = protocol(1, 1);
    t.base.world = relkin_sim::world::WorldKind::Furniture;
    let e = run_task(&t, &|_, _| {}).unwrap_err().to_string();
    assert!(e.contains("chain"), "{e}");
}

#[test]
fn the_prismatic_suite_writes_its_summary_section_figure_and_records() {
    let opts = SuiteOptions::default()
        .symbolic()
        .runs(1)
        .episodes(3)
        .restarts(1)
        .seed(3);
    let res = reproduce::run(Suite::Prismatic, &opts, &|_, _, _| {}).unwrap();
    let s = &res.summary["prismatic"];
    for a in TaskAgent::ALL {
        let x = &s[a.name()];
        for key in [
            "episodes",
            "success_rate",
            "final_success_mean",
            "final_success_sd",
            "steps_to_goal_mean",
            "steps_to_goal_sd",
            "final_actions_mean",
            "plan_calls",
            "planned",
            "fallbacks",
            "ms_per_plan_call",
        ] {
            assert!(
                x.get(key).is_some(),
                "summary.prismatic.{}.{key} missing: {x}",
                a.name()
            );
        }
        assert_eq!(x["episodes"], 3);
        let rate = x["success_rate"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&rate), "{x}");
    }
    assert!(s["ts+plan"]["plan_calls"].as_u64().unwrap() > 0);
    assert_eq!(s["ts"]["plan_calls"], 0);
    assert_eq!(s["budget"], 10);
    assert!(res.report.contains("## prismatic"), "{}", res.report);
    assert!(res.report.contains("| ts+plan |"), "{}", res.report);
    assert!(res.report.contains("![prismatic](prismatic.png)"));
    assert_eq!(res.figures.len(), 1);
    assert_eq!(res.figures[0].1.series.len(), 3);
    assert_eq!(res.records.len(), 9);
    let (_, json) = res
        .files
        .iter()
        .find(|(p, _)| p.to_str() == Some("prismatic.json"))
        .expect("prismatic.json");
    let back: Vec<TaskRecord> = serde_json::from_str(json).unwrap();
    assert_eq!(back.len(), 9);
}
