//! Per-episode records and their summary statistics.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// One episode of one learner in one run of one experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// Experiment name (`chain`, `furniture`, `generalize`).
    pub experiment: String,
    /// Run index (0-based).
    pub run: usize,
    /// Learner name (`random`, `nn`, `default`, `ts`).
    pub learner: String,
    /// Episode index (1-based).
    pub episode: usize,
    /// Exploration rate used in this episode.
    pub epsilon: f64,
    /// Episode reward as the paper defines it: (Σρ + bonus) / actions.
    pub reward: f64,
    /// Sum of the step rewards (without the bonus).
    pub reward_sum: f64,
    /// Number of actions taken.
    pub actions: usize,
    /// Joints found / joints of the object.
    pub joints_found: usize,
    /// Joints of the object.
    pub joints: usize,
    /// Whether the episode hit the action cap.
    pub capped: bool,
    /// Model size at the end of the episode (rules, or stored experiences).
    pub model_size: usize,
    /// Number of re-learning calls in the episode.
    pub relearns: usize,
    /// Experiences the agent failed to learn from in the episode (storing
    /// or re-learning returned an error; the agent went on with its
    /// previous model).
    pub learn_errors: usize,
    /// The first of those errors, if any (not a CSV column).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learn_error: Option<String>,
    /// Seconds spent learning in the episode.
    pub learn_seconds: f64,
    /// Number of parts of the object.
    pub parts: usize,
}

const CSV_HEADER: &str = "experiment,run,learner,episode,epsilon,reward,reward_sum,actions,joints_found,joints,capped,model_size,relearns,learn_errors,learn_seconds,parts";

/// The records as CSV (one header line, one row per record).
pub fn write_csv(records: &[EpisodeRecord]) -> String {
    let mut s = String::with_capacity(records.len() * 80 + 200);
    s.push_str(CSV_HEADER);
    s.push('\n');
    for r in records {
        let _ = writeln!(
            s,
            "{},{},{},{},{:.6},{:.6},{:.6},{},{},{},{},{},{},{},{:.6},{}",
            r.experiment,
            r.run,
            r.learner,
            r.episode,
            r.epsilon,
            r.reward,
            r.reward_sum,
            r.actions,
            r.joints_found,
            r.joints,
            r.capped,
            r.model_size,
            r.relearns,
            r.learn_errors,
            r.learn_seconds,
            r.parts
        );
    }
    s
}

/// Mean and (sample, n−1) standard deviation; (NaN, NaN) for no values and
/// sd 0 for one value.
pub fn mean_sd(xs: &[f64]) -> (f64, f64) {
    if xs.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    if xs.len() == 1 {
        return (m, 0.0);
    }
    let v = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0);
    (m, v.sqrt())
}

/// Summary of one learner in one experiment (the keys of `summary.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearnerSummary {
    /// Mean over runs of the mean episode reward of the last `final_window` episodes.
    pub final_reward_mean: f64,
    /// Standard deviation of that over runs.
    pub final_reward_sd: f64,
    /// Mean over runs of the mean number of actions of the last episodes.
    pub actions_mean: f64,
    /// Standard deviation of that over runs.
    pub actions_sd: f64,
    /// Mean over runs of the model size at the end of the run.
    pub model_size_mean: f64,
    /// Standard deviation of that over runs.
    pub model_size_sd: f64,
    /// Mean over runs of the total learning time.
    pub learn_seconds: f64,
    /// Number of runs.
    pub runs: usize,
    /// Episodes that hit the action cap.
    pub capped_episodes: usize,
    /// Experiences the agents failed to learn from, over all runs.
    pub learn_errors: usize,
}

/// Per-run statistics of one learner.
struct RunStats {
    reward: f64,
    actions: f64,
    size: f64,
    secs: f64,
    capped: usize,
    errors: usize,
}

/// Summaries per learner over the records of one experiment; "final" means
/// the mean over the last `final_window` episodes of each run.
pub fn summarize(
    records: &[EpisodeRecord],
    final_window: usize,
) -> BTreeMap<String, LearnerSummary> {
    let mut by: BTreeMap<(String, usize), Vec<&EpisodeRecord>> = BTreeMap::new();
    for r in records {
        by.entry((r.learner.clone(), r.run)).or_default().push(r);
    }
    let mut per_learner: BTreeMap<String, Vec<RunStats>> = BTreeMap::new();
    for ((learner, _), mut eps) in by {
        eps.sort_by_key(|r| r.episode);
        let tail = &eps[eps.len().saturating_sub(final_window.max(1))..];
        let rew: Vec<f64> = tail.iter().map(|r| r.reward).collect();
        let act: Vec<f64> = tail.iter().map(|r| r.actions as f64).collect();
        let size = eps.last().map_or(0.0, |r| r.model_size as f64);
        let secs: f64 = eps.iter().map(|r| r.learn_seconds).sum();
        let capped = eps.iter().filter(|r| r.capped).count();
        let errors = eps.iter().map(|r| r.learn_errors).sum();
        per_learner.entry(learner).or_default().push(RunStats {
            reward: mean_sd(&rew).0,
            actions: mean_sd(&act).0,
            size,
            secs,
            capped,
            errors,
        });
    }
    per_learner
        .into_iter()
        .map(|(learner, runs)| {
            let col = |f: fn(&RunStats) -> f64| -> Vec<f64> { runs.iter().map(f).collect() };
            let (rm, rs) = mean_sd(&col(|r| r.reward));
            let (am, as_) = mean_sd(&col(|r| r.actions));
            let (mm, ms) = mean_sd(&col(|r| r.size));
            let (ls, _) = mean_sd(&col(|r| r.secs));
            (
                learner,
                LearnerSummary {
                    final_reward_mean: rm,
                    final_reward_sd: rs,
                    actions_mean: am,
                    actions_sd: as_,
                    model_size_mean: mm,
                    model_size_sd: ms,
                    learn_seconds: ls,
                    runs: runs.len(),
                    capped_episodes: runs.iter().map(|r| r.capped).sum(),
                    learn_errors: runs.iter().map(|r| r.errors).sum(),
                },
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(
        learner: &str,
        run: usize,
        episode: usize,
        reward: f64,
        actions: usize,
        size: usize,
    ) -> EpisodeRecord {
        EpisodeRecord {
            experiment: "chain".into(),
            run,
            learner: learner.into(),
            episode,
            epsilon: 0.5,
            reward,
            reward_sum: reward * actions as f64,
            actions,
            joints_found: 2,
            joints: 2,
            capped: false,
            model_size: size,
            relearns: 1,
            learn_errors: 0,
            learn_error: None,
            learn_seconds: 0.5,
            parts: 4,
        }
    }

    #[test]
    fn summary_uses_the_last_episodes_and_spreads_over_runs() {
        let mut rs = Vec::new();
        for run in 0..2 {
            for ep in 1..=10 {
                let r = if ep > 5 { 3.0 + run as f64 } else { 0.0 };
                rs.push(rec("ts", run, ep, r, 2 + run, 10 * (run + 1)));
            }
        }
        let s = summarize(&rs, 5);
        let ts = &s["ts"];
        assert!((ts.final_reward_mean - 3.5).abs() < 1e-12);
        assert!((ts.final_reward_sd - 0.5f64.sqrt()).abs() < 1e-12);
        assert!((ts.actions_mean - 2.5).abs() < 1e-12);
        assert!((ts.model_size_mean - 15.0).abs() < 1e-12);
        assert!((ts.learn_seconds - 5.0).abs() < 1e-12);
        assert_eq!(ts.runs, 2);
    }

    #[test]
    fn csv_has_one_row_per_record_and_a_header() {
        let rs = vec![rec("nn", 0, 1, 1.0, 3, 4), rec("nn", 0, 2, 2.0, 2, 5)];
        let csv = write_csv(&rs);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[0].split(',').count(), lines[1].split(',').count());
        assert!(lines[2].starts_with("chain,0,nn,2,"));
    }

    #[test]
    fn mean_sd_edge_cases() {
        assert!(mean_sd(&[]).0.is_nan());
        assert_eq!(mean_sd(&[2.0]), (2.0, 0.0));
        assert_eq!(mean_sd(&[1.0, 3.0]), (2.0, 2f64.sqrt()));
    }
}
