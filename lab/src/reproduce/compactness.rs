//! Compactness: non-default rules (TS, default) against the unique
//! experiences NN stores.

use super::Results;
use crate::experiment::{Learner, Outcome};
use crate::report::{EpisodeRecord, mean_sd};
use serde_json::{Value as Json, json};
use std::collections::BTreeMap;

/// The paper's chain numbers.
pub(super) const PAPER_CHAIN: &str = "TS 25.0 ± 9.6 vs NN 210.8 ± 34.9";
/// The paper's furniture numbers.
pub(super) const PAPER_FURNITURE: &str = "TS 34.0 ± 3.8 vs NN 567.8 ± 94.4";

/// One row of the compactness table: the models as they are now.
pub(super) struct Row {
    label: &'static str,
    json: Json,
    row: String,
}

/// Measure the models of `out` now (TS rules, default rules, NN stored
/// experiences) against what NN saw: the actions of its records in `recs`
/// (every action is an experience, so NN cannot store more).
pub(super) fn row<'a>(
    label: &'static str,
    out: &Outcome,
    recs: impl IntoIterator<Item = &'a EpisodeRecord>,
    paper: &str,
) -> Row {
    let size = |l: Learner| -> Vec<f64> {
        out.trained
            .iter()
            .filter(|t| t.learner == l)
            .map(|t| t.agent.model_size() as f64)
            .collect()
    };
    let (tm, ts) = mean_sd(&size(Learner::Ts));
    let (nm, ns) = mean_sd(&size(Learner::Nn));
    let (dm, ds) = mean_sd(&size(Learner::Default));
    let mut seen: BTreeMap<usize, f64> = out.trained.iter().map(|t| (t.run, 0.0)).collect();
    for r in recs {
        if r.learner == Learner::Nn.name()
            && let Some(n) = seen.get_mut(&r.run)
        {
            *n += r.actions as f64;
        }
    }
    let (am, _) = mean_sd(&seen.into_values().collect::<Vec<_>>());
    Row {
        label,
        json: json!({"ts_rules_mean": tm, "ts_rules_sd": ts, "default_rules_mean": dm,
                     "default_rules_sd": ds, "nn_experiences_mean": nm, "nn_experiences_sd": ns,
                     "nn_actions_mean": am, "ratio_nn_over_ts": nm / tm}),
        row: format!(
            "| {label} | {tm:.1} ± {ts:.1} | {nm:.1} ± {ns:.1} | {am:.1} | {:.1} | {paper} |\n",
            nm / tm
        ),
    }
}

/// The compactness table and summary entry of `rows`.
pub(super) fn table(rows: Vec<Row>, res: &mut Results) {
    let mut c = serde_json::Map::new();
    let mut table = String::from(
        "| models | TS rules (mean ± sd) | NN stored experiences (mean ± sd) | NN experiences seen | ratio | paper |\n|---|---|---|---|---|---|\n",
    );
    for r in rows {
        c.insert(r.label.into(), r.json);
        table.push_str(&r.row);
    }
    res.summary.insert("compactness".into(), Json::Object(c));
    res.report.push_str(&format!(
        "## compactness (non-default rules vs unique experiences)\n\n{table}\n\
         `chain` and `furniture` count the models at the end of the 30 training episodes \
         (experiments A and B); `chain_after_generalize` counts the chain models again after \
         the generalisation test, which keeps learning on the long chains. The paper reports \
         the chain numbers in its generalisation section (§VI-B.1) without saying which. \
         *NN experiences seen* is the number of actions NN took in a run (mean over runs), \
         an upper bound on what it can store: the paper's 210.8 stored chain experiences \
         imply at least that many actions.\n\n"
    ));
}
