//! Derived predicates and functions, evaluated Datalog-style in dependency
//! order (algorithm.md §1.5).
//!
//! A [`Deriver`] is compiled once per [`Vocabulary`] and then turns the
//! primitive facts of a state into all its facts, primitive and derived.
//!
//! # Schedule
//!
//! [`Vocabulary::strata`] validates the dependency graph (cycles through
//! negation or aggregation are rejected). The deriver refines that order: the
//! derived symbols are split into strongly connected components of the
//! dependency graph, and every component gets a *level* one above the highest
//! level of the components it reads. All components of one level are
//! evaluated against one indexed state holding the facts of the symbols that
//! level reads (primitive facts or derived facts of lower levels) plus one
//! "carrier" fact per object of C (so that quantifiers range over exactly C);
//! one state is built per level. This is consistent with the strata: a
//! negative dependency always points to a lower level.
//!
//! A component that is recursive (a cycle of positive dependencies, or a
//! symbol reading itself) is evaluated **semi-naively** to a fixpoint: each
//! round only considers derivations that use at least one fact that was new
//! in the previous round (the new facts are stored under shadow symbol ids
//! `≥ num_symbols` in the round's state, and every recursive rule has one
//! precompiled query per recursive body literal, with that literal reading
//! the shadow symbol). Only Datalog clauses, existential conjunctions and
//! transitive closures may be recursive.
//!
//! # Semantics (C = the objects of the primitive facts)
//!
//! * **Conjunction, `Exists`**: every substitution of the body (the matcher in
//!   [`NegationMode::Existential`]: negated literals over otherwise unbound
//!   variables hold for each object of C that makes the atom false) yields
//!   `p(σ(0), …, σ(arity−1))`. libPRADA quirk, replicated: for **arity 2**, a
//!   substitution counts only if it maps all variables of the body and both
//!   own variables to pairwise distinct objects (so `aboveNotable(X,X)` never
//!   holds). Own variables that the body does not mention range over C.
//! * **Conjunction, `All`**: for every tuple of **pairwise distinct** objects
//!   of C, the symbol holds iff the body holds for every assignment (with
//!   repetition) of its free variables; this applies to free variables of
//!   positive, negated and comparison literals alike (for free variables that
//!   occur only in negated literals this is "the atom is false for all
//!   objects", as in libPRADA). If C is empty, a body with free variables
//!   holds vacuously (only the 0-ary case can arise).
//! * **Datalog clauses**: union of the clause bodies, free variables
//!   existential, no distinctness rule, negation only on lower strata. Every
//!   head variable must occur in a positive body literal (a positive predicate,
//!   a comparison or `=?`): range restriction.
//! * **Transitive closure** (arity 2): the edges are the listed facts of the
//!   base symbol; `tc(x,y)` for every `y` reachable from `x` by a path of
//!   length ≥ 1 (cycles give `tc(x,x)`). Computed by a breadth-first search per
//!   source object, or semi-naively when the closure is part of a recursive
//!   component.
//! * **Count**: for **every** tuple `t` of C^arity (repetition allowed,
//!   including value 0), the number of assignments of the free variables of
//!   the counted literal to objects of C that make it hold (the intended
//!   semantics; for arity-1 counts of one positive literal it agrees with
//!   libPRADA, which the tests check).
//! * **Sum / Avg / Max** (arity 0 only): over all listed facts of the base
//!   symbol (the defined groundings; a predicate contributes 1 per true atom).
//!   The sum of nothing is 0; avg and max of nothing are **undefined** (no
//!   fact). Avg is a real number.
//! * **Function difference** `d(X) <- f(X1) f(X2) restriction`: for every
//!   substitution σ of the restriction literals (existential),
//!   `d(σ(own)) = f(σ(X2)) − f(σ(X1))`, an undefined value counting as 0.
//!   If several substitutions give the same argument tuple, the first one (in
//!   the matcher's enumeration order) wins. The own variables and the
//!   variables of both function atoms must occur in the restriction. Any
//!   arity of `d` and `f` is supported (libPRADA: unary only).
//! * **Function reward** `r(args) <- value body`: for every tuple of C^arity
//!   (repetition allowed), `value` if some assignment of the free variables
//!   satisfies the body with the own variables fixed (existential, as for
//!   conjunctions, without the distinctness rule), else 0. With arity 0 this
//!   is libPRADA's "value if the base literals hold, else 0".
//! * **Function change** `c(args)` of a base function `f` of the same arity: for
//!   every argument tuple where `f` is defined in the current state,
//!   `f_now(args) − f_prev(args)` where the previous state (passed to
//!   [`Deriver::derive_with_previous`], as a complete state including derived
//!   facts) defines `f(args)`, and 0 otherwise — in particular 0 everywhere
//!   without a previous state ([`Deriver::derive`]).
//!
//! # Cost
//!
//! Every definition is compiled to matcher queries once, in [`Deriver::new`].
//! Per state, the deriver builds one indexed state per level, sorts only the
//! (small) output of each definition, and assembles the result by symbol id
//! without a global sort. Scratch buffers, including the pool of
//! intermediate states, are reused across calls on the same thread. On the
//! chain world with 10 boxes (closure, two counts, two conjunctions over
//! counts and 21 pair conjunctions; ≈ 300 facts out), one derivation takes
//! about 50 µs of CPU time on a loaded machine, about half of it in the
//! matcher. Definitions can ask for `|C|^arity` tuples or exponentially many
//! solutions; one derivation takes at most [`MAX_DERIVATION_WORK`] steps and
//! fails with [`StateError::TooLarge`] beyond.
//!
//! # Input facts
//!
//! Facts of derived symbols in the input are discarded and recomputed. Facts
//! of symbols declared after the deriver was built (ids the deriver does not
//! know) are passed through untouched but are invisible to derivation and do
//! not contribute objects to C; build the deriver from the complete
//! vocabulary.

use crate::ids::{ObjectId, SymbolId, VarId};
use crate::literal::{Atom, Fact, GroundAtom, Literal, Term};
use crate::matcher::{NegationMode, Query};
use crate::state::{StateError, StatePool, StateView, normalize_facts};
use crate::value::Value;
use crate::vocab::{Definition, Quantifier, SymbolKind, VocabError, Vocabulary};
use hashbrown::HashSet;
use smallvec::SmallVec;

/// Largest number of distinct variables (own plus free) a definition body may
/// use.
pub const MAX_DEFINITION_VARS: usize = 32;

/// Most steps one derivation ([`Deriver::derive`]) may take, summed over its
/// definitions: each argument tuple enumerated (`|C|^arity` of them for
/// counts, rewards and universal conjunctions) and each fact produced costs
/// one step plus one per argument, each matcher query run or solution
/// visited one step. A state that needs more (say a universal conjunction of
/// arity 8 over 30 objects) is rejected with [`StateError::TooLarge`]
/// instead of running for hours or exhausting memory. About two million:
/// far above the states of the reference's worlds (hundreds of facts), and
/// a few tenths of a second and 200 MB at most (measured on the fuzzers'
/// worst inputs).
pub const MAX_DERIVATION_WORK: u64 = 1 << 21;

/// The steps left to one derivation.
struct Budget {
    left: u64,
}

/// The derivation ran out of steps.
struct Exhausted;

impl Budget {
    /// Take `k` steps; `false` (and nothing left) if fewer remain.
    #[inline]
    fn spend(&mut self, k: u64) -> bool {
        match self.left.checked_sub(k) {
            Some(l) => {
                self.left = l;
                true
            }
            None => {
                self.left = 0;
                false
            }
        }
    }

    /// Take the steps of `n^k` tuples or facts of `width` arguments each.
    fn spend_facts(&mut self, n: usize, k: usize, width: usize) -> Result<(), Exhausted> {
        let t = u32::try_from(k)
            .ok()
            .and_then(|k| (n as u64).checked_pow(k))
            .and_then(|t| t.checked_mul(width as u64 + 1))
            .unwrap_or(u64::MAX);
        if self.spend(t) {
            Ok(())
        } else {
            Err(Exhausted)
        }
    }

    /// Take the steps of enumerating `C^k` (`n` objects).
    fn spend_tuples(&mut self, n: usize, k: usize) -> Result<(), Exhausted> {
        self.spend_facts(n, k, k)
    }
}

/// Computes the derived facts of a state from its primitive facts.
///
/// Built once per vocabulary by [`Deriver::new`], which validates and compiles
/// every definition (one matcher [`Query`] per body, per recursive literal and
/// per universally quantified literal); [`Deriver::derive`] then runs once per
/// state. See the [module documentation](self) for the exact semantics.
#[derive(Clone, Debug, Default)]
pub struct Deriver {
    /// Number of symbols of the vocabulary the deriver was built from; also
    /// the first shadow symbol id.
    num_symbols: usize,
    /// Arity of every symbol.
    arity: Vec<u32>,
    /// Is the symbol derived (input facts of it are dropped)?
    derived: Vec<bool>,
    /// The evaluation schedule: levels of independent units.
    levels: Vec<Level>,
    /// Does some definition use `function_change`?
    uses_previous: bool,
}

/// Units that only read symbols of lower levels, evaluated against one state.
#[derive(Clone, Debug, Default)]
struct Level {
    units: Vec<Unit>,
    /// The symbols the units read, ascending: the level's state holds only
    /// their facts (plus one carrier fact per object of C).
    reads: Vec<SymbolId>,
}

#[derive(Clone, Debug)]
enum Unit {
    /// A non-recursive symbol, evaluated once.
    Once(Eval),
    /// A recursive component, evaluated semi-naively.
    Fixpoint(Vec<Rule>),
}

#[derive(Clone, Debug)]
struct Eval {
    head: SymbolId,
    arity: usize,
    kind: Kind,
}

#[derive(Clone, Debug)]
enum Kind {
    /// Existential conjunctions and Datalog clauses.
    Rules(Vec<Rule>),
    /// Universal conjunction: one check per body literal (`∀ free: L1 ∧ … ∧ Lk`
    /// is `(∀ free: L1) ∧ … ∧ (∀ free: Lk)` over a non-empty domain), and
    /// whether the body has free variables at all (over an empty domain the
    /// body then holds vacuously).
    Universal {
        checks: Vec<(Query, Check)>,
        has_free: bool,
    },
    /// Transitive closure by breadth-first search.
    Closure { base: SymbolId },
    /// Count of the solutions per own-variable tuple.
    Count(Projected),
    /// `value` where the body holds, 0 elsewhere.
    Reward { value: Value, body: Projected },
    /// Sum, average or maximum over the listed facts of `base`.
    Aggregate {
        base: SymbolId,
        base_arity: usize,
        op: AggOp,
    },
    /// Function difference.
    Difference {
        query: Query,
        first: Atom,
        second: Atom,
    },
    /// Function change.
    Change { base: SymbolId },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum AggOp {
    Sum,
    Avg,
    Max,
}

/// How one literal of a universal conjunction is checked once the own
/// variables are bound.
#[derive(Clone, Copy, Debug)]
enum Check {
    /// The query is the positive atom of a negated literal: it must have no
    /// solution.
    NoneHolds,
    /// The literal must hold for all `|C|^free` assignments of its `free`
    /// free variables: the query must have exactly that many solutions.
    AllHold { free: u32 },
}

/// A body query whose solutions are grouped by the own variables it binds.
#[derive(Clone, Debug)]
struct Projected {
    query: Query,
    /// The own variables the body mentions, ascending.
    own: SmallVec<[usize; 4]>,
}

/// One rule `head(0..arity) :- body`.
#[derive(Clone, Debug)]
struct Rule {
    head: SymbolId,
    arity: usize,
    /// The full body.
    query: Query,
    /// Own variables the body does not bind: they range over C.
    unbound_own: SmallVec<[usize; 2]>,
    /// In a recursive component: one query per body literal on a symbol of
    /// the component, reading that literal from the shadow (delta) symbol.
    deltas: Vec<Query>,
}

impl Deriver {
    /// Prepare the derivation of every derived symbol of `vocab`: check the
    /// definitions (known symbols, arities, literal kinds matching the
    /// symbols' ranges, range restriction of Datalog clauses, stratification)
    /// and compile them.
    pub fn new(vocab: &Vocabulary) -> Result<Deriver, VocabError> {
        let n = vocab.num_symbols();
        let arity: Vec<u32> = vocab.symbols().map(|(_, s)| s.arity).collect();
        let derived: Vec<bool> = vocab
            .symbols()
            .map(|(_, s)| s.kind == SymbolKind::Derived)
            .collect();
        // Rejects missing definitions, unknown dependency ids and cycles
        // through negation or aggregation.
        vocab.strata()?;

        // Dependency graph between derived symbols.
        let mut deps: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (id, s) in vocab.symbols() {
            if let Some(def) = s.definition.as_ref().filter(|_| derived[id.index()]) {
                let mut d: Vec<usize> = def
                    .dependencies()
                    .into_iter()
                    .map(|(q, _)| q.index())
                    .filter(|&q| q < n && derived[q])
                    .collect();
                d.sort_unstable();
                d.dedup();
                deps[id.index()] = d;
            }
        }
        let nodes: Vec<usize> = (0..n).filter(|&i| derived[i]).collect();
        let components = tarjan(n, &nodes, &deps);

        let mut comp_of = vec![usize::MAX; n];
        for (c, members) in components.iter().enumerate() {
            for &p in members {
                comp_of[p] = c;
            }
        }
        let mut level_of = vec![0usize; components.len()];
        let mut levels: Vec<Level> = Vec::new();
        let mut uses_previous = false;
        for (c, members) in components.iter().enumerate() {
            // Tarjan emits components after everything they depend on.
            let level = members
                .iter()
                .flat_map(|&p| deps[p].iter())
                .filter(|&&q| comp_of[q] != c)
                .map(|&q| level_of[comp_of[q]] + 1)
                .max()
                .unwrap_or(0);
            level_of[c] = level;
            let recursive = members.len() > 1 || deps[members[0]].contains(&members[0]);
            let unit = if recursive {
                let scc: Vec<SymbolId> = members.iter().map(|&p| SymbolId::from(p)).collect();
                Unit::Fixpoint(compile_recursive(vocab, &scc)?)
            } else {
                let head = SymbolId::from(members[0]);
                let eval = compile_once(vocab, head)?;
                uses_previous |= matches!(eval.kind, Kind::Change { .. });
                Unit::Once(eval)
            };
            if levels.len() <= level {
                levels.resize_with(level + 1, Level::default);
            }
            let l = &mut levels[level];
            l.units.push(unit);
            for &p in members {
                if let Some(def) = vocab.symbol(SymbolId::from(p)).definition.as_ref() {
                    l.reads
                        .extend(def.dependencies().into_iter().map(|(q, _)| q));
                }
            }
        }
        for l in &mut levels {
            l.reads.sort_unstable();
            l.reads.dedup();
        }
        Ok(Deriver {
            num_symbols: n,
            arity,
            derived,
            levels,
            uses_previous,
        })
    }

    /// Does some definition (`function_change`) depend on the previous state?
    /// If so, use [`Deriver::derive_with_previous`] where a predecessor exists.
    pub fn needs_previous(&self) -> bool {
        self.uses_previous
    }

    /// Number of evaluation levels (indexed states built per derivation).
    pub fn num_levels(&self) -> usize {
        self.levels.len()
    }

    /// All facts (primitive and derived) of the state with these primitive
    /// facts, sorted and deduplicated. Facts of derived symbols in the input
    /// are discarded and recomputed. `function_change` symbols are 0 (no
    /// previous state).
    pub fn derive(
        &self,
        vocab: &Vocabulary,
        primitives: Vec<Fact>,
    ) -> Result<Vec<Fact>, StateError> {
        self.derive_with_previous(vocab, primitives, None)
    }

    /// Like [`Deriver::derive`], with the complete (derived) previous state of
    /// a transition for `function_change` symbols.
    pub fn derive_with_previous(
        &self,
        vocab: &Vocabulary,
        mut facts: Vec<Fact>,
        previous: Option<StateView<'_>>,
    ) -> Result<Vec<Fact>, StateError> {
        debug_assert!(
            self.num_symbols == 0 || vocab.num_symbols() >= self.num_symbols,
            "deriver built from a different vocabulary"
        );
        let known = self.num_symbols;
        facts.retain(|f| {
            let s = f.atom.symbol.index();
            s >= known || !self.derived[s]
        });
        for f in &facts {
            let s = f.atom.symbol.index();
            if s < known && f.atom.args.len() != self.arity[s] as usize {
                return Err(StateError::ArityMismatch {
                    symbol: f.atom.symbol.0,
                    a: self.arity[s] as usize,
                    b: f.atom.args.len(),
                });
            }
        }
        // Inputs are usually normalized already (ExperienceSet::push).
        if !facts.windows(2).all(|w| w[0].atom < w[1].atom) {
            normalize_facts(&mut facts)?;
        }
        if self.levels.is_empty() {
            return Ok(facts);
        }
        let mut ws = WORKSPACE.with(|w| w.take()).unwrap_or_default();
        let result = self.run(vocab, &mut ws, facts, previous);
        ws.recycle();
        WORKSPACE.with(|w| w.set(Some(ws)));
        result
    }

    fn run(
        &self,
        vocab: &Vocabulary,
        ws: &mut Workspace,
        mut prims: Vec<Fact>,
        previous: Option<StateView<'_>>,
    ) -> Result<Vec<Fact>, StateError> {
        let known = self.num_symbols;
        // Facts of symbols the deriver does not know sort last; keep them out
        // of the intermediate states (their ids could collide with shadow ids).
        let split = prims.partition_point(|f| f.atom.symbol.index() < known);
        let unknown = prims.split_off(split);

        // C, as one carrier fact per object under an id above the shadow ids.
        let carrier = SymbolId::from(2 * known);
        let Workspace {
            pool,
            scratch,
            buf,
            objs,
            carriers,
            derived: out,
            span,
        } = ws;
        objs.extend(prims.iter().flat_map(|f| f.atom.args.iter().copied()));
        objs.sort_unstable();
        objs.dedup();
        carriers.extend(objs.iter().map(|&o| Fact::pred(carrier, [o])));
        // Derived facts: one sorted, deduplicated span per symbol.
        span.resize(known, (0, 0));
        let mut budget = Budget {
            left: MAX_DERIVATION_WORK,
        };
        let too_large = |s: SymbolId| StateError::TooLarge {
            symbol: vocab.symbol(s).name.clone(),
            limit: MAX_DERIVATION_WORK,
        };
        for level in &self.levels {
            buf.clear();
            for &s in &level.reads {
                buf.extend(self.facts_of(s, &prims, out, span).iter().map(copy_fact));
            }
            buf.extend(carriers.iter().map(copy_fact));
            let id = pool.push_sorted(buf)?;
            let view = pool.view(id);
            for unit in &level.units {
                let start = out.len();
                match unit {
                    Unit::Once(e) => {
                        e.eval(view, previous, scratch, &mut budget, out)
                            .map_err(|Exhausted| too_large(e.head))?;
                        sort_dedup_tail(out, start);
                        span[e.head.index()] = (start, out.len());
                    }
                    Unit::Fixpoint(rules) => {
                        eval_fixpoint(rules, known, buf, view, scratch, &mut budget, out)?
                            .map_err(|Exhausted| too_large(rules[0].head))?;
                        sort_dedup_tail(out, start);
                        let mut i = start;
                        while i < out.len() {
                            let s = out[i].atom.symbol;
                            let j = i + out[i..].partition_point(|f| f.atom.symbol == s);
                            span[s.index()] = (i, j);
                            i = j;
                        }
                    }
                }
            }
        }
        // Primitive and derived facts in symbol order, moved.
        let mut all = Vec::with_capacity(prims.len() + out.len() + unknown.len());
        let mut prims = prims.into_iter().peekable();
        for (s, &(a, b)) in span.iter().enumerate() {
            if self.derived[s] {
                all.extend(
                    out[a..b]
                        .iter_mut()
                        .map(|f| std::mem::replace(f, placeholder())),
                );
            } else {
                while let Some(f) = prims.next_if(|f| f.atom.symbol.index() == s) {
                    all.push(f);
                }
            }
        }
        all.extend(unknown);
        Ok(all)
    }

    /// The facts of a symbol: its primitive facts, or its derived span.
    fn facts_of<'a>(
        &self,
        s: SymbolId,
        prims: &'a [Fact],
        out: &'a [Fact],
        span: &[(usize, usize)],
    ) -> &'a [Fact] {
        if self.derived[s.index()] {
            let (a, b) = span[s.index()];
            &out[a..b]
        } else {
            let lo = prims.partition_point(|f| f.atom.symbol < s);
            let hi = lo + prims[lo..].partition_point(|f| f.atom.symbol == s);
            &prims[lo..hi]
        }
    }
}

thread_local! {
    /// Buffers reused across derivations on one thread.
    static WORKSPACE: std::cell::Cell<Option<Workspace>> = const { std::cell::Cell::new(None) };
}

/// Buffers of one derivation, reused by the next one on the same thread.
#[derive(Default)]
struct Workspace {
    /// The intermediate states (one per level); replaced when large.
    pool: StatePool,
    scratch: Scratch,
    buf: Vec<Fact>,
    objs: Vec<ObjectId>,
    carriers: Vec<Fact>,
    /// Derived facts of the derivation, one sorted span per symbol.
    derived: Vec<Fact>,
    /// Per symbol, the range of its facts in `derived`.
    span: Vec<(usize, usize)>,
}

impl Workspace {
    /// Clear for the next derivation (keeping capacities).
    fn recycle(&mut self) {
        if self.pool.heap_bytes() > 1 << 22 {
            self.pool = StatePool::new();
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
fn placeholder() -> Fact {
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
fn copy_fact(f: &Fact) -> Fact {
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
fn sort_dedup_tail(v: &mut Vec<Fact>, start: usize) {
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
struct Scratch {
    binding: Vec<ObjectId>,
    candidates: Vec<Fact>,
}

impl Scratch {
    fn binding(&mut self, q: &Query) -> &mut [ObjectId] {
        self.binding.clear();
        self.binding.resize(q.num_vars(), ObjectId::NONE);
        &mut self.binding
    }
}

// ---------------------------------------------------------------------------
// Compilation.

fn bad(vocab: &Vocabulary, head: SymbolId, reason: impl Into<String>) -> VocabError {
    VocabError::BadDefinition {
        name: vocab.symbol(head).name.clone(),
        reason: reason.into(),
    }
}

/// Bit mask of the variables of some literals.
fn var_mask(lits: &[Literal]) -> u64 {
    let mut m = 0u64;
    for l in lits {
        for v in l.vars() {
            m |= 1 << v.0;
        }
    }
    m
}

fn check_atom(
    vocab: &Vocabulary,
    head: SymbolId,
    atom: &Atom,
    function: bool,
) -> Result<(), VocabError> {
    if atom.symbol.index() >= vocab.num_symbols() {
        return Err(bad(
            vocab,
            head,
            format!("unknown symbol id {}", atom.symbol.0),
        ));
    }
    let s = vocab.symbol(atom.symbol);
    if s.arity as usize != atom.args.len() {
        return Err(bad(
            vocab,
            head,
            format!(
                "`{}` has arity {} but is used with {} argument(s)",
                s.name,
                s.arity,
                atom.args.len()
            ),
        ));
    }
    if s.kind == SymbolKind::Action {
        return Err(bad(
            vocab,
            head,
            format!("`{}` is an action symbol", s.name),
        ));
    }
    if function && !s.is_function() {
        return Err(bad(
            vocab,
            head,
            format!(
                "`{}` is a predicate; compare it with a positive or negated literal",
                s.name
            ),
        ));
    }
    if !function && s.is_function() {
        return Err(bad(
            vocab,
            head,
            format!(
                "`{}` is a function; use a comparison such as `{}(..)=v`",
                s.name, s.name
            ),
        ));
    }
    for t in &atom.args {
        if let Some(v) = t.as_var()
            && v.index() >= MAX_DEFINITION_VARS
        {
            return Err(bad(
                vocab,
                head,
                format!(
                    "variable {} out of range (at most {MAX_DEFINITION_VARS} variables)",
                    v.0
                ),
            ));
        }
    }
    Ok(())
}

/// Check the literals of a body; returns the number of variables (at least
/// the head's arity).
fn check_body(vocab: &Vocabulary, head: SymbolId, lits: &[Literal]) -> Result<usize, VocabError> {
    for l in lits {
        match l {
            Literal::Pred { atom, .. } => check_atom(vocab, head, atom, false)?,
            Literal::Cmp { atom, .. } | Literal::AnyValue { atom } => {
                check_atom(vocab, head, atom, true)?
            }
            Literal::Offset { .. } => {
                return Err(bad(
                    vocab,
                    head,
                    "offset literals (`+=`) cannot appear in a definition",
                ));
            }
            Literal::Distinct(a, b) => {
                for t in [a, b] {
                    if t.as_var().is_some_and(|v| v.index() >= MAX_DEFINITION_VARS) {
                        return Err(bad(vocab, head, "variable out of range"));
                    }
                }
            }
        }
    }
    let arity = vocab.symbol(head).arity as usize;
    let m = var_mask(lits);
    Ok(arity.max(64 - m.leading_zeros() as usize))
}

fn query(
    vocab: &Vocabulary,
    head: SymbolId,
    lits: &[Literal],
    nv: usize,
    bound: &[VarId],
) -> Result<Query, VocabError> {
    Query::new(lits, nv, bound, NegationMode::Existential)
        .map_err(|e| bad(vocab, head, e.to_string()))
}

fn require_range(vocab: &Vocabulary, head: SymbolId, binary: bool) -> Result<(), VocabError> {
    let s = vocab.symbol(head);
    if binary && s.is_function() {
        return Err(bad(
            vocab,
            head,
            format!(
                "a {} defines a predicate; the range must be binary",
                s.definition.as_ref().map_or("definition", |d| d.keyword())
            ),
        ));
    }
    if !binary && !s.is_function() {
        return Err(bad(
            vocab,
            head,
            format!(
                "a {} defines a function; the range must not be binary",
                s.definition.as_ref().map_or("definition", |d| d.keyword())
            ),
        ));
    }
    Ok(())
}

fn check_base(vocab: &Vocabulary, head: SymbolId, base: SymbolId) -> Result<(), VocabError> {
    if base.index() >= vocab.num_symbols() {
        return Err(bad(
            vocab,
            head,
            format!("unknown base symbol id {}", base.0),
        ));
    }
    if vocab.symbol(base).kind == SymbolKind::Action {
        return Err(bad(
            vocab,
            head,
            format!("base `{}` is an action symbol", vocab.symbol(base).name),
        ));
    }
    Ok(())
}

fn pos2(s: SymbolId, a: u32, b: u32) -> Literal {
    Literal::pos(Atom::new(s, [Term::var(VarId(a)), Term::var(VarId(b))]))
}

/// The bodies (one per rule) of a conjunction-like definition, with the
/// arity-2 distinctness literals added for existential conjunctions.
fn rule_bodies(vocab: &Vocabulary, head: SymbolId) -> Result<Vec<Vec<Literal>>, VocabError> {
    let sym = vocab.symbol(head);
    let arity = sym.arity as usize;
    match sym.definition.as_ref() {
        Some(Definition::Conjunction {
            quantifier: Quantifier::Exists,
            body,
        }) => {
            require_range(vocab, head, true)?;
            check_body(vocab, head, body)?;
            let mut body = body.clone();
            if arity == 2 {
                let m = var_mask(&body) | 0b11;
                let vars: Vec<u32> = (0..64).filter(|i| m & (1u64 << i) != 0).collect();
                for (i, &a) in vars.iter().enumerate() {
                    for &b in &vars[i + 1..] {
                        body.push(Literal::Distinct(Term::var(VarId(a)), Term::var(VarId(b))));
                    }
                }
            }
            Ok(vec![body])
        }
        Some(Definition::Clauses(clauses)) => {
            require_range(vocab, head, true)?;
            for (k, c) in clauses.iter().enumerate() {
                check_body(vocab, head, c)?;
                let positive: Vec<Literal> = c
                    .iter()
                    .filter(|l| {
                        l.is_positive_pred()
                            || matches!(l, Literal::Cmp { .. } | Literal::AnyValue { .. })
                    })
                    .cloned()
                    .collect();
                let m = var_mask(&positive);
                if let Some(v) = (0..arity).find(|&v| m & (1 << v) == 0) {
                    return Err(bad(
                        vocab,
                        head,
                        format!(
                            "clause {} is not range-restricted: head variable {} occurs in no positive body literal",
                            k + 1,
                            var_name(v)
                        ),
                    ));
                }
            }
            Ok(clauses.clone())
        }
        Some(Definition::TransClosure { base }) => {
            require_range(vocab, head, true)?;
            check_closure(vocab, head, *base)?;
            if vocab.symbol(*base).is_function() {
                return Err(bad(
                    vocab,
                    head,
                    "a recursive transitive closure needs a binary base predicate",
                ));
            }
            Ok(vec![
                vec![pos2(*base, 0, 1)],
                vec![pos2(head, 0, 2), pos2(*base, 2, 1)],
            ])
        }
        Some(d) => Err(bad(
            vocab,
            head,
            format!(
                "a {} cannot be defined recursively (only existential conjunctions, Datalog clauses and transitive closures can)",
                d.keyword()
            ),
        )),
        None => Err(bad(vocab, head, "derived symbol without definition")),
    }
}

fn var_name(v: usize) -> String {
    const NAMES: [&str; 6] = ["X", "Y", "Z", "V", "W", "U"];
    NAMES
        .get(v)
        .map_or_else(|| v.to_string(), |s| s.to_string())
}

fn check_closure(vocab: &Vocabulary, head: SymbolId, base: SymbolId) -> Result<(), VocabError> {
    check_base(vocab, head, base)?;
    if vocab.symbol(head).arity != 2 || vocab.symbol(base).arity != 2 {
        return Err(bad(
            vocab,
            head,
            "a transitive closure and its base must have arity 2",
        ));
    }
    Ok(())
}

/// Compile a rule; `scc` are the symbols of its recursive component (empty if
/// not recursive), whose literals get delta queries over shadow ids.
fn compile_rule(
    vocab: &Vocabulary,
    head: SymbolId,
    body: &[Literal],
    scc: &[SymbolId],
) -> Result<Rule, VocabError> {
    let arity = vocab.symbol(head).arity as usize;
    let nv = check_body(vocab, head, body)?;
    let q = query(vocab, head, body, nv, &[])?;
    let m = var_mask(body);
    let unbound_own = (0..arity).filter(|&v| m & (1 << v) == 0).collect();
    let shadow_base = vocab.num_symbols() as u32;
    let mut deltas = Vec::new();
    for (i, l) in body.iter().enumerate() {
        let Some(atom) = l.atom() else { continue };
        if !scc.contains(&atom.symbol) {
            continue;
        }
        if !l.is_positive_pred() {
            return Err(bad(
                vocab,
                head,
                format!(
                    "recursive reference to `{}` must be a positive literal",
                    vocab.symbol(atom.symbol).name
                ),
            ));
        }
        let mut lits = Vec::with_capacity(body.len());
        lits.push(Literal::pos(Atom {
            symbol: SymbolId(shadow_base + atom.symbol.0),
            args: atom.args.clone(),
        }));
        lits.extend(
            body.iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, l)| l.clone()),
        );
        deltas.push(query(vocab, head, &lits, nv, &[])?);
    }
    Ok(Rule {
        head,
        arity,
        query: q,
        unbound_own,
        deltas,
    })
}

fn compile_recursive(vocab: &Vocabulary, scc: &[SymbolId]) -> Result<Vec<Rule>, VocabError> {
    let mut rules = Vec::new();
    for &head in scc {
        for body in rule_bodies(vocab, head)? {
            rules.push(compile_rule(vocab, head, &body, scc)?);
        }
    }
    Ok(rules)
}

fn projected(
    vocab: &Vocabulary,
    head: SymbolId,
    body: &[Literal],
) -> Result<Projected, VocabError> {
    let arity = vocab.symbol(head).arity as usize;
    let nv = check_body(vocab, head, body)?;
    let m = var_mask(body);
    Ok(Projected {
        query: query(vocab, head, body, nv, &[])?,
        own: (0..arity).filter(|&v| m & (1 << v) != 0).collect(),
    })
}

fn compile_once(vocab: &Vocabulary, head: SymbolId) -> Result<Eval, VocabError> {
    let sym = vocab.symbol(head);
    let arity = sym.arity as usize;
    let def = sym
        .definition
        .as_ref()
        .ok_or_else(|| bad(vocab, head, "derived symbol without definition"))?;
    let kind = match def {
        Definition::Conjunction {
            quantifier: Quantifier::Exists,
            ..
        }
        | Definition::Clauses(_) => {
            let rules = rule_bodies(vocab, head)?
                .iter()
                .map(|b| compile_rule(vocab, head, b, &[]))
                .collect::<Result<_, _>>()?;
            Kind::Rules(rules)
        }
        Definition::Conjunction {
            quantifier: Quantifier::All,
            body,
        } => {
            require_range(vocab, head, true)?;
            let nv = check_body(vocab, head, body)?;
            let own: Vec<VarId> = (0..arity as u32).map(VarId).collect();
            let mut checks = Vec::with_capacity(body.len());
            for l in body {
                let (lit, check) = match l {
                    Literal::Pred {
                        atom,
                        positive: false,
                    } => (Literal::pos(atom.clone()), Check::NoneHolds),
                    other => {
                        let m = var_mask(std::slice::from_ref(other)) >> arity;
                        (
                            other.clone(),
                            Check::AllHold {
                                free: m.count_ones(),
                            },
                        )
                    }
                };
                checks.push((
                    query(vocab, head, std::slice::from_ref(&lit), nv, &own)?,
                    check,
                ));
            }
            Kind::Universal {
                checks,
                has_free: var_mask(body) >> arity != 0,
            }
        }
        Definition::TransClosure { base } => {
            require_range(vocab, head, true)?;
            check_closure(vocab, head, *base)?;
            Kind::Closure { base: *base }
        }
        Definition::Count { body } => {
            require_range(vocab, head, false)?;
            Kind::Count(projected(vocab, head, std::slice::from_ref(body))?)
        }
        Definition::Sum { base } | Definition::Avg { base } | Definition::Max { base } => {
            require_range(vocab, head, false)?;
            check_base(vocab, head, *base)?;
            if arity != 0 {
                return Err(bad(
                    vocab,
                    head,
                    format!("a {} must have arity 0", def.keyword()),
                ));
            }
            let op = match def {
                Definition::Sum { .. } => AggOp::Sum,
                Definition::Avg { .. } => AggOp::Avg,
                _ => AggOp::Max,
            };
            Kind::Aggregate {
                base: *base,
                base_arity: vocab.symbol(*base).arity as usize,
                op,
            }
        }
        Definition::FunctionDifference {
            first,
            second,
            restriction,
        } => {
            require_range(vocab, head, false)?;
            check_atom(vocab, head, first, true)?;
            check_atom(vocab, head, second, true)?;
            let mut all = restriction.clone();
            all.push(Literal::AnyValue {
                atom: first.clone(),
            });
            all.push(Literal::AnyValue {
                atom: second.clone(),
            });
            let nv = check_body(vocab, head, &all)?;
            let m = var_mask(restriction);
            let needed = var_mask(&all[restriction.len()..]) | ((1u64 << arity) - 1);
            if needed & !m != 0 {
                let v = (needed & !m).trailing_zeros() as usize;
                return Err(bad(
                    vocab,
                    head,
                    format!(
                        "variable {} is not bound by the restriction literals",
                        var_name(v)
                    ),
                ));
            }
            Kind::Difference {
                query: query(vocab, head, restriction, nv, &[])?,
                first: first.clone(),
                second: second.clone(),
            }
        }
        Definition::FunctionReward { value, body } => {
            require_range(vocab, head, false)?;
            Kind::Reward {
                value: *value,
                body: projected(vocab, head, body)?,
            }
        }
        Definition::FunctionChange { base } => {
            require_range(vocab, head, false)?;
            check_base(vocab, head, *base)?;
            let b = vocab.symbol(*base);
            if !b.is_function() || b.arity as usize != arity {
                return Err(bad(
                    vocab,
                    head,
                    format!("the base of a function_change must be a function of arity {arity}"),
                ));
            }
            Kind::Change { base: *base }
        }
    };
    Ok(Eval { head, arity, kind })
}

/// Strongly connected components (Tarjan), each emitted after all components
/// it has edges to.
fn tarjan(n: usize, nodes: &[usize], edges: &[Vec<usize>]) -> Vec<Vec<usize>> {
    struct T<'a> {
        edges: &'a [Vec<usize>],
        index: Vec<usize>,
        low: Vec<usize>,
        on_stack: Vec<bool>,
        stack: Vec<usize>,
        next: usize,
        out: Vec<Vec<usize>>,
    }
    fn visit(t: &mut T<'_>, v: usize) {
        t.index[v] = t.next;
        t.low[v] = t.next;
        t.next += 1;
        t.stack.push(v);
        t.on_stack[v] = true;
        for &w in &t.edges[v] {
            if t.index[w] == usize::MAX {
                visit(t, w);
                t.low[v] = t.low[v].min(t.low[w]);
            } else if t.on_stack[w] {
                t.low[v] = t.low[v].min(t.index[w]);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on_stack[w] = false;
                comp.push(w);
                if w == v {
                    break;
                }
            }
            comp.sort_unstable();
            t.out.push(comp);
        }
    }
    let mut t = T {
        edges,
        index: vec![usize::MAX; n],
        low: vec![0; n],
        on_stack: vec![false; n],
        stack: Vec::new(),
        next: 0,
        out: Vec::new(),
    };
    for &v in nodes {
        if t.index[v] == usize::MAX {
            visit(&mut t, v);
        }
    }
    t.out
}

// ---------------------------------------------------------------------------
// Evaluation.

/// Call `f` with every tuple of `k` indices into `0..n` in lexicographic
/// order (only pairwise distinct ones if `distinct`), until it returns
/// `false`.
fn for_each_tuple(n: usize, k: usize, distinct: bool, mut f: impl FnMut(&[usize]) -> bool) {
    if k == 0 {
        f(&[]);
        return;
    }
    if n == 0 || (distinct && k > n) {
        return;
    }
    let mut idx: SmallVec<[usize; 8]> = SmallVec::from_elem(0, k);
    loop {
        if (!distinct || idx.iter().enumerate().all(|(i, a)| !idx[..i].contains(a))) && !f(&idx) {
            return;
        }
        let mut i = k;
        loop {
            if i == 0 {
                return;
            }
            i -= 1;
            idx[i] += 1;
            if idx[i] < n {
                break;
            }
            idx[i] = 0;
        }
    }
}

/// Position of an object in the sorted object list of a state.
#[inline]
fn position(objs: &[ObjectId], o: ObjectId) -> Option<usize> {
    objs.binary_search(&o).ok()
}

/// Dense index of the own variables `own` of a solution (`None` if an object
/// is not in C, which cannot happen for solutions of state queries).
#[inline]
fn dense_index(objs: &[ObjectId], own: &[usize], b: &[ObjectId]) -> Option<usize> {
    let mut idx = 0;
    for &v in own {
        idx = idx * objs.len() + position(objs, b[v])?;
    }
    Some(idx)
}

fn ground(p: &[Term], b: &[ObjectId]) -> SmallVec<[ObjectId; 4]> {
    p.iter()
        .map(|t| match t.as_var() {
            Some(v) => b[v.index()],
            None => t.as_obj().unwrap_or(ObjectId::NONE),
        })
        .collect()
}

fn run_rule(
    rule: &Rule,
    q: &Query,
    view: StateView<'_>,
    binding: &mut [ObjectId],
    budget: &mut Budget,
    out: &mut Vec<Fact>,
) -> Result<(), Exhausted> {
    let objs = view.objects();
    let (head, arity) = (rule.head, rule.arity);
    let mut result = Ok(());
    q.for_each(view, binding, |b| {
        // One step for the solution, and the facts it gives.
        if budget
            .spend_facts(objs.len(), rule.unbound_own.len(), arity)
            .is_err()
            || !budget.spend(1)
        {
            result = Err(Exhausted);
            return false;
        }
        if rule.unbound_own.is_empty() {
            out.push(Fact::pred(head, b[..arity].iter().copied()));
        } else {
            let mut args: SmallVec<[ObjectId; 3]> = b[..arity].iter().copied().collect();
            for_each_tuple(objs.len(), rule.unbound_own.len(), false, |t| {
                for (&v, &i) in rule.unbound_own.iter().zip(t) {
                    args[v] = objs[i];
                }
                out.push(Fact::pred(head, args.iter().copied()));
                true
            });
        }
        true
    });
    result
}

impl Eval {
    /// Evaluate into `out`, within `budget`.
    fn eval(
        &self,
        view: StateView<'_>,
        previous: Option<StateView<'_>>,
        scratch: &mut Scratch,
        budget: &mut Budget,
        out: &mut Vec<Fact>,
    ) -> Result<(), Exhausted> {
        let objs = view.objects();
        let n = objs.len();
        let head = self.head;
        // Set when the budget runs out inside a matcher callback.
        let mut over = false;
        match &self.kind {
            Kind::Rules(rules) => {
                for r in rules {
                    run_rule(r, &r.query, view, scratch.binding(&r.query), budget, out)?;
                }
            }
            Kind::Universal { checks, has_free } => {
                if n == 0 && *has_free {
                    // ∀ over no objects: only the 0-ary symbol exists, and it holds.
                    if self.arity == 0 {
                        out.push(Fact::pred(head, []));
                    }
                    return Ok(());
                }
                budget.spend_tuples(n, self.arity)?;
                let nv = checks.first().map_or(self.arity, |(q, _)| q.num_vars());
                scratch.binding.clear();
                scratch.binding.resize(nv, ObjectId::NONE);
                let b = &mut scratch.binding;
                for_each_tuple(n, self.arity, true, |t| {
                    for (j, &i) in t.iter().enumerate() {
                        b[j] = objs[i];
                    }
                    // One step per check (a query).
                    over |= !budget.spend(checks.len() as u64);
                    let ok = !over
                        && checks.iter().all(|(q, c)| match *c {
                            Check::NoneHolds => !q.exists(view, b),
                            Check::AllHold { free } => {
                                let need = n.checked_pow(free).unwrap_or(usize::MAX);
                                // Counting up to `need` solutions.
                                over |= !budget.spend(need as u64);
                                !over && q.count(view, b, need.saturating_add(1)) == need
                            }
                        });
                    if ok {
                        out.push(Fact::pred(head, b[..t.len()].iter().copied()));
                    }
                    !over
                });
                if over {
                    return Err(Exhausted);
                }
            }
            Kind::Closure { base } => {
                let t = view.tuples(*base, 2);
                if t.is_empty() {
                    return Ok(());
                }
                let mut seen = vec![usize::MAX; n];
                let mut stack: Vec<ObjectId> = Vec::new();
                for (xi, &x) in objs.iter().enumerate() {
                    let first = t.with_first(x);
                    if first.is_empty() {
                        continue;
                    }
                    stack.clear();
                    stack.extend(first.map(|i| t.get(i)[1]));
                    while let Some(y) = stack.pop() {
                        // A step, and perhaps a fact of 2 arguments.
                        if !budget.spend(3) {
                            return Err(Exhausted);
                        }
                        let Some(yi) = position(objs, y) else {
                            continue;
                        };
                        if seen[yi] == xi {
                            continue;
                        }
                        seen[yi] = xi;
                        out.push(Fact::pred(head, [x, y]));
                        stack.extend(t.with_first(y).map(|i| t.get(i)[1]));
                    }
                }
            }
            Kind::Count(p) => {
                // Every tuple of C^arity gets a value; the own variables the
                // body mentions are among them.
                budget.spend_tuples(n, self.arity)?;
                let size = n.pow(p.own.len() as u32);
                let mut counts = vec![0u32; size];
                p.query.for_each(view, scratch.binding(&p.query), |b| {
                    if let Some(i) = dense_index(objs, &p.own, b) {
                        counts[i] += 1;
                    }
                    over |= !budget.spend(1);
                    !over
                });
                if over {
                    return Err(Exhausted);
                }
                emit_all(objs, self.arity, &p.own, head, out, |i| {
                    Value(counts[i] as f64)
                });
            }
            Kind::Reward { value, body } => {
                budget.spend_tuples(n, self.arity)?;
                let size = n.pow(body.own.len() as u32);
                let mut holds = vec![false; size];
                body.query
                    .for_each(view, scratch.binding(&body.query), |b| {
                        if let Some(i) = dense_index(objs, &body.own, b) {
                            holds[i] = true;
                        }
                        over |= !budget.spend(1);
                        !over
                    });
                if over {
                    return Err(Exhausted);
                }
                let value = *value;
                emit_all(objs, self.arity, &body.own, head, out, |i| {
                    if holds[i] { value } else { Value(0.0) }
                });
            }
            Kind::Aggregate {
                base,
                base_arity,
                op,
            } => {
                let t = view.tuples(*base, *base_arity);
                if !budget.spend(t.len() as u64) {
                    return Err(Exhausted);
                }
                let vals = (0..t.len()).map(|i| t.value(i).0);
                let v = match op {
                    AggOp::Sum => Some(vals.sum::<f64>()),
                    AggOp::Avg => (!t.is_empty()).then(|| vals.sum::<f64>() / t.len() as f64),
                    AggOp::Max => vals.reduce(f64::max),
                };
                if let Some(v) = v {
                    out.push(Fact::func(head, [], Value(v)));
                }
            }
            Kind::Difference {
                query,
                first,
                second,
            } => {
                let mut seen: HashSet<SmallVec<[ObjectId; 3]>> = HashSet::new();
                let arity = self.arity;
                query.for_each(view, scratch.binding(query), |b| {
                    // The solution, and perhaps a fact.
                    over |= !budget.spend(1) || budget.spend_facts(1, 1, arity).is_err();
                    if over {
                        return false;
                    }
                    let args: SmallVec<[ObjectId; 3]> = b[..arity].iter().copied().collect();
                    // The first substitution for an argument tuple wins.
                    if !seen.contains(&args) {
                        // Undefined values count as 0.
                        let f = |a: &Atom| {
                            view.value(a.symbol, &ground(&a.args, b))
                                .map_or(0.0, |v| v.0)
                        };
                        let d = f(second) - f(first);
                        out.push(Fact::func(head, args.iter().copied(), Value(d)));
                        seen.insert(args);
                    }
                    true
                });
                if over {
                    return Err(Exhausted);
                }
            }
            Kind::Change { base } => {
                let t = view.tuples(*base, self.arity);
                budget.spend_facts(t.len(), 1, self.arity)?;
                for i in 0..t.len() {
                    let args = t.get(i);
                    let v = match previous.and_then(|p| p.value(*base, args)) {
                        Some(p) => t.value(i).0 - p.0,
                        None => 0.0,
                    };
                    out.push(Fact::func(head, args.iter().copied(), Value(v)));
                }
            }
        }
        Ok(())
    }
}

/// Emit `head(t) = value(dense index of t's own components)` for every
/// `t ∈ C^arity`, in sorted order.
fn emit_all(
    objs: &[ObjectId],
    arity: usize,
    own: &[usize],
    head: SymbolId,
    out: &mut Vec<Fact>,
    value: impl Fn(usize) -> Value,
) {
    let n = objs.len();
    for_each_tuple(n, arity, false, |t| {
        let idx = own.iter().fold(0, |acc, &v| acc * n + t[v]);
        out.push(Fact::func(head, t.iter().map(|&i| objs[i]), value(idx)));
        true
    });
}

/// Evaluate a recursive component semi-naively on top of `base` (the sorted
/// facts of the level, indexed in `view`), within `budget` (the outer error
/// is one of building a round's state, the inner one running out of steps).
fn eval_fixpoint(
    rules: &[Rule],
    shadow_base: usize,
    base: &[Fact],
    view: StateView<'_>,
    scratch: &mut Scratch,
    budget: &mut Budget,
    out: &mut Vec<Fact>,
) -> Result<Result<(), Exhausted>, StateError> {
    let mut known: HashSet<GroundAtom> = HashSet::new();
    let mut total: Vec<Fact> = Vec::new();
    let mut cands = std::mem::take(&mut scratch.candidates);
    cands.clear();
    // Round 0: the rules that do not read the component.
    for r in rules.iter().filter(|r| r.deltas.is_empty()) {
        let b = scratch.binding(&r.query);
        if let Err(e) = run_rule(r, &r.query, view, b, budget, &mut cands) {
            return Ok(Err(e));
        }
    }
    let mut delta = take_new(&mut cands, &mut known, &mut total);
    while !delta.is_empty() {
        // Building the round's state.
        if !budget.spend((base.len() + total.len() + delta.len()) as u64) {
            return Ok(Err(Exhausted));
        }
        let mut facts: Vec<Fact> = Vec::with_capacity(base.len() + total.len() + delta.len());
        facts.extend_from_slice(base);
        facts.extend_from_slice(&total);
        facts.extend(delta.iter().map(|f| Fact {
            atom: GroundAtom {
                symbol: SymbolId::from(shadow_base + f.atom.symbol.index()),
                args: f.atom.args.clone(),
            },
            value: f.value,
        }));
        facts.sort_unstable();
        let mut pool = StatePool::new();
        let id = pool.push_sorted(&facts)?;
        let round = pool.view(id);
        for r in rules {
            for dq in &r.deltas {
                let b = scratch.binding(dq);
                if let Err(e) = run_rule(r, dq, round, b, budget, &mut cands) {
                    return Ok(Err(e));
                }
            }
        }
        delta = take_new(&mut cands, &mut known, &mut total);
    }
    scratch.candidates = cands;
    out.append(&mut total);
    Ok(Ok(()))
}

/// Move the candidates not derived before into `total`; returns them.
fn take_new(
    cands: &mut Vec<Fact>,
    known: &mut HashSet<GroundAtom>,
    total: &mut Vec<Fact>,
) -> Vec<Fact> {
    let mut new = Vec::new();
    for f in cands.drain(..) {
        if !known.contains(&f.atom) {
            known.insert(f.atom.clone());
            new.push(f);
        }
    }
    total.extend(new.iter().cloned());
    new
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::State;
    use crate::value::Cmp;
    use crate::vocab::Range;
    use hashbrown::HashMap;
    use proptest::prelude::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::collections::BTreeSet;

    // -----------------------------------------------------------------------
    // Helpers.

    fn v(i: u32) -> Term {
        Term::var(VarId(i))
    }
    fn atom(s: SymbolId, vars: &[u32]) -> Atom {
        Atom::new(s, vars.iter().map(|&i| v(i)))
    }
    fn pos(s: SymbolId, vars: &[u32]) -> Literal {
        Literal::pos(atom(s, vars))
    }
    fn neg(s: SymbolId, vars: &[u32]) -> Literal {
        Literal::neg(atom(s, vars))
    }
    fn cmp(s: SymbolId, vars: &[u32], c: Cmp, x: f64) -> Literal {
        Literal::Cmp {
            atom: atom(s, vars),
            cmp: c,
            value: Value(x),
        }
    }
    const X: u32 = 0;
    const Y: u32 = 1;
    const Z: u32 = 2;

    fn prim(voc: &mut Vocabulary, name: &str, arity: u32) -> SymbolId {
        voc.declare(name, arity, SymbolKind::Primitive, Range::Binary)
            .unwrap()
    }
    fn func(voc: &mut Vocabulary, name: &str, arity: u32) -> SymbolId {
        voc.declare(name, arity, SymbolKind::Primitive, Range::Integers)
            .unwrap()
    }
    fn derived(
        voc: &mut Vocabulary,
        name: &str,
        arity: u32,
        range: Range,
        def: Definition,
    ) -> SymbolId {
        let id = voc
            .declare(name, arity, SymbolKind::Derived, range)
            .unwrap();
        voc.set_definition(id, def);
        id
    }
    fn exists(body: Vec<Literal>) -> Definition {
        Definition::Conjunction {
            quantifier: Quantifier::Exists,
            body,
        }
    }
    fn all(body: Vec<Literal>) -> Definition {
        Definition::Conjunction {
            quantifier: Quantifier::All,
            body,
        }
    }

    /// Parse a libPRADA literal list (`on(65 60) size(60)=4 inhandNil()`),
    /// interning objects by name.
    fn parse(voc: &mut Vocabulary, line: &str) -> Vec<Fact> {
        let mut facts = Vec::new();
        let mut rest = line.trim();
        while !rest.is_empty() {
            let open = rest.find('(').expect("(");
            let close = rest.find(')').expect(")");
            let name = rest[..open].trim_matches(|c: char| c.is_whitespace() || c == ',');
            let sym = voc
                .lookup(name)
                .unwrap_or_else(|| panic!("unknown symbol {name}"));
            let args: Vec<ObjectId> = rest[open + 1..close]
                .split([' ', ','])
                .filter(|a| !a.is_empty())
                .map(|a| voc.intern_object(a))
                .collect();
            rest = &rest[close + 1..];
            let value = if let Some(r) = rest.strip_prefix('=') {
                let end = r.find(char::is_whitespace).unwrap_or(r.len());
                let x: f64 = r[..end].parse().unwrap();
                rest = &r[end..];
                Value(x)
            } else {
                Value(1.0)
            };
            facts.push(Fact {
                atom: GroundAtom::new(sym, args),
                value,
            });
            rest = rest.trim_start();
        }
        facts
    }

    fn show_fact(voc: &Vocabulary, f: &Fact) -> String {
        let s = voc.symbol(f.atom.symbol);
        let args: Vec<&str> = f.atom.args.iter().map(|&o| voc.object_name(o)).collect();
        if s.is_function() {
            format!("{}({})={}", s.name, args.join(" "), f.value)
        } else {
            format!("{}({})", s.name, args.join(" "))
        }
    }

    /// The facts of derived symbols, as text.
    fn derived_text(voc: &Vocabulary, facts: &[Fact]) -> BTreeSet<String> {
        facts
            .iter()
            .filter(|f| voc.symbol(f.atom.symbol).kind == SymbolKind::Derived)
            .map(|f| show_fact(voc, f))
            .collect()
    }

    fn set(items: &[&str]) -> BTreeSet<String> {
        items.iter().map(|s| s.to_string()).collect()
    }

    fn derive_text(voc: &mut Vocabulary, line: &str) -> BTreeSet<String> {
        let facts = parse(voc, line);
        let d = Deriver::new(voc).unwrap();
        let out = d.derive(voc, facts).unwrap();
        assert!(
            out.windows(2).all(|w| w[0].atom < w[1].atom),
            "sorted, deduplicated"
        );
        derived_text(voc, &out)
    }

    // -----------------------------------------------------------------------
    // Blocks world (test/relational_learn/symbols.dat).

    /// The actions and first primitives of the blocks and scale worlds, in
    /// their declaration order; returns `(table, on, inhand)`.
    fn blocks_prims(voc: &mut Vocabulary) -> (SymbolId, SymbolId, SymbolId) {
        voc.declare("grab", 1, SymbolKind::Action, Range::Binary)
            .unwrap();
        voc.declare("puton", 1, SymbolKind::Action, Range::Binary)
            .unwrap();
        let table = prim(voc, "table", 1);
        prim(voc, "block", 1);
        prim(voc, "ball", 1);
        let on = prim(voc, "on", 2);
        let inhand = prim(voc, "inhand", 1);
        (table, on, inhand)
    }

    /// The derived symbols the blocks and scale worlds share; returns
    /// `(clear, above, aboveNotable)`.
    fn blocks_derived(
        voc: &mut Vocabulary,
        (table, on, inhand): (SymbolId, SymbolId, SymbolId),
    ) -> (SymbolId, SymbolId, SymbolId) {
        // clear 1 conjunction binary <-- All Y -on(Y X)
        let clear = derived(voc, "clear", 1, Range::Binary, all(vec![neg(on, &[Y, X])]));
        // inhandNil 0 conjunction binary <-- All X -inhand(X)
        derived(
            voc,
            "inhandNil",
            0,
            Range::Binary,
            all(vec![neg(inhand, &[X])]),
        );
        // above 2 transclosure binary <-- + on
        let above = derived(
            voc,
            "above",
            2,
            Range::Binary,
            Definition::TransClosure { base: on },
        );
        // aboveNotable 2 conjunction binary <-- above(X Y) -table(Y)
        let an = derived(
            voc,
            "aboveNotable",
            2,
            Range::Binary,
            exists(vec![pos(above, &[X, Y]), neg(table, &[Y])]),
        );
        (clear, above, an)
    }

    /// `relational_learn/symbols.dat`, built by hand.
    fn blocks() -> Vocabulary {
        let mut voc = Vocabulary::new();
        let base = blocks_prims(&mut voc);
        prim(&mut voc, "upright", 1);
        prim(&mut voc, "out", 1);
        func(&mut voc, "size", 1);
        let (_, _, an) = blocks_derived(&mut voc, base);
        // height 1 count integers <-- Num Y aboveNotable(X Y)
        let height = derived(
            &mut voc,
            "height",
            1,
            Range::Integers,
            Definition::Count {
                body: pos(an, &[X, Y]),
            },
        );
        // sum_height 0 sum integers <-- Sum height
        derived(
            &mut voc,
            "sum_height",
            0,
            Range::Integers,
            Definition::Sum { base: height },
        );
        voc
    }

    /// `relational_learn/data.dat`, t=0 (with the derived literals the file lists).
    const BLOCKS_T0: &str = "table(60) block(65) block(66) block(67) block(68) block(69) block(70) size(60)=4 size(65)=3 size(66)=3 size(67)=3 size(68)=3 size(69)=3 size(70)=3 on(65 60) on(66 60) on(67 60) on(68 60) on(69 68) on(70 69) upright(60) upright(65) upright(66) upright(67) upright(68) upright(69) upright(70) clear(65) clear(66) clear(67) clear(70) inhandNil()";
    /// t=1: block 65 in hand.
    const BLOCKS_T1: &str = "table(60) block(65) block(66) block(67) block(68) block(69) block(70) size(60)=4 size(65)=3 size(66)=3 size(67)=3 size(68)=3 size(69)=3 size(70)=3 inhand(65) on(66 60) on(67 60) on(68 60) on(69 68) on(70 69) upright(60) upright(66) upright(67) upright(68) upright(69) upright(70) clear(65) clear(66) clear(67) clear(70)";

    #[test]
    fn blocks_world_first_state_by_hand() {
        let mut voc = blocks();
        let got = derive_text(&mut voc, BLOCKS_T0);
        let want = set(&[
            "clear(65)",
            "clear(66)",
            "clear(67)",
            "clear(70)",
            "inhandNil()",
            "above(65 60)",
            "above(66 60)",
            "above(67 60)",
            "above(68 60)",
            "above(69 68)",
            "above(69 60)",
            "above(70 69)",
            "above(70 68)",
            "above(70 60)",
            "aboveNotable(69 68)",
            "aboveNotable(70 69)",
            "aboveNotable(70 68)",
            "height(60)=0",
            "height(65)=0",
            "height(66)=0",
            "height(67)=0",
            "height(68)=0",
            "height(69)=1",
            "height(70)=2",
            "sum_height()=3",
        ]);
        assert_eq!(got, want);
        // The derived literals the data file lists for clear and inhandNil.
        let mut v2 = blocks();
        let facts = parse(&mut v2, BLOCKS_T0);
        let listed = derived_text(&v2, &facts);
        assert_eq!(
            listed,
            set(&[
                "clear(65)",
                "clear(66)",
                "clear(67)",
                "clear(70)",
                "inhandNil()"
            ])
        );
    }

    #[test]
    fn blocks_world_holding_a_block() {
        let mut voc = blocks();
        let got = derive_text(&mut voc, BLOCKS_T1);
        assert!(!got.contains("inhandNil()"));
        for c in ["clear(65)", "clear(66)", "clear(67)", "clear(70)"] {
            assert!(got.contains(c), "{c}");
        }
        assert!(!got.contains("clear(68)") && !got.contains("clear(60)"));
        assert!(got.contains("height(65)=0") && got.contains("height(70)=2"));
        assert!(got.contains("sum_height()=3"));
        assert!(!got.iter().any(|f| f.starts_with("above(65")));
    }

    #[test]
    fn arity_two_existential_conjunctions_never_relate_an_object_to_itself() {
        let mut voc = blocks();
        let on = voc.lookup("on").unwrap();
        // Free variables must be distinct from the arguments too.
        derived(
            &mut voc,
            "onOn",
            2,
            Range::Binary,
            exists(vec![pos(on, &[X, Z]), pos(on, &[Z, Y])]),
        );
        derived(
            &mut voc,
            "onThen",
            2,
            Range::Binary,
            exists(vec![pos(on, &[X, Y]), pos(on, &[Y, Z])]),
        );
        let dl = Definition::Clauses(vec![vec![pos(on, &[X, Z]), pos(on, &[Z, Y])]]);
        derived(&mut voc, "onOnDl", 2, Range::Binary, dl);
        // A cycle: above(a a) holds, aboveNotable(a a) must not.
        let got = derive_text(
            &mut voc,
            "block(1) block(2) block(3) on(1 2) on(2 1) on(2 3)",
        );
        for x in ["1", "2"] {
            assert!(got.contains(&format!("above({x} {x})")));
            assert!(!got.contains(&format!("aboveNotable({x} {x})")));
        }
        assert!(got.contains("aboveNotable(1 2)") && got.contains("aboveNotable(2 1)"));
        assert!(got.contains("aboveNotable(1 3)") && got.contains("aboveNotable(2 3)"));
        assert!(!got.iter().any(|f| f.starts_with("aboveNotable(3")));
        // onOn(X Y) <- on(X Z) on(Z Y): only 1 -> 2 -> 3 has X, Y, Z distinct.
        let on_on: Vec<_> = got.iter().filter(|f| f.starts_with("onOn(")).collect();
        assert_eq!(on_on, vec!["onOn(1 3)"]);
        // onThen(X Y) <- on(X Y) on(Y Z): (1 2) via Z = 3; (2 1) would need Z ∉ {2, 1}.
        let then: Vec<_> = got.iter().filter(|f| f.starts_with("onThen(")).collect();
        assert_eq!(then, vec!["onThen(1 2)"]);
        // The Datalog version has no distinctness rule.
        let dl: Vec<_> = got.iter().filter(|f| f.starts_with("onOnDl(")).collect();
        assert_eq!(dl, vec!["onOnDl(1 1)", "onOnDl(1 3)", "onOnDl(2 2)"]);
    }

    // -----------------------------------------------------------------------
    // Chain world (test/tasksensitive_example/symbols.dat).

    fn chain() -> Vocabulary {
        let mut voc = Vocabulary::new();
        for a in [
            "push_backward",
            "push_down",
            "push_forward",
            "push_left",
            "push_right",
            "push_up",
        ] {
            voc.declare(a, 1, SymbolKind::Action, Range::Binary)
                .unwrap();
        }
        voc.declare("doNothing", 0, SymbolKind::Action, Range::Binary)
            .unwrap();
        for p in ["prism", "rev", "rig", "undef", "uncert"] {
            prim(&mut voc, p, 2);
        }
        for p in ["box", "sphere", "small", "middle", "big"] {
            prim(&mut voc, p, 1);
        }
        let right_of = prim(&mut voc, "rightOf", 2);
        prim(&mut voc, "above", 2);
        prim(&mut voc, "infrontOf", 2);
        prim(&mut voc, "reward", 0);
        voc.declare(
            "color",
            1,
            SymbolKind::Primitive,
            Range::IntegerSet((0..=5).collect()),
        )
        .unwrap();
        prim(&mut voc, "neighbor", 2);
        // right 2 transclosure binary <-- + rightOf
        let right = derived(
            &mut voc,
            "right",
            2,
            Range::Binary,
            Definition::TransClosure { base: right_of },
        );
        // numLeft 1 count integers <-- Num Y right(Y X)
        derived(
            &mut voc,
            "numLeft",
            1,
            Range::Integers,
            Definition::Count {
                body: pos(right, &[Y, X]),
            },
        );
        // numRight 1 count integers <-- Num Y right(X Y)
        let nr = derived(
            &mut voc,
            "numRight",
            1,
            Range::Integers,
            Definition::Count {
                body: pos(right, &[X, Y]),
            },
        );
        // rightMost 1 conjunction binary <-- numRight(X)=0
        derived(
            &mut voc,
            "rightMost",
            1,
            Range::Binary,
            exists(vec![cmp(nr, &[X], Cmp::Eq, 0.0)]),
        );
        voc
    }

    #[test]
    fn chain_world_first_state() {
        let mut voc = chain();
        let got = derive_text(
            &mut voc,
            "rig(31 32) rig(32 31) rig(32 33) rig(33 32) middle(31) middle(32) big(33) rightOf(31 32) rightOf(32 33) neighbor(31 32) neighbor(32 33)",
        );
        let want = set(&[
            "right(31 32)",
            "right(31 33)",
            "right(32 33)",
            "numLeft(31)=0",
            "numLeft(32)=1",
            "numLeft(33)=2",
            "numRight(31)=2",
            "numRight(32)=1",
            "numRight(33)=0",
            "rightMost(33)",
        ]);
        assert_eq!(got, want);
        let d = Deriver::new(&voc).unwrap();
        // right; counts; rightMost reads a count of the same stratum.
        assert_eq!(d.num_levels(), 3);
    }

    // -----------------------------------------------------------------------
    // Scale world (test/relational_nonBinarySymbols/scaleSymbols.dat).

    fn scale() -> Vocabulary {
        let mut voc = Vocabulary::new();
        let base = blocks_prims(&mut voc);
        prim(&mut voc, "out", 1);
        voc.declare(
            "size",
            1,
            SymbolKind::Primitive,
            Range::IntegerSet(vec![1, 2, 3, 4]),
        )
        .unwrap();
        prim(&mut voc, "scale", 1);
        let pan = prim(&mut voc, "scalePan", 1);
        let part1 = prim(&mut voc, "scalePart1", 2);
        let part2 = prim(&mut voc, "scalePart2", 2);
        voc.declare(
            "scaleBalance",
            1,
            SymbolKind::Primitive,
            Range::IntegerSet(vec![1, 2, 3, 4, 5]),
        )
        .unwrap();
        let (clear, above, an) = blocks_derived(&mut voc, base);
        derived(
            &mut voc,
            "aboveScalePan",
            1,
            Range::Binary,
            exists(vec![pos(above, &[X, Y]), pos(pan, &[Y])]),
        );
        derived(
            &mut voc,
            "aboveScalePart1",
            2,
            Range::Binary,
            exists(vec![
                pos(above, &[X, Z]),
                pos(clear, &[X]),
                pos(part1, &[Z, Y]),
            ]),
        );
        derived(
            &mut voc,
            "aboveScalePart2",
            2,
            Range::Binary,
            exists(vec![
                pos(above, &[X, Z]),
                pos(clear, &[X]),
                pos(part2, &[Z, Y]),
            ]),
        );
        // numAbove 1 count integers <-- Num Y aboveNotable(Y X)
        let num_above = derived(
            &mut voc,
            "numAbove",
            1,
            Range::Integers,
            Definition::Count {
                body: pos(an, &[Y, X]),
            },
        );
        // scaleTowerDiff 1 function_difference integers <-- numAbove(Y) numAbove(Z) scalePart1(Y X) scalePart2(Z X)
        derived(
            &mut voc,
            "scaleTowerDiff",
            1,
            Range::Integers,
            Definition::FunctionDifference {
                first: atom(num_above, &[Y]),
                second: atom(num_above, &[Z]),
                restriction: vec![pos(part1, &[Y, X]), pos(part2, &[Z, X])],
            },
        );
        voc
    }

    #[test]
    fn scale_world_equals_the_reference_output() {
        let mut nonzero = 0;
        for line in [SCALE_LINE_1, SCALE_LINE_3, SCALE_LINE_9, SCALE_LINE_25] {
            let mut voc = scale();
            let facts = parse(&mut voc, line);
            let printed = derived_text(&voc, &facts);
            let d = Deriver::new(&voc).unwrap();
            // Derived literals in the input are discarded and recomputed.
            let out = d.derive(&voc, facts).unwrap();
            let got = derived_text(&voc, &out);
            assert_eq!(got, printed);
            nonzero += got
                .iter()
                .filter(|f| f.starts_with("scaleTowerDiff") && !f.ends_with("=0"))
                .count();
        }
        // Lines 9 and 25 have towers of different heights (−1 and −2).
        assert!(nonzero >= 2);
        let mut voc = scale();
        let got = derive_text(&mut voc, SCALE_LINE_25);
        assert!(got.contains("scaleTowerDiff(71)=-2"), "{got:?}");
    }

    #[test]
    fn function_difference_counts_undefined_as_zero_and_keeps_the_first_value() {
        let mut voc = Vocabulary::new();
        let f = func(&mut voc, "f", 1);
        let p = prim(&mut voc, "p", 2);
        let q = prim(&mut voc, "q", 2);
        derived(
            &mut voc,
            "d",
            1,
            Range::Integers,
            Definition::FunctionDifference {
                first: atom(f, &[Y]),
                second: atom(f, &[Z]),
                restriction: vec![pos(p, &[Y, X]), pos(q, &[Z, X])],
            },
        );
        // d(s) = f(b) - f(a) = 5 - 2; d(t) = f(c) - f(a) with f(c) undefined = -2;
        // d(u) has two substitutions (Z = a and Z = b): one value only.
        let got = derive_text(
            &mut voc,
            "f(a)=2 f(b)=5 p(a s) q(b s) p(a t) q(c t) p(a u) q(a u) q(b u)",
        );
        let ds: Vec<_> = got
            .iter()
            .filter(|x| x.starts_with("d("))
            .cloned()
            .collect();
        assert_eq!(ds.len(), 3, "{ds:?}");
        assert!(got.contains("d(s)=3") && got.contains("d(t)=-2"));
        assert!(got.contains("d(u)=0") || got.contains("d(u)=3"));
    }

    // -----------------------------------------------------------------------
    // Datalog clauses.

    /// `above` as Datalog and as a transitive closure of `on`, plus
    /// `covered`/`top` with negation over the recursive predicate.
    fn datalog() -> (Vocabulary, SymbolId, SymbolId) {
        let mut voc = Vocabulary::new();
        let block = prim(&mut voc, "block", 1);
        let on = prim(&mut voc, "on", 2);
        let tc = derived(
            &mut voc,
            "aboveTc",
            2,
            Range::Binary,
            Definition::TransClosure { base: on },
        );
        let above = voc
            .declare("above", 2, SymbolKind::Derived, Range::Binary)
            .unwrap();
        // above(X,Y) :- on(X,Y).  above(X,Y) :- on(X,Z), above(Z,Y).
        voc.set_definition(
            above,
            Definition::Clauses(vec![
                vec![pos(on, &[X, Y])],
                vec![pos(on, &[X, Z]), pos(above, &[Z, Y])],
            ]),
        );
        // covered(X) :- above(Y, X).  top(X) :- block(X), -covered(X).
        let covered = derived(
            &mut voc,
            "covered",
            1,
            Range::Binary,
            Definition::Clauses(vec![vec![pos(above, &[Y, X])]]),
        );
        derived(
            &mut voc,
            "top",
            1,
            Range::Binary,
            Definition::Clauses(vec![vec![pos(block, &[X]), neg(covered, &[X])]]),
        );
        // notAbove(X,Y) :- block(X), block(Y), -above(X,Y).
        derived(
            &mut voc,
            "notAbove",
            2,
            Range::Binary,
            Definition::Clauses(vec![vec![
                pos(block, &[X]),
                pos(block, &[Y]),
                neg(above, &[X, Y]),
            ]]),
        );
        (voc, tc, above)
    }

    #[test]
    fn datalog_above_equals_transclosure_and_negation_is_stratified() {
        let (mut voc, _, _) = datalog();
        let got = derive_text(
            &mut voc,
            "block(a) block(b) block(c) block(d) on(a b) on(b c) on(c t) on(d t)",
        );
        let above: BTreeSet<String> = got
            .iter()
            .filter_map(|f| f.strip_prefix("above("))
            .map(|s| s.to_string())
            .collect();
        let tc: BTreeSet<String> = got
            .iter()
            .filter_map(|f| f.strip_prefix("aboveTc("))
            .map(|s| s.to_string())
            .collect();
        assert_eq!(above, tc);
        assert_eq!(
            above,
            set(&["a b)", "a c)", "a t)", "b c)", "b t)", "c t)", "d t)"])
        );
        let tops: Vec<_> = got.iter().filter(|f| f.starts_with("top(")).collect();
        assert_eq!(tops, vec!["top(a)", "top(d)"]);
        assert!(got.contains("notAbove(c a)") && got.contains("notAbove(a a)"));
        assert!(!got.contains("notAbove(a c)"));
        let d = Deriver::new(&voc).unwrap();
        assert_eq!(d.num_levels(), 3);
    }

    #[test]
    fn mutual_recursion_and_recursive_conjunctions() {
        // even/odd path lengths over `e`, with a recursive existential
        // conjunction and a recursive transitive closure in one component.
        let mut voc = Vocabulary::new();
        let e = prim(&mut voc, "e", 2);
        let even = voc
            .declare("even", 2, SymbolKind::Derived, Range::Binary)
            .unwrap();
        let odd = voc
            .declare("odd", 2, SymbolKind::Derived, Range::Binary)
            .unwrap();
        let tc = voc
            .declare("tc", 2, SymbolKind::Derived, Range::Binary)
            .unwrap();
        voc.set_definition(
            odd,
            Definition::Clauses(vec![
                vec![pos(e, &[X, Y])],
                vec![pos(even, &[X, Z]), pos(e, &[Z, Y])],
            ]),
        );
        voc.set_definition(
            even,
            exists(vec![pos(odd, &[X, Z]), pos(tc, &[Z, Y]), pos(e, &[Z, Y])]),
        );
        voc.set_definition(tc, Definition::TransClosure { base: odd });
        let d = Deriver::new(&voc).unwrap();
        assert_eq!(d.num_levels(), 1);
        let mut v2 = voc.clone();
        let facts = parse(&mut v2, "e(1 2) e(2 3) e(3 4) e(4 1)");
        let got = derived_text(&v2, &d.derive(&v2, facts.clone()).unwrap());
        let want = naive_derive(&v2, &facts);
        assert_eq!(got, derived_text(&v2, &want));
        assert!(got.contains("odd(1 4)") && got.contains("even(1 3)") && got.contains("tc(1 1)"));
    }

    #[test]
    fn cycles_through_negation_or_aggregation_are_rejected() {
        let mut voc = Vocabulary::new();
        let a = prim(&mut voc, "a", 1);
        let p = voc
            .declare("p", 1, SymbolKind::Derived, Range::Binary)
            .unwrap();
        let q = voc
            .declare("q", 1, SymbolKind::Derived, Range::Binary)
            .unwrap();
        voc.set_definition(
            p,
            Definition::Clauses(vec![vec![pos(a, &[X]), neg(q, &[X])]]),
        );
        voc.set_definition(q, Definition::Clauses(vec![vec![pos(p, &[X])]]));
        let err = Deriver::new(&voc).unwrap_err();
        assert!(matches!(err, VocabError::NotStratifiable(_)), "{err:?}");
        assert!(err.to_string().contains("not stratifiable"), "{err}");
        // Through a count.
        let mut voc = Vocabulary::new();
        let a = prim(&mut voc, "a", 1);
        let p = voc
            .declare("p", 1, SymbolKind::Derived, Range::Binary)
            .unwrap();
        let c = voc
            .declare("c", 1, SymbolKind::Derived, Range::Integers)
            .unwrap();
        voc.set_definition(c, Definition::Count { body: pos(p, &[Y]) });
        voc.set_definition(
            p,
            Definition::Clauses(vec![vec![pos(a, &[X]), cmp(c, &[X], Cmp::Gt, 0.0)]]),
        );
        assert!(matches!(
            Deriver::new(&voc),
            Err(VocabError::NotStratifiable(_))
        ));
    }

    fn bad_reason(def: Definition, arity: u32, range: Range) -> String {
        let mut voc = Vocabulary::new();
        prim(&mut voc, "a", 1);
        prim(&mut voc, "e", 2);
        func(&mut voc, "w", 1);
        voc.declare("act", 1, SymbolKind::Action, Range::Binary)
            .unwrap();
        derived(&mut voc, "p", arity, range, def);
        match Deriver::new(&voc) {
            Err(VocabError::BadDefinition { name, reason }) => {
                assert_eq!(name, "p");
                reason
            }
            other => panic!("expected a bad definition, got {other:?}"),
        }
    }

    #[test]
    fn bad_definitions_are_errors() {
        let (a, e, w, act) = (SymbolId(0), SymbolId(1), SymbolId(2), SymbolId(3));
        let cl = |body: Vec<Literal>| Definition::Clauses(vec![body]);
        let r = bad_reason(cl(vec![pos(e, &[X])]), 1, Range::Binary);
        assert!(r.contains("arity 2"), "{r}");
        let r = bad_reason(cl(vec![pos(SymbolId(99), &[X])]), 1, Range::Binary);
        assert!(r.contains("unknown symbol"), "{r}");
        let r = bad_reason(cl(vec![pos(a, &[X]), neg(e, &[X, Y])]), 2, Range::Binary);
        assert!(r.contains("range-restricted") && r.contains('Y'), "{r}");
        let r = bad_reason(cl(vec![]), 1, Range::Binary);
        assert!(r.contains("range-restricted"), "{r}");
        let r = bad_reason(cl(vec![pos(w, &[X])]), 1, Range::Binary);
        assert!(r.contains("is a function"), "{r}");
        let r = bad_reason(exists(vec![cmp(a, &[X], Cmp::Eq, 1.0)]), 1, Range::Binary);
        assert!(r.contains("is a predicate"), "{r}");
        let r = bad_reason(exists(vec![pos(act, &[X])]), 1, Range::Binary);
        assert!(r.contains("action"), "{r}");
        let r = bad_reason(exists(vec![pos(a, &[X])]), 1, Range::Integers);
        assert!(r.contains("range"), "{r}");
        let r = bad_reason(Definition::Count { body: pos(a, &[X]) }, 1, Range::Binary);
        assert!(r.contains("range"), "{r}");
        let r = bad_reason(Definition::TransClosure { base: a }, 2, Range::Binary);
        assert!(r.contains("arity 2"), "{r}");
        let r = bad_reason(Definition::TransClosure { base: e }, 1, Range::Binary);
        assert!(r.contains("arity 2"), "{r}");
        let r = bad_reason(Definition::Sum { base: w }, 1, Range::Integers);
        assert!(r.contains("arity 0"), "{r}");
        let r = bad_reason(
            Definition::FunctionDifference {
                first: atom(w, &[Y]),
                second: atom(w, &[Z]),
                restriction: vec![pos(e, &[Y, X])],
            },
            1,
            Range::Integers,
        );
        assert!(r.contains("Z is not bound"), "{r}");
        let r = bad_reason(Definition::FunctionChange { base: e }, 1, Range::Integers);
        assert!(r.contains("function_change"), "{r}");
        let off = Literal::Offset {
            atom: atom(w, &[X]),
            delta: Value(1.0),
        };
        let r = bad_reason(exists(vec![off]), 1, Range::Binary);
        assert!(r.contains("offset"), "{r}");
        let r = bad_reason(exists(vec![pos(a, &[40])]), 1, Range::Binary);
        assert!(r.contains("out of range"), "{r}");
        // A function_change of itself is a positive cycle through a function.
        let mut voc = Vocabulary::new();
        let c = voc
            .declare("c", 1, SymbolKind::Derived, Range::Integers)
            .unwrap();
        voc.set_definition(c, Definition::FunctionChange { base: c });
        let err = Deriver::new(&voc).unwrap_err();
        assert!(
            err.to_string().contains("cannot be defined recursively"),
            "{err}"
        );
    }

    #[test]
    fn input_arity_mismatch_is_an_error() {
        let voc = blocks();
        let d = Deriver::new(&voc).unwrap();
        let on = voc.lookup("on").unwrap();
        let err = d
            .derive(&voc, vec![Fact::pred(on, [ObjectId(1)])])
            .unwrap_err();
        assert!(
            matches!(err, StateError::ArityMismatch { a: 2, b: 1, .. }),
            "{err:?}"
        );
    }

    // -----------------------------------------------------------------------
    // Aggregates, rewards, changes, 0-ary symbols.

    #[test]
    fn aggregates_rewards_changes_and_nullary_literals() {
        let mut voc = blocks();
        let size = voc.lookup("size").unwrap();
        let on = voc.lookup("on").unwrap();
        let block = voc.lookup("block").unwrap();
        let nil = voc.lookup("inhandNil").unwrap();
        let inhand = voc.lookup("inhand").unwrap();
        derived(
            &mut voc,
            "avgSize",
            0,
            Range::Reals,
            Definition::Avg { base: size },
        );
        derived(
            &mut voc,
            "maxSize",
            0,
            Range::Integers,
            Definition::Max { base: size },
        );
        derived(
            &mut voc,
            "sumSize",
            0,
            Range::Integers,
            Definition::Sum { base: size },
        );
        derived(
            &mut voc,
            "holding",
            0,
            Range::Integers,
            Definition::FunctionReward {
                value: Value(5.0),
                body: vec![pos(inhand, &[X])],
            },
        );
        derived(
            &mut voc,
            "stacked",
            1,
            Range::Integers,
            Definition::FunctionReward {
                value: Value(2.0),
                body: vec![pos(on, &[X, Y]), pos(block, &[Y])],
            },
        );
        derived(
            &mut voc,
            "sizeChange",
            1,
            Range::Integers,
            Definition::FunctionChange { base: size },
        );
        // A 0-ary derived literal in a body.
        derived(
            &mut voc,
            "free",
            1,
            Range::Binary,
            exists(vec![pos(block, &[X]), pos(nil, &[])]),
        );
        derived(
            &mut voc,
            "busy",
            0,
            Range::Binary,
            exists(vec![neg(nil, &[])]),
        );
        let d = Deriver::new(&voc).unwrap();
        assert!(d.needs_previous());

        let got = derive_text(
            &mut voc,
            "table(1) block(2) block(3) size(1)=4 size(2)=1 size(3)=2 on(2 1) on(3 2)",
        );
        for f in [
            "avgSize()=2.3333333333333335",
            "maxSize()=4",
            "sumSize()=7",
            "holding()=0",
            "stacked(1)=0",
            "stacked(2)=0",
            "stacked(3)=2",
            "sizeChange(1)=0",
            "sizeChange(2)=0",
            "free(2)",
            "free(3)",
        ] {
            assert!(got.contains(f), "{f} missing from {got:?}");
        }
        assert!(!got.contains("busy()"));
        let got = derive_text(&mut voc, "block(2) inhand(2)");
        assert!(
            got.contains("holding()=5") && got.contains("busy()") && got.contains("sumSize()=0")
        );
        assert!(!got.iter().any(|f| f.starts_with("avgSize")
            || f.starts_with("maxSize")
            || f.starts_with("free")));
        // With a previous state: post − pre where both are defined, else 0.
        let mut v2 = voc.clone();
        let prev_facts = parse(&mut v2, "size(1)=4 size(2)=3");
        let prev = State::new(d.derive(&v2, prev_facts).unwrap()).unwrap();
        let facts = parse(&mut v2, "size(1)=1 size(2)=3 size(3)=2");
        let out = d
            .derive_with_previous(&v2, facts, Some(prev.view()))
            .unwrap();
        let got = derived_text(&v2, &out);
        for f in ["sizeChange(1)=-3", "sizeChange(2)=0", "sizeChange(3)=0"] {
            assert!(got.contains(f), "{f} missing from {got:?}");
        }
        // Empty states.
        let out = d.derive(&voc, Vec::new()).unwrap();
        let got = derived_text(&voc, &out);
        assert!(
            got.contains("inhandNil()")
                && got.contains("sum_height()=0")
                && got.contains("holding()=0")
        );
    }

    #[test]
    fn universal_conjunctions_quantify_positive_free_variables_too() {
        let mut voc = Vocabulary::new();
        let a = prim(&mut voc, "a", 1);
        let e = prim(&mut voc, "e", 2);
        let w = func(&mut voc, "w", 1);
        // everyone(X) <- All Y: e(X Y); small(X, Y) <- All: -e(X Y) w(Z) < 3.
        derived(
            &mut voc,
            "everyone",
            1,
            Range::Binary,
            all(vec![pos(e, &[X, Y])]),
        );
        derived(
            &mut voc,
            "apart",
            2,
            Range::Binary,
            all(vec![neg(e, &[X, Y]), cmp(w, &[Z], Cmp::Lt, 3.0)]),
        );
        derived(&mut voc, "allA", 0, Range::Binary, all(vec![pos(a, &[X])]));
        let got = derive_text(&mut voc, "a(1) a(2) e(1 1) e(1 2) e(2 1) w(1)=0 w(2)=2");
        assert!(got.contains("everyone(1)") && !got.contains("everyone(2)"));
        // Pairwise distinct arguments only; e(2 2) is absent but (2 2) is not a tuple.
        assert!(!got.iter().any(|f| f.starts_with("apart(")), "{got:?}");
        assert!(got.contains("allA()"));
        let got = derive_text(&mut voc, "a(1) a(2) e(1 1) w(1)=0 w(2)=2");
        assert!(got.contains("apart(1 2)") && got.contains("apart(2 1)"));
        let got = derive_text(&mut voc, "a(1) e(1 2) w(1)=0 w(2)=2");
        assert!(!got.contains("allA()"));
        let got = derive_text(&mut voc, "a(1) e(2 2) w(1)=0 w(2)=7");
        assert!(
            !got.iter().any(|f| f.starts_with("apart(")),
            "w(2)=7 violates w(Z)<3"
        );
    }

    // -----------------------------------------------------------------------
    // Counts: parity with libPRADA for arity 1.

    /// libPRADA's count (reason::derive_count): listed literals of the base
    /// symbol whose argument at the own variable's position equals t.
    fn ref_count(state: &[(u32, u32)], t: u32, own_pos: usize) -> usize {
        state
            .iter()
            .filter(|&&(a, b)| if own_pos == 0 { a == t } else { b == t })
            .count()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn arity_one_counts_agree_with_libprada(edges in prop::collection::vec((0u32..6, 0u32..6), 0..20)) {
            let mut voc = Vocabulary::new();
            let r = prim(&mut voc, "r", 2);
            let left = derived(&mut voc, "numLeft", 1, Range::Integers, Definition::Count { body: pos(r, &[Y, X]) });
            let right = derived(&mut voc, "numRight", 1, Range::Integers, Definition::Count { body: pos(r, &[X, Y]) });
            let d = Deriver::new(&voc).unwrap();
            let facts: Vec<Fact> = edges.iter().map(|&(a, b)| Fact::pred(r, [ObjectId(a), ObjectId(b)])).collect();
            let mut uniq = edges.clone();
            uniq.sort();
            uniq.dedup();
            let out = d.derive(&voc, facts).unwrap();
            let state = State::new(out).unwrap();
            let view = state.view();
            for &o in view.objects() {
                prop_assert_eq!(view.value(left, &[o]), Some(Value(ref_count(&uniq, o.0, 1) as f64)));
                prop_assert_eq!(view.value(right, &[o]), Some(Value(ref_count(&uniq, o.0, 0) as f64)));
            }
            prop_assert_eq!(view.count(left), view.objects().len());
        }

        #[test]
        fn datalog_closure_equals_transclosure(edges in prop::collection::vec((0u32..8, 0u32..8), 0..24)) {
            let (voc, tc, above) = datalog();
            let on = voc.lookup("on").unwrap();
            let d = Deriver::new(&voc).unwrap();
            let facts: Vec<Fact> = edges.iter().map(|&(a, b)| Fact::pred(on, [ObjectId(a), ObjectId(b)])).collect();
            let out = d.derive(&voc, facts).unwrap();
            let of = |s: SymbolId| -> Vec<_> { out.iter().filter(|f| f.atom.symbol == s).map(|f| f.atom.args.clone()).collect() };
            prop_assert_eq!(of(tc), of(above));
        }
    }

    // -----------------------------------------------------------------------
    // Differential test against a naive fixpoint.

    type Db = HashMap<GroundAtom, Value>;

    fn obj(t: Term, b: &[ObjectId]) -> ObjectId {
        match t.as_var() {
            Some(v) => b[v.index()],
            None => t.as_obj().unwrap(),
        }
    }

    fn holds(l: &Literal, b: &[ObjectId], db: &Db) -> bool {
        let g = |a: &Atom| GroundAtom::new(a.symbol, a.args.iter().map(|&t| obj(t, b)));
        match l {
            Literal::Pred { atom, positive } => db.contains_key(&g(atom)) == *positive,
            Literal::Cmp { atom, cmp, value } => {
                db.get(&g(atom)).is_some_and(|x| cmp.holds(*x, *value))
            }
            Literal::AnyValue { atom } => db.contains_key(&g(atom)),
            Literal::Distinct(x, y) => obj(*x, b) != obj(*y, b),
            Literal::Offset { .. } => unreachable!(),
        }
    }

    /// Every assignment of `vars` to `objs` (the rest of `b` untouched).
    fn assign(
        vars: &[usize],
        objs: &[ObjectId],
        b: &mut [ObjectId],
        f: &mut dyn FnMut(&[ObjectId]),
    ) {
        match vars.split_first() {
            None => f(b),
            Some((&v, rest)) => {
                for &o in objs {
                    b[v] = o;
                    assign(rest, objs, b, f);
                }
            }
        }
    }

    fn vars_of(lits: &[Literal]) -> BTreeSet<usize> {
        lits.iter()
            .flat_map(|l| l.vars())
            .map(|v| v.index())
            .collect()
    }

    fn distinct(xs: &[ObjectId]) -> bool {
        xs.iter().enumerate().all(|(i, x)| !xs[..i].contains(x))
    }

    /// The extension of one derived symbol, straight from the definitions.
    fn naive_symbol(
        voc: &Vocabulary,
        s: SymbolId,
        db: &Db,
        objs: &[ObjectId],
    ) -> BTreeSet<(GroundAtom, Value)> {
        let sym = voc.symbol(s);
        let arity = sym.arity as usize;
        let own: BTreeSet<usize> = (0..arity).collect();
        let mut out = BTreeSet::new();
        let mut b = vec![ObjectId::NONE; MAX_DEFINITION_VARS];
        let head = |b: &[ObjectId]| GroundAtom::new(s, b[..arity].iter().copied());
        let one = Value(1.0);
        match sym.definition.as_ref().unwrap() {
            Definition::Conjunction {
                quantifier: Quantifier::Exists,
                body,
            } => {
                let vs: Vec<usize> = vars_of(body).union(&own).copied().collect();
                assign(&vs, objs, &mut b, &mut |b| {
                    let d: Vec<ObjectId> = vs.iter().map(|&v| b[v]).collect();
                    if (arity != 2 || distinct(&d)) && body.iter().all(|l| holds(l, b, db)) {
                        out.insert((head(b), one));
                    }
                });
            }
            Definition::Clauses(clauses) => {
                for c in clauses {
                    let vs: Vec<usize> = vars_of(c).union(&own).copied().collect();
                    assign(&vs, objs, &mut b, &mut |b| {
                        if c.iter().all(|l| holds(l, b, db)) {
                            out.insert((head(b), one));
                        }
                    });
                }
            }
            Definition::Conjunction {
                quantifier: Quantifier::All,
                body,
            } => {
                let own_v: Vec<usize> = own.iter().copied().collect();
                let free: Vec<usize> = vars_of(body).difference(&own).copied().collect();
                assign(&own_v, objs, &mut b, &mut |b| {
                    if !distinct(&b[..arity]) {
                        return;
                    }
                    let mut ok = true;
                    let mut bb = b.to_vec();
                    assign(&free, objs, &mut bb, &mut |bb| {
                        ok &= body.iter().all(|l| holds(l, bb, db))
                    });
                    if ok {
                        out.insert((head(b), one));
                    }
                });
            }
            Definition::TransClosure { base } => {
                let edges: BTreeSet<(ObjectId, ObjectId)> = db
                    .keys()
                    .filter(|a| a.symbol == *base)
                    .map(|a| (a.args[0], a.args[1]))
                    .collect();
                let mut r = edges.clone();
                loop {
                    let more: Vec<_> = r
                        .iter()
                        .flat_map(|&(x, y)| {
                            edges
                                .iter()
                                .filter(move |e| e.0 == y)
                                .map(move |e| (x, e.1))
                        })
                        .filter(|p| !r.contains(p))
                        .collect();
                    if more.is_empty() {
                        break;
                    }
                    r.extend(more);
                }
                for (x, y) in r {
                    out.insert((GroundAtom::new(s, [x, y]), one));
                }
            }
            Definition::Count { body } => {
                let own_v: Vec<usize> = own.iter().copied().collect();
                let body = std::slice::from_ref(body);
                let free: Vec<usize> = vars_of(body).difference(&own).copied().collect();
                assign(&own_v, objs, &mut b, &mut |b| {
                    let mut n = 0;
                    let mut bb = b.to_vec();
                    assign(&free, objs, &mut bb, &mut |bb| {
                        n += usize::from(holds(&body[0], bb, db))
                    });
                    out.insert((head(b), Value(n as f64)));
                });
            }
            other => unimplemented!("{other:?}"),
        }
        out
    }

    /// Stratum by stratum, re-evaluate every symbol until nothing changes.
    fn naive_derive(voc: &Vocabulary, prims: &[Fact]) -> Vec<Fact> {
        let mut db: Db = prims
            .iter()
            .filter(|f| voc.symbol(f.atom.symbol).kind != SymbolKind::Derived)
            .map(|f| (f.atom.clone(), f.value))
            .collect();
        let objs: Vec<ObjectId> = db
            .keys()
            .flat_map(|a| a.args.iter().copied())
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect();
        for stratum in voc.strata().unwrap() {
            loop {
                let mut changed = false;
                for &s in &stratum {
                    let new = naive_symbol(voc, s, &db, &objs);
                    let old: BTreeSet<(GroundAtom, Value)> = db
                        .iter()
                        .filter(|(a, _)| a.symbol == s)
                        .map(|(a, v)| (a.clone(), *v))
                        .collect();
                    if new != old {
                        changed = true;
                        db.retain(|a, _| a.symbol != s);
                        db.extend(new);
                    }
                }
                if !changed {
                    break;
                }
            }
        }
        let mut out: Vec<Fact> = db
            .into_iter()
            .map(|(atom, value)| Fact { atom, value })
            .collect();
        out.sort();
        out
    }

    #[derive(Clone, Copy)]
    struct Info {
        id: SymbolId,
        arity: usize,
        func: bool,
        level: usize,
    }

    /// A random literal over the symbols of `pos`/`neg`/`funcs`, with
    /// variables `0..nv`.
    fn random_literal(
        rng: &mut ChaCha8Rng,
        pos_: &[Info],
        neg_: &[Info],
        funcs: &[Info],
        nv: u32,
    ) -> Literal {
        let term = |rng: &mut ChaCha8Rng| {
            if rng.random_bool(0.1) {
                Term::obj(ObjectId(rng.random_range(0..6)))
            } else {
                v(rng.random_range(0..nv))
            }
        };
        let atom_of = |rng: &mut ChaCha8Rng, i: &Info| {
            Atom::new(i.id, (0..i.arity).map(|_| term(rng)).collect::<Vec<_>>())
        };
        loop {
            let k = rng.random_range(0..20);
            if k < 11 && !pos_.is_empty() {
                let i = pos_[rng.random_range(0..pos_.len())];
                return Literal::pos(atom_of(rng, &i));
            } else if (11..15).contains(&k) && !neg_.is_empty() {
                let i = neg_[rng.random_range(0..neg_.len())];
                return Literal::neg(atom_of(rng, &i));
            } else if (15..18).contains(&k) && !funcs.is_empty() {
                let i = funcs[rng.random_range(0..funcs.len())];
                let atom = atom_of(rng, &i);
                if rng.random_bool(0.2) {
                    return Literal::AnyValue { atom };
                }
                let c =
                    [Cmp::Eq, Cmp::Ne, Cmp::Lt, Cmp::Le, Cmp::Gt, Cmp::Ge][rng.random_range(0..6)];
                return Literal::Cmp {
                    atom,
                    cmp: c,
                    value: Value(rng.random_range(0..4) as f64),
                };
            } else if k >= 18 && nv >= 2 {
                let a = v(rng.random_range(0..nv));
                let b = v(rng.random_range(0..nv));
                return Literal::Distinct(a, b);
            }
        }
    }

    /// A random stratifiable vocabulary: primitives z/0, a/1, b/1, e/2, r/2,
    /// w/1 (function) and up to 6 derived symbols on nondecreasing levels;
    /// negation, counts and universal conjunctions read lower levels only,
    /// positive literals may read the same level (recursion).
    fn random_vocab(rng: &mut ChaCha8Rng) -> Vocabulary {
        let mut voc = Vocabulary::new();
        let mut infos = Vec::new();
        for (name, arity) in [("z", 0), ("a", 1), ("b", 1), ("e", 2), ("r", 2)] {
            let id = prim(&mut voc, name, arity);
            infos.push(Info {
                id,
                arity: arity as usize,
                func: false,
                level: 0,
            });
        }
        let w = func(&mut voc, "w", 1);
        infos.push(Info {
            id: w,
            arity: 1,
            func: true,
            level: 0,
        });
        let (a, b) = (infos[1].id, infos[2].id);
        let nd = rng.random_range(1..=6);
        let mut level = 1;
        let mut clause_syms = Vec::new();
        for k in 0..nd {
            if k > 0 && rng.random_bool(0.4) {
                level += 1;
            }
            let kind = rng.random_range(0..7);
            let arity: usize = match kind {
                5 => 2,
                _ => rng.random_range(0..=2),
            };
            let func = kind == 6;
            let range = if func { Range::Integers } else { Range::Binary };
            let id = voc
                .declare(&format!("d{k}"), arity as u32, SymbolKind::Derived, range)
                .unwrap();
            let me = Info {
                id,
                arity,
                func,
                level,
            };
            let lower: Vec<Info> = infos.iter().copied().filter(|i| i.level < level).collect();
            let lower_preds: Vec<Info> = lower.iter().copied().filter(|i| !i.func).collect();
            let lower_funcs: Vec<Info> = lower.iter().copied().filter(|i| i.func).collect();
            let mut same_preds: Vec<Info> = infos
                .iter()
                .copied()
                .filter(|i| i.level <= level && !i.func)
                .collect();
            let same_funcs: Vec<Info> = infos
                .iter()
                .copied()
                .filter(|i| i.level <= level && i.func)
                .collect();
            let nv = (arity + rng.random_range(0..=2)).max(1) as u32;
            let body = |rng: &mut ChaCha8Rng, p: &[Info], f: &[Info]| -> Vec<Literal> {
                (0..rng.random_range(1..=3))
                    .map(|_| random_literal(rng, p, &lower_preds, f, nv))
                    .collect()
            };
            let def = match kind {
                0..=2 => {
                    // Datalog clauses, possibly reading themselves.
                    same_preds.push(me);
                    let mut clauses = Vec::new();
                    for _ in 0..rng.random_range(1..=2) {
                        let mut c = body(rng, &same_preds, &same_funcs);
                        if rng.random_bool(0.25) {
                            // Non-linear recursion: a second reference to itself.
                            let args: Vec<Term> =
                                (0..arity).map(|_| v(rng.random_range(0..nv))).collect();
                            c.push(Literal::pos(Atom::new(id, args)));
                        }
                        range_restrict(rng, &mut c, arity, a, b);
                        clauses.push(c);
                    }
                    clause_syms.push((id, level, arity));
                    Definition::Clauses(clauses)
                }
                3 => {
                    if rng.random_bool(0.3) {
                        same_preds.push(me);
                    }
                    exists(body(rng, &same_preds, &same_funcs))
                }
                4 => all(body(rng, &lower_preds, &lower_funcs)),
                5 => {
                    let bases: Vec<Info> = same_preds
                        .iter()
                        .copied()
                        .filter(|i| i.arity == 2)
                        .collect();
                    Definition::TransClosure {
                        base: bases[rng.random_range(0..bases.len())].id,
                    }
                }
                _ => Definition::Count {
                    body: random_literal(rng, &lower_preds, &lower_preds, &lower_funcs, nv),
                },
            };
            voc.set_definition(id, def);
            infos.push(me);
        }
        // Mutual recursion: clauses reading later symbols of their level.
        for (p, level, arity) in clause_syms {
            let later: Vec<Info> = infos
                .iter()
                .copied()
                .filter(|i| {
                    i.id > p
                        && i.level == level
                        && !i.func
                        && voc.symbol(i.id).definition.as_ref().is_some_and(|d| {
                            !matches!(
                                d,
                                Definition::Conjunction {
                                    quantifier: Quantifier::All,
                                    ..
                                } | Definition::Count { .. }
                            )
                        })
                })
                .collect();
            if later.is_empty() || !rng.random_bool(0.5) {
                continue;
            }
            let q = later[rng.random_range(0..later.len())];
            let nv = (arity + 1) as u32;
            let mut c = vec![Literal::pos(Atom::new(
                q.id,
                (0..q.arity)
                    .map(|_| v(rng.random_range(0..nv)))
                    .collect::<Vec<_>>(),
            ))];
            range_restrict(rng, &mut c, arity, a, b);
            let Some(Definition::Clauses(mut cs)) = voc.symbol(p).definition.clone() else {
                unreachable!()
            };
            cs.push(c);
            voc.set_definition(p, Definition::Clauses(cs));
        }
        voc
    }

    /// Add `a(V)`/`b(V)` for every head variable no positive literal binds.
    fn range_restrict(
        rng: &mut ChaCha8Rng,
        c: &mut Vec<Literal>,
        arity: usize,
        a: SymbolId,
        b: SymbolId,
    ) {
        for x in 0..arity {
            let bound = c.iter().any(|l| {
                (l.is_positive_pred()
                    || matches!(l, Literal::Cmp { .. } | Literal::AnyValue { .. }))
                    && l.vars().contains(&VarId(x as u32))
            });
            if !bound {
                c.push(pos(if rng.random_bool(0.5) { a } else { b }, &[x as u32]));
            }
        }
    }

    fn random_state(rng: &mut ChaCha8Rng, voc: &Vocabulary) -> Vec<Fact> {
        let n = rng.random_range(0..=5u32);
        let mut facts = Vec::new();
        let s = |name: &str| voc.lookup(name).unwrap();
        if rng.random_bool(0.4) {
            facts.push(Fact::pred(s("z"), []));
        }
        for i in 0..n {
            for p in ["a", "b"] {
                if rng.random_bool(0.45) {
                    facts.push(Fact::pred(s(p), [ObjectId(i)]));
                }
            }
            if rng.random_bool(0.6) {
                facts.push(Fact::func(s("w"), [ObjectId(i)], rng.random_range(0..4i64)));
            }
            for j in 0..n {
                for p in ["e", "r"] {
                    if rng.random_bool(0.25) {
                        facts.push(Fact::pred(s(p), [ObjectId(i), ObjectId(j)]));
                    }
                }
            }
        }
        facts
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        #[test]
        fn semi_naive_evaluation_equals_a_naive_fixpoint(seed in any::<u64>()) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let voc = random_vocab(&mut rng);
            let d = Deriver::new(&voc);
            prop_assert!(d.is_ok(), "{:?}\n{:#?}", d.err(), voc.symbols().collect::<Vec<_>>());
            let d = d.unwrap();
            for _ in 0..4 {
                let facts = random_state(&mut rng, &voc);
                let got = d.derive(&voc, facts.clone()).unwrap();
                let want = naive_derive(&voc, &facts);
                prop_assert!(
                    got == want,
                    "vocabulary {:#?}\nstate {:?}\ngot  {:?}\nwant {:?}",
                    voc.symbols().filter(|(_, s)| s.definition.is_some()).map(|(i, s)| (i, &s.name, &s.definition)).collect::<Vec<_>>(),
                    facts,
                    derived_text(&voc, &got),
                    derived_text(&voc, &want),
                );
            }
        }

        #[test]
        fn garbage_definitions_never_panic(seed in any::<u64>()) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut voc = Vocabulary::new();
            prim(&mut voc, "a", 1);
            prim(&mut voc, "e", 2);
            func(&mut voc, "w", 1);
            let term = |rng: &mut ChaCha8Rng| v(rng.random_range(0..5));
            let lit = |rng: &mut ChaCha8Rng| {
                let s = SymbolId(rng.random_range(0..9));
                let args: Vec<Term> = (0..rng.random_range(0..3)).map(|_| term(rng)).collect();
                let a = Atom::new(s, args);
                match rng.random_range(0..4) {
                    0 => Literal::pos(a),
                    1 => Literal::neg(a),
                    2 => Literal::Cmp { atom: a, cmp: Cmp::Le, value: Value(1.0) },
                    _ => Literal::AnyValue { atom: a },
                }
            };
            for k in 0..rng.random_range(1..5) {
                let arity = rng.random_range(0..3);
                let range = if rng.random_bool(0.5) { Range::Binary } else { Range::Integers };
                let body: Vec<Literal> = (0..rng.random_range(0..3)).map(|_| lit(&mut rng)).collect();
                let base = SymbolId(rng.random_range(0..9));
                let def = match rng.random_range(0..9) {
                    0 => Definition::Clauses(vec![body]),
                    1 => exists(body),
                    2 => all(body),
                    3 => Definition::TransClosure { base },
                    4 => Definition::Count { body: lit(&mut rng) },
                    5 => Definition::Sum { base },
                    6 => Definition::FunctionChange { base },
                    7 => Definition::FunctionReward { value: Value(1.0), body },
                    _ => Definition::FunctionDifference { first: Atom::new(base, [v(1)]), second: Atom::new(base, [v(2)]), restriction: body },
                };
                derived(&mut voc, &format!("d{k}"), arity, range, def);
            }
            if let Ok(d) = Deriver::new(&voc) {
                let facts = random_state_small(&mut rng);
                let _ = d.derive(&voc, facts);
            }
        }
    }

    fn random_state_small(rng: &mut ChaCha8Rng) -> Vec<Fact> {
        let mut facts = Vec::new();
        for i in 0..4 {
            if rng.random_bool(0.5) {
                facts.push(Fact::pred(SymbolId(0), [ObjectId(i)]));
            }
            facts.push(Fact::func(SymbolId(2), [ObjectId(i)], i as i64));
            for j in 0..4 {
                if rng.random_bool(0.3) {
                    facts.push(Fact::pred(SymbolId(1), [ObjectId(i), ObjectId(j)]));
                }
            }
        }
        facts
    }

    // -----------------------------------------------------------------------
    // Timing (release: `cargo test -p relkin-engine --release --lib
    // derive::tests::timing -- --ignored --nocapture`; RELKIN_REPS=n sets the
    // number of passes over the 64 states).

    #[test]
    #[ignore]
    fn timing_chain_world_ten_boxes() {
        let mut voc = chain();
        let s = |voc: &Vocabulary, n: &str| voc.lookup(n).unwrap();
        let (rig, rev, prism, right, nb) = (
            s(&voc, "rig"),
            s(&voc, "rev"),
            s(&voc, "prism"),
            s(&voc, "right"),
            s(&voc, "neighbor"),
        );
        let (small, big, middle) = (s(&voc, "small"), s(&voc, "big"), s(&voc, "middle"));
        let nl = s(&voc, "numLeft");
        derived(
            &mut voc,
            "leftMost",
            1,
            Range::Binary,
            exists(vec![cmp(nl, &[X], Cmp::Eq, 0.0)]),
        );
        // 21 pair conjunctions.
        let joints = [rig, rev, prism];
        let sizes = [small, middle, big];
        let mut k = 0;
        for &j in &joints {
            for &sz in &sizes {
                derived(
                    &mut voc,
                    &format!("pc{k}"),
                    2,
                    Range::Binary,
                    exists(vec![pos(j, &[X, Y]), pos(sz, &[Y])]),
                );
                k += 1;
            }
            derived(
                &mut voc,
                &format!("pc{k}"),
                2,
                Range::Binary,
                exists(vec![pos(j, &[X, Y]), pos(right, &[X, Y])]),
            );
            k += 1;
            derived(
                &mut voc,
                &format!("pc{k}"),
                2,
                Range::Binary,
                exists(vec![pos(j, &[X, Z]), pos(nb, &[Z, Y])]),
            );
            k += 1;
            derived(
                &mut voc,
                &format!("pc{k}"),
                2,
                Range::Binary,
                exists(vec![pos(j, &[X, Y]), neg(nb, &[X, Y])]),
            );
            k += 1;
            derived(
                &mut voc,
                &format!("pc{k}"),
                2,
                Range::Binary,
                exists(vec![pos(right, &[X, Y]), neg(j, &[X, Y])]),
            );
            k += 1;
        }
        assert_eq!(k, 21);
        let d = Deriver::new(&voc).unwrap();
        let mut states = Vec::new();
        for t in 0..64u32 {
            let mut text = String::new();
            for i in 0..10u32 {
                let o = 31 + i;
                text += &format!(
                    "box({o}) {}({o}) ",
                    ["small", "middle", "big"][((i + t) % 3) as usize]
                );
                if i + 1 < 10 {
                    let j = ["rig", "rev", "prism"][((i * 7 + t) % 3) as usize];
                    text += &format!(
                        "{j}({o} {}) {j}({} {o}) rightOf({o} {}) neighbor({o} {}) neighbor({} {o}) ",
                        o + 1,
                        o + 1,
                        o + 1,
                        o + 1,
                        o + 1
                    );
                }
            }
            let mut facts = parse(&mut voc, &text);
            // As ExperienceSet::push passes them: sorted.
            facts.sort();
            states.push(facts);
        }
        let reps: usize = std::env::var("RELKIN_REPS")
            .ok()
            .and_then(|r| r.parse().ok())
            .unwrap_or(200);
        // Time on the CPU of this thread (ns), where Linux reports it: less
        // sensitive to a loaded machine than wall-clock time.
        let on_cpu = || -> Option<u64> {
            std::fs::read_to_string("/proc/thread-self/schedstat")
                .ok()?
                .split_whitespace()
                .next()?
                .parse()
                .ok()
        };
        let cpu0 = on_cpu();
        let start = std::time::Instant::now();
        let mut n = 0;
        for _ in 0..reps {
            for st in &states {
                n += d.derive(&voc, st.clone()).unwrap().len();
            }
        }
        let runs = (reps * states.len()) as f64;
        let per = start.elapsed().as_secs_f64() / runs;
        let cpu = cpu0.zip(on_cpu()).map(|(a, b)| (b - a) as f64 / runs / 1e3);
        println!(
            "chain world, 10 boxes: {:.2} µs per state wall-clock, {} on-CPU ({} facts per state, {} levels)",
            per * 1e6,
            cpu.map_or("?".to_string(), |c| format!("{c:.2} µs")),
            n / (reps * states.len()),
            d.num_levels()
        );
    }

    // -----------------------------------------------------------------------
    // Lines of `relational_nonBinarySymbols/scaleSamples.dat` (libPRADA fixtures): states
    // with the derived literals the reference implementation computed.
    const SCALE_LINE_1: &str = "table(60) block(65) block(66) block(67) block(68) block(69) block(82) block(83) block(84) block(85) on(65 60) on(66 60) on(67 60) on(68 60) on(69 60) on(74 72) on(75 73) on(80 78) on(81 79) on(82 65) on(83 66) on(84 67) on(85 68) scale(71) scale(77) scalePan(72) scalePan(73) scalePan(78) scalePan(79) scalePart1(72 71) scalePart1(78 77) scalePart2(73 71) scalePart2(79 77) clear(69) clear(71) clear(74) clear(75) clear(77) clear(80) clear(81) clear(82) clear(83) clear(84) clear(85) inhandNil() above(65 60) above(66 60) above(67 60) above(68 60) above(69 60) above(74 72) above(75 73) above(80 78) above(81 79) above(82 60) above(82 65) above(83 60) above(83 66) above(84 60) above(84 67) above(85 60) above(85 68) aboveNotable(74 72) aboveNotable(75 73) aboveNotable(80 78) aboveNotable(81 79) aboveNotable(82 65) aboveNotable(83 66) aboveNotable(84 67) aboveNotable(85 68) aboveScalePan(74) aboveScalePan(75) aboveScalePan(80) aboveScalePan(81) aboveScalePart1(74 71) aboveScalePart1(80 77) aboveScalePart2(75 71) aboveScalePart2(81 77) size(60)=4 size(65)=1 size(66)=1 size(67)=2 size(68)=2 size(69)=1 size(82)=1 size(83)=1 size(84)=2 size(85)=2 scaleBalance(71)=3 scaleBalance(77)=3 numAbove(60)=0 numAbove(65)=1 numAbove(66)=1 numAbove(67)=1 numAbove(68)=1 numAbove(69)=0 numAbove(71)=0 numAbove(72)=1 numAbove(73)=1 numAbove(74)=0 numAbove(75)=0 numAbove(77)=0 numAbove(78)=1 numAbove(79)=1 numAbove(80)=0 numAbove(81)=0 numAbove(82)=0 numAbove(83)=0 numAbove(84)=0 numAbove(85)=0 scaleTowerDiff(71)=0 scaleTowerDiff(77)=0 ";
    const SCALE_LINE_3: &str = "table(60) block(65) block(66) block(67) block(68) block(69) block(82) block(83) block(84) block(85) on(65 60) on(66 60) on(67 60) on(68 60) on(69 60) on(74 72) on(75 73) on(80 78) on(81 79) on(82 65) on(83 66) on(84 67) inhand(85) scale(71) scale(77) scalePan(72) scalePan(73) scalePan(78) scalePan(79) scalePart1(72 71) scalePart1(78 77) scalePart2(73 71) scalePart2(79 77) clear(68) clear(69) clear(71) clear(74) clear(75) clear(77) clear(80) clear(81) clear(82) clear(83) clear(84) clear(85) above(65 60) above(66 60) above(67 60) above(68 60) above(69 60) above(74 72) above(75 73) above(80 78) above(81 79) above(82 60) above(82 65) above(83 60) above(83 66) above(84 60) above(84 67) aboveNotable(74 72) aboveNotable(75 73) aboveNotable(80 78) aboveNotable(81 79) aboveNotable(82 65) aboveNotable(83 66) aboveNotable(84 67) aboveScalePan(74) aboveScalePan(75) aboveScalePan(80) aboveScalePan(81) aboveScalePart1(74 71) aboveScalePart1(80 77) aboveScalePart2(75 71) aboveScalePart2(81 77) size(60)=4 size(65)=1 size(66)=1 size(67)=2 size(68)=2 size(69)=1 size(82)=1 size(83)=1 size(84)=2 size(85)=2 scaleBalance(71)=3 scaleBalance(77)=3 numAbove(60)=0 numAbove(65)=1 numAbove(66)=1 numAbove(67)=1 numAbove(68)=0 numAbove(69)=0 numAbove(71)=0 numAbove(72)=1 numAbove(73)=1 numAbove(74)=0 numAbove(75)=0 numAbove(77)=0 numAbove(78)=1 numAbove(79)=1 numAbove(80)=0 numAbove(81)=0 numAbove(82)=0 numAbove(83)=0 numAbove(84)=0 numAbove(85)=0 scaleTowerDiff(71)=0 scaleTowerDiff(77)=0 ";
    const SCALE_LINE_9: &str = "table(60) block(65) block(66) block(67) block(68) block(69) block(82) block(83) block(84) block(85) on(65 60) on(66 60) on(67 60) on(68 60) on(69 74) on(74 72) on(75 73) on(80 78) on(81 79) on(82 65) on(83 66) on(84 67) on(85 84) scale(71) scale(77) scalePan(72) scalePan(73) scalePan(78) scalePan(79) scalePart1(72 71) scalePart1(78 77) scalePart2(73 71) scalePart2(79 77) clear(68) clear(69) clear(71) clear(75) clear(77) clear(80) clear(81) clear(82) clear(83) clear(85) inhandNil() above(65 60) above(66 60) above(67 60) above(68 60) above(69 72) above(69 74) above(74 72) above(75 73) above(80 78) above(81 79) above(82 60) above(82 65) above(83 60) above(83 66) above(84 60) above(84 67) above(85 60) above(85 67) above(85 84) aboveNotable(69 72) aboveNotable(69 74) aboveNotable(74 72) aboveNotable(75 73) aboveNotable(80 78) aboveNotable(81 79) aboveNotable(82 65) aboveNotable(83 66) aboveNotable(84 67) aboveNotable(85 67) aboveNotable(85 84) aboveScalePan(69) aboveScalePan(74) aboveScalePan(75) aboveScalePan(80) aboveScalePan(81) aboveScalePart1(69 71) aboveScalePart1(80 77) aboveScalePart2(75 71) aboveScalePart2(81 77) size(60)=4 size(65)=1 size(66)=1 size(67)=2 size(68)=2 size(69)=1 size(82)=1 size(83)=1 size(84)=2 size(85)=2 scaleBalance(71)=2 scaleBalance(77)=3 numAbove(60)=0 numAbove(65)=1 numAbove(66)=1 numAbove(67)=2 numAbove(68)=0 numAbove(69)=0 numAbove(71)=0 numAbove(72)=2 numAbove(73)=1 numAbove(74)=1 numAbove(75)=0 numAbove(77)=0 numAbove(78)=1 numAbove(79)=1 numAbove(80)=0 numAbove(81)=0 numAbove(82)=0 numAbove(83)=0 numAbove(84)=1 numAbove(85)=0 scaleTowerDiff(71)=-1 scaleTowerDiff(77)=0 ";
    const SCALE_LINE_25: &str = "table(60) block(65) block(66) block(67) block(68) block(69) block(82) block(83) block(84) block(85) on(65 69) on(66 60) on(67 60) on(68 60) on(69 74) on(74 72) on(75 73) on(80 78) on(81 79) on(82 60) on(83 65) on(84 75) on(85 60) scale(71) scale(77) scalePan(72) scalePan(73) scalePan(78) scalePan(79) scalePart1(72 71) scalePart1(78 77) scalePart2(73 71) scalePart2(79 77) clear(66) clear(67) clear(68) clear(71) clear(77) clear(80) clear(81) clear(82) clear(83) clear(84) clear(85) inhandNil() above(65 69) above(65 72) above(65 74) above(66 60) above(67 60) above(68 60) above(69 72) above(69 74) above(74 72) above(75 73) above(80 78) above(81 79) above(82 60) above(83 65) above(83 69) above(83 72) above(83 74) above(84 73) above(84 75) above(85 60) aboveNotable(65 69) aboveNotable(65 72) aboveNotable(65 74) aboveNotable(69 72) aboveNotable(69 74) aboveNotable(74 72) aboveNotable(75 73) aboveNotable(80 78) aboveNotable(81 79) aboveNotable(83 65) aboveNotable(83 69) aboveNotable(83 72) aboveNotable(83 74) aboveNotable(84 73) aboveNotable(84 75) aboveScalePan(65) aboveScalePan(69) aboveScalePan(74) aboveScalePan(75) aboveScalePan(80) aboveScalePan(81) aboveScalePan(83) aboveScalePan(84) aboveScalePart1(80 77) aboveScalePart1(83 71) aboveScalePart2(81 77) aboveScalePart2(84 71) size(60)=4 size(65)=1 size(66)=1 size(67)=2 size(68)=2 size(69)=1 size(82)=1 size(83)=1 size(84)=2 size(85)=2 scaleBalance(71)=2 scaleBalance(77)=3 numAbove(60)=0 numAbove(65)=1 numAbove(66)=0 numAbove(67)=0 numAbove(68)=0 numAbove(69)=2 numAbove(71)=0 numAbove(72)=4 numAbove(73)=2 numAbove(74)=3 numAbove(75)=1 numAbove(77)=0 numAbove(78)=1 numAbove(79)=1 numAbove(80)=0 numAbove(81)=0 numAbove(82)=0 numAbove(83)=0 numAbove(84)=0 numAbove(85)=0 scaleTowerDiff(71)=-2 scaleTowerDiff(77)=0 ";
}
