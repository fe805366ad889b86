//! `relkin.Vocabulary` and `relkin.State`, and the conversion of Python
//! literals (strings in the native syntax, `(name, arg, …)` tuples, pddlgym
//! `Literal` objects) straight to engine facts and actions.

use crate::errors::{load_error, parse_error, value_error, write_error};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};
use relkin_engine::io::{self, Syntax, write_atomic};
use relkin_engine::{
    Fact, GroundAtom, Literal, ObjectId, Range, SymbolId, SymbolKind, Value, Vocabulary as EVocab,
};
use std::path::PathBuf;
use std::sync::{RwLock, RwLockReadGuard, RwLockWriteGuard};

/// The symbols (predicates, functions, actions) and the objects of a
/// domain. States, experiences and rules refer to one vocabulary; objects
/// are added as data mentions them.
///
/// Build one from a file (`relkin.load_symbols`), from a PDDL domain
/// (`Vocabulary.from_pddl`), or in code: `v = Vocabulary();
/// v.declare("on", 2); v.declare("stack", 2, kind="action")`.
#[pyclass(module = "relkin", frozen)]
pub struct Vocabulary {
    inner: RwLock<EVocab>,
}

impl Vocabulary {
    /// Wrap an engine vocabulary.
    pub fn wrap(v: EVocab) -> Vocabulary {
        Vocabulary {
            inner: RwLock::new(v),
        }
    }
    /// Read access.
    pub fn read(&self) -> RwLockReadGuard<'_, EVocab> {
        self.inner.read().unwrap_or_else(|e| e.into_inner())
    }
    /// Write access.
    pub fn write(&self) -> RwLockWriteGuard<'_, EVocab> {
        self.inner.write().unwrap_or_else(|e| e.into_inner())
    }
}

fn kind_name(k: SymbolKind) -> &'static str {
    match k {
        SymbolKind::Action => "action",
        SymbolKind::Primitive => "primitive",
        SymbolKind::Derived => "derived",
    }
}

/// The syntax named `format` (`None`: `default`).
pub fn syntax_arg(format: Option<&str>, default: Syntax) -> PyResult<Syntax> {
    match format {
        None => Ok(default),
        Some(f) => f.parse::<Syntax>().map_err(value_error),
    }
}

#[pymethods]
impl Vocabulary {
    /// An empty vocabulary.
    #[new]
    fn py_new() -> Vocabulary {
        Vocabulary::wrap(EVocab::new())
    }

    /// The vocabulary of a PDDL/PPDDL domain file: its predicates, one unary
    /// predicate per type, its actions (see `docs/pddl.md`).
    #[staticmethod]
    fn from_pddl(py: Python<'_>, path: PathBuf) -> PyResult<Vocabulary> {
        let d =
            relkin_pddl::Domain::load(&path).map_err(|e| crate::errors::pddl_load_error(py, e))?;
        Ok(Vocabulary::wrap(d.vocab))
    }

    /// Declare a symbol and return nothing. `kind` is `"primitive"` (a
    /// predicate or function given by observation, the default) or
    /// `"action"`; `values` makes a function: `"integers"`, `"reals"` or a
    /// list of integers (default: a predicate, true or false).
    #[pyo3(signature = (name, arity, kind = None, values = None), text_signature = "(self, name, arity, kind='primitive', values=None)")]
    fn declare(
        &self,
        name: String,
        arity: u32,
        kind: Option<String>,
        values: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let kind = match kind.as_deref().unwrap_or("primitive") {
            "primitive" | "predicate" => SymbolKind::Primitive,
            "action" => SymbolKind::Action,
            other => {
                return Err(value_error(format!(
                    "kind must be \"primitive\" or \"action\", got {other:?} (derived symbols are declared in a symbols file)"
                )));
            }
        };
        let range = match values {
            None => Range::Binary,
            Some(v) => {
                if let Ok(s) = v.extract::<String>() {
                    match s.as_str() {
                        "integers" => Range::Integers,
                        "reals" => Range::Reals,
                        "binary" => Range::Binary,
                        other => {
                            return Err(value_error(format!(
                                "values must be \"integers\", \"reals\" or a list of integers, got {other:?}"
                            )));
                        }
                    }
                } else {
                    Range::IntegerSet(v.extract::<Vec<i64>>()?)
                }
            }
        };
        if kind == SymbolKind::Action && !range.is_binary() {
            return Err(value_error("an action has no values"));
        }
        self.write()
            .declare(&name, arity, kind, range)
            .map(|_| ())
            .map_err(value_error)
    }

    /// Every symbol as `(name, arity, kind)`, kind one of `"action"`,
    /// `"primitive"`, `"derived"`, in declaration order.
    fn symbols(&self) -> Vec<(String, u32, &'static str)> {
        self.read()
            .symbols()
            .map(|(_, s)| (s.name.clone(), s.arity, kind_name(s.kind)))
            .collect()
    }

    /// The names of the action symbols.
    #[getter]
    fn actions(&self) -> Vec<String> {
        let v = self.read();
        v.actions().map(|a| v.symbol(a).name.clone()).collect()
    }

    /// The names of the objects, in the order they were added.
    #[getter]
    fn objects(&self) -> Vec<String> {
        let v = self.read();
        (0..v.num_objects())
            .map(|i| v.object_name(ObjectId::from(i)).to_string())
            .collect()
    }

    /// Is there a symbol of this name?
    fn __contains__(&self, name: String) -> bool {
        self.read().lookup(&name).is_some()
    }

    fn __len__(&self) -> usize {
        self.read().num_symbols()
    }

    fn __repr__(&self) -> String {
        let v = self.read();
        format!(
            "<relkin.Vocabulary: {} symbols ({} actions), {} objects>",
            v.num_symbols(),
            v.actions().count(),
            v.num_objects()
        )
    }

    /// The vocabulary as a symbols file's text (`format`: `"native"`, the
    /// default, or `"libprada"`).
    #[pyo3(signature = (format = None))]
    fn to_string(&self, format: Option<String>) -> PyResult<String> {
        let syntax = syntax_arg(format.as_deref(), Syntax::Native)?;
        io::write_symbols(&self.read(), syntax).map_err(value_error)
    }

    /// Write the vocabulary as a symbols file (format from the extension:
    /// `.rk` native, else libPRADA, unless `format` is given).
    #[pyo3(signature = (path, format = None))]
    fn save(&self, path: PathBuf, format: Option<String>) -> PyResult<()> {
        let syntax = syntax_arg(format.as_deref(), Syntax::for_output(&path))?;
        let text = io::write_symbols(&self.read(), syntax).map_err(value_error)?;
        write_atomic(&path, text).map_err(|e| write_error(&path, &e))
    }

    /// A state of this vocabulary from literals (see `relkin.State`).
    fn state(slf: &Bound<'_, Self>, literals: &Bound<'_, PyAny>) -> PyResult<State> {
        State::from_py(slf.py(), slf.clone().unbind(), literals, false)
    }
}

/// Load a vocabulary from a symbols file (libPRADA's `symbols.dat` or the
/// native syntax, detected). A bad file raises `relkin.ParseError` with
/// the located message `file:line:col: message`.
#[pyfunction]
pub fn load_symbols(py: Python<'_>, path: PathBuf) -> PyResult<Vocabulary> {
    io::load_symbols(&path, None)
        .map(Vocabulary::wrap)
        .map_err(|e| load_error(py, e))
}

/// The name of a Python object naming a symbol or an object: a `str` (a
/// pddlgym `TypedEntity` is one, its text the name) or anything with a
/// `name` attribute.
fn name_of(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(s.to_cow()?.into_owned());
    }
    if let Ok(n) = obj.getattr(intern!(obj.py(), "name")) {
        return n.extract();
    }
    obj.str()?.extract()
}

/// How conversions treat a name the vocabulary does not know.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unknown {
    /// An error.
    Refuse,
    /// Declare it (a primitive predicate, or an action symbol for actions)
    /// with the arity of its first use.
    Declare,
}

/// The symbol `name` of arity `arity` and kind `want` (`Action` or not).
fn symbol(
    v: &mut EVocab,
    name: &str,
    arity: usize,
    action: bool,
    unknown: Unknown,
) -> PyResult<SymbolId> {
    let s = match v.lookup(name) {
        Some(s) => s,
        None if unknown == Unknown::Declare => {
            let kind = if action {
                SymbolKind::Action
            } else {
                SymbolKind::Primitive
            };
            v.declare(name, arity as u32, kind, Range::Binary)
                .map_err(value_error)?
        }
        None => return Err(value_error(format!("unknown symbol `{name}`"))),
    };
    let sym = v.symbol(s);
    if sym.arity as usize != arity {
        return Err(value_error(format!(
            "wrong number of arguments: `{name}` takes {}, got {arity}",
            sym.arity
        )));
    }
    if action != (sym.kind == SymbolKind::Action) {
        return Err(value_error(if action {
            format!("`{name}` is not an action symbol")
        } else {
            format!("action `{name}` where a state literal is expected")
        }));
    }
    Ok(s)
}

/// A literal given as a pddlgym `Literal` (`predicate.name`, `variables`,
/// `is_negative`) or a tuple `(name, arg, …)`: its name, arguments and
/// whether it is negated. `None` for anything else.
fn structured(obj: &Bound<'_, PyAny>) -> PyResult<Option<(String, Vec<String>, bool)>> {
    let py = obj.py();
    if let Ok(t) = obj.cast::<PyTuple>() {
        let mut it = t.iter();
        let Some(first) = it.next() else {
            return Err(value_error("an empty tuple is not a literal"));
        };
        let name: String = first.extract()?;
        let (name, negated) = match name.strip_prefix('-') {
            Some(n) => (n.to_string(), true),
            None => (name, false),
        };
        let args = it.map(|a| name_of(&a)).collect::<PyResult<_>>()?;
        return Ok(Some((name, args, negated)));
    }
    let Ok(pred) = obj.getattr(intern!(py, "predicate")) else {
        return Ok(None);
    };
    let name: String = pred.getattr(intern!(py, "name"))?.extract()?;
    let vars = obj.getattr(intern!(py, "variables"))?;
    let args = vars
        .try_iter()?
        .map(|a| name_of(&a?))
        .collect::<PyResult<Vec<_>>>()?;
    let neg = |attr: &Bound<'_, PyString>| -> PyResult<bool> {
        match obj.getattr(attr) {
            Ok(x) => x.is_truthy(),
            Err(_) => Ok(false),
        }
    };
    let negated = neg(intern!(py, "is_negative"))? || neg(intern!(py, "is_anti"))?;
    Ok(Some((name, args, negated)))
}

/// The ground atom of `name(args)`.
fn ground(
    v: &mut EVocab,
    name: &str,
    args: &[String],
    action: bool,
    unknown: Unknown,
) -> PyResult<GroundAtom> {
    let s = symbol(v, name, args.len(), action, unknown)?;
    Ok(GroundAtom::new(s, args.iter().map(|a| v.intern_object(a))))
}

/// The primitive facts of a state given as a `relkin.State`, a string of
/// comma-separated literals in the native syntax, a pddlgym observation
/// (anything with `literals`), or an iterable of literals (strings, tuples,
/// pddlgym `Literal`s). Sorted and without duplicates.
pub fn facts(
    py: Python<'_>,
    v: &mut EVocab,
    vocab: &Py<Vocabulary>,
    obj: &Bound<'_, PyAny>,
    unknown: Unknown,
) -> PyResult<Vec<Fact>> {
    if let Ok(s) = obj.cast::<State>() {
        let s = s.get();
        if !s.vocab.is(vocab) {
            return Err(value_error("the state belongs to another vocabulary"));
        }
        return Ok(s.facts.clone());
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return io::read_facts(&s.to_cow()?, v).map_err(|e| parse_error(py, &e));
    }
    // A pddlgym observation (a named tuple) holds its literals in
    // `literals`.
    let items = obj
        .getattr(intern!(py, "literals"))
        .unwrap_or_else(|_| obj.clone());
    let mut out = Vec::new();
    let mut parts = Vec::new();
    for item in items.try_iter()? {
        let item = item?;
        if let Ok(s) = item.cast::<PyString>() {
            out.extend(io::read_facts(&s.to_cow()?, v).map_err(|e| parse_error(py, &e))?);
            continue;
        }
        let Some((name, args, negated)) = structured(&item)? else {
            return Err(value_error(format!(
                "not a literal: {} (give a string like \"on(a, b)\", a tuple (\"on\", \"a\", \"b\") or a pddlgym Literal)",
                item.repr()?
            )));
        };
        if negated {
            return Err(value_error(format!(
                "negated literal `{name}` in a state (states list only what is true)"
            )));
        }
        parts.push((name, args));
    }
    // Sets (a pddlgym observation's frozenset) iterate in an order that
    // changes with the process's string hashing: declare symbols and intern
    // objects in sorted order, so that ids do not depend on it.
    parts.sort_unstable();
    for (name, args) in parts {
        let atom = ground(v, &name, &args, false, unknown)?;
        if v.symbol(atom.symbol).kind == SymbolKind::Primitive {
            out.push(Fact {
                atom,
                value: Value(1.0),
            });
        }
    }
    relkin_engine::state::normalize_facts(&mut out).map_err(value_error)?;
    Ok(out)
}

/// A ground action given as a string (`"push(a, b)"`), a tuple
/// `("push", "a", "b")` or a pddlgym `Literal`.
pub fn action(
    py: Python<'_>,
    v: &mut EVocab,
    obj: &Bound<'_, PyAny>,
    unknown: Unknown,
) -> PyResult<GroundAtom> {
    if let Ok(s) = obj.cast::<PyString>() {
        return io::read_action(&s.to_cow()?, v).map_err(|e| parse_error(py, &e));
    }
    match structured(obj)? {
        Some((name, args, false)) => ground(v, &name, &args, true, unknown),
        Some((name, _, true)) => Err(value_error(format!("negated action `{name}`"))),
        None => Err(value_error(format!(
            "not an action: {} (give a string like \"push(a)\", a tuple or a pddlgym Literal)",
            obj.repr()?
        ))),
    }
}

/// Ground literals (a goal): a string of comma-separated literals, or an
/// iterable of strings, tuples (`("-on", "a", "b")` negated) and pddlgym
/// literals.
pub fn ground_literals(
    py: Python<'_>,
    v: &mut EVocab,
    obj: &Bound<'_, PyAny>,
) -> PyResult<Vec<Literal>> {
    if let Ok(s) = obj.cast::<PyString>() {
        return io::read_ground_literals(&s.to_cow()?, v).map_err(|e| parse_error(py, &e));
    }
    let mut out = Vec::new();
    for item in obj.try_iter()? {
        let item = item?;
        if let Ok(s) = item.cast::<PyString>() {
            out.extend(io::read_ground_literals(&s.to_cow()?, v).map_err(|e| parse_error(py, &e))?);
            continue;
        }
        let Some((name, args, negated)) = structured(&item)? else {
            return Err(value_error(format!("not a literal: {}", item.repr()?)));
        };
        let a = ground(v, &name, &args, false, Unknown::Refuse)?.to_atom();
        out.push(if negated {
            Literal::neg(a)
        } else {
            Literal::pos(a)
        });
    }
    Ok(out)
}

/// A fact in the native syntax: `on(a, b)`, `height(a) = 2`.
pub fn fact_text(v: &EVocab, f: &Fact) -> String {
    let mut s = String::new();
    io::native::write_fact(v, f, &mut s);
    s
}

/// A ground action in the native syntax: `push(a, b)`.
pub fn action_text(v: &EVocab, a: &GroundAtom) -> String {
    let mut s = String::new();
    io::native::write_atom(v, &a.to_atom(), &mut s);
    s
}

/// A literal (of a rule or a goal) in the native syntax.
pub fn literal_text(v: &EVocab, l: &Literal) -> String {
    let mut s = String::new();
    io::native::write_literal(v, l, &mut s);
    s
}

/// A state: the true primitive facts of one moment (closed world), over a
/// vocabulary. Derived facts are computed from them where needed.
///
/// `State(vocab, literals)` takes a string of comma-separated literals in
/// the native syntax (`"on(a, b), clear(a), height(a) = 2"`), or an
/// iterable of literals: strings, tuples `("on", "a", "b")` or pddlgym
/// `Literal` objects, or a pddlgym observation. Iterating gives the facts as
/// strings in the native syntax; states compare equal when they hold the
/// same facts.
#[pyclass(module = "relkin", frozen)]
pub struct State {
    /// The vocabulary.
    pub vocab: Py<Vocabulary>,
    /// The primitive facts, sorted.
    pub facts: Vec<Fact>,
}

impl State {
    /// A state of `vocab` from Python literals.
    pub fn from_py(
        py: Python<'_>,
        vocab: Py<Vocabulary>,
        literals: &Bound<'_, PyAny>,
        declare: bool,
    ) -> PyResult<State> {
        let unknown = if declare {
            Unknown::Declare
        } else {
            Unknown::Refuse
        };
        let facts = {
            let mut v = vocab.get().write();
            facts(py, &mut v, &vocab, literals, unknown)?
        };
        Ok(State { vocab, facts })
    }
    /// A state from engine facts (primitive ones kept, sorted).
    pub fn from_facts(vocab: Py<Vocabulary>, facts: Vec<Fact>) -> PyResult<State> {
        let facts = {
            let v = vocab.get().read();
            relkin_engine::experience::primitives(&v, facts).map_err(value_error)?
        };
        Ok(State { vocab, facts })
    }
}

#[pymethods]
impl State {
    #[new]
    fn py_new(
        py: Python<'_>,
        vocab: Py<Vocabulary>,
        literals: &Bound<'_, PyAny>,
    ) -> PyResult<State> {
        State::from_py(py, vocab, literals, false)
    }

    /// The vocabulary.
    #[getter]
    fn vocabulary(&self, py: Python<'_>) -> Py<Vocabulary> {
        self.vocab.clone_ref(py)
    }

    /// The facts as strings in the native syntax, sorted.
    fn literals(&self) -> Vec<String> {
        let v = self.vocab.get().read();
        self.facts.iter().map(|f| fact_text(&v, f)).collect()
    }

    /// The true predicate facts as `(name, (arg, …))` (function facts are
    /// left out), sorted like `literals()`.
    fn atoms(&self) -> Vec<(String, Vec<String>)> {
        let v = self.vocab.get().read();
        self.facts
            .iter()
            .filter(|f| v.symbol(f.atom.symbol).range.is_binary())
            .map(|f| {
                (
                    v.symbol(f.atom.symbol).name.clone(),
                    f.atom
                        .args
                        .iter()
                        .map(|&o| v.object_name(o).to_string())
                        .collect(),
                )
            })
            .collect()
    }

    /// The primitive and the derived facts, as strings.
    fn derived(&self) -> PyResult<Vec<String>> {
        let v = self.vocab.get().read();
        let d = relkin_engine::Deriver::new(&v).map_err(value_error)?;
        let all = d.derive(&v, self.facts.clone()).map_err(value_error)?;
        Ok(all.iter().map(|f| fact_text(&v, f)).collect())
    }

    fn __len__(&self) -> usize {
        self.facts.len()
    }

    fn __iter__(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let l = pyo3::types::PyList::new(py, self.literals())?;
        Ok(l.try_iter()?.into_any().unbind())
    }

    fn __contains__(&self, py: Python<'_>, literal: &Bound<'_, PyAny>) -> PyResult<bool> {
        let mut v = self.vocab.get().write();
        let f = facts(py, &mut v, &self.vocab, literal, Unknown::Refuse);
        // An unknown symbol or object is not in the state.
        Ok(f.is_ok_and(|fs| fs.iter().all(|x| self.facts.binary_search(x).is_ok())))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<State>()
            .is_ok_and(|o| o.get().vocab.is(&self.vocab) && o.get().facts == self.facts)
    }

    fn __hash__(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        for f in &self.facts {
            f.atom.hash(&mut h);
            f.value.0.to_bits().hash(&mut h);
        }
        h.finish()
    }

    fn __str__(&self) -> String {
        self.literals().join(", ")
    }

    fn __repr__(&self) -> String {
        format!("relkin.State({:?})", self.__str__())
    }

    /// The state as a state file's text (`"native"`, the default, or
    /// `"libprada"`).
    #[pyo3(signature = (format = None))]
    fn to_string(&self, format: Option<String>) -> PyResult<String> {
        let syntax = syntax_arg(format.as_deref(), Syntax::Native)?;
        io::write_state(&self.vocab.get().read(), &self.facts, syntax).map_err(value_error)
    }

    /// Write the state file (format from the extension as for rules).
    #[pyo3(signature = (path, format = None))]
    fn save(&self, path: PathBuf, format: Option<String>) -> PyResult<()> {
        let syntax = syntax_arg(format.as_deref(), Syntax::for_output(&path))?;
        let text =
            io::write_state(&self.vocab.get().read(), &self.facts, syntax).map_err(value_error)?;
        write_atomic(&path, text).map_err(|e| write_error(&path, &e))
    }
}

/// Load a state file against `vocab` (its objects are added to it).
#[pyfunction]
pub fn load_state(py: Python<'_>, path: PathBuf, vocab: Py<Vocabulary>) -> PyResult<State> {
    let facts = {
        let mut v = vocab.get().write();
        io::load_state(&path, None, &mut v).map_err(|e| load_error(py, e))?
    };
    Ok(State { vocab, facts })
}
