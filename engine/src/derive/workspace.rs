//! Buffers of one derivation, reused by the next one on the same thread, and
//! the small fact helpers that fill them.

use crate::ids::{ObjectId, SymbolId};
use crate::literal::{Fact, GroundAtom};
use crate::matcher::Query;
use crate::state::StatePool;
use crate::value::Value;
use smallvec::SmallVec;

thread_local! {
    /// Buffers reused across derivations on one thread.
    pub(super) static WORKSPACE: std::cell::Cell<Option<Workspace>> = const { std::cell::Cell::new(None) };
}

/// Buffers of one derivation, reused by the next one on the same thread.
#[derive(Default)]
pub(super) struct Workspace {
    /// The intermediate states (one per level); replaced when large.
    pub(super) pool: StatePool,
    pub(super) scratch: Scratch,
    pub(super) buf: Vec<Fact>,
    pub(super) objs: Vec<ObjectId>,
    pub(super) carriers: Vec<Fact>,
    /// Derived facts of the derivation, one sorted span per symbol.
    pub(super) derived: Vec<Fact>,
    /// Per symbol, the range of its facts in `derived`.
    pub(super) span: Vec<(usize, usize)>,
}

impl Workspace {
    /// Clear for the next derivation (keeping capacities).
    pub(super) fn recycle(&mut self) {
        if self.pool.heap_bytes() > 1 << 22 {
            self.pool = StatePool::new();
        } else {
            self.pool.clear();
        }
        self.buf.clear();
        self.objs.clear();
        self.carriers.clear();
        self.derived.clear();
        self.span.clear();
    }
}

/// Left behind where a derived fact was moved out.
#[inline]
pub(super) fn placeholder() -> Fact {
    Fact {
        atom: GroundAtom {
            symbol: SymbolId(0),
            args: SmallVec::new(),
        },
        value: Value(0.0),
    }
}

/// A copy of a fact (a bit cheaper than `clone` for inline arguments).
#[inline]
pub(super) fn copy_fact(f: &Fact) -> Fact {
    Fact {
        atom: GroundAtom {
            symbol: f.atom.symbol,
            args: SmallVec::from_slice(&f.atom.args),
        },
        value: f.value,
    }
}

/// Sort and deduplicate `v[start..]` by atom (no two derived facts share an
/// atom with different values).
pub(super) fn sort_dedup_tail(v: &mut Vec<Fact>, start: usize) {
    fn key(f: &Fact) -> (SymbolId, &[ObjectId]) {
        (f.atom.symbol, f.atom.args.as_slice())
    }
    let tail = &mut v[start..];
    if tail.windows(2).all(|w| key(&w[0]) < key(&w[1])) {
        return;
    }
    tail.sort_unstable_by(|a, b| key(a).cmp(&key(b)));
    let mut k = start;
    for i in start..v.len() {
        if k == start || v[i].atom != v[k - 1].atom {
            v.swap(k, i);
            k += 1;
        }
    }
    v.truncate(k);
}

/// Per-derivation scratch buffers.
#[derive(Default)]
pub(super) struct Scratch {
    pub(super) binding: Vec<ObjectId>,
    pub(super) candidates: Vec<Fact>,
    pub(super) counts: Vec<u32>,
    pub(super) holds: Vec<bool>,
    pub(super) seen: Vec<usize>,
    pub(super) stack: Vec<ObjectId>,
}

impl Scratch {
    pub(super) fn binding(&mut self, q: &Query) -> &mut [ObjectId] {
        self.binding.clear();
        self.binding.resize(q.num_vars(), ObjectId::NONE);
        &mut self.binding
    }
}
