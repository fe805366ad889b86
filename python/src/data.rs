//! `relkin.Experience` and lists of experiences: the experiences of one
//! file or conversion share one engine `ExperienceSet` (each distinct state
//! stored and derived once), and a list that is exactly such a set, in
//! order, is handed to the learner as it is; any other list is copied into
//! a new set (its primitive facts, derived facts recomputed).

use crate::errors::{load_error, value_error};
use crate::vocab::{State, Unknown, Vocabulary, action, action_text, facts};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use relkin_engine::{Deriver, ExperienceSet, Fact, StateView, Vocabulary as EVocab};
use std::path::PathBuf;
use std::sync::Arc;

/// One experience `(pre-state, action, post-state, rewards)` with a
/// weight. Build one with `Experience(vocab, pre, action, post, reward=0.0)`
/// (pre and post as for `relkin.State`, the action as a string like
/// `"push(a)"`, a tuple or a pddlgym `Literal`), or get many from
/// `relkin.load_experiences`.
#[pyclass(module = "relkin", frozen)]
pub struct Experience {
    /// The vocabulary.
    pub vocab: Py<Vocabulary>,
    /// The set it is stored in.
    pub set: Arc<ExperienceSet>,
    /// Its index there.
    pub index: usize,
}

/// The primitive facts of a stored state.
pub fn primitive_facts(v: &EVocab, s: StateView<'_>) -> Vec<Fact> {
    s.facts()
        .filter(|f| f.atom.symbol.index() < v.num_symbols() && v.is_primitive(f.atom.symbol))
        .collect()
}

/// One experience from Python values, pushed to `set`.
#[allow(clippy::too_many_arguments)]
pub fn push_py(
    py: Python<'_>,
    vocab: &Py<Vocabulary>,
    deriver: &Deriver,
    set: &mut ExperienceSet,
    pre: &Bound<'_, PyAny>,
    act: &Bound<'_, PyAny>,
    post: &Bound<'_, PyAny>,
    rewards: Vec<f64>,
    unknown: Unknown,
) -> PyResult<usize> {
    let mut v = vocab.get().write();
    let pre = facts(py, &mut v, vocab, pre, unknown)?;
    let a = action(py, &mut v, act, unknown)?;
    let post = facts(py, &mut v, vocab, post, unknown)?;
    set.push(&v, deriver, pre, a, post, rewards, 1.0)
        .map_err(value_error)
}

/// The rewards of a Python value: a number or a list of numbers.
pub fn rewards_of(r: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    match r.extract::<f64>() {
        Ok(x) => Ok(vec![x]),
        Err(_) => r.extract::<Vec<f64>>(),
    }
}

/// The deriver of `vocab`'s current derived symbols.
pub fn deriver(v: &EVocab) -> PyResult<Deriver> {
    Deriver::new(v).map_err(value_error)
}

/// The experiences of `set` as a Python list.
pub fn list_of(py: Python<'_>, vocab: &Py<Vocabulary>, set: ExperienceSet) -> PyResult<Py<PyList>> {
    let set = Arc::new(set);
    let items = (0..set.len()).map(|index| Experience {
        vocab: vocab.clone_ref(py),
        set: set.clone(),
        index,
    });
    Ok(PyList::new(py, items)?.unbind())
}

/// The experience set of a Python collection of experiences: `Experience`
/// objects (of `vocab`) or tuples `(pre, action, post[, reward])`. A list
/// that is exactly one stored set, in order, is that set.
pub fn experience_set(
    py: Python<'_>,
    vocab: &Py<Vocabulary>,
    obj: &Bound<'_, PyAny>,
) -> PyResult<Arc<ExperienceSet>> {
    let items: Vec<Bound<'_, PyAny>> = obj.try_iter()?.collect::<PyResult<_>>()?;
    // The fast path: one shared set, in order.
    let mut shared: Option<Arc<ExperienceSet>> = None;
    let mut whole = true;
    for (i, it) in items.iter().enumerate() {
        match it.cast::<Experience>() {
            Ok(e) => {
                let e = e.get();
                if !e.vocab.is(vocab) {
                    return Err(value_error(format!(
                        "experience {i} belongs to another vocabulary"
                    )));
                }
                match &shared {
                    None if i == 0 => shared = Some(e.set.clone()),
                    Some(s) if Arc::ptr_eq(s, &e.set) => {}
                    _ => whole = false,
                }
                whole &= e.index == i;
            }
            Err(_) => whole = false,
        }
    }
    if let Some(s) = &shared
        && whole
        && s.len() == items.len()
    {
        return Ok(s.clone());
    }
    let d = deriver(&vocab.get().read())?;
    let mut set = ExperienceSet::new();
    for (i, it) in items.iter().enumerate() {
        if let Ok(e) = it.cast::<Experience>() {
            let e = e.get();
            let x = e.set.get(e.index);
            let v = vocab.get().read();
            let pre = primitive_facts(&v, e.set.pre(e.index));
            let post = primitive_facts(&v, e.set.post(e.index));
            set.push(
                &v,
                &d,
                pre,
                x.action.clone(),
                post,
                x.rewards.iter().copied(),
                x.weight,
            )
            .map_err(value_error)?;
            continue;
        }
        let t = it.cast::<PyTuple>().map_err(|_| {
            value_error(format!(
                "experience {i}: expected a relkin.Experience or a tuple (pre, action, post[, reward])"
            ))
        })?;
        let n = t.len();
        if !(3..=4).contains(&n) {
            return Err(value_error(format!(
                "experience {i}: a tuple (pre, action, post[, reward]) has 3 or 4 items, got {n}"
            )));
        }
        let rewards = if n == 4 {
            rewards_of(&t.get_item(3)?)?
        } else {
            Vec::new()
        };
        push_py(
            py,
            vocab,
            &d,
            &mut set,
            &t.get_item(0)?,
            &t.get_item(1)?,
            &t.get_item(2)?,
            rewards,
            Unknown::Refuse,
        )?;
    }
    Ok(Arc::new(set))
}

#[pymethods]
impl Experience {
    #[new]
    #[pyo3(signature = (vocab, pre, action, post, reward = None))]
    fn py_new(
        py: Python<'_>,
        vocab: Py<Vocabulary>,
        pre: &Bound<'_, PyAny>,
        action: &Bound<'_, PyAny>,
        post: &Bound<'_, PyAny>,
        reward: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Experience> {
        let d = deriver(&vocab.get().read())?;
        let mut set = ExperienceSet::new();
        let rewards = reward.map(rewards_of).transpose()?.unwrap_or_default();
        push_py(
            py,
            &vocab,
            &d,
            &mut set,
            pre,
            action,
            post,
            rewards,
            Unknown::Refuse,
        )?;
        Ok(Experience {
            vocab,
            set: Arc::new(set),
            index: 0,
        })
    }

    /// The state before the action.
    #[getter]
    fn pre(&self, py: Python<'_>) -> PyResult<State> {
        let v = self.vocab.get().read();
        let f = primitive_facts(&v, self.set.pre(self.index));
        drop(v);
        State::from_facts(self.vocab.clone_ref(py), f)
    }

    /// The state after the action.
    #[getter]
    fn post(&self, py: Python<'_>) -> PyResult<State> {
        let v = self.vocab.get().read();
        let f = primitive_facts(&v, self.set.post(self.index));
        drop(v);
        State::from_facts(self.vocab.clone_ref(py), f)
    }

    /// The action, in the native syntax (`push(a)`).
    #[getter]
    fn action(&self) -> String {
        action_text(&self.vocab.get().read(), &self.set.get(self.index).action)
    }

    /// The first reward (0 without rewards).
    #[getter]
    fn reward(&self) -> f64 {
        self.set.get(self.index).reward()
    }

    /// Every reward (one per reward function).
    #[getter]
    fn rewards(&self) -> Vec<f64> {
        self.set.get(self.index).rewards.to_vec()
    }

    /// The weight (1 unless merged).
    #[getter]
    fn weight(&self) -> f64 {
        self.set.get(self.index).weight
    }

    /// The primitive facts that changed: `(added, removed)` as strings.
    fn changes(&self) -> (Vec<String>, Vec<String>) {
        let v = self.vocab.get().read();
        let pre = primitive_facts(&v, self.set.pre(self.index));
        let post = primitive_facts(&v, self.set.post(self.index));
        let text = |f: &Fact| crate::vocab::fact_text(&v, f);
        let added = post.iter().filter(|f| !pre.contains(f)).map(text).collect();
        let removed = pre.iter().filter(|f| !post.contains(f)).map(text).collect();
        (added, removed)
    }

    fn __repr__(&self) -> String {
        let v = self.vocab.get().read();
        let e = self.set.get(self.index);
        let (added, removed) = self.changes();
        format!(
            "<relkin.Experience {}: +[{}] -[{}], reward {}>",
            action_text(&v, &e.action),
            added.join(", "),
            removed.join(", "),
            e.reward()
        )
    }
}

/// Load experiences from a data file against `vocab` (libPRADA's SAS_SAS
/// or SASAS transitions, or native `experiences:`; detected), adding its
/// objects to the vocabulary. Returns a list of `relkin.Experience`; a bad
/// file raises `relkin.ParseError` with the located message.
#[pyfunction]
pub fn load_experiences(
    py: Python<'_>,
    path: PathBuf,
    vocab: Py<Vocabulary>,
) -> PyResult<Py<PyList>> {
    let set = {
        let mut v = vocab.get().write();
        relkin_engine::io::load_experiences(&path, None, &mut v, None)
            .map_err(|e| load_error(py, e))?
            .experiences
    };
    list_of(py, &vocab, set)
}

/// Write experiences to a data file (format from the extension: `.rk`
/// native, else libPRADA's SAS_SAS).
#[pyfunction]
#[pyo3(signature = (path, experiences, vocab, format = None))]
pub fn save_experiences(
    py: Python<'_>,
    path: PathBuf,
    experiences: &Bound<'_, PyAny>,
    vocab: Py<Vocabulary>,
    format: Option<String>,
) -> PyResult<()> {
    use relkin_engine::io::{DataLayout, Syntax};
    let set = experience_set(py, &vocab, experiences)?;
    let syntax = crate::vocab::syntax_arg(format.as_deref(), Syntax::for_output(&path))?;
    let text =
        relkin_engine::io::write_experiences(&vocab.get().read(), &set, syntax, DataLayout::SasSas)
            .map_err(value_error)?;
    relkin_engine::io::write_atomic(&path, text).map_err(|e| crate::errors::write_error(&path, &e))
}
