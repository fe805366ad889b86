//! Experiences `(s, a, s', reward)` and experience sets.

use crate::derive::Deriver;
use crate::ids::{ObjectId, StateId, SymbolId};
use crate::literal::{Fact, GroundAtom};
use crate::state::{StateError, StatePool, StateView, normalize_facts};
use crate::value::Value;
use crate::vocab::{SymbolKind, Vocabulary};
use smallvec::SmallVec;

/// What changed between the pre- and the post-state of an experience, on
/// primitive symbols only.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Change {
    /// Binary atoms true after and not before.
    pub added: Vec<GroundAtom>,
    /// Binary atoms true before and not after.
    pub removed: Vec<GroundAtom>,
    /// Function atoms whose value differs: (atom, before, after); `None` where
    /// the atom is undefined.
    pub changed: Vec<(GroundAtom, Option<Value>, Option<Value>)>,
    /// The objects mentioned by the change: first those of removed atoms and
    /// changed values, then those of added atoms, each once.
    pub objects: SmallVec<[ObjectId; 4]>,
}

impl Change {
    /// Is nothing changed?
    pub fn is_empty(&self) -> bool {
        self.added.is_empty() && self.removed.is_empty() && self.changed.is_empty()
    }

    /// Number of changed atoms.
    pub fn len(&self) -> usize {
        self.added.len() + self.removed.len() + self.changed.len()
    }

    /// The change between two states given by their primitive facts, both
    /// sorted (see [`normalize_facts`]).
    pub fn between(vocab: &Vocabulary, pre: &[Fact], post: &[Fact]) -> Change {
        let mut c = Change::default();
        let (mut i, mut j) = (0, 0);
        let is_fn = |f: &Fact| vocab.symbol(f.atom.symbol).is_function();
        while i < pre.len() || j < post.len() {
            let ord = match (pre.get(i), post.get(j)) {
                (Some(a), Some(b)) => a.atom.cmp(&b.atom),
                (Some(_), None) => std::cmp::Ordering::Less,
                (None, Some(_)) => std::cmp::Ordering::Greater,
                (None, None) => unreachable!(),
            };
            match ord {
                std::cmp::Ordering::Equal => {
                    let (a, b) = (&pre[i], &post[j]);
                    if is_fn(a) && a.value != b.value {
                        c.changed
                            .push((a.atom.clone(), Some(a.value), Some(b.value)));
                    }
                    i += 1;
                    j += 1;
                }
                std::cmp::Ordering::Less => {
                    let a = &pre[i];
                    if is_fn(a) {
                        c.changed.push((a.atom.clone(), Some(a.value), None));
                    } else {
                        c.removed.push(a.atom.clone());
                    }
                    i += 1;
                }
                std::cmp::Ordering::Greater => {
                    let b = &post[j];
                    if is_fn(b) {
                        c.changed.push((b.atom.clone(), None, Some(b.value)));
                    } else {
                        c.added.push(b.atom.clone());
                    }
                    j += 1;
                }
            }
        }
        let mut objs: SmallVec<[ObjectId; 4]> = SmallVec::new();
        let mut note = |a: &GroundAtom| {
            for &o in &a.args {
                if !objs.contains(&o) {
                    objs.push(o);
                }
            }
        };
        c.removed.iter().for_each(&mut note);
        c.changed.iter().for_each(|(a, _, _)| note(a));
        c.added.iter().for_each(&mut note);
        c.objects = objs;
        c
    }
}

/// One experience.
#[derive(Clone, Debug, PartialEq)]
pub struct Experience {
    /// The state before the action (primitive and derived facts).
    pub pre: StateId,
    /// The ground action.
    pub action: GroundAtom,
    /// The state after the action.
    pub post: StateId,
    /// One reward per reward function (the first is "the" reward).
    pub rewards: SmallVec<[f64; 2]>,
    /// Weight (1 unless compressed).
    pub weight: f64,
    /// The change on primitive symbols.
    pub change: Change,
}

impl Experience {
    /// The first reward (0 if none).
    pub fn reward(&self) -> f64 {
        self.rewards.first().copied().unwrap_or(0.0)
    }
}

/// Errors adding an experience.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum ExperienceError {
    /// A state could not be built.
    #[error(transparent)]
    State(#[from] StateError),
    /// The action symbol is not an action.
    #[error("`{0}` is not an action symbol")]
    NotAnAction(String),
    /// The action has the wrong number of arguments.
    #[error("action `{name}` takes {want} arguments, got {got}")]
    ActionArity {
        /// The action.
        name: String,
        /// Its arity.
        want: usize,
        /// Given.
        got: usize,
    },
}

/// Experiences with their states stored in one [`StatePool`].
///
/// States are interned: experiences whose states have the same primitive
/// facts (and, when the deriver reads the previous state for
/// `function_change`, the same predecessor) share one [`StateId`], derived
/// and indexed once. Exploration data repeat few states many times (10⁵
/// generated chain experiences hold 486 distinct states), so this saves most
/// of the derivation time and memory of loading them; every view of every
/// experience is the same as without sharing.
#[derive(Clone, Debug, Default)]
pub struct ExperienceSet {
    pool: StatePool,
    experiences: Vec<Experience>,
    index: StateIndex,
}

/// The interned states of an experience set, by hash of their primitive
/// facts; valid for the deriver that derived them (see [`Deriver::id`]).
#[derive(Clone, Debug, Default)]
struct StateIndex {
    deriver: u64,
    hasher: hashbrown::DefaultHashBuilder,
    table: hashbrown::HashTable<Interned>,
}

#[derive(Clone, Copy, Debug)]
struct Interned {
    hash: u64,
    id: StateId,
    /// The state it was derived after (`function_change`), if any.
    previous: Option<StateId>,
}

impl StateIndex {
    fn hash(&self, prims: &[Fact], previous: Option<StateId>) -> u64 {
        use std::hash::{BuildHasher, Hash, Hasher};
        let mut h = self.hasher.build_hasher();
        previous.hash(&mut h);
        for f in prims {
            f.atom.hash(&mut h);
            f.value.0.to_bits().hash(&mut h);
        }
        h.finish()
    }
}

/// Are the facts of `state` that `deriver` does not derive exactly `prims`
/// (same atoms, same value bits)? Compares symbol by symbol against the
/// state's tuples, without building facts.
fn same_primitives(state: StateView<'_>, prims: &[Fact], deriver: &Deriver) -> bool {
    let mut rest = prims;
    for s in state.symbols().filter(|&s| !deriver.is_derived(s)) {
        let n = state.count(s);
        if rest.len() < n || rest[..n].iter().any(|f| f.atom.symbol != s) {
            return false;
        }
        let (block, tail) = rest.split_at(n);
        let arity = block[0].atom.args.len();
        if state.arity(s) != Some(arity) {
            return false;
        }
        let t = state.tuples(s, arity);
        let same = t.len() == n
            && block.iter().enumerate().all(|(k, f)| {
                t.get(k) == f.atom.args.as_slice() && t.value(k).0.to_bits() == f.value.0.to_bits()
            });
        if !same {
            return false;
        }
        rest = tail;
    }
    rest.is_empty()
}

impl ExperienceSet {
    /// An empty set.
    pub fn new() -> ExperienceSet {
        ExperienceSet::default()
    }

    /// Add an experience from the *primitive* facts of its two states (derived
    /// facts given here are dropped and recomputed by `deriver`; the post-state
    /// is derived with the pre-state as its predecessor, for `function_change`).
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        vocab: &Vocabulary,
        deriver: &Deriver,
        pre: Vec<Fact>,
        action: GroundAtom,
        post: Vec<Fact>,
        rewards: impl IntoIterator<Item = f64>,
        weight: f64,
    ) -> Result<usize, ExperienceError> {
        let sym = vocab.symbol(action.symbol);
        if sym.kind != SymbolKind::Action {
            return Err(ExperienceError::NotAnAction(sym.name.clone()));
        }
        if sym.arity as usize != action.args.len() {
            return Err(ExperienceError::ActionArity {
                name: sym.name.clone(),
                want: sym.arity as usize,
                got: action.args.len(),
            });
        }
        let pre = primitives(vocab, pre)?;
        let post = primitives(vocab, post)?;
        let change = Change::between(vocab, &pre, &post);
        let pre_id = self.intern(vocab, deriver, pre, None)?;
        let previous = deriver.needs_previous().then_some(pre_id);
        let post_id = self.intern(vocab, deriver, post, previous)?;
        self.experiences.push(Experience {
            pre: pre_id,
            action,
            post: post_id,
            rewards: rewards.into_iter().collect(),
            weight,
            change,
        });
        Ok(self.experiences.len() - 1)
    }

    /// The state with these primitive facts (sorted, deduplicated), derived
    /// after `previous` if given: the stored one if there is one, else
    /// derived and stored.
    fn intern(
        &mut self,
        vocab: &Vocabulary,
        deriver: &Deriver,
        prims: Vec<Fact>,
        previous: Option<StateId>,
    ) -> Result<StateId, StateError> {
        if self.index.deriver != deriver.id() {
            // States derived by another deriver may differ: start afresh.
            self.index = StateIndex {
                deriver: deriver.id(),
                ..StateIndex::default()
            };
        }
        let hash = self.index.hash(&prims, previous);
        let pool = &self.pool;
        let found = self.index.table.find(hash, |e| {
            e.hash == hash
                && e.previous == previous
                && same_primitives(pool.view(e.id), &prims, deriver)
        });
        if let Some(e) = found {
            return Ok(e.id);
        }
        let all = match previous {
            Some(p) => deriver.derive_with_previous(vocab, prims, Some(self.pool.view(p)))?,
            None => deriver.derive(vocab, prims)?,
        };
        let id = self.pool.push_sorted(&all)?;
        let entry = Interned { hash, id, previous };
        self.index.table.insert_unique(hash, entry, |e| e.hash);
        Ok(id)
    }

    /// Number of experiences.
    pub fn len(&self) -> usize {
        self.experiences.len()
    }

    /// Is it empty?
    pub fn is_empty(&self) -> bool {
        self.experiences.is_empty()
    }

    /// Experience `i`.
    pub fn get(&self, i: usize) -> &Experience {
        &self.experiences[i]
    }

    /// Mutable access to experience `i` (e.g. to change weights or rewards).
    pub fn get_mut(&mut self, i: usize) -> &mut Experience {
        &mut self.experiences[i]
    }

    /// All experiences.
    pub fn iter(&self) -> std::slice::Iter<'_, Experience> {
        self.experiences.iter()
    }

    /// The pre-state of experience `i`.
    #[inline]
    pub fn pre(&self, i: usize) -> StateView<'_> {
        self.pool.view(self.experiences[i].pre)
    }

    /// The post-state of experience `i`.
    #[inline]
    pub fn post(&self, i: usize) -> StateView<'_> {
        self.pool.view(self.experiences[i].post)
    }

    /// The state pool (each distinct state once, see [`ExperienceSet`]).
    pub fn pool(&self) -> &StatePool {
        &self.pool
    }

    /// Indices of the experiences whose action has symbol `s`.
    pub fn with_action(&self, s: SymbolId) -> Vec<usize> {
        (0..self.len())
            .filter(|&i| self.experiences[i].action.symbol == s)
            .collect()
    }
}

/// Keep the primitive facts, sorted and deduplicated.
pub fn primitives(vocab: &Vocabulary, mut facts: Vec<Fact>) -> Result<Vec<Fact>, StateError> {
    facts.retain(|f| {
        f.atom.symbol.index() < vocab.num_symbols()
            && vocab.symbol(f.atom.symbol).kind == SymbolKind::Primitive
    });
    normalize_facts(&mut facts)?;
    Ok(facts)
}
