//! Symbols, objects and the vocabulary that interns them.

use crate::ids::{ObjectId, SymbolId};
use crate::literal::{Atom, Literal};
use crate::value::Value;
use hashbrown::HashMap;
use thiserror::Error;

/// What a symbol is used for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SymbolKind {
    /// An action symbol.
    Action,
    /// Given by observation; the only kind that may appear in outcomes.
    Primitive,
    /// Computed from other symbols by its [`Definition`].
    Derived,
}

/// The values a symbol takes.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Range {
    /// A predicate: true or false.
    Binary,
    /// A function with values in a finite set of integers (libPRADA default `{0..5}`).
    IntegerSet(Vec<i64>),
    /// A function with integer values.
    Integers,
    /// A function with real values.
    Reals,
}

impl Range {
    /// Is this the binary (predicate) range?
    pub fn is_binary(&self) -> bool {
        matches!(self, Range::Binary)
    }
}

/// Quantification of the free variables of a libPRADA conjunction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Quantifier {
    /// `Ex` (default): the symbol holds if some assignment of the free variables
    /// satisfies the body.
    Exists,
    /// `All`: the symbol holds for pairwise distinct arguments if every
    /// assignment of the free variables satisfies the body.
    All,
}

/// How a derived symbol is computed. In every body, variables `0..arity` are
/// the symbol's own arguments and higher variables are free.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Definition {
    /// libPRADA `conjunction`: the body's conjunction with quantified free
    /// variables. For arity 2 in `Exists` mode, substitutions whose variables are
    /// not pairwise distinct are dropped (as libPRADA does).
    Conjunction {
        /// `Exists` or `All`.
        quantifier: Quantifier,
        /// The base literals.
        body: Vec<Literal>,
    },
    /// Datalog clauses `p(X,Y) :- body.` (union of the bodies, recursion allowed,
    /// negation stratified; existential free variables, no distinctness rule).
    Clauses(Vec<Vec<Literal>>),
    /// libPRADA `transclosure`: transitive closure of a binary base predicate.
    TransClosure {
        /// The base predicate (arity 2).
        base: SymbolId,
    },
    /// libPRADA `count`: the number of assignments of the free variables of
    /// `body` that make it hold, for every argument tuple.
    Count {
        /// The counted literal.
        body: Literal,
    },
    /// libPRADA `sum`: the sum of all defined values of a base function.
    Sum {
        /// The base function.
        base: SymbolId,
    },
    /// Average of all defined values of a base function.
    Avg {
        /// The base function.
        base: SymbolId,
    },
    /// Maximum of all defined values of a base function.
    Max {
        /// The base function.
        base: SymbolId,
    },
    /// libPRADA `function_difference`: `d(X) = f(second) − f(first)` for every
    /// substitution of the restriction literals.
    FunctionDifference {
        /// `f(X1)`.
        first: Atom,
        /// `f(X2)`.
        second: Atom,
        /// Restriction literals.
        restriction: Vec<Literal>,
    },
    /// libPRADA `function_reward`: `value` if the body holds, else 0.
    FunctionReward {
        /// The reward.
        value: Value,
        /// The condition.
        body: Vec<Literal>,
    },
    /// libPRADA `function_change`: how much a base function changed in the last
    /// transition (0 in a state without a predecessor).
    FunctionChange {
        /// The base function.
        base: SymbolId,
    },
}

impl Definition {
    /// The symbols the definition reads, with whether they are read under
    /// negation (which must be stratified).
    pub fn dependencies(&self) -> Vec<(SymbolId, bool)> {
        fn lits(out: &mut Vec<(SymbolId, bool)>, body: &[Literal]) {
            for l in body {
                if let Some(a) = l.atom() {
                    out.push((a.symbol, l.is_negated_pred()));
                }
            }
        }
        let mut out = Vec::new();
        match self {
            Definition::Conjunction { quantifier, body } => {
                lits(&mut out, body);
                if *quantifier == Quantifier::All {
                    // Universal quantification is negation in disguise.
                    for d in &mut out {
                        d.1 = true;
                    }
                }
            }
            Definition::Clauses(clauses) => {
                for c in clauses {
                    lits(&mut out, c);
                }
            }
            Definition::TransClosure { base }
            | Definition::Sum { base }
            | Definition::Avg { base }
            | Definition::Max { base }
            | Definition::FunctionChange { base } => out.push((*base, false)),
            Definition::Count { body } => {
                // A count is an aggregate: it needs its base complete.
                lits(&mut out, std::slice::from_ref(body));
                for d in &mut out {
                    d.1 = true;
                }
            }
            Definition::FunctionDifference {
                first,
                second,
                restriction,
            } => {
                out.push((first.symbol, true));
                out.push((second.symbol, true));
                lits(&mut out, restriction);
            }
            Definition::FunctionReward { body, .. } => {
                lits(&mut out, body);
                for d in &mut out {
                    d.1 = true;
                }
            }
        }
        out
    }

    /// The libPRADA keyword of this kind of definition.
    pub fn keyword(&self) -> &'static str {
        match self {
            Definition::Conjunction { .. } | Definition::Clauses(_) => "conjunction",
            Definition::TransClosure { .. } => "transclosure",
            Definition::Count { .. } => "count",
            Definition::Sum { .. } => "sum",
            Definition::Avg { .. } => "avg",
            Definition::Max { .. } => "max",
            Definition::FunctionDifference { .. } => "function_difference",
            Definition::FunctionReward { .. } => "function_reward",
            Definition::FunctionChange { .. } => "function_change",
        }
    }
}

/// A symbol of a vocabulary.
#[derive(Clone, Debug, PartialEq)]
pub struct Symbol {
    /// Its name (starts with a lower-case letter).
    pub name: String,
    /// Its number of arguments.
    pub arity: u32,
    /// Action, primitive or derived.
    pub kind: SymbolKind,
    /// Binary (predicate) or a function range.
    pub range: Range,
    /// How a derived symbol is computed (`None` for actions and primitives).
    pub definition: Option<Definition>,
}

impl Symbol {
    /// Is the symbol a function (non-binary range)?
    pub fn is_function(&self) -> bool {
        !self.range.is_binary()
    }
    /// Is the symbol a predicate (binary range, not an action)?
    pub fn is_predicate(&self) -> bool {
        self.range.is_binary() && self.kind != SymbolKind::Action
    }
}

/// Errors building a vocabulary.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum VocabError {
    /// The name is already declared.
    #[error("symbol `{0}` is declared twice")]
    Duplicate(String),
    /// The name is not a valid symbol name.
    #[error(
        "invalid symbol name `{0}`: a name is a lower-case letter, then letters, digits and `_`, with a single `-` only between them (no `--`, no final `-`)"
    )]
    BadName(String),
    /// The arity exceeds what the engine supports.
    #[error("symbol `{name}` has arity {arity}; at most {max} is supported")]
    ArityTooLarge {
        /// The symbol.
        name: String,
        /// Its arity.
        arity: u32,
        /// The limit.
        max: u32,
    },
    /// A definition is inconsistent.
    #[error("definition of `{name}`: {reason}")]
    BadDefinition {
        /// The symbol.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// Derived symbols depend on each other through negation or aggregation.
    #[error("derived symbols are not stratifiable: cycle through negation or aggregation via {0}")]
    NotStratifiable(String),
}

/// Largest supported arity of a symbol.
pub const MAX_ARITY: u32 = 8;

/// A symbol table plus an object interner. No global state: several
/// vocabularies can live in one process, and every function that needs one
/// takes it explicitly.
#[derive(Clone, Debug, Default)]
pub struct Vocabulary {
    symbols: Vec<Symbol>,
    by_name: HashMap<String, SymbolId>,
    objects: Vec<String>,
    object_by_name: HashMap<String, ObjectId>,
}

impl Vocabulary {
    /// An empty vocabulary.
    pub fn new() -> Vocabulary {
        Vocabulary::default()
    }

    /// Declare a symbol; returns its id. Its name must be a native
    /// identifier ([`is_identifier`](crate::io::lexer::is_identifier)), so
    /// that every symbol any reader accepts prints in the native syntax and
    /// reads back.
    pub fn add(&mut self, symbol: Symbol) -> Result<SymbolId, VocabError> {
        if !crate::io::lexer::is_identifier(&symbol.name) {
            return Err(VocabError::BadName(symbol.name));
        }
        if symbol.arity > MAX_ARITY {
            return Err(VocabError::ArityTooLarge {
                name: symbol.name,
                arity: symbol.arity,
                max: MAX_ARITY,
            });
        }
        if self.by_name.contains_key(&symbol.name) {
            return Err(VocabError::Duplicate(symbol.name));
        }
        let id = SymbolId::from(self.symbols.len());
        self.by_name.insert(symbol.name.clone(), id);
        self.symbols.push(symbol);
        Ok(id)
    }

    /// Declare a symbol without a definition.
    pub fn declare(
        &mut self,
        name: &str,
        arity: u32,
        kind: SymbolKind,
        range: Range,
    ) -> Result<SymbolId, VocabError> {
        self.add(Symbol {
            name: name.to_string(),
            arity,
            kind,
            range,
            definition: None,
        })
    }

    /// Replace the definition of a derived symbol (used by readers that declare
    /// symbols before parsing definitions that refer to later symbols).
    pub fn set_definition(&mut self, id: SymbolId, def: Definition) {
        let s = &mut self.symbols[id.index()];
        s.kind = SymbolKind::Derived;
        s.definition = Some(def);
    }

    /// The symbol with this id.
    #[inline]
    pub fn symbol(&self, id: SymbolId) -> &Symbol {
        &self.symbols[id.index()]
    }

    /// Look a symbol up by name.
    pub fn lookup(&self, name: &str) -> Option<SymbolId> {
        self.by_name.get(name).copied()
    }

    /// Number of symbols.
    pub fn num_symbols(&self) -> usize {
        self.symbols.len()
    }

    /// All symbols with their ids, in declaration order.
    pub fn symbols(&self) -> impl Iterator<Item = (SymbolId, &Symbol)> {
        self.symbols
            .iter()
            .enumerate()
            .map(|(i, s)| (SymbolId::from(i), s))
    }

    /// Intern an object name.
    pub fn intern_object(&mut self, name: &str) -> ObjectId {
        if let Some(&o) = self.object_by_name.get(name) {
            return o;
        }
        let id = ObjectId::from(self.objects.len());
        self.objects.push(name.to_string());
        self.object_by_name.insert(name.to_string(), id);
        id
    }

    /// Forget the objects interned after the first `n` (readers that try a
    /// fast path undo its interning before the checked parser re-reads a line).
    pub(crate) fn truncate_objects(&mut self, n: usize) {
        for name in self.objects.drain(n.min(self.objects.len())..) {
            self.object_by_name.remove(&name);
        }
    }

    /// Look an object up by name.
    pub fn lookup_object(&self, name: &str) -> Option<ObjectId> {
        self.object_by_name.get(name).copied()
    }

    /// The name of an object.
    pub fn object_name(&self, o: ObjectId) -> &str {
        &self.objects[o.index()]
    }

    /// Number of interned objects.
    pub fn num_objects(&self) -> usize {
        self.objects.len()
    }

    /// Ids of the action symbols.
    pub fn actions(&self) -> impl Iterator<Item = SymbolId> + '_ {
        self.symbols()
            .filter(|(_, s)| s.kind == SymbolKind::Action)
            .map(|(i, _)| i)
    }

    /// Is the symbol primitive (not action, not derived)?
    pub fn is_primitive(&self, id: SymbolId) -> bool {
        self.symbol(id).kind == SymbolKind::Primitive
    }

    /// The derived symbols in an order in which they can be computed: every
    /// symbol after all symbols it is defined from, and grouped into strata so
    /// that negation and aggregation only read lower strata. Recursion through
    /// positive literals (e.g. Datalog transitive closure) stays inside one
    /// stratum. Returns the strata; each is evaluated to a fixpoint.
    pub fn strata(&self) -> Result<Vec<Vec<SymbolId>>, VocabError> {
        let derived: Vec<SymbolId> = self
            .symbols()
            .filter(|(_, s)| s.kind == SymbolKind::Derived)
            .map(|(i, _)| i)
            .collect();
        let n = self.symbols.len();
        // stratum[s] for derived symbols, computed by relaxation (Bellman–Ford
        // style): stratum(p) >= stratum(q) for positive deps, > for negative.
        let mut stratum = vec![0usize; n];
        let bound = derived.len() + 1;
        loop {
            let mut changed = false;
            for &p in &derived {
                let def = self.symbol(p).definition.as_ref().ok_or_else(|| {
                    VocabError::BadDefinition {
                        name: self.symbol(p).name.clone(),
                        reason: "derived symbol without definition".into(),
                    }
                })?;
                for (q, negated) in def.dependencies() {
                    if q.index() >= n {
                        return Err(VocabError::BadDefinition {
                            name: self.symbol(p).name.clone(),
                            reason: format!("unknown symbol id {}", q.0),
                        });
                    }
                    if self.symbol(q).kind != SymbolKind::Derived {
                        continue;
                    }
                    let need = stratum[q.index()] + usize::from(negated);
                    if stratum[p.index()] < need {
                        stratum[p.index()] = need;
                        changed = true;
                        if need > bound {
                            return Err(VocabError::NotStratifiable(self.symbol(p).name.clone()));
                        }
                    }
                }
            }
            if !changed {
                break;
            }
        }
        let max = derived
            .iter()
            .map(|p| stratum[p.index()])
            .max()
            .unwrap_or(0);
        let mut out = vec![Vec::new(); if derived.is_empty() { 0 } else { max + 1 }];
        for &p in &derived {
            out[stratum[p.index()]].push(p);
        }
        out.retain(|s| !s.is_empty());
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ids::VarId;
    use crate::literal::Term;

    fn v(i: u32) -> Term {
        Term::var(VarId(i))
    }

    #[test]
    fn interning_is_stable_and_names_are_checked() {
        let mut voc = Vocabulary::new();
        let on = voc
            .declare("on", 2, SymbolKind::Primitive, Range::Binary)
            .unwrap();
        assert_eq!(voc.lookup("on"), Some(on));
        assert!(matches!(
            voc.declare("on", 2, SymbolKind::Primitive, Range::Binary),
            Err(VocabError::Duplicate(_))
        ));
        for bad in ["On", "g--rab", "grab-", "-grab", "1x", "a.b", ""] {
            assert!(
                matches!(
                    voc.declare(bad, 2, SymbolKind::Primitive, Range::Binary),
                    Err(VocabError::BadName(_))
                ),
                "{bad}"
            );
        }
        for good in ["no-change", "a-b-c", "x_1", "aboveNotable"] {
            voc.declare(good, 1, SymbolKind::Primitive, Range::Binary)
                .unwrap();
        }
        let a = voc.intern_object("a");
        assert_eq!(voc.intern_object("a"), a);
        assert_eq!(voc.object_name(a), "a");
    }

    #[test]
    fn negation_cycles_are_rejected_and_positive_recursion_is_one_stratum() {
        let mut voc = Vocabulary::new();
        let on = voc
            .declare("on", 2, SymbolKind::Primitive, Range::Binary)
            .unwrap();
        let above = voc
            .declare("above", 2, SymbolKind::Derived, Range::Binary)
            .unwrap();
        voc.set_definition(
            above,
            Definition::Clauses(vec![
                vec![Literal::pos(Atom::new(on, [v(0), v(1)]))],
                vec![
                    Literal::pos(Atom::new(on, [v(0), v(2)])),
                    Literal::pos(Atom::new(above, [v(2), v(1)])),
                ],
            ]),
        );
        let clear = voc
            .declare("clear", 1, SymbolKind::Derived, Range::Binary)
            .unwrap();
        voc.set_definition(
            clear,
            Definition::Clauses(vec![vec![Literal::neg(Atom::new(above, [v(1), v(0)]))]]),
        );
        assert_eq!(voc.strata().unwrap(), vec![vec![above], vec![clear]]);

        let p = voc
            .declare("p", 1, SymbolKind::Derived, Range::Binary)
            .unwrap();
        voc.set_definition(
            p,
            Definition::Clauses(vec![vec![Literal::neg(Atom::new(p, [v(0)]))]]),
        );
        assert!(matches!(voc.strata(), Err(VocabError::NotStratifiable(_))));
    }
}
