//! The syntax tree of PDDL/PPDDL domains and problems, as written (names
//! lower-cased, nothing resolved yet).
//!
//! Every node keeps the position it was read at in an [`At`], which compares
//! equal to every other position, so that two trees compare equal when they
//! say the same thing (the printer's round-trip test relies on it).

use relkin_engine::io::Pos;

/// A source position that never takes part in comparisons.
#[derive(Clone, Copy, Debug, Default)]
pub struct At(pub Pos);

impl PartialEq for At {
    fn eq(&self, _: &At) -> bool {
        true
    }
}

/// The root type of PDDL: every object has it.
pub const OBJECT: &str = "object";

/// A name with a type: a typed parameter `?x - block`, a declared object, a
/// constant, or a type with its parent type. Untyped names get [`OBJECT`].
#[derive(Clone, Debug, PartialEq)]
pub struct TypedName {
    /// The name (`?x` for variables).
    pub name: String,
    /// The type.
    pub ty: String,
    /// Where the name is.
    pub at: At,
}

/// An argument of an atom: a variable `?x` or an object/constant name.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Term {
    /// A variable, with its `?`.
    Var(String),
    /// An object or constant.
    Name(String),
}

impl Term {
    /// The term as written.
    pub fn text(&self) -> &str {
        match self {
            Term::Var(s) | Term::Name(s) => s,
        }
    }
}

/// A predicate applied to terms: `(on ?x ?y)`.
#[derive(Clone, Debug, PartialEq)]
pub struct AtomF {
    /// The predicate.
    pub pred: String,
    /// The arguments.
    pub args: Vec<Term>,
    /// Where the `(` is.
    pub at: At,
}

/// A goal description (precondition, `when` condition, derived body, goal).
#[derive(Clone, Debug, PartialEq)]
pub enum Formula {
    /// An atom.
    Atom(AtomF),
    /// `(= t1 t2)`.
    Eq(Term, Term, At),
    /// `(not f)`.
    Not(Box<Formula>, At),
    /// `(and f …)`; `(and)` is true.
    And(Vec<Formula>, At),
    /// `(or f …)`; `(or)` is false.
    Or(Vec<Formula>, At),
    /// `(imply a b)`.
    Imply(Box<Formula>, Box<Formula>, At),
    /// `(exists (vars) f)`.
    Exists(Vec<TypedName>, Box<Formula>, At),
    /// `(forall (vars) f)`.
    Forall(Vec<TypedName>, Box<Formula>, At),
}

impl Formula {
    /// Where the formula starts.
    pub fn at(&self) -> At {
        match self {
            Formula::Atom(a) => a.at,
            Formula::Eq(_, _, at)
            | Formula::Not(_, at)
            | Formula::And(_, at)
            | Formula::Or(_, at)
            | Formula::Imply(_, _, at)
            | Formula::Exists(_, _, at)
            | Formula::Forall(_, _, at) => *at,
        }
    }
}

/// A probability as written: `0.1`, `1`, `1/3`.
#[derive(Clone, Debug)]
pub struct Probability {
    /// Its value.
    pub value: f64,
    /// The text it was written as (printed back unchanged).
    pub text: String,
}

impl PartialEq for Probability {
    fn eq(&self, other: &Probability) -> bool {
        self.value.to_bits() == other.value.to_bits()
    }
}

/// An effect.
#[derive(Clone, Debug, PartialEq)]
pub enum Effect {
    /// The atom becomes true.
    Add(AtomF),
    /// `(not atom)`: the atom becomes false.
    Del(AtomF, At),
    /// `(and e …)`: all of them.
    And(Vec<Effect>, At),
    /// `(probabilistic p1 e1 … pk ek)`: one of them (or none, with the
    /// remaining probability).
    Prob(Vec<(Probability, Effect)>, At),
    /// `(when condition effect)`.
    When(Formula, Box<Effect>, At),
    /// `(forall (vars) effect)`.
    Forall(Vec<TypedName>, Box<Effect>, At),
}

impl Effect {
    /// Where the effect starts.
    pub fn at(&self) -> At {
        match self {
            Effect::Add(a) => a.at,
            Effect::Del(_, at)
            | Effect::And(_, at)
            | Effect::Prob(_, at)
            | Effect::When(_, _, at)
            | Effect::Forall(_, _, at) => *at,
        }
    }
}

/// A predicate declaration `(on ?x - block ?y - block)`.
#[derive(Clone, Debug, PartialEq)]
pub struct PredicateDecl {
    /// The name.
    pub name: String,
    /// The typed parameters.
    pub params: Vec<TypedName>,
    /// Where it is declared.
    pub at: At,
}

/// A derived predicate `(:derived (above ?x ?y) body)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Derived {
    /// The predicate (declared in `:predicates`).
    pub name: String,
    /// Its argument variables.
    pub args: Vec<String>,
    /// The body.
    pub body: Formula,
    /// Where the definition is.
    pub at: At,
}

/// An action schema (an operator).
#[derive(Clone, Debug, PartialEq)]
pub struct Action {
    /// The name.
    pub name: String,
    /// The typed parameters.
    pub params: Vec<TypedName>,
    /// The precondition (`None`: none written, i.e. true).
    pub precondition: Option<Formula>,
    /// The effect (`None`: none written, i.e. nothing changes).
    pub effect: Option<Effect>,
    /// Where `(:action` is.
    pub at: At,
}

/// A domain.
#[derive(Clone, Debug, PartialEq)]
pub struct Domain {
    /// Its name.
    pub name: String,
    /// The requirement flags as written (`:strips`, `:typing`, …).
    pub requirements: Vec<String>,
    /// The declared types with their parents (in declaration order).
    pub types: Vec<TypedName>,
    /// The constants.
    pub constants: Vec<TypedName>,
    /// The predicates (including pddlgym's action predicates).
    pub predicates: Vec<PredicateDecl>,
    /// pddlgym's action predicates, declared by `(:actions a b …)` (usually
    /// inside a comment); `None`: the operators are the actions.
    pub action_predicates: Option<Vec<(String, At)>>,
    /// The derived predicates.
    pub derived: Vec<Derived>,
    /// The action schemas.
    pub actions: Vec<Action>,
    /// Notes of the reader (a missing final `)`).
    pub notes: Vec<String>,
    /// Where `(define` is.
    pub at: At,
}

/// A problem.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// Its name.
    pub name: String,
    /// The domain it is for.
    pub domain: String,
    /// The objects.
    pub objects: Vec<TypedName>,
    /// The initial facts (ground atoms).
    pub init: Vec<AtomF>,
    /// The goal (`None`: no `:goal` section).
    pub goal: Option<Formula>,
    /// Where `(define` is.
    pub at: At,
}
