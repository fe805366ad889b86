//! Reading a state: the borrowed view the matcher runs on and the tuples of
//! one symbol.

use super::{MASK_OBJECTS, Meta, NO_BITS, StatePool, ZERO_MASKS};
use crate::ids::{ObjectId, SymbolId};
use crate::literal::{Fact, GroundAtom};
use crate::value::Value;
use std::ops::Range;

/// A borrowed, indexed state.
#[derive(Clone, Copy)]
pub struct StateView<'a> {
    pub(super) pool: &'a StatePool,
    pub(super) m: &'a Meta,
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

    /// The arity of a symbol's facts in this state (`None` without facts).
    pub(crate) fn arity(&self, symbol: SymbolId) -> Option<usize> {
        let n = self.count(symbol);
        let s = symbol.index();
        (n > 0).then(|| (self.raw_arg_off()[s + 1] - self.raw_arg_off()[s]) as usize / n)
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
