//! The ground atoms of a grounding and the formulas that compute derived
//! atoms from them (`docs/planning.md`, "Grounding").
//!
//! A derived predicate atom is compiled to a two-level formula over other
//! atoms: a conjunction of *terms* (`All`) or a disjunction of them
//! (`Exists`), each term a conjunction of literals. That is exact for
//! libPRADA conjunctions and non-recursive Datalog clauses over a fixed set
//! of objects. Atoms whose symbol never changes are evaluated once on the
//! start state and folded into constants.

use hashbrown::HashMap;
use relkin_engine::{
    Atom, Definition, GroundAtom, Literal, ObjectId, Quantifier, StateView, SymbolId, SymbolKind,
    Term, Vocabulary,
};

/// An atom of a [`crate::ground::Grounding`] (an index into its atoms).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct AtomId(pub u32);

impl AtomId {
    /// The id as an index.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A literal over an atom: `(atom, positive)`.
pub type Lit = (AtomId, bool);

/// How a derived atom combines its terms.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Combine {
    /// Every term holds.
    All,
    /// Some term holds.
    Any,
}

/// A derived atom as a formula over other atoms.
#[derive(Clone, Debug, PartialEq)]
pub struct Formula {
    /// The atom it defines.
    pub atom: AtomId,
    /// Conjunction or disjunction of the terms.
    pub combine: Combine,
    /// The terms: conjunctions of literals.
    pub terms: Vec<Vec<Lit>>,
}

/// What an atom is.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum AtomKind {
    /// A primitive predicate that some rule outcome changes.
    Predicate,
    /// A primitive function that some rule outcome changes.
    Function,
    /// A derived predicate computed by a [`Formula`].
    Derived,
}

/// The value of a ground literal known without tracking it: over a symbol
/// that never changes, evaluated on the start state.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Ground {
    /// Always true.
    True,
    /// Always false.
    False,
    /// Tracked: this literal.
    Lit(Lit),
    /// Changes in a way the grounding cannot express (a comparison on a
    /// changing function, a derived symbol of another kind).
    Unsupported,
}

/// Interned atoms and the formulas of the derived ones.
#[derive(Clone, Debug, Default)]
pub struct Atoms {
    list: Vec<GroundAtom>,
    kinds: Vec<AtomKind>,
    index: HashMap<GroundAtom, AtomId>,
    /// Formulas in dependency order (a formula reads only atoms of earlier
    /// formulas and primitives).
    pub formulas: Vec<Formula>,
    /// Why some literal could not be tracked (first reason), if any.
    pub unsupported: Option<String>,
}

/// What the grounding needs to know about symbols and the start state.
pub struct Context<'v, 's> {
    /// The vocabulary.
    pub vocab: &'v Vocabulary,
    /// The start state (with derived facts).
    pub start: StateView<'s>,
    /// Per symbol: does some rule outcome change it (or, for derived
    /// symbols, something it depends on)?
    pub changes: Vec<bool>,
}

impl Context<'_, '_> {
    /// Which symbols can change: primitives in some outcome, derived symbols
    /// reading a changing symbol.
    pub fn changing_symbols(vocab: &Vocabulary, outcome_symbols: &[SymbolId]) -> Vec<bool> {
        let n = vocab.num_symbols();
        let mut ch = vec![false; n];
        for s in outcome_symbols {
            ch[s.index()] = true;
        }
        loop {
            let mut more = false;
            for (id, s) in vocab.symbols() {
                if ch[id.index()] || s.kind != SymbolKind::Derived {
                    continue;
                }
                if let Some(d) = &s.definition
                    && d.dependencies()
                        .iter()
                        .any(|(q, _)| ch.get(q.index()) == Some(&true))
                {
                    ch[id.index()] = true;
                    more = true;
                }
            }
            if !more {
                return ch;
            }
        }
    }
}

impl Atoms {
    /// Number of atoms.
    pub fn len(&self) -> usize {
        self.list.len()
    }

    /// Are there none?
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// The ground atom of an id.
    pub fn atom(&self, id: AtomId) -> &GroundAtom {
        &self.list[id.index()]
    }

    /// Its kind.
    pub fn kind(&self, id: AtomId) -> AtomKind {
        self.kinds[id.index()]
    }

    /// The id of an atom, if interned.
    pub fn get(&self, a: &GroundAtom) -> Option<AtomId> {
        self.index.get(a).copied()
    }

    /// All ids.
    pub fn ids(&self) -> impl Iterator<Item = AtomId> + use<> {
        (0..self.list.len() as u32).map(AtomId)
    }

    fn push(&mut self, a: GroundAtom, kind: AtomKind) -> AtomId {
        let id = AtomId(self.list.len() as u32);
        self.index.insert(a.clone(), id);
        self.list.push(a);
        self.kinds.push(kind);
        id
    }

    fn note(&mut self, why: String) {
        if self.unsupported.is_none() {
            self.unsupported = Some(why);
        }
    }

    /// Intern a changing primitive atom.
    pub fn primitive(&mut self, cx: &Context<'_, '_>, a: GroundAtom) -> AtomId {
        if let Some(id) = self.get(&a) {
            return id;
        }
        let kind = if cx.vocab.symbol(a.symbol).is_function() {
            AtomKind::Function
        } else {
            AtomKind::Predicate
        };
        self.push(a, kind)
    }

    /// Ground `lit` under `binding` (variable `v` ↦ `binding[v]`).
    pub fn literal(&mut self, cx: &Context<'_, '_>, lit: &Literal, binding: &[ObjectId]) -> Ground {
        let sub = |t: Term| -> Option<ObjectId> {
            match (t.as_var(), t.as_obj()) {
                (Some(v), _) => binding
                    .get(v.index())
                    .copied()
                    .filter(|&o| o != ObjectId::NONE),
                (_, o) => o,
            }
        };
        let ground_atom = |a: &Atom| -> Option<GroundAtom> {
            let args: Option<Vec<ObjectId>> = a.args.iter().map(|&t| sub(t)).collect();
            Some(GroundAtom::new(a.symbol, args?))
        };
        let of = |b: bool| if b { Ground::True } else { Ground::False };
        match lit {
            Literal::Distinct(a, b) => match (sub(*a), sub(*b)) {
                (Some(x), Some(y)) => of(x != y),
                _ => Ground::Unsupported,
            },
            Literal::Offset { .. } => Ground::Unsupported,
            Literal::Pred { atom, positive } => {
                let Some(g) = ground_atom(atom) else {
                    return Ground::Unsupported;
                };
                if !cx.changes[g.symbol.index()] {
                    return of(cx.start.contains(g.symbol, &g.args) == *positive);
                }
                match self.predicate(cx, g) {
                    Some(id) => Ground::Lit((id, *positive)),
                    None => Ground::Unsupported,
                }
            }
            Literal::Cmp { atom, .. } | Literal::AnyValue { atom } => {
                let Some(g) = ground_atom(atom) else {
                    return Ground::Unsupported;
                };
                if cx.changes[g.symbol.index()] {
                    let name = &cx.vocab.symbol(g.symbol).name;
                    self.note(format!(
                        "a comparison on `{name}`, a function that the rules change"
                    ));
                    return Ground::Unsupported;
                }
                let gl = lit.map_terms(|t| sub(t).map_or(t, Term::obj));
                of(crate::reward::holds(cx.start, &gl))
            }
        }
    }

    /// Intern a changing predicate atom (compiling the formula of a derived
    /// one); `None` if its definition cannot be compiled.
    fn predicate(&mut self, cx: &Context<'_, '_>, g: GroundAtom) -> Option<AtomId> {
        if let Some(id) = self.get(&g) {
            return Some(id);
        }
        let sym = cx.vocab.symbol(g.symbol);
        if sym.kind != SymbolKind::Derived {
            return Some(self.primitive(cx, g));
        }
        let (combine, bodies, distinct_all) = match sym.definition.as_ref() {
            Some(Definition::Conjunction { quantifier, body }) => {
                let c = match quantifier {
                    Quantifier::All => Combine::All,
                    Quantifier::Exists => Combine::Any,
                };
                (c, vec![body.clone()], sym.arity == 2 && c == Combine::Any)
            }
            Some(Definition::Clauses(cs))
                if !cs
                    .iter()
                    .flatten()
                    .any(|l| l.atom().is_some_and(|a| a.symbol == g.symbol)) =>
            {
                (Combine::Any, cs.clone(), false)
            }
            other => {
                let kind = other.map_or("undefined", |d| d.keyword());
                self.note(format!(
                    "derived symbol `{}` ({kind}) changes and cannot be tracked",
                    sym.name
                ));
                return None;
            }
        };
        let arity = g.args.len();
        // The libPRADA `All` reading: the symbol holds only for pairwise
        // distinct arguments.
        let distinct_args = (0..arity).all(|i| (0..i).all(|j| g.args[i] != g.args[j]));
        let id = self.push(g.clone(), AtomKind::Derived);
        let mut terms: Vec<Vec<Lit>> = Vec::new();
        let mut constant: Option<bool> = None;
        if combine == Combine::All && !distinct_args {
            constant = Some(false);
        }
        let objects: Vec<ObjectId> = cx.start.objects().to_vec();
        'bodies: for body in &bodies {
            if constant.is_some() {
                break;
            }
            let nv = body
                .iter()
                .flat_map(|l| l.vars())
                .map(|v| v.index() + 1)
                .max()
                .unwrap_or(0)
                .max(arity);
            let mut b = vec![ObjectId::NONE; nv];
            b[..arity].copy_from_slice(&g.args);
            let free: Vec<usize> = (arity..nv).collect();
            let mut assignments: Vec<Vec<ObjectId>> = Vec::new();
            crate::ground::product(&objects, &free, &mut b, &mut |a| {
                assignments.push(a.to_vec())
            });
            for a in assignments {
                if distinct_all && (0..nv).any(|i| (0..i).any(|j| a[i] == a[j])) {
                    continue;
                }
                let mut term = Vec::new();
                let mut holds = true;
                for l in body {
                    match self.literal(cx, l, &a) {
                        Ground::True => {}
                        Ground::False => {
                            holds = false;
                            break;
                        }
                        Ground::Lit(x) => term.push(x),
                        Ground::Unsupported => {
                            self.note(format!("the definition of `{}`", sym.name));
                            return None;
                        }
                    }
                }
                match (combine, holds, term.is_empty()) {
                    (Combine::All, false, _) => {
                        constant = Some(false);
                        break 'bodies;
                    }
                    (Combine::Any, true, true) => {
                        constant = Some(true);
                        break 'bodies;
                    }
                    (_, true, false) => terms.push(term),
                    _ => {}
                }
            }
        }
        // Constants: `All` over no terms is true, `Any` over none false.
        let (combine, terms) = match constant {
            Some(true) => (Combine::All, Vec::new()),
            Some(false) => (Combine::Any, Vec::new()),
            None => (combine, terms),
        };
        self.formulas.push(Formula {
            atom: id,
            combine,
            terms,
        });
        Some(id)
    }
}

impl Formula {
    /// The belief that the atom holds, with literal beliefs from `b` (atoms
    /// as independent).
    pub fn belief(&self, b: &[f64]) -> f64 {
        let lit = |&(a, pos): &Lit| {
            let p = b[a.index()];
            if pos { p } else { 1.0 - p }
        };
        match self.combine {
            Combine::All => self.terms.iter().flatten().map(lit).product(),
            Combine::Any => {
                1.0 - self
                    .terms
                    .iter()
                    .map(|t| 1.0 - t.iter().map(lit).product::<f64>())
                    .product::<f64>()
            }
        }
    }
}
