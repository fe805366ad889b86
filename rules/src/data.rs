//! The learning problem of one action symbol: its experiences, compressed
//! into weighted distinct experiences, with their change sets and the symbol
//! universe the operators enumerate (docs/algorithm.md §6).

use crate::ids::ExpId;
use hashbrown::HashMap;
use relkin_engine::{
    Definition, ExperienceSet, Fact, GroundAtom, ObjectId, StateView, SymbolId, SymbolKind,
    SymbolStats, Vocabulary,
};
use smallvec::SmallVec;

/// One distinct experience of an action (duplicates merged into the weight).
#[derive(Clone, Debug)]
pub struct Exp {
    /// The representative experience in the [`ExperienceSet`].
    pub index: usize,
    /// Every experience of the set merged into this one.
    pub members: Vec<usize>,
    /// Total weight of the members.
    pub weight: f64,
    /// Rewards, one per reward function (missing ones are 0).
    pub rewards: SmallVec<[f64; 2]>,
    /// The changed primitive atoms, sorted: added, removed, and function
    /// atoms whose (defined) value changed.
    pub delta: Vec<GroundAtom>,
    /// Is Δ empty?
    pub no_change: bool,
    /// Is one of the members new (incremental learning)?
    pub is_new: bool,
}

/// Average table sizes used to order matcher literals.
#[derive(Clone, Debug, Default)]
pub struct AvgCounts(pub Vec<f64>);

impl SymbolStats for AvgCounts {
    fn expected_count(&self, symbol: SymbolId) -> f64 {
        self.0.get(symbol.index()).copied().unwrap_or(0.0)
    }
}

/// The learning problem of one action symbol.
#[derive(Debug)]
pub struct ActionData<'a> {
    /// The vocabulary.
    pub vocab: &'a Vocabulary,
    /// All experiences.
    pub set: &'a ExperienceSet,
    /// The action symbol.
    pub action: SymbolId,
    /// The distinct experiences of the action.
    pub exps: Vec<Exp>,
    /// Binary state symbols (primitive and derived) occurring in the action's
    /// states: the universe of literal enumeration.
    pub predicates: Vec<SymbolId>,
    /// Non-binary state symbols occurring in the action's states.
    pub functions: Vec<SymbolId>,
    /// Number of reward functions.
    pub num_rewards: usize,
    /// Per reward function, a shift subtracted before accumulating moments
    /// (the first experience's reward), for numerically stable variances.
    pub reward_shift: SmallVec<[f64; 2]>,
    /// Smallest and largest reward per reward function.
    pub reward_range: SmallVec<[(f64, f64); 2]>,
    /// Average number of facts per symbol in the pre-states.
    pub stats: AvgCounts,
    /// Per symbol: does some pre-state list a fact of it?
    pub in_pre: Vec<bool>,
    /// Per symbol: does some pre-state list a fact of it with a repeated object?
    pub reflexive: Vec<bool>,
    /// Values of every integer-valued function symbol observed in any pre- or
    /// post-state, in order of first appearance (docs/algorithm.md §7.12).
    pub values: HashMap<SymbolId, Vec<f64>>,
    /// Pre-state views, by experience id (built once: a view is a dozen
    /// slices, and the matcher asks for them millions of times).
    pre_views: Vec<StateView<'a>>,
    /// Post-state views, by experience id.
    post_views: Vec<StateView<'a>>,
}

/// Problems building a learning problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DataError {
    /// A weight is negative or not finite.
    #[error("experience {0} has an invalid weight {1}")]
    BadWeight(usize, f64),
    /// A reward is not finite.
    #[error("experience {0} has a non-finite reward")]
    BadReward(usize),
    /// The experience index is out of range.
    #[error("experience index {0} out of range ({1} experiences)")]
    OutOfRange(usize, usize),
}

impl<'a> ActionData<'a> {
    /// Build the problem of action `action` from the experiences `indices` of
    /// `set` (all of that action). With `compress`, identical experiences
    /// (same primitive pre-state, action, post-state and rewards) are merged.
    /// Experiences with index ≥ `new_from` are marked new. Zero-weight
    /// experiences are skipped.
    pub fn new(
        vocab: &'a Vocabulary,
        set: &'a ExperienceSet,
        action: SymbolId,
        indices: &[usize],
        compress: bool,
        new_from: usize,
    ) -> Result<ActionData<'a>, DataError> {
        let num_rewards = indices
            .iter()
            .filter(|&&i| i < set.len())
            .map(|&i| set.get(i).rewards.len())
            .max()
            .unwrap_or(0)
            .max(1);
        let mut exps: Vec<Exp> = Vec::new();
        type Key = (GroundAtom, SmallVec<[u64; 2]>, Vec<Fact>, Vec<Fact>);
        let mut groups: HashMap<Key, usize> = HashMap::new();
        let prim = |v: StateView<'_>| -> Vec<Fact> {
            v.facts()
                .filter(|f| {
                    f.atom.symbol.index() < vocab.num_symbols()
                        && vocab.symbol(f.atom.symbol).kind == SymbolKind::Primitive
                })
                .collect()
        };
        for &i in indices {
            if i >= set.len() {
                return Err(DataError::OutOfRange(i, set.len()));
            }
            let e = set.get(i);
            if !e.weight.is_finite() || e.weight < 0.0 {
                return Err(DataError::BadWeight(i, e.weight));
            }
            if e.rewards.iter().any(|r| !r.is_finite()) {
                return Err(DataError::BadReward(i));
            }
            if e.weight == 0.0 {
                continue;
            }
            let mut rewards: SmallVec<[f64; 2]> = e.rewards.iter().copied().collect();
            rewards.resize(num_rewards, 0.0);
            if compress {
                let key: Key = (
                    e.action.clone(),
                    rewards.iter().map(|r| r.to_bits()).collect(),
                    prim(set.pre(i)),
                    prim(set.post(i)),
                );
                if let Some(&g) = groups.get(&key) {
                    let x = &mut exps[g];
                    x.members.push(i);
                    x.weight += e.weight;
                    x.is_new |= i >= new_from;
                    continue;
                }
                groups.insert(key, exps.len());
            }
            let delta = delta_of(e);
            exps.push(Exp {
                index: i,
                members: vec![i],
                weight: e.weight,
                rewards,
                no_change: delta.is_empty(),
                delta,
                is_new: i >= new_from,
            });
        }
        let mut predicates = Vec::new();
        let mut functions = Vec::new();
        let mut seen = vec![false; vocab.num_symbols()];
        let mut counts = vec![0.0; vocab.num_symbols()];
        let mut values: HashMap<SymbolId, Vec<f64>> = HashMap::new();
        let mut in_pre = vec![false; vocab.num_symbols()];
        let mut reflexive = vec![false; vocab.num_symbols()];
        for x in &exps {
            let pre = set.pre(x.index);
            for s in pre.symbols() {
                if s.index() >= vocab.num_symbols() {
                    continue;
                }
                in_pre[s.index()] = true;
                let arity = vocab.symbol(s).arity as usize;
                if arity >= 2 && !reflexive[s.index()] {
                    let t = pre.tuples(s, arity);
                    reflexive[s.index()] = (0..t.len()).any(|j| {
                        let a = t.get(j);
                        (0..a.len()).any(|p| a[p + 1..].contains(&a[p]))
                    });
                }
            }
        }
        for x in &exps {
            for (k, v) in [set.pre(x.index), set.post(x.index)]
                .into_iter()
                .enumerate()
            {
                for s in v.symbols() {
                    if s.index() >= vocab.num_symbols() {
                        continue;
                    }
                    if k == 0 {
                        counts[s.index()] += v.count(s) as f64;
                    }
                    let sym = vocab.symbol(s);
                    if sym.kind == SymbolKind::Action {
                        continue;
                    }
                    if !seen[s.index()] {
                        seen[s.index()] = true;
                        if sym.is_function() {
                            functions.push(s);
                        } else {
                            predicates.push(s);
                        }
                    }
                    if sym.is_function() {
                        let t = v.tuples(s, sym.arity as usize);
                        let vals = values.entry(s).or_default();
                        for j in 0..t.len() {
                            let val = t.value(j).get();
                            if val.fract() == 0.0 && !vals.contains(&val) {
                                vals.push(val);
                            }
                        }
                    }
                }
            }
        }
        predicates.sort();
        functions.sort();
        let n = exps.len().max(1) as f64;
        for c in &mut counts {
            *c /= n;
        }
        let reward_shift: SmallVec<[f64; 2]> = (0..num_rewards)
            .map(|k| exps.first().map_or(0.0, |x| x.rewards[k]))
            .collect();
        let reward_range = (0..num_rewards)
            .map(|k| {
                exps.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                        (lo.min(x.rewards[k]), hi.max(x.rewards[k]))
                    })
            })
            .collect();
        let pre_views = exps.iter().map(|x| set.pre(x.index)).collect();
        let post_views = exps.iter().map(|x| set.post(x.index)).collect();
        Ok(ActionData {
            pre_views,
            post_views,
            vocab,
            set,
            action,
            exps,
            predicates,
            functions,
            num_rewards,
            reward_shift,
            reward_range,
            stats: AvgCounts(counts),
            in_pre,
            reflexive,
            values,
        })
    }

    /// Number of distinct experiences.
    pub fn len(&self) -> usize {
        self.exps.len()
    }

    /// Is the problem empty?
    pub fn is_empty(&self) -> bool {
        self.exps.is_empty()
    }

    /// The distinct experience `e`.
    #[inline]
    pub fn exp(&self, e: ExpId) -> &Exp {
        &self.exps[e.index()]
    }

    /// Pre-state of `e`.
    #[inline]
    pub fn pre(&self, e: ExpId) -> StateView<'a> {
        self.pre_views[e.index()]
    }

    /// Post-state of `e`.
    #[inline]
    pub fn post(&self, e: ExpId) -> StateView<'a> {
        self.post_views[e.index()]
    }

    /// The ground action of `e`.
    #[inline]
    pub fn action_of(&self, e: ExpId) -> &'a GroundAtom {
        &self.set.get(self.exps[e.index()].index).action
    }

    /// All experience ids.
    pub fn ids(&self) -> impl Iterator<Item = ExpId> + use<> {
        (0..self.exps.len()).map(ExpId::from)
    }

    /// Does `o` occur among the action arguments of `e`?
    #[inline]
    pub fn is_action_object(&self, e: ExpId, o: ObjectId) -> bool {
        self.action_of(e).args.contains(&o)
    }

    /// Symbols whose literals ExplainExperiences leaves out of contexts
    /// (aggregates: count, sum, avg, max, function change and reward).
    pub fn is_aggregate(&self, s: SymbolId) -> bool {
        matches!(
            self.vocab.symbol(s).definition,
            Some(
                Definition::Count { .. }
                    | Definition::Sum { .. }
                    | Definition::Avg { .. }
                    | Definition::Max { .. }
                    | Definition::FunctionChange { .. }
                    | Definition::FunctionReward { .. }
            )
        )
    }
}

/// The experience indices of `set` grouped by action symbol, in symbol order.
pub fn by_action(set: &ExperienceSet) -> std::collections::BTreeMap<SymbolId, Vec<usize>> {
    let mut out: std::collections::BTreeMap<SymbolId, Vec<usize>> = Default::default();
    for (i, e) in set.iter().enumerate() {
        out.entry(e.action.symbol).or_default().push(i);
    }
    out
}

/// Δ(e) of an experience as a sorted list of changed primitive atoms (added,
/// removed, and function atoms with a changed defined value).
pub fn delta_of(e: &relkin_engine::Experience) -> Vec<GroundAtom> {
    let mut delta: Vec<GroundAtom> = Vec::with_capacity(e.change.len());
    delta.extend(e.change.added.iter().cloned());
    delta.extend(e.change.removed.iter().cloned());
    delta.extend(
        e.change
            .changed
            .iter()
            .filter(|(_, a, b)| a.is_some() && b.is_some())
            .map(|(a, _, _)| a.clone()),
    );
    delta.sort();
    delta.dedup();
    delta
}
