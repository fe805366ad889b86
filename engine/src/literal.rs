//! Terms, atoms and literals.

use crate::ids::{ObjectId, SymbolId, VarId};
use crate::value::{Cmp, Value};
use smallvec::SmallVec;
use std::fmt;

/// An argument of an atom: an object (constant) or a variable, packed in a
/// `u32` (the high bit marks variables).
#[derive(Copy, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Term(u32);

const VAR_BIT: u32 = 1 << 31;

impl Term {
    /// The term for an object.
    #[inline]
    pub fn obj(o: ObjectId) -> Term {
        debug_assert!(o.0 & VAR_BIT == 0, "object id too large");
        Term(o.0)
    }
    /// The term for a variable.
    #[inline]
    pub fn var(v: VarId) -> Term {
        debug_assert!(v.0 & VAR_BIT == 0, "variable id too large");
        Term(v.0 | VAR_BIT)
    }
    /// The variable, if this is one.
    #[inline]
    pub fn as_var(self) -> Option<VarId> {
        (self.0 & VAR_BIT != 0).then_some(VarId(self.0 & !VAR_BIT))
    }
    /// The object, if this is one.
    #[inline]
    pub fn as_obj(self) -> Option<ObjectId> {
        (self.0 & VAR_BIT == 0).then_some(ObjectId(self.0))
    }
    /// Is this a variable?
    #[inline]
    pub fn is_var(self) -> bool {
        self.0 & VAR_BIT != 0
    }
}

impl fmt::Debug for Term {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.as_var(), self.as_obj()) {
            (Some(v), _) => write!(f, "?{}", v.0),
            (_, Some(o)) => write!(f, "#{}", o.0),
            _ => unreachable!(),
        }
    }
}

/// Argument lists: up to three arguments stay inline.
pub type Args = SmallVec<[Term; 3]>;

/// A symbol applied to terms: `on(X, o3)`.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct Atom {
    /// The predicate, function or action symbol.
    pub symbol: SymbolId,
    /// Its arguments.
    pub args: Args,
}

impl Atom {
    /// A new atom.
    pub fn new(symbol: SymbolId, args: impl IntoIterator<Item = Term>) -> Atom {
        Atom {
            symbol,
            args: args.into_iter().collect(),
        }
    }
    /// The variables of the atom, in argument order (with repetitions).
    pub fn vars(&self) -> impl Iterator<Item = VarId> + '_ {
        self.args.iter().filter_map(|t| t.as_var())
    }
    /// Is every argument an object?
    pub fn is_ground(&self) -> bool {
        self.args.iter().all(|t| !t.is_var())
    }
    /// Apply `f` to every argument.
    pub fn map_terms(&self, mut f: impl FnMut(Term) -> Term) -> Atom {
        Atom {
            symbol: self.symbol,
            args: self.args.iter().map(|&t| f(t)).collect(),
        }
    }
}

/// A literal of a context, an outcome, a query or a derived-predicate body.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub enum Literal {
    /// A binary (true/false) atom, positive or negated (closed world).
    Pred {
        /// The atom.
        atom: Atom,
        /// `false` for a negated literal `-p(..)`.
        positive: bool,
    },
    /// A comparison on a function value: `f(args) ⊙ value`.
    Cmp {
        /// The function atom.
        atom: Atom,
        /// The comparison.
        cmp: Cmp,
        /// The reference value.
        value: Value,
    },
    /// `f(args) =?`: the function has some value (contexts only).
    AnyValue {
        /// The function atom.
        atom: Atom,
    },
    /// `f(args) += delta`: a change of a function value (outcomes only).
    Offset {
        /// The function atom.
        atom: Atom,
        /// The change (negative for `-=`).
        delta: Value,
    },
    /// `X != Y`: the two terms denote different objects.
    Distinct(Term, Term),
}

impl Literal {
    /// A positive predicate literal.
    pub fn pos(atom: Atom) -> Literal {
        Literal::Pred {
            atom,
            positive: true,
        }
    }
    /// A negated predicate literal.
    pub fn neg(atom: Atom) -> Literal {
        Literal::Pred {
            atom,
            positive: false,
        }
    }
    /// The atom of the literal (`None` for [`Literal::Distinct`]).
    pub fn atom(&self) -> Option<&Atom> {
        match self {
            Literal::Pred { atom, .. }
            | Literal::Cmp { atom, .. }
            | Literal::AnyValue { atom }
            | Literal::Offset { atom, .. } => Some(atom),
            Literal::Distinct(..) => None,
        }
    }
    /// The terms the literal mentions.
    pub fn terms(&self) -> SmallVec<[Term; 3]> {
        self.term_iter().collect()
    }
    /// The terms the literal mentions, in order, without copying them out.
    #[inline]
    pub fn term_iter(&self) -> impl Iterator<Item = Term> + Clone + '_ {
        let (args, pair): (&[Term], Option<[Term; 2]>) = match self {
            Literal::Distinct(a, b) => (&[], Some([*a, *b])),
            Literal::Pred { atom, .. }
            | Literal::Cmp { atom, .. }
            | Literal::AnyValue { atom }
            | Literal::Offset { atom, .. } => (&atom.args, None),
        };
        args.iter().copied().chain(pair.into_iter().flatten())
    }
    /// The variables the literal mentions (with repetitions).
    pub fn vars(&self) -> SmallVec<[VarId; 3]> {
        self.var_iter().collect()
    }
    /// The variables the literal mentions (with repetitions), without
    /// collecting them.
    #[inline]
    pub fn var_iter(&self) -> impl Iterator<Item = VarId> + Clone + '_ {
        self.term_iter().filter_map(|t| t.as_var())
    }
    /// Is this a positive predicate literal?
    pub fn is_positive_pred(&self) -> bool {
        matches!(self, Literal::Pred { positive: true, .. })
    }
    /// Is this a negated predicate literal?
    pub fn is_negated_pred(&self) -> bool {
        matches!(
            self,
            Literal::Pred {
                positive: false,
                ..
            }
        )
    }
    /// Is this a literal on a function value (comparison, `=?` or offset)?
    pub fn is_function(&self) -> bool {
        matches!(
            self,
            Literal::Cmp { .. } | Literal::AnyValue { .. } | Literal::Offset { .. }
        )
    }
    /// Apply `f` to every term.
    pub fn map_terms(&self, mut f: impl FnMut(Term) -> Term) -> Literal {
        match self {
            Literal::Pred { atom, positive } => Literal::Pred {
                atom: atom.map_terms(f),
                positive: *positive,
            },
            Literal::Cmp { atom, cmp, value } => Literal::Cmp {
                atom: atom.map_terms(f),
                cmp: *cmp,
                value: *value,
            },
            Literal::AnyValue { atom } => Literal::AnyValue {
                atom: atom.map_terms(f),
            },
            Literal::Offset { atom, delta } => Literal::Offset {
                atom: atom.map_terms(f),
                delta: *delta,
            },
            Literal::Distinct(a, b) => Literal::Distinct(f(*a), f(*b)),
        }
    }
    /// The same literal with the opposite truth value, where that is a literal
    /// (predicates, and comparisons `=`/`!=`, `<`/`>=`, `<=`/`>`).
    pub fn negation(&self) -> Option<Literal> {
        Some(match self {
            Literal::Pred { atom, positive } => Literal::Pred {
                atom: atom.clone(),
                positive: !positive,
            },
            Literal::Cmp { atom, cmp, value } => Literal::Cmp {
                atom: atom.clone(),
                cmp: match cmp {
                    Cmp::Eq => Cmp::Ne,
                    Cmp::Ne => Cmp::Eq,
                    Cmp::Lt => Cmp::Ge,
                    Cmp::Ge => Cmp::Lt,
                    Cmp::Le => Cmp::Gt,
                    Cmp::Gt => Cmp::Le,
                },
                value: *value,
            },
            _ => return None,
        })
    }
}

/// A ground atom over objects: a fact of a state, or a ground action.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct GroundAtom {
    /// The symbol.
    pub symbol: SymbolId,
    /// The objects.
    pub args: SmallVec<[ObjectId; 3]>,
}

impl GroundAtom {
    /// A new ground atom.
    pub fn new(symbol: SymbolId, args: impl IntoIterator<Item = ObjectId>) -> GroundAtom {
        GroundAtom {
            symbol,
            args: args.into_iter().collect(),
        }
    }
    /// As an [`Atom`] over object terms.
    pub fn to_atom(&self) -> Atom {
        Atom::new(self.symbol, self.args.iter().map(|&o| Term::obj(o)))
    }
}

/// A fact of a state: a ground atom and its value (1 for true predicates).
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct Fact {
    /// The ground atom.
    pub atom: GroundAtom,
    /// Its value: `1` for a true binary atom, the function value otherwise.
    pub value: Value,
}

impl Fact {
    /// A true binary fact.
    pub fn pred(symbol: SymbolId, args: impl IntoIterator<Item = ObjectId>) -> Fact {
        Fact {
            atom: GroundAtom::new(symbol, args),
            value: Value(1.0),
        }
    }
    /// A function fact `f(args) = value`.
    pub fn func(
        symbol: SymbolId,
        args: impl IntoIterator<Item = ObjectId>,
        value: impl Into<Value>,
    ) -> Fact {
        Fact {
            atom: GroundAtom::new(symbol, args),
            value: value.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terms_pack_objects_and_variables_apart() {
        let o = Term::obj(ObjectId(7));
        let v = Term::var(VarId(7));
        assert_ne!(o, v);
        assert_eq!(o.as_obj(), Some(ObjectId(7)));
        assert_eq!(o.as_var(), None);
        assert_eq!(v.as_var(), Some(VarId(7)));
        assert_eq!(v.as_obj(), None);
    }

    #[test]
    fn negation_flips_comparisons() {
        let a = Atom::new(SymbolId(0), [Term::var(VarId(0))]);
        let l = Literal::Cmp {
            atom: a.clone(),
            cmp: Cmp::Le,
            value: Value(2.0),
        };
        assert_eq!(
            l.negation(),
            Some(Literal::Cmp {
                atom: a,
                cmp: Cmp::Gt,
                value: Value(2.0)
            })
        );
    }
}
