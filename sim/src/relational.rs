//! The worlds' relational states in the engine's terms: the vocabulary of a
//! world (parsed from its libPRADA symbols file, objects pre-interned), and
//! conversion of the simulators' string literals into indexed states with
//! their derived facts, and of actions into ground atoms.

use crate::error::SimError;
use crate::world::{Action, World, WorldKind, vocab};
use relkin_engine::io::libprada;
use relkin_engine::{Deriver, Fact, GroundAtom, ObjectId, State, SymbolId, Vocabulary};
use thiserror::Error;

/// Largest number of parts of any object (a 4-element cupboard with keys has
/// 1 + 4·3 = 13; chains go up to 20 here): object names "10", "11", … up to
/// this many are interned when the vocabulary is built, so that it never
/// changes afterwards and can be shared between threads.
pub const MAX_OBJECTS: usize = 64;

/// Errors of the relational layer.
#[derive(Debug, Error)]
pub enum RelationalError {
    /// The world's symbols file does not parse or derive (a bug).
    #[error("world vocabulary: {0}")]
    Vocabulary(String),
    /// A literal names a symbol or object the vocabulary lacks.
    #[error("{0}")]
    Unknown(String),
    /// A state could not be built.
    #[error("state: {0}")]
    State(String),
    /// A simulator error.
    #[error(transparent)]
    Sim(#[from] SimError),
}

/// A world's vocabulary and derivation, shared by every episode.
#[derive(Clone, Debug)]
pub struct Relational {
    kind: WorldKind,
    vocab: Vocabulary,
    deriver: Deriver,
}

impl Relational {
    /// The relational layer of a world.
    pub fn new(kind: WorldKind) -> Result<Relational, RelationalError> {
        let text = vocab::vocabulary(kind);
        let mut vocab = libprada::read_symbols(&text)
            .map_err(|e| RelationalError::Vocabulary(e.to_string()))?;
        for i in 0..MAX_OBJECTS {
            vocab.intern_object(&(10 + i).to_string());
        }
        let deriver =
            Deriver::new(&vocab).map_err(|e| RelationalError::Vocabulary(e.to_string()))?;
        Ok(Relational {
            kind,
            vocab,
            deriver,
        })
    }

    /// The world kind.
    pub fn kind(&self) -> WorldKind {
        self.kind
    }

    /// The vocabulary (symbols and pre-interned objects).
    pub fn vocab(&self) -> &Vocabulary {
        &self.vocab
    }

    /// The derivation of the vocabulary's derived symbols.
    pub fn deriver(&self) -> &Deriver {
        &self.deriver
    }

    fn symbol(&self, name: &str) -> Result<SymbolId, RelationalError> {
        self.vocab.lookup(name).ok_or_else(|| {
            RelationalError::Unknown(format!("symbol `{name}` is not in the world vocabulary"))
        })
    }

    fn object(&self, name: &str) -> Result<ObjectId, RelationalError> {
        self.vocab
            .lookup_object(name)
            .ok_or_else(|| RelationalError::Unknown(format!("object `{name}` is not interned")))
    }

    /// The primitive facts of string literals.
    pub fn facts(&self, literals: &[vocab::Literal]) -> Result<Vec<Fact>, RelationalError> {
        literals
            .iter()
            .map(|(p, args)| {
                let s = self.symbol(p)?;
                let objs = args
                    .iter()
                    .map(|a| self.object(a))
                    .collect::<Result<Vec<_>, _>>()?;
                Ok(Fact::pred(s, objs))
            })
            .collect()
    }

    /// The full state (primitive and derived facts) of string literals.
    pub fn state(&self, literals: &[vocab::Literal]) -> Result<State, RelationalError> {
        let facts = self.facts(literals)?;
        let all = self
            .deriver
            .derive(&self.vocab, facts)
            .map_err(|e| RelationalError::State(e.to_string()))?;
        State::new(all).map_err(|e| RelationalError::State(e.to_string()))
    }

    /// The ground atom of an action in `world`.
    pub fn action(&self, world: &World, a: &Action) -> Result<GroundAtom, RelationalError> {
        let (name, args) = world.action_literal(a)?;
        let s = self.symbol(&name)?;
        let objs = args
            .iter()
            .map(|x| self.object(x))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(GroundAtom::new(s, objs))
    }

    /// The simulator action of a ground atom in `world`.
    pub fn parse_action(&self, world: &World, g: &GroundAtom) -> Result<Action, RelationalError> {
        let name = &self.vocab.symbol(g.symbol).name;
        let args: Vec<String> = g
            .args
            .iter()
            .map(|&o| self.vocab.object_name(o).to_string())
            .collect();
        Ok(world.parse_action(name, &args)?)
    }
}
