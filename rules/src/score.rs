//! Scores of rule sets: Pasula's (PZK Eq. 3 as realised in libPRADA) and the
//! task-sensitive score (Höfer et al., ICRA 2014 Eq. 4, as realised in
//! mbrrl2's `WeightVarianceScoreFunction`); docs/algorithm.md §5.
//!
//! Every score is a sum of per-rule terms plus one term per default rule, so
//! the learner can score a candidate rule set by replacing only the terms of
//! the rules it touches. The [`Score`] trait receives each term's sufficient
//! statistics ([`RuleTerm`], [`DefaultTerm`]) and returns its
//! [`ScoreParts`]; users can implement their own.
//!
//! Likelihood (fixed by the NID semantics, computed by the learner with
//! [`ScoreParams::p_min`] and [`ScoreParams::p_min_nid`]):
//! * an experience explained by a non-default rule: `Σ_{o covers e} p_o +
//!   p_min·p_noise` (the noise term always added);
//! * one explained by the default rule: `p_nochange·100·p_min_nid` if nothing
//!   changed, else `p_noise·p_min_nid`.

use crate::builder::with_setters;
use crate::coverage::explaining_rule;
use crate::data::delta_of;
use crate::outcomes::{self, Sample};
use crate::rule::{DefaultRule, RuleSet};
use relkin_engine::{ExperienceSet, SymbolId, Vocabulary};
use std::collections::BTreeMap;
use std::fmt;
use std::ops::{Add, AddAssign, Sub};
use std::sync::Arc;

/// A score and its parts: `score = log_likelihood − penalty − variance`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ScoreParts {
    /// The score (higher is better).
    pub score: f64,
    /// Σ_e w_e log L(e).
    pub log_likelihood: f64,
    /// The complexity penalty as subtracted, i.e. α·PEN (not PEN).
    pub penalty: f64,
    /// Every reward-variance term as subtracted (β·Σ Var … of the
    /// task-sensitive score, including its default-rule, per-outcome and
    /// low-reward terms); 0 for Pasula's score.
    pub variance: f64,
}

impl ScoreParts {
    /// Parts from a log-likelihood, a penalty and a variance term.
    pub fn new(log_likelihood: f64, penalty: f64, variance: f64) -> ScoreParts {
        ScoreParts {
            score: log_likelihood - penalty - variance,
            log_likelihood,
            penalty,
            variance,
        }
    }
}

impl Add for ScoreParts {
    type Output = ScoreParts;
    fn add(self, o: ScoreParts) -> ScoreParts {
        ScoreParts {
            score: self.score + o.score,
            log_likelihood: self.log_likelihood + o.log_likelihood,
            penalty: self.penalty + o.penalty,
            variance: self.variance + o.variance,
        }
    }
}
impl AddAssign for ScoreParts {
    fn add_assign(&mut self, o: ScoreParts) {
        *self = *self + o;
    }
}
impl Sub for ScoreParts {
    type Output = ScoreParts;
    fn sub(self, o: ScoreParts) -> ScoreParts {
        ScoreParts {
            score: self.score - o.score,
            log_likelihood: self.log_likelihood - o.log_likelihood,
            penalty: self.penalty - o.penalty,
            variance: self.variance - o.variance,
        }
    }
}

/// Weighted moments of a reward multiset, of values shifted by a constant
/// (the variance does not depend on the shift; the shift keeps constant
/// rewards at exactly zero variance).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Moments {
    /// Σ w.
    pub w: f64,
    /// Σ w·(ρ − shift).
    pub s1: f64,
    /// Σ w·(ρ − shift)².
    pub s2: f64,
}

/// Population or sample variance.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Variance {
    /// Σ w(ρ − m)² / Σ w (REF's choice).
    #[default]
    Population,
    /// Σ w(ρ − m)² / (Σ w − 1), frequency weights (the paper's wording); 0
    /// when Σ w ≤ 1.
    Sample,
}

impl Moments {
    /// Add a value `x` (already shifted) with weight `w`.
    #[inline]
    pub fn add(&mut self, w: f64, x: f64) {
        self.w += w;
        self.s1 += w * x;
        self.s2 += w * x * x;
    }
    /// Remove a value added before.
    #[inline]
    pub fn remove(&mut self, w: f64, x: f64) {
        self.w -= w;
        self.s1 -= w * x;
        self.s2 -= w * x * x;
    }
    /// The weighted mean of the shifted values.
    pub fn mean(&self) -> f64 {
        if self.w > 0.0 { self.s1 / self.w } else { 0.0 }
    }
    /// The variance of the kind given (0 for empty multisets).
    pub fn variance(&self, kind: Variance) -> f64 {
        if self.w <= 1e-12 {
            return 0.0;
        }
        let m = self.s1 / self.w;
        let ss = self.s2 - self.s1 * m;
        // Sums of identical values cancel only up to rounding.
        let ss = if ss <= 1e-12 * self.s2.abs() { 0.0 } else { ss };
        match kind {
            Variance::Population => ss / self.w,
            Variance::Sample => {
                if self.w <= 1.0 {
                    0.0
                } else {
                    ss / (self.w - 1.0)
                }
            }
        }
    }
}

/// One outcome's statistics within a [`RuleTerm`] or [`DefaultTerm`].
#[derive(Clone, Copy, Debug)]
pub struct OutcomeTerm<'a> {
    /// The outcome's probability.
    pub probability: f64,
    /// Per reward function, the moments of the experiences it covers (for
    /// the noise outcome: those no other outcome covers). Empty unless the
    /// score asks for them ([`Score::needs_outcome_rewards`]).
    pub rewards: &'a [Moments],
}

/// The sufficient statistics of a non-default rule's term.
#[derive(Clone, Copy, Debug)]
pub struct RuleTerm<'a> {
    /// PEN(r): literals in the context and in the outcomes.
    pub literals: usize,
    /// Σ_{e ∈ E_r} w_e log L(e).
    pub log_likelihood: f64,
    /// Per reward function, the moments of E_r.
    pub rewards: &'a [Moments],
    /// Outcomes, the noise outcome last.
    pub outcomes: &'a [OutcomeTerm<'a>],
    /// The shift of the moments, per reward function.
    pub reward_shift: &'a [f64],
    /// The smallest and largest reward of the data, per reward function.
    pub reward_range: &'a [(f64, f64)],
}

/// The sufficient statistics of a default rule's term.
#[derive(Clone, Copy, Debug)]
pub struct DefaultTerm<'a> {
    /// Σ_{e ∈ E_0} w_e log L(e).
    pub log_likelihood: f64,
    /// Per reward function, the moments of E_0.
    pub rewards: &'a [Moments],
    /// The no-change and the noise outcome; the no-change outcome covers the
    /// no-change experiences of E_0, the noise outcome the others.
    pub outcomes: &'a [OutcomeTerm<'a>; 2],
    /// The shift of the moments, per reward function.
    pub reward_shift: &'a [f64],
    /// The smallest and largest reward of the data, per reward function.
    pub reward_range: &'a [(f64, f64)],
}

/// A score function made of per-rule terms. The log-likelihood is computed
/// by the learner; a score adds its penalty and variance terms.
pub trait Score: Send + Sync + fmt::Debug {
    /// The term of a non-default rule.
    fn rule(&self, t: &RuleTerm) -> ScoreParts;
    /// The term of a default rule.
    fn default_rule(&self, t: &DefaultTerm) -> ScoreParts;
    /// Does the score read per-outcome reward moments?
    fn needs_outcome_rewards(&self) -> bool {
        false
    }
}

/// Pasula's score: log-likelihood − α·PEN.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pasula {
    /// Penalty weight α.
    pub alpha: f64,
}

impl Score for Pasula {
    fn rule(&self, t: &RuleTerm) -> ScoreParts {
        ScoreParts::new(t.log_likelihood, self.alpha * t.literals as f64, 0.0)
    }
    fn default_rule(&self, t: &DefaultTerm) -> ScoreParts {
        ScoreParts::new(t.log_likelihood, 0.0, 0.0)
    }
}

/// Parameters of the task-sensitive score ([`TsParams::new`], then the
/// `with_*` methods).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct TsParams {
    /// One β per reward function: the weight of Σ_r Var(E_r).
    pub betas: Vec<f64>,
    /// λ_NID: extra factor on the default rule's variance, so that its term
    /// is β·λ_NID·Var(E_0). REF's task-sensitive demo passes λ_NID = 100·β
    /// (β then enters twice: the default rule's variance weighs 100·β²);
    /// [`TsParams::new`] uses that, to reproduce the reference's results.
    pub nid_factor: f64,
    /// Population (REF) or sample (the paper's wording) variance.
    pub variance: Variance,
    /// β_out: weight of the per-outcome variances Σ_r Σ_o Var(E_{r,o}) (0 in
    /// the demos), applied to every reward function.
    pub beta_outcome: f64,
    /// β_neg: weight of the low-reward term Σ_r Σ_o (1 − p_o)·ā_{r,o} with ā
    /// the mean normalised reward (ρ − ρ_min)/(ρ_max − ρ_min) of E_{r,o} for
    /// the first reward function (the intended reading; REF's range quirks
    /// are not reproduced). 0 in every shipped configuration.
    pub beta_negrew: f64,
    /// Multiply the default rule's variance by its total experience weight.
    pub weigh_nid_by_no_exp: bool,
}

impl TsParams {
    /// One reward function with weight `beta`, λ_NID = 100·β (REF's demo),
    /// population variance, no outcome or low-reward term.
    pub fn new(beta: f64) -> TsParams {
        TsParams {
            betas: vec![beta],
            nid_factor: 100.0 * beta,
            variance: Variance::Population,
            beta_outcome: 0.0,
            beta_negrew: 0.0,
            weigh_nid_by_no_exp: false,
        }
    }
}

with_setters!(TsParams {
    /// Set the β of every reward function.
    with_betas => betas: Vec<f64>,
    /// Set λ_NID.
    with_nid_factor => nid_factor: f64,
    /// Set the kind of variance.
    with_variance => variance: Variance,
    /// Set β_out.
    with_beta_outcome => beta_outcome: f64,
    /// Set β_neg.
    with_beta_negrew => beta_negrew: f64,
    /// Multiply the default rule's variance by its experience weight (or not).
    with_weigh_nid_by_no_exp => weigh_nid_by_no_exp: bool,
});

/// The task-sensitive score.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskSensitive {
    /// Penalty weight α.
    pub alpha: f64,
    /// The variance terms.
    pub params: TsParams,
}

impl TaskSensitive {
    fn neg_term(&self, outcomes: &[OutcomeTerm], shift: &[f64], range: &[(f64, f64)]) -> f64 {
        if self.params.beta_negrew == 0.0 || shift.is_empty() {
            return 0.0;
        }
        let (lo, hi) = range[0];
        if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
            return 0.0;
        }
        let mut s = 0.0;
        for o in outcomes {
            if let Some(m) = o.rewards.first()
                && m.w > 0.0
            {
                let mean = m.mean() + shift[0];
                s += (1.0 - o.probability) * ((mean - lo) / (hi - lo)).abs();
            }
        }
        self.params.beta_negrew * s
    }
}

impl Score for TaskSensitive {
    fn rule(&self, t: &RuleTerm) -> ScoreParts {
        let p = &self.params;
        let mut var = 0.0;
        for (k, m) in t.rewards.iter().enumerate() {
            let beta = p.betas.get(k).copied().unwrap_or(0.0);
            if beta > 0.0 && m.w > 0.0 {
                var += beta * m.variance(p.variance);
            }
        }
        if p.beta_outcome > 0.0 {
            for o in &t.outcomes[..t.outcomes.len().saturating_sub(1)] {
                for m in o.rewards {
                    if m.w > 0.0 {
                        var += p.beta_outcome * m.variance(p.variance);
                    }
                }
            }
        }
        var += self.neg_term(t.outcomes, t.reward_shift, t.reward_range);
        ScoreParts::new(t.log_likelihood, self.alpha * t.literals as f64, var)
    }

    fn default_rule(&self, t: &DefaultTerm) -> ScoreParts {
        let p = &self.params;
        let mut var = 0.0;
        for (k, m) in t.rewards.iter().enumerate() {
            let beta = p.betas.get(k).copied().unwrap_or(0.0);
            if beta > 0.0 && m.w > 0.0 {
                let f = if p.weigh_nid_by_no_exp { m.w } else { 1.0 };
                var += beta * p.nid_factor * m.variance(p.variance) * f;
            }
        }
        if p.beta_outcome > 0.0 {
            let o = &t.outcomes[0];
            for m in o.rewards {
                if m.w > 0.0 {
                    let f = if p.weigh_nid_by_no_exp { m.w } else { 1.0 };
                    var += p.beta_outcome * p.nid_factor * f * m.variance(p.variance);
                }
            }
        }
        var += self.neg_term(t.outcomes, t.reward_shift, t.reward_range);
        ScoreParts::new(t.log_likelihood, 0.0, var)
    }

    fn needs_outcome_rewards(&self) -> bool {
        self.params.beta_outcome > 0.0 || self.params.beta_negrew > 0.0
    }
}

/// Which score.
#[derive(Clone, Debug)]
pub enum ScoreKind {
    /// Pasula's score.
    Pasula,
    /// The task-sensitive score.
    TaskSensitive(TsParams),
    /// A user score (its penalty and variance terms; the likelihood is
    /// computed with the [`ScoreParams`]' p_min values).
    Custom(Arc<dyn Score>),
}

/// Score parameters ([`ScoreParams::pasula`],
/// [`ScoreParams::task_sensitive`] or the paper's presets, then the `with_*`
/// methods).
///
/// ```
/// use relkin_rules::{ScoreKind, ScoreParams, TsParams};
///
/// let p = ScoreParams::pasula(1e-5, 1e-7)
///     .with_kind(ScoreKind::TaskSensitive(TsParams::new(30.0).with_nid_factor(1.0)))
///     .with_p_min_nid(1e-9);
/// assert_eq!(p.p_min_nid, 1e-9);
/// ```
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct ScoreParams {
    /// Penalty weight α.
    pub alpha: f64,
    /// Noise state probability p_min of non-default rules.
    pub p_min: f64,
    /// Noise state probability of the default rule (p_min^NID).
    pub p_min_nid: f64,
    /// The score function.
    pub kind: ScoreKind,
}

with_setters!(ScoreParams {
    /// Set α.
    with_alpha => alpha: f64,
    /// Set p_min (of the non-default rules).
    with_p_min => p_min: f64,
    /// Set p_min^NID.
    with_p_min_nid => p_min_nid: f64,
    /// Set the score function.
    with_kind => kind: ScoreKind,
});

impl ScoreParams {
    /// Pasula's score with α and one p_min for both kinds of rule.
    pub fn pasula(alpha: f64, p_min: f64) -> ScoreParams {
        ScoreParams {
            alpha,
            p_min,
            p_min_nid: p_min,
            kind: ScoreKind::Pasula,
        }
    }
    /// The task-sensitive score with α, p_min and one β (λ_NID = 100·β).
    pub fn task_sensitive(alpha: f64, p_min: f64, beta: f64) -> ScoreParams {
        ScoreParams {
            alpha,
            p_min,
            p_min_nid: p_min,
            kind: ScoreKind::TaskSensitive(TsParams::new(beta)),
        }
    }
    /// Pasula's score with the ICRA 2014 parameters (α = 1e-5, p_min = 1e-7).
    pub fn paper_pasula() -> ScoreParams {
        ScoreParams::pasula(1e-5, 1e-7)
    }
    /// The task-sensitive score with the ICRA 2014 parameters (α = 1e-5,
    /// p_min = 1e-7, β = 30, λ_NID = 100·β).
    pub fn paper_ts() -> ScoreParams {
        ScoreParams::task_sensitive(1e-5, 1e-7, 30.0)
    }
    /// The libPRADA blocks-world demo's parameters (Pasula, α = 0.5,
    /// p_min = 1e-10, p_min^NID = 1e-11).
    pub fn libprada_demo() -> ScoreParams {
        ScoreParams::pasula(0.5, 1e-10).with_p_min_nid(1e-11)
    }
    /// The score function object.
    pub fn scorer(&self) -> Arc<dyn Score> {
        match &self.kind {
            ScoreKind::Pasula => Arc::new(Pasula { alpha: self.alpha }),
            ScoreKind::TaskSensitive(p) => Arc::new(TaskSensitive {
                alpha: self.alpha,
                params: p.clone(),
            }),
            ScoreKind::Custom(s) => s.clone(),
        }
    }
    /// Log-likelihood of a default rule's experiences.
    pub fn default_log_likelihood(&self, d: &DefaultRule, w_no_change: f64, w_change: f64) -> f64 {
        let mut ll = 0.0;
        if w_no_change > 0.0 {
            ll += w_no_change * (d.no_change * 100.0 * self.p_min_nid).ln();
        }
        if w_change > 0.0 {
            ll += w_change * (d.noise * self.p_min_nid).ln();
        }
        ll
    }
}

/// The default rule's probabilities for weights of no-change and changed
/// experiences: change frequency clipped to [0.05, 0.95]; (0.5, 0.5) when empty.
pub fn default_probabilities(w_no_change: f64, w_change: f64) -> DefaultRule {
    let total = w_no_change + w_change;
    if total <= 0.0 {
        return DefaultRule::default();
    }
    let q = (w_change / total).clamp(0.05, 0.95);
    DefaultRule {
        no_change: 1.0 - q,
        noise: q,
        rewards: (None, None),
    }
}

#[derive(Default)]
struct Acc {
    ll: f64,
    rewards: Vec<Moments>,
    outcomes: Vec<Vec<Moments>>,
    w_nc: f64,
    w_c: f64,
}

fn shifted_add(m: &mut Vec<Moments>, w: f64, rewards: &[f64], shift: &[f64]) {
    if m.len() < shift.len() {
        m.resize(shift.len(), Moments::default());
    }
    for (k, s) in shift.iter().enumerate() {
        m[k].add(w, rewards.get(k).copied().unwrap_or(0.0) - s);
    }
}

/// Score a given rule set on `data`: the explaining rule of every
/// experience and its outcome coverage are recomputed from the data, the
/// probabilities are taken as given (including the default rules'). Each
/// action with its own default rule (`action_defaults`) gets its own default
/// term; all other actions share [`RuleSet::default`]'s. Zero-weight
/// experiences are skipped.
pub fn score_rules(
    vocab: &Vocabulary,
    data: &ExperienceSet,
    rules: &RuleSet,
    params: &ScoreParams,
) -> ScoreParts {
    let mut total = ScoreParts::default();
    for (_, t) in score_terms(vocab, data, rules, params) {
        total += t;
    }
    total
}

/// [`score_rules`] split by action: per action symbol the terms of its
/// rules and of its own default rule; `None`: the shared default rule's
/// term. The parts sum to [`score_rules`]'s (up to rounding).
pub fn score_rules_by_action(
    vocab: &Vocabulary,
    data: &ExperienceSet,
    rules: &RuleSet,
    params: &ScoreParams,
) -> BTreeMap<Option<SymbolId>, ScoreParts> {
    let mut out: BTreeMap<Option<SymbolId>, ScoreParts> = BTreeMap::new();
    for (k, t) in score_terms(vocab, data, rules, params) {
        *out.entry(k).or_default() += t;
    }
    out
}

/// The terms of [`score_rules`], each rule's (keyed by its action) then
/// each default rule's (keyed by its action, `None` for the shared one).
fn score_terms(
    vocab: &Vocabulary,
    data: &ExperienceSet,
    rules: &RuleSet,
    params: &ScoreParams,
) -> Vec<(Option<SymbolId>, ScoreParts)> {
    let scorer = params.scorer();
    let want_out = scorer.needs_outcome_rewards();
    let num_rewards = data
        .iter()
        .map(|e| e.rewards.len())
        .max()
        .unwrap_or(0)
        .max(1);
    let shift: Vec<f64> = (0..num_rewards)
        .map(|k| {
            data.iter()
                .find(|e| e.weight > 0.0)
                .map_or(0.0, |e| e.rewards.get(k).copied().unwrap_or(0.0))
        })
        .collect();
    let range: Vec<(f64, f64)> = (0..num_rewards)
        .map(|k| {
            data.iter().filter(|e| e.weight > 0.0).fold(
                (f64::INFINITY, f64::NEG_INFINITY),
                |(lo, hi), e| {
                    let r = e.rewards.get(k).copied().unwrap_or(0.0);
                    (lo.min(r), hi.max(r))
                },
            )
        })
        .collect();
    let mut per_rule: Vec<Acc> = (0..rules.rules.len()).map(|_| Acc::default()).collect();
    let mut per_default: BTreeMap<Option<SymbolId>, Acc> = BTreeMap::new();
    for (i, e) in data.iter().enumerate() {
        if e.weight <= 0.0 {
            continue;
        }
        let (pre, post) = (data.pre(i), data.post(i));
        let delta = delta_of(e);
        match explaining_rule(rules, pre, &e.action) {
            Some((r, b)) => {
                let rule = &rules.rules[r];
                let s = Sample {
                    pre,
                    post,
                    delta: &delta,
                    binding: &b,
                    weight: e.weight,
                };
                let acc = &mut per_rule[r];
                let mut l = params.p_min * rule.noise;
                if acc.outcomes.is_empty() {
                    acc.outcomes = vec![Vec::new(); rule.outcomes.len() + 1];
                }
                let mut any = false;
                for (k, o) in rule.outcomes.iter().enumerate() {
                    if outcomes::covers(vocab, &o.literals, &s) {
                        l += o.probability;
                        any = true;
                        if want_out {
                            shifted_add(&mut acc.outcomes[k], e.weight, &e.rewards, &shift);
                        }
                    }
                }
                if !any && want_out {
                    let k = rule.outcomes.len();
                    shifted_add(&mut acc.outcomes[k], e.weight, &e.rewards, &shift);
                }
                acc.ll += e.weight * l.ln();
                shifted_add(&mut acc.rewards, e.weight, &e.rewards, &shift);
            }
            None => {
                let key = rules
                    .action_defaults
                    .contains_key(&e.action.symbol)
                    .then_some(e.action.symbol);
                let acc = per_default.entry(key).or_default();
                if acc.outcomes.is_empty() {
                    acc.outcomes = vec![Vec::new(); 2];
                }
                let k = if delta.is_empty() {
                    acc.w_nc += e.weight;
                    0
                } else {
                    acc.w_c += e.weight;
                    1
                };
                shifted_add(&mut acc.outcomes[k], e.weight, &e.rewards, &shift);
                shifted_add(&mut acc.rewards, e.weight, &e.rewards, &shift);
            }
        }
    }
    let mut total: Vec<(Option<SymbolId>, ScoreParts)> = Vec::new();
    let empty: Vec<Moments> = Vec::new();
    for (r, acc) in rules.rules.iter().zip(&per_rule) {
        let outs: Vec<OutcomeTerm> = r
            .outcomes
            .iter()
            .map(|o| o.probability)
            .chain(std::iter::once(r.noise))
            .enumerate()
            .map(|(k, p)| OutcomeTerm {
                probability: p,
                rewards: if want_out {
                    acc.outcomes.get(k).map_or(&empty[..], |v| &v[..])
                } else {
                    &empty[..]
                },
            })
            .collect();
        let rewards = if acc.rewards.is_empty() {
            &empty[..]
        } else {
            &acc.rewards[..]
        };
        let t = scorer.rule(&RuleTerm {
            literals: r.penalty(),
            log_likelihood: acc.ll,
            rewards,
            outcomes: &outs,
            reward_shift: &shift,
            reward_range: &range,
        });
        total.push((Some(r.action.symbol), t));
    }
    for (key, acc) in &per_default {
        let d = match key {
            Some(a) => rules.default_for(*a),
            None => &rules.default,
        };
        let ll = params.default_log_likelihood(d, acc.w_nc, acc.w_c);
        let outs = [
            OutcomeTerm {
                probability: d.no_change,
                rewards: &acc.outcomes[0],
            },
            OutcomeTerm {
                probability: d.noise,
                rewards: &acc.outcomes[1],
            },
        ];
        let t = scorer.default_rule(&DefaultTerm {
            log_likelihood: ll,
            rewards: &acc.rewards,
            outcomes: &outs,
            reward_shift: &shift,
            reward_range: &range,
        });
        total.push((*key, t));
    }
    total
}
