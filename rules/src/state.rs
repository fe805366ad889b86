//! The search state of one action's rule set, scored by decomposition
//! (algorithm.md §8.2 "score by decomposition", "candidates as diffs").
//!
//! The rules' coverages are disjoint (integration removes every rule that
//! shares an experience with a new one), so the score is the sum of the
//! rules' cached terms plus the default rule's term, a function of the
//! weighted sums of the experiences no rule explains. A candidate
//! (rules removed, rules added) is scored in time proportional to the
//! experiences of the touched rules; only an accepted candidate is applied.

use crate::data::ActionData;
use crate::eval::RuleEval;
use crate::ids::{ExpId, RuleIdx};
use crate::rule::{DefaultRule, RuleSet};
use crate::score::{
    DefaultTerm, Moments, OutcomeTerm, Score, ScoreParams, ScoreParts, default_probabilities,
};
use hashbrown::HashMap;
use smallvec::SmallVec;
use std::sync::Arc;

/// Weighted sums over the experiences the default rule explains.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DefaultStats {
    /// Weight of no-change experiences.
    pub w_nc: f64,
    /// Weight of changed experiences.
    pub w_c: f64,
    /// Reward moments of all, per reward function.
    pub all: SmallVec<[Moments; 2]>,
    /// Reward moments of the no-change ones.
    pub nc: SmallVec<[Moments; 2]>,
    /// Reward moments of the changed ones.
    pub c: SmallVec<[Moments; 2]>,
}

impl DefaultStats {
    fn empty(nr: usize) -> DefaultStats {
        DefaultStats {
            all: smallvec::smallvec![Moments::default(); nr],
            nc: smallvec::smallvec![Moments::default(); nr],
            c: smallvec::smallvec![Moments::default(); nr],
            ..Default::default()
        }
    }

    #[inline]
    fn change(&mut self, data: &ActionData, e: ExpId, add: bool) {
        let x = data.exp(e);
        let w = x.weight;
        let (wsum, part) = if x.no_change {
            (&mut self.w_nc, &mut self.nc)
        } else {
            (&mut self.w_c, &mut self.c)
        };
        if add {
            *wsum += w;
        } else {
            *wsum -= w;
        }
        for r in 0..data.num_rewards {
            let v = x.rewards[r] - data.reward_shift[r];
            if add {
                self.all[r].add(w, v);
                part[r].add(w, v);
            } else {
                self.all[r].remove(w, v);
                part[r].remove(w, v);
            }
        }
    }
}

/// The default rule's probabilities and term for the given sums.
pub fn default_term(
    data: &ActionData,
    params: &ScoreParams,
    scorer: &dyn Score,
    d: &DefaultStats,
) -> (ScoreParts, DefaultRule) {
    let (w_nc, w_c) = (d.w_nc.max(0.0), d.w_c.max(0.0));
    let mut rule = default_probabilities(w_nc, w_c);
    let ll = params.default_log_likelihood(&rule, w_nc, w_c);
    let outs = [
        OutcomeTerm {
            probability: rule.no_change,
            rewards: &d.nc,
        },
        OutcomeTerm {
            probability: rule.noise,
            rewards: &d.c,
        },
    ];
    let term = scorer.default_rule(&DefaultTerm {
        log_likelihood: ll,
        rewards: &d.all,
        outcomes: &outs,
        reward_shift: &data.reward_shift,
        reward_range: &data.reward_range,
    });
    let mean =
        |m: &SmallVec<[Moments; 2]>, shift: f64| (m.first()?.w > 0.0).then(|| m[0].mean() + shift);
    let shift = data.reward_shift.first().copied().unwrap_or(0.0);
    rule.rewards = (mean(&d.nc, shift), mean(&d.c, shift));
    (term, rule)
}

/// A scored candidate: the rules it removes and adds.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Removed rules (sorted).
    pub remove: Vec<RuleIdx>,
    /// Added rules, in order.
    pub add: Vec<Arc<RuleEval>>,
    /// The candidate rule set's score.
    pub score: ScoreParts,
}

/// The current rule set of one action with its cached terms.
#[derive(Clone, Debug)]
pub struct SearchState {
    /// The rules.
    pub rules: Vec<Arc<RuleEval>>,
    /// Per experience, the rule that explains it (or [`RuleIdx::NONE`]).
    pub owner: Vec<RuleIdx>,
    /// Sums over the default rule's experiences.
    pub def: DefaultStats,
    /// Σ of the rules' terms.
    pub rule_sum: ScoreParts,
    /// The default rule's term.
    pub def_term: ScoreParts,
    /// The default rule.
    pub default: DefaultRule,
    /// The score.
    pub total: ScoreParts,
}

impl SearchState {
    /// The state with the given rules (their coverage must be disjoint).
    pub fn new(
        data: &ActionData,
        params: &ScoreParams,
        scorer: &dyn Score,
        rules: Vec<Arc<RuleEval>>,
    ) -> SearchState {
        let mut s = SearchState {
            rules,
            owner: Vec::new(),
            def: DefaultStats::default(),
            rule_sum: ScoreParts::default(),
            def_term: ScoreParts::default(),
            default: DefaultRule::default(),
            total: ScoreParts::default(),
        };
        s.refresh(data, params, scorer);
        s
    }

    /// Recompute owners, sums and the score from the rules.
    pub fn refresh(&mut self, data: &ActionData, params: &ScoreParams, scorer: &dyn Score) {
        self.owner = vec![RuleIdx::NONE; data.len()];
        let mut sum = ScoreParts::default();
        for (i, r) in self.rules.iter().enumerate() {
            for &e in &r.covered {
                debug_assert!(!self.owner[e.index()].is_some(), "overlapping rules");
                self.owner[e.index()] = RuleIdx::from(i);
            }
            sum += r.term;
        }
        let mut d = DefaultStats::empty(data.num_rewards);
        for e in data.ids() {
            if !self.owner[e.index()].is_some() {
                d.change(data, e, true);
            }
        }
        let (t, rule) = default_term(data, params, scorer, &d);
        self.def = d;
        self.rule_sum = sum;
        self.def_term = t;
        self.default = rule;
        self.total = sum + t;
    }

    /// Score the candidate "remove `remove`, then integrate `add` in order"
    /// (each added rule removes every rule, old or added before it, that
    /// shares an experience with it). `None` if it changes nothing.
    pub fn plan(
        &self,
        data: &ActionData,
        params: &ScoreParams,
        scorer: &dyn Score,
        remove: &[RuleIdx],
        add: &[Arc<RuleEval>],
    ) -> Option<Plan> {
        let mut removed: Vec<RuleIdx> = remove.to_vec();
        let mut alive = vec![true; add.len()];
        let mut claim: HashMap<ExpId, usize> = HashMap::new();
        for (j, a) in add.iter().enumerate() {
            for &e in &a.covered {
                if let Some(&k) = claim.get(&e) {
                    alive[k] = false;
                }
                let o = self.owner[e.index()];
                if o.is_some() && !removed.contains(&o) {
                    removed.push(o);
                }
            }
            for &e in &a.covered {
                claim.insert(e, j);
            }
        }
        removed.sort();
        removed.dedup();
        if removed.is_empty() && !alive.iter().any(|&a| a) {
            return None;
        }
        let claimed = |e: &ExpId| claim.get(e).is_some_and(|&k| alive[k]);
        let mut d = self.def.clone();
        let mut sum = self.rule_sum;
        for &k in &removed {
            let r = &self.rules[k.index()];
            sum = sum - r.term;
            for e in &r.covered {
                if !claimed(e) {
                    d.change(data, *e, true);
                }
            }
        }
        let mut kept = Vec::new();
        for (j, a) in add.iter().enumerate() {
            if !alive[j] {
                continue;
            }
            sum += a.term;
            for &e in &a.covered {
                if !self.owner[e.index()].is_some() {
                    d.change(data, e, false);
                }
            }
            kept.push(a.clone());
        }
        let (t, _) = default_term(data, params, scorer, &d);
        Some(Plan {
            remove: removed,
            add: kept,
            score: sum + t,
        })
    }

    /// Apply a plan.
    pub fn apply(
        &mut self,
        data: &ActionData,
        params: &ScoreParams,
        scorer: &dyn Score,
        plan: Plan,
    ) {
        let mut rules: Vec<Arc<RuleEval>> = Vec::with_capacity(self.rules.len() + plan.add.len());
        for (i, r) in self.rules.drain(..).enumerate() {
            if plan.remove.binary_search(&RuleIdx::from(i)).is_err() {
                rules.push(r);
            }
        }
        rules.extend(plan.add);
        self.rules = rules;
        self.refresh(data, params, scorer);
    }

    /// The rule set: the rules in order, this action's default rule.
    pub fn rule_set(&self, data: &ActionData) -> RuleSet {
        let mut rs = RuleSet::default();
        rs.action_defaults.insert(data.action, self.default.clone());
        rs.rules = self.rules.iter().map(|r| r.rule.clone()).collect();
        rs
    }

    /// Experiences no rule explains.
    pub fn uncovered(&self) -> impl Iterator<Item = ExpId> + '_ {
        self.owner
            .iter()
            .enumerate()
            .filter(|(_, o)| !o.is_some())
            .map(|(i, _)| ExpId::from(i))
    }
}
