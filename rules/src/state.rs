//! The search state of one action's rule set, scored by decomposition
//! (docs/algorithm.md §5.4 "scoring by decomposition", §7.1 "candidates as diffs").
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
    /// Sums over no experience.
    pub fn empty(nr: usize) -> DefaultStats {
        DefaultStats {
            all: smallvec::smallvec![Moments::default(); nr],
            nc: smallvec::smallvec![Moments::default(); nr],
            c: smallvec::smallvec![Moments::default(); nr],
            ..Default::default()
        }
    }

    /// Add (`add`) or remove experience `e`.
    #[inline]
    pub fn change(&mut self, data: &ActionData, e: ExpId, add: bool) {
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

/// Do two sorted lists share an element?
fn overlap(a: &[ExpId], b: &[ExpId]) -> bool {
    let (mut i, mut j) = (0, 0);
    if a.is_empty() || b.is_empty() || a[a.len() - 1] < b[0] || b[b.len() - 1] < a[0] {
        return false;
    }
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => return true,
        }
    }
    false
}

thread_local! {
    /// Per experience, the stamp of the last plan whose added rules claim it.
    static CLAIM: std::cell::RefCell<(Vec<u32>, u32)> = const { std::cell::RefCell::new((Vec::new(), 0)) };
}

/// What a candidate changes: the rules it removes (sorted) and which of its
/// added rules survive integration.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Diff {
    /// Removed rules, sorted.
    pub removed: Vec<RuleIdx>,
    /// Per added rule: does it survive?
    pub alive: SmallVec<[bool; 4]>,
}

impl Diff {
    /// The added rules that survive integration, in order.
    pub fn survivors<'a>(
        &'a self,
        add: &'a [Arc<RuleEval>],
    ) -> impl Iterator<Item = &'a Arc<RuleEval>> + 'a {
        add.iter()
            .zip(&self.alive)
            .filter(|(_, a)| **a)
            .map(|(r, _)| r)
    }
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
        let d = self.diff(remove, add)?;
        Some(self.score_diff(data, params, scorer, &d, add))
    }

    /// The rules a candidate removes and the added rules that survive
    /// integration (the first half of [`SearchState::plan`]); `None` if it
    /// changes nothing.
    pub fn diff(&self, remove: &[RuleIdx], add: &[Arc<RuleEval>]) -> Option<Diff> {
        let mut removed: Vec<RuleIdx> = remove.to_vec();
        // An added rule dies if a later one shares an experience with it; the
        // alive ones are therefore pairwise disjoint.
        let mut alive: SmallVec<[bool; 4]> = smallvec::smallvec![true; add.len()];
        for j in 1..add.len() {
            for k in 0..j {
                if alive[k] && overlap(&add[k].covered, &add[j].covered) {
                    alive[k] = false;
                }
            }
        }
        // Every rule sharing an experience with an added one (alive or not)
        // is removed.
        let mut last = RuleIdx::NONE;
        for a in add {
            for &e in &a.covered {
                let o = self.owner[e.index()];
                if o.is_some() && o != last {
                    last = o;
                    if !removed.contains(&o) {
                        removed.push(o);
                    }
                }
            }
        }
        removed.sort();
        removed.dedup();
        if removed.is_empty() && !alive.iter().any(|&a| a) {
            return None;
        }
        Some(Diff { removed, alive })
    }

    /// The plan of a diff, with its score (the second half of
    /// [`SearchState::plan`]).
    pub fn score_diff(
        &self,
        data: &ActionData,
        params: &ScoreParams,
        scorer: &dyn Score,
        diff: &Diff,
        add: &[Arc<RuleEval>],
    ) -> Plan {
        Plan {
            remove: diff.removed.clone(),
            add: diff.survivors(add).cloned().collect(),
            score: self.diff_score(data, params, scorer, diff, add),
        }
    }

    /// The score of the rule set after a diff, without building its plan
    /// (search rounds score every candidate but keep one).
    pub fn diff_score(
        &self,
        data: &ActionData,
        params: &ScoreParams,
        scorer: &dyn Score,
        diff: &Diff,
        add: &[Arc<RuleEval>],
    ) -> ScoreParts {
        let alive = &diff.alive;
        // The default rule gains the removed rules' experiences that no alive
        // added rule claims, and loses the alive added rules' experiences it
        // explained (experience by experience, in this order: the sums are
        // bit-identical to a recount in the same order).
        let mut d = self.def.clone();
        let mut sum = self.rule_sum;
        CLAIM.with(|m| {
            let mut m = m.borrow_mut();
            let (mark, stamp) = &mut *m;
            if mark.len() < data.len() {
                mark.resize(data.len(), 0);
            }
            *stamp = stamp.wrapping_add(1);
            if *stamp == 0 {
                mark.iter_mut().for_each(|x| *x = 0);
                *stamp = 1;
            }
            let stamp = *stamp;
            for (j, a) in add.iter().enumerate() {
                if alive[j] {
                    for &e in &a.covered {
                        mark[e.index()] = stamp;
                    }
                }
            }
            for &k in &diff.removed {
                let r = &self.rules[k.index()];
                sum = sum - r.term;
                for &e in &r.covered {
                    if mark[e.index()] != stamp {
                        d.change(data, e, true);
                    }
                }
            }
        });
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
        }
        let (t, _) = default_term(data, params, scorer, &d);
        sum + t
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
