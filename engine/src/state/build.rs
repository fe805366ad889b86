//! Writing a state into the pool: objects, tuples, permutations, CSR
//! offsets, membership bitsets and object masks.

use super::{MASK_OBJECTS, MAX_SYMBOL_BITS, Meta, NO_BITS, StateError, StatePool};
use crate::ids::{ObjectId, StateId};
use crate::literal::Fact;

thread_local! {
    /// The object-mask words of the state being pushed, reused by the next
    /// push on the thread (they grow word by word; reallocating them every
    /// state cost 6 allocations and ~2% of push_sorted).
    static MASK_WORDS: std::cell::Cell<Vec<u64>> = const { std::cell::Cell::new(Vec::new()) };
}

impl StatePool {
    /// Store a state from facts already sorted and deduplicated
    /// (see [`normalize_facts`](super::normalize_facts)).
    pub fn push_sorted(&mut self, facts: &[Fact]) -> Result<StateId, StateError> {
        debug_assert!(facts.windows(2).all(|w| w[0].atom < w[1].atom));
        let num_symbols = facts.last().map_or(0, |f| f.atom.symbol.index() + 1);
        let meta = self.next_meta(num_symbols);
        let (n, num_local) = self.push_objects(facts, &meta);
        let mut at = Cursor::default();
        let use_masks = n <= MASK_OBJECTS;
        let mut mask_words = MASK_WORDS.with(|b| b.take());
        mask_words.clear();
        let mut i = 0;
        for s in 0..num_symbols {
            // Facts are grouped by symbol: the block of `s` starts at `i`.
            let start = i;
            while i < facts.len() && facts[i].atom.symbol.index() == s {
                i += 1;
            }
            let block = &facts[start..i];
            self.mask_off
                .push(mask_words.len().min(u16::MAX as usize) as u16);
            self.push_offsets(&at);
            if block.is_empty() {
                self.bit_off.push(NO_BITS);
                continue;
            }
            let arity = match self.push_tuples(s, block) {
                Ok(arity) => arity,
                Err(e) => {
                    self.rollback(meta);
                    return Err(e);
                }
            };
            self.push_permutations(meta.objects as usize, n, block, arity);
            self.push_csr(meta.objects as usize, n, block, arity);
            at.csr += (arity * (n + 1)) as u32;
            self.push_bitset(&meta, n, block, arity, &mut at.bits);
            if use_masks && (arity == 1 || arity == 2) {
                let objs = &self.objects[meta.objects as usize..meta.objects as usize + n];
                object_masks(objs, block, arity, &mut mask_words);
            }
            let nt = block.len() as u32;
            at.fact += nt;
            at.arg += nt * arity as u32;
            at.perm += nt * arity.saturating_sub(1) as u32;
        }
        self.push_offsets(&at);
        self.bit_off.push(NO_BITS);
        self.mask_off
            .push(mask_words.len().min(u16::MAX as usize) as u16);
        let mask_width = self.push_masks(&mask_words, n, use_masks);
        MASK_WORDS.with(|b| b.set(mask_words));
        let id = StateId::from(self.metas.len());
        self.metas.push(Meta {
            num_objects: n as u32,
            num_local: num_local as u32,
            num_facts: at.fact,
            num_args: at.arg,
            num_perm: at.perm,
            num_csr: at.csr,
            num_bits: (self.bits.len() - meta.bits as usize) as u32,
            num_masks: (self.masks.len() - meta.masks as usize) as u32,
            mask_width: mask_width as u32,
            ..meta
        });
        Ok(id)
    }

    /// The record of the next state: where its data start in every array.
    fn next_meta(&self, num_symbols: usize) -> Meta {
        Meta {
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
        }
    }

    /// Append the sorted distinct objects of `facts` and, where the ids are
    /// small enough, a dense object → local index table. Returns the number
    /// of objects and the length of the table (0 without one).
    fn push_objects(&mut self, facts: &[Fact], meta: &Meta) -> (usize, usize) {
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
        let max_id = self.objects[obj_start..]
            .last()
            .map_or(0, |o| o.index() + 1);
        let num_local = if n < u16::MAX as usize && (max_id <= 256 || max_id <= 4 * n) {
            max_id
        } else {
            0
        };
        self.local.resize(self.local.len() + num_local, 0);
        if num_local > 0 {
            for (li, o) in self.objects[obj_start..].iter().enumerate() {
                self.local[meta.local as usize + o.index()] = li as u16 + 1;
            }
        }
        (n, num_local)
    }

    /// Append the per-symbol offsets of the next symbol (state-local).
    fn push_offsets(&mut self, at: &Cursor) {
        self.sym_off.push(at.fact);
        self.arg_off.push(at.arg);
        self.perm_off.push(at.perm);
        self.csr_off.push(at.csr);
    }

    /// Append the arguments and values of one symbol's facts; returns their
    /// arity (an error if they disagree).
    fn push_tuples(&mut self, s: usize, block: &[Fact]) -> Result<usize, StateError> {
        let arity = block[0].atom.args.len();
        for f in block {
            if f.atom.args.len() != arity {
                return Err(StateError::ArityMismatch {
                    symbol: s as u32,
                    a: arity,
                    b: f.atom.args.len(),
                });
            }
            self.args.extend_from_slice(&f.atom.args);
            self.values.push(f.value);
        }
        Ok(arity)
    }

    /// Append, for every argument position after the first, the tuple
    /// indices sorted by that argument (ties by index): a counting sort over
    /// the `n` local objects (stable, so ties keep their index order), linear
    /// in the tuples where a comparison sort of a 5-ary symbol's 10⁵ derived
    /// facts took seconds (a fuzz finding, `derive-wide-facts-sort`).
    fn push_permutations(&mut self, obj_start: usize, n: usize, block: &[Fact], arity: usize) {
        if arity < 2 {
            return;
        }
        let objs = &self.objects[obj_start..obj_start + n];
        let mut locals: Vec<u32> = Vec::with_capacity(block.len());
        let mut next: Vec<u32> = vec![0; n + 1];
        for p in 1..arity {
            locals.clear();
            locals.extend(block.iter().map(|f| local_of(objs, f.atom.args[p]) as u32));
            next.fill(0);
            for &l in &locals {
                next[l as usize + 1] += 1;
            }
            for j in 0..n {
                next[j + 1] += next[j];
            }
            let base = self.perm.len();
            self.perm.resize(base + block.len(), 0);
            for (j, &l) in locals.iter().enumerate() {
                let at = &mut next[l as usize];
                self.perm[base + *at as usize] = j as u32;
                *at += 1;
            }
        }
    }

    /// Append CSR offsets per argument position and local object: tuples of
    /// position 0 are sorted by it, the permutations by the others.
    fn push_csr(&mut self, obj_start: usize, n: usize, block: &[Fact], arity: usize) {
        for p in 0..arity {
            let base = self.csr.len();
            self.csr.resize(base + n + 1, 0);
            let objs = &self.objects[obj_start..obj_start + n];
            for f in block {
                self.csr[base + 1 + local_of(objs, f.atom.args[p])] += 1;
            }
            for j in 0..n {
                self.csr[base + j + 1] += self.csr[base + j];
            }
        }
    }

    /// Append the membership bitset of a symbol of arity ≤ 2 over the local
    /// object indices when it is small enough (else mark it absent);
    /// `local_bits` is the state's next free bit.
    fn push_bitset(
        &mut self,
        meta: &Meta,
        n: usize,
        block: &[Fact],
        arity: usize,
        local_bits: &mut u32,
    ) {
        let nbits = n.checked_pow(arity as u32).unwrap_or(usize::MAX);
        if arity > 2 || nbits > MAX_SYMBOL_BITS {
            self.bit_off.push(NO_BITS);
            return;
        }
        self.bit_off.push(*local_bits);
        let end_bit = *local_bits as usize + nbits;
        self.bits
            .resize(meta.bits as usize + end_bit.div_ceil(64), 0);
        let objs = &self.objects[meta.objects as usize..meta.objects as usize + n];
        for f in block {
            let mut idx = 0usize;
            for &o in &f.atom.args {
                idx = idx * n + local_of(objs, o);
            }
            let bit = *local_bits as usize + idx;
            self.bits[meta.bits as usize + bit / 64] |= 1 << (bit % 64);
        }
        *local_bits = end_bit as u32;
    }

    /// Append the state's object masks in words of the smallest width that
    /// holds `n` bits; returns that width (0: the state has no masks).
    fn push_masks(&mut self, mask_words: &[u64], n: usize, use_masks: bool) -> usize {
        let mask_width = if !use_masks || mask_words.len() > u16::MAX as usize {
            0
        } else {
            n.div_ceil(8).next_power_of_two()
        };
        if mask_width > 0 {
            for w in mask_words {
                self.masks.extend_from_slice(&w.to_le_bytes()[..mask_width]);
            }
        }
        mask_width
    }

    /// Undo a partly pushed state.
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
}

/// Where the next symbol's data start, relative to the state being pushed.
#[derive(Default)]
struct Cursor {
    fact: u32,
    arg: u32,
    perm: u32,
    csr: u32,
    bits: u32,
}

/// The local index of a state object among the state's sorted objects.
#[inline]
fn local_of(objs: &[ObjectId], o: ObjectId) -> usize {
    objs.binary_search(&o).expect("state object")
}

/// Append the object masks of one symbol of arity 1 or 2 (over the `objs.len()
/// ≤ 64` local indices): arity 1 one word (the set), arity 2 the sets of
/// first and of second arguments, then per local object the set of its
/// successors (rows) and of its predecessors (columns).
fn object_masks(objs: &[ObjectId], block: &[Fact], arity: usize, mask_words: &mut Vec<u64>) {
    let n = objs.len();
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
