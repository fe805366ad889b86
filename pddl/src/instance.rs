//! Problems resolved against a domain ([`Instance`]): objects with their
//! types, the initial state and the goal.
//!
//! A state ([`State`]) is the set of true primitive atoms: the problem's
//! `:init` (without pddlgym's action literals, which only list the valid
//! actions), plus one fact per object and type of the object or an ancestor
//! (`block(a)`), the guards of the constants (`is-c(c)`) and, where the rules
//! need it, `object(o)`. These static facts never change; they let rules
//! test types and constants.

use crate::ast::{self, Term};
use crate::domain::{Domain, PredKind};
use crate::error::{LoadError, PddlError, read_file};
use crate::ir::{Cond, RTerm, TypeId};
use crate::parse::parse_problem;
use crate::resolve::Resolver;
use relkin_engine::io::Goal as EngineGoal;
use relkin_engine::{Atom, Fact, GroundAtom, Literal, ObjectId, SymbolKind, Term as ETerm};
use std::collections::BTreeMap;
use std::path::Path;

/// A state: its true primitive atoms, sorted and without duplicates.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct State {
    atoms: Vec<GroundAtom>,
}

impl State {
    /// The state with these true atoms (any order, duplicates merged).
    pub fn new(mut atoms: Vec<GroundAtom>) -> State {
        atoms.sort();
        atoms.dedup();
        State { atoms }
    }
    /// The true atoms, sorted.
    pub fn atoms(&self) -> &[GroundAtom] {
        &self.atoms
    }
    /// Does the atom hold?
    pub fn contains(&self, a: &GroundAtom) -> bool {
        self.atoms.binary_search(a).is_ok()
    }
    /// The state as engine facts (sorted, as [`relkin_rules::model::predict`]
    /// lists successors).
    pub fn facts(&self) -> Vec<Fact> {
        self.atoms
            .iter()
            .map(|a| Fact::pred(a.symbol, a.args.iter().copied()))
            .collect()
    }
    /// The state made of the binary facts of `facts`.
    pub fn from_facts(facts: &[Fact]) -> State {
        State::new(facts.iter().map(|f| f.atom.clone()).collect())
    }
    /// The state after deleting `dels` and then adding `adds` (so an atom
    /// both deleted and added is true, as in PDDL).
    pub fn apply(&self, adds: &[GroundAtom], dels: &[GroundAtom]) -> State {
        let mut atoms: Vec<GroundAtom> = self
            .atoms
            .iter()
            .filter(|a| !dels.contains(a) || adds.contains(a))
            .cloned()
            .collect();
        atoms.extend(adds.iter().cloned());
        State::new(atoms)
    }
}

/// A goal: a ground formula, and where it is a conjunction of (possibly
/// negated) atoms, those literals.
#[derive(Clone, Debug, PartialEq)]
pub struct Goal {
    /// The resolved formula (`None`: the problem has no goal).
    pub formula: Option<Cond>,
    /// The variables of the formula's quantifiers.
    pub vars: Vec<crate::ir::VarDecl>,
    /// The goal as ground literals over objects, if it is a conjunction of
    /// atoms and negated atoms (equalities between objects are decided).
    pub literals: Option<Vec<Literal>>,
}

impl Goal {
    /// The goal as the engine's goal type (a conjunction), for the planner.
    pub fn to_engine(&self) -> Option<EngineGoal> {
        self.literals.clone().map(EngineGoal::All)
    }
}

/// A problem resolved against a domain.
#[derive(Clone, Debug)]
pub struct Instance {
    /// The problem's name.
    pub name: String,
    /// Every object (the problem's and the domain's constants) with its type.
    pub objects: Vec<(ObjectId, TypeId)>,
    /// Per type: the objects of that type or a descendant, sorted.
    pub by_type: Vec<Vec<ObjectId>>,
    /// The initial state.
    pub init: State,
    /// The goal.
    pub goal: Goal,
}

fn invalid(at: ast::At, token: &str, message: impl Into<String>) -> PddlError {
    PddlError::invalid(at.0, token, message)
}

/// The ground literals of a goal that is a conjunction of literals.
fn goal_literals(c: &Cond) -> Option<Vec<Literal>> {
    let atom = |a: &crate::ir::RAtom| -> Option<Atom> {
        let mut args = Vec::new();
        for t in &a.args {
            match t {
                RTerm::Obj(o) => args.push(ETerm::obj(*o)),
                RTerm::Var(_) => return None,
            }
        }
        Some(Atom::new(a.symbol, args))
    };
    let mut out = Vec::new();
    let mut stack = vec![c];
    while let Some(x) = stack.pop() {
        match x {
            Cond::And(cs) => stack.extend(cs.iter().rev()),
            Cond::Atom(a) => out.push(Literal::pos(atom(a)?)),
            Cond::Not(b) => match b.as_ref() {
                Cond::Atom(a) => out.push(Literal::neg(atom(a)?)),
                Cond::Eq(RTerm::Obj(a), RTerm::Obj(b)) if a != b => {}
                _ => return None,
            },
            Cond::Eq(RTerm::Obj(a), RTerm::Obj(b)) if a == b => {}
            _ => return None,
        }
    }
    Some(out)
}

impl Instance {
    /// Read a problem file and resolve it against `domain` (whose vocabulary
    /// interns the problem's objects).
    pub fn load(domain: &mut Domain, path: &Path) -> Result<Instance, LoadError> {
        let text = read_file(path)?;
        Instance::from_text(domain, &text).map_err(|e| LoadError::Pddl(e.in_file(Some(path))))
    }

    /// Read a problem from its text.
    pub fn from_text(domain: &mut Domain, text: &str) -> Result<Instance, PddlError> {
        Instance::resolve(domain, &parse_problem(text)?)
    }

    /// Resolve a parsed problem.
    pub fn resolve(domain: &mut Domain, p: &ast::Problem) -> Result<Instance, PddlError> {
        if p.domain != domain.ast.name {
            return Err(invalid(
                p.at,
                &p.domain,
                format!(
                    "the problem is for domain `{}`, not `{}`",
                    p.domain, domain.ast.name
                ),
            ));
        }
        let mut names: BTreeMap<String, ObjectId> = BTreeMap::new();
        let mut objects: Vec<(ObjectId, TypeId)> = Vec::new();
        for &(o, t) in &domain.constants {
            names.insert(domain.vocab.object_name(o).to_string(), o);
            objects.push((o, t));
        }
        for x in &p.objects {
            let ty = domain
                .types
                .lookup(&x.ty)
                .ok_or_else(|| invalid(x.at, &x.ty, format!("unknown type `{}`", x.ty)))?;
            if let Some(&o) = names.get(&x.name) {
                let t0 = objects.iter().find(|y| y.0 == o).expect("listed").1;
                if t0 != ty {
                    return Err(invalid(
                        x.at,
                        &x.name,
                        format!("object `{}` is declared with two types", x.name),
                    ));
                }
                continue;
            }
            let o = domain.vocab.intern_object(&x.name);
            names.insert(x.name.clone(), o);
            objects.push((o, ty));
        }
        objects.sort();
        let types = &domain.types;
        let mut by_type = vec![Vec::new(); types.names.len()];
        let mut atoms = Vec::new();
        for &(o, t) in &objects {
            for a in types.ancestors(t) {
                by_type[a.index()].push(o);
                if let Some(s) = types.predicate[a.index()] {
                    atoms.push(GroundAtom::new(s, [o]));
                }
            }
            if let Some(s) = domain.object_predicate {
                atoms.push(GroundAtom::new(s, [o]));
            }
        }
        for &(o, s) in &domain.constant_guards {
            atoms.push(GroundAtom::new(s, [o]));
        }
        let preds: BTreeMap<String, PredKind> = domain
            .vocab
            .symbols()
            .filter(|(_, s)| s.range.is_binary())
            .map(|(_, s)| {
                let k = match s.kind {
                    SymbolKind::Action => PredKind::Action,
                    SymbolKind::Derived => PredKind::Derived,
                    SymbolKind::Primitive => PredKind::Primitive,
                };
                (s.name.clone(), k)
            })
            .collect();
        let mut r = Resolver::new(&mut domain.vocab, types, &preds, &names);
        for a in &p.init {
            if let Some(t) = a.args.iter().find(|t| matches!(t, Term::Var(_))) {
                return Err(invalid(
                    a.at,
                    t.text(),
                    "variables are not allowed in `:init`",
                ));
            }
            let (ra, kind) = r.atom(a)?;
            match kind {
                PredKind::Primitive => {}
                // pddlgym lists the valid actions in `:init`; they are not facts.
                PredKind::Action => continue,
                PredKind::Derived => {
                    return Err(invalid(
                        a.at,
                        &a.pred,
                        format!("derived predicate `{}` in `:init` (it is computed)", a.pred),
                    ));
                }
            }
            let args = ra.args.iter().map(|t| match t {
                RTerm::Obj(o) => *o,
                RTerm::Var(_) => unreachable!("ground"),
            });
            atoms.push(GroundAtom::new(ra.symbol, args));
        }
        let formula = match &p.goal {
            Some(g) => Some(r.cond(g)?),
            None => None,
        };
        let literals = formula.as_ref().and_then(goal_literals);
        let vars = r.vars;
        Ok(Instance {
            name: p.name.clone(),
            objects,
            by_type,
            init: State::new(atoms),
            goal: Goal {
                formula,
                vars,
                literals,
            },
        })
    }

    /// The type of an object of the instance.
    pub fn type_of(&self, o: ObjectId) -> Option<TypeId> {
        self.objects
            .binary_search_by_key(&o, |x| x.0)
            .ok()
            .map(|i| self.objects[i].1)
    }

    /// The objects of type `t` (or a descendant).
    pub fn of_type(&self, t: TypeId) -> &[ObjectId] {
        &self.by_type[t.index()]
    }
}
