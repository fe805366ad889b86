//! One world's protocol (chain or furniture): records, summary, figure,
//! the rule agents' final rules and what they learned.

use super::{Progress, Results, SuiteOptions};
use crate::experiment::{self, ExperimentError, Outcome, Protocol};
use crate::report::{Figure, RuleSetStats, Series, mean_sd, rule_set_stats, summarize};
use relkin_rules::io::native::write_rules;
use relkin_sim::relational::Relational;
use relkin_sim::world::WorldKind;
use serde_json::{Value as Json, json};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

/// The learners in the order of the paper's figures and tables.
pub(super) const ORDER: [&str; 4] = ["random", "nn", "default", "ts"];

/// What the paper says of a world: its verdict, the ε-limited ceiling and the
/// optimum of the episode reward.
fn paper(world: WorldKind) -> (&'static str, f64, f64) {
    match world {
        WorldKind::Chain => (
            "Fig. 4: TS and NN approach 3.5; default 'performs poorly'",
            3.36,
            3.5,
        ),
        WorldKind::Furniture => (
            "Fig. 5: TS close to 1.0, the only strategy that succeeds",
            0.95,
            1.0,
        ),
    }
}

/// Run a world's protocol and add its records, summary, report section,
/// figure and rules to `res`; returns the protocol and its outcome (the
/// trained agents) for the experiments that go on with them.
pub(super) fn run_world(
    world: WorldKind,
    opts: &SuiteOptions,
    res: &mut Results,
    progress: Progress<'_>,
) -> Result<(Protocol, Outcome), ExperimentError> {
    let p = opts.protocol(world);
    let t = Instant::now();
    let out = experiment::run_protocol(&p, &|d, n| progress(&p.name, d, n))?;
    let secs = t.elapsed().as_secs_f64();
    let s = summarize(&out.records, 5);
    res.summary.insert(
        p.name.clone(),
        serde_json::to_value(&s).unwrap_or(Json::Null),
    );
    let (verdict, ceiling, optimum) = paper(world);
    res.report.push_str(&format!(
        "## {} ({} runs × {} episodes, {:?}, {:.0} s)\n\nPaper: {verdict}. ε-limited ceiling ≈ {ceiling}.\n\n{}\n![{}]({}.png)\n\n",
        p.name,
        p.runs,
        p.episodes,
        p.backend,
        secs,
        summary_table(&s),
        p.name,
        p.name
    ));
    res.report.push_str(&super::learn_errors_note(&out.records));
    let ceiling = (p.episodes == 30).then_some(ceiling);
    res.figures.push((
        PathBuf::from(format!("{}.png", p.name)),
        learning_figure(&p.name, &out.records, ceiling, optimum),
    ));
    rules_section(&p, &out, res)?;
    res.records.extend(out.records.iter().cloned());
    Ok((p, out))
}

/// The learning curves of a protocol's records (mean ± σ over runs per
/// episode) with the optimum and the ε-limited ceiling.
fn learning_figure(
    name: &str,
    records: &[crate::report::EpisodeRecord],
    ceiling: Option<f64>,
    optimum: f64,
) -> Figure {
    let mut by: BTreeMap<&str, BTreeMap<usize, Vec<f64>>> = BTreeMap::new();
    for r in records {
        by.entry(r.learner.as_str())
            .or_default()
            .entry(r.episode)
            .or_default()
            .push(r.reward);
    }
    let series = ORDER
        .iter()
        .filter_map(|l| by.get(l).map(|eps| (l, eps)))
        .map(|(l, eps)| {
            let (mean, sd): (Vec<f64>, Vec<f64>) = eps.values().map(|xs| mean_sd(xs)).unzip();
            Series {
                name: match *l {
                    "ts" => "task-sensitive".into(),
                    "default" => "default (Pasula)".into(),
                    "nn" => "nearest neighbour".into(),
                    x => x.to_string(),
                },
                mean,
                sd,
                dashed: false,
            }
        })
        .collect();
    let mut references = vec![("optimum".to_string(), optimum)];
    if let Some(c) = ceiling {
        references.push(("ε-limited ceiling".to_string(), c));
    }
    Figure {
        title: format!("{name}: episode reward (mean ± σ over runs)"),
        y_label: "episode reward".into(),
        series,
        references,
        ..Figure::default()
    }
}

/// The learners' summary table of a protocol.
fn summary_table(s: &BTreeMap<String, crate::report::LearnerSummary>) -> String {
    let mut t = String::from(
        "| learner | final reward (mean ± sd) | actions (final) | model size | learning s |\n|---|---|---|---|---|\n",
    );
    for l in ORDER {
        if let Some(x) = s.get(l) {
            t.push_str(&format!(
                "| {l} | {:.2} ± {:.2} | {:.2} ± {:.2} | {:.1} ± {:.1} | {:.1} |\n",
                x.final_reward_mean,
                x.final_reward_sd,
                x.actions_mean,
                x.actions_sd,
                x.model_size_mean,
                x.model_size_sd,
                x.learn_seconds
            ));
        }
    }
    t
}

/// Every rule agent's final rules as `rules/<world>-<learner>-run<r>.rk`, and
/// what they learned (see [`crate::report::rulestats`]): the outcomes that
/// lump a joint's discovery with repeats on the already open joint, which is
/// where the default and the task-sensitive learner differ.
fn rules_section(p: &Protocol, out: &Outcome, res: &mut Results) -> Result<(), ExperimentError> {
    let rel = Relational::new(p.world)?;
    let mut per: BTreeMap<&str, Vec<RuleSetStats>> = BTreeMap::new();
    for t in &out.trained {
        let Some(agent) = t.agent.rule_agent() else {
            continue;
        };
        let text = write_rules(rel.vocab(), agent.model().rules(), true);
        let file = format!("rules/{}-{}-run{}.rk", p.name, t.learner.name(), t.run);
        res.files.push((PathBuf::from(file), text));
        per.entry(t.learner.name())
            .or_default()
            .push(rule_set_stats(rel.vocab(), agent, p.options.step_cost));
    }
    if per.is_empty() {
        return Ok(());
    }
    let mut rows = String::from(
        "| learner | rules | mixed outcomes | failures they explain | attracting rules |\n|---|---|---|---|---|\n",
    );
    let mut js = serde_json::Map::new();
    let mut examples = String::new();
    for (l, xs) in &per {
        let m = |f: &dyn Fn(&RuleSetStats) -> usize| {
            mean_sd(&xs.iter().map(|x| f(x) as f64).collect::<Vec<_>>())
        };
        let (r, mo, mf, at) = (
            m(&|x| x.rules),
            m(&|x| x.mixed_outcomes),
            m(&|x| x.mixed_failures),
            m(&|x| x.attracting),
        );
        rows.push_str(&format!(
            "| {l} | {:.1} ± {:.1} | {:.1} ± {:.1} | {:.1} ± {:.1} | {:.1} ± {:.1} |\n",
            r.0, r.1, mo.0, mo.1, mf.0, mf.1, at.0, at.1
        ));
        js.insert(
            (*l).into(),
            json!({"rules_mean": r.0, "mixed_outcomes_mean": mo.0,
                   "mixed_failures_mean": mf.0, "attracting_mean": at.0}),
        );
        if let Some(e) = xs.iter().find_map(|x| x.example.as_ref()) {
            examples.push_str(&format!("- {l}: `{e}`\n"));
        }
    }
    res.summary
        .insert(format!("{}_rules", p.name), Json::Object(js));
    res.report.push_str(&format!(
        "### What the rule learners learned ({})\n\nPer run, over each agent's own experiences: *mixed outcomes* are (rule, outcome) pairs that explain both a joint's discovery (ρ = +1) and a repeat on the already open joint (ρ = −0.1, the outcome's literals already hold, so it still \"reproduces\" s′); *attracting rules* are those among them valued above the step reward, which the greedy agent keeps choosing. Pasula's likelihood is the same for both readings; the task-sensitive variance term is not. Rules: `rules/{}-<learner>-run<r>.rk`.\n\n{rows}\n{}{}",
        p.name,
        p.name,
        if examples.is_empty() {
            ""
        } else {
            "The mixed outcome that explains the most failures, first run that has one:\n\n"
        },
        if examples.is_empty() {
            String::new()
        } else {
            examples + "\n"
        },
    ));
    Ok(())
}
