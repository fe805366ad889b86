//! The compiled form of a vocabulary's definitions: levels of units, each a
//! non-recursive symbol or a recursive component, with their matcher queries.

use crate::ids::SymbolId;
use crate::literal::Atom;
use crate::matcher::Query;
use crate::value::Value;
use smallvec::SmallVec;

/// Units that only read symbols of lower levels, evaluated against one state.
#[derive(Clone, Debug, Default)]
pub(super) struct Level {
    pub(super) units: Vec<Unit>,
    /// The symbols the units read, ascending: the level's state holds only
    /// their facts (plus one carrier fact per object of C).
    pub(super) reads: Vec<SymbolId>,
}

#[derive(Clone, Debug)]
pub(super) enum Unit {
    /// A non-recursive symbol, evaluated once.
    Once(Eval),
    /// A recursive component, evaluated semi-naively.
    Fixpoint(Vec<Rule>),
}

#[derive(Clone, Debug)]
pub(super) struct Eval {
    pub(super) head: SymbolId,
    pub(super) arity: usize,
    pub(super) kind: Kind,
}

#[derive(Clone, Debug)]
pub(super) enum Kind {
    /// Existential conjunctions and Datalog clauses.
    Rules(Vec<Rule>),
    /// Universal conjunction: one check per body literal (`∀ free: L1 ∧ … ∧ Lk`
    /// is `(∀ free: L1) ∧ … ∧ (∀ free: Lk)` over a non-empty domain), and
    /// whether the body has free variables at all (over an empty domain the
    /// body then holds vacuously).
    Universal {
        checks: Vec<(Query, Check)>,
        has_free: bool,
    },
    /// Transitive closure by breadth-first search.
    Closure { base: SymbolId },
    /// Count of the solutions per own-variable tuple.
    Count(Projected),
    /// `value` where the body holds, 0 elsewhere.
    Reward { value: Value, body: Projected },
    /// Sum, average or maximum over the listed facts of `base`.
    Aggregate {
        base: SymbolId,
        base_arity: usize,
        op: AggOp,
    },
    /// Function difference.
    Difference {
        query: Query,
        first: Atom,
        second: Atom,
    },
    /// Function change.
    Change { base: SymbolId },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum AggOp {
    Sum,
    Avg,
    Max,
}

/// How one literal of a universal conjunction is checked once the own
/// variables are bound.
#[derive(Clone, Copy, Debug)]
pub(super) enum Check {
    /// The query is the positive atom of a negated literal: it must have no
    /// solution.
    NoneHolds,
    /// The literal must hold for all `|C|^free` assignments of its `free`
    /// free variables: the query must have exactly that many solutions.
    AllHold { free: u32 },
}

/// A body query whose solutions are grouped by the own variables it binds.
#[derive(Clone, Debug)]
pub(super) struct Projected {
    pub(super) query: Query,
    /// The own variables the body mentions, ascending.
    pub(super) own: SmallVec<[usize; 4]>,
}

/// One rule `head(0..arity) :- body`.
#[derive(Clone, Debug)]
pub(super) struct Rule {
    pub(super) head: SymbolId,
    pub(super) arity: usize,
    /// The full body.
    pub(super) query: Query,
    /// Own variables the body does not bind: they range over C.
    pub(super) unbound_own: SmallVec<[usize; 2]>,
    /// In a recursive component: one query per body literal on a symbol of
    /// the component, reading that literal from the shadow (delta) symbol.
    pub(super) deltas: Vec<Query>,
}
