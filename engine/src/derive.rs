//! Derived predicates, evaluated Datalog-style in dependency order.
//!
//! (In progress: this placeholder only passes primitive facts through.)

use crate::literal::Fact;
use crate::state::{StateError, normalize_facts};
use crate::vocab::{VocabError, Vocabulary};

/// Computes the derived facts of a state from its primitive facts.
#[derive(Clone, Debug, Default)]
pub struct Deriver {}

impl Deriver {
    /// Prepare the derivation of every derived symbol of `vocab`.
    pub fn new(vocab: &Vocabulary) -> Result<Deriver, VocabError> {
        vocab.strata()?;
        Ok(Deriver {})
    }

    /// All facts (primitive and derived) of the state with these primitive
    /// facts, sorted and deduplicated.
    pub fn derive(&self, _vocab: &Vocabulary, mut primitives: Vec<Fact>) -> Result<Vec<Fact>, StateError> {
        normalize_facts(&mut primitives)?;
        Ok(primitives)
    }
}
