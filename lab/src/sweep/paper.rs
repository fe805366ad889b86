//! The built-in kind: the paper's protocols (docs/experiments.md) as sweep
//! cells, one learner per cell, run through [`crate::reproduce::run`].

use super::kind::{CellOutput, CellProgress, ExperimentKind};
use super::value::{ParamDef, ParamType, Params, Value};
use crate::experiment::{Backend, Learner, ScoreOverride};
use crate::report::{EpisodeRecord, mean_sd, summarize};
use crate::reproduce::{self, Suite, SuiteOptions};
use relkin_agents::{Relearn, Ties};
use std::path::Path;

/// The paper's experiments: `chain` (Fig. 4), `furniture` (Fig. 5) and
/// `generalize` (the chain protocol, then chains of 7–10 boxes).
pub struct PaperKind;

/// Episodes of the final window of `final_reward` (as in `summary.json` of
/// `relkin experiment`).
const FINAL_WINDOW: usize = 5;

fn int(name: &'static str, min: i64, default: i64, doc: &'static str) -> ParamDef {
    ParamDef {
        name,
        ty: ParamType::Int { min, max: i64::MAX },
        default: Value::Int(default),
        doc,
    }
}

fn choice(
    name: &'static str,
    names: Vec<&'static str>,
    default: &str,
    doc: &'static str,
) -> ParamDef {
    ParamDef {
        name,
        ty: ParamType::Choice(names),
        default: Value::Str(default.into()),
        doc,
    }
}

fn float(name: &'static str, min: f64, max: f64, default: f64, doc: &'static str) -> ParamDef {
    ParamDef {
        name,
        ty: ParamType::Float { min, max },
        default: Value::Float(default),
        doc,
    }
}

impl ExperimentKind for PaperKind {
    fn name(&self) -> &str {
        "paper"
    }

    fn experiments(&self) -> Vec<String> {
        vec!["chain".into(), "furniture".into(), "generalize".into()]
    }

    fn parameters(&self) -> Vec<ParamDef> {
        let d = SuiteOptions::default();
        let n = |x: usize| i64::try_from(x).unwrap_or(i64::MAX);
        vec![
            choice(
                "learner",
                Learner::ALL.iter().map(|l| l.name()).collect(),
                "ts",
                "the learner of the cell",
            ),
            int(
                "seed",
                0,
                n(d.seed as usize),
                "seed of everything in the cell",
            ),
            int("runs", 1, n(d.runs), "independent runs (object sequences)"),
            int("episodes", 1, n(d.episodes), "episodes per run"),
            choice(
                "backend",
                vec!["symbolic", "physics"],
                "physics",
                "the simulator",
            ),
            choice(
                "relearn",
                vec!["loose", "reward", "strict", "likely"],
                reproduce::relearn_name(d.relearn),
                "the relearn trigger of the rule learners",
            ),
            choice(
                "ties",
                vec!["random", "evidence"],
                reproduce::ties_name(d.ties),
                "tie-breaking of the rule learners",
            ),
            int(
                "restarts",
                1,
                n(d.restarts),
                "independent search runs per re-learning",
            ),
            float(
                "alpha",
                0.0,
                f64::MAX,
                1e-5,
                "penalty weight α of the rule learners",
            ),
            float(
                "p_min",
                f64::MIN_POSITIVE,
                1.0,
                1e-7,
                "noise probability p_min of the rule learners",
            ),
            float(
                "beta",
                0.0,
                f64::MAX,
                30.0,
                "β of the task-sensitive learner (λ_NID = 100·β)",
            ),
            int("action_cap", 1, n(d.action_cap), "action cap per episode"),
            ParamDef {
                name: "max_elements",
                ty: ParamType::Int { min: 1, max: 4 },
                default: Value::Int(n(d.max_elements)),
                doc: "largest number of cupboard elements (furniture)",
            },
            int(
                "generalize_chains",
                1,
                n(d.generalize_chains),
                "long chains per run (generalize)",
            ),
        ]
    }

    fn metrics(&self) -> Vec<(&'static str, &'static str)> {
        vec![
            (
                "final_reward",
                "mean over runs of the mean episode reward of the last 5 episodes",
            ),
            ("final_reward_sd", "its standard deviation over the runs"),
            ("final_actions", "the same mean of the actions per episode"),
            (
                "model_size",
                "rules (or stored experiences) at the end, mean over runs",
            ),
            ("capped_episodes", "episodes that hit the action cap"),
            (
                "learn_errors",
                "experiences the learner could not learn from (it kept its previous model)",
            ),
            ("long_actions", "generalize: mean actions per long chain"),
            (
                "long_actions_sd",
                "generalize: their standard deviation over the chains",
            ),
            (
                "long_reward",
                "generalize: mean episode reward on the long chains",
            ),
        ]
    }

    fn run(
        &self,
        experiment: &str,
        params: &Params,
        dir: &Path,
        progress: CellProgress<'_>,
    ) -> Result<CellOutput, String> {
        let (suite, world) = match experiment {
            "chain" => (Suite::Chain, "chain"),
            "furniture" => (Suite::Furniture, "furniture"),
            "generalize" => (Suite::Generalize, "chain"),
            other => return Err(format!("the paper kind does not run `{other}`")),
        };
        let opts = options(params)?;
        let res =
            reproduce::run(suite, &opts, &|_, d, n| progress(d, n)).map_err(|e| e.to_string())?;
        let title = format!("sweep cell, {experiment}");
        res.write(dir, &opts, &title).map_err(|e| e.to_string())?;
        Ok(output(&res.records, world))
    }
}

/// The suite options of a cell.
fn options(p: &Params) -> Result<SuiteOptions, String> {
    let learner = p.name("learner")?;
    let learner = Learner::ALL
        .into_iter()
        .find(|l| l.name() == learner)
        .ok_or_else(|| format!("unknown learner `{learner}`"))?;
    let seed = u64::try_from(p.int("seed")?).map_err(|_| "`seed` must be ≥ 0".to_string())?;
    Ok(SuiteOptions::default()
        .learners(vec![learner])
        .seed(seed)
        .runs(p.count("runs")?)
        .episodes(p.count("episodes")?)
        .backend(match p.name("backend")? {
            "symbolic" => Backend::Symbolic,
            _ => Backend::Physics,
        })
        .relearn(match p.name("relearn")? {
            "loose" => Relearn::Loose,
            "reward" => Relearn::RewardAware,
            "strict" => Relearn::Strict,
            _ => Relearn::Likely,
        })
        .ties(match p.name("ties")? {
            "random" => Ties::Random,
            _ => Ties::Evidence,
        })
        .restarts(p.count("restarts")?)
        .score(ScoreOverride {
            alpha: Some(p.float("alpha")?),
            p_min: Some(p.float("p_min")?),
            beta: Some(p.float("beta")?),
        })
        .action_cap(p.count("action_cap")?)
        .max_elements(p.count("max_elements")?)
        .generalize_chains(p.count("generalize_chains")?))
}

/// A cell's metrics (its one learner) and timings from its records.
fn output(records: &[EpisodeRecord], world: &str) -> CellOutput {
    let mut out = CellOutput::default();
    let m = &mut out.metrics;
    let own: Vec<EpisodeRecord> = records
        .iter()
        .filter(|r| r.experiment == world)
        .cloned()
        .collect();
    if let Some(s) = summarize(&own, FINAL_WINDOW).into_values().next() {
        m.insert("final_reward".into(), s.final_reward_mean);
        m.insert("final_reward_sd".into(), s.final_reward_sd);
        m.insert("final_actions".into(), s.actions_mean);
        m.insert("model_size".into(), s.model_size_mean);
        m.insert("capped_episodes".into(), s.capped_episodes as f64);
    }
    if !own.is_empty() {
        let errors: usize = own.iter().map(|r| r.learn_errors).sum();
        m.insert("learn_errors".into(), errors as f64);
    }
    let long: Vec<&EpisodeRecord> = records
        .iter()
        .filter(|r| r.experiment == "generalize")
        .collect();
    if !long.is_empty() {
        let (a, sd) = mean_sd(&long.iter().map(|r| r.actions as f64).collect::<Vec<_>>());
        let (rw, _) = mean_sd(&long.iter().map(|r| r.reward).collect::<Vec<_>>());
        m.insert("long_actions".into(), a);
        m.insert("long_actions_sd".into(), sd);
        m.insert("long_reward".into(), rw);
    }
    let learn: f64 = records.iter().map(|r| r.learn_seconds).sum();
    out.timings.insert("learn_seconds".into(), learn);
    out
}
