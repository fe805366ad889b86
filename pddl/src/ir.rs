//! The resolved form of a domain that the simulator interprets and the
//! translation compiles: predicates are vocabulary symbols, constants are
//! objects, variables are indices into one table per operator (quantified
//! variables included, each quantifier with its own indices), types are
//! [`TypeId`]s.

use relkin_engine::io::Pos;
use relkin_engine::{ObjectId, SymbolId};
use smallvec::SmallVec;

/// A type of the domain's hierarchy; `TypeId(0)` is `object`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct TypeId(pub u32);

impl TypeId {
    /// The root type `object`.
    pub const OBJECT: TypeId = TypeId(0);
    /// The id as an index.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// The type hierarchy (single inheritance, rooted at `object`).
#[derive(Clone, Debug)]
pub struct Types {
    /// Type names; `names[0]` is `object`.
    pub names: Vec<String>,
    /// The parent of each type (`None` for `object`).
    pub parent: Vec<Option<TypeId>>,
    /// The unary predicate of each type (`None` for `object` and in untyped
    /// domains).
    pub predicate: Vec<Option<SymbolId>>,
}

impl Types {
    /// Look a type up by name.
    pub fn lookup(&self, name: &str) -> Option<TypeId> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| TypeId(i as u32))
    }
    /// Is `a` the type `b` or one of its descendants?
    pub fn is_subtype(&self, a: TypeId, b: TypeId) -> bool {
        let mut t = Some(a);
        while let Some(x) = t {
            if x == b {
                return true;
            }
            t = self.parent[x.index()];
        }
        false
    }
    /// The more specific of two types if one is a subtype of the other (so
    /// that one object can have both), else `None`.
    pub fn meet(&self, a: TypeId, b: TypeId) -> Option<TypeId> {
        if self.is_subtype(a, b) {
            Some(a)
        } else if self.is_subtype(b, a) {
            Some(b)
        } else {
            None
        }
    }
    /// `t` and its ancestors, `t` first.
    pub fn ancestors(&self, t: TypeId) -> Vec<TypeId> {
        let mut out = Vec::new();
        let mut x = Some(t);
        while let Some(y) = x {
            out.push(y);
            x = self.parent[y.index()];
        }
        out
    }
    /// The name of a type.
    pub fn name(&self, t: TypeId) -> &str {
        &self.names[t.index()]
    }
}

/// A variable of an operator or a definition.
#[derive(Clone, Debug, PartialEq)]
pub struct VarDecl {
    /// Its name as written (`?x`).
    pub name: String,
    /// Its type.
    pub ty: TypeId,
}

/// An argument: a variable (index into the variable table) or an object.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum RTerm {
    /// A variable.
    Var(u32),
    /// An object (a constant of the domain or an object of the problem).
    Obj(ObjectId),
}

/// A resolved atom.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RAtom {
    /// The predicate.
    pub symbol: SymbolId,
    /// The arguments.
    pub args: SmallVec<[RTerm; 3]>,
}

/// A resolved formula (`imply` is rewritten as `or`).
#[derive(Clone, Debug, PartialEq)]
pub enum Cond {
    /// An atom.
    Atom(RAtom),
    /// Two terms denote the same object.
    Eq(RTerm, RTerm),
    /// Negation.
    Not(Box<Cond>),
    /// Conjunction (empty: true).
    And(Vec<Cond>),
    /// Disjunction (empty: false).
    Or(Vec<Cond>),
    /// Some objects of the variables' types satisfy the body.
    Exists(Vec<u32>, Box<Cond>),
    /// All objects of the variables' types satisfy the body.
    Forall(Vec<u32>, Box<Cond>),
}

/// A resolved effect.
#[derive(Clone, Debug, PartialEq)]
pub enum Eff {
    /// The atom becomes true.
    Add(RAtom),
    /// The atom becomes false.
    Del(RAtom),
    /// All of them.
    And(Vec<Eff>),
    /// One branch with its probability; none with the remaining probability.
    Prob(Vec<(f64, Eff)>),
    /// The effect if the condition holds in the state before the action.
    When(Cond, Box<Eff>),
    /// The effect for every binding of the variables.
    Forall(Vec<u32>, Box<Eff>),
}

/// A resolved action schema.
#[derive(Clone, Debug)]
pub struct Operator {
    /// The schema's name.
    pub name: String,
    /// Where it is declared.
    pub pos: Pos,
    /// Its variables: the parameters `0..params`, then quantified variables.
    pub vars: Vec<VarDecl>,
    /// Number of parameters.
    pub params: usize,
    /// The action symbol it implements.
    pub action: SymbolId,
    /// The arguments of the action literal (parameters or constants), in
    /// the action symbol's argument order.
    pub action_args: Vec<RTerm>,
    /// The precondition without the action literal.
    pub pre: Cond,
    /// The effect.
    pub eff: Eff,
}

/// A resolved derived predicate.
#[derive(Clone, Debug)]
pub struct DerivedDef {
    /// The predicate.
    pub symbol: SymbolId,
    /// Where it is defined.
    pub pos: Pos,
    /// Its variables: the head `0..arity`, then quantified variables.
    pub vars: Vec<VarDecl>,
    /// The body.
    pub body: Cond,
}

impl Cond {
    /// Every atom of the formula with its polarity: `false` if it is read
    /// under a negation or a universal quantifier (then a derived predicate
    /// it names must be computed first: stratified negation).
    pub fn atoms_with_polarity<'a>(&'a self, monotone: bool, out: &mut Vec<(&'a RAtom, bool)>) {
        match self {
            Cond::Atom(a) => out.push((a, monotone)),
            Cond::Eq(..) => {}
            Cond::Not(c) => c.atoms_with_polarity(false, out),
            Cond::And(cs) | Cond::Or(cs) => {
                for c in cs {
                    c.atoms_with_polarity(monotone, out);
                }
            }
            Cond::Exists(_, c) => c.atoms_with_polarity(monotone, out),
            Cond::Forall(_, c) => c.atoms_with_polarity(false, out),
        }
    }
}

impl RAtom {
    /// The atom with every term mapped by `f`.
    pub fn map_terms(&self, f: &impl Fn(RTerm) -> RTerm) -> RAtom {
        RAtom {
            symbol: self.symbol,
            args: self.args.iter().map(|&t| f(t)).collect(),
        }
    }
}

impl Cond {
    /// True (the empty conjunction).
    pub const TRUE: Cond = Cond::And(Vec::new());
    /// False (the empty disjunction).
    pub const FALSE: Cond = Cond::Or(Vec::new());

    /// The formula with every term mapped by `f`.
    pub fn map_terms(&self, f: &impl Fn(RTerm) -> RTerm) -> Cond {
        match self {
            Cond::Atom(a) => Cond::Atom(a.map_terms(f)),
            Cond::Eq(a, b) => Cond::Eq(f(*a), f(*b)),
            Cond::Not(x) => Cond::Not(Box::new(x.map_terms(f))),
            Cond::And(xs) => Cond::And(xs.iter().map(|x| x.map_terms(f)).collect()),
            Cond::Or(xs) => Cond::Or(xs.iter().map(|x| x.map_terms(f)).collect()),
            Cond::Exists(vs, x) => Cond::Exists(vs.clone(), Box::new(x.map_terms(f))),
            Cond::Forall(vs, x) => Cond::Forall(vs.clone(), Box::new(x.map_terms(f))),
        }
    }

    /// Add every variable the formula mentions (free or quantified) to `out`.
    pub fn collect_vars(&self, out: &mut std::collections::BTreeSet<u32>) {
        let mut note = |t: &RTerm| {
            if let RTerm::Var(v) = t {
                out.insert(*v);
            }
        };
        match self {
            Cond::Atom(a) => a.args.iter().for_each(note),
            Cond::Eq(a, b) => {
                note(a);
                note(b);
            }
            Cond::Not(x) | Cond::Exists(_, x) | Cond::Forall(_, x) => x.collect_vars(out),
            Cond::And(xs) | Cond::Or(xs) => xs.iter().for_each(|x| x.collect_vars(out)),
        }
    }

    /// Is this literally true (`(and)`) or false (`(or)`)?
    pub fn constant(&self) -> Option<bool> {
        match self {
            Cond::And(xs) if xs.is_empty() => Some(true),
            Cond::Or(xs) if xs.is_empty() => Some(false),
            _ => None,
        }
    }
}

impl Eff {
    /// The effect with every term mapped by `f`.
    pub fn map_terms(&self, f: &impl Fn(RTerm) -> RTerm) -> Eff {
        match self {
            Eff::Add(a) => Eff::Add(a.map_terms(f)),
            Eff::Del(a) => Eff::Del(a.map_terms(f)),
            Eff::And(es) => Eff::And(es.iter().map(|e| e.map_terms(f)).collect()),
            Eff::Prob(bs) => Eff::Prob(bs.iter().map(|(p, e)| (*p, e.map_terms(f))).collect()),
            Eff::When(c, e) => Eff::When(c.map_terms(f), Box::new(e.map_terms(f))),
            Eff::Forall(vs, e) => Eff::Forall(vs.clone(), Box::new(e.map_terms(f))),
        }
    }

    /// Add every variable the effect and its conditions mention to `out`.
    pub fn collect_vars(&self, out: &mut std::collections::BTreeSet<u32>) {
        match self {
            Eff::Add(a) | Eff::Del(a) => {
                for t in &a.args {
                    if let RTerm::Var(v) = t {
                        out.insert(*v);
                    }
                }
            }
            Eff::And(es) => es.iter().for_each(|x| x.collect_vars(out)),
            Eff::Prob(bs) => bs.iter().for_each(|(_, x)| x.collect_vars(out)),
            Eff::When(c, x) => {
                c.collect_vars(out);
                x.collect_vars(out);
            }
            Eff::Forall(_, x) => x.collect_vars(out),
        }
    }
}

impl Cond {
    /// Call `f` with every atom.
    pub fn for_each_atom(&self, f: &mut impl FnMut(&RAtom)) {
        match self {
            Cond::Atom(a) => f(a),
            Cond::Eq(a, b) => {
                // Constants compared by `=` need guards too.
                for t in [a, b] {
                    if let RTerm::Obj(_) = t {
                        f(&RAtom {
                            symbol: SymbolId(u32::MAX),
                            args: [*t].into_iter().collect(),
                        });
                    }
                }
            }
            Cond::Not(c) | Cond::Exists(_, c) | Cond::Forall(_, c) => c.for_each_atom(f),
            Cond::And(cs) | Cond::Or(cs) => cs.iter().for_each(|c| c.for_each_atom(f)),
        }
    }
}

impl Eff {
    /// Call `f` with every atom (of conditions and effects).
    pub fn for_each_atom(&self, f: &mut impl FnMut(&RAtom)) {
        match self {
            Eff::Add(a) | Eff::Del(a) => f(a),
            Eff::And(es) => es.iter().for_each(|e| e.for_each_atom(f)),
            Eff::Prob(bs) => bs.iter().for_each(|(_, e)| e.for_each_atom(f)),
            Eff::When(c, e) => {
                c.for_each_atom(f);
                e.for_each_atom(f);
            }
            Eff::Forall(_, e) => e.for_each_atom(f),
        }
    }
}
