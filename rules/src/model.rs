//! A learned model for agents that learn online: incremental updates,
//! explanations, predictions and the rule value used for action selection
//! (docs/algorithm.md §9).

use crate::coverage::{Binding, NoStats, RuleQuery, explaining_rule, explaining_rule_with};
use crate::data::delta_of;
use crate::learner::{LearnConfig, LearnError, learn_from};
use crate::outcomes::{self, Sample, ground};
use crate::rule::{Rule, RuleSet};
use crate::score::ScoreParts;
use crate::search::StopReason;
use relkin_engine::{
    ExperienceSet, Fact, GroundAtom, Literal, ObjectId, Range, StateView, SymbolId, Value,
    Vocabulary,
};
use smallvec::SmallVec;
use std::borrow::Cow;
use std::collections::{BTreeMap, BTreeSet};
use std::ops::Range as IndexRange;

/// How [`Model::update`] re-learns an action whose data changed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum UpdateMode {
    /// Warm start from the action's current rules; ExplainExperiences only
    /// explains the new experiences (and those of current rules that now
    /// overlap another rule and were dropped); all other operators work on
    /// all data (REF's `learnIncremental`, with its indexing bugs fixed).
    /// The action's from-scratch search runs beside it and the better rule
    /// set is kept, so an update never scores below batch learning on the
    /// same data (at about the cost of one batch run per re-learned action).
    #[default]
    Incremental,
    /// Re-learn the action from scratch on all its data.
    FromScratch,
}

/// Which reading of the ICRA rule value [`Model::value`] uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ValueReading {
    /// V(r) = Σ_o p_o · ρ̄_{r,o}, ρ̄ the mean reward of the experiences outcome
    /// o covers (the noise outcome: those no other outcome covers); outcomes
    /// covering nothing contribute 0. The default rule likewise over its
    /// no-change and noise lists. (docs/algorithm.md §9.4, our reading.)
    #[default]
    OutcomeWeighted,
    /// V'(r) = the mean reward of all experiences the rule explains.
    PlainMean,
}

/// What an update did.
#[derive(Clone, Debug, PartialEq)]
pub struct UpdateReport {
    /// The actions re-learned.
    pub relearned: Vec<SymbolId>,
    /// The model's score after the update, summed over all actions.
    pub parts: ScoreParts,
    /// Why the re-learning stopped (see [`crate::LearnReport::stop_reason`]).
    pub stop_reason: StopReason,
    /// Search rounds.
    pub rounds: usize,
    /// Wall time.
    pub seconds: f64,
}

/// Which rule and outcome explain an experience.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Explanation {
    /// The explaining rule (index into [`Model::rules`]); `None` = the default rule.
    pub rule: Option<usize>,
    /// A non-noise outcome of it that reproduces the post-state (for the
    /// default rule: `Some(0)`, its no-change outcome, if nothing changed).
    pub outcome: Option<usize>,
    /// A non-noise outcome that reproduces the post-state with nothing but
    /// the experience's changes ([`outcomes::covers_strictly`]): an outcome
    /// that only re-asserts facts that already held does not count.
    pub strict: Option<usize>,
    /// `outcome` explains the experience only vacuously (`strict` is
    /// `None`), and the rule was learned from data in which `outcome` already
    /// explained an experience only vacuously: the learner has seen such
    /// evidence and kept the rule.
    pub precedent: bool,
}

/// The predicted successors of a (state, action).
#[derive(Clone, Debug, PartialEq)]
pub struct Prediction {
    /// The explaining rule; `None` = the default rule.
    pub rule: Option<usize>,
    /// Per non-noise outcome: its probability and the successor's primitive
    /// facts (sorted).
    pub outcomes: Vec<(f64, Vec<Fact>)>,
    /// The noise probability.
    pub noise: f64,
}

impl Prediction {
    /// Draw one successor with one uniform number from `rng`: the primitive
    /// facts of a non-noise outcome, or `None` for the noise outcome (whose
    /// successor the rules do not say).
    ///
    /// ```
    /// use rand::SeedableRng;
    /// use relkin_rules::Prediction;
    ///
    /// let p = Prediction { rule: None, outcomes: vec![(0.75, vec![]), (0.0, vec![])], noise: 0.25 };
    /// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    /// let noise = (0..1000).filter(|_| p.sample(&mut rng).is_none()).count();
    /// assert!((200..300).contains(&noise), "{noise}");
    /// ```
    pub fn sample<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> Option<&[Fact]> {
        let u: f64 = rand::RngExt::random(rng);
        let mut acc = 0.0;
        for (p, facts) in &self.outcomes {
            acc += p;
            if u < acc {
                return Some(facts);
            }
        }
        // Rounding: the last outcome of positive probability, unless noise
        // is what is left.
        if self.noise > 0.0 {
            return None;
        }
        self.outcomes
            .iter()
            .rev()
            .find(|(p, _)| *p > 0.0)
            .map(|(_, f)| f.as_slice())
    }
}

/// Per-rule statistics kept beside the rules.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RuleStats {
    /// Weight of the experiences the rule explains.
    pub weight: f64,
    /// Their mean (first) reward.
    pub mean_reward: f64,
}

/// One experience a rule explains.
#[derive(Clone, Debug)]
struct Row {
    /// The experience's index.
    exp: usize,
    /// The rule's non-noise outcomes that cover it.
    covers: SmallVec<[u16; 2]>,
    /// The first of them that covers it strictly
    /// ([`outcomes::covers_strictly`]).
    strict: Option<u16>,
}

/// A model learned from a growing experience set.
#[derive(Clone, Debug)]
pub struct Model {
    cfg: LearnConfig,
    mode: UpdateMode,
    reading: ValueReading,
    per_action: BTreeMap<SymbolId, Vec<Rule>>,
    parts: BTreeMap<SymbolId, ScoreParts>,
    rules: RuleSet,
    stats: Vec<RuleStats>,
    default_stats: BTreeMap<SymbolId, RuleStats>,
    /// `rules.rules` compiled once (`None`: not compilable, never covers).
    queries: Vec<Option<RuleQuery>>,
    /// Per rule: the experiences it explains.
    explained: Vec<Vec<Row>>,
    /// Per action symbol: the length of the data its rules were last
    /// learned from.
    learned_upto: BTreeMap<SymbolId, usize>,
    /// Per action symbol: weight and weighted reward sum of the experiences
    /// the default rule explains.
    default_acc: BTreeMap<SymbolId, (f64, f64)>,
    /// Experiences `0..indexed` of the data are in `explained`/`default_acc`.
    indexed: usize,
}

impl Model {
    /// An empty model (no rules; default rules 0.5/0.5).
    pub fn new(cfg: LearnConfig) -> Model {
        Model {
            cfg,
            mode: UpdateMode::Incremental,
            reading: ValueReading::OutcomeWeighted,
            per_action: BTreeMap::new(),
            parts: BTreeMap::new(),
            rules: RuleSet::default(),
            stats: Vec::new(),
            default_stats: BTreeMap::new(),
            queries: Vec::new(),
            explained: Vec::new(),
            learned_upto: BTreeMap::new(),
            default_acc: BTreeMap::new(),
            indexed: 0,
        }
    }

    /// Set the update mode.
    pub fn with_mode(mut self, mode: UpdateMode) -> Model {
        self.mode = mode;
        self
    }

    /// Set the value reading.
    pub fn with_value_reading(mut self, reading: ValueReading) -> Model {
        self.reading = reading;
        self
    }

    /// Start from `rules` (hand-written or loaded background knowledge)
    /// instead of no rules, before any experience: they are the model's
    /// rules until an update re-learns an action, which then starts from
    /// that action's given rules ([`UpdateMode::Incremental`]). The rules are
    /// kept grouped by action symbol, as the model keeps learned ones, and
    /// have no statistics (no experience is explained yet).
    pub fn with_rules(mut self, rules: RuleSet) -> Model {
        let mut per_action: BTreeMap<SymbolId, Vec<Rule>> = BTreeMap::new();
        for r in rules.rules {
            per_action.entry(r.action.symbol).or_default().push(r);
        }
        self.rules = RuleSet {
            rules: per_action.values().flatten().cloned().collect(),
            numbers: None,
            ..rules
        };
        self.per_action = per_action;
        self.queries = self
            .rules
            .rules
            .iter()
            .map(|r| RuleQuery::new(r, false, &NoStats))
            .collect();
        self.explained = vec![Vec::new(); self.rules.rules.len()];
        self.stats = vec![RuleStats::default(); self.rules.rules.len()];
        self.parts.clear();
        self.learned_upto.clear();
        self.default_acc.clear();
        self.default_stats.clear();
        self.indexed = 0;
        self
    }

    /// The learner configuration.
    pub fn config(&self) -> &LearnConfig {
        &self.cfg
    }

    /// The current rules (per-action default rules filled).
    pub fn rules(&self) -> &RuleSet {
        &self.rules
    }

    /// Statistics of each rule of [`Model::rules`].
    pub fn rule_stats(&self) -> &[RuleStats] {
        &self.stats
    }

    /// The score of the model on the data it was last updated with.
    pub fn parts(&self) -> ScoreParts {
        self.parts
            .values()
            .fold(ScoreParts::default(), |a, &b| a + b)
    }

    /// Take the experiences `new` of `data` into account: re-learn exactly
    /// the actions that occur in them. `data` must hold every experience seen
    /// before at the same indices.
    pub fn update(
        &mut self,
        vocab: &Vocabulary,
        data: &ExperienceSet,
        new: IndexRange<usize>,
    ) -> Result<UpdateReport, LearnError> {
        let end = new.end.min(data.len());
        let start = new.start.min(end);
        let actions: BTreeSet<SymbolId> = (start..end).map(|i| data.get(i).action.symbol).collect();
        let actions: Vec<SymbolId> = actions.into_iter().collect();
        if actions.is_empty() {
            return Ok(UpdateReport {
                relearned: Vec::new(),
                parts: self.parts(),
                stop_reason: StopReason::LocalOptimum,
                rounds: 0,
                seconds: 0.0,
            });
        }
        let (init, from) = match self.mode {
            UpdateMode::Incremental => (self.per_action.clone(), start),
            UpdateMode::FromScratch => (BTreeMap::new(), 0),
        };
        let report = learn_from(vocab, data, &self.cfg, &init, Some((&actions, from)))?;
        for a in &report.per_action {
            self.parts.insert(a.action, a.parts);
        }
        for &a in &actions {
            let rules: Vec<Rule> = report
                .rules
                .rules
                .iter()
                .filter(|r| r.action.symbol == a)
                .cloned()
                .collect();
            self.per_action.insert(a, rules);
            self.learned_upto.insert(a, data.len());
            if let Some(d) = report.rules.action_defaults.get(&a) {
                self.rules.action_defaults.insert(a, d.clone());
            }
        }
        self.rules.rules = self.per_action.values().flatten().cloned().collect();
        self.reindex(vocab, data);
        Ok(UpdateReport {
            relearned: actions,
            parts: self.parts(),
            stop_reason: report.stop_reason,
            rounds: report.rounds,
            seconds: report.seconds,
        })
    }

    /// The explaining rule of `(state, action)` and its unique substitution,
    /// with the compiled queries (same semantics as
    /// [`crate::coverage::explaining_rule`]).
    fn explaining(&self, state: StateView, action: &GroundAtom) -> Option<(usize, Binding)> {
        explaining_rule_with(&self.rules, state, action, |i, _| {
            self.queries
                .get(i)
                .and_then(Option::as_ref)
                .map(Cow::Borrowed)
        })
    }

    /// Experience `i` as rule `r` (with `binding`) explains it.
    fn row(
        &self,
        vocab: &Vocabulary,
        data: &ExperienceSet,
        i: usize,
        r: usize,
        binding: &[ObjectId],
    ) -> Row {
        let e = data.get(i);
        let delta = delta_of(e);
        let s = Sample {
            pre: data.pre(i),
            post: data.post(i),
            delta: &delta,
            binding,
            weight: e.weight,
        };
        let outs = &self.rules.rules[r].outcomes;
        let covers: SmallVec<[u16; 2]> = outs
            .iter()
            .enumerate()
            .filter(|(_, o)| outcomes::covers(vocab, &o.literals, &s))
            .map(|(k, _)| k as u16)
            .collect();
        let strict = covers
            .iter()
            .copied()
            .find(|&k| outcomes::only_changes(&outs[k as usize].literals, &s));
        Row {
            exp: i,
            covers,
            strict,
        }
    }

    /// Compile the rules and rebuild the explanation index over all of
    /// `data` (after the rules' structure changed).
    fn reindex(&mut self, vocab: &Vocabulary, data: &ExperienceSet) {
        self.queries = self
            .rules
            .rules
            .iter()
            .map(|r| RuleQuery::new(r, false, &NoStats))
            .collect();
        self.explained = vec![Vec::new(); self.rules.rules.len()];
        self.default_acc.clear();
        self.indexed = 0;
        self.index_up_to(vocab, data, data.len());
        self.stats = (0..self.rules.rules.len())
            .map(|r| self.rule_stat(data, r))
            .collect();
        self.refresh_default_stats();
    }

    /// Add experiences `indexed..end` to the index.
    fn index_up_to(&mut self, vocab: &Vocabulary, data: &ExperienceSet, end: usize) {
        let mut touched = Vec::new();
        for i in self.indexed..end.min(data.len()) {
            let e = data.get(i);
            if e.weight <= 0.0 {
                continue;
            }
            match self.explaining(data.pre(i), &e.action) {
                Some((r, b)) => {
                    let row = self.row(vocab, data, i, r, &b);
                    self.explained[r].push(row);
                    touched.push(r);
                }
                None => {
                    let d = self.default_acc.entry(e.action.symbol).or_default();
                    d.0 += e.weight;
                    d.1 += e.weight * e.reward();
                }
            }
        }
        self.indexed = self.indexed.max(end.min(data.len()));
        touched.sort_unstable();
        touched.dedup();
        for r in touched {
            if r < self.stats.len() {
                self.stats[r] = self.rule_stat(data, r);
            }
        }
    }

    fn rule_stat(&self, data: &ExperienceSet, r: usize) -> RuleStats {
        let (w, s) = self.explained[r].iter().fold((0.0, 0.0), |(w, s), row| {
            let e = data.get(row.exp);
            (w + e.weight, s + e.weight * e.reward())
        });
        RuleStats {
            weight: w,
            mean_reward: if w > 0.0 { s / w } else { 0.0 },
        }
    }

    fn refresh_default_stats(&mut self) {
        self.default_stats = self
            .default_acc
            .iter()
            .map(|(&a, &(w, s))| {
                (
                    a,
                    RuleStats {
                        weight: w,
                        mean_reward: if w > 0.0 { s / w } else { 0.0 },
                    },
                )
            })
            .collect();
    }

    /// Take a newly appended experience `i` into account *without* changing
    /// the rules' structure (docs/algorithm.md §9.3: "covered → append the
    /// experience and refresh outcome probabilities/values by counting"):
    /// the rule that explains `i` (the unique covering non-default rule)
    /// gets its outcome probabilities re-fitted (maximum likelihood with the
    /// score's `p_min`, exactly as the learner fits them) and its outcome
    /// rewards re-estimated over every experience it now explains. Returns
    /// the refreshed rule's index, `None` when `i` falls to the default rule
    /// (which only a re-learning changes).
    ///
    /// Cost: proportional to the experiences the rule explains (an index
    /// of which rule explains which experience is kept between updates; a
    /// new experience is matched against the compiled rules once).
    /// Experiences are indexed in order: refreshing `i` first indexes every
    /// experience up to `i`; refreshing an indexed one re-fits with the
    /// current weights and rewards.
    pub fn refresh(&mut self, vocab: &Vocabulary, data: &ExperienceSet, i: usize) -> Option<usize> {
        if i >= data.len() {
            return None;
        }
        if self.queries.len() != self.rules.rules.len() {
            self.reindex(vocab, data);
        }
        self.index_up_to(vocab, data, i + 1);
        self.refresh_default_stats();
        let e = data.get(i);
        let (r, _) = self.explaining(data.pre(i), &e.action)?;
        let rows = &self.explained[r];
        let k = self.rules.rules[r].outcomes.len();
        let n = rows.len();
        let mut bits = vec![crate::bits::Bits::zeros(n); k];
        let mut weights = Vec::with_capacity(n);
        let mut rewards = Vec::with_capacity(n);
        for (k, row) in rows.iter().enumerate() {
            for &o in &row.covers {
                bits[o as usize].set(k, true);
            }
            let x = data.get(row.exp);
            weights.push(x.weight);
            rewards.push(x.reward());
        }
        let mut fit = outcomes::fit(&bits, &weights, self.cfg.score.p_min);
        outcomes::noise_floor(&mut fit.probs, &mut fit.noise, self.cfg.score.p_min);
        let mean = |idx: &mut dyn Iterator<Item = usize>| {
            let (w, s) = idx.fold((0.0, 0.0), |(w, s), k| {
                (w + weights[k], s + weights[k] * rewards[k])
            });
            (w > 0.0).then(|| s / w)
        };
        let mut new = self.rules.rules[r].clone();
        for (o, out) in new.outcomes.iter_mut().enumerate() {
            out.probability = fit.probs[o];
            out.reward = mean(&mut bits[o].ones());
        }
        new.noise = fit.noise;
        new.noise_reward = mean(&mut (0..n).filter(|&row| bits.iter().all(|b| !b.get(row))));
        // The same rule in the per-action store (rules are laid out as
        // `per_action.values().flatten()`).
        let mut offset = 0;
        for (sym, rs) in self.per_action.iter_mut() {
            if *sym == e.action.symbol {
                if let Some(slot) = rs.get_mut(r - offset) {
                    *slot = new.clone();
                }
                break;
            }
            offset += rs.len();
        }
        self.rules.rules[r] = new;
        self.stats[r] = self.rule_stat(data, r);
        Some(r)
    }

    /// The rule and outcome that explain experience `i` of `data`.
    pub fn explain(&self, vocab: &Vocabulary, data: &ExperienceSet, i: usize) -> Explanation {
        if i >= data.len() {
            return Explanation::default();
        }
        let e = data.get(i);
        match self.explaining(data.pre(i), &e.action) {
            Some((r, b)) => {
                let row = self.row(vocab, data, i, r, &b);
                let outcome = row.covers.first().map(|&o| o as usize);
                let strict = row.strict.map(usize::from);
                Explanation {
                    rule: Some(r),
                    outcome,
                    strict,
                    precedent: strict.is_none()
                        && outcome.is_some_and(|o| self.vacuous_precedent(e.action.symbol, r, o)),
                }
            }
            None => {
                let nothing = delta_of(e).is_empty().then_some(0);
                Explanation {
                    rule: None,
                    outcome: nothing,
                    strict: nothing,
                    precedent: false,
                }
            }
        }
    }

    /// Did outcome `o` of rule `r` explain some experience of the rule's
    /// training data (the first `learned_upto` of `action`) only vacuously?
    fn vacuous_precedent(&self, action: SymbolId, r: usize, o: usize) -> bool {
        let (Some(&upto), Some(rows)) = (self.learned_upto.get(&action), self.explained.get(r))
        else {
            return false;
        };
        // Rows are in experience order.
        rows.iter()
            .take_while(|row| row.exp < upto)
            .any(|row| row.strict.is_none() && row.covers.contains(&(o as u16)))
    }

    /// The value of taking `action` in `state` (docs/algorithm.md §9.4): the value
    /// of the explaining rule under the model's [`ValueReading`].
    pub fn value(&self, vocab: &Vocabulary, state: StateView, action: &GroundAtom) -> f64 {
        self.value_and_evidence(vocab, state, action).0
    }

    /// [`Model::value`] and the weight of the experiences behind it: those
    /// the explaining rule explains (the default rule's, if no unique rule
    /// covers `action`).
    pub fn value_and_evidence(
        &self,
        vocab: &Vocabulary,
        state: StateView,
        action: &GroundAtom,
    ) -> (f64, f64) {
        let explaining = self.explaining(state, action);
        let weight = match explaining {
            Some((r, _)) => self.stats.get(r).map_or(0.0, |s| s.weight),
            None => self
                .default_stats
                .get(&action.symbol)
                .map_or(0.0, |s| s.weight),
        };
        let _ = vocab;
        (self.value_of(explaining, action), weight)
    }

    fn value_of(&self, explaining: Option<(usize, Binding)>, action: &GroundAtom) -> f64 {
        match (explaining, self.reading) {
            (Some((r, _)), ValueReading::OutcomeWeighted) => rule_value(&self.rules.rules[r]),
            (Some((r, _)), ValueReading::PlainMean) => {
                self.stats.get(r).map_or(0.0, |s| s.mean_reward)
            }
            (None, ValueReading::OutcomeWeighted) => {
                let d = self.rules.default_for(action.symbol);
                d.no_change * d.rewards.0.unwrap_or(0.0) + d.noise * d.rewards.1.unwrap_or(0.0)
            }
            (None, ValueReading::PlainMean) => self
                .default_stats
                .get(&action.symbol)
                .map_or(0.0, |s| s.mean_reward),
        }
    }

    /// The explaining rule of `(state, action)` and its outcome distribution
    /// with the successor states.
    pub fn predict(&self, vocab: &Vocabulary, state: StateView, action: &GroundAtom) -> Prediction {
        predict(vocab, &self.rules, state, action)
    }
}

/// V(r) = Σ_o p_o · reward_o (+ p_noise · noise reward), missing rewards 0.
pub fn rule_value(r: &Rule) -> f64 {
    r.outcomes
        .iter()
        .map(|o| o.probability * o.reward.unwrap_or(0.0))
        .sum::<f64>()
        + r.noise * r.noise_reward.unwrap_or(0.0)
}

/// The primitive facts of `state` after applying the ground literals of an
/// outcome (libPRADA `calcSuccessorState` on primitive facts).
pub fn successor(
    vocab: &Vocabulary,
    state: StateView,
    lits: &[Literal],
    binding: &[relkin_engine::ObjectId],
) -> Vec<Fact> {
    let mut facts: BTreeMap<GroundAtom, Value> = state
        .facts()
        .filter(|f| {
            f.atom.symbol.index() < vocab.num_symbols() && vocab.is_primitive(f.atom.symbol)
        })
        .map(|f| (f.atom, f.value))
        .collect();
    for l in lits {
        let Some(g) = l.atom().and_then(|a| ground(a, binding)) else {
            continue;
        };
        match l {
            Literal::Pred { positive: true, .. } => {
                facts.insert(g, Value(1.0));
            }
            Literal::Pred {
                positive: false, ..
            } => {
                facts.remove(&g);
            }
            Literal::Cmp { value, .. } => {
                facts.insert(g, *value);
            }
            Literal::Offset { delta, .. } => {
                if let Some(v) = facts.get(&g).copied() {
                    let mut x = v.get() + delta.get();
                    if let Range::IntegerSet(vals) = &vocab.symbol(g.symbol).range
                        && let (Some(lo), Some(hi)) = (vals.iter().min(), vals.iter().max())
                    {
                        x = x.clamp(*lo as f64, *hi as f64);
                    }
                    facts.insert(g, Value(x));
                }
            }
            _ => {}
        }
    }
    facts
        .into_iter()
        .map(|(atom, value)| Fact { atom, value })
        .collect()
}

/// The prediction of rule set `rules` for `(state, action)`.
pub fn predict(
    vocab: &Vocabulary,
    rules: &RuleSet,
    state: StateView,
    action: &GroundAtom,
) -> Prediction {
    match explaining_rule(rules, state, action) {
        Some((r, b)) => {
            let rule = &rules.rules[r];
            Prediction {
                rule: Some(r),
                outcomes: rule
                    .outcomes
                    .iter()
                    .map(|o| (o.probability, successor(vocab, state, &o.literals, &b)))
                    .collect(),
                noise: rule.noise,
            }
        }
        None => {
            let d = rules.default_for(action.symbol);
            Prediction {
                rule: None,
                outcomes: vec![(d.no_change, successor(vocab, state, &[], &[]))],
                noise: d.noise,
            }
        }
    }
}
