//! The paper's experiments as one suite (docs/experiments.md): the chain
//! (Fig. 4) and furniture (Fig. 5) protocols, the generalisation test,
//! the compactness comparison and the planning task (§10), with their records, `summary.json`, the
//! learning-curve figures, every rule agent's final rules and `REPORT.md`.
//!
//! `relkin experiment` and `relkin reproduce` are thin wrappers around
//! [`run`] and [`Results::write`]:
//!
//! ```no_run
//! use relkin_lab::reproduce::{self, Suite, SuiteOptions};
//! let opts = SuiteOptions::default().symbolic().runs(2).episodes(8);
//! let res = reproduce::run(Suite::All, &opts, &|_stage, _done, _total| {}).unwrap();
//! res.write("results", &opts, "a short symbolic reproduction").unwrap();
//! ```

mod compactness;
mod generalize;
mod task;
mod world;

pub use task::{TaskSummary, task_summary};

use crate::experiment::{Backend, ExperimentError, Learner, Protocol, ScoreOverride};
use crate::report::{EpisodeRecord, Figure};
use relkin_agents::{Relearn, Ties};
use relkin_engine::io::write_atomic;
use relkin_sim::world::WorldKind;
use serde_json::Value as Json;
use std::path::{Path, PathBuf};

/// Which part of the suite to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Suite {
    /// Fig. 4: 4-box chains, every learner.
    Chain,
    /// Fig. 5: cupboards, every learner.
    Furniture,
    /// The chain protocol, then its models applied to chains of 7–10 boxes.
    Generalize,
    /// Rules (TS) vs stored unique experiences (NN): needs every experiment,
    /// since the chain models are counted again after the generalisation test.
    Compactness,
    /// The task "reveal the prismatic joint": the greedy task-sensitive
    /// learner against the same learner planning with its rules (and
    /// random), on the chain protocol's chains (docs/experiments.md §10).
    Prismatic,
    /// Everything, one report (`relkin reproduce`).
    All,
}

/// The options of the suite, shared by every experiment in it.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct SuiteOptions {
    /// Independent runs.
    pub runs: usize,
    /// Episodes per run.
    pub episodes: usize,
    /// Seed of everything.
    pub seed: u64,
    /// The simulator.
    pub backend: Backend,
    /// The relearn trigger of the rule agents.
    pub relearn: Relearn,
    /// Independent search runs per re-learning of the rule agents.
    pub restarts: usize,
    /// How the rule agents break ties.
    pub ties: Ties,
    /// Largest number of cupboard elements (1–4).
    pub max_elements: usize,
    /// Action cap per episode.
    pub action_cap: usize,
    /// Chains per run in the generalisation test.
    pub generalize_chains: usize,
    /// The learners (`None`: all four).
    pub learners: Option<Vec<Learner>>,
    /// Changes to the rule learners' score parameters (none: the paper's).
    pub score: ScoreOverride,
}

impl Default for SuiteOptions {
    /// The paper's protocol: 5 runs × 30 episodes, seed 2014, physics, the
    /// likely trigger, 3 search runs per re-learning, evidence ties, 20 long
    /// chains per run.
    fn default() -> Self {
        let p = Protocol::paper(WorldKind::Chain, 2014);
        SuiteOptions {
            runs: p.runs,
            episodes: p.episodes,
            seed: p.seed,
            backend: p.backend,
            relearn: p.relearn,
            restarts: p.restarts,
            ties: p.ties,
            max_elements: p.max_elements,
            action_cap: p.action_cap,
            generalize_chains: 20,
            learners: None,
            score: ScoreOverride::default(),
        }
    }
}

impl SuiteOptions {
    /// Use the symbolic twin instead of physics.
    pub fn symbolic(mut self) -> Self {
        self.backend = Backend::Symbolic;
        self
    }
    /// Independent runs.
    pub fn runs(mut self, n: usize) -> Self {
        self.runs = n;
        self
    }
    /// Episodes per run.
    pub fn episodes(mut self, n: usize) -> Self {
        self.episodes = n;
        self
    }
    /// Seed of everything.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// The simulator.
    pub fn backend(mut self, b: Backend) -> Self {
        self.backend = b;
        self
    }
    /// The relearn trigger.
    pub fn relearn(mut self, r: Relearn) -> Self {
        self.relearn = r;
        self
    }
    /// Search runs per re-learning (at least 1).
    pub fn restarts(mut self, n: usize) -> Self {
        self.restarts = n.max(1);
        self
    }
    /// Tie-breaking of the rule agents.
    pub fn ties(mut self, t: Ties) -> Self {
        self.ties = t;
        self
    }
    /// Largest number of cupboard elements.
    pub fn max_elements(mut self, n: usize) -> Self {
        self.max_elements = n;
        self
    }
    /// Action cap per episode.
    pub fn action_cap(mut self, n: usize) -> Self {
        self.action_cap = n;
        self
    }
    /// Chains per run in the generalisation test.
    pub fn generalize_chains(mut self, n: usize) -> Self {
        self.generalize_chains = n;
        self
    }
    /// Only these learners.
    pub fn learners(mut self, l: Vec<Learner>) -> Self {
        self.learners = Some(l);
        self
    }

    /// Change the rule learners' score parameters.
    pub fn score(mut self, s: ScoreOverride) -> Self {
        self.score = s;
        self
    }

    /// The protocol of one world under these options.
    pub fn protocol(&self, world: WorldKind) -> Protocol {
        let mut p = Protocol::paper(world, self.seed);
        p.runs = self.runs;
        p.episodes = self.episodes;
        p.backend = self.backend;
        p.relearn = self.relearn;
        p.restarts = self.restarts.max(1);
        p.ties = self.ties;
        p.score = self.score;
        p.max_elements = self.max_elements;
        p.action_cap = self.action_cap;
        if let Some(l) = &self.learners {
            p.learners = l.clone();
        }
        p
    }
}

/// Progress of the suite: `(stage, episodes done, episodes in all)`, called
/// after every episode; the stage is the experiment's name.
pub type Progress<'a> = &'a (dyn Fn(&str, usize, usize) + Sync);

/// What a suite produced: the records, `summary.json`'s object, the body of
/// `REPORT.md`, the learning-curve figures and the rule agents' final rules.
#[derive(Default)]
#[non_exhaustive]
pub struct Results {
    /// Every episode record (chain, furniture, generalize, prismatic, in
    /// that order).
    pub records: Vec<EpisodeRecord>,
    /// The summary (one key per experiment and table).
    pub summary: serde_json::Map<String, Json>,
    /// The report's sections (Markdown).
    pub report: String,
    /// Files (path relative to the output folder, contents): the rule
    /// agents' final rules `rules/<experiment>-<learner>-run<r>.rk`.
    pub files: Vec<(PathBuf, String)>,
    /// Figures (path relative to the output folder, figure): `<world>.png`.
    pub figures: Vec<(PathBuf, Figure)>,
}

impl Results {
    /// Write everything into `out`: `episodes.csv`, `summary.json`,
    /// `REPORT.md` (headed by `title` and the options), the figures (with
    /// the `render` feature) and `rules/`; every file atomically.
    pub fn write(
        &self,
        out: impl AsRef<Path>,
        opts: &SuiteOptions,
        title: &str,
    ) -> Result<(), ExperimentError> {
        let out = out.as_ref();
        let io = |p: &Path, e: std::io::Error| {
            ExperimentError::Io(format!("writing {}: {e}", p.display()))
        };
        std::fs::create_dir_all(out).map_err(|e| io(out, e))?;
        for (rel, bytes) in &self.files {
            let p = out.join(rel);
            if let Some(d) = p.parent() {
                std::fs::create_dir_all(d).map_err(|e| io(d, e))?;
            }
            write_atomic(&p, bytes).map_err(|e| io(&p, e))?;
        }
        #[cfg(feature = "render")]
        for (rel, fig) in &self.figures {
            crate::report::draw_png(fig, &out.join(rel))
                .map_err(|e| ExperimentError::Io(e.to_string()))?;
        }
        let csv = out.join("episodes.csv");
        write_atomic(&csv, crate::report::write_csv(&self.records)).map_err(|e| io(&csv, e))?;
        let summary = serde_json::to_string_pretty(&Json::Object(self.summary.clone()))
            .map_err(|e| ExperimentError::Io(e.to_string()))?;
        let sp = out.join("summary.json");
        write_atomic(&sp, summary + "\n").map_err(|e| io(&sp, e))?;
        let rp = out.join("REPORT.md");
        write_atomic(&rp, self.report_md(opts, title)).map_err(|e| io(&rp, e))?;
        Ok(())
    }

    /// `REPORT.md`: a header with the options, then the sections.
    pub fn report_md(&self, opts: &SuiteOptions, title: &str) -> String {
        format!(
            "# relkin: {title}\n\nSeed {}, {} runs × {} episodes, {} simulator, relearn trigger `{}`, ties `{}`, {} search run(s) per re-learning{}. Files: `episodes.csv`, `summary.json`.\n\n{}",
            opts.seed,
            opts.runs,
            opts.episodes,
            match opts.backend {
                Backend::Symbolic => "symbolic",
                Backend::Physics => "physics",
            },
            relearn_name(opts.relearn),
            ties_name(opts.ties),
            opts.restarts.max(1),
            score_note(&opts.score),
            self.report
        )
    }
}

/// The score changes of a report header (empty for the paper's scores).
fn score_note(s: &ScoreOverride) -> String {
    let parts: Vec<String> = [("α", s.alpha), ("p_min", s.p_min), ("β", s.beta)]
        .into_iter()
        .filter_map(|(n, v)| v.map(|v| format!("{n} = {v}")))
        .collect();
    if parts.is_empty() {
        String::new()
    } else {
        format!(", score {}", parts.join(", "))
    }
}

/// A report paragraph on the experiences the agents failed to learn from
/// (empty when there were none): the count per learner and the first message.
pub(crate) fn learn_errors_note(records: &[EpisodeRecord]) -> String {
    let mut by: std::collections::BTreeMap<&str, (usize, Option<&str>)> = Default::default();
    for r in records.iter().filter(|r| r.learn_errors > 0) {
        let e = by.entry(r.learner.as_str()).or_default();
        e.0 += r.learn_errors;
        e.1 = e.1.or(r.learn_error.as_deref());
    }
    if by.is_empty() {
        return String::new();
    }
    let list: Vec<String> = by
        .iter()
        .map(|(l, (n, m))| format!("{l} {n} (first: {})", m.unwrap_or("?")))
        .collect();
    format!(
        "**Learning errors** (experiences an agent could not learn from; it went on with its previous model): {}.\n\n",
        list.join("; ")
    )
}

/// The name of a relearn trigger in reports and on the command line.
pub fn relearn_name(r: Relearn) -> &'static str {
    match r {
        Relearn::Loose => "loose",
        Relearn::RewardAware => "reward",
        Relearn::Strict => "strict",
        Relearn::Likely => "likely",
    }
}

/// The name of a tie-break in reports and on the command line.
pub fn ties_name(t: Ties) -> &'static str {
    match t {
        Ties::Random => "random",
        Ties::Evidence => "evidence",
    }
}

/// Run part of the suite (or all of it); `progress` is called after every
/// episode.
pub fn run(
    which: Suite,
    opts: &SuiteOptions,
    progress: Progress<'_>,
) -> Result<Results, ExperimentError> {
    let mut res = Results::default();
    match which {
        Suite::Chain => {
            world::run_world(WorldKind::Chain, opts, &mut res, progress)?;
        }
        Suite::Furniture => {
            world::run_world(WorldKind::Furniture, opts, &mut res, progress)?;
        }
        Suite::Generalize => {
            let (p, mut out) = world::run_world(WorldKind::Chain, opts, &mut res, progress)?;
            generalize::run(&p, &mut out, opts, &mut res, progress)?;
        }
        Suite::Prismatic => {
            task::run(opts, &mut res, progress)?;
        }
        Suite::Compactness => every_experiment(opts, &mut res, progress)?,
        Suite::All => {
            every_experiment(opts, &mut res, progress)?;
            task::run(opts, &mut res, progress)?;
        }
    }
    Ok(res)
}

/// Chain, furniture, generalize and compactness: compactness counts the
/// models at the end of the chain and furniture runs, and the chain models
/// again after generalize has gone on learning.
fn every_experiment(
    opts: &SuiteOptions,
    res: &mut Results,
    progress: Progress<'_>,
) -> Result<(), ExperimentError> {
    let (p, mut c) = world::run_world(WorldKind::Chain, opts, res, progress)?;
    let (_, f) = world::run_world(WorldKind::Furniture, opts, res, progress)?;
    let mut rows = vec![
        compactness::row("chain", &c, &c.records, compactness::PAPER_CHAIN),
        compactness::row("furniture", &f, &f.records, compactness::PAPER_FURNITURE),
    ];
    generalize::run(&p, &mut c, opts, res, progress)?;
    let long = res.records.iter().filter(|r| r.experiment == "generalize");
    let seen = c.records.iter().chain(long);
    rows.push(compactness::row(
        "chain_after_generalize",
        &c,
        seen,
        compactness::PAPER_CHAIN,
    ));
    compactness::table(rows, res);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_report_names_learning_errors_only_when_there_are_some() {
        let rec = |learner: &str, n: usize, msg: Option<&str>| EpisodeRecord {
            experiment: "chain".into(),
            run: 0,
            learner: learner.into(),
            episode: 1,
            epsilon: 0.5,
            reward: 0.0,
            reward_sum: 0.0,
            actions: 3,
            joints_found: 0,
            joints: 2,
            capped: false,
            model_size: 0,
            relearns: 0,
            learn_errors: n,
            learn_error: msg.map(String::from),
            learn_seconds: 0.0,
            parts: 4,
        };
        assert_eq!(learn_errors_note(&[rec("ts", 0, None)]), "");
        let note = learn_errors_note(&[
            rec("ts", 2, Some("re-learning: bad")),
            rec("ts", 1, Some("later")),
            rec("nn", 0, None),
        ]);
        assert!(note.contains("ts 3 (first: re-learning: bad)"), "{note}");
        assert!(!note.contains("nn"), "{note}");
    }
}
