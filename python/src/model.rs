//! `relkin.Model` (a learned model that grows with its experiences) and
//! `relkin.Prediction`.

use crate::data::{deriver, experience_set, primitive_facts};
use crate::errors::value_error;
use crate::learn::{interruptible, learn_config, score_params};
use crate::rules::RuleSet;
use crate::vocab::{State, Unknown, Vocabulary, action, facts};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use relkin_engine::{ExperienceSet, GroundAtom, State as EState, Vocabulary as EVocab};
use relkin_rules::{Cancel, Model as EModel, UpdateMode};

/// The derived state (primitive and derived facts) of a Python state.
pub fn derived_state(
    py: Python<'_>,
    vocab: &Py<Vocabulary>,
    state: &Bound<'_, PyAny>,
) -> PyResult<EState> {
    let prims = {
        let mut v = vocab.get().write();
        facts(py, &mut v, vocab, state, Unknown::Refuse)?
    };
    let v = vocab.get().read();
    let all = deriver(&v)?.derive(&v, prims).map_err(value_error)?;
    EState::new(all).map_err(value_error)
}

/// The ground action of a Python action.
pub fn ground_action(
    py: Python<'_>,
    vocab: &Py<Vocabulary>,
    a: &Bound<'_, PyAny>,
) -> PyResult<GroundAtom> {
    let mut v = vocab.get().write();
    action(py, &mut v, a, Unknown::Refuse)
}

/// The outcome distribution of an action in a state: the explaining rule
/// (`rule`, its number; 0 with `default` true for the default rule), each
/// non-noise outcome's probability and successor state, and the noise
/// probability.
#[pyclass(module = "relkin", frozen, get_all)]
pub struct Prediction {
    /// The explaining rule's number (0: the default rule).
    pub rule: u32,
    /// Whether the default rule explains it.
    pub default: bool,
    /// `(probability, successor State)` per non-noise outcome.
    pub outcomes: Vec<(f64, Py<State>)>,
    /// The noise probability.
    pub noise: f64,
}

#[pymethods]
impl Prediction {
    fn __repr__(&self) -> String {
        let ps: Vec<String> = self.outcomes.iter().map(|(p, _)| format!("{p}")).collect();
        format!(
            "<relkin.Prediction: rule #{}{}, outcomes [{}], noise {}>",
            self.rule,
            if self.default { " (default)" } else { "" },
            ps.join(", "),
            self.noise
        )
    }
}

/// A model of rules learned from a growing set of experiences. `Model(vocab,
/// rules=None, **options)` starts from `rules` (or none); `update` adds
/// experiences and re-learns exactly the actions they are of (warm-started
/// from their rules, never scoring below learning from scratch); `explain`,
/// `predict`, `sample` and `value` use the current rules. The options are
/// those of `relkin.learn` (score, alpha, p_min, p_min_nid, beta, seed,
/// restarts, kicks, time_limit, max_rounds, threads) and `mode`
/// (`"incremental"` or `"from_scratch"`).
#[pyclass(module = "relkin")]
pub struct Model {
    vocab: Py<Vocabulary>,
    inner: EModel,
    data: ExperienceSet,
    cancel: Cancel,
}

impl Model {
    fn rules_set(&self) -> &relkin_rules::RuleSet {
        self.inner.rules()
    }
    fn vocab(&self) -> std::sync::RwLockReadGuard<'_, EVocab> {
        self.vocab.get().read()
    }
}

#[pymethods]
impl Model {
    #[new]
    #[pyo3(
        signature = (vocab, rules = None, *, score = None, alpha = 1e-5, p_min = 1e-7,
                     p_min_nid = None, beta = None, seed = 1, restarts = 8, kicks = 0,
                     time_limit = None, max_rounds = None, threads = None, mode = None),
        text_signature = "(vocab, rules=None, *, score='ts', alpha=1e-05, p_min=1e-07, p_min_nid=None, beta=30.0, seed=1, restarts=8, kicks=0, time_limit=None, max_rounds=None, threads=None, mode='incremental')"
    )]
    #[allow(clippy::too_many_arguments)]
    fn py_new(
        vocab: Py<Vocabulary>,
        rules: Option<&RuleSet>,
        score: Option<String>,
        alpha: f64,
        p_min: f64,
        p_min_nid: Option<f64>,
        beta: Option<&Bound<'_, PyAny>>,
        seed: u64,
        restarts: usize,
        kicks: usize,
        time_limit: Option<f64>,
        max_rounds: Option<usize>,
        threads: Option<usize>,
        mode: Option<String>,
    ) -> PyResult<Model> {
        let params = score_params(score.as_deref(), alpha, p_min, p_min_nid, beta)?;
        let cancel = Cancel::new();
        let cfg = learn_config(
            params, seed, restarts, kicks, time_limit, max_rounds, threads, None,
        )?
        .with_cancel(cancel.clone());
        let mode = match mode.as_deref().unwrap_or("incremental") {
            "incremental" => UpdateMode::Incremental,
            "from_scratch" => UpdateMode::FromScratch,
            other => {
                return Err(value_error(format!(
                    "mode must be \"incremental\" or \"from_scratch\", got {other:?}"
                )));
            }
        };
        let mut inner = EModel::new(cfg).with_mode(mode);
        if let Some(r) = rules {
            if !r.vocab.is(&vocab) {
                return Err(value_error("the rules belong to another vocabulary"));
            }
            inner = inner.with_rules((*r.inner).clone());
        }
        Ok(Model {
            vocab,
            inner,
            data: ExperienceSet::new(),
            cancel,
        })
    }

    /// The current rules.
    #[getter]
    fn rules(&self, py: Python<'_>) -> RuleSet {
        RuleSet::wrap(self.vocab.clone_ref(py), self.rules_set().clone())
    }

    /// The number of experiences taken in so far.
    fn __len__(&self) -> usize {
        self.data.len()
    }

    /// Take `experiences` (a list of relkin.Experience or tuples) into
    /// account: re-learn the actions they are of. Returns `{"relearned":
    /// [action names], "score", "stop_reason", "rounds", "seconds"}`.
    /// Honours KeyboardInterrupt between search rounds.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        experiences: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let new = experience_set(py, &self.vocab, experiences)?;
        let start = self.data.len();
        {
            let v = self.vocab.get().read();
            let d = deriver(&v)?;
            for (i, e) in new.iter().enumerate() {
                let pre = primitive_facts(&v, new.pre(i));
                let post = primitive_facts(&v, new.post(i));
                self.data
                    .push(
                        &v,
                        &d,
                        pre,
                        e.action.clone(),
                        post,
                        e.rewards.iter().copied(),
                        e.weight,
                    )
                    .map_err(value_error)?;
            }
        }
        let end = self.data.len();
        let v = self.vocab.get().read().clone();
        self.cancel.reset();
        let (inner, data, cancel) = (&mut self.inner, &self.data, &self.cancel);
        let (r, interrupt) = interruptible(py, cancel, || inner.update(&v, data, start..end));
        if let Some(e) = interrupt {
            return Err(e);
        }
        let r = r.map_err(value_error)?;
        let d = PyDict::new(py);
        let names: Vec<String> = r
            .relearned
            .iter()
            .map(|&a| v.symbol(a).name.clone())
            .collect();
        d.set_item("relearned", names)?;
        d.set_item("score", r.parts.score)?;
        d.set_item("stop_reason", r.stop_reason.as_str())?;
        d.set_item("rounds", r.rounds)?;
        d.set_item("seconds", r.seconds)?;
        Ok(d)
    }

    /// Which rule and outcome explain experience `i` (of those taken in):
    /// `{"rule": number (0: default), "default": bool, "outcome": index or
    /// None, "strict": index or None, "precedent": bool}`.
    fn explain<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyDict>> {
        if i >= self.data.len() {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "experience {i} of {}",
                self.data.len()
            )));
        }
        let e = self.inner.explain(&self.vocab(), &self.data, i);
        let d = PyDict::new(py);
        d.set_item("rule", self.rules_set().number(e.rule))?;
        d.set_item("default", e.rule.is_none())?;
        d.set_item("outcome", e.outcome)?;
        d.set_item("strict", e.strict)?;
        d.set_item("precedent", e.precedent)?;
        Ok(d)
    }

    /// The outcome distribution of `action` in `state` under the current
    /// rules (the same as `relkin predict`).
    fn predict(
        &self,
        py: Python<'_>,
        state: &Bound<'_, PyAny>,
        action: &Bound<'_, PyAny>,
    ) -> PyResult<Prediction> {
        let s = derived_state(py, &self.vocab, state)?;
        let a = ground_action(py, &self.vocab, action)?;
        let p = self.inner.predict(&self.vocab(), s.view(), &a);
        let outcomes = p
            .outcomes
            .into_iter()
            .map(|(q, f)| {
                Ok((
                    q,
                    Py::new(py, State::from_facts(self.vocab.clone_ref(py), f)?)?,
                ))
            })
            .collect::<PyResult<_>>()?;
        Ok(Prediction {
            rule: self.rules_set().number(p.rule),
            default: p.rule.is_none(),
            outcomes,
            noise: p.noise,
        })
    }

    /// One successor of `action` in `state` drawn from the prediction with
    /// a random stream seeded by `seed`; None for the noise outcome.
    #[pyo3(signature = (state, action, seed = 0))]
    fn sample(
        &self,
        py: Python<'_>,
        state: &Bound<'_, PyAny>,
        action: &Bound<'_, PyAny>,
        seed: u64,
    ) -> PyResult<Option<State>> {
        let s = derived_state(py, &self.vocab, state)?;
        let a = ground_action(py, &self.vocab, action)?;
        let p = self.inner.predict(&self.vocab(), s.view(), &a);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        p.sample(&mut rng)
            .map(|f| State::from_facts(self.vocab.clone_ref(py), f.to_vec()))
            .transpose()
    }

    /// The value of taking `action` in `state`: the explaining rule's
    /// expected outcome reward (algorithm.md §7).
    fn value(
        &self,
        py: Python<'_>,
        state: &Bound<'_, PyAny>,
        action: &Bound<'_, PyAny>,
    ) -> PyResult<f64> {
        let s = derived_state(py, &self.vocab, state)?;
        let a = ground_action(py, &self.vocab, action)?;
        Ok(self.inner.value(&self.vocab(), s.view(), &a))
    }

    /// The score of the current rules on the experiences taken in.
    #[getter]
    fn score(&self) -> f64 {
        self.inner.parts().score
    }

    fn __repr__(&self) -> String {
        format!(
            "<relkin.Model: {} rules, {} experiences>",
            self.rules_set().rules.len(),
            self.data.len()
        )
    }
}
