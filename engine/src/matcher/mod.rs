//! The θ-subsumption matcher: all substitutions that make a conjunction of
//! literals hold in an indexed state.
//!
//! A [`Query`] is compiled once from a conjunction (positive and negated
//! predicate literals, function comparisons, `=?`, `X != Y` constraints) and
//! the set of variables bound before matching (e.g. the action arguments of a
//! rule). Compilation orders the literals greedily by selectivity — literals
//! whose arguments are most bound first, ties broken by estimated table size —
//! and turns every literal whose variables are all bound at that point into a
//! filter, placed as early as possible. Matching is a depth-first backtracking
//! over that plan. Candidate tuples come from the state's indexes (a
//! binary-searched slice on the first bound argument), the binding is one
//! caller-owned slice, and nothing is allocated per candidate.

use crate::ids::{ObjectId, SymbolId, VarId};
use crate::literal::{Literal, Term};
use crate::state::StateView;
use crate::value::{Cmp, Value};
use crate::vocab::MAX_ARITY;
use smallvec::SmallVec;
use thiserror::Error;

mod bits;
use bits::BitPlan;

/// How negated literals with variables that no positive literal binds are read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum NegationMode {
    /// `-p(X, Y)` with `Y` unbound holds for each object `Y` of the state for
    /// which `p(X, Y)` is false (one solution per such object). The covering
    /// test of NID rules uses this mode.
    #[default]
    Existential,
    /// `-p(X, Y)` with `Y` unbound holds iff `p(X, Y)` is false for every `Y`
    /// (the variable stays unbound). Used by universal conjunctions and by
    /// ExplainExperiences' uniqueness check.
    Universal,
}

/// Errors compiling a query.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum QueryError {
    /// A variable id is not below the declared number of variables.
    #[error("variable {var} out of range (query has {num_vars} variables)")]
    VarOutOfRange {
        /// The variable.
        var: u32,
        /// The declared count.
        num_vars: usize,
    },
    /// Offsets are outcome literals; they cannot be matched.
    #[error("offset literals (`+=`) cannot appear in a query")]
    Offset,
}

/// The answer of [`Query::unique`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Unique {
    /// No substitution.
    None,
    /// Exactly one substitution (the binding slice holds it).
    One,
    /// Two or more substitutions.
    Many,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Arg {
    /// The argument must equal this object.
    Const(ObjectId),
    /// The argument must equal the current binding of the variable.
    Bound(u32),
    /// Bind the variable to the argument.
    Bind(u32),
    /// The variable was bound at an earlier position of the same literal.
    Same(u32),
}

#[derive(Clone, Debug)]
enum Step {
    /// Iterate over the tuples of a symbol that agree with the known arguments.
    Scan {
        symbol: SymbolId,
        args: SmallVec<[Arg; 3]>,
        /// For function literals used as generators.
        cmp: Option<(Cmp, Value)>,
    },
    /// The ground atom must (not) be listed.
    CheckPred {
        symbol: SymbolId,
        args: SmallVec<[Arg; 3]>,
        positive: bool,
    },
    /// The function value must compare as given (`None`: must be defined).
    CheckFunc {
        symbol: SymbolId,
        args: SmallVec<[Arg; 3]>,
        cmp: Option<(Cmp, Value)>,
    },
    /// Two terms must differ.
    CheckDistinct(Arg, Arg),
    /// No tuple may match the pattern (universal negation); `Same`/`Bind` of
    /// unbound variables act as wildcards that must agree with each other.
    NoneMatch {
        symbol: SymbolId,
        args: SmallVec<[Arg; 3]>,
    },
    /// Bind a variable to each object of the state in turn (existential
    /// negation / constraints over otherwise unbound variables).
    Enumerate(u32),
}

/// A compiled conjunctive query.
#[derive(Clone, Debug)]
pub struct Query {
    num_vars: usize,
    steps: Vec<Step>,
    bound: Vec<VarId>,
    /// Variables that the query binds (appear in some literal, not pre-bound,
    /// not universally quantified away).
    binds: Vec<VarId>,
    /// The bit-parallel plan, for states with object masks.
    bits: Option<Box<BitPlan>>,
}

/// Optional statistics used to order literals: the expected number of facts
/// of a symbol in a state.
pub trait SymbolStats {
    /// Expected number of facts of `symbol`.
    fn expected_count(&self, symbol: SymbolId) -> f64;
}

struct NoStats;
impl SymbolStats for NoStats {
    fn expected_count(&self, _: SymbolId) -> f64 {
        1.0
    }
}

impl<'a> SymbolStats for StateView<'a> {
    fn expected_count(&self, symbol: SymbolId) -> f64 {
        self.count(symbol) as f64
    }
}

impl Query {
    /// Compile a conjunction. `num_vars` bounds the variable ids; `bound` are
    /// the variables bound by the caller before matching.
    pub fn new(
        literals: &[Literal],
        num_vars: usize,
        bound: &[VarId],
        mode: NegationMode,
    ) -> Result<Query, QueryError> {
        Query::with_stats(literals, num_vars, bound, mode, &NoStats)
    }

    /// Like [`Query::new`], ordering literals with table-size statistics.
    pub fn with_stats(
        literals: &[Literal],
        num_vars: usize,
        bound: &[VarId],
        mode: NegationMode,
        stats: &dyn SymbolStats,
    ) -> Result<Query, QueryError> {
        for l in literals {
            if matches!(l, Literal::Offset { .. }) {
                return Err(QueryError::Offset);
            }
            for v in l.var_iter() {
                if v.index() >= num_vars {
                    return Err(QueryError::VarOutOfRange { var: v.0, num_vars });
                }
            }
        }
        for v in bound {
            if v.index() >= num_vars {
                return Err(QueryError::VarOutOfRange { var: v.0, num_vars });
            }
        }
        let mut is_bound = vec![false; num_vars];
        for v in bound {
            is_bound[v.index()] = true;
        }
        let mut done = vec![false; literals.len()];
        let mut steps = Vec::new();
        let mut binds = Vec::new();
        let all_bound = |l: &Literal, b: &[bool]| l.var_iter().all(|v| b[v.index()]);
        loop {
            // 1. Every literal that is fully bound becomes a filter, cheapest first.
            let mut filters: Vec<(u8, usize)> = Vec::new();
            for (i, l) in literals.iter().enumerate() {
                if !done[i] && all_bound(l, &is_bound) {
                    let rank = match l {
                        Literal::Distinct(..) => 0,
                        Literal::Pred { .. } => 1,
                        _ => 2,
                    };
                    filters.push((rank, i));
                }
            }
            filters.sort();
            for (_, i) in filters {
                done[i] = true;
                steps.push(filter_step(&literals[i], &is_bound));
            }
            // 2. The most selective positive literal with unbound variables.
            let mut best: Option<(i64, f64, usize)> = None;
            for (i, l) in literals.iter().enumerate() {
                if done[i] || !l.is_positive_pred() {
                    continue;
                }
                let atom = l.atom().expect("atom");
                let known = atom
                    .args
                    .iter()
                    .filter(|t| t.as_var().is_none_or(|v| is_bound[v.index()]))
                    .count() as i64;
                let size = stats.expected_count(atom.symbol);
                let better = match best {
                    None => true,
                    Some((k, s, _)) => known > k || (known == k && size < s),
                };
                if better {
                    best = Some((known, size, i));
                }
            }
            if let Some((_, _, i)) = best {
                done[i] = true;
                let atom = literals[i].atom().expect("atom");
                steps.push(Step::Scan {
                    symbol: atom.symbol,
                    args: scan_args(&atom.args, &mut is_bound, &mut binds),
                    cmp: None,
                });
                continue;
            }
            // 3. Function literals with unbound variables generate from the
            //    function's table.
            let mut progressed = false;
            for (i, l) in literals.iter().enumerate() {
                if done[i] {
                    continue;
                }
                let cmp = match l {
                    Literal::Cmp { cmp, value, .. } => Some((*cmp, *value)),
                    Literal::AnyValue { .. } => None,
                    _ => continue,
                };
                // `!=` on an undefined value is false like every comparison,
                // so generating from the table is exact for all comparisons.
                done[i] = true;
                let atom = l.atom().expect("atom");
                steps.push(Step::Scan {
                    symbol: atom.symbol,
                    args: scan_args(&atom.args, &mut is_bound, &mut binds),
                    cmp,
                });
                progressed = true;
                break;
            }
            if progressed {
                continue;
            }
            // 4. Negated literals and constraints over unbound variables.
            let pending: Vec<usize> = (0..literals.len()).filter(|&i| !done[i]).collect();
            if pending.is_empty() {
                break;
            }
            match mode {
                NegationMode::Existential => {
                    // Enumerate the first unbound variable; the loop then turns
                    // literals into filters as they become bound.
                    let v = literals[pending[0]]
                        .var_iter()
                        .find(|v| !is_bound[v.index()])
                        .expect("pending literal has an unbound variable");
                    is_bound[v.index()] = true;
                    binds.push(v);
                    steps.push(Step::Enumerate(v.0));
                }
                NegationMode::Universal => {
                    for i in pending {
                        done[i] = true;
                        let l = &literals[i];
                        match l {
                            Literal::Pred {
                                atom,
                                positive: false,
                            } => {
                                let mut local = is_bound.clone();
                                let mut ignored = Vec::new();
                                steps.push(Step::NoneMatch {
                                    symbol: atom.symbol,
                                    args: scan_args(&atom.args, &mut local, &mut ignored),
                                });
                            }
                            Literal::Distinct(..) => {
                                // ∀Y: X != Y is false whenever the state has an
                                // object; X != X never holds. Universal reading of
                                // an unbound inequality: it fails.
                                steps.push(Step::CheckDistinct(
                                    Arg::Const(ObjectId::NONE),
                                    Arg::Const(ObjectId::NONE),
                                ));
                            }
                            _ => unreachable!("only negations and constraints remain"),
                        }
                    }
                    break;
                }
            }
        }
        let bits = BitPlan::compile(literals, num_vars, bound, mode, &binds).map(Box::new);
        Ok(Query {
            num_vars,
            steps,
            bound: bound.to_vec(),
            binds,
            bits,
        })
    }

    /// Number of variables (the length of the binding slice).
    pub fn num_vars(&self) -> usize {
        self.num_vars
    }

    /// The variables the caller binds before matching.
    pub fn bound_vars(&self) -> &[VarId] {
        &self.bound
    }

    /// The variables a solution binds, in binding order.
    pub fn binds(&self) -> &[VarId] {
        &self.binds
    }

    /// A fresh binding slice with every variable unbound.
    pub fn new_binding(&self) -> Vec<ObjectId> {
        vec![ObjectId::NONE; self.num_vars]
    }

    /// Call `f` with every solution (the complete binding slice); `f` returns
    /// `false` to stop. Returns `false` if stopped early. `binding` must hold the
    /// pre-bound variables; it is restored before returning.
    #[inline]
    pub fn for_each(
        &self,
        state: StateView<'_>,
        binding: &mut [ObjectId],
        mut f: impl FnMut(&[ObjectId]) -> bool,
    ) -> bool {
        debug_assert!(binding.len() >= self.num_vars);
        debug_assert!(
            self.bound
                .iter()
                .all(|v| binding[v.index()] != ObjectId::NONE)
        );
        if let Some(p) = &self.bits
            && state.mask_width() > 0
        {
            return p.run(&state, binding, &mut f);
        }
        self.run(0, &state, binding, &mut f)
    }

    /// [`Query::for_each`] on the general plan only.
    #[cfg(test)]
    fn for_each_general(
        &self,
        state: StateView<'_>,
        binding: &mut [ObjectId],
        mut f: impl FnMut(&[ObjectId]) -> bool,
    ) -> bool {
        self.run(0, &state, binding, &mut f)
    }

    /// The number of solutions, counting at most to `cap`.
    #[inline]
    pub fn count(&self, state: StateView<'_>, binding: &mut [ObjectId], cap: usize) -> usize {
        if cap == 0 {
            return 0;
        }
        let mut n = 0;
        self.for_each(state, binding, |_| {
            n += 1;
            n < cap
        });
        n
    }

    /// Does some solution exist?
    #[inline]
    pub fn exists(&self, state: StateView<'_>, binding: &mut [ObjectId]) -> bool {
        self.count(state, binding, 1) == 1
    }

    /// Zero, exactly one or several solutions, stopping at the second. On
    /// [`Unique::One`], `out` receives the solution.
    #[inline]
    pub fn unique(
        &self,
        state: StateView<'_>,
        binding: &mut [ObjectId],
        out: &mut [ObjectId],
    ) -> Unique {
        let mut n = 0;
        self.for_each(state, binding, |b| {
            n += 1;
            if n == 1 {
                out[..b.len()].copy_from_slice(b);
            }
            n < 2
        });
        match n {
            0 => Unique::None,
            1 => Unique::One,
            _ => Unique::Many,
        }
    }

    /// All solutions, as owned bindings (convenience; allocates).
    pub fn solutions(&self, state: StateView<'_>, binding: &mut [ObjectId]) -> Vec<Vec<ObjectId>> {
        let mut out = Vec::new();
        self.for_each(state, binding, |b| {
            out.push(b.to_vec());
            true
        });
        out
    }

    fn run(
        &self,
        mut step: usize,
        state: &StateView<'_>,
        b: &mut [ObjectId],
        f: &mut dyn FnMut(&[ObjectId]) -> bool,
    ) -> bool {
        // Filters do not branch: run them in a loop, recurse only at
        // generators.
        loop {
            let Some(s) = self.steps.get(step) else {
                return f(&b[..self.num_vars]);
            };
            match s {
                Step::CheckPred {
                    symbol,
                    args,
                    positive,
                } => {
                    let (key, n) = ground(args, b);
                    if state.contains(*symbol, &key[..n]) != *positive {
                        return true;
                    }
                }
                Step::CheckFunc { symbol, args, cmp } => {
                    let (key, n) = ground(args, b);
                    let ok = match (state.value(*symbol, &key[..n]), cmp) {
                        (None, _) => false,
                        (Some(_), None) => true,
                        (Some(v), Some((c, r))) => c.holds(v, *r),
                    };
                    if !ok {
                        return true;
                    }
                }
                Step::CheckDistinct(x, y) => {
                    if resolve(*x, b) == resolve(*y, b) {
                        return true;
                    }
                }
                Step::NoneMatch { symbol, args } => {
                    let t = state.tuples(*symbol, args.len());
                    let mut wild: SmallVec<[(u32, ObjectId); 3]> = SmallVec::new();
                    let any = (0..t.len()).any(|i| {
                        wild.clear();
                        let tup = t.get(i);
                        args.iter().zip(tup).all(|(a, &o)| match *a {
                            Arg::Const(c) => c == o,
                            Arg::Bound(v) => b[v as usize] == o,
                            Arg::Bind(v) => {
                                wild.push((v, o));
                                true
                            }
                            Arg::Same(v) => wild.iter().any(|&(w, p)| w == v && p == o),
                        })
                    });
                    if any {
                        return true;
                    }
                }
                Step::Enumerate(v) => {
                    for &o in state.objects() {
                        b[*v as usize] = o;
                        if !self.run(step + 1, state, b, f) {
                            b[*v as usize] = ObjectId::NONE;
                            return false;
                        }
                    }
                    b[*v as usize] = ObjectId::NONE;
                    return true;
                }
                Step::Scan { symbol, args, cmp } => {
                    let t = state.tuples(*symbol, args.len());
                    if t.is_empty() {
                        return true;
                    }
                    // Candidate tuples from the first known argument.
                    let known = args.iter().enumerate().find_map(|(p, a)| match *a {
                        Arg::Const(o) => Some((p, o)),
                        Arg::Bound(v) => Some((p, b[v as usize])),
                        _ => None,
                    });
                    match known {
                        Some((0, o)) => {
                            for i in t.with_first(o) {
                                if !self.try_tuple(step, state, b, f, &t, i, args, cmp) {
                                    return false;
                                }
                            }
                        }
                        Some((p, o)) => {
                            for &i in t.with_arg(p, o) {
                                if !self.try_tuple(step, state, b, f, &t, i as usize, args, cmp) {
                                    return false;
                                }
                            }
                        }
                        None => {
                            for i in 0..t.len() {
                                if !self.try_tuple(step, state, b, f, &t, i, args, cmp) {
                                    return false;
                                }
                            }
                        }
                    }
                    return true;
                }
            }
            step += 1;
        }
    }

    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn try_tuple(
        &self,
        step: usize,
        state: &StateView<'_>,
        b: &mut [ObjectId],
        f: &mut dyn FnMut(&[ObjectId]) -> bool,
        t: &crate::state::Tuples<'_>,
        i: usize,
        args: &[Arg],
        cmp: &Option<(Cmp, Value)>,
    ) -> bool {
        if let Some((c, r)) = cmp
            && !c.holds(t.value(i), *r)
        {
            return true;
        }
        let tup = t.get(i);
        for (a, &o) in args.iter().zip(tup) {
            let ok = match *a {
                Arg::Const(c) => c == o,
                Arg::Bound(v) | Arg::Same(v) => b[v as usize] == o,
                Arg::Bind(v) => {
                    b[v as usize] = o;
                    true
                }
            };
            if !ok {
                unbind(args, b);
                return true;
            }
        }
        let go_on = self.run(step + 1, state, b, f);
        unbind(args, b);
        go_on
    }
}

#[inline]
fn unbind(args: &[Arg], b: &mut [ObjectId]) {
    for a in args {
        if let Arg::Bind(v) = *a {
            b[v as usize] = ObjectId::NONE;
        }
    }
}

#[inline]
fn resolve(a: Arg, b: &[ObjectId]) -> ObjectId {
    match a {
        Arg::Const(o) => o,
        Arg::Bound(v) | Arg::Same(v) | Arg::Bind(v) => b[v as usize],
    }
}

/// The ground key of a fully bound literal, on the stack.
#[inline]
fn ground(args: &[Arg], b: &[ObjectId]) -> ([ObjectId; MAX_ARITY as usize], usize) {
    let mut key = [ObjectId::NONE; MAX_ARITY as usize];
    for (k, &a) in key.iter_mut().zip(args) {
        *k = resolve(a, b);
    }
    (key, args.len())
}

fn term_arg(t: Term, is_bound: &[bool]) -> Arg {
    match (t.as_var(), t.as_obj()) {
        (Some(v), _) => {
            debug_assert!(is_bound[v.index()]);
            Arg::Bound(v.0)
        }
        (_, Some(o)) => Arg::Const(o),
        _ => unreachable!(),
    }
}

fn scan_args(terms: &[Term], is_bound: &mut [bool], binds: &mut Vec<VarId>) -> SmallVec<[Arg; 3]> {
    let mut out = SmallVec::new();
    let mut fresh: SmallVec<[u32; 3]> = SmallVec::new();
    for &t in terms {
        out.push(match (t.as_var(), t.as_obj()) {
            (Some(v), _) if is_bound[v.index()] => {
                if fresh.contains(&v.0) {
                    Arg::Same(v.0)
                } else {
                    Arg::Bound(v.0)
                }
            }
            (Some(v), _) => {
                is_bound[v.index()] = true;
                fresh.push(v.0);
                binds.push(v);
                Arg::Bind(v.0)
            }
            (_, Some(o)) => Arg::Const(o),
            _ => unreachable!(),
        });
    }
    out
}

fn filter_step(l: &Literal, is_bound: &[bool]) -> Step {
    let conv = |terms: &[Term]| -> SmallVec<[Arg; 3]> {
        terms.iter().map(|&t| term_arg(t, is_bound)).collect()
    };
    match l {
        Literal::Pred { atom, positive } => Step::CheckPred {
            symbol: atom.symbol,
            args: conv(&atom.args),
            positive: *positive,
        },
        Literal::Cmp { atom, cmp, value } => Step::CheckFunc {
            symbol: atom.symbol,
            args: conv(&atom.args),
            cmp: Some((*cmp, *value)),
        },
        Literal::AnyValue { atom } => Step::CheckFunc {
            symbol: atom.symbol,
            args: conv(&atom.args),
            cmp: None,
        },
        Literal::Distinct(x, y) => {
            Step::CheckDistinct(term_arg(*x, is_bound), term_arg(*y, is_bound))
        }
        Literal::Offset { .. } => unreachable!("rejected in Query::new"),
    }
}

#[cfg(test)]
mod tests;
