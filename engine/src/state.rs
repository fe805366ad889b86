//! Closed-world states stored contiguously in a pool and indexed for the
//! matcher.
//!
//! A [`StatePool`] keeps every state of an experience set in a handful of flat
//! arrays. For each state and symbol it stores the true tuples sorted
//! lexicographically (so "all `attached(o3, _)`" is a binary-searched slice of
//! the first argument), a permutation sorted by every later argument position
//! (so "all `attached(_, o3)`" is a slice too), and a value per fact for
//! functions. [`StateView`] is the borrowed, copyable view the matcher reads.

use crate::ids::{ObjectId, StateId, SymbolId};
use crate::literal::{Fact, GroundAtom};
use crate::value::Value;
use std::ops::Range;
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

    /// Store a state given by its facts (any order; duplicates merged).
    pub fn push(&mut self, mut facts: Vec<Fact>) -> Result<StateId, StateError> {
        normalize_facts(&mut facts)?;
        self.push_sorted(&facts)
    }

    /// Store a state from facts already sorted and deduplicated
    /// (see [`normalize_facts`]).
    pub fn push_sorted(&mut self, facts: &[Fact]) -> Result<StateId, StateError> {
        debug_assert!(facts.windows(2).all(|w| w[0].atom < w[1].atom));
        let num_symbols = facts.last().map_or(0, |f| f.atom.symbol.index() + 1);
        let meta = Meta {
            objects: self.objects.len() as u32,
            num_objects: 0,
            offsets: self.sym_off.len() as u32,
            num_symbols: num_symbols as u32,
            facts: self.values.len() as u32,
            args: self.args.len() as u32,
            perm: self.perm.len() as u32,
            csr: self.csr.len() as u32,
            bits: self.bits.len() as u32,
            local: self.local.len() as u32,
            masks: self.masks.len() as u32,
            ..Meta::default()
        };
        // Objects.
        let obj_start = self.objects.len();
        for f in facts {
            self.objects.extend_from_slice(&f.atom.args);
        }
        let objs = &mut self.objects[obj_start..];
        objs.sort_unstable();
        let mut k = 0;
        for i in 0..objs.len() {
            if i == 0 || objs[i] != objs[k - 1] {
                objs[k] = objs[i];
                k += 1;
            }
        }
        self.objects.truncate(obj_start + k);
        let n = k;
        // Dense object -> local index table, where the ids are small enough.
        let max_id = self.objects[obj_start..]
            .last()
            .map_or(0, |o| o.index() + 1);
        let num_local = if n < u16::MAX as usize && (max_id <= 256 || max_id <= 4 * n) {
            max_id
        } else {
            0
        };
        self.local.resize(self.local.len() + num_local, 0);
        for (li, o) in self.objects[obj_start..].iter().enumerate() {
            if num_local > 0 {
                self.local[meta.local as usize + o.index()] = li as u16 + 1;
            }
        }
        let local_of = |objs: &[ObjectId], o: ObjectId| -> usize {
            objs.binary_search(&o).expect("state object")
        };
        let mut local_bits = 0u32;
        let mut local_csr = 0u32;
        // Facts, grouped by symbol.
        let mut i = 0;
        let mut local_fact = 0u32;
        let mut local_arg = 0u32;
        let mut local_perm = 0u32;
        let use_masks = n <= MASK_OBJECTS;
        let mut mask_words: Vec<u64> = Vec::new();
        for s in 0..num_symbols {
            self.mask_off
                .push(mask_words.len().min(u16::MAX as usize) as u16);
            self.sym_off.push(local_fact);
            self.arg_off.push(local_arg);
            self.perm_off.push(local_perm);
            self.csr_off.push(local_csr);
            let start = i;
            while i < facts.len() && facts[i].atom.symbol.index() == s {
                i += 1;
            }
            let block = &facts[start..i];
            let Some(first) = block.first() else {
                self.bit_off.push(NO_BITS);
                continue;
            };
            let arity = first.atom.args.len();
            for f in block {
                if f.atom.args.len() != arity {
                    self.rollback(meta);
                    return Err(StateError::ArityMismatch {
                        symbol: s as u32,
                        a: arity,
                        b: f.atom.args.len(),
                    });
                }
                self.args.extend_from_slice(&f.atom.args);
                self.values.push(f.value);
            }
            let nt = block.len() as u32;
            for p in 1..arity {
                let base = self.perm.len();
                self.perm.extend(0..nt);
                self.perm[base..].sort_by_key(|&j| (block[j as usize].atom.args[p], j));
            }
            // CSR offsets per argument position and local object: tuples of
            // position 0 are sorted by it, the permutations by the others.
            let objs = &self.objects[obj_start..];
            for p in 0..arity {
                let base = self.csr.len();
                self.csr.resize(base + n + 1, 0);
                for f in block {
                    self.csr[base + 1 + local_of(objs, f.atom.args[p])] += 1;
                }
                for j in 0..n {
                    self.csr[base + j + 1] += self.csr[base + j];
                }
            }
            local_csr += (arity * (n + 1)) as u32;
            // Membership bitset for small arities.
            let nbits = n.checked_pow(arity as u32).unwrap_or(usize::MAX);
            if arity <= 2 && nbits <= MAX_SYMBOL_BITS {
                self.bit_off.push(local_bits);
                let words_before = self.bits.len();
                let end_bit = local_bits as usize + nbits;
                self.bits
                    .resize(meta.bits as usize + end_bit.div_ceil(64), 0);
                debug_assert!(self.bits.len() >= words_before);
                for f in block {
                    let mut idx = 0usize;
                    for &o in &f.atom.args {
                        idx = idx * n + local_of(objs, o);
                    }
                    let bit = local_bits as usize + idx;
                    self.bits[meta.bits as usize + bit / 64] |= 1 << (bit % 64);
                }
                local_bits = end_bit as u32;
            } else {
                self.bit_off.push(NO_BITS);
            }
            // Object masks: arity 1 one word (the set), arity 2 the sets of
            // first and of second arguments, then per local object the set of
            // its successors (rows) and of its predecessors (columns).
            if use_masks && (arity == 1 || arity == 2) {
                let base = mask_words.len();
                let words = if arity == 1 { 1 } else { 2 + 2 * n };
                mask_words.resize(base + words, 0);
                let m = &mut mask_words[base..];
                for f in block {
                    let i = local_of(objs, f.atom.args[0]);
                    if arity == 1 {
                        m[0] |= 1 << i;
                    } else {
                        let j = local_of(objs, f.atom.args[1]);
                        m[0] |= 1 << i;
                        m[1] |= 1 << j;
                        m[2 + i] |= 1 << j;
                        m[2 + n + j] |= 1 << i;
                    }
                }
            }
            local_fact += nt;
            local_arg += nt * arity as u32;
            local_perm += nt * arity.saturating_sub(1) as u32;
        }
        self.sym_off.push(local_fact);
        self.arg_off.push(local_arg);
        self.perm_off.push(local_perm);
        self.csr_off.push(local_csr);
        self.bit_off.push(NO_BITS);
        self.mask_off
            .push(mask_words.len().min(u16::MAX as usize) as u16);
        let mask_width = if !use_masks || mask_words.len() > u16::MAX as usize {
            0
        } else {
            n.div_ceil(8).next_power_of_two()
        };
        if mask_width > 0 {
            for w in &mask_words {
                self.masks.extend_from_slice(&w.to_le_bytes()[..mask_width]);
            }
        }
        let id = StateId::from(self.metas.len());
        self.metas.push(Meta {
            num_objects: k as u32,
            num_local: num_local as u32,
            num_facts: local_fact,
            num_args: local_arg,
            num_perm: local_perm,
            num_csr: local_csr,
            num_bits: (self.bits.len() - meta.bits as usize) as u32,
            num_masks: (self.masks.len() - meta.masks as usize) as u32,
            mask_width: mask_width as u32,
            ..meta
        });
        Ok(id)
    }

    fn rollback(&mut self, m: Meta) {
        self.objects.truncate(m.objects as usize);
        self.sym_off.truncate(m.offsets as usize);
        self.arg_off.truncate(m.offsets as usize);
        self.perm_off.truncate(m.offsets as usize);
        self.values.truncate(m.facts as usize);
        self.args.truncate(m.args as usize);
        self.perm.truncate(m.perm as usize);
        self.csr_off.truncate(m.offsets as usize);
        self.bit_off.truncate(m.offsets as usize);
        self.csr.truncate(m.csr as usize);
        self.bits.truncate(m.bits as usize);
        self.local.truncate(m.local as usize);
        self.mask_off.truncate(m.offsets as usize);
        self.masks.truncate(m.masks as usize);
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

/// A borrowed, indexed state.
#[derive(Clone, Copy)]
pub struct StateView<'a> {
    pool: &'a StatePool,
    m: &'a Meta,
}

impl std::fmt::Debug for StateView<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StateView")
            .field("objects", &self.objects())
            .field("facts", &self.facts().collect::<Vec<_>>())
            .finish()
    }
}

/// Maps objects to their index among a state's sorted objects.
#[derive(Clone, Copy, Debug)]
struct Local<'a> {
    table: &'a [u16],
    objects: &'a [ObjectId],
}

impl Local<'_> {
    #[inline]
    fn get(&self, o: ObjectId) -> Option<usize> {
        if self.table.is_empty() {
            self.objects.binary_search(&o).ok()
        } else {
            match self.table.get(o.index()) {
                Some(&x) if x != 0 => Some(x as usize - 1),
                _ => None,
            }
        }
    }
}

/// The tuples of one symbol in one state, sorted lexicographically.
#[derive(Clone, Copy, Debug)]
pub struct Tuples<'a> {
    args: &'a [ObjectId],
    values: &'a [Value],
    perm: &'a [u32],
    arity: usize,
    len: usize,
    /// `arity` blocks of `n + 1` offsets (n = number of state objects).
    csr: &'a [u32],
    local: Local<'a>,
    bits: &'a [u64],
    bit_base: u32,
}

impl<'a> Tuples<'a> {
    /// Number of tuples.
    #[inline]
    pub fn len(&self) -> usize {
        self.len
    }
    /// Is it empty?
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// The arguments of tuple `i`.
    #[inline]
    pub fn get(&self, i: usize) -> &'a [ObjectId] {
        &self.args[i * self.arity..(i + 1) * self.arity]
    }
    /// The value of tuple `i` (1 for predicates).
    #[inline]
    pub fn value(&self, i: usize) -> Value {
        self.values[i]
    }
    /// Arity of the tuples.
    #[inline]
    pub fn arity(&self) -> usize {
        self.arity
    }
    #[inline]
    fn csr_range(&self, pos: usize, o: ObjectId) -> Range<usize> {
        match self.local.get(o) {
            Some(k) => {
                let n1 = self.local.objects.len() + 1;
                self.csr[pos * n1 + k] as usize..self.csr[pos * n1 + k + 1] as usize
            }
            None => 0..0,
        }
    }
    /// The index range of the tuples whose first argument is `o`.
    #[inline]
    pub fn with_first(&self, o: ObjectId) -> Range<usize> {
        if self.len == 0 {
            return 0..0;
        }
        self.csr_range(0, o)
    }
    /// The tuple indices whose argument at `pos ≥ 1` is `o`.
    #[inline]
    pub fn with_arg(&self, pos: usize, o: ObjectId) -> &'a [u32] {
        debug_assert!(pos >= 1 && pos < self.arity);
        if self.len == 0 {
            return &[];
        }
        let block = &self.perm[(pos - 1) * self.len..pos * self.len];
        &block[self.csr_range(pos, o)]
    }
    /// Is the tuple `key` present?
    #[inline]
    pub fn contains(&self, key: &[ObjectId]) -> bool {
        if self.bit_base != NO_BITS {
            let n = self.local.objects.len();
            let mut idx = 0usize;
            for &o in key {
                match self.local.get(o) {
                    Some(k) => idx = idx * n + k,
                    None => return false,
                }
            }
            let bit = self.bit_base as usize + idx;
            return self.bits[bit / 64] >> (bit % 64) & 1 == 1;
        }
        self.find(key).is_some()
    }
    /// The index of the tuple equal to `key`, if present.
    #[inline]
    pub fn find(&self, key: &[ObjectId]) -> Option<usize> {
        debug_assert_eq!(key.len(), self.arity);
        if self.arity == 0 {
            return (self.len > 0).then_some(0);
        }
        let r = self.with_first(key[0]);
        if r.is_empty() {
            return None;
        }
        if self.arity == 1 {
            return (!r.is_empty()).then_some(r.start);
        }
        let a = self.arity;
        let args = self.args;
        let base = r.start;
        let k = partition(r.len(), |i| &args[(base + i) * a..(base + i + 1) * a] < key);
        let i = base + k;
        (i < r.end && &args[i * a..(i + 1) * a] == key).then_some(i)
    }
}

#[inline]
fn partition(n: usize, mut pred: impl FnMut(usize) -> bool) -> usize {
    // Branch-light binary search over 0..n for the first index where pred fails.
    let (mut lo, mut len) = (0usize, n);
    while len > 0 {
        let half = len / 2;
        if pred(lo + half) {
            lo += half + 1;
            len -= half + 1;
        } else {
            len = half;
        }
    }
    lo
}

impl<'a> StateView<'a> {
    // The state's slices of the pool's arrays, cut from its meta record.
    #[inline]
    fn range(start: u32, len: u32) -> Range<usize> {
        start as usize..(start + len) as usize
    }
    #[inline]
    fn sym_range(&self) -> Range<usize> {
        let o = self.m.offsets as usize;
        o..o + self.m.num_symbols as usize + 1
    }
    #[inline]
    fn raw_objects(&self) -> &'a [ObjectId] {
        &self.pool.objects[Self::range(self.m.objects, self.m.num_objects)]
    }
    #[inline]
    fn raw_sym_off(&self) -> &'a [u32] {
        &self.pool.sym_off[self.sym_range()]
    }
    #[inline]
    fn raw_arg_off(&self) -> &'a [u32] {
        &self.pool.arg_off[self.sym_range()]
    }
    #[inline]
    fn raw_perm_off(&self) -> &'a [u32] {
        &self.pool.perm_off[self.sym_range()]
    }
    #[inline]
    fn raw_csr_off(&self) -> &'a [u32] {
        &self.pool.csr_off[self.sym_range()]
    }
    #[inline]
    fn raw_bit_off(&self) -> &'a [u32] {
        &self.pool.bit_off[self.sym_range()]
    }
    #[inline]
    fn raw_mask_off(&self) -> &'a [u16] {
        &self.pool.mask_off[self.sym_range()]
    }
    #[inline]
    fn raw_args(&self) -> &'a [ObjectId] {
        &self.pool.args[Self::range(self.m.args, self.m.num_args)]
    }
    #[inline]
    fn raw_values(&self) -> &'a [Value] {
        &self.pool.values[Self::range(self.m.facts, self.m.num_facts)]
    }
    #[inline]
    fn raw_perm(&self) -> &'a [u32] {
        &self.pool.perm[Self::range(self.m.perm, self.m.num_perm)]
    }
    #[inline]
    fn raw_csr(&self) -> &'a [u32] {
        &self.pool.csr[Self::range(self.m.csr, self.m.num_csr)]
    }
    #[inline]
    fn raw_bits(&self) -> &'a [u64] {
        &self.pool.bits[Self::range(self.m.bits, self.m.num_bits)]
    }
    #[inline]
    fn raw_local(&self) -> &'a [u16] {
        &self.pool.local[Self::range(self.m.local, self.m.num_local)]
    }
    #[inline]
    fn raw_masks(&self) -> &'a [u8] {
        &self.pool.masks[Self::range(self.m.masks, self.m.num_masks)]
    }
    #[inline]
    fn raw_mask_width(&self) -> u8 {
        self.m.mask_width as u8
    }
    /// Bytes per word of the state's object masks ([`StateView::masks`]):
    /// 1, 2, 4 or 8 for at most 8, 16, 32 or [`MASK_OBJECTS`] objects; 0 if
    /// the state has no masks.
    #[inline]
    pub(crate) fn mask_width(&self) -> usize {
        self.raw_mask_width() as usize
    }

    /// The object masks of a symbol of arity 1 or 2 over the local object
    /// indices (bit `i` = `objects()[i]`), words of [`StateView::mask_width`]
    /// bytes, all zero if the state has no facts of the symbol with that
    /// arity. Arity 1: `[set]`; arity 2: `[firsts, seconds, rows[0..n],
    /// cols[0..n]]` with `rows[i]` the set of `j` such that `p(i, j)` and
    /// `cols[j]` the set of such `i`. Only for states with masks.
    #[inline]
    pub(crate) fn masks(&self, symbol: SymbolId, arity: usize) -> &'a [u8] {
        let n = self.raw_objects().len();
        let w = self.raw_mask_width() as usize;
        debug_assert!(w > 0 && n <= MASK_OBJECTS);
        let want = match arity {
            1 => 1,
            2 => 2 + 2 * n,
            _ => 0,
        };
        let s = symbol.index();
        let off = self.raw_mask_off();
        if s + 1 < off.len() {
            let (a, b) = (off[s] as usize, off[s + 1] as usize);
            if b - a == want {
                return &self.raw_masks()[a * w..b * w];
            }
        }
        ZERO_MASKS.get(..want * w).unwrap_or(&[])
    }

    /// The index of an object among [`StateView::objects`].
    #[inline]
    pub(crate) fn local_index(&self, o: ObjectId) -> Option<usize> {
        Local {
            table: self.raw_local(),
            objects: self.raw_objects(),
        }
        .get(o)
    }

    /// The objects that occur in the state, sorted.
    #[inline]
    pub fn objects(&self) -> &'a [ObjectId] {
        self.raw_objects()
    }

    /// Number of facts.
    pub fn num_facts(&self) -> usize {
        self.raw_values().len()
    }

    /// The tuples of `symbol`, given its arity.
    #[inline]
    pub fn tuples(&self, symbol: SymbolId, arity: usize) -> Tuples<'a> {
        let s = symbol.index();
        let local = Local {
            table: self.raw_local(),
            objects: self.raw_objects(),
        };
        let empty = Tuples {
            args: &[],
            values: &[],
            perm: &[],
            arity,
            len: 0,
            csr: &[],
            local,
            bits: &[],
            bit_base: NO_BITS,
        };
        if s + 1 >= self.raw_sym_off().len() {
            return empty;
        }
        let (f0, f1) = (
            self.raw_sym_off()[s] as usize,
            self.raw_sym_off()[s + 1] as usize,
        );
        let (a0, a1) = (
            self.raw_arg_off()[s] as usize,
            self.raw_arg_off()[s + 1] as usize,
        );
        let (p0, p1) = (
            self.raw_perm_off()[s] as usize,
            self.raw_perm_off()[s + 1] as usize,
        );
        let len = f1 - f0;
        debug_assert!(len == 0 || a1 - a0 == len * arity, "arity mismatch");
        if len == 0 || a1 - a0 != len * arity {
            return empty;
        }
        let c0 = self.raw_csr_off()[s] as usize;
        Tuples {
            args: &self.raw_args()[a0..a1],
            values: &self.raw_values()[f0..f1],
            perm: &self.raw_perm()[p0..p1],
            arity,
            len,
            csr: &self.raw_csr()[c0..c0 + arity * (self.raw_objects().len() + 1)],
            local,
            bits: self.raw_bits(),
            bit_base: self.raw_bit_off()[s],
        }
    }

    /// Number of facts of a symbol.
    #[inline]
    pub fn count(&self, symbol: SymbolId) -> usize {
        let s = symbol.index();
        if s + 1 >= self.raw_sym_off().len() {
            0
        } else {
            (self.raw_sym_off()[s + 1] - self.raw_sym_off()[s]) as usize
        }
    }

    /// Does the ground atom hold (is it listed)?
    #[inline]
    pub fn contains(&self, symbol: SymbolId, args: &[ObjectId]) -> bool {
        let s = symbol.index();
        if s + 1 >= self.raw_sym_off().len() || self.raw_sym_off()[s + 1] == self.raw_sym_off()[s] {
            return false;
        }
        let base = self.raw_bit_off()[s];
        if base != NO_BITS {
            // Fast path: one bit per tuple over the state's local object indices.
            let local = Local {
                table: self.raw_local(),
                objects: self.raw_objects(),
            };
            let n = self.raw_objects().len();
            let mut idx = 0usize;
            for &o in args {
                match local.get(o) {
                    Some(k) => idx = idx * n + k,
                    None => return false,
                }
            }
            let bit = base as usize + idx;
            return self.raw_bits()[bit / 64] >> (bit % 64) & 1 == 1;
        }
        self.tuples(symbol, args.len()).contains(args)
    }

    /// The value of a function atom, if defined.
    #[inline]
    pub fn value(&self, symbol: SymbolId, args: &[ObjectId]) -> Option<Value> {
        let t = self.tuples(symbol, args.len());
        t.find(args).map(|i| t.value(i))
    }

    /// All facts in (symbol, arguments) order.
    pub fn facts(&self) -> impl Iterator<Item = Fact> + '_ {
        let ns = self.raw_sym_off().len().saturating_sub(1);
        (0..ns).flat_map(move |s| {
            let n = (self.raw_sym_off()[s + 1] - self.raw_sym_off()[s]) as usize;
            let na = (self.raw_arg_off()[s + 1] - self.raw_arg_off()[s]) as usize;
            let arity = na.checked_div(n).unwrap_or(0);
            let t = self.tuples(SymbolId::from(s), arity);
            (0..n).map(move |i| Fact {
                atom: GroundAtom::new(SymbolId::from(s), t.get(i).iter().copied()),
                value: t.value(i),
            })
        })
    }

    /// The symbols with at least one fact.
    pub fn symbols(&self) -> impl Iterator<Item = SymbolId> + '_ {
        let ns = self.raw_sym_off().len().saturating_sub(1);
        (0..ns)
            .filter(move |&s| self.raw_sym_off()[s + 1] > self.raw_sym_off()[s])
            .map(SymbolId::from)
    }
}

impl PartialEq for StateView<'_> {
    fn eq(&self, other: &Self) -> bool {
        self.num_facts() == other.num_facts() && self.facts().eq(other.facts())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn o(i: u32) -> ObjectId {
        ObjectId(i)
    }

    #[test]
    fn index_slices_by_first_and_later_arguments() {
        let on = SymbolId(1);
        let size = SymbolId(3);
        let facts = vec![
            Fact::pred(on, [o(5), o(2)]),
            Fact::pred(on, [o(1), o(2)]),
            Fact::pred(on, [o(2), o(9)]),
            Fact::pred(on, [o(1), o(3)]),
            Fact::pred(SymbolId(0), []),
            Fact::func(size, [o(1)], 4i64),
            Fact::pred(on, [o(1), o(2)]),
        ];
        let mut pool = StatePool::new();
        let id = pool.push(facts).unwrap();
        let s = pool.view(id);
        assert_eq!(s.objects(), &[o(1), o(2), o(3), o(5), o(9)]);
        assert_eq!(s.num_facts(), 6);
        let t = s.tuples(on, 2);
        assert_eq!(t.len(), 4);
        let r = t.with_first(o(1));
        let firsts: Vec<_> = r.map(|i| t.get(i).to_vec()).collect();
        assert_eq!(firsts, vec![vec![o(1), o(2)], vec![o(1), o(3)]]);
        let seconds: Vec<_> = t
            .with_arg(1, o(2))
            .iter()
            .map(|&i| t.get(i as usize)[0])
            .collect();
        assert_eq!(seconds, vec![o(1), o(5)]);
        assert!(s.contains(on, &[o(2), o(9)]));
        assert!(!s.contains(on, &[o(9), o(2)]));
        assert!(s.contains(SymbolId(0), &[]));
        assert!(!s.contains(SymbolId(2), &[o(1)]));
        assert!(!s.contains(SymbolId(77), &[o(1)]));
        assert_eq!(s.value(size, &[o(1)]), Some(Value(4.0)));
        assert_eq!(s.value(size, &[o(2)]), None);
        assert_eq!(s.facts().count(), 6);
    }

    #[test]
    fn conflicting_values_and_arities_are_errors_and_leave_the_pool_intact() {
        let f = SymbolId(0);
        let mut pool = StatePool::new();
        assert!(matches!(
            pool.push(vec![
                Fact::func(f, [o(1)], 1i64),
                Fact::func(f, [o(1)], 2i64)
            ]),
            Err(StateError::ConflictingValues { .. })
        ));
        assert!(matches!(
            pool.push(vec![Fact::pred(f, [o(1)]), Fact::pred(f, [o(1), o(2)])]),
            Err(StateError::ArityMismatch { .. })
        ));
        assert!(pool.is_empty());
        let id = pool.push(vec![Fact::pred(f, [o(1)])]).unwrap();
        assert!(pool.view(id).contains(f, &[o(1)]));
    }
}
