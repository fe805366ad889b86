//! The learner: one rule set per action symbol, learned by hill climbing with
//! parallel restarts, merged into one [`RuleSet`] (docs/algorithm.md §8.1).
//!
//! Determinism: every (action, restart) run draws from its own ChaCha8
//! stream seeded from the user seed, the action's name and the restart
//! number (with [`LearnConfig::seed_streams`], run `r` of seed `s` draws the
//! stream of run 0 of seed `s + r`); candidate evaluation is a pure function of the rule and consumes
//! no randomness; the best restart is chosen by score with ties to the lowest
//! restart index. The result is therefore identical for identical input and
//! seed whatever the number of threads (round-log timings aside).

use crate::budget::Budget;
use crate::builder::with_setters;
use crate::data::{ActionData, DataError, by_action};
use crate::eval::{Evaluated, Evaluator, RuleEval, RuleSpec};
use crate::operators::OperatorWeights;
use crate::progress::{Cancel, Progress, ProgressEvent};
use crate::rule::{Rule, RuleSet};
use crate::score::{ScoreKind, ScoreParams, ScoreParts};
use crate::search::{self, RoundRow, SearchSettings, StopReason, Strategy};
use crate::state::SearchState;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use relkin_engine::{ExperienceSet, ObjectId, SymbolId, Vocabulary};
use std::collections::BTreeMap;
use std::fmt;
use std::io::Write;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Format of the per-round log.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum LogFormat {
    /// Comma-separated values with a header line.
    #[default]
    Csv,
    /// One JSON object per line.
    Jsonl,
}

/// Where the per-round log goes.
#[derive(Clone)]
pub enum LogTarget {
    /// A file (created or truncated).
    Path(PathBuf),
    /// A writer.
    Writer(Arc<Mutex<dyn Write + Send>>),
}

impl fmt::Debug for LogTarget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LogTarget::Path(p) => write!(f, "Path({p:?})"),
            LogTarget::Writer(_) => f.write_str("Writer(..)"),
        }
    }
}

/// The per-round log: one row per search round of every (action, restart)
/// run, written after learning in (action, restart, round) order. Columns:
/// `action, restart, round, operator, candidates, best_candidate, score,
/// improved, rules, seconds`.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct RoundLog {
    /// Format.
    pub format: LogFormat,
    /// Target.
    pub target: LogTarget,
}

impl RoundLog {
    /// A log in `format` to `target`.
    pub fn new(format: LogFormat, target: LogTarget) -> RoundLog {
        RoundLog { format, target }
    }
    /// A log file; the format is JSONL for `.jsonl`/`.json` names, else CSV.
    pub fn file(path: impl Into<PathBuf>) -> RoundLog {
        let path = path.into();
        let format = match path.extension().and_then(|e| e.to_str()) {
            Some("jsonl") | Some("json") => LogFormat::Jsonl,
            _ => LogFormat::Csv,
        };
        RoundLog {
            format,
            target: LogTarget::Path(path),
        }
    }
}

/// Learner configuration. [`LearnConfig::default`] is the paper's
/// task-sensitive setting with our default search budget: per action the
/// 8 searches that single runs with seeds 1 … 8 would do, the best kept
/// (see [`LearnConfig::seed_streams`]), so that the result never scores
/// below the best of those single runs. [`LearnConfig::classic`] is the
/// single run of earlier versions. Change either with the `with_*`
/// methods:
///
/// ```
/// use relkin_rules::{LearnConfig, ScoreParams};
///
/// let cfg = LearnConfig::with_score(ScoreParams::paper_pasula())
///     .with_seed(7)
///     .with_threads(Some(1));
/// assert_eq!(cfg.seed, 7);
/// ```
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct LearnConfig {
    /// The score.
    pub score: ScoreParams,
    /// Seed of every random choice.
    pub seed: u64,
    /// Independent runs per action; the best is kept.
    pub restarts: usize,
    /// How the runs of an action draw their random numbers: with `true`,
    /// run `r` uses the stream of the single run with seed `seed + r` (so the
    /// result is at least as good as each of the single runs with seeds
    /// `seed` … `seed + restarts − 1`, action by action); with `false`, runs
    /// `0 … restarts − 1` of seed `seed` (the classic streams).
    pub seed_streams: bool,
    /// Wall-time limit for the whole call, shared fairly among the actions
    /// ([`Budget`]: each gets its share of the time left when it starts, and
    /// leaves what it does not use to the next).
    pub time_limit: Option<Duration>,
    /// Round limit per (action, restart) run (default 100 000, REF's cap).
    pub max_rounds: Option<usize>,
    /// Search strategy.
    pub strategy: Strategy,
    /// Operator weights.
    pub weights: OperatorWeights,
    /// Where progress is reported (`None`: nowhere).
    pub progress: Option<Progress>,
    /// Per-round log.
    pub log: Option<RoundLog>,
    /// Number of threads (`None`: rayon's global pool).
    pub threads: Option<usize>,
    /// Merge identical experiences into weights.
    pub compress: bool,
    /// The function-literal gate (docs/algorithm.md §3.4, §10.1): function literals may not make a deictic reference
    /// unique (REF macro; off by default as measured).
    pub function_gate: bool,
    /// REF's quirk: no success-history bonus before 20 successes.
    pub compat_history: bool,
    /// Cap on ExplainExperiences candidates per application (0 = all).
    pub explain_limit: usize,
    /// Perturbations of a local optimum without improvement before a run
    /// ends ([`SearchSettings::kicks`]; 0: none).
    pub kicks: usize,
    /// A cancellation flag checked before every search round (`None`:
    /// never cancelled); a cancelled call returns the best rules found so
    /// far with [`StopReason::Interrupted`].
    pub cancel: Option<Cancel>,
    /// Objects the conservative method may name in its rules, each with
    /// its guard, a unary predicate true of that object alone in every
    /// state (relkin-pddl's `is-<c>` of a domain's constants); see
    /// [`crate::conservative_context`]. The search ignores it (it finds
    /// such deictic references itself). Default: none.
    pub constants: Vec<(ObjectId, SymbolId)>,
    /// How the rules are found: the search (default), or the conservative
    /// or safe contexts without a search. [`learn`] follows it.
    pub method: Method,
}

/// How [`learn`] finds the rules of each action.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Method {
    /// Hill climbing over rule sets (docs/algorithm.md).
    #[default]
    Search,
    /// No search: per action one rule whose context is every literal over
    /// the action's arguments that held in all of its pre-states (SAM's
    /// preconditions; [`crate::learn_conservative`]).
    Conservative,
    /// The conservative context plus the negation of every atom over the
    /// action's arguments that held in none of its pre-states (SAM's
    /// negative preconditions; `negative` of [`crate::conservative_context`]):
    /// a *safe* model, which applies an action only where every literal over
    /// its arguments is as in some experience, at the price of many
    /// preconditions the true action does not need.
    Safe,
}

impl Method {
    /// Every method, in the order of its documentation.
    pub const ALL: [Method; 3] = [Method::Search, Method::Conservative, Method::Safe];

    /// The name (`search`, `conservative`, `safe`): what `Display` prints and
    /// `FromStr` reads.
    pub fn name(self) -> &'static str {
        match self {
            Method::Search => "search",
            Method::Conservative => "conservative",
            Method::Safe => "safe",
        }
    }

    /// One line on what the method does (the command line's help).
    pub fn summary(self) -> &'static str {
        match self {
            Method::Search => "Hill climbing over rule sets",
            Method::Conservative => "SAM-style contexts, no search",
            Method::Safe => "SAM-style contexts with negative preconditions, no search",
        }
    }
}

impl std::fmt::Display for Method {
    /// [`Method::name`] (what [`Method`]'s `FromStr` reads).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Method {
    type Err = String;

    /// `search`, `conservative` or `safe`.
    fn from_str(s: &str) -> Result<Self, String> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| format!("must be `search`, `conservative` or `safe`, got `{s}`"))
    }
}

impl Default for LearnConfig {
    fn default() -> Self {
        LearnConfig {
            score: ScoreParams::paper_ts(),
            seed: 1,
            restarts: 8,
            seed_streams: true,
            time_limit: None,
            max_rounds: None,
            strategy: Strategy::Libprada,
            weights: OperatorWeights::improved(),
            progress: None,
            log: None,
            threads: None,
            compress: true,
            function_gate: false,
            compat_history: false,
            explain_limit: 0,
            kicks: 0,
            cancel: None,
            constants: Vec::new(),
            method: Method::Search,
        }
    }
}

impl LearnConfig {
    /// The default configuration with this score.
    pub fn with_score(score: ScoreParams) -> LearnConfig {
        LearnConfig {
            score,
            ..LearnConfig::default()
        }
    }
    /// One search run per action with seed 0 and the classic streams: the
    /// default of earlier versions (what `relkin learn --restarts 1 --seed
    /// 0` does), about 5–8 times cheaper than the default and often stuck
    /// in a worse local optimum.
    pub fn classic(score: ScoreParams) -> LearnConfig {
        LearnConfig {
            score,
            seed: 0,
            restarts: 1,
            seed_streams: false,
            ..LearnConfig::default()
        }
    }
    /// REF's search: mbrrl2's operator weights (no MergeRules), one run
    /// ([`LearnConfig::classic`] otherwise).
    pub fn reference(score: ScoreParams) -> LearnConfig {
        LearnConfig {
            weights: OperatorWeights::reference(),
            ..LearnConfig::classic(score)
        }
    }
}

with_setters!(LearnConfig {
    /// Set the score.
    with_score_params => score: ScoreParams,
    /// Set the seed of every random choice.
    with_seed => seed: u64,
    /// Set the independent runs per action (at least 1 is run).
    with_restarts => restarts: usize,
    /// Set how the runs draw their random numbers.
    with_seed_streams => seed_streams: bool,
    /// Set the wall-time limit of the whole call.
    with_time_limit => time_limit: Option<Duration>,
    /// Set the round limit per (action, restart) run (`None`: 100 000).
    with_max_rounds => max_rounds: Option<usize>,
    /// Set the search strategy.
    with_strategy => strategy: Strategy,
    /// Set the operator weights.
    with_weights => weights: OperatorWeights,
    /// Set the per-round log.
    with_log => log: Option<RoundLog>,
    /// Set the number of threads (`None`: rayon's global pool).
    with_threads => threads: Option<usize>,
    /// Merge identical experiences into weights (or not).
    with_compress => compress: bool,
    /// Set the function-literal gate (docs/algorithm.md §3.4).
    with_function_gate => function_gate: bool,
    /// Set REF's success-history quirk.
    with_compat_history => compat_history: bool,
    /// Set the cap on ExplainExperiences candidates (0 = all).
    with_explain_limit => explain_limit: usize,
    /// Set the perturbations of a local optimum per run (0: none).
    with_kicks => kicks: usize,
});

impl LearnConfig {
    /// Report progress to `p`.
    #[must_use]
    pub fn with_progress(mut self, p: Progress) -> LearnConfig {
        self.progress = Some(p);
        self
    }
    /// Stop (with [`StopReason::Interrupted`]) when `c` is set.
    #[must_use]
    pub fn with_cancel(mut self, c: Cancel) -> LearnConfig {
        self.cancel = Some(c);
        self
    }
}

/// Errors of [`learn`].
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// Bad experience data.
    #[error(transparent)]
    Data(#[from] DataError),
    /// Bad parameters.
    #[error("invalid parameter: {0}")]
    Params(String),
    /// Writing the round log failed.
    #[error("round log: {0}")]
    Log(#[from] std::io::Error),
    /// The thread pool could not be built.
    #[error("thread pool: {0}")]
    Threads(String),
}

/// What learning one action produced.
#[derive(Clone, Debug, PartialEq)]
pub struct ActionReport {
    /// The action symbol.
    pub action: SymbolId,
    /// Its name.
    pub name: String,
    /// Experiences of the action (positive weight).
    pub experiences: usize,
    /// Distinct experiences after compression.
    pub distinct: usize,
    /// Non-default rules learned.
    pub rules: usize,
    /// The score of the action's rule set.
    pub parts: ScoreParts,
    /// Why the winning run stopped.
    pub stop_reason: StopReason,
    /// Rounds of the winning run.
    pub rounds: usize,
    /// The winning restart.
    pub restart: usize,
    /// Rounds summed over all restarts.
    pub total_rounds: usize,
}

/// The result of [`learn`].
#[derive(Clone, Debug)]
pub struct LearnReport {
    /// The learned rules of every action, with per-action default rules.
    pub rules: RuleSet,
    /// The score, summed over actions.
    pub parts: ScoreParts,
    /// `Interrupted` if the call was cancelled, else `TimeLimit` if some run
    /// hit the time limit, else `RoundLimit` if some hit the round limit,
    /// else `LocalOptimum`.
    pub stop_reason: StopReason,
    /// Rounds of the winning runs, summed over actions.
    pub rounds: usize,
    /// Wall time.
    pub seconds: f64,
    /// Per action.
    pub per_action: Vec<ActionReport>,
}

fn fnv(s: &str) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in s.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

/// The random stream of run `restart` of action `name`.
pub fn run_seed(seed: u64, name: &str, restart: usize) -> u64 {
    let mut z =
        seed ^ fnv(name).rotate_left(17) ^ (restart as u64).wrapping_mul(0x9E3779B97F4A7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
    z ^ (z >> 31)
}

pub(crate) fn check_params(cfg: &LearnConfig) -> Result<(), LearnError> {
    let s = &cfg.score;
    let bad = |m: String| Err(LearnError::Params(m));
    if !(s.alpha >= 0.0 && s.alpha.is_finite()) {
        return bad(format!("alpha must be finite and ≥ 0, got {}", s.alpha));
    }
    for (n, p) in [("p_min", s.p_min), ("p_min_nid", s.p_min_nid)] {
        if !(0.0..=1.0).contains(&p) {
            return bad(format!("{n} must be in [0, 1], got {p}"));
        }
    }
    if let ScoreKind::TaskSensitive(t) = &s.kind {
        let all = t
            .betas
            .iter()
            .chain([&t.nid_factor, &t.beta_outcome, &t.beta_negrew]);
        for &b in all {
            if !(b >= 0.0 && b.is_finite()) {
                return bad(format!(
                    "task-sensitive weights must be finite and ≥ 0, got {b}"
                ));
            }
        }
    }
    if cfg.threads == Some(0) {
        return bad("threads must be ≥ 1".into());
    }
    Ok(())
}

/// One (action, restart) job's input.
pub(crate) struct Job<'a> {
    pub data: &'a ActionData<'a>,
    /// The restart (it selects the random stream).
    pub restart: usize,
    /// The run's number in the round log.
    pub label: usize,
    pub init: &'a [Rule],
    /// Incremental run: ExplainExperiences explains only new experiences
    /// and those of dropped warm-start rules.
    pub incremental: bool,
}

pub(crate) struct JobResult {
    pub rules: Vec<Arc<RuleEval>>,
    pub state: SearchState,
    pub rounds: usize,
    pub stop: StopReason,
    pub rows: Vec<RoundRow>,
}

/// Evaluate `init` rules on the data and keep a disjoint subset (in order);
/// returns the rules and the experiences of the dropped ones.
pub(crate) fn warm_start(ev: &Evaluator, init: &[Rule]) -> (Vec<Arc<RuleEval>>, Vec<bool>) {
    let n = ev.data.len();
    let mut taken = vec![false; n];
    let mut orphan = vec![false; n];
    let mut out = Vec::new();
    for r in init {
        if r.action.symbol != ev.data.action {
            continue;
        }
        let Some(spec) = RuleSpec::scratch(r.action.clone(), r.context.clone()) else {
            continue;
        };
        if let Evaluated::Rule(e) = ev.evaluate(&spec) {
            if e.covered.iter().any(|x| taken[x.index()]) {
                e.covered.iter().for_each(|x| orphan[x.index()] = true);
                continue;
            }
            e.covered.iter().for_each(|x| taken[x.index()] = true);
            out.push(e);
        }
    }
    (out, orphan)
}

/// Run the jobs of one action one after the other, sharing the evaluator,
/// the cache of evaluated rules and the memo of generated candidates (pure
/// functions of the rule and the data, so the results are those of
/// independent runs; restarts re-meet most of their candidates, so sharing
/// saves most of their cost).
pub(crate) fn run_action(
    jobs: &[Job],
    cfg: &LearnConfig,
    deadline: Option<Instant>,
) -> Vec<JobResult> {
    let Some(first) = jobs.first() else {
        return Vec::new();
    };
    let ev = Evaluator::new(first.data, &cfg.score, cfg.function_gate);
    let mut cache = search::Cache::default();
    let results = jobs
        .iter()
        .map(|j| run_job(j, &ev, &mut cache, cfg, deadline))
        .collect();
    cache.free();
    results
}

fn run_job(
    job: &Job,
    ev: &Evaluator,
    cache: &mut search::Cache,
    cfg: &LearnConfig,
    deadline: Option<Instant>,
) -> JobResult {
    let incremental = job.incremental;
    let data = job.data;
    let (init, orphan) = warm_start(ev, job.init);
    let state = SearchState::new(data, &ev.params, ev.scorer.as_ref(), init);
    let mask: Option<Vec<bool>> = incremental.then(|| {
        data.exps
            .iter()
            .zip(&orphan)
            .map(|(x, &o)| x.is_new || o)
            .collect()
    });
    let settings = SearchSettings::default()
        .with_strategy(cfg.strategy)
        .with_weights(cfg.weights.clone())
        .with_max_rounds(cfg.max_rounds.unwrap_or(100_000))
        .with_deadline(deadline)
        .with_compat_history(cfg.compat_history)
        .with_explain_limit(cfg.explain_limit)
        .with_log(cfg.log.is_some())
        .with_kicks(cfg.kicks)
        .with_cancel(cfg.cancel.clone());
    let name = &data.vocab.symbol(data.action).name;
    let (seed, stream) = if cfg.seed_streams {
        (cfg.seed.wrapping_add(job.restart as u64), 0)
    } else {
        (cfg.seed, job.restart)
    };
    let mut rng = ChaCha8Rng::seed_from_u64(run_seed(seed, name, stream));
    let cx = search::SearchContext {
        data,
        ev,
        settings: &settings,
        explain_only: mask.as_deref(),
        restart: job.label,
        progress: cfg.progress.as_ref(),
    };
    let r = search::run_with_cache(&cx, state, &mut rng, cache);
    if let Some(p) = &cfg.progress {
        p.report(&ProgressEvent::RunFinished {
            action: name,
            restart: job.label,
            rounds: r.rounds,
            score: r.state.total.score,
        });
    }
    JobResult {
        rules: r.state.rules.clone(),
        state: r.state,
        rounds: r.rounds,
        stop: r.stop,
        rows: r.rows,
    }
}

/// Learn a rule set for every action symbol of `data`, by `cfg.method`
/// (the search by default; [`crate::learn_conservative`] for the
/// conservative and safe methods).
///
/// Turning a key opens it; turning anything else changes nothing:
///
/// ```
/// use relkin_engine::io::{Syntax, read_experiences, read_symbols};
/// use relkin_rules::{LearnConfig, ScoreParams, learn};
///
/// let symbols = "turn 1 action binary\nkey 1 primitive binary\nopen 1 primitive binary\n";
/// let mut vocab = read_symbols(symbols, Syntax::LibPrada, None)?;
/// // SAS_SAS: pre-state, action, post-state, reward.
/// let mut text = String::new();
/// for k in ["a", "b", "c"] {
///     text += &format!("key({k})\nturn({k})\nkey({k}) open({k})\n1\n");
///     text += &format!("key({k})\nturn(x)\nkey({k})\n-0.1\n");
/// }
/// let data = read_experiences(&text, Syntax::LibPrada, &mut vocab, None, None)?.experiences;
/// let cfg = LearnConfig::with_score(ScoreParams::paper_ts()).with_seed(1);
/// let report = learn(&vocab, &data, &cfg)?;
/// // Two deterministic rules explain all six experiences.
/// assert_eq!(report.rules.rules.len(), 2);
/// assert!(report.parts.score > -1e-3, "{}", report.parts.score);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn learn(
    vocab: &Vocabulary,
    data: &ExperienceSet,
    cfg: &LearnConfig,
) -> Result<LearnReport, LearnError> {
    if cfg.method != Method::Search {
        return crate::learn_conservative(vocab, data, cfg);
    }
    let init = BTreeMap::new();
    learn_from(vocab, data, cfg, &init, None)
}

/// Learn like [`learn`], warm-started from `init`'s rules (every action of
/// the data is learned; each starts from its rules in `init`, re-evaluated on
/// the data, overlapping ones dropped). The search then only accepts strict
/// improvements, so the result scores at least as well as `init` re-learned
/// on the data. Always the search: `cfg.method` is not read.
pub fn learn_from_rules(
    vocab: &Vocabulary,
    data: &ExperienceSet,
    cfg: &LearnConfig,
    init: &RuleSet,
) -> Result<LearnReport, LearnError> {
    let mut map: BTreeMap<SymbolId, Vec<Rule>> = BTreeMap::new();
    for r in &init.rules {
        map.entry(r.action.symbol).or_default().push(r.clone());
    }
    learn_from(vocab, data, cfg, &map, None)
}

/// The per-action learning core shared by [`learn`] and the
/// [`Model`](crate::model::Model): learn the actions in `init`'s keys (all
/// actions of the data if `only` is `None`), warm-started from `init`'s
/// rules; with `new_from`, only experiences with index ≥ it (and those of
/// warm-start rules dropped for overlapping) are explained, and each action's
/// from-scratch runs (batch learning's) run as well, the best run kept.
pub(crate) fn learn_from(
    vocab: &Vocabulary,
    data: &ExperienceSet,
    cfg: &LearnConfig,
    init: &BTreeMap<SymbolId, Vec<Rule>>,
    only: Option<(&[SymbolId], usize)>,
) -> Result<LearnReport, LearnError> {
    check_params(cfg)?;
    let t0 = Instant::now();
    let deadline = cfg.time_limit.map(|d| t0 + d);
    let groups = by_action(data);
    let (actions, new_from): (Vec<SymbolId>, Option<usize>) = match only {
        Some((a, n)) => (a.to_vec(), Some(n)),
        None => (groups.keys().copied().collect(), None),
    };
    let mut problems: Vec<ActionData> = Vec::new();
    for a in &actions {
        let idx = groups.get(a).map_or(&[][..], |v| &v[..]);
        problems.push(ActionData::new(
            vocab,
            data,
            *a,
            idx,
            cfg.compress,
            new_from.unwrap_or(usize::MAX),
        )?);
    }
    let restarts = cfg.restarts.max(1);
    let empty: Vec<Rule> = Vec::new();
    let incremental = new_from.is_some();
    // An incremental update also runs the from-scratch search of the action
    // (exactly batch learning's runs: same data, streams and mask-free
    // ExplainExperiences) and keeps the better, so that it never scores below
    // batch learning on the same data. Not needed when the warm run is that
    // search already (no rules to start from, every experience new).
    let mut jobs: Vec<Job> = Vec::new();
    let mut ranges: Vec<std::ops::Range<usize>> = Vec::new();
    for p in &problems {
        let init = init.get(&p.action).unwrap_or(&empty);
        let start = jobs.len();
        for restart in 0..restarts {
            jobs.push(Job {
                data: p,
                restart,
                label: restart,
                init,
                incremental,
            });
        }
        let all_new = p.exps.iter().all(|x| x.is_new);
        if incremental && !(init.is_empty() && all_new) {
            for restart in 0..restarts {
                jobs.push(Job {
                    data: p,
                    restart,
                    label: restarts + restart,
                    init: &empty,
                    incremental: false,
                });
            }
        }
        ranges.push(start..jobs.len());
    }
    if let Some(p) = &cfg.progress {
        p.report(&ProgressEvent::Started { runs: jobs.len() });
    }
    let exec = || -> Vec<JobResult> {
        // Each action gets a fair share of the time left when it starts.
        let budget = Budget::new(deadline, ranges.len(), rayon::current_num_threads());
        let per_action: Vec<Vec<JobResult>> = ranges
            .par_iter()
            .map(|r| run_action(&jobs[r.clone()], cfg, budget.start_action()))
            .collect();
        per_action.into_iter().flatten().collect()
    };
    let results = match cfg.threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| LearnError::Threads(e.to_string()))?
            .install(exec),
        None => exec(),
    };
    // Best restart per action.
    let mut rules = RuleSet::default();
    let mut parts = ScoreParts::default();
    let mut per_action = Vec::new();
    let mut rows_all: Vec<RoundRow> = Vec::new();
    let mut stop = StopReason::LocalOptimum;
    let mut rounds = 0;
    for (pi, p) in problems.iter().enumerate() {
        let runs = &results[ranges[pi].clone()];
        let jobs_of = &jobs[ranges[pi].clone()];
        let mut best = 0;
        for (k, r) in runs.iter().enumerate() {
            if r.state.total.score > runs[best].state.total.score {
                best = k;
            }
        }
        for r in runs {
            rows_all.extend(r.rows.iter().cloned());
        }
        let w = &runs[best];
        stop = stop.max(
            runs.iter()
                .map(|r| r.stop)
                .max()
                .unwrap_or(StopReason::LocalOptimum),
        );
        rounds += w.rounds;
        let mut sorted: Vec<&Arc<RuleEval>> = w.rules.iter().collect();
        sorted.sort_by(|a, b| {
            b.covered
                .len()
                .cmp(&a.covered.len())
                .then(a.covered.first().cmp(&b.covered.first()))
        });
        rules.rules.extend(sorted.iter().map(|r| r.rule.clone()));
        rules
            .action_defaults
            .insert(p.action, w.state.default.clone());
        parts += w.state.total;
        per_action.push(ActionReport {
            action: p.action,
            name: vocab.symbol(p.action).name.clone(),
            experiences: p.exps.iter().map(|x| x.members.len()).sum(),
            distinct: p.len(),
            rules: w.rules.len(),
            parts: w.state.total,
            stop_reason: w.stop,
            rounds: w.rounds,
            restart: jobs_of[best].restart,
            total_rounds: runs.iter().map(|r| r.rounds).sum(),
        });
    }
    if let Some(log) = &cfg.log {
        write_log(log, &rows_all)?;
    }
    Ok(LearnReport {
        rules,
        parts,
        stop_reason: stop,
        rounds,
        seconds: t0.elapsed().as_secs_f64(),
        per_action,
    })
}

fn json_num(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        "null".into()
    }
}

fn write_log(log: &RoundLog, rows: &[RoundRow]) -> Result<(), std::io::Error> {
    let mut buf = String::new();
    match log.format {
        LogFormat::Csv => {
            buf.push_str("action,restart,round,operator,candidates,best_candidate,score,improved,rules,seconds\n");
            for r in rows {
                buf.push_str(&format!(
                    "{},{},{},{},{},{},{},{},{},{:.6}\n",
                    r.action,
                    r.restart,
                    r.round,
                    r.operator,
                    r.candidates,
                    r.best_candidate,
                    r.score,
                    r.improved,
                    r.rules,
                    r.seconds
                ));
            }
        }
        LogFormat::Jsonl => {
            for r in rows {
                buf.push_str(&format!(
                    "{{\"action\":\"{}\",\"restart\":{},\"round\":{},\"operator\":\"{}\",\"candidates\":{},\"best_candidate\":{},\"score\":{},\"improved\":{},\"rules\":{},\"seconds\":{:.6}}}\n",
                    r.action.replace('"', "\\\""),
                    r.restart,
                    r.round,
                    r.operator,
                    r.candidates,
                    json_num(r.best_candidate),
                    json_num(r.score),
                    r.improved,
                    r.rules,
                    r.seconds
                ));
            }
        }
    }
    match &log.target {
        LogTarget::Path(p) => std::fs::write(p, buf),
        LogTarget::Writer(w) => {
            let mut g = w
                .lock()
                .map_err(|_| std::io::Error::other("poisoned log writer"))?;
            g.write_all(buf.as_bytes())?;
            g.flush()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Method;

    #[test]
    fn a_method_reads_back_what_it_prints() {
        for m in Method::ALL {
            assert_eq!(m.to_string().parse::<Method>(), Ok(m));
        }
        assert_eq!("safe".parse(), Ok(Method::Safe));
        for bad in ["", "Search", "sam", "safe "] {
            let e = bad.parse::<Method>().unwrap_err();
            assert!(e.contains(&format!("`{bad}`")), "{e}");
        }
    }
}
