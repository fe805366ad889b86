//! The generalisation test: the chain models applied to chains of 7–10
//! boxes, learning on.

use super::{Progress, Results, SuiteOptions};
use crate::experiment::{self, ExperimentError, Outcome, Protocol};
use crate::report::{EpisodeRecord, mean_sd, summarize};
use serde_json::{Value as Json, json};

/// Mean and sd of the actions over every chain of a learner (pooled over runs).
fn pooled(records: &[EpisodeRecord], learner: &str) -> (f64, f64) {
    let xs: Vec<f64> = records
        .iter()
        .filter(|r| r.learner == learner)
        .map(|r| r.actions as f64)
        .collect();
    mean_sd(&xs)
}

/// Run the test on the trained chain agents of `out` and add its records,
/// summary and report section to `res`.
pub(super) fn run(
    p: &Protocol,
    out: &mut Outcome,
    opts: &SuiteOptions,
    res: &mut Results,
    progress: Progress<'_>,
) -> Result<(), ExperimentError> {
    let n = opts.generalize_chains;
    let recs = experiment::generalize(p, &mut out.trained, n, 7..=10, &|d, t| {
        progress("generalize", d, t)
    })?;
    let s = summarize(&recs, n);
    let mut g = serde_json::Map::new();
    let mut rows = String::from(
        "| learner | actions on 7–10 chains (mean ± σ over chains) | final reward |\n|---|---|---|\n",
    );
    for (l, x) in &s {
        let (m, sd) = pooled(&recs, l);
        let mut v = serde_json::to_value(x).unwrap_or(Json::Null);
        if let Json::Object(map) = &mut v {
            map.insert("actions_pooled_mean".into(), json!(m));
            map.insert("actions_pooled_sd".into(), json!(sd));
            map.insert(
                "chains".into(),
                json!(recs.iter().filter(|r| &r.learner == l).count()),
            );
        }
        g.insert(l.clone(), v);
        rows.push_str(&format!(
            "| {l} | {m:.2} ± {sd:.2} | {:.2} |\n",
            x.final_reward_mean
        ));
    }
    res.summary.insert("generalize".into(), Json::Object(g));
    res.report.push_str(&format!(
        "## generalize ({n} chains of 7–10 boxes per run, learning on, ε = e⁻³)\n\nPaper: TS 2.1 (σ 0.3), NN 5.8 (σ 3.8) actions.\n\n{rows}\n{}",
        super::learn_errors_note(&recs)
    ));
    res.records.extend(recs);
    Ok(())
}
