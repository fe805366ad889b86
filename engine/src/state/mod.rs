//! Closed-world states stored contiguously in a pool and indexed for the
//! matcher.
//!
//! A [`StatePool`] keeps every state of an experience set in a handful of flat
//! arrays. For each state and symbol it stores the true tuples sorted
//! lexicographically (so "all `attached(o3, _)`" is a binary-searched slice of
//! the first argument), a permutation sorted by every later argument position
//! (so "all `attached(_, o3)`" is a slice too), and a value per fact for
//! functions. [`StateView`] is the borrowed, copyable view the matcher reads.
//!
//! `build.rs` ([`StatePool::push_sorted`]) writes a state's indexes and
//! `view.rs` ([`StateView`], [`Tuples`]) reads them.

mod build;
mod view;

pub use view::{StateView, Tuples};

use crate::ids::{ObjectId, StateId};
use crate::literal::Fact;
use crate::value::Value;
use thiserror::Error;

/// Errors building a state.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum StateError {
    /// Facts of one symbol with different numbers of arguments.
    #[error("symbol id {symbol} used with {a} and {b} arguments in one state")]
    ArityMismatch {
        /// The symbol id.
        symbol: u32,
        /// One arity.
        a: usize,
        /// The other arity.
        b: usize,
    },
    /// Two different values for one function atom.
    #[error("two values ({a} and {b}) for one function atom of symbol id {symbol}")]
    ConflictingValues {
        /// The symbol id.
        symbol: u32,
        /// The first value.
        a: Value,
        /// The second value.
        b: Value,
    },
    /// Deriving the state's facts would take more than
    /// [`crate::derive::MAX_DERIVATION_WORK`] steps (its definitions range
    /// over too many objects or solutions).
    #[error(
        "deriving the state takes more than {limit} steps (argument tuples, solutions and \
         facts), at `{symbol}`: too many objects or solutions for the definitions"
    )]
    TooLarge {
        /// The derived symbol being derived when the steps ran out.
        symbol: String,
        /// The limit.
        limit: u64,
    },
}

#[derive(Clone, Copy, Debug, Default)]
struct Meta {
    objects: u32,
    num_objects: u32,
    offsets: u32,
    num_symbols: u32,
    facts: u32,
    num_facts: u32,
    args: u32,
    num_args: u32,
    perm: u32,
    num_perm: u32,
    csr: u32,
    num_csr: u32,
    bits: u32,
    num_bits: u32,
    local: u32,
    num_local: u32,
    /// Byte offset and length of the object masks.
    masks: u32,
    num_masks: u32,
    /// Bytes per mask word (1, 2, 4 or 8), 0 without masks.
    mask_width: u32,
}

/// All states of a data set in flat arrays (an arena of states).
#[derive(Clone, Debug, Default)]
pub struct StatePool {
    metas: Vec<Meta>,
    objects: Vec<ObjectId>,
    sym_off: Vec<u32>,
    arg_off: Vec<u32>,
    perm_off: Vec<u32>,
    args: Vec<ObjectId>,
    values: Vec<Value>,
    perm: Vec<u32>,
    csr_off: Vec<u32>,
    csr: Vec<u32>,
    bit_off: Vec<u32>,
    bits: Vec<u64>,
    local: Vec<u16>,
    /// Per state and symbol: offset of its masks in words.
    mask_off: Vec<u16>,
    /// Mask words, little endian, as many bytes each as the state needs.
    masks: Vec<u8>,
}

/// Largest number of objects of a state that stores object masks (one word
/// of at most 64 bits per object set).
pub(crate) const MASK_OBJECTS: usize = 64;
/// The mask block of a symbol without facts (large enough for any arity ≤ 2).
static ZERO_MASKS: [u8; 8 * (2 + 2 * MASK_OBJECTS)] = [0; 8 * (2 + 2 * MASK_OBJECTS)];

/// A width of the mask words of a state.
pub(crate) trait MaskWord {
    /// Bytes per word.
    const BYTES: usize;
    /// Word `k` of a mask block.
    fn load(block: &[u8], k: usize) -> u64;
}

macro_rules! mask_word {
    ($name:ident, $t:ty) => {
        /// Mask words of this type.
        pub(crate) struct $name;
        impl MaskWord for $name {
            const BYTES: usize = std::mem::size_of::<$t>();
            #[inline(always)]
            fn load(block: &[u8], k: usize) -> u64 {
                let b = &block[k * Self::BYTES..(k + 1) * Self::BYTES];
                <$t>::from_le_bytes(b.try_into().expect("word")) as u64
            }
        }
    };
}
mask_word!(Mask8, u8);
mask_word!(Mask16, u16);
mask_word!(Mask32, u32);
mask_word!(Mask64, u64);

/// No bitset for this symbol.
const NO_BITS: u32 = u32::MAX;
/// Largest number of bits of one symbol's membership bitset.
const MAX_SYMBOL_BITS: usize = 1 << 12;

/// Sort and deduplicate facts: identical atoms merge, different values for
/// one atom are an error.
pub fn normalize_facts(facts: &mut Vec<Fact>) -> Result<(), StateError> {
    facts.sort();
    let mut err = None;
    facts.dedup_by(|b, a| {
        if a.atom == b.atom {
            if a.value != b.value && err.is_none() {
                err = Some(StateError::ConflictingValues {
                    symbol: a.atom.symbol.0,
                    a: a.value,
                    b: b.value,
                });
            }
            true
        } else {
            false
        }
    });
    match err {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

impl StatePool {
    /// An empty pool.
    pub fn new() -> StatePool {
        StatePool::default()
    }

    /// Number of states.
    pub fn len(&self) -> usize {
        self.metas.len()
    }

    /// Is the pool empty?
    pub fn is_empty(&self) -> bool {
        self.metas.is_empty()
    }

    /// Remove every state, keeping the allocated capacity (for pools of
    /// short-lived intermediate states).
    pub(crate) fn clear(&mut self) {
        self.metas.clear();
        self.objects.clear();
        self.sym_off.clear();
        self.arg_off.clear();
        self.perm_off.clear();
        self.args.clear();
        self.values.clear();
        self.perm.clear();
        self.csr_off.clear();
        self.csr.clear();
        self.bit_off.clear();
        self.bits.clear();
        self.local.clear();
        self.mask_off.clear();
        self.masks.clear();
    }

    /// Store a state given by its facts (any order; duplicates merged).
    pub fn push(&mut self, mut facts: Vec<Fact>) -> Result<StateId, StateError> {
        normalize_facts(&mut facts)?;
        self.push_sorted(&facts)
    }

    /// The view of a state.
    #[inline]
    pub fn view(&self, id: StateId) -> StateView<'_> {
        StateView {
            pool: self,
            m: &self.metas[id.index()],
        }
    }

    /// Ids of all states.
    pub fn ids(&self) -> impl Iterator<Item = StateId> + use<> {
        (0..self.metas.len()).map(StateId::from)
    }

    /// Approximate heap bytes used.
    pub fn heap_bytes(&self) -> usize {
        self.metas.capacity() * std::mem::size_of::<Meta>()
            + self.objects.capacity() * 4
            + (self.sym_off.capacity() + self.arg_off.capacity() + self.perm_off.capacity()) * 4
            + self.args.capacity() * 4
            + self.values.capacity() * 8
            + self.perm.capacity() * 4
            + (self.csr_off.capacity() + self.csr.capacity() + self.bit_off.capacity()) * 4
            + self.bits.capacity() * 8
            + self.local.capacity() * 2
            + self.mask_off.capacity() * 2
            + self.masks.capacity()
    }
}

/// One state owned on its own (a pool of one).
#[derive(Clone, Debug)]
pub struct State {
    pool: StatePool,
}

impl State {
    /// Build a state from facts (any order; duplicates merged).
    pub fn new(facts: Vec<Fact>) -> Result<State, StateError> {
        let mut pool = StatePool::new();
        pool.push(facts)?;
        Ok(State { pool })
    }
    /// The empty state.
    pub fn empty() -> State {
        State::new(Vec::new()).expect("empty state")
    }
    /// Its view.
    #[inline]
    pub fn view(&self) -> StateView<'_> {
        self.pool.view(StateId(0))
    }
}

impl PartialEq for State {
    fn eq(&self, other: &Self) -> bool {
        self.view() == other.view()
    }
}

#[cfg(test)]
mod tests;
