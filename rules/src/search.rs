//! The outer search loop of one action's learner (docs/algorithm.md §8.2–§8.3):
//! REF's randomised operator-level hill climbing ("libprada"), or PZK's
//! all-operators steepest ascent ("pzk").

use crate::builder::with_setters;
use crate::data::ActionData;
use crate::eval::{Evaluated, Evaluator, Origin, RuleEval, RuleSpec};
use crate::ids::{ExpId, RuleIdx};
use crate::operators::{
    self, ApproxState, BatchMode, Candidate, GenCtx, OperatorKind, OperatorWeights,
};
use crate::progress::{Cancel, Progress, ProgressEvent};
use crate::state::{Plan, SearchState};
use hashbrown::HashMap;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::borrow::Borrow;
use std::sync::Arc;
use std::time::Instant;

/// The search strategy.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Strategy {
    /// REF: each round one operator, drawn with probability ∝ its weight
    /// (+0.5 per appearance among the last 20 successes), its best candidate
    /// accepted if strictly better; an operator that fails is disabled until
    /// the next improvement (the approximative dropper is re-applied until it
    /// runs dry). Stops when every operator with positive weight is disabled.
    #[default]
    Libprada,
    /// PZK: each round the candidates of every operator with positive weight
    /// (the approximative dropper replaced by the exhaustive one), the best
    /// accepted if strictly better; stops at the first round without
    /// improvement. Deterministic.
    Pzk,
}

/// Why a search stopped (ordered: when runs stopped for different reasons,
/// the learner reports the greatest).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum StopReason {
    /// No operator improves the score (a local optimum).
    LocalOptimum,
    /// The round limit was reached.
    RoundLimit,
    /// The time limit was reached.
    TimeLimit,
    /// The run was cancelled ([`Cancel`]), e.g. by a
    /// keyboard interrupt.
    Interrupted,
}

impl StopReason {
    /// The reason as a short string (`local_optimum`, `round_limit`,
    /// `time_limit`).
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::LocalOptimum => "local_optimum",
            StopReason::RoundLimit => "round_limit",
            StopReason::TimeLimit => "time_limit",
            StopReason::Interrupted => "interrupted",
        }
    }
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One search round, as logged.
#[derive(Clone, Debug, PartialEq)]
pub struct RoundRow {
    /// The action symbol's name.
    pub action: String,
    /// The restart.
    pub restart: usize,
    /// Round number (1-based).
    pub round: usize,
    /// The operator applied (`all` for the PZK strategy).
    pub operator: &'static str,
    /// Number of candidate rule sets scored.
    pub candidates: usize,
    /// Score of the best candidate (−∞ if none).
    pub best_candidate: f64,
    /// Score after the round.
    pub score: f64,
    /// Was the best candidate accepted?
    pub improved: bool,
    /// Number of rules after the round.
    pub rules: usize,
    /// Seconds since the run started.
    pub seconds: f64,
}

/// Settings of one search run ([`SearchSettings::default`]: REF's strategy,
/// our operator weights, REF's cap of 100 000 rounds, parallel candidate
/// evaluation; change them with the `with_*` methods).
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct SearchSettings {
    /// Strategy.
    pub strategy: Strategy,
    /// Operator weights.
    pub weights: OperatorWeights,
    /// Round cap.
    pub max_rounds: usize,
    /// Deadline.
    pub deadline: Option<Instant>,
    /// REF's history quirk: no bonus until 20 successes.
    pub compat_history: bool,
    /// Cap on ExplainExperiences candidates (0 = all).
    pub explain_limit: usize,
    /// Record rows.
    pub log: bool,
    /// Evaluate candidates in parallel.
    pub parallel: bool,
    /// Perturbations of a local optimum without improvement before the run
    /// ends (0: the run ends at the first local optimum, as REF's does).
    pub kicks: usize,
    /// Stop at the next round when set.
    pub cancel: Option<Cancel>,
}

impl Default for SearchSettings {
    fn default() -> Self {
        SearchSettings {
            strategy: Strategy::Libprada,
            weights: OperatorWeights::improved(),
            max_rounds: 100_000,
            deadline: None,
            compat_history: false,
            explain_limit: 0,
            log: false,
            parallel: true,
            kicks: 0,
            cancel: None,
        }
    }
}

with_setters!(SearchSettings {
    /// Set the strategy.
    with_strategy => strategy: Strategy,
    /// Set the operator weights.
    with_weights => weights: OperatorWeights,
    /// Set the round cap.
    with_max_rounds => max_rounds: usize,
    /// Set the deadline.
    with_deadline => deadline: Option<Instant>,
    /// Set REF's history quirk.
    with_compat_history => compat_history: bool,
    /// Set the cap on ExplainExperiences candidates (0 = all).
    with_explain_limit => explain_limit: usize,
    /// Record a row per round.
    with_log => log: bool,
    /// Evaluate candidates in parallel.
    with_parallel => parallel: bool,
    /// Set the perturbations of a local optimum (0: none).
    with_kicks => kicks: usize,
    /// Set the cancellation flag.
    with_cancel => cancel: Option<Cancel>,
});

/// The result of one run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The final state.
    pub state: SearchState,
    /// Rounds done.
    pub rounds: usize,
    /// Why it stopped.
    pub stop: StopReason,
    /// Logged rows.
    pub rows: Vec<RoundRow>,
}

/// What runs on the same data and evaluator share: evaluated rules by
/// canonical rule, and the candidates of the operators that depend on single
/// rules, pairs of rules or single experiences only (restarts re-meet most
/// rules). Every entry is a pure function of its key and the data, so the
/// results of a run do not depend on what the cache holds.
#[derive(Default)]
pub struct Cache {
    map: HashMap<u128, Option<Arc<RuleEval>>>,
    /// Refinements found [`Evaluated::Pruned`], by (rule, parent) key.
    pruned: hashbrown::HashSet<(u128, u128)>,
    bytes: usize,
    memo: GenMemo,
}

const CACHE_BYTES: usize = 512 << 20;

/// Caches at most this large are freed on the learning thread itself: a
/// thread of its own costs more than freeing them (its frees return to the
/// learning thread's pages, which collects them on its next allocations),
/// and only caches of many megabytes take long enough to free to delay
/// the learner (see [`free_in_background`]).
const FREE_INLINE_BYTES: usize = 16 << 20;

impl Cache {
    /// Free the cache: inline when small, on a thread of its own when large.
    pub fn free(self) {
        if self.bytes <= FREE_INLINE_BYTES {
            drop(self);
        } else {
            free_in_background(self);
        }
    }

    fn insert(&mut self, k: u128, v: Option<Arc<RuleEval>>) {
        let sz = 64
            + v.as_ref().map_or(0, |e| {
                e.matches.len() * 12 + e.sols.len() * 4 + e.covered.len() * 8
            });
        if self.bytes + sz > CACHE_BYTES {
            free_in_background(std::mem::take(self));
        }
        self.bytes += sz;
        self.map.insert(k, v);
    }
}

/// Drop `x` on a thread of its own (inline if none can be started). Freeing
/// a full [`Cache`] (up to 512 MiB of small allocations) took seconds on a
/// loaded machine: at the end of a time-limited learn it came on top of the
/// limit (a 20 s limit overshot by 4 s), and in a round it delayed the next
/// deadline check.
pub fn free_in_background<T: Send + 'static>(x: T) {
    // When the thread cannot start, the closure, and `x` with it, is dropped
    // here.
    let _ = std::thread::Builder::new()
        .name("relkin-free".into())
        .spawn(move || drop(x));
}

/// The parent key of a refinement spec (0 for specs built from scratch).
fn parent_fp(s: &RuleSpec) -> u128 {
    match &s.origin {
        Origin::Refine { parent, .. } => parent.fp,
        Origin::Scratch => 0,
    }
}

/// Evaluate candidates and return the scored plans, in candidate order.
pub fn score_candidates<C: Borrow<Candidate>>(
    data: &ActionData,
    ev: &Evaluator,
    state: &SearchState,
    cands: &[C],
    cache: &mut Cache,
    parallel: bool,
) -> Vec<Plan> {
    scan_candidates(data, ev, state, cands, cache, parallel, None, true)
        .expect("no deadline")
        .plans
}

/// What a scan of candidates found.
struct Scanned {
    /// Every scored plan in candidate order, or only the first of the best.
    plans: Vec<Plan>,
    /// The number of candidates scored.
    scored: usize,
}

/// [`score_candidates`], keeping every plan (`keep_all`) or only the first of
/// the best (a search round: the other plans are never built), given up
/// (`None`) once `deadline` passes: the deadline is checked before each rule
/// evaluation and each candidate's scoring, so that a round with many or
/// costly candidates does not run far past a time limit (the rules evaluated
/// so far stay in the cache).
#[allow(clippy::too_many_arguments)]
fn scan_candidates<C: Borrow<Candidate>>(
    data: &ActionData,
    ev: &Evaluator,
    state: &SearchState,
    cands: &[C],
    cache: &mut Cache,
    parallel: bool,
    deadline: Option<Instant>,
    keep_all: bool,
) -> Option<Scanned> {
    let past = || deadline.is_some_and(|d| Instant::now() >= d);
    let mut pending: Vec<&RuleSpec> = Vec::new();
    let mut pending_keys: hashbrown::HashSet<u128> = hashbrown::HashSet::new();
    let mut local: HashMap<u128, Option<Arc<RuleEval>>> = HashMap::new();
    for c in cands {
        for s in &c.borrow().add {
            if !cache.map.contains_key(&s.fp) && pending_keys.insert(s.fp) {
                // The first spec of a key decides, as if evaluated again.
                if cache.pruned.contains(&(s.fp, parent_fp(s))) {
                    local.insert(s.fp, None);
                } else {
                    pending.push(s);
                }
            }
        }
    }
    let eval = |s: &&RuleSpec| (!past()).then(|| ev.evaluate(s));
    let results: Vec<Option<Evaluated>> = if parallel && pending.len() > 1 {
        pending.par_iter().map(eval).collect()
    } else {
        pending.iter().map(eval).collect()
    };
    let mut late = false;
    for (s, r) in pending.iter().zip(results) {
        let Some(r) = r else {
            late = true;
            continue;
        };
        match r {
            Evaluated::Rule(e) => {
                local.insert(s.fp, Some(e.clone()));
                cache.insert(s.fp, Some(e));
            }
            Evaluated::Nothing => {
                local.insert(s.fp, None);
                cache.insert(s.fp, None);
            }
            Evaluated::Pruned => {
                local.insert(s.fp, None);
                cache.pruned.insert((s.fp, parent_fp(s)));
            }
        }
    }
    if late {
        return None;
    }
    let lookup = |k: u128| -> Option<Arc<RuleEval>> {
        match local.get(&k) {
            Some(v) => v.clone(),
            None => cache.map.get(&k).cloned().flatten(),
        }
    };
    let mut out = Vec::new();
    let mut scored = 0usize;
    let mut best = f64::NEG_INFINITY;
    let mut seen: hashbrown::HashSet<u128> = hashbrown::HashSet::new();
    for c in cands {
        if past() {
            return None;
        }
        let c: &Candidate = c.borrow();
        let mut add: Vec<Arc<RuleEval>> = c.add.iter().filter_map(|s| lookup(s.fp)).collect();
        if c.reject_ambiguous && add.iter().any(|e| e.ambiguous) {
            continue;
        }
        if let Some(e) = c.must_cover
            && !add.iter().any(|r| r.covered.binary_search(&e).is_ok())
        {
            continue;
        }
        if let Some(a) = &c.needs_outcome
            && !add.iter().any(|r| {
                r.rule
                    .outcomes
                    .iter()
                    .any(|o| o.literals.iter().any(|l| l.atom() == Some(a)))
            })
        {
            continue;
        }
        if c.mode == BatchMode::DisjointAtLeastTwo {
            let mut kept: Vec<Arc<RuleEval>> = Vec::new();
            for r in add {
                let disjoint = kept.iter().all(|k| {
                    r.covered
                        .iter()
                        .all(|e| k.covered.binary_search(e).is_err())
                });
                if disjoint {
                    kept.push(r);
                }
            }
            if kept.len() < 2 {
                continue;
            }
            add = kept;
        }
        if add.is_empty() && c.remove.is_empty() {
            continue;
        }
        let Some(diff) = state.diff(&c.remove, &add) else {
            continue;
        };
        // A candidate with the same removals and surviving rules as an
        // earlier one scores the same and cannot win (the first best does).
        // (Their fingerprint: removed rules, then the surviving rules' keys.)
        let key = {
            use std::hash::{Hash, Hasher};
            let mut h = crate::hash128::Fingerprinter::default();
            diff.removed.hash(&mut h);
            for r in diff.survivors(&add) {
                h.write_u128(r.fp);
            }
            h.finish128()
        };
        if !seen.insert(key) {
            continue;
        }
        scored += 1;
        if keep_all {
            out.push(state.score_diff(data, &ev.params, ev.scorer.as_ref(), &diff, &add));
            continue;
        }
        let score = state.diff_score(data, &ev.params, ev.scorer.as_ref(), &diff, &add);
        if out.is_empty() || score.score > best {
            best = score.score;
            out.clear();
            let add = diff.survivors(&add).cloned().collect();
            out.push(Plan {
                remove: diff.removed,
                add,
                score,
            });
        }
    }
    Some(Scanned { plans: out, scored })
}

/// Candidates of the operators that depend on single rules or pairs of rules
/// only (operators are re-applied after every improvement, mostly to
/// unchanged rules, and restarts re-meet most rules), and ExplainExperiences'
/// over-fitted rule per experience.
#[derive(Default)]
struct GenMemo {
    per_rule: HashMap<(OperatorKind, u128), Arc<[Arc<Candidate>]>>,
    merge: HashMap<(u128, u128), Option<RuleSpec>>,
    /// ExplainExperiences' over-fitted rule per experience (a function of
    /// the data only).
    explain: HashMap<ExpId, Option<RuleSpec>>,
    /// Candidates held in `per_rule` and `merge` (bounds the memory).
    held: usize,
}

/// The most candidates [`GenMemo`] holds before it starts afresh.
const MEMO_CANDIDATES: usize = 20_000;

impl GenMemo {
    /// Make room for `n` more candidates.
    fn reserve(&mut self, n: usize) {
        if self.held + n > MEMO_CANDIDATES {
            self.per_rule.clear();
            self.merge.clear();
            self.held = 0;
        }
        self.held += n;
    }

    /// The candidates of operator `k`, as `operators::generate` makes them.
    fn generate(&mut self, k: OperatorKind, ctx: &mut GenCtx) -> Vec<Arc<Candidate>> {
        if operators::is_per_rule(k) {
            let mut out = Vec::new();
            for r in &ctx.state.rules {
                let list = match self.per_rule.get(&(k, r.fp)) {
                    Some(l) => l.clone(),
                    None => {
                        let l: Arc<[Arc<Candidate>]> = operators::generate_for_rule(k, ctx.data, r)
                            .into_iter()
                            .map(Arc::new)
                            .collect();
                        self.reserve(l.len() + 1);
                        self.per_rule.insert((k, r.fp), l.clone());
                        l
                    }
                };
                out.extend(list.iter().cloned());
            }
            out
        } else if k == OperatorKind::MergeRules {
            let rules = &ctx.state.rules;
            let mut out = Vec::new();
            for (a, ra) in rules.iter().enumerate() {
                for (b, rb) in rules.iter().enumerate().skip(a + 1) {
                    if !self.merge.contains_key(&(ra.fp, rb.fp)) {
                        let m = operators::merge::merged(ra, rb);
                        self.reserve(1);
                        self.merge.insert((ra.fp, rb.fp), m);
                    }
                    let spec = &self.merge[&(ra.fp, rb.fp)];
                    if let Some(spec) = spec {
                        out.push(Arc::new(operators::merge::merge_candidate(
                            a.into(),
                            b.into(),
                            spec.clone(),
                        )));
                    }
                }
            }
            out
        } else if k == OperatorKind::ExplainExperiences {
            let memo = &mut self.explain;
            operators::explain::explain_using(ctx, &mut |data, e| {
                memo.entry(e)
                    .or_insert_with(|| operators::explain::explain_rule(data, e))
                    .clone()
            })
            .into_iter()
            .map(Arc::new)
            .collect()
        } else {
            operators::generate(k, ctx)
                .into_iter()
                .map(Arc::new)
                .collect()
        }
    }
}

fn better(a: f64, cur: f64) -> bool {
    if !cur.is_finite() {
        return a > cur;
    }
    a > cur + 1e-12 * cur.abs().max(1e-3)
}

/// What one search run works on: the action's data and evaluator, the
/// settings, and where its rounds are reported.
#[derive(Clone, Copy)]
pub struct SearchContext<'a> {
    /// The action's data.
    pub data: &'a ActionData<'a>,
    /// Its rule evaluator.
    pub ev: &'a Evaluator<'a>,
    /// The settings.
    pub settings: &'a SearchSettings,
    /// Incremental learning: ExplainExperiences only explains experiences
    /// flagged here (`None`: all).
    pub explain_only: Option<&'a [bool]>,
    /// The run's number in the round log and the progress events.
    pub restart: usize,
    /// Where rounds are reported.
    pub progress: Option<&'a Progress>,
}

/// The bookkeeping of one run: caches, and REF's operator choice state
/// (which operators are applicable, the recent successes, the approximative
/// dropper's re-application).
struct Climb {
    approx: ApproxState,
    /// The operators with positive weight.
    ops: Vec<(OperatorKind, f64)>,
    applicable: Vec<bool>,
    /// Indices into `ops` of the operators that improved, oldest first.
    history: Vec<usize>,
    /// The approximative dropper to apply again next round.
    use_again: Option<usize>,
}

/// One round's candidates.
struct Round {
    operator: &'static str,
    /// Index into [`Climb::ops`] (REF's strategy only).
    op_index: Option<usize>,
    cands: Vec<Arc<Candidate>>,
}

impl Climb {
    fn new(settings: &SearchSettings) -> Climb {
        let ops = settings.weights.active();
        Climb {
            approx: ApproxState::default(),
            applicable: vec![true; ops.len()],
            ops,
            history: Vec::new(),
            use_again: None,
        }
    }

    /// REF's operator choice: the approximative dropper again if it is due,
    /// else an applicable operator drawn with probability ∝ its weight plus
    /// 0.5 per appearance among the last 20 successes. `None` when no
    /// operator is applicable.
    fn pick(&mut self, settings: &SearchSettings, rng: &mut ChaCha8Rng) -> Option<usize> {
        if let Some(i) = self.use_again {
            return Some(i);
        }
        let recent = &self.history[self.history.len().saturating_sub(20)..];
        let use_bonus = !settings.compat_history || self.history.len() >= 20;
        let w: Vec<f64> = self
            .ops
            .iter()
            .enumerate()
            .map(|(k, (_, w))| {
                if !self.applicable[k] {
                    0.0
                } else if use_bonus {
                    w + 0.5 * recent.iter().filter(|&&h| h == k).count() as f64
                } else {
                    *w
                }
            })
            .collect();
        let total: f64 = w.iter().sum();
        if total <= 0.0 {
            return None;
        }
        let mut x = rng.random::<f64>() * total;
        let mut pick = w.iter().rposition(|&v| v > 0.0).expect("positive weight");
        for (k, &v) in w.iter().enumerate() {
            if v > 0.0 && x < v {
                pick = k;
                break;
            }
            x -= v;
        }
        if self.ops[pick].0.is_approximative() {
            self.approx.reset();
        }
        Some(pick)
    }

    /// The candidates of operator `kind` on `state`.
    fn generate(
        &mut self,
        cx: &SearchContext,
        state: &SearchState,
        rng: &mut ChaCha8Rng,
        memo: &mut GenMemo,
        kind: OperatorKind,
    ) -> Vec<Arc<Candidate>> {
        let mut ctx = GenCtx {
            data: cx.data,
            state,
            rng,
            explain_only: cx.explain_only,
            approx: &mut self.approx,
            explain_limit: cx.settings.explain_limit,
        };
        memo.generate(kind, &mut ctx)
    }

    /// The next round's candidates; `None` when REF's strategy has no
    /// applicable operator left.
    fn next_round(
        &mut self,
        cx: &SearchContext,
        state: &SearchState,
        rng: &mut ChaCha8Rng,
        memo: &mut GenMemo,
    ) -> Option<Round> {
        match cx.settings.strategy {
            Strategy::Libprada => {
                let i = self.pick(cx.settings, rng)?;
                let kind = self.ops[i].0;
                Some(Round {
                    operator: kind.name(),
                    op_index: Some(i),
                    cands: self.generate(cx, state, rng, memo, kind),
                })
            }
            Strategy::Pzk => {
                // Every operator once, the approximative dropper replaced by
                // the exhaustive one.
                let mut kinds: Vec<OperatorKind> = Vec::new();
                for (k, _) in &self.ops {
                    let k = if k.is_approximative() {
                        OperatorKind::DropLiterals
                    } else {
                        *k
                    };
                    if !kinds.contains(&k) {
                        kinds.push(k);
                    }
                }
                let mut cands = Vec::new();
                for k in kinds {
                    cands.extend(self.generate(cx, state, rng, memo, k));
                }
                Some(Round {
                    operator: "all",
                    op_index: None,
                    cands,
                })
            }
        }
    }

    /// REF's bookkeeping after a round of operator `i`: an improvement makes
    /// every operator applicable again; a failed operator is switched off,
    /// except the approximative dropper, which is re-applied until it finds
    /// no candidates.
    fn after_round(&mut self, i: usize, improved: bool, no_candidates: bool) {
        self.use_again = None;
        if improved {
            self.applicable.iter_mut().for_each(|a| *a = true);
            self.history.push(i);
        } else if !no_candidates && self.ops[i].0.is_approximative() {
            self.use_again = Some(i);
        } else {
            self.applicable[i] = false;
        }
    }
}

/// Run the search from `state`.
pub fn run(cx: &SearchContext, state: SearchState, rng: &mut ChaCha8Rng) -> RunResult {
    run_with_cache(cx, state, rng, &mut Cache::default())
}

/// [`run`] with a cache of evaluated rules that outlives the run (runs on
/// the same data and evaluator may share it; the results do not depend on
/// what it holds).
///
/// With [`SearchSettings::kicks`] > 0 (REF's strategy only), a local
/// optimum is not the end: the best rule set found so far is perturbed (a
/// random rule removed, its experiences left to the default rule) and
/// climbed again, the better of the two kept; the run ends after `kicks`
/// perturbations in a row that found nothing better (iterated local search).
pub fn run_with_cache(
    cx: &SearchContext,
    state: SearchState,
    rng: &mut ChaCha8Rng,
    cache: &mut Cache,
) -> RunResult {
    let mut log = RunLog {
        t0: Instant::now(),
        name: cx.data.vocab.symbol(cx.data.action).name.clone(),
        rows: Vec::new(),
        rounds: 0,
    };
    let (mut best, mut stop) = climb(cx, state, rng, cache, &mut log);
    let kicks = if cx.settings.strategy == Strategy::Libprada {
        cx.settings.kicks
    } else {
        0
    };
    let mut failed = 0;
    while stop == StopReason::LocalOptimum && failed < kicks && !best.rules.is_empty() {
        let start = kick(cx, &best, rng);
        let (next, s) = climb(cx, start, rng, cache, &mut log);
        stop = s;
        if better(next.total.score, best.total.score) {
            best = next;
            failed = 0;
        } else {
            failed += 1;
        }
    }
    RunResult {
        state: best,
        rounds: log.rounds,
        stop,
        rows: log.rows,
    }
}

/// The rounds of one run, as counted and logged.
struct RunLog {
    t0: Instant,
    name: String,
    rows: Vec<RoundRow>,
    rounds: usize,
}

/// `state` without one of its rules, drawn uniformly.
fn kick(cx: &SearchContext, state: &SearchState, rng: &mut ChaCha8Rng) -> SearchState {
    let mut next = state.clone();
    let i = rng.random_range(0..state.rules.len());
    let remove = [RuleIdx::from(i)];
    if let Some(diff) = state.diff(&remove, &[]) {
        let ev = cx.ev;
        let plan = state.score_diff(cx.data, &ev.params, ev.scorer.as_ref(), &diff, &[]);
        next.apply(cx.data, &ev.params, ev.scorer.as_ref(), plan);
    }
    next
}

/// Hill-climb from `state` until no operator improves it (or a limit).
fn climb(
    cx: &SearchContext,
    mut state: SearchState,
    rng: &mut ChaCha8Rng,
    cache: &mut Cache,
    log: &mut RunLog,
) -> (SearchState, StopReason) {
    let (data, ev, settings) = (cx.data, cx.ev, cx.settings);
    let mut climb = Climb::new(settings);
    let stop = loop {
        if settings.cancel.as_ref().is_some_and(Cancel::is_cancelled) {
            break StopReason::Interrupted;
        }
        if settings.deadline.is_some_and(|d| Instant::now() >= d) {
            break StopReason::TimeLimit;
        }
        if log.rounds >= settings.max_rounds {
            break StopReason::RoundLimit;
        }
        let Some(round) = climb.next_round(cx, &state, rng, &mut cache.memo) else {
            break StopReason::LocalOptimum;
        };
        log.rounds += 1;
        let Some(scan) = scan_candidates(
            data,
            ev,
            &state,
            &round.cands,
            cache,
            settings.parallel,
            settings.deadline,
            false,
        ) else {
            break StopReason::TimeLimit;
        };
        // The first of the best candidates (the only plan kept).
        let best: Option<&Plan> = scan.plans.first();
        let best_score = best.map_or(f64::NEG_INFINITY, |b| b.score.score);
        let improved = best.is_some_and(|b| better(b.score.score, state.total.score));
        if let (true, Some(b)) = (improved, best) {
            state.apply(data, &ev.params, ev.scorer.as_ref(), b.clone());
        }
        if let Some(i) = round.op_index {
            climb.after_round(i, improved, round.cands.is_empty());
        }
        if settings.log {
            log.rows.push(RoundRow {
                action: log.name.clone(),
                restart: cx.restart,
                round: log.rounds,
                operator: round.operator,
                candidates: scan.scored,
                best_candidate: best_score,
                score: state.total.score,
                improved,
                rules: state.rules.len(),
                seconds: log.t0.elapsed().as_secs_f64(),
            });
        }
        if let Some(p) = cx.progress {
            p.report(&ProgressEvent::Round {
                action: &log.name,
                restart: cx.restart,
                round: log.rounds,
                score: state.total.score,
            });
        }
        if settings.strategy == Strategy::Pzk && !improved {
            break StopReason::LocalOptimum;
        }
    };
    (state, stop)
}
