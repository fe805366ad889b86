//! Evaluating a candidate rule: its coverage (from scratch, or incrementally
//! from a parent rule it refines), its outcomes and probabilities, and its
//! score term (docs/algorithm.md §7.1).
//!
//! A [`RuleEval`] is a pure function of the rule and the data, so it is
//! cached by canonical rule ([`RuleKey`]) for the whole run. It stores, for
//! every experience with at least one admissible substitution, the number of
//! substitutions (capped at [`SOL_CAP`] + 1) and up to [`SOL_CAP`] of them:
//! the substitutions of a refinement `r + L` are a subset of `r`'s, so a
//! refinement's coverage is computed by filtering its parent's stored
//! solutions (re-searching only experiences where the parent overflowed the
//! cap).

use crate::canon::{self, RuleKey};
use crate::coverage::RuleQuery;
use crate::data::ActionData;
use crate::ids::ExpId;
use crate::outcomes::{self, OutcomeParams, Sample};
use crate::rule::{Outcome, Rule};
use crate::score::{Moments, OutcomeTerm, RuleTerm, Score, ScoreParams, ScoreParts};
use hashbrown::HashMap;
use relkin_engine::{Atom, Literal, ObjectId, StateView, VarId};
use smallvec::SmallVec;
use std::hash::Hash;
use std::sync::{Arc, Mutex};

thread_local! {
    /// Per thread, the buffers candidate evaluations collect matches in.
    static SCRATCH: std::cell::RefCell<(Vec<Match>, Vec<ObjectId>)> =
        const { std::cell::RefCell::new((Vec::new(), Vec::new())) };
}

/// Number of substitutions stored per experience.
pub const SOL_CAP: usize = 8;

/// The substitutions of a rule in one experience.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Match {
    /// The experience.
    pub exp: ExpId,
    /// Number of substitutions, 1 ..= SOL_CAP + 1 (SOL_CAP + 1: more than
    /// SOL_CAP, and the stored ones are incomplete).
    pub count: u32,
    /// Offset of the stored substitutions in [`RuleEval::sols`].
    pub start: u32,
}

/// An evaluated rule.
#[derive(Clone, Debug)]
pub struct RuleEval {
    /// The rule in canonical form, with learned outcomes and probabilities
    /// (each outcome's `reward` = mean first reward of the experiences it
    /// covers; the noise reward likewise over those no other outcome covers).
    pub rule: Rule,
    /// The fingerprint of its key (action pattern and canonical context,
    /// which are `rule.action` and `rule.context`).
    pub fp: u128,
    /// Number of variables.
    pub nv: usize,
    /// Experiences with at least one substitution, by experience id.
    pub matches: Vec<Match>,
    /// Stored substitutions (`nv` objects each).
    pub sols: Vec<ObjectId>,
    /// Experiences covered uniquely (E_r), sorted.
    pub covered: Vec<ExpId>,
    /// Index into `matches` of each covered experience.
    pub covered_match: Vec<u32>,
    /// Does some experience have two or more substitutions?
    pub ambiguous: bool,
    /// The learned outcomes (shared with every rule of the same samples):
    /// its `rows` say, per non-noise outcome, which covered experiences
    /// (positions in `covered`) it covers.
    pub learned: Arc<outcomes::Learned>,
    /// The rule's score term.
    pub term: ScoreParts,
    /// Per reward function, the moments of E_r (shifted).
    pub moments: SmallVec<[Moments; 2]>,
}

impl RuleEval {
    /// The stored substitutions of a match.
    pub fn solutions(&self, m: &Match) -> impl Iterator<Item = &[ObjectId]> {
        let n = (m.count as usize).min(SOL_CAP);
        let (s, nv) = (m.start as usize, self.nv);
        // Rules without variables have empty substitutions, one per solution.
        (0..n).map(move |i| &self.sols[s + i * nv..s + (i + 1) * nv])
    }
    /// The unique substitution of the `i`-th covered experience.
    pub fn binding(&self, i: usize) -> &[ObjectId] {
        let m = &self.matches[self.covered_match[i] as usize];
        let s = m.start as usize;
        &self.sols[s..s + self.nv]
    }
}

/// How a candidate rule was built.
#[derive(Clone, Debug)]
pub enum Origin {
    /// Compute coverage over all experiences.
    Scratch,
    /// `parent` plus `added` literals (in the parent's numbering, a fresh
    /// variable numbered `parent.nv`), renumbered by `perm` (pre-canonical →
    /// canonical).
    Refine {
        /// The refined rule.
        parent: Arc<RuleEval>,
        /// The literals added (positive ones first).
        added: Vec<Literal>,
        /// Renaming to canonical numbering.
        perm: canon::Renaming,
    },
}

/// A candidate rule before evaluation (canonical, admissible).
#[derive(Clone, Debug)]
pub struct RuleSpec {
    /// Canonical identity.
    pub key: RuleKey,
    /// Its fingerprint.
    pub fp: u128,
    /// How to compute coverage.
    pub origin: Origin,
}

impl RuleSpec {
    /// A rule evaluated from scratch; `None` if inadmissible.
    pub fn scratch(action: Atom, context: Vec<Literal>) -> Option<RuleSpec> {
        if !canon::admissible(&action, &context) {
            return None;
        }
        let (context, _) = canon::canonicalize(&action, &context);
        let key = RuleKey { action, context };
        Some(RuleSpec {
            fp: key.fingerprint(),
            key,
            origin: Origin::Scratch,
        })
    }

    /// `parent` plus `added`; `None` if inadmissible, or if a literal is
    /// already there or contradicts the context.
    pub fn refine(parent: &Arc<RuleEval>, mut added: Vec<Literal>) -> Option<RuleSpec> {
        let ctx = &parent.rule.context;
        for (i, l) in added.iter().enumerate() {
            if ctx.contains(l) || canon::contradicts_any(l, ctx) || added[..i].contains(l) {
                return None;
            }
        }
        added.sort_by_key(canon::group);
        let mut pre: SmallVec<[Literal; 8]> = ctx.iter().cloned().collect();
        pre.extend(added.iter().cloned());
        let action = parent.rule.action.clone();
        if !canon::admissible(&action, &pre) {
            return None;
        }
        let (context, perm) = canon::canonicalize(&action, &pre);
        let simple = added.iter().all(|l| matches!(l, Literal::Pred { .. }));
        let origin = if simple {
            Origin::Refine {
                parent: parent.clone(),
                added,
                perm,
            }
        } else {
            Origin::Scratch
        };
        let key = RuleKey { action, context };
        Some(RuleSpec {
            fp: key.fingerprint(),
            key,
            origin,
        })
    }
}

/// The result of evaluating a spec.
#[derive(Clone, Debug)]
pub enum Evaluated {
    /// The rule covers at least one experience.
    Rule(Arc<RuleEval>),
    /// It covers none (or its term is not finite).
    Nothing,
    /// A refinement with exactly its parent's coverage: never an improvement
    /// (one more literal, same outcomes); not cached.
    Pruned,
}

/// Evaluates rules of one action.
pub struct Evaluator<'a> {
    /// The data.
    pub data: &'a ActionData<'a>,
    /// Score parameters.
    pub params: ScoreParams,
    /// The score function.
    pub scorer: Arc<dyn Score>,
    /// The function-literal gate (docs/algorithm.md §3.4).
    pub gate: bool,
    /// Outcome learning parameters.
    pub outcome: OutcomeParams,
    /// Learned outcome sets by (covered experiences, substitutions, `=?`
    /// atoms): rules with the same samples learn the same outcomes.
    memo: Mutex<HashMap<u128, Arc<outcomes::Learned>>>,
}

impl<'a> Evaluator<'a> {
    /// A new evaluator.
    pub fn new(data: &'a ActionData<'a>, params: &ScoreParams, gate: bool) -> Evaluator<'a> {
        Evaluator {
            data,
            scorer: params.scorer(),
            params: params.clone(),
            gate,
            outcome: OutcomeParams::new(params.alpha, params.p_min),
            memo: Mutex::new(HashMap::new()),
        }
    }

    /// Evaluate a candidate rule.
    pub fn evaluate(&self, spec: &RuleSpec) -> Evaluated {
        // The matches are collected in this thread's scratch buffers (most
        // candidates are pruned or cover nothing, and keep no copy); taken
        // out, so that no borrow is held while evaluating.
        let (mut matches, mut sols) = SCRATCH.with(|s| std::mem::take(&mut *s.borrow_mut()));
        matches.clear();
        sols.clear();
        let result = self.evaluate_with(spec, &mut matches, &mut sols);
        SCRATCH.with(|s| *s.borrow_mut() = (matches, sols));
        result
    }

    fn evaluate_with(
        &self,
        spec: &RuleSpec,
        matches: &mut Vec<Match>,
        sols: &mut Vec<ObjectId>,
    ) -> Evaluated {
        let nv = match &spec.origin {
            Origin::Refine {
                parent,
                added,
                perm,
            } if !self.gate => {
                match self.refine_matches(spec, parent, added, perm, matches, sols) {
                    Some(nv) => nv,
                    None => return Evaluated::Nothing,
                }
            }
            _ => match self.full_matches(&spec.key, matches, sols) {
                Some(nv) => nv,
                None => return Evaluated::Nothing,
            },
        };
        if let Origin::Refine { parent, added, .. } = &spec.origin {
            let fresh = added
                .iter()
                .flat_map(|l| l.var_iter())
                .any(|v| v.index() >= parent.nv);
            if !fresh {
                let same = matches.len() == parent.matches.len()
                    && matches
                        .iter()
                        .zip(&parent.matches)
                        .all(|(a, b)| a.exp == b.exp && a.count == b.count);
                if same {
                    return Evaluated::Pruned;
                }
            }
        }
        match self.finish(&spec.key, spec.fp, matches, sols, nv) {
            Some(e) => Evaluated::Rule(Arc::new(e)),
            None => Evaluated::Nothing,
        }
    }

    /// The matches of a rule over all experiences (into `matches`, `sols`);
    /// its number of variables.
    fn full_matches(
        &self,
        key: &RuleKey,
        matches: &mut Vec<Match>,
        sols: &mut Vec<ObjectId>,
    ) -> Option<usize> {
        let q = RuleQuery::from_parts(&key.action.args, &key.context, self.gate, &self.data.stats)?;
        let nv = q.num_vars();
        for e in self.data.ids() {
            let start = sols.len();
            let mut n = 0u32;
            q.for_each(self.data.pre(e), self.data.action_of(e), |b| {
                n += 1;
                if n as usize <= SOL_CAP {
                    sols.extend_from_slice(&b[..nv]);
                }
                (n as usize) <= SOL_CAP
            });
            if n > 0 {
                matches.push(Match {
                    exp: e,
                    count: n,
                    start: start as u32,
                });
            }
        }
        Some(nv)
    }

    /// The matches of a refinement, filtered from its parent's (into
    /// `matches`, `sols`); its number of variables.
    fn refine_matches(
        &self,
        spec: &RuleSpec,
        parent: &RuleEval,
        added: &[Literal],
        perm: &[VarId],
        matches: &mut Vec<Match>,
        sols: &mut Vec<ObjectId>,
    ) -> Option<usize> {
        let nv = canon::num_vars(&spec.key.action, &spec.key.context);
        let pre_nv = perm.len().max(parent.nv);
        let mut full: Option<RuleQuery> = None;
        let mut b: SmallVec<[ObjectId; 8]> = smallvec::smallvec![ObjectId::NONE; pre_nv];
        let mut found: SmallVec<[ObjectId; 64]> = SmallVec::new();
        for m in &parent.matches {
            let e = m.exp;
            let state = self.data.pre(e);
            let action = self.data.action_of(e);
            let start = sols.len();
            let mut n = 0u32;
            if m.count as usize > SOL_CAP {
                if full.is_none() {
                    full = Some(RuleQuery::from_parts(
                        &spec.key.action.args,
                        &spec.key.context,
                        false,
                        &self.data.stats,
                    )?);
                }
                let q = full.as_ref().expect("compiled");
                q.for_each(state, action, |x| {
                    n += 1;
                    if n as usize <= SOL_CAP {
                        sols.extend_from_slice(&x[..nv]);
                    }
                    (n as usize) <= SOL_CAP
                });
            } else {
                found.clear();
                let mut total = 0usize;
                for s in parent.solutions(m) {
                    b.iter_mut().for_each(|x| *x = ObjectId::NONE);
                    b[..parent.nv].copy_from_slice(s);
                    extend(state, action, added, 0, &mut b, &mut |x| {
                        total += 1;
                        if total <= SOL_CAP {
                            found.extend_from_slice(x);
                        }
                        total <= SOL_CAP
                    });
                    if total > SOL_CAP {
                        break;
                    }
                }
                n = total.min(SOL_CAP + 1) as u32;
                let kept = total.min(SOL_CAP);
                for x in (0..kept).map(|i| &found[i * pre_nv..(i + 1) * pre_nv]) {
                    let base = sols.len();
                    sols.resize(base + nv, ObjectId::NONE);
                    for (v, &o) in x.iter().enumerate() {
                        let t = perm.get(v).map_or(v, |p| p.index());
                        if t < nv {
                            sols[base + t] = o;
                        }
                    }
                }
            }
            if n > 0 {
                matches.push(Match {
                    exp: e,
                    count: n,
                    start: start as u32,
                });
            }
        }
        Some(nv)
    }

    /// The evaluated rule from its matches: unique coverage, outcomes, the
    /// likelihood and reward moments, and the score term; `None` if it
    /// covers nothing uniquely or its term is not finite.
    fn finish(
        &self,
        key: &RuleKey,
        fp: u128,
        matches: &[Match],
        sols: &[ObjectId],
        nv: usize,
    ) -> Option<RuleEval> {
        let (covered, covered_match, ambiguous) = unique_coverage(matches);
        if covered.is_empty() {
            return None;
        }
        let bindings: Vec<&[ObjectId]> = covered_match
            .iter()
            .map(|&m| {
                let s = matches[m as usize].start as usize;
                &sols[s..s + nv]
            })
            .collect();
        let learned = self.learned_outcomes(key, &covered, &bindings);
        let stats = self.covered_stats(&covered, &learned);
        let rule = self.rule_of(key, &learned, &stats);
        let term = self.term_of(&rule, &learned, &stats);
        if !term.score.is_finite() {
            return None;
        }
        Some(RuleEval {
            rule,
            fp,
            nv,
            matches: matches.to_vec(),
            sols: sols.to_vec(),
            covered,
            covered_match,
            ambiguous,
            learned,
            term,
            moments: stats.moments,
        })
    }

    /// The outcomes learned from the covered experiences (memoised by their
    /// samples: covered experiences, bindings and `=?` atoms).
    fn learned_outcomes(
        &self,
        key: &RuleKey,
        covered: &[ExpId],
        bindings: &[&[ObjectId]],
    ) -> Arc<outcomes::Learned> {
        let data = self.data;
        let any_value: Vec<Atom> = key
            .context
            .iter()
            .filter_map(|l| match l {
                Literal::AnyValue { atom } => Some(atom.clone()),
                _ => None,
            })
            .collect();
        let memo_key = {
            let mut h = crate::hash128::Fingerprinter::default();
            covered.hash(&mut h);
            for b in bindings {
                b.hash(&mut h);
            }
            any_value.hash(&mut h);
            h.finish128()
        };
        if let Some(l) = self
            .memo
            .lock()
            .ok()
            .and_then(|m| m.get(&memo_key).cloned())
        {
            return l;
        }
        let samples: Vec<Sample> = covered
            .iter()
            .zip(bindings)
            .map(|(&e, binding)| {
                let x = data.exp(e);
                Sample {
                    pre: data.pre(e),
                    post: data.post(e),
                    delta: &x.delta,
                    binding,
                    weight: x.weight,
                }
            })
            .collect();
        let l = Arc::new(outcomes::learn(
            data.vocab,
            &samples,
            &any_value,
            &self.outcome,
        ));
        if let Ok(mut m) = self.memo.lock() {
            if m.len() > 200_000 {
                m.clear();
            }
            m.insert(memo_key, l.clone());
        }
        l
    }

    /// The log-likelihood of the covered experiences under `learned`, and
    /// the (shifted) reward moments of the rule and of each outcome (the
    /// last entry: the noise outcome, over the experiences no other outcome
    /// covers).
    fn covered_stats(&self, covered: &[ExpId], learned: &outcomes::Learned) -> CoveredStats {
        let data = self.data;
        let nr = data.num_rewards;
        let k = learned.outcomes.len();
        let mut ll = 0.0;
        let mut moments: SmallVec<[Moments; 2]> = smallvec::smallvec![Moments::default(); nr];
        let mut per_outcome: Vec<SmallVec<[Moments; 2]>> =
            vec![smallvec::smallvec![Moments::default(); nr]; k + 1];
        let add = |m: &mut SmallVec<[Moments; 2]>, x: &crate::data::Exp| {
            for (r, mr) in m.iter_mut().enumerate() {
                mr.add(x.weight, x.rewards[r] - data.reward_shift[r]);
            }
        };
        for (i, &e) in covered.iter().enumerate() {
            let x = data.exp(e);
            let mut l = self.params.p_min * learned.noise;
            let mut any = false;
            for (o, row) in learned.rows.iter().enumerate() {
                if row.get(i) {
                    l += learned.probs[o];
                    any = true;
                    add(&mut per_outcome[o], x);
                }
            }
            if !any {
                add(&mut per_outcome[k], x);
            }
            ll += x.weight * l.ln();
            add(&mut moments, x);
        }
        CoveredStats {
            log_likelihood: ll,
            moments,
            per_outcome,
        }
    }

    /// The rule with its learned outcomes, each with its mean reward.
    fn rule_of(&self, key: &RuleKey, learned: &outcomes::Learned, stats: &CoveredStats) -> Rule {
        let shift = self.data.reward_shift[0];
        let mean = |m: &SmallVec<[Moments; 2]>| (m[0].w > 0.0).then(|| m[0].mean() + shift);
        let k = learned.outcomes.len();
        Rule {
            action: key.action.clone(),
            context: key.context.clone(),
            outcomes: learned
                .outcomes
                .iter()
                .zip(&learned.probs)
                .zip(&stats.per_outcome)
                .map(|((lits, &p), m)| Outcome {
                    literals: lits.clone(),
                    probability: p,
                    reward: mean(m),
                })
                .collect(),
            noise: learned.noise,
            noise_reward: mean(&stats.per_outcome[k]),
        }
    }

    /// The rule's score term.
    fn term_of(
        &self,
        rule: &Rule,
        learned: &outcomes::Learned,
        stats: &CoveredStats,
    ) -> ScoreParts {
        let data = self.data;
        let want = self.scorer.needs_outcome_rewards();
        let k = learned.outcomes.len();
        let outs: Vec<OutcomeTerm> = (0..=k)
            .map(|o| OutcomeTerm {
                probability: if o < k {
                    learned.probs[o]
                } else {
                    learned.noise
                },
                rewards: if want { &stats.per_outcome[o][..] } else { &[] },
            })
            .collect();
        self.scorer.rule(&RuleTerm {
            literals: rule.penalty(),
            log_likelihood: stats.log_likelihood,
            rewards: &stats.moments,
            outcomes: &outs,
            reward_shift: &data.reward_shift,
            reward_range: &data.reward_range,
        })
    }
}

/// What a rule's covered experiences contribute to its score.
struct CoveredStats {
    log_likelihood: f64,
    /// Per reward function, the moments of E_r (shifted).
    moments: SmallVec<[Moments; 2]>,
    /// Per outcome (the noise outcome last), per reward function.
    per_outcome: Vec<SmallVec<[Moments; 2]>>,
}

/// The experiences with exactly one substitution (sorted, as the matches
/// are), the index of each one's match, and whether some experience has
/// several.
fn unique_coverage(matches: &[Match]) -> (Vec<ExpId>, Vec<u32>, bool) {
    let mut covered = Vec::new();
    let mut covered_match = Vec::new();
    let mut ambiguous = false;
    for (i, m) in matches.iter().enumerate() {
        if m.count == 1 {
            covered.push(m.exp);
            covered_match.push(i as u32);
        } else {
            ambiguous = true;
        }
    }
    (covered, covered_match, ambiguous)
}

/// Extend binding `b` through `lits[i..]` (predicate literals; at most one
/// unbound variable per literal, bound to a non-action object), calling `f`
/// with each complete extension; `f` returns `false` to stop.
fn extend(
    state: StateView<'_>,
    action: &relkin_engine::GroundAtom,
    lits: &[Literal],
    i: usize,
    b: &mut [ObjectId],
    f: &mut dyn FnMut(&[ObjectId]) -> bool,
) -> bool {
    let Some(l) = lits.get(i) else {
        return f(b);
    };
    let Literal::Pred { atom, positive } = l else {
        return true;
    };
    // Resolve the arguments once: bound variables and objects now, the free
    // variable's positions (if any) per candidate object.
    let n = atom.args.len();
    let mut buf = [ObjectId::NONE; 8];
    let mut heap: Vec<ObjectId>;
    let args: &mut [ObjectId] = if n <= buf.len() {
        &mut buf[..n]
    } else {
        heap = vec![ObjectId::NONE; n];
        &mut heap[..]
    };
    let mut free: Option<VarId> = None;
    let mut free_mask = 0u64;
    for (p, t) in atom.args.iter().enumerate() {
        match t.as_var() {
            Some(v) => {
                let o = b[v.index()];
                if o == ObjectId::NONE && free.is_none_or(|f| f == v) {
                    free = Some(v);
                    free_mask |= 1 << p.min(63);
                } else {
                    args[p] = o;
                }
            }
            None => args[p] = t.as_obj().expect("object"),
        }
    }
    match free {
        None => {
            if state.contains(atom.symbol, args) == *positive {
                extend(state, action, lits, i + 1, b, f)
            } else {
                true
            }
        }
        Some(v) => {
            for &o in state.objects() {
                if action.args.contains(&o) {
                    continue;
                }
                for (p, a) in args.iter_mut().enumerate() {
                    if free_mask & (1 << p.min(63)) != 0 {
                        *a = o;
                    }
                }
                if state.contains(atom.symbol, args) != *positive {
                    continue;
                }
                b[v.index()] = o;
                if !extend(state, action, lits, i + 1, b, f) {
                    b[v.index()] = ObjectId::NONE;
                    return false;
                }
            }
            b[v.index()] = ObjectId::NONE;
            true
        }
    }
}
