//! Derived predicates and functions, evaluated Datalog-style in dependency
//! order (docs/algorithm.md §2.4–§2.5).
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
//!   [`NegationMode::Existential`](crate::NegationMode::Existential): negated literals over otherwise unbound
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
//! intermediate states (cleared, not freed, after every derivation), are
//! reused across calls on the same thread: a derivation allocates only its
//! result. On the chain world with 10 boxes (closure, two counts, two
//! conjunctions over counts and 21 pair conjunctions; ≈ 300 facts out), one
//! derivation takes about 22 µs of CPU time (`derive` bench,
//! `derive_allocations` example; docs/architecture.md). Definitions can ask
//! for `|C|^arity` tuples or exponentially many solutions; one derivation
//! takes at most [`MAX_DERIVATION_WORK`] steps and fails with
//! [`StateError::TooLarge`] beyond.
//!
//! # Input facts
//!
//! Facts of derived symbols in the input are discarded and recomputed. Facts
//! of symbols declared after the deriver was built (ids the deriver does not
//! know) are passed through untouched but are invisible to derivation and do
//! not contribute objects to C; build the deriver from the complete
//! vocabulary.

mod budget;
mod compile;
mod eval;
mod fixpoint;
mod plan;
mod schedule;
mod workspace;

use crate::ids::SymbolId;
use crate::literal::Fact;
use crate::state::{StateError, StateView, normalize_facts};
use crate::vocab::{SymbolKind, VocabError, Vocabulary};
use budget::{Budget, Exhausted};
use fixpoint::eval_fixpoint;
use plan::{Level, Unit};
use workspace::{WORKSPACE, Workspace, copy_fact, placeholder, sort_dedup_tail};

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

/// Computes the derived facts of a state from its primitive facts.
///
/// Built once per vocabulary by [`Deriver::new`], which validates and compiles
/// every definition (one matcher [`Query`](crate::Query) per body, per recursive literal and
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
    /// Identifies the compilation: clones share it, every [`Deriver::new`]
    /// draws a fresh one (0 for [`Deriver::default`], which derives nothing).
    id: u64,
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
        let (levels, uses_previous) = schedule::schedule(vocab, &derived)?;
        static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        Ok(Deriver {
            num_symbols: n,
            arity,
            derived,
            levels,
            uses_previous,
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        })
    }

    /// The identity of this compilation (shared by clones): two derivers
    /// with the same id derive the same facts from the same input.
    pub(crate) fn id(&self) -> u64 {
        self.id
    }

    /// Does the deriver compute `s` (so that facts of `s` in its input are
    /// dropped)? Symbols it does not know are not derived.
    pub(crate) fn is_derived(&self, s: SymbolId) -> bool {
        self.derived.get(s.index()).copied().unwrap_or(false)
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
        let mut budget = Budget::new(MAX_DERIVATION_WORK);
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

#[cfg(test)]
mod tests;
