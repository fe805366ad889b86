//! The explored part of a domain's state space: states interned by their
//! primitive facts ([`NodeId`]s), with their rewards, applicable actions and
//! outcome distributions computed once and cached.
//!
//! A [`Space`] lives for one planning call (or one simulation); everything
//! in it is a function of the domain, so caching never changes a result.

use crate::domain::{Domain, Step};
use crate::error::PlanError;
use hashbrown::HashMap;
use rand::RngExt;
use relkin_engine::{Fact, GroundAtom, State, StateView};
use std::cell::OnceCell;
use std::rc::Rc;

/// A state of a [`Space`] (an index into its states).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

impl NodeId {
    /// The id as an index.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One outcome of a step, with its successor interned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Branch {
    /// Its probability.
    pub prob: f64,
    /// The successor state.
    pub next: NodeId,
    /// The outcome reward.
    pub reward: f64,
    /// The factor on the value of what follows (κ below noise).
    pub weight: f64,
    /// Is this the noise outcome?
    pub noise: bool,
    /// Does the episode fail here?
    pub fail: bool,
}

struct Node {
    /// The state with its derived facts and indexes (dropped by
    /// [`Space::release`], built again when next viewed).
    state: OnceCell<State>,
    /// The primitive facts, as indices into the space's table of facts, in the facts'
    /// sorted order (a fact of a wide domain is 40 bytes, and the states of
    /// one search share nearly all of theirs).
    primitives: Rc<[u32]>,
    goal: bool,
    reward: f64,
    actions: Option<Rc<[GroundAtom]>>,
}

/// The successors of one state found so far, by the facts an outcome sets
/// (`true`) or clears (`false`), sorted ([`Space::step_with`]).
#[derive(Default)]
pub struct Successors {
    node: Option<NodeId>,
    by_changes: HashMap<Vec<(GroundAtom, bool)>, NodeId>,
}

/// What the outcome `lits` under `binding` changes in `state`: the atoms
/// whose truth it flips, sorted (`None` unless every literal sets or clears
/// a binary primitive predicate, so that the changes determine the
/// successor).
fn changes(
    domain: &Domain<'_>,
    state: StateView<'_>,
    lits: &[relkin_engine::Literal],
    binding: &[relkin_engine::ObjectId],
) -> Option<Vec<(GroundAtom, bool)>> {
    let v = domain.vocab();
    let mut last: Vec<(GroundAtom, bool)> = Vec::with_capacity(lits.len());
    for l in lits {
        let relkin_engine::Literal::Pred { positive, .. } = l else {
            return None;
        };
        let a = l.atom()?;
        let sym = a.symbol;
        if sym.index() >= v.num_symbols()
            || !v.is_primitive(sym)
            || v.symbol(sym).range != relkin_engine::Range::Binary
        {
            return None;
        }
        // Literals whose atom is not ground under the binding change
        // nothing (as in the successor).
        let Some(g) = relkin_rules::outcomes::ground(a, binding) else {
            continue;
        };
        match last.iter_mut().find(|(x, _)| *x == g) {
            Some(e) => e.1 = *positive,
            None => last.push((g, *positive)),
        }
    }
    last.retain(|(g, t)| state.contains(g.symbol, &g.args) != *t);
    last.sort();
    Some(last)
}

/// Interned states and cached expansions of a [`Domain`].
pub struct Space<'d, 'a> {
    domain: &'d Domain<'a>,
    nodes: Vec<Node>,
    /// Every primitive fact of an interned state, once.
    facts: Vec<Fact>,
    fact_ids: HashMap<Fact, u32>,
    index: HashMap<Rc<[u32]>, NodeId>,
    /// Build a state's index only when it is viewed ([`Space::lazy`]).
    lazy: bool,
    steps: HashMap<(NodeId, Step), Rc<[Branch]>>,
}

impl<'d, 'a> Space<'d, 'a> {
    /// An empty space.
    pub fn new(domain: &'d Domain<'a>) -> Space<'d, 'a> {
        Space {
            domain,
            nodes: Vec::new(),
            facts: Vec::new(),
            fact_ids: HashMap::new(),
            index: HashMap::new(),
            lazy: false,
            steps: HashMap::new(),
        }
    }

    /// This space, keeping a state's index (its derived facts and lookup
    /// tables) only from the first time it is viewed: a heuristic search
    /// generates all successors of a state at once and expands few of
    /// them, so its memory would be the indexes of states never looked at.
    /// Costs a second build of each viewed state.
    pub fn lazy(mut self) -> Space<'d, 'a> {
        self.lazy = true;
        self
    }

    /// The domain.
    pub fn domain(&self) -> &'d Domain<'a> {
        self.domain
    }

    /// Number of states interned so far.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Is the space empty?
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Intern the state with these facts (only its primitive facts count;
    /// derived facts are recomputed).
    pub fn add(&mut self, facts: &[Fact]) -> Result<NodeId, PlanError> {
        let v = self.domain.vocab();
        let mut prims: Vec<Fact> = facts
            .iter()
            .filter(|f| f.atom.symbol.index() < v.num_symbols() && v.is_primitive(f.atom.symbol))
            .cloned()
            .collect();
        relkin_engine::state::normalize_facts(&mut prims)?;
        self.intern(prims)
    }

    /// Intern a state given its sorted, deduplicated primitive facts.
    fn intern(&mut self, primitives: Vec<Fact>) -> Result<NodeId, PlanError> {
        let ids: Vec<u32> = primitives
            .iter()
            .map(|f| match self.fact_ids.get(f) {
                Some(&i) => i,
                None => {
                    let i = u32::try_from(self.facts.len()).expect("fewer than 2^32 facts");
                    self.facts.push(f.clone());
                    self.fact_ids.insert(f.clone(), i);
                    i
                }
            })
            .collect();
        if let Some(&id) = self.index.get(ids.as_slice()) {
            return Ok(id);
        }
        let state = self.domain.state(primitives)?;
        let reward = self.domain.reward();
        let node = Node {
            goal: reward.goal_holds(state.view()),
            reward: reward.value(state.view()),
            state: if self.lazy {
                OnceCell::new()
            } else {
                OnceCell::from(state)
            },
            primitives: ids.into(),
            actions: None,
        };
        let id = NodeId(u32::try_from(self.nodes.len()).expect("fewer than 2^32 states"));
        self.index.insert(node.primitives.clone(), id);
        self.nodes.push(node);
        Ok(id)
    }

    /// The indexed state.
    pub fn view(&self, id: NodeId) -> StateView<'_> {
        let node = &self.nodes[id.index()];
        node.state
            .get_or_init(|| {
                // `intern` built this state from the same facts already.
                self.domain
                    .state(self.primitives(id))
                    .expect("an interned state builds again")
            })
            .view()
    }

    /// Drop the indexed state of `id` (its primitive facts, goal and reward
    /// stay; [`Space::view`] builds it again): a search generates many
    /// states it never expands, and their indexes would dominate its memory.
    pub fn release(&mut self, id: NodeId) {
        self.nodes[id.index()].state.take();
    }

    /// The primitive facts of a state, sorted.
    pub fn primitives(&self, id: NodeId) -> Vec<Fact> {
        self.primitive_facts(id).cloned().collect()
    }

    /// The primitive facts of a state, sorted, without copying them.
    pub fn primitive_facts(&self, id: NodeId) -> impl Iterator<Item = &Fact> + '_ {
        self.nodes[id.index()]
            .primitives
            .iter()
            .map(|&i| &self.facts[i as usize])
    }

    /// Does the goal hold?
    pub fn goal(&self, id: NodeId) -> bool {
        self.nodes[id.index()].goal
    }

    /// The state reward R(s).
    pub fn reward(&self, id: NodeId) -> f64 {
        self.nodes[id.index()].reward
    }

    /// Does an episode stop in `id` at step `t` of `horizon` (the horizon is
    /// reached, or a goal state under the absorbing objective)?
    pub fn terminal(&self, id: NodeId, t: usize, horizon: usize) -> bool {
        t >= horizon || (self.domain.absorbing() && self.goal(id))
    }

    /// The ground actions a non-default rule explains in `id`.
    pub fn actions(&mut self, id: NodeId) -> Rc<[GroundAtom]> {
        let a = self.actions_uncached(id);
        self.nodes[id.index()].actions = Some(a.clone());
        a
    }

    /// [`Space::actions`] without keeping them: a search expands each
    /// state once and needs its actions only then, and where learned rules
    /// explain thousands of actions per state (gripper's, without
    /// contexts) the kept lists would hold most of its memory.
    pub fn actions_uncached(&self, id: NodeId) -> Rc<[GroundAtom]> {
        match &self.nodes[id.index()].actions {
            Some(a) => a.clone(),
            None => self.domain.applicable(self.view(id)).into(),
        }
    }

    /// The choices of a planner in `id`: [`Step::Noop`] followed by the
    /// explained actions.
    pub fn choices(&mut self, id: NodeId) -> Vec<Step> {
        let acts = self.actions(id);
        std::iter::once(Step::Noop)
            .chain(acts.iter().cloned().map(Step::Act))
            .collect()
    }

    /// The outcomes of `step` in `id`, successors interned.
    pub fn step(&mut self, id: NodeId, step: &Step) -> Result<Rc<[Branch]>, PlanError> {
        if let Some(b) = self.steps.get(&(id, step.clone())) {
            return Ok(b.clone());
        }
        let branches = self.compute_step(id, step, &mut Successors::default())?;
        self.steps.insert((id, step.clone()), branches.clone());
        Ok(branches)
    }

    /// [`Space::step`] without keeping the outcomes (the successors are
    /// interned all the same, in the same order): a search looks at the
    /// outcomes of every action of a state once, and on gripper with
    /// learned rules that is ~10,000 actions per expanded state, whose kept
    /// outcomes held ~2 million entries (more than half a gigabyte) per
    /// call.
    pub fn step_uncached(&mut self, id: NodeId, step: &Step) -> Result<Rc<[Branch]>, PlanError> {
        self.step_with(id, step, &mut Successors::default())
    }

    /// [`Space::step_uncached`], with the successors of `id` found so far
    /// looked up in `memo` by the changes an outcome makes (only outcomes
    /// that set or clear binary primitive predicates; others are computed):
    /// where thousands of actions lead to a few hundred states (gripper's
    /// learned rules: `pick(b, r, g)` of a ball not in `r` changes the same
    /// facts for every such `r`), only the first of each builds and
    /// interns its successor. The same outcomes and ids as
    /// [`Space::step`].
    pub fn step_with(
        &mut self,
        id: NodeId,
        step: &Step,
        memo: &mut Successors,
    ) -> Result<Rc<[Branch]>, PlanError> {
        if let Some(b) = self.steps.get(&(id, step.clone())) {
            return Ok(b.clone());
        }
        self.compute_step(id, step, memo)
    }

    /// The outcomes of `step` in `id`, computed (not looked up in the
    /// kept ones), successors looked up in `memo` first.
    fn compute_step(
        &mut self,
        id: NodeId,
        step: &Step,
        memo: &mut Successors,
    ) -> Result<Rc<[Branch]>, PlanError> {
        if memo.node != Some(id) {
            memo.node = Some(id);
            memo.by_changes.clear();
        }
        let branches: Rc<[Branch]> = match step {
            Step::Noop => vec![Branch {
                prob: 1.0,
                next: id,
                reward: 0.0,
                weight: 1.0,
                noise: false,
                fail: false,
            }]
            .into(),
            Step::Act(a) => {
                let domain = self.domain;
                let out = domain.outcomes(self.view(id), a);
                let mut v = Vec::with_capacity(out.branches.len());
                for b in &out.branches {
                    let next = match &b.effect {
                        crate::domain::Effect::None => id,
                        e @ crate::domain::Effect::Rule { rule, outcome } => {
                            let lits = &domain.rules().rules[*rule].outcomes[*outcome].literals;
                            let key = changes(domain, self.view(id), lits, &out.binding);
                            match key.as_ref().and_then(|k| memo.by_changes.get(k)) {
                                Some(&n) => n,
                                None => {
                                    let facts = domain.successor(self.view(id), &out, e);
                                    let n = self.intern(facts)?;
                                    if let Some(k) = key {
                                        memo.by_changes.insert(k, n);
                                    }
                                    n
                                }
                            }
                        }
                    };
                    v.push(Branch {
                        prob: b.prob,
                        next,
                        reward: b.reward,
                        weight: b.weight,
                        noise: b.noise,
                        fail: b.fail,
                    });
                }
                v.into()
            }
        };
        Ok(branches)
    }

    /// Draw one of `branches` by probability.
    pub fn sample<R: rand::Rng + ?Sized>(branches: &[Branch], rng: &mut R) -> Branch {
        branches[Space::sample_index(branches, rng)]
    }

    /// The index of one of `branches`, drawn by probability.
    pub fn sample_index<R: rand::Rng + ?Sized>(branches: &[Branch], rng: &mut R) -> usize {
        let total: f64 = branches.iter().map(|b| b.prob).sum();
        let mut x = rng.random::<f64>() * total;
        for (i, b) in branches.iter().enumerate() {
            x -= b.prob;
            if x < 0.0 {
                return i;
            }
        }
        branches.len() - 1
    }
}
