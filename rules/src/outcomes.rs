//! Outcomes: lifting changes, outcome coverage, probabilities and the outcome
//! search (docs/algorithm.md §3.6, §4).
//!
//! Outcome `O` of a rule with substitution `σ` covers an experience iff every
//! literal of `σ(O)` agrees with the post-state (positive atoms true, negated
//! atoms false, `=v` equal to the post value, `+=d` giving post = clamp(pre +
//! d)) and every changed atom Δ(e) is mentioned by `σ(O)`. The noise outcome
//! covers everything. Probabilities maximise
//! `ℓ(p) = Σ_e w_e log(Σ_{o covers e} p_o + [no o covers e]·p_min·p_noise)`:
//! weighted counts when no experience is covered by two outcomes, EM
//! otherwise. The outcome search is deterministic steepest ascent over
//! merges (union of two non-contradicting outcomes) and removals (of an
//! outcome whose coverage another outcome's contains), scored by
//! `ℓ − α·#literals` of the candidate itself (REF's one-step-late penalty is
//! not replicated).

use crate::bits::Bits;
use crate::canon;
use relkin_engine::{
    Atom, Cmp, GroundAtom, Literal, ObjectId, Range, StateView, Term, Value, VarId, Vocabulary,
};

/// One experience as seen by outcome learning.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    /// Pre-state.
    pub pre: StateView<'a>,
    /// Post-state.
    pub post: StateView<'a>,
    /// Δ(e), sorted.
    pub delta: &'a [GroundAtom],
    /// The rule's unique substitution (indexed by variable).
    pub binding: &'a [ObjectId],
    /// Weight.
    pub weight: f64,
}

/// Ground a lifted atom under a binding (`None` if a variable is unbound).
#[inline]
pub fn ground(atom: &Atom, b: &[ObjectId]) -> Option<GroundAtom> {
    let mut args = smallvec::SmallVec::new();
    for t in &atom.args {
        let o = match (t.as_var(), t.as_obj()) {
            (Some(v), _) => *b.get(v.index())?,
            (_, Some(o)) => o,
            _ => return None,
        };
        if o == ObjectId::NONE {
            return None;
        }
        args.push(o);
    }
    Some(GroundAtom {
        symbol: atom.symbol,
        args,
    })
}

fn clamp(vocab: &Vocabulary, g: &GroundAtom, v: f64) -> f64 {
    match &vocab.symbol(g.symbol).range {
        Range::IntegerSet(vals) if !vals.is_empty() => {
            let lo = *vals.iter().min().expect("non-empty") as f64;
            let hi = *vals.iter().max().expect("non-empty") as f64;
            v.clamp(lo, hi)
        }
        _ => v,
    }
}

/// Does the ground literal agree with the post-state (given the pre-state for
/// offsets)?
fn agrees(
    vocab: &Vocabulary,
    l: &Literal,
    g: &GroundAtom,
    pre: StateView,
    post: StateView,
) -> bool {
    match l {
        Literal::Pred { positive, .. } => post.contains(g.symbol, &g.args) == *positive,
        Literal::Cmp { cmp, value, .. } => post
            .value(g.symbol, &g.args)
            .is_some_and(|v| cmp.holds(v, *value)),
        Literal::Offset { delta, .. } => {
            match (pre.value(g.symbol, &g.args), post.value(g.symbol, &g.args)) {
                (Some(a), Some(b)) => {
                    Cmp::Eq.holds(b, Value(clamp(vocab, g, a.get() + delta.get())))
                }
                _ => false,
            }
        }
        _ => false,
    }
}

/// Per sample: do all literals agree, and which Δ atoms (bit mask over the
/// sample's Δ positions; `u64::MAX` marks "more than 64, test exactly") they
/// mention.
fn profile(vocab: &Vocabulary, lits: &[Literal], s: &Sample) -> (bool, u64) {
    let mut mask = 0u64;
    for l in lits {
        let Some(atom) = l.atom() else {
            return (false, 0);
        };
        let Some(g) = ground(atom, s.binding) else {
            return (false, 0);
        };
        if !agrees(vocab, l, &g, s.pre, s.post) {
            return (false, 0);
        }
        if let Ok(k) = s.delta.binary_search(&g)
            && k < 64
        {
            mask |= 1 << k;
        }
    }
    (true, mask)
}

#[inline]
fn full_mask(n: usize) -> u64 {
    if n >= 64 { u64::MAX } else { (1u64 << n) - 1 }
}

/// Does outcome `lits` (over the rule's variables) cover the sample?
pub fn covers(vocab: &Vocabulary, lits: &[Literal], s: &Sample) -> bool {
    if s.delta.len() > lits.len() {
        return false;
    }
    let (ok, mask) = profile(vocab, lits, s);
    if !ok {
        return false;
    }
    covers_agreeing(lits, s, mask)
}

/// Does `lits` cover the sample *strictly*: cover it, with every literal one
/// of the experience's changes? An outcome that re-asserts facts that already
/// held (`+revolute(X,Y)` on a joint that is already open) covers a no-change
/// experience, but not strictly (docs/algorithm.md §3.6; docs/lab-notes.md §2.6).
pub fn covers_strictly(vocab: &Vocabulary, lits: &[Literal], s: &Sample) -> bool {
    only_changes(lits, s) && covers(vocab, lits, s)
}

/// Is every literal of `lits` (under the sample's binding) one of the
/// experience's changes, and every change one of them? The part of
/// [`covers_strictly`] to test on an outcome already known to cover.
pub fn only_changes(lits: &[Literal], s: &Sample) -> bool {
    lits.len() == s.delta.len()
        && lits.iter().all(|l| {
            l.atom()
                .and_then(|a| ground(a, s.binding))
                .is_some_and(|g| s.delta.binary_search(&g).is_ok())
        })
}

/// Does `lits`, which agrees with the sample and explains the changes in
/// `mask` (the first 64), cover it?
#[inline]
fn covers_agreeing(lits: &[Literal], s: &Sample, mask: u64) -> bool {
    if s.delta.len() <= 64 {
        mask == full_mask(s.delta.len())
    } else {
        covers_exact(lits, s)
    }
}

fn covers_exact(lits: &[Literal], s: &Sample) -> bool {
    let mut hit = vec![false; s.delta.len()];
    for l in lits {
        if let Some(g) = l.atom().and_then(|a| ground(a, s.binding))
            && let Ok(k) = s.delta.binary_search(&g)
        {
            hit[k] = true;
        }
    }
    hit.iter().all(|&h| h)
}

/// Lift Δ(e) with the inverse of the substitution: objects become the lowest
/// variable bound to them; literals mentioning an unbound object are dropped.
/// Function changes become `f(args) += d` when `f(args) =?` is in the context
/// (`any_value`), else `f(args) = v'`.
pub fn lift(vocab: &Vocabulary, s: &Sample, any_value: &[Atom]) -> Vec<Literal> {
    let mut out = Vec::with_capacity(s.delta.len());
    'atoms: for g in s.delta {
        let mut args = smallvec::SmallVec::<[Term; 3]>::new();
        for &o in &g.args {
            match s.binding.iter().position(|&b| b == o) {
                Some(v) => args.push(Term::var(VarId(v as u32))),
                None => continue 'atoms,
            }
        }
        let atom = Atom {
            symbol: g.symbol,
            args,
        };
        if vocab.symbol(g.symbol).is_function() {
            let (Some(a), Some(b)) = (
                s.pre.value(g.symbol, &g.args),
                s.post.value(g.symbol, &g.args),
            ) else {
                continue;
            };
            if any_value.contains(&atom) {
                out.push(Literal::Offset {
                    atom,
                    delta: Value(b.get() - a.get()),
                });
            } else {
                out.push(Literal::Cmp {
                    atom,
                    cmp: Cmp::Eq,
                    value: b,
                });
            }
        } else {
            let positive = s.post.contains(g.symbol, &g.args);
            out.push(Literal::Pred { atom, positive });
        }
    }
    out.sort();
    out.dedup();
    out
}

/// Fitted probabilities.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// Per non-noise outcome.
    pub probs: Vec<f64>,
    /// Noise probability.
    pub noise: f64,
    /// The objective ℓ at the optimum.
    pub log_likelihood: f64,
}

/// Maximise ℓ(p) (see the module docs) for coverage `rows` over samples with
/// weights `w`. Exact counts when rows are disjoint; EM otherwise.
#[allow(clippy::needless_range_loop)]
pub fn fit(rows: &[Bits], w: &[f64], p_min: f64) -> Fit {
    let n = w.len();
    let k = rows.len();
    let total: f64 = w.iter().sum();
    if total <= 0.0 {
        return Fit {
            probs: vec![0.0; k],
            noise: 1.0,
            log_likelihood: 0.0,
        };
    }
    // Per sample: covering outcomes.
    let mut cov: Vec<smallvec::SmallVec<[u32; 2]>> = vec![Default::default(); n];
    for (o, r) in rows.iter().enumerate() {
        for e in r.ones() {
            cov[e].push(o as u32);
        }
    }
    let disjoint = cov.iter().all(|c| c.len() <= 1);
    let mut p = vec![0.0; k];
    let mut noise = 0.0;
    for e in 0..n {
        if cov[e].is_empty() {
            noise += w[e];
        } else {
            let share = w[e] / cov[e].len() as f64;
            for &o in &cov[e] {
                p[o as usize] += share;
            }
        }
    }
    for x in &mut p {
        *x /= total;
    }
    noise /= total;
    let ll = |p: &[f64], noise: f64| -> f64 {
        let mut s = 0.0;
        for e in 0..n {
            if w[e] == 0.0 {
                continue;
            }
            let l = if cov[e].is_empty() {
                p_min * noise
            } else {
                cov[e].iter().map(|&o| p[o as usize]).sum()
            };
            s += w[e] * l.ln();
        }
        s
    };
    if !disjoint {
        // EM for the mixture proportions; components that converge to the
        // boundary (KKT: gradient below the multiplier) are set to 0, which
        // EM itself only approaches sublinearly.
        let mut q = vec![0.0; k];
        let mut fixed_zero = vec![false; k];
        for _pass in 0..20 {
            for _ in 0..5_000 {
                q.iter_mut().for_each(|x| *x = 0.0);
                for e in 0..n {
                    if cov[e].is_empty() {
                        continue;
                    }
                    let z: f64 = cov[e].iter().map(|&o| p[o as usize]).sum();
                    if z <= 0.0 {
                        continue;
                    }
                    for &o in &cov[e] {
                        q[o as usize] += w[e] * p[o as usize] / z;
                    }
                }
                let mut change: f64 = 0.0;
                for o in 0..k {
                    let nv = if fixed_zero[o] { 0.0 } else { q[o] / total };
                    change = change.max((nv - p[o]).abs());
                    p[o] = nv;
                }
                if change < 1e-15 {
                    break;
                }
            }
            // Gradient ∂ℓ/∂p_o = Σ_e w_e C[o][e] / L(e); the multiplier is Σ w.
            let mut g = vec![0.0; k];
            for e in 0..n {
                if cov[e].is_empty() {
                    continue;
                }
                let z: f64 = cov[e].iter().map(|&o| p[o as usize]).sum();
                if z > 0.0 {
                    for &o in &cov[e] {
                        g[o as usize] += w[e] / z;
                    }
                }
            }
            let mut changed = false;
            for o in 0..k {
                if !fixed_zero[o] && p[o] > 0.0 && p[o] < 1e-3 && g[o] < total * (1.0 - 1e-4) {
                    fixed_zero[o] = true;
                    p[o] = 0.0;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
            let s: f64 = p.iter().sum();
            let target = 1.0 - noise;
            if s > 0.0 {
                p.iter_mut().for_each(|x| *x *= target / s);
            }
        }
    }
    let log_likelihood = ll(&p, noise);
    Fit {
        probs: p,
        noise,
        log_likelihood,
    }
}

/// Parameters of outcome learning ([`OutcomeParams::new`], then the
/// `with_*` methods).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct OutcomeParams {
    /// Penalty per outcome literal.
    pub alpha: f64,
    /// Noise state probability.
    pub p_min: f64,
    /// Cap on the number of distinct initial outcomes (the most frequent are
    /// kept, the rest start as noise).
    pub max_initial: usize,
}

impl OutcomeParams {
    /// Penalty `alpha` per outcome literal, noise state probability `p_min`,
    /// at most 64 initial outcomes.
    pub fn new(alpha: f64, p_min: f64) -> OutcomeParams {
        OutcomeParams {
            alpha,
            p_min,
            max_initial: 64,
        }
    }
}

crate::builder::with_setters!(OutcomeParams {
    /// Set the penalty per outcome literal.
    with_alpha => alpha: f64,
    /// Set the noise state probability.
    with_p_min => p_min: f64,
    /// Set the cap on distinct initial outcomes.
    with_max_initial => max_initial: usize,
});

/// A learned outcome set.
#[derive(Clone, Debug, PartialEq)]
pub struct Learned {
    /// Non-noise outcomes, by decreasing probability.
    pub outcomes: Vec<Vec<Literal>>,
    /// Their probabilities.
    pub probs: Vec<f64>,
    /// The noise probability (with REF's 1e-5 floor when p_min > 0).
    pub noise: f64,
    /// Coverage row of each non-noise outcome over the samples.
    pub rows: Vec<Bits>,
}

struct Cand {
    lits: Vec<Literal>,
    agree: Bits,
    mask: Vec<u64>,
    row: Bits,
}

fn make_cand(vocab: &Vocabulary, lits: Vec<Literal>, samples: &[Sample]) -> Cand {
    let n = samples.len();
    let mut agree = Bits::zeros(n);
    let mut mask = vec![0u64; n];
    let mut row = Bits::zeros(n);
    for (e, s) in samples.iter().enumerate() {
        let (ok, m) = profile(vocab, &lits, s);
        agree.set(e, ok);
        mask[e] = m;
        if ok {
            row.set(e, covers_agreeing(&lits, s, m));
        }
    }
    Cand {
        lits,
        agree,
        mask,
        row,
    }
}

fn merge_cand(a: &Cand, b: &Cand, samples: &[Sample], lits: Vec<Literal>) -> Cand {
    let n = samples.len();
    let agree = a.agree.and(&b.agree);
    let mut mask = vec![0u64; n];
    let mut row = Bits::zeros(n);
    for e in agree.ones() {
        let m = a.mask[e] | b.mask[e];
        mask[e] = m;
        row.set(e, covers_agreeing(&lits, &samples[e], m));
    }
    Cand {
        lits,
        agree,
        mask,
        row,
    }
}

fn set_score(set: &[usize], pool: &[Cand], w: &[f64], p: &OutcomeParams) -> (f64, Fit) {
    let rows: Vec<Bits> = set.iter().map(|&i| pool[i].row.clone()).collect();
    let f = fit(&rows, w, p.p_min);
    let lits: usize = set.iter().map(|&i| pool[i].lits.len()).sum();
    (f.log_likelihood - p.alpha * lits as f64, f)
}

/// Trim: drop outcomes covering nothing, fit, drop outcomes with p < 1e-14, refit.
fn trim(set: &mut Vec<usize>, pool: &[Cand], w: &[f64], p: &OutcomeParams) -> (f64, Fit) {
    set.retain(|&i| !pool[i].row.none());
    let (mut s, mut f) = set_score(set, pool, w, p);
    if f.probs.iter().any(|&x| x.abs() < 1e-14) {
        let keep: Vec<usize> = set
            .iter()
            .zip(&f.probs)
            .filter(|(_, x)| x.abs() >= 1e-14)
            .map(|(&i, _)| i)
            .collect();
        *set = keep;
        (s, f) = set_score(set, pool, w, p);
    }
    (s, f)
}

/// Learn outcomes and probabilities for a rule from its covered samples.
/// `any_value` are the `f(args) =?` atoms of its context.
pub fn learn(
    vocab: &Vocabulary,
    samples: &[Sample],
    any_value: &[Atom],
    p: &OutcomeParams,
) -> Learned {
    let w: Vec<f64> = samples.iter().map(|s| s.weight).collect();
    // Initial outcomes: distinct lifted changes, most frequent first.
    let mut initial: Vec<(Vec<Literal>, f64, usize)> = Vec::new();
    let mut index: hashbrown::HashMap<Vec<Literal>, usize> = hashbrown::HashMap::new();
    for (e, s) in samples.iter().enumerate() {
        let o = lift(vocab, s, any_value);
        match index.get(&o) {
            Some(&k) => initial[k].1 += s.weight,
            None => {
                index.insert(o.clone(), initial.len());
                initial.push((o, s.weight, e));
            }
        }
    }
    if initial.len() > p.max_initial {
        initial.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.2.cmp(&b.2)));
        initial.truncate(p.max_initial);
        initial.sort_by_key(|x| x.2);
    }
    let mut pool: Vec<Cand> = initial
        .into_iter()
        .map(|(o, _, _)| make_cand(vocab, o, samples))
        .collect();
    let mut set: Vec<usize> = (0..pool.len()).collect();
    let (mut best, mut best_fit) = trim(&mut set, &pool, &w, p);
    let mut known: hashbrown::HashMap<Vec<Literal>, usize> = pool
        .iter()
        .enumerate()
        .map(|(i, c)| (c.lits.clone(), i))
        .collect();
    // Steepest ascent over merges and removals.
    for _step in 0..1000 {
        let mut cands: Vec<Vec<usize>> = Vec::new();
        for a in 0..set.len() {
            for b in a + 1..set.len() {
                let (x, y) = (&pool[set[a]], &pool[set[b]]);
                if x.lits.iter().any(|l| canon::contradicts_any(l, &y.lits)) {
                    continue;
                }
                let mut u = x.lits.clone();
                u.extend(y.lits.iter().cloned());
                u.sort();
                u.dedup();
                let id = match known.get(&u) {
                    Some(&i) => i,
                    None => {
                        let c = merge_cand(x, y, samples, u.clone());
                        pool.push(c);
                        known.insert(u, pool.len() - 1);
                        pool.len() - 1
                    }
                };
                let mut next: Vec<usize> = set.clone();
                next[a] = id;
                next.remove(b);
                let mut seen = Vec::new();
                next.retain(|i| {
                    if seen.contains(i) {
                        false
                    } else {
                        seen.push(*i);
                        true
                    }
                });
                cands.push(next);
            }
        }
        for a in 0..set.len() {
            let overlapped =
                (0..set.len()).any(|b| b != a && pool[set[a]].row.is_subset(&pool[set[b]].row));
            if overlapped {
                let mut next = set.clone();
                next.remove(a);
                cands.push(next);
            }
        }
        let mut winner: Option<(f64, Vec<usize>, Fit)> = None;
        for mut c in cands {
            let (s, f) = trim(&mut c, &pool, &w, p);
            if winner.as_ref().is_none_or(|(b, _, _)| s > *b) {
                winner = Some((s, c, f));
            }
        }
        match winner {
            Some((s, c, f)) if s > best + 1e-12 * best.abs().max(1e-300) => {
                best = s;
                set = c;
                best_fit = f;
            }
            _ => break,
        }
        if set.is_empty() {
            break;
        }
    }
    // Finalise: order by decreasing probability, REF's noise floor.
    let mut order: Vec<usize> = (0..set.len()).collect();
    order.sort_by(|&a, &b| {
        best_fit.probs[b]
            .total_cmp(&best_fit.probs[a])
            .then(a.cmp(&b))
    });
    let mut probs: Vec<f64> = order.iter().map(|&i| best_fit.probs[i]).collect();
    let mut noise = best_fit.noise;
    noise_floor(&mut probs, &mut noise, p.p_min);
    let outcomes = order.iter().map(|&i| pool[set[i]].lits.clone()).collect();
    let rows = order.iter().map(|&i| pool[set[i]].row.clone()).collect();
    Learned {
        outcomes,
        probs,
        noise,
        rows,
    }
}

/// REF's noise floor on fitted probabilities: with `p_min > 0` the noise
/// outcome gets 1e-5 more, taken from the most probable outcome that can
/// spare it (ties: the lower index), whatever order `probs` is in.
pub fn noise_floor(probs: &mut [f64], noise: &mut f64, p_min: f64) {
    if p_min > 0.0 {
        *noise += 1e-5;
        let donor = (0..probs.len())
            .filter(|&o| probs[o] > 1e-5)
            .min_by(|&a, &b| probs[b].total_cmp(&probs[a]).then(a.cmp(&b)));
        match donor {
            Some(o) => probs[o] -= 1e-5,
            None => *noise -= 1e-5,
        }
    }
}
