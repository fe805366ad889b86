//! The bit-parallel plan: for states with at most 64 objects, every variable
//! ranges over a `u64` set of local object indices, and every literal of
//! arity ≤ 2 is an AND with a precomputed object mask of the state (a unary
//! predicate's set, or the row/column of a binary predicate at an already
//! bound object). Literals whose other arguments are ground (constants,
//! pre-bound variables) are folded into one mask per variable before the
//! search starts, so a test whose variable has no candidate fails without
//! visiting a node; the others narrow the candidates of a variable as soon as
//! the earlier variable is bound. The search binds variables in the order of
//! the general plan, in ascending object order, so solutions come in the same
//! order.

use super::NegationMode;
use crate::ids::{ObjectId, SymbolId, VarId};
use crate::literal::{Literal, Term};
use crate::state::{Mask8, Mask16, Mask32, Mask64, MaskWord, StateView};
use smallvec::SmallVec;
use std::marker::PhantomData;

/// Local index of an object that is not in the state.
const NOT_LOCAL: u8 = u8::MAX;
/// Largest plan handled: symbols, slots (variables and constants), levels.
const MAX_SYMS: usize = 16;
const MAX_SLOTS: usize = 32;
const MAX_LEVELS: usize = 16;

/// A term: a variable (its slot is its id) or a constant (slot
/// `num_vars + k`).
type Slot = u16;

/// One mask factor of a variable's candidates. `sym` indexes the plan's symbol
/// table; `neg` complements the mask within the state's objects.
#[derive(Clone, Copy, Debug)]
enum Src {
    /// `p(v)`.
    Unary { sym: u16, neg: bool },
    /// `p(other, v)`: the row of `other`.
    Row { sym: u16, other: Slot, neg: bool },
    /// `p(v, other)`: the column of `other`.
    Col { sym: u16, other: Slot, neg: bool },
    /// `p(v, v)`.
    Diag { sym: u16, neg: bool },
    /// `p(v, _)` (implied by a positive `p(v, w)`).
    Firsts { sym: u16 },
    /// `p(_, v)` (implied by a positive `p(w, v)`).
    Seconds { sym: u16 },
    /// `v != other`.
    Distinct { other: Slot },
}

impl Src {
    /// The symbol whose masks the factor reads.
    #[inline]
    fn sym(&self) -> Option<u16> {
        match *self {
            Src::Unary { sym, .. }
            | Src::Row { sym, .. }
            | Src::Col { sym, .. }
            | Src::Diag { sym, .. }
            | Src::Firsts { sym }
            | Src::Seconds { sym } => Some(sym),
            Src::Distinct { .. } => None,
        }
    }
}

/// A literal without unbound variables, checked once per test.
#[derive(Clone, Copy, Debug)]
enum Ground {
    Nullary {
        symbol: SymbolId,
        neg: bool,
    },
    Unary {
        sym: u16,
        a: Slot,
        neg: bool,
    },
    Binary {
        sym: u16,
        a: Slot,
        b: Slot,
        neg: bool,
    },
    Distinct {
        a: Slot,
        b: Slot,
    },
    False,
}

#[derive(Clone, Debug)]
struct Level {
    var: u32,
    /// Factors over ground terms only, combined once per test.
    statics: SmallVec<[Src; 4]>,
    /// Factors over variables of earlier levels.
    dynamics: SmallVec<[Src; 4]>,
}

/// A compiled bit-parallel plan (see the module docs).
#[derive(Clone, Debug)]
pub(super) struct BitPlan {
    num_vars: usize,
    /// Pre-bound variables (slots whose local index is looked up per test).
    bound: SmallVec<[u32; 4]>,
    consts: SmallVec<[ObjectId; 2]>,
    /// Symbols and arities whose masks a test reads.
    syms: SmallVec<[(SymbolId, u8); 8]>,
    ground: SmallVec<[Ground; 4]>,
    levels: SmallVec<[Level; 4]>,
}

/// The per-test state of a search.
struct Ctx<'s, 'a, W> {
    blocks: &'s [&'a [u8]],
    objects: &'a [ObjectId],
    loc: &'s mut [u8],
    stat: &'s [u64],
    all: u64,
    n: usize,
    width: PhantomData<W>,
}

impl BitPlan {
    /// A plan for the conjunction, if every literal is a predicate literal of
    /// arity ≤ 2 or an inequality and no variable is universally quantified.
    /// `order` is the binding order of the general plan.
    pub(super) fn compile(
        literals: &[Literal],
        num_vars: usize,
        bound: &[VarId],
        mode: NegationMode,
        order: &[VarId],
    ) -> Option<BitPlan> {
        if num_vars > MAX_SLOTS || order.len() > MAX_LEVELS {
            return None;
        }
        let mut is_bound = vec![false; num_vars];
        for v in bound {
            is_bound[v.index()] = true;
        }
        let mut positive = vec![false; num_vars];
        let mut mentioned = vec![false; num_vars];
        for l in literals {
            match l {
                Literal::Pred { atom, .. } if atom.args.len() <= 2 => {}
                Literal::Distinct(..) => {}
                _ => return None,
            }
            for v in l.var_iter() {
                mentioned[v.index()] = true;
                if l.is_positive_pred() {
                    positive[v.index()] = true;
                }
            }
        }
        if mode == NegationMode::Universal
            && (0..num_vars).any(|v| mentioned[v] && !positive[v] && !is_bound[v])
        {
            return None;
        }
        // Level of each unbound variable.
        let mut level_of = vec![usize::MAX; num_vars];
        for (k, v) in order.iter().enumerate() {
            level_of[v.index()] = k;
        }
        if (0..num_vars).any(|v| mentioned[v] && !is_bound[v] && level_of[v] == usize::MAX) {
            return None;
        }
        let mut plan = BitPlan {
            num_vars,
            bound: bound.iter().map(|v| v.0).collect(),
            consts: SmallVec::new(),
            syms: SmallVec::new(),
            ground: SmallVec::new(),
            levels: order
                .iter()
                .map(|v| Level {
                    var: v.0,
                    statics: SmallVec::new(),
                    dynamics: SmallVec::new(),
                })
                .collect(),
        };
        /// A term of a literal: ground (its slot) or the level of a variable.
        #[derive(Clone, Copy, PartialEq)]
        enum T {
            G(Slot),
            L(usize),
        }
        let term = |plan: &mut BitPlan, t: Term| -> T {
            match (t.as_var(), t.as_obj()) {
                (Some(v), _) if is_bound[v.index()] => T::G(v.0 as Slot),
                (Some(v), _) => T::L(level_of[v.index()]),
                (_, Some(o)) => {
                    let k = match plan.consts.iter().position(|&c| c == o) {
                        Some(k) => k,
                        None => {
                            plan.consts.push(o);
                            plan.consts.len() - 1
                        }
                    };
                    T::G((num_vars + k) as Slot)
                }
                _ => unreachable!(),
            }
        };
        let slot_of = |plan: &BitPlan, k: usize| plan.levels[k].var as Slot;
        for l in literals {
            match l {
                Literal::Pred { atom, positive } => {
                    let neg = !positive;
                    let arity = atom.args.len();
                    if arity == 0 {
                        plan.ground.push(Ground::Nullary {
                            symbol: atom.symbol,
                            neg,
                        });
                        continue;
                    }
                    let sym = match plan
                        .syms
                        .iter()
                        .position(|&s| s == (atom.symbol, arity as u8))
                    {
                        Some(k) => k,
                        None => {
                            plan.syms.push((atom.symbol, arity as u8));
                            plan.syms.len() - 1
                        }
                    } as u16;
                    if arity == 1 {
                        match term(&mut plan, atom.args[0]) {
                            T::G(a) => plan.ground.push(Ground::Unary { sym, a, neg }),
                            T::L(k) => plan.levels[k].statics.push(Src::Unary { sym, neg }),
                        }
                        continue;
                    }
                    let x = term(&mut plan, atom.args[0]);
                    let y = term(&mut plan, atom.args[1]);
                    match (x, y) {
                        (T::G(a), T::G(b)) => plan.ground.push(Ground::Binary { sym, a, b, neg }),
                        (T::G(other), T::L(k)) => {
                            plan.levels[k].statics.push(Src::Row { sym, other, neg })
                        }
                        (T::L(k), T::G(other)) => {
                            plan.levels[k].statics.push(Src::Col { sym, other, neg })
                        }
                        (T::L(j), T::L(k)) if j == k => {
                            plan.levels[k].statics.push(Src::Diag { sym, neg })
                        }
                        (T::L(j), T::L(k)) if j < k => {
                            let other = slot_of(&plan, j);
                            plan.levels[k].dynamics.push(Src::Row { sym, other, neg });
                            if !neg {
                                plan.levels[j].statics.push(Src::Firsts { sym });
                            }
                        }
                        (T::L(j), T::L(k)) => {
                            let other = slot_of(&plan, k);
                            plan.levels[j].dynamics.push(Src::Col { sym, other, neg });
                            if !neg {
                                plan.levels[k].statics.push(Src::Seconds { sym });
                            }
                        }
                    }
                }
                Literal::Distinct(x, y) => {
                    let x = term(&mut plan, *x);
                    let y = term(&mut plan, *y);
                    match (x, y) {
                        (T::G(a), T::G(b)) => plan.ground.push(Ground::Distinct { a, b }),
                        (T::G(other), T::L(k)) | (T::L(k), T::G(other)) => {
                            plan.levels[k].statics.push(Src::Distinct { other })
                        }
                        (T::L(j), T::L(k)) if j == k => plan.ground.push(Ground::False),
                        (T::L(j), T::L(k)) => {
                            let (early, late) = (j.min(k), j.max(k));
                            let other = slot_of(&plan, early);
                            plan.levels[late].dynamics.push(Src::Distinct { other });
                        }
                    }
                }
                _ => unreachable!("checked above"),
            }
        }
        if plan.syms.len() > MAX_SYMS || num_vars + plan.consts.len() > MAX_SLOTS {
            return None;
        }
        Some(plan)
    }

    /// Run the plan on a state with masks; same contract as
    /// [`super::Query::for_each`].
    #[inline]
    pub(super) fn run(
        &self,
        state: &StateView<'_>,
        b: &mut [ObjectId],
        f: &mut dyn FnMut(&[ObjectId]) -> bool,
    ) -> bool {
        match state.mask_width() {
            1 => self.run_w::<Mask8>(state, b, f),
            2 => self.run_w::<Mask16>(state, b, f),
            4 => self.run_w::<Mask32>(state, b, f),
            _ => self.run_w::<Mask64>(state, b, f),
        }
    }

    fn run_w<'a, W: MaskWord>(
        &self,
        state: &StateView<'a>,
        b: &mut [ObjectId],
        f: &mut dyn FnMut(&[ObjectId]) -> bool,
    ) -> bool {
        debug_assert_eq!(state.mask_width(), W::BYTES);
        let objects = state.objects();
        let n = objects.len();
        let all = if n == 64 { u64::MAX } else { (1u64 << n) - 1 };
        // Mask blocks are looked up on first use: most tests fail on a ground
        // literal or an empty candidate set after reading few of them.
        let mut blocks: [&'a [u8]; MAX_SYMS] = [&[]; MAX_SYMS];
        let block = |blocks: &mut [&'a [u8]; MAX_SYMS], k: u16| {
            let k = k as usize;
            if blocks[k].is_empty() {
                let (s, arity) = self.syms[k];
                blocks[k] = state.masks(s, arity as usize);
            }
        };
        let mut loc = [NOT_LOCAL; MAX_SLOTS];
        let local = |o: ObjectId| state.local_index(o).map_or(NOT_LOCAL, |i| i as u8);
        for &v in &self.bound {
            loc[v as usize] = local(b[v as usize]);
        }
        for (k, &c) in self.consts.iter().enumerate() {
            loc[self.num_vars + k] = local(c);
        }
        let obj = |slot: Slot, b: &[ObjectId]| -> ObjectId {
            let s = slot as usize;
            if s < self.num_vars {
                b[s]
            } else {
                self.consts[s - self.num_vars]
            }
        };
        for g in &self.ground {
            let holds = match *g {
                Ground::Nullary { symbol, neg } => state.contains(symbol, &[]) != neg,
                Ground::Unary { sym, a, neg } => {
                    let i = loc[a as usize];
                    let listed = i != NOT_LOCAL && {
                        block(&mut blocks, sym);
                        W::load(blocks[sym as usize], 0) >> i & 1 == 1
                    };
                    listed != neg
                }
                Ground::Binary { sym, a, b: c, neg } => {
                    let (i, j) = (loc[a as usize], loc[c as usize]);
                    let listed = i != NOT_LOCAL && j != NOT_LOCAL && {
                        block(&mut blocks, sym);
                        W::load(blocks[sym as usize], 2 + i as usize) >> j & 1 == 1
                    };
                    listed != neg
                }
                Ground::Distinct { a, b: c } => obj(a, b) != obj(c, b),
                Ground::False => false,
            };
            if !holds {
                return true;
            }
        }
        let mut stat = [0u64; MAX_LEVELS];
        for (k, lev) in self.levels.iter().enumerate() {
            let mut m = all;
            for src in &lev.statics {
                if let Some(sym) = src.sym() {
                    block(&mut blocks, sym);
                }
                m &= eval::<W>(src, &blocks, &loc, all, n);
                if m == 0 {
                    return true;
                }
            }
            stat[k] = m;
        }
        for k in 0..self.syms.len() {
            block(&mut blocks, k as u16);
        }
        let mut ctx = Ctx {
            blocks: &blocks,
            objects,
            loc: &mut loc,
            stat: &stat,
            all,
            n,
            width: PhantomData::<W>,
        };
        self.search(0, &mut ctx, b, f)
    }

    fn search<W: MaskWord>(
        &self,
        k: usize,
        ctx: &mut Ctx<'_, '_, W>,
        b: &mut [ObjectId],
        f: &mut dyn FnMut(&[ObjectId]) -> bool,
    ) -> bool {
        let Some(lev) = self.levels.get(k) else {
            return f(&b[..self.num_vars]);
        };
        let mut cand = ctx.stat[k];
        for src in &lev.dynamics {
            cand &= eval::<W>(src, ctx.blocks, ctx.loc, ctx.all, ctx.n);
            if cand == 0 {
                return true;
            }
        }
        let v = lev.var as usize;
        let mut go_on = true;
        while cand != 0 {
            let i = cand.trailing_zeros() as usize;
            cand &= cand - 1;
            ctx.loc[v] = i as u8;
            b[v] = ctx.objects[i];
            if !self.search(k + 1, ctx, b, f) {
                go_on = false;
                break;
            }
        }
        ctx.loc[v] = NOT_LOCAL;
        b[v] = ObjectId::NONE;
        go_on
    }
}

/// The mask of one factor.
#[inline(always)]
fn eval<W: MaskWord>(src: &Src, blocks: &[&[u8]], loc: &[u8], all: u64, n: usize) -> u64 {
    let flip = |m: u64, neg: bool| if neg { all & !m } else { m };
    match *src {
        Src::Unary { sym, neg } => flip(W::load(blocks[sym as usize], 0), neg),
        Src::Row { sym, other, neg } => {
            let i = loc[other as usize];
            let m = if i == NOT_LOCAL {
                0
            } else {
                W::load(blocks[sym as usize], 2 + i as usize)
            };
            flip(m, neg)
        }
        Src::Col { sym, other, neg } => {
            let i = loc[other as usize];
            let m = if i == NOT_LOCAL {
                0
            } else {
                W::load(blocks[sym as usize], 2 + n + i as usize)
            };
            flip(m, neg)
        }
        Src::Diag { sym, neg } => {
            let block = blocks[sym as usize];
            let mut m = 0;
            for i in 0..n {
                m |= (W::load(block, 2 + i) >> i & 1) << i;
            }
            flip(m, neg)
        }
        Src::Firsts { sym } => W::load(blocks[sym as usize], 0),
        Src::Seconds { sym } => W::load(blocks[sym as usize], 1),
        Src::Distinct { other } => {
            let i = loc[other as usize];
            if i == NOT_LOCAL { all } else { all & !(1 << i) }
        }
    }
}
