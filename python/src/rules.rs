//! `relkin.RuleSet`, `relkin.Rule` and `relkin.Outcome`.

use crate::errors::{load_error, value_error, write_error};
use crate::vocab::{Vocabulary, literal_text, syntax_arg};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use relkin_engine::Literal;
use relkin_engine::io::{Syntax, write_atomic};
use relkin_rules::RuleSet as ERuleSet;
use relkin_rules::io as rules_io;
use std::path::PathBuf;
use std::sync::Arc;

/// A set of NID rules over a vocabulary: the non-default rules (iterate,
/// index, `len()` counts them as `relkin learn --json` does) and the
/// default rules (`default_rules`). `save(path)` writes a rules file whose
/// format follows the extension like the command line (`.rk` native, any
/// other libPRADA's); `str()` is the native text.
#[pyclass(module = "relkin", frozen)]
pub struct RuleSet {
    /// The vocabulary.
    pub vocab: Py<Vocabulary>,
    /// The rules.
    pub inner: Arc<ERuleSet>,
}

impl RuleSet {
    /// Wrap a rule set.
    pub fn wrap(vocab: Py<Vocabulary>, rules: ERuleSet) -> RuleSet {
        RuleSet {
            vocab,
            inner: Arc::new(rules),
        }
    }
    fn text(&self, syntax: Syntax) -> PyResult<String> {
        rules_io::write_rules(&self.vocab.get().read(), &self.inner, syntax).map_err(value_error)
    }
    fn rule(&self, py: Python<'_>, index: usize) -> Rule {
        Rule {
            vocab: self.vocab.clone_ref(py),
            set: self.inner.clone(),
            index,
        }
    }
}

#[pymethods]
impl RuleSet {
    /// Read a rules file (libPRADA or native, detected) against `vocab`.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf, vocab: Py<Vocabulary>) -> PyResult<RuleSet> {
        load_rules(py, path, vocab)
    }

    /// The vocabulary.
    #[getter]
    fn vocabulary(&self, py: Python<'_>) -> Py<Vocabulary> {
        self.vocab.clone_ref(py)
    }

    /// The number of non-default rules.
    fn __len__(&self) -> usize {
        self.inner.rules.len()
    }

    fn __getitem__(&self, py: Python<'_>, index: isize) -> PyResult<Rule> {
        let n = self.inner.rules.len() as isize;
        let i = if index < 0 { index + n } else { index };
        if !(0..n).contains(&i) {
            return Err(pyo3::exceptions::PyIndexError::new_err(
                "rule index out of range",
            ));
        }
        Ok(self.rule(py, i as usize))
    }

    fn __iter__(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let rules: Vec<Rule> = (0..self.inner.rules.len())
            .map(|i| self.rule(py, i))
            .collect();
        let l = pyo3::types::PyList::new(py, rules)?;
        Ok(l.try_iter()?.into_any().unbind())
    }

    /// The non-default rules of action symbol `action`.
    fn rules_for(&self, py: Python<'_>, action: String) -> PyResult<Vec<Rule>> {
        let s = self
            .vocab
            .get()
            .read()
            .lookup(&action)
            .ok_or_else(|| value_error(format!("unknown symbol `{action}`")))?;
        Ok(self
            .inner
            .rules_for(s)
            .map(|(i, _)| self.rule(py, i))
            .collect())
    }

    /// The default rules: `{action name or None: (no_change, noise)}`, the
    /// probabilities of the no-change and the noise outcome (None: the
    /// rule for actions without their own).
    #[getter]
    fn default_rules<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let v = self.vocab.get().read();
        d.set_item(
            py.None(),
            (self.inner.default.no_change, self.inner.default.noise),
        )?;
        for (a, r) in &self.inner.action_defaults {
            d.set_item(v.symbol(*a).name.clone(), (r.no_change, r.noise))?;
        }
        Ok(d)
    }

    /// The rules file's text: `"native"` (the default, exact) or
    /// `"libprada"` (probabilities at 3 significant digits).
    #[pyo3(signature = (format = None))]
    fn to_string(&self, format: Option<String>) -> PyResult<String> {
        self.text(syntax_arg(format.as_deref(), Syntax::Native)?)
    }

    /// Write a rules file; the format follows the extension as on the
    /// command line (`.rk`: native, anything else: libPRADA) unless
    /// `format` (`"native"`, `"libprada"`) is given.
    #[pyo3(signature = (path, format = None))]
    fn save(&self, path: PathBuf, format: Option<String>) -> PyResult<()> {
        let text = self.text(syntax_arg(format.as_deref(), Syntax::for_output(&path))?)?;
        write_atomic(&path, text).map_err(|e| write_error(&path, &e))
    }

    /// The rules as a PPDDL domain (probabilistic effects; what `relkin
    /// export --ppddl` writes).
    fn to_ppddl(&self) -> String {
        relkin_rules::to_ppddl(&self.vocab.get().read(), &self.inner)
    }

    fn __str__(&self) -> PyResult<String> {
        self.text(Syntax::Native)
    }

    fn __repr__(&self) -> String {
        format!("<relkin.RuleSet: {} rules>", self.inner.rules.len())
    }
}

/// Read a rules file (libPRADA's or native, detected) against `vocab`; a
/// bad file raises `relkin.ParseError` with the located message.
#[pyfunction]
pub fn load_rules(py: Python<'_>, path: PathBuf, vocab: Py<Vocabulary>) -> PyResult<RuleSet> {
    let rules = {
        let mut v = vocab.get().write();
        rules_io::load_rules(&path, None, &mut v).map_err(|e| load_error(py, e))?
    };
    Ok(RuleSet::wrap(vocab, rules))
}

/// One outcome of a rule: its probability, the literals it changes (empty:
/// no change) and its reward (or None).
#[pyclass(module = "relkin", frozen, get_all)]
pub struct Outcome {
    /// The probability.
    pub probability: f64,
    /// The changed literals in the native syntax (`-on(X, Y)` removes).
    pub literals: Vec<String>,
    /// The outcome's reward, if any.
    pub reward: Option<f64>,
}

#[pymethods]
impl Outcome {
    fn __repr__(&self) -> String {
        format!(
            "Outcome({}, [{}], reward={:?})",
            self.probability,
            self.literals.join(", "),
            self.reward
        )
    }
}

/// One non-default NID rule: an action pattern (`push(X)`), a context (a
/// conjunction of literals over variables; variables that are not action
/// arguments are deictic references), outcomes and a noise outcome.
/// `str()` is the rule in the native syntax, `to_string("libprada")` in
/// libPRADA's.
#[pyclass(module = "relkin", frozen)]
pub struct Rule {
    vocab: Py<Vocabulary>,
    set: Arc<ERuleSet>,
    index: usize,
}

impl Rule {
    fn get(&self) -> &relkin_rules::Rule {
        &self.set.rules[self.index]
    }
    fn texts(&self, ls: &[Literal]) -> Vec<String> {
        let v = self.vocab.get().read();
        ls.iter().map(|l| literal_text(&v, l)).collect()
    }
}

#[pymethods]
impl Rule {
    /// The action pattern, e.g. `push(X)`.
    #[getter]
    fn action(&self) -> String {
        let v = self.vocab.get().read();
        literal_text(&v, &Literal::pos(self.get().action.clone()))
    }

    /// The action symbol's name.
    #[getter]
    fn action_name(&self) -> String {
        self.vocab
            .get()
            .read()
            .symbol(self.get().action.symbol)
            .name
            .clone()
    }

    /// The context literals.
    #[getter]
    fn context(&self) -> Vec<String> {
        self.texts(&self.get().context)
    }

    /// The non-noise outcomes.
    #[getter]
    fn outcomes(&self) -> Vec<Outcome> {
        self.get()
            .outcomes
            .iter()
            .map(|o| Outcome {
                probability: o.probability,
                literals: self.texts(&o.literals),
                reward: o.reward,
            })
            .collect()
    }

    /// The noise probability.
    #[getter]
    fn noise(&self) -> f64 {
        self.get().noise
    }

    /// The noise outcome's reward, if any.
    #[getter]
    fn noise_reward(&self) -> Option<f64> {
        self.get().noise_reward
    }

    /// The rule's number as the rules file shows it (`# Rule #N`; the
    /// default rule is 0).
    #[getter]
    fn number(&self) -> u32 {
        self.set.number(Some(self.index))
    }

    /// The rule in `"native"` (default) or `"libprada"` syntax.
    #[pyo3(signature = (format = None))]
    fn to_string(&self, format: Option<String>) -> PyResult<String> {
        let v = self.vocab.get().read();
        let mut out = String::new();
        match syntax_arg(format.as_deref(), Syntax::Native)? {
            Syntax::Native => rules_io::native::write_rule(&v, self.get(), None, &mut out),
            Syntax::LibPrada => {
                rules_io::libprada::write_rule(&v, self.get(), &mut out).map_err(value_error)?
            }
        }
        Ok(out)
    }

    fn __str__(&self) -> PyResult<String> {
        self.to_string(None)
    }

    fn __repr__(&self) -> String {
        format!("<relkin.Rule #{} {}>", self.number(), self.action())
    }
}
