//! PDDL domains (`relkin.load_domain`), pddlgym observations and AMLGym
//! traces as relkin experiences, and learned rules as a deterministic PDDL
//! domain. Python objects (pddlgym `Literal`s and `State`s) are read by
//! attribute, never through text.

use crate::data::{list_of, rewards_of};
use crate::errors::{parse_error, pddl_load_error, value_error};
use crate::rules::RuleSet;
use crate::vocab::{State, Unknown, Vocabulary, facts};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyString, PyTuple};
use relkin_engine::{
    ExperienceSet, Fact, GroundAtom, Range, SymbolKind, Value, Vocabulary as EVocab,
};
use relkin_pddl::ast::{AtomF, Problem, Term, TypedName};
use relkin_pddl::explore::{Transition, to_experiences};
use relkin_pddl::{Domain, Instance, traces};
use std::path::PathBuf;
use std::sync::Mutex;

/// A PDDL/PPDDL domain read by relkin-pddl: its vocabulary (predicates,
/// one unary predicate per type, actions), its exact NID rules, its
/// problems as states, and conversions of pddlgym observations and AMLGym
/// traces over it (see `docs/pddl.md`).
#[pyclass(module = "relkin", frozen)]
pub struct PddlDomain {
    /// The domain; its `vocab` lives in `vocab` between calls.
    domain: Mutex<Domain>,
    vocab: Py<Vocabulary>,
}

impl PddlDomain {
    /// Run `f` on the domain with its vocabulary in place (the objects `f`
    /// interns stay in the Python vocabulary).
    fn with<T>(&self, f: impl FnOnce(&mut Domain) -> T) -> T {
        let mut d = self.domain.lock().unwrap_or_else(|e| e.into_inner());
        let mut v = self.vocab.get().write();
        std::mem::swap(&mut d.vocab, &mut *v);
        let r = f(&mut d);
        std::mem::swap(&mut d.vocab, &mut *v);
        r
    }

    /// The names of the static predicates relkin adds to states (types,
    /// constant guards, `object`).
    fn static_symbols(&self) -> Vec<relkin_engine::SymbolId> {
        let d = self.domain.lock().unwrap_or_else(|e| e.into_inner());
        let mut s: Vec<_> = d.types.predicate.iter().flatten().copied().collect();
        s.extend(d.constant_guards.iter().map(|&(_, g)| g));
        s.extend(d.object_predicate);
        s
    }

    /// The state of a pddlgym observation: its objects with their types
    /// and its literals, resolved as a problem's initial state.
    fn observation(&self, py: Python<'_>, obs: &Bound<'_, PyAny>) -> PyResult<relkin_pddl::State> {
        let mut objects = obs
            .getattr(intern!(py, "objects"))?
            .try_iter()?
            .map(|o| {
                let o = o?;
                Ok(TypedName {
                    name: name_of(&o)?,
                    ty: match o.getattr(intern!(py, "var_type")) {
                        Ok(t) => name_of(&t)?,
                        Err(_) => relkin_pddl::ast::OBJECT.to_string(),
                    },
                    at: Default::default(),
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        // Sorted: a frozenset's order changes with the string hashing.
        objects.sort_by(|a, b| a.name.cmp(&b.name));
        let mut parts = obs
            .getattr(intern!(py, "literals"))?
            .try_iter()?
            .map(|l| literal_parts(&l?))
            .collect::<PyResult<Vec<_>>>()?;
        parts.sort_unstable();
        let init = parts
            .into_iter()
            .map(|(pred, args)| AtomF {
                pred,
                args: args.into_iter().map(Term::Name).collect(),
                at: Default::default(),
            })
            .collect();
        self.with(|d| {
            let p = Problem {
                name: "observation".into(),
                domain: d.ast.name.clone(),
                objects,
                init,
                goal: None,
                at: Default::default(),
            };
            Instance::resolve(d, &p).map(|i| i.init)
        })
        .map_err(|e| parse_error(py, &e.error))
    }

    fn ground_action(&self, py: Python<'_>, lit: &Bound<'_, PyAny>) -> PyResult<GroundAtom> {
        let mut v = self.vocab.get().write();
        crate::vocab::action(py, &mut v, lit, Unknown::Refuse)
    }
}

/// The name of a pddlgym entity (a `str` subclass) or anything with a
/// `name`.
fn name_of(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(s.to_cow()?.into_owned());
    }
    obj.getattr(intern!(obj.py(), "name"))?.extract()
}

/// A pddlgym literal's predicate name and argument names.
fn literal_parts(l: &Bound<'_, PyAny>) -> PyResult<(String, Vec<String>)> {
    let py = l.py();
    let name = name_of(&l.getattr(intern!(py, "predicate"))?)?;
    let args = l
        .getattr(intern!(py, "variables"))?
        .try_iter()?
        .map(|a| name_of(&a?))
        .collect::<PyResult<_>>()?;
    Ok((name, args))
}

/// The observation, action, next observation and rewards of a transition.
type TransitionParts<'py> = (
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Vec<f64>,
);

/// A transition tuple `(obs, action, next_obs[, reward])`.
fn transition_parts<'py>(t: &Bound<'py, PyAny>, i: usize) -> PyResult<TransitionParts<'py>> {
    let t = t.cast::<PyTuple>().map_err(|_| {
        value_error(format!(
            "transition {i}: expected a tuple (obs, action, next_obs[, reward])"
        ))
    })?;
    if !(3..=4).contains(&t.len()) {
        return Err(value_error(format!(
            "transition {i}: a tuple (obs, action, next_obs[, reward]) has 3 or 4 items, got {}",
            t.len()
        )));
    }
    let rewards = if t.len() == 4 {
        rewards_of(&t.get_item(3)?)?
    } else {
        Vec::new()
    };
    Ok((t.get_item(0)?, t.get_item(1)?, t.get_item(2)?, rewards))
}

#[pymethods]
impl PddlDomain {
    /// The domain's name.
    #[getter]
    fn name(&self) -> String {
        self.domain
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .name()
            .to_string()
    }

    /// The vocabulary.
    #[getter]
    fn vocabulary(&self, py: Python<'_>) -> Py<Vocabulary> {
        self.vocab.clone_ref(py)
    }

    /// The names of the predicates relkin adds to every state (one per
    /// type, constant guards `is-<c>`, `object`): static facts, not
    /// observations.
    #[getter]
    fn static_predicates(&self) -> Vec<String> {
        let v = self.vocab.get().read();
        self.static_symbols()
            .into_iter()
            .map(|s| v.symbol(s).name.clone())
            .collect()
    }

    /// The domain's constants with their guards, `[(constant, guard)]`:
    /// the guard `is-<c>` is a unary predicate true of the constant alone in
    /// every state (every constant gets one). What `relkin.learn(...,
    /// constants=...)` takes, so that learned rules can name the constants.
    #[getter]
    fn constants(&self) -> Vec<(String, String)> {
        self.with(|d| {
            d.guard_all_constants();
            d.constant_guards
                .iter()
                .map(|&(o, g)| {
                    (
                        d.vocab.object_name(o).to_string(),
                        d.vocab.symbol(g).name.clone(),
                    )
                })
                .collect()
        })
    }

    /// The domain's exact NID rules (one per operator, equality case and
    /// combination of `when` conditions; no noise). Raises
    /// `relkin.ParseError` if the domain has none (a construct the rules
    /// cannot express).
    #[getter]
    fn rules(&self, py: Python<'_>) -> PyResult<RuleSet> {
        let d = self.domain.lock().unwrap_or_else(|e| e.into_inner());
        match &d.rules {
            Ok(r) => Ok(RuleSet::wrap(self.vocab.clone_ref(py), r.clone())),
            Err(e) => Err(parse_error(py, &e.error)),
        }
    }

    /// A problem file's initial state and goal: `(State, goal)`, the goal
    /// as a list of literal strings when it is a conjunction of literals
    /// (else None).
    fn load_problem(
        &self,
        py: Python<'_>,
        path: PathBuf,
    ) -> PyResult<(State, Option<Vec<String>>)> {
        let inst = self
            .with(|d| Instance::load(d, &path))
            .map_err(|e| pddl_load_error(py, e))?;
        let v = self.vocab.get().read();
        let goal = inst.goal.literals.as_ref().map(|ls| {
            ls.iter()
                .map(|l| crate::vocab::literal_text(&v, l))
                .collect()
        });
        drop(v);
        Ok((
            State::from_facts(self.vocab.clone_ref(py), inst.init.facts())?,
            goal,
        ))
    }

    /// A problem file's action space: each action of the domain on
    /// pairwise distinct objects of its parameters' types (pddlgym's), as
    /// strings, by action symbol then arguments; what `relkin plan --domain D --problem P` lets the
    /// planner choose among (pass it as `relkin.plan(..., actions=...)`).
    fn ground_actions(&self, py: Python<'_>, path: PathBuf) -> PyResult<Vec<String>> {
        self.with(|d| {
            let inst = Instance::load(d, &path).map_err(|e| pddl_load_error(py, e))?;
            let acts = relkin_pddl::sim::Simulator::new(d, &inst).ground_actions();
            Ok(acts
                .iter()
                .map(|a| relkin_plan::show_step(&d.vocab, &relkin_plan::Step::Act(a.clone())))
                .collect())
        })
    }

    /// The relkin state of a pddlgym observation (its literals, plus the
    /// domain's static facts of its objects).
    fn pddlgym_state(&self, py: Python<'_>, obs: &Bound<'_, PyAny>) -> PyResult<State> {
        let s = self.observation(py, obs)?;
        State::from_facts(self.vocab.clone_ref(py), s.facts())
    }

    /// Experiences of pddlgym transitions `(obs, action, next_obs[,
    /// reward])` (as `env.reset()` / `env.step()` return them).
    fn pddlgym_experiences(
        &self,
        py: Python<'_>,
        transitions: &Bound<'_, PyAny>,
    ) -> PyResult<Py<PyList>> {
        let mut ts = Vec::new();
        for (i, t) in transitions.try_iter()?.enumerate() {
            let (obs, act, next, rewards) = transition_parts(&t?, i)?;
            ts.push(Transition {
                pre: self.observation(py, &obs)?,
                action: self.ground_action(py, &act)?,
                post: self.observation(py, &next)?,
                reward: rewards.first().copied(),
            });
        }
        let set = self.with(|d| to_experiences(d, &ts)).map_err(value_error)?;
        list_of(py, &self.vocab, set)
    }

    /// Experiences of AMLGym trace files (`(:trajectory (:state …) (:action
    /// …) …)`) over this domain, whose actions must be its operators;
    /// object types are inferred from the arguments they fill.
    fn trace_experiences(&self, py: Python<'_>, paths: Vec<PathBuf>) -> PyResult<Py<PyList>> {
        let mut all = Vec::new();
        for p in &paths {
            all.push(traces::load_trace(p).map_err(|e| pddl_load_error(py, e))?);
        }
        let set = self.with(|d| -> Result<ExperienceSet, PyErr> {
            let ts = traces::transitions(d, &all).map_err(|e| parse_error(py, &e.error))?;
            to_experiences(d, &ts).map_err(value_error)
        })?;
        list_of(py, &self.vocab, set)
    }

    /// `rules` as a deterministic PDDL domain with this domain's operators
    /// (names, parameters and types kept; per action its first rule's
    /// context over the action's arguments as the precondition and its most
    /// probable outcome as the effect; see `relkin_pddl::learned`).
    /// `unseen` says what an operator without rules gets: `"empty"` (the
    /// default) `(and)` for both, `"never"` a precondition that never holds
    /// (every positive literal over its parameters, which held in all of
    /// its zero pre-states, and the negation of the first) and no effect.
    #[pyo3(signature = (rules, unseen = "empty"))]
    fn deterministic_domain(&self, rules: &RuleSet, unseen: &str) -> PyResult<String> {
        if !rules.vocab.is(&self.vocab) {
            return Err(value_error("the rules belong to another vocabulary"));
        }
        let unseen = match unseen {
            "empty" => relkin_pddl::learned::Unseen::Empty,
            "never" => relkin_pddl::learned::Unseen::Never,
            other => {
                return Err(value_error(format!(
                    "unseen must be 'empty' or 'never', got {other:?}"
                )));
            }
        };
        let r = rules.inner.clone();
        self.with(|d| relkin_pddl::learned::deterministic_domain(d, &r, unseen))
            .map_err(value_error)
    }

    fn __repr__(&self) -> String {
        format!("<relkin.PddlDomain {}>", self.name())
    }
}

/// Read a PDDL/PPDDL domain file. A bad file raises `relkin.ParseError`
/// with the located message (`file:line:col: message`; unsupported
/// constructs say `unsupported: …`).
#[pyfunction]
pub fn load_domain(py: Python<'_>, path: PathBuf) -> PyResult<PddlDomain> {
    let mut d = Domain::load(&path).map_err(|e| pddl_load_error(py, e))?;
    let vocab = std::mem::take(&mut d.vocab);
    Ok(PddlDomain {
        domain: Mutex::new(d),
        vocab: Py::new(py, Vocabulary::wrap(vocab))?,
    })
}

/// The unary predicate of pddlgym type `ty` in an inferred vocabulary: the
/// type's name, or `<type>-type` when that name is taken by another kind
/// of symbol.
fn type_symbol(v: &mut EVocab, ty: &str) -> PyResult<relkin_engine::SymbolId> {
    for name in [ty.to_string(), format!("{ty}-type")] {
        match v.lookup(&name) {
            Some(s) if v.symbol(s).arity == 1 && v.symbol(s).kind == SymbolKind::Primitive => {
                return Ok(s);
            }
            Some(_) => continue,
            None => {
                return v
                    .declare(&name, 1, SymbolKind::Primitive, Range::Binary)
                    .map_err(value_error);
            }
        }
    }
    Err(value_error(format!(
        "no free name for the predicate of type `{ty}`"
    )))
}

/// The facts of a pddlgym observation in an inferred vocabulary: its
/// literals (unknown predicates declared) and, with `types`, one fact
/// `<type>(o)` per object.
fn inferred_facts(
    py: Python<'_>,
    v: &mut EVocab,
    vocab: &Py<Vocabulary>,
    obs: &Bound<'_, PyAny>,
    types: bool,
) -> PyResult<Vec<Fact>> {
    let mut out = facts(py, v, vocab, obs, Unknown::Declare)?;
    if types && let Ok(objects) = obs.getattr(intern!(py, "objects")) {
        // Sorted: a frozenset's order changes with the string hashing.
        let mut typed = Vec::new();
        for o in objects.try_iter()? {
            let o = o?;
            let Ok(t) = o.getattr(intern!(py, "var_type")) else {
                continue;
            };
            typed.push((name_of(&t)?, name_of(&o)?));
        }
        typed.sort_unstable();
        for (t, o) in typed {
            let s = type_symbol(v, &t)?;
            let obj = v.intern_object(&o);
            out.push(Fact {
                atom: GroundAtom::new(s, [obj]),
                value: Value(1.0),
            });
        }
        relkin_engine::state::normalize_facts(&mut out).map_err(value_error)?;
    }
    Ok(out)
}

/// The relkin state of a pddlgym observation over a vocabulary inferred
/// from the data: unknown predicates are declared; with `types`, each
/// object's type is a unary predicate (named after the type).
#[pyfunction]
#[pyo3(signature = (vocab, obs, types = true))]
pub fn pddlgym_state(
    py: Python<'_>,
    vocab: Py<Vocabulary>,
    obs: &Bound<'_, PyAny>,
    types: bool,
) -> PyResult<State> {
    let f = {
        let mut v = vocab.get().write();
        inferred_facts(py, &mut v, &vocab, obs, types)?
    };
    Ok(State { vocab, facts: f })
}

/// Experiences of pddlgym transitions `(obs, action, next_obs[, reward])`
/// over a vocabulary inferred from the data (see `pddlgym_state`); action
/// predicates are declared as actions.
#[pyfunction]
#[pyo3(signature = (vocab, transitions, types = true))]
pub fn pddlgym_experiences(
    py: Python<'_>,
    vocab: Py<Vocabulary>,
    transitions: &Bound<'_, PyAny>,
    types: bool,
) -> PyResult<Py<PyList>> {
    // Declare everything first, so that the deriver sees every symbol.
    let mut rows = Vec::new();
    {
        let mut v = vocab.get().write();
        for (i, t) in transitions.try_iter()?.enumerate() {
            let (obs, act, next, rewards) = transition_parts(&t?, i)?;
            let pre = inferred_facts(py, &mut v, &vocab, &obs, types)?;
            let a = crate::vocab::action(py, &mut v, &act, Unknown::Declare)?;
            let post = inferred_facts(py, &mut v, &vocab, &next, types)?;
            rows.push((pre, a, post, rewards));
        }
    }
    let v = vocab.get().read();
    let d = crate::data::deriver(&v)?;
    let mut set = ExperienceSet::new();
    for (pre, a, post, rewards) in rows {
        set.push(&v, &d, pre, a, post, rewards, 1.0)
            .map_err(value_error)?;
    }
    drop(v);
    list_of(py, &vocab, set)
}
