//! `relkin.learn`, `relkin.score`, `relkin.cover` and their reports. Long
//! calls run with the interpreter released ([`interruptible`]): the work
//! runs on a thread of its own while the calling thread checks for signals,
//! and a `KeyboardInterrupt` cancels the learner between search rounds.

use crate::data::experience_set;
use crate::errors::{runtime_error, value_error};
use crate::rules::RuleSet;
use crate::vocab::{Vocabulary, action_text};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use relkin_rules::{
    Cancel, LearnConfig, LearnError, Method, RoundLog, ScoreParams, ScoreParts as EScoreParts,
    StopReason as EStop, cover as ecover, learn as elearn, options, score_rules,
};
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::Duration;

/// Run `work` with the interpreter released, on a thread of its own, while
/// the calling thread checks for signals every 50 ms. On a signal whose
/// handler raises (Ctrl-C: `KeyboardInterrupt`), `cancel` is set, `work` is
/// waited for (it must stop soon after `cancel` is set) and both its result
/// and the Python error are returned.
pub fn interruptible<T: Send>(
    py: Python<'_>,
    cancel: &Cancel,
    work: impl FnOnce() -> T + Send,
) -> (T, Option<PyErr>) {
    py.detach(|| {
        std::thread::scope(|s| {
            let (tx, rx) = mpsc::channel();
            let handle = s.spawn(move || {
                let r = work();
                let _ = tx.send(());
                r
            });
            let mut err = None;
            loop {
                match rx.recv_timeout(Duration::from_millis(50)) {
                    Ok(()) | Err(mpsc::RecvTimeoutError::Disconnected) => break,
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        if err.is_none()
                            && let Err(e) = Python::attach(|py| py.check_signals())
                        {
                            cancel.cancel();
                            err = Some(e);
                        }
                    }
                }
            }
            match handle.join() {
                Ok(r) => (r, err),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        })
    })
}

/// Why the learner stopped.
#[pyclass(module = "relkin", eq, eq_int, frozen)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// No operator improves the score (or nothing was searched).
    #[pyo3(name = "LOCAL_OPTIMUM")]
    LocalOptimum,
    /// The round limit was reached.
    #[pyo3(name = "ROUND_LIMIT")]
    RoundLimit,
    /// The time limit was reached.
    #[pyo3(name = "TIME_LIMIT")]
    TimeLimit,
    /// A keyboard interrupt (or another cancellation) stopped it.
    #[pyo3(name = "INTERRUPTED")]
    Interrupted,
}

impl From<EStop> for StopReason {
    fn from(s: EStop) -> StopReason {
        match s {
            EStop::LocalOptimum => StopReason::LocalOptimum,
            EStop::RoundLimit => StopReason::RoundLimit,
            EStop::TimeLimit => StopReason::TimeLimit,
            EStop::Interrupted => StopReason::Interrupted,
        }
    }
}

impl StopReason {
    fn rust(self) -> EStop {
        match self {
            StopReason::LocalOptimum => EStop::LocalOptimum,
            StopReason::RoundLimit => EStop::RoundLimit,
            StopReason::TimeLimit => EStop::TimeLimit,
            StopReason::Interrupted => EStop::Interrupted,
        }
    }
}

#[pymethods]
impl StopReason {
    /// `local_optimum`, `round_limit`, `time_limit` or `interrupted`.
    fn __str__(&self) -> &'static str {
        self.rust().as_str()
    }
}

/// A score and its parts (`score = log_likelihood - penalty - variance`
/// for the task-sensitive score; the variance is 0 for Pasula's).
#[pyclass(module = "relkin", frozen, get_all)]
#[derive(Clone, Copy)]
pub struct ScoreParts {
    /// The score.
    pub score: f64,
    /// Its log-likelihood term.
    pub log_likelihood: f64,
    /// Its penalty term.
    pub penalty: f64,
    /// Its variance term.
    pub variance: f64,
}

impl From<EScoreParts> for ScoreParts {
    fn from(p: EScoreParts) -> ScoreParts {
        ScoreParts {
            score: p.score,
            log_likelihood: p.log_likelihood,
            penalty: p.penalty,
            variance: p.variance,
        }
    }
}

#[pymethods]
impl ScoreParts {
    fn __repr__(&self) -> String {
        format!(
            "ScoreParts(score={}, log_likelihood={}, penalty={}, variance={})",
            self.score, self.log_likelihood, self.penalty, self.variance
        )
    }
}

/// What `relkin.learn` produced: the rules, the score and its parts, why
/// and after how many rounds the search stopped, the wall time, and per
/// action the same (`per_action`, a list of dicts).
#[pyclass(module = "relkin", frozen, get_all)]
pub struct LearnReport {
    /// The learned rules.
    pub rules: Py<RuleSet>,
    /// The score.
    pub score: f64,
    /// Its log-likelihood term.
    pub log_likelihood: f64,
    /// Its penalty term.
    pub penalty: f64,
    /// Its variance term.
    pub variance: f64,
    /// Why the search stopped.
    pub stop_reason: StopReason,
    /// Search rounds of the winning runs, summed over the actions.
    pub rounds: usize,
    /// Wall time in seconds.
    pub seconds: f64,
    /// Per action: `{"action", "experiences", "distinct", "rules", "score",
    /// "stop_reason", "rounds", "restart", "total_rounds"}`.
    pub per_action: Vec<Py<PyDict>>,
}

#[pymethods]
impl LearnReport {
    fn __repr__(&self) -> String {
        format!(
            "<relkin.LearnReport: {} rules, score {:.6}, stop {}, {} rounds, {:.3} s>",
            self.rules.get().inner.rules.len(),
            self.score,
            self.stop_reason.rust().as_str(),
            self.rounds,
            self.seconds
        )
    }
}

/// The learner's report as a Python object.
pub fn report(
    py: Python<'_>,
    vocab: &Py<Vocabulary>,
    r: relkin_rules::LearnReport,
) -> PyResult<LearnReport> {
    let per_action = r
        .per_action
        .iter()
        .map(|a| {
            let d = PyDict::new(py);
            d.set_item("action", &a.name)?;
            d.set_item("experiences", a.experiences)?;
            d.set_item("distinct", a.distinct)?;
            d.set_item("rules", a.rules)?;
            d.set_item("score", a.parts.score)?;
            d.set_item("stop_reason", a.stop_reason.as_str())?;
            d.set_item("rounds", a.rounds)?;
            d.set_item("restart", a.restart)?;
            d.set_item("total_rounds", a.total_rounds)?;
            Ok(d.unbind())
        })
        .collect::<PyResult<_>>()?;
    Ok(LearnReport {
        rules: Py::new(py, RuleSet::wrap(vocab.clone_ref(py), r.rules))?,
        score: r.parts.score,
        log_likelihood: r.parts.log_likelihood,
        penalty: r.parts.penalty,
        variance: r.parts.variance,
        stop_reason: r.stop_reason.into(),
        rounds: r.rounds,
        seconds: r.seconds,
        per_action,
    })
}

/// The betas of a Python value: a number or a list of numbers.
fn betas(beta: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<f64>> {
    match beta {
        None => Ok(vec![30.0]),
        Some(b) => match b.extract::<f64>() {
            Ok(x) => Ok(vec![x]),
            Err(_) => b.extract::<Vec<f64>>(),
        },
    }
}

/// The score of the score options ([`options::SCORE_OPTIONS`]).
pub fn score_params(
    score: Option<&str>,
    alpha: f64,
    p_min: f64,
    p_min_nid: Option<f64>,
    beta: Option<&Bound<'_, PyAny>>,
) -> PyResult<ScoreParams> {
    options::score_params(
        score.unwrap_or("ts"),
        alpha,
        p_min,
        p_min_nid,
        &betas(beta)?,
    )
    .map_err(value_error)
}

fn learn_error(e: LearnError) -> PyErr {
    match e {
        LearnError::Params(_) | LearnError::Data(_) => value_error(e),
        LearnError::Log(_) | LearnError::Threads(_) => runtime_error(e),
    }
}

/// The learner's configuration of the command line's options (what
/// `relkin learn` builds from its flags).
#[allow(clippy::too_many_arguments)]
pub fn learn_config(
    score: ScoreParams,
    seed: u64,
    restarts: usize,
    kicks: usize,
    time_limit: Option<f64>,
    max_rounds: Option<usize>,
    threads: Option<usize>,
    log: Option<PathBuf>,
) -> PyResult<LearnConfig> {
    Ok(LearnConfig::with_score(score)
        .with_seed(seed)
        .with_restarts(restarts.max(1))
        .with_kicks(kicks)
        .with_time_limit(options::time_limit(time_limit).map_err(value_error)?)
        .with_max_rounds(max_rounds)
        .with_threads(threads)
        .with_log(log.map(RoundLog::file)))
}

/// The docstring of `relkin.learn` (from [`options::LEARN`], the text of
/// `relkin learn --help`).
pub fn learn_doc() -> String {
    options::docstring(
        options::LEARN_SUMMARY,
        &[
            ("vocab", "The vocabulary (relkin.Vocabulary)."),
            (
                "experiences",
                "A list of relkin.Experience (or of tuples (pre, action, post[, reward])).",
            ),
            (
                "constants",
                "Objects the conservative and safe methods may name, as (object, guard) pairs: the guard \
is a unary predicate true of that object alone (relkin.PddlDomain.constants). The search \
ignores them.",
            ),
        ],
        options::LEARN,
        "relkin.LearnReport: rules (relkin.RuleSet), score, log_likelihood, penalty, variance, \
stop_reason (relkin.StopReason), rounds, seconds, per_action. A KeyboardInterrupt stops the \
search between rounds and is raised with the report so far as its `report` attribute \
(stop_reason INTERRUPTED).",
    )
}

/// The docstring of `relkin.score`.
pub fn score_doc() -> String {
    options::docstring(
        options::SCORE_SUMMARY,
        &[
            ("vocab", "The vocabulary."),
            ("rules", "The rules (relkin.RuleSet)."),
            ("experiences", "A list of relkin.Experience."),
        ],
        options::SCORE_OPTIONS,
        "relkin.ScoreParts: score, log_likelihood, penalty, variance.",
    )
}

/// Learn NID rules (see `relkin.learn`'s docstring, generated from the
/// options the command line documents).
#[pyfunction]
#[pyo3(
    signature = (vocab, experiences, *, score = None, alpha = 1e-5, p_min = 1e-7, p_min_nid = None,
                 beta = None, method = None, seed = 1, restarts = 8, kicks = 0, time_limit = None,
                 max_rounds = None, threads = None, log = None, constants = None),
    text_signature = "(vocab, experiences, *, score='ts', alpha=1e-05, p_min=1e-07, p_min_nid=None, beta=30.0, method='search', seed=1, restarts=8, kicks=0, time_limit=None, max_rounds=None, threads=None, log=None, constants=None)"
)]
#[allow(clippy::too_many_arguments)]
pub fn learn(
    py: Python<'_>,
    vocab: Py<Vocabulary>,
    experiences: &Bound<'_, PyAny>,
    score: Option<String>,
    alpha: f64,
    p_min: f64,
    p_min_nid: Option<f64>,
    beta: Option<&Bound<'_, PyAny>>,
    method: Option<String>,
    seed: u64,
    restarts: usize,
    kicks: usize,
    time_limit: Option<f64>,
    max_rounds: Option<usize>,
    threads: Option<usize>,
    log: Option<PathBuf>,
    constants: Option<Vec<(String, String)>>,
) -> PyResult<LearnReport> {
    let params = score_params(score.as_deref(), alpha, p_min, p_min_nid, beta)?;
    let method: Method = method.as_deref().unwrap_or("search").parse().map_err(|e| {
        value_error(format!(
            "{} ({}) {e}",
            options::METHOD.name,
            options::METHOD.flag
        ))
    })?;
    let data = experience_set(py, &vocab, experiences)?;
    let cancel = Cancel::new();
    let cfg = learn_config(
        params, seed, restarts, kicks, time_limit, max_rounds, threads, log,
    )?
    .with_cancel(cancel.clone());
    let v = vocab.get().read().clone();
    let mut cfg = cfg;
    cfg.method = method;
    for (c, g) in constants.unwrap_or_default() {
        let o = v
            .lookup_object(&c)
            .ok_or_else(|| value_error(format!("constants: unknown object `{c}`")))?;
        let s = v
            .lookup(&g)
            .filter(|&s| v.symbol(s).arity == 1)
            .ok_or_else(|| value_error(format!("constants: `{g}` is no unary predicate")))?;
        cfg.constants.push((o, s));
    }
    let (r, interrupt) = interruptible(py, &cancel, || elearn(&v, &data, &cfg));
    let r = report(py, &vocab, r.map_err(learn_error)?)?;
    if let Some(e) = interrupt {
        let _ = e.value(py).setattr("report", Py::new(py, r)?);
        return Err(e);
    }
    Ok(r)
}

/// Score a rule set on experiences (see `relkin.score`'s docstring).
#[pyfunction]
#[pyo3(
    signature = (vocab, rules, experiences, *, score = None, alpha = 1e-5, p_min = 1e-7,
                 p_min_nid = None, beta = None),
    text_signature = "(vocab, rules, experiences, *, score='ts', alpha=1e-05, p_min=1e-07, p_min_nid=None, beta=30.0)"
)]
#[allow(clippy::too_many_arguments)]
pub fn score(
    py: Python<'_>,
    vocab: Py<Vocabulary>,
    rules: &RuleSet,
    experiences: &Bound<'_, PyAny>,
    score: Option<String>,
    alpha: f64,
    p_min: f64,
    p_min_nid: Option<f64>,
    beta: Option<&Bound<'_, PyAny>>,
) -> PyResult<ScoreParts> {
    if !rules.vocab.is(&vocab) {
        return Err(value_error("the rules belong to another vocabulary"));
    }
    let params = score_params(score.as_deref(), alpha, p_min, p_min_nid, beta)?;
    let data = experience_set(py, &vocab, experiences)?;
    let v = vocab.get().read().clone();
    let r = rules.inner.clone();
    let p = py.detach(|| score_rules(&v, &data, &r, &params));
    Ok(p.into())
}

/// Which rules cover one experience and which explains it (`relkin
/// cover --json`'s fields): `covering` lists `(rule number, substitutions)`,
/// `explained_by` is the explaining rule's number (0, with `default` true,
/// for the default rule).
#[pyclass(module = "relkin", frozen, get_all)]
pub struct Cover {
    /// The experience's index.
    pub experience: usize,
    /// Its action.
    pub action: String,
    /// `(rule number, substitutions counted up to 1000)` of every rule of
    /// the action whose context matches.
    pub covering: Vec<(u32, usize)>,
    /// The number of the explaining rule.
    pub explained_by: u32,
    /// Whether the default rule explains it.
    pub default: bool,
}

#[pymethods]
impl Cover {
    fn __repr__(&self) -> String {
        format!(
            "Cover(experience={}, action={:?}, covering={:?}, explained_by={}, default={})",
            self.experience,
            self.action,
            self.covering,
            self.explained_by,
            if self.default { "True" } else { "False" }
        )
    }
}

/// Per experience: which rules cover it, with how many substitutions, and
/// which rule explains it under unique covering (what `relkin cover`
/// prints).
#[pyfunction]
pub fn cover(
    py: Python<'_>,
    vocab: Py<Vocabulary>,
    rules: &RuleSet,
    experiences: &Bound<'_, PyAny>,
) -> PyResult<Vec<Cover>> {
    if !rules.vocab.is(&vocab) {
        return Err(value_error("the rules belong to another vocabulary"));
    }
    let data = experience_set(py, &vocab, experiences)?;
    let v = vocab.get().read().clone();
    let r = rules.inner.clone();
    Ok(py.detach(|| {
        data.iter()
            .enumerate()
            .map(|(i, e)| {
                let c = ecover(&v, &r, data.pre(i), &e.action);
                Cover {
                    experience: i,
                    action: action_text(&v, &e.action),
                    covering: c
                        .covering
                        .iter()
                        .map(|&(ri, n)| (r.number(Some(ri)), n))
                        .collect(),
                    explained_by: r.number(c.explained_by),
                    default: c.explained_by.is_none(),
                }
            })
            .collect()
    }))
}
