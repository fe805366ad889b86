//! Nearest neighbour by subgraph isomorphism (Katz, Pyuro & Brock, RSS
//! 2008), as specified in docs/experiments.md §6.3.
//!
//! # Graphs
//! A state is a graph with one node per object: node labels are the unary
//! literals (integer functions as labels such as `numLeft=2`, any function
//! value likewise as an exact-value label), edge labels the binary literals,
//! directed (commutative relations appear in both orders because the states
//! store both), 0-ary literals graph labels. Literals of arity ≥ 3 are not
//! represented (the worlds have none). The graph of an experience
//! `(s, a, s', ρ)` is the graph of `s` plus the marks `@1:<sym>` on the first
//! argument of `a` and `@2:<sym>` on the second, together with `ρ` and the
//! change `s' \ s`, `s \ s'` (as node/edge/graph labels of their own kind).
//!
//! # Perceptual and belief literals
//! The state of the paper is perceptual relations *and* the robot's belief
//! about the kinematic model (`rigid`, `prismatic`, `revolute`,
//! `isPrismatic`, `isRevolute`); the NN learner treats them alike. Both are
//! needed: the belief literals are what tells a locked from an unlocked
//! prismatic joint (`isRevolute`), and the perceptual ones what tells the
//! boxes apart. By default every literal of the state is a feature,
//! primitive and derived (`numLeft`, `rightMost`, the pair conjunctions, …):
//! derived literals are what the other learners see too, and without them
//! the end box of a chain is distinguishable only through the absence of a
//! `right` edge, which a common-subgraph score cannot reward.
//! [`Features::Primitive`] restricts the graph to primitive literals and
//! [`NnConfig::exclude`] drops named symbols (ablations).
//!
//! # Memory
//! A new experience is stored only if no stored one is isomorphic to it
//! (labelled isomorphism of the marked graph with its change labels, and the
//! same reward): a Weisfeiler–Lehman hash selects the candidates, an exact
//! backtracking check decides. The number of stored experiences is the
//! model size.
//!
//! # Value and choice
//! The match score of a stored experience e for a query `(s, a)` with the
//! same action symbol is the size of the largest connected common subgraph
//! anchored at the action arguments (module `search`). Q(s, a) is the reward
//! of the best-scoring stored experience, the mean reward of the tied ones
//! when several score best, and 0 when no experience has `a`'s symbol. The
//! greedy action maximises Q, then the match score for Q > 0 and the
//! *negated* match score for Q < 0, then is drawn uniformly among the
//! remaining ties. (docs/experiments.md §6.3, "choice", says "ties → higher match
//! score"; for negative values that prefers the action whose own failure was
//! just stored — it matches exactly — and loops forever once every action
//! is predicted to fail, as seen on long chains. A close match is
//! confidence; for a predicted loss the least confident prediction is the
//! one to try.)
//!
//! Variant [`NnConfig::positive_only`] (docs/experiments.md §6.3): only experiences with
//! ρ > 0 are matched; the action with the best match score is taken (ties:
//! higher mean reward, then random), skipping actions that already failed
//! (ρ ≤ 0) in the current state of the current episode; with no positive
//! match at all the choice is uniform over the remaining actions.
//!
//! # Speed
//! Per query state the agent builds the state graph once and, per stored
//! experience, the label overlap of every node pair (bit sets; shared by all
//! actions of the symbol). Per action it orders the stored experiences of
//! the symbol by an upper bound of their score and stops at the first whose
//! bound is below the best score found. Where the stored graph is a tree
//! around its anchors and the query state a forest (chains and cupboards),
//! the score is computed exactly by dynamic programming (module `tree`),
//! whose table depends on the state but not on the action, so it is shared
//! by all actions of the symbol; otherwise by branch and bound (module
//! `search`) with the best score so far as threshold. The per-action results
//! (best score, sum and number of tied rewards) are kept while the state and
//! the action list stay the same, so a choice in the same state (after a
//! failed action) only matches the experiences stored since.

mod graph;
mod search;
#[cfg(test)]
mod tests;
mod tree;

use super::{Agent, AgentError, Choice, LearnInfo, Transition, argmax_ties};
use graph::{Builder, FeatureFilter, Graph, Labels, graph_hash, isomorphic, wl_colours};
use rand::Rng;
use relkin_engine::{Fact, GroundAtom, ObjectId, State, StateView, SymbolId, Vocabulary};
use search::{NONE, Overlaps, Problem, Scratch, best_score, edge_pairs};
use std::collections::HashMap;
use std::time::Instant;
use tree::{Rooting, TreeDp, UNKNOWN};

/// Which literals of a state are graph features.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Features {
    /// Primitive and derived literals (default).
    #[default]
    All,
    /// Primitive literals only.
    Primitive,
}

/// Options of the NN agent: [`NnConfig::default`] and the `with_*` builders.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct NnConfig {
    /// Which literals become graph features.
    pub features: Features,
    /// Names of symbols left out of the graphs.
    pub exclude: Vec<String>,
    /// The `positive_only` variant (docs/experiments.md §6.3).
    pub positive_only: bool,
    /// Keep per-action match results while the state does not change (exact;
    /// off only to test that it is).
    pub cache: bool,
    /// Score matches on trees by dynamic programming (exact; off only to
    /// test that it is, and to time the general branch and bound).
    pub tree_dp: bool,
}

impl Default for NnConfig {
    fn default() -> Self {
        NnConfig {
            features: Features::All,
            exclude: Vec::new(),
            positive_only: false,
            cache: true,
            tree_dp: true,
        }
    }
}

impl NnConfig {
    /// Which literals become graph features.
    pub fn with_features(mut self, features: Features) -> Self {
        self.features = features;
        self
    }

    /// Leave the symbols named in `exclude` out of the graphs.
    pub fn with_exclude<I: IntoIterator<Item = S>, S: Into<String>>(mut self, exclude: I) -> Self {
        self.exclude = exclude.into_iter().map(Into::into).collect();
        self
    }

    /// The `positive_only` variant (docs/experiments.md §6.3).
    pub fn with_positive_only(mut self, on: bool) -> Self {
        self.positive_only = on;
        self
    }

    /// Keep per-action match results while the state does not change.
    pub fn with_cache(mut self, on: bool) -> Self {
        self.cache = on;
        self
    }

    /// Score matches on trees by dynamic programming.
    pub fn with_tree_dp(mut self, on: bool) -> Self {
        self.tree_dp = on;
        self
    }
}

/// The NN agent's assessment of one ground action.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActionValue {
    /// Q(s, a): the (mean) reward of the best-matching stored experience(s),
    /// 0 without any stored experience of the action's symbol.
    pub value: f64,
    /// The best match score, if any experience of the symbol matched.
    pub score: Option<u32>,
    /// How many stored experiences tie at the best score.
    pub ties: u32,
}

/// Work counters of an [`NnAgent`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NnStats {
    /// Anchored matches scored.
    pub matches: u64,
    /// Of those, scored by the tree DP (the others by branch and bound).
    pub tree_matches: u64,
    /// Matches skipped because their upper bound was below the best score.
    pub pruned: u64,
    /// Branch-and-bound nodes visited.
    pub search_nodes: u64,
    /// Query states whose graph was built (cache misses).
    pub states: u64,
}

#[derive(Clone, Debug)]
struct Stored {
    symbol: SymbolId,
    reward: f64,
    /// Graph of the pre-state (state features only).
    graph: Graph,
    pairs: Vec<(u32, u32, u32)>,
    /// Nodes of the action arguments.
    anchors: Vec<u32>,
    /// The graph rooted at the anchors, if it is a tree there (then the
    /// tree DP scores it).
    rooting: Option<Rooting>,
    /// Graph with marks and change labels, for the isomorphism check.
    iso: Graph,
    colours: Vec<u64>,
}

#[derive(Clone, Copy, Debug, Default)]
struct Entry {
    best: Option<u32>,
    sum: f64,
    count: u32,
    /// Number of experiences of the symbol's list already matched.
    upto: usize,
}

#[derive(Clone, Debug)]
struct Cache {
    state: State,
    actions: Vec<GroundAtom>,
    graph: Graph,
    args: Vec<Vec<u32>>,
    /// Per stored experience, the index of its overlap in `overlaps`
    /// (`NONE` until needed).
    ov_index: Vec<u32>,
    overlaps: Overlaps,
    /// Per stored experience, the offset of its tree-DP table in `dp`
    /// (`NONE` until needed).
    dp_index: Vec<u32>,
    dp: Vec<i32>,
    entries: Vec<Entry>,
}

#[derive(Clone, Debug)]
struct Failed {
    episode: usize,
    state: State,
    actions: Vec<GroundAtom>,
}

/// Nearest neighbour by anchored subgraph isomorphism over unique stored
/// experiences (see the module documentation).
#[derive(Clone, Debug)]
pub struct NnAgent {
    name: String,
    config: NnConfig,
    labels: Labels,
    stored: Vec<Stored>,
    /// Per action symbol, the stored experiences values are read from (all,
    /// or those with ρ > 0 for `positive_only`).
    by_symbol: Vec<Vec<u32>>,
    by_hash: HashMap<u64, Vec<u32>>,
    cache: Option<Cache>,
    scratch: Scratch,
    buf: Vec<i32>,
    order: Vec<(u32, u32)>,
    failed: Option<Failed>,
    stats: NnStats,
}

impl Default for NnAgent {
    fn default() -> Self {
        NnAgent::new(NnConfig::default())
    }
}

impl NnAgent {
    /// An agent named `nn`.
    pub fn new(config: NnConfig) -> NnAgent {
        NnAgent::named("nn", config)
    }

    /// An agent with another name.
    pub fn named(name: &str, config: NnConfig) -> NnAgent {
        NnAgent {
            name: name.to_string(),
            config,
            labels: Labels::default(),
            stored: Vec::new(),
            by_symbol: Vec::new(),
            by_hash: HashMap::new(),
            cache: None,
            scratch: Scratch::default(),
            buf: Vec::new(),
            order: Vec::new(),
            failed: None,
            stats: NnStats::default(),
        }
    }

    /// The options.
    pub fn config(&self) -> &NnConfig {
        &self.config
    }

    /// Work counters.
    pub fn stats(&self) -> NnStats {
        NnStats {
            search_nodes: self.scratch.nodes,
            ..self.stats
        }
    }

    /// Number of distinct labels seen (node, edge, mark and change labels).
    pub fn num_labels(&self) -> usize {
        self.labels.len()
    }

    fn filter(&self, vocab: &Vocabulary) -> FeatureFilter {
        FeatureFilter::new(
            vocab,
            self.config.features == Features::All,
            &self.config.exclude,
        )
    }

    fn objects(view: StateView<'_>, extra: impl Iterator<Item = ObjectId>) -> Vec<ObjectId> {
        view.objects().iter().copied().chain(extra).collect()
    }

    /// Make the cache describe `ctx` (rebuild it if the state or the action
    /// list changed, or caching is off).
    fn prepare(&mut self, ctx: &Choice<'_>) {
        let valid = self.config.cache
            && self.cache.as_ref().is_some_and(|c| {
                c.actions.as_slice() == ctx.actions && c.state.view() == ctx.state
            });
        if valid {
            return;
        }
        self.stats.states += 1;
        let filter = self.filter(ctx.vocab);
        let facts: Vec<Fact> = ctx.state.facts().collect();
        let mut b = Builder::new(Self::objects(
            ctx.state,
            ctx.actions.iter().flat_map(|a| a.args.iter().copied()),
        ));
        for f in facts.iter().filter(|f| filter.keeps(f)) {
            b.fact(ctx.vocab, &mut self.labels, f, None);
        }
        let graph = b.build();
        let args = ctx
            .actions
            .iter()
            .map(|a| {
                a.args
                    .iter()
                    .map(|&o| graph.node(o).expect("argument is a node"))
                    .collect()
            })
            .collect();
        self.cache = Some(Cache {
            state: State::new(facts).expect("facts of a valid state"),
            actions: ctx.actions.to_vec(),
            graph,
            args,
            ov_index: Vec::new(),
            overlaps: Overlaps::default(),
            dp_index: Vec::new(),
            dp: Vec::new(),
            entries: vec![Entry::default(); ctx.actions.len()],
        });
    }

    /// Q(s, a), the best match score and the number of tied experiences for
    /// every legal action (with `positive_only`, over the experiences with
    /// ρ > 0).
    pub fn evaluate(&mut self, ctx: &Choice<'_>) -> Vec<ActionValue> {
        self.prepare(ctx);
        let NnAgent {
            stored,
            by_symbol,
            cache,
            scratch,
            buf,
            order,
            stats,
            ..
        } = self;
        let cache = cache.as_mut().expect("prepared");
        if cache.ov_index.len() < stored.len() {
            cache.ov_index.resize(stored.len(), NONE);
            cache.dp_index.resize(stored.len(), NONE);
        }
        let q = &cache.graph;
        for (i, a) in ctx.actions.iter().enumerate() {
            let list: &[u32] = by_symbol.get(a.symbol.index()).map_or(&[], |l| l);
            let entry = &mut cache.entries[i];
            if entry.upto >= list.len() {
                continue;
            }
            let q_anchors = &cache.args[i];
            order.clear();
            for &k in &list[entry.upto..] {
                let st = &stored[k as usize];
                if cache.ov_index[k as usize] == NONE {
                    cache.ov_index[k as usize] = cache.overlaps.push(&st.graph, q);
                }
                let ov = cache.overlaps.get(cache.ov_index[k as usize]);
                order.push((ov.bound(q.n, &st.anchors, q_anchors), k));
            }
            order.sort_unstable_by(|x, y| y.0.cmp(&x.0).then(x.1.cmp(&y.1)));
            for (n, &(bound, k)) in order.iter().enumerate() {
                if entry.best.is_some_and(|b| bound < b) {
                    stats.pruned += (order.len() - n) as u64;
                    break;
                }
                let st = &stored[k as usize];
                let ov = cache.overlaps.get(cache.ov_index[k as usize]);
                stats.matches += 1;
                let found = match &st.rooting {
                    Some(root) if tree::applicable(q, &st.anchors, q_anchors) => {
                        if cache.dp_index[k as usize] == NONE {
                            cache.dp_index[k as usize] = cache.dp.len() as u32;
                            let len = tree::table_len(&st.graph, q);
                            cache.dp.resize(cache.dp.len() + len, UNKNOWN);
                        }
                        let at = cache.dp_index[k as usize] as usize;
                        let len = tree::table_len(&st.graph, q);
                        let mut dp = TreeDp {
                            e: &st.graph,
                            root,
                            q,
                            ov,
                            memo: &mut cache.dp[at..at + len],
                            buf,
                        };
                        stats.tree_matches += 1;
                        Some(dp.score(&st.anchors, q_anchors))
                            .filter(|&s| s >= entry.best.unwrap_or(0))
                    }
                    _ => {
                        let problem = Problem {
                            e: &st.graph,
                            pairs: &st.pairs,
                            q,
                            ov,
                            e_anchors: &st.anchors,
                            q_anchors,
                        };
                        best_score(&problem, entry.best.unwrap_or(0), scratch)
                    }
                };
                let Some(s) = found else {
                    continue;
                };
                match entry.best {
                    Some(b) if s == b => {
                        entry.sum += st.reward;
                        entry.count += 1;
                    }
                    Some(b) if s < b => {}
                    _ => {
                        entry.best = Some(s);
                        entry.sum = st.reward;
                        entry.count = 1;
                    }
                }
            }
            entry.upto = list.len();
        }
        cache
            .entries
            .iter()
            .map(|e| ActionValue {
                value: if e.count > 0 {
                    e.sum / e.count as f64
                } else {
                    0.0
                },
                score: e.best,
                ties: e.count,
            })
            .collect()
    }

    /// The actions that already failed in `ctx`'s state in this episode
    /// (`positive_only` only).
    fn failed_here(&self, ctx: &Choice<'_>) -> &[GroundAtom] {
        match &self.failed {
            Some(f) if f.episode == ctx.episode && f.state.view() == ctx.state => &f.actions,
            _ => &[],
        }
    }
}

impl Agent for NnAgent {
    fn name(&self) -> &str {
        &self.name
    }

    fn choose(&mut self, ctx: &Choice<'_>, rng: &mut dyn Rng) -> usize {
        assert!(!ctx.actions.is_empty(), "no legal action to choose from");
        let values = self.evaluate(ctx);
        let score = |v: &ActionValue| v.score.map_or(-1.0, |s| s as f64);
        if !self.config.positive_only {
            // Among equal values, trust the closest match when it promises a
            // gain and doubt it when it predicts a loss: with a negative
            // value a better match only means stronger evidence of failure
            // (the exact match of the action that just failed scores best,
            // and preferring it would repeat that action forever).
            let keys: Vec<(f64, f64)> = values
                .iter()
                .map(|v| {
                    let sign = if v.value > 0.0 {
                        1.0
                    } else if v.value < 0.0 {
                        -1.0
                    } else {
                        0.0
                    };
                    (v.value, score(v) * sign)
                })
                .collect();
            return argmax_ties(&keys, rng);
        }
        let failed = self.failed_here(ctx);
        let mut open: Vec<usize> = (0..ctx.actions.len())
            .filter(|&i| !failed.contains(&ctx.actions[i]))
            .collect();
        if open.is_empty() {
            open = (0..ctx.actions.len()).collect();
        }
        let keys: Vec<(f64, f64)> = open
            .iter()
            .map(|&i| (score(&values[i]), values[i].value))
            .collect();
        open[argmax_ties(&keys, rng)]
    }

    fn learn(&mut self, t: &Transition<'_>) -> Result<LearnInfo, AgentError> {
        let start = Instant::now();
        let Encoded {
            graph,
            iso,
            colours,
            hash,
        } = self.encode(t);
        let reward = t.reward;
        let duplicate = self.by_hash.get(&hash).is_some_and(|ks| {
            ks.iter().any(|&k| {
                let s = &self.stored[k as usize];
                s.reward == reward && isomorphic(&s.iso, &s.colours, &iso, &colours)
            })
        });
        if self.config.positive_only && reward <= 0.0 {
            match &mut self.failed {
                Some(f) if f.episode == t.episode && f.state.view() == t.pre => {
                    if !f.actions.contains(t.action) {
                        f.actions.push(t.action.clone());
                    }
                }
                _ => {
                    self.failed = Some(Failed {
                        episode: t.episode,
                        state: State::new(t.pre.facts().collect()).expect("valid state"),
                        actions: vec![t.action.clone()],
                    });
                }
            }
        }
        if !duplicate {
            let k = self.stored.len() as u32;
            let anchors: Vec<u32> = t
                .action
                .args
                .iter()
                // `encode` makes every action argument a node.
                .map(|&o| graph.node(o).expect("argument is a node"))
                .collect();
            let pairs = edge_pairs(&graph);
            let rooting = if self.config.tree_dp {
                Rooting::new(&graph, &anchors)
            } else {
                None
            };
            self.stored.push(Stored {
                symbol: t.action.symbol,
                reward,
                graph,
                pairs,
                anchors,
                rooting,
                iso,
                colours,
            });
            self.by_hash.entry(hash).or_default().push(k);
            if !self.config.positive_only || reward > 0.0 {
                let s = t.action.symbol.index();
                if self.by_symbol.len() <= s {
                    self.by_symbol.resize(s + 1, Vec::new());
                }
                self.by_symbol[s].push(k);
            }
        }
        Ok(LearnInfo {
            stored: !duplicate,
            relearned: false,
            seconds: start.elapsed().as_secs_f64(),
        })
    }

    fn model_size(&self) -> usize {
        self.stored.len()
    }

    fn values(&mut self, ctx: &Choice<'_>) -> Option<Vec<f64>> {
        Some(self.evaluate(ctx).into_iter().map(|v| v.value).collect())
    }
}

/// The graphs of one experience.
struct Encoded {
    /// The pre-state graph (state features).
    graph: Graph,
    /// With marks and change labels.
    iso: Graph,
    /// WL colours of `iso`.
    colours: Vec<u64>,
    /// Hash of `iso`, its colours and the reward.
    hash: u64,
}

impl NnAgent {
    /// Build the graphs of an experience.
    fn encode(&mut self, t: &Transition<'_>) -> Encoded {
        let filter = self.filter(t.vocab);
        let mut pre = filter.facts(t.pre);
        let mut post = filter.facts(t.post);
        pre.sort_unstable();
        post.sort_unstable();
        let objects = Self::objects(
            t.pre,
            t.post.objects().iter().chain(t.action.args.iter()).copied(),
        );
        let mut b = Builder::new(objects);
        for f in &pre {
            b.fact(t.vocab, &mut self.labels, f, None);
        }
        let mut iso = b.clone();
        iso.marks(&mut self.labels, t.action.symbol, &t.action.args);
        let (mut i, mut j) = (0, 0);
        while i < pre.len() || j < post.len() {
            let ord = match (pre.get(i), post.get(j)) {
                (Some(x), Some(y)) => x.atom.cmp(&y.atom),
                (Some(_), None) => std::cmp::Ordering::Less,
                _ => std::cmp::Ordering::Greater,
            };
            match ord {
                std::cmp::Ordering::Less => {
                    iso.fact(t.vocab, &mut self.labels, &pre[i], Some(false));
                    i += 1;
                }
                std::cmp::Ordering::Greater => {
                    iso.fact(t.vocab, &mut self.labels, &post[j], Some(true));
                    j += 1;
                }
                std::cmp::Ordering::Equal => {
                    if pre[i].value != post[j].value {
                        iso.fact(t.vocab, &mut self.labels, &pre[i], Some(false));
                        iso.fact(t.vocab, &mut self.labels, &post[j], Some(true));
                    }
                    i += 1;
                    j += 1;
                }
            }
        }
        let graph = b.build();
        let iso = iso.build();
        let colours = wl_colours(&iso);
        let reward_key = if t.reward == 0.0 {
            0
        } else {
            t.reward.to_bits()
        };
        let hash = graph_hash(&iso, &colours, reward_key);
        Encoded {
            graph,
            iso,
            colours,
            hash,
        }
    }

    /// The stored experiences per action symbol (name, count), in symbol id
    /// order, for reports.
    pub fn memory_by_symbol(&self, vocab: &Vocabulary) -> Vec<(String, usize)> {
        let mut counts: Vec<usize> = Vec::new();
        for s in &self.stored {
            let i = s.symbol.index();
            if counts.len() <= i {
                counts.resize(i + 1, 0);
            }
            counts[i] += 1;
        }
        counts
            .iter()
            .enumerate()
            .filter(|(_, c)| **c > 0)
            .map(|(i, &c)| (vocab.symbol(SymbolId::from(i)).name.clone(), c))
            .collect()
    }
}
