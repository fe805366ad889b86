//! # relkin-engine
//!
//! The relational core of relkin: interned symbols and objects
//! ([`Vocabulary`]), literals ([`Literal`]), closed-world states stored in an
//! indexed arena ([`StatePool`], [`StateView`]), derived predicates evaluated
//! Datalog-style ([`mod@derive`]), experiences with their change sets
//! ([`ExperienceSet`]), and the θ-subsumption matcher ([`Query`]) that
//! everything above it runs on.
//!
//! # Example
//!
//! A vocabulary with one primitive predicate `on/2`, its transitive closure
//! `above/2` and a count `height/1`; one state of three stacked blocks; its
//! derivation; and a query for the pairs `above(X, Y)` where `X` is not
//! directly on `Y`:
//!
//! ```
//! use relkin_engine::{
//!     Atom, Definition, Deriver, Fact, Literal, NegationMode, Query, Range, State,
//!     SymbolKind, Term, Value, VarId, Vocabulary,
//! };
//!
//! let mut vocab = Vocabulary::new();
//! let on = vocab.declare("on", 2, SymbolKind::Primitive, Range::Binary)?;
//! let above = vocab.declare("above", 2, SymbolKind::Derived, Range::Binary)?;
//! vocab.set_definition(above, Definition::TransClosure { base: on });
//! // height(X) = the number of Y with above(Y, X).
//! let height = vocab.declare("height", 1, SymbolKind::Derived, Range::Integers)?;
//! let (x, y) = (Term::var(VarId(0)), Term::var(VarId(1)));
//! vocab.set_definition(height, Definition::Count { body: Literal::pos(Atom::new(above, [y, x])) });
//!
//! // a on b on c.
//! let [a, b, c] = ["a", "b", "c"].map(|n| vocab.intern_object(n));
//! let primitives = vec![Fact::pred(on, [a, b]), Fact::pred(on, [b, c])];
//! let deriver = Deriver::new(&vocab)?;
//! let state = State::new(deriver.derive(&vocab, primitives)?)?;
//! let view = state.view();
//! assert!(view.contains(above, &[a, c]));
//! assert_eq!(view.value(height, &[c]), Some(Value(2.0)));
//!
//! // above(X, Y), -on(X, Y): only X = a, Y = c.
//! let query = Query::new(
//!     &[Literal::pos(Atom::new(above, [x, y])), Literal::neg(Atom::new(on, [x, y]))],
//!     2,
//!     &[],
//!     NegationMode::Existential,
//! )?;
//! let mut binding = query.new_binding();
//! assert_eq!(query.solutions(view, &mut binding), vec![vec![a, c]]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

pub mod derive;
pub mod experience;
pub mod ids;
pub mod io;
pub mod literal;
pub mod matcher;
pub mod state;
pub mod translate;
pub mod tuples;
pub mod value;
pub mod vocab;

pub use derive::Deriver;
pub use experience::{Change, Experience, ExperienceError, ExperienceSet};
pub use ids::{ObjectId, StateId, SymbolId, VarId};
pub use literal::{Args, Atom, Fact, GroundAtom, Literal, Term};
pub use matcher::{NegationMode, Query, QueryError, SymbolStats, Unique};
pub use state::{State, StateError, StatePool, StateView, Tuples};
pub use translate::{TranslateError, Translation};
pub use value::{Cmp, Value};
pub use vocab::{
    Definition, MAX_ARITY, Quantifier, Range, Symbol, SymbolKind, VocabError, Vocabulary,
};
