//! # relkin-engine
//!
//! The relational core of relkin: interned symbols and objects
//! ([`Vocabulary`]), literals ([`Literal`]), closed-world states stored in an
//! indexed arena ([`StatePool`], [`StateView`]), derived predicates evaluated
//! Datalog-style ([`mod@derive`]), experiences with their change sets
//! ([`ExperienceSet`]), and the θ-subsumption matcher ([`Query`]) that
//! everything above it runs on.
#![warn(missing_docs)]

pub mod derive;
pub mod experience;
pub mod ids;
pub mod io;
pub mod literal;
pub mod matcher;
pub mod state;
pub mod value;
pub mod vocab;

pub use derive::Deriver;
pub use experience::{Change, Experience, ExperienceError, ExperienceSet};
pub use ids::{ObjectId, StateId, SymbolId, VarId};
pub use literal::{Args, Atom, Fact, GroundAtom, Literal, Term};
pub use matcher::{NegationMode, Query, QueryError, SymbolStats, Unique};
pub use state::{State, StateError, StatePool, StateView, Tuples};
pub use value::{Cmp, Value};
pub use vocab::{
    Definition, MAX_ARITY, Quantifier, Range, Symbol, SymbolKind, VocabError, Vocabulary,
};
