//! Agents: observe a relational state, choose a ground action, learn from the
//! experience.
//!
//! Every learner of the experiments (docs/experiments.md §6) implements [`Agent`]:
//!
//! * [`RandomAgent`] — uniform over the legal actions, no learning (docs/experiments.md §6.2);
//! * [`NnAgent`] — nearest neighbour by anchored subgraph isomorphism over
//!   unique stored experiences (docs/experiments.md §6.3);
//! * the rule learners (relkin-rules) — written on top of the same trait;
//! * [`PlanningAgent`] — a rule learner that acts by planning towards the
//!   episode's goal with the rules learned so far (relkin-plan).
//!
//! Exploration is a wrapper: [`EpsilonGreedy`] takes a random legal action
//! with probability ε(n) ([`Epsilon`], default exp(−3n/N), n = 1..N) and asks
//! the wrapped agent for its greedy choice otherwise.
//!
//! # Determinism
//!
//! Agents never create randomness of their own: every random decision
//! (exploration, tie-breaking) draws from the `rng` passed to
//! [`Agent::choose`], which the runner seeds explicitly (e.g. one
//! `rand_chacha::ChaCha8Rng` stream per learner and run). Given the same
//! sequence of choices and transitions and the same rng stream, an agent
//! makes the same choices. Learning ([`Agent::learn`]) is deterministic and
//! takes no rng; an agent that needs randomness to learn (e.g. a seeded
//! rule search) keeps its own seed.
//!
//! # Example
//!
//! A task-sensitive rule agent learns from two experiences that pushing a
//! box opens it (reward 1) and that waiting does nothing (−0.1), and then
//! pushes an unseen box:
//!
//! ```
//! use rand::SeedableRng;
//! use relkin_agents::{Agent, Choice, Relearn, RuleAgent, Transition};
//! use relkin_engine::{Deriver, Fact, GroundAtom, Range, State, SymbolKind, Vocabulary};
//!
//! let mut v = Vocabulary::new();
//! let push = v.declare("push", 1, SymbolKind::Action, Range::Binary)?;
//! let wait = v.declare("wait", 1, SymbolKind::Action, Range::Binary)?;
//! let boxed = v.declare("box", 1, SymbolKind::Primitive, Range::Binary)?;
//! let open = v.declare("open", 1, SymbolKind::Primitive, Range::Binary)?;
//! let (a, b) = (v.intern_object("a"), v.intern_object("b"));
//! let mut agent = RuleAgent::task_sensitive(Deriver::new(&v)?, 1, Relearn::Strict);
//! let closed = |o| State::new(vec![Fact::pred(boxed, [o])]);
//! let opened = |o| State::new(vec![Fact::pred(boxed, [o]), Fact::pred(open, [o])]);
//! for (action, post, reward) in [(push, opened(a)?, 1.0), (wait, closed(a)?, -0.1)] {
//!     let pre = closed(a)?;
//!     let info = agent.learn(&Transition {
//!         vocab: &v,
//!         pre: pre.view(),
//!         action: &GroundAtom::new(action, [a]),
//!         post: post.view(),
//!         reward,
//!         episode: 0,
//!     })?;
//!     assert!(info.stored);
//! }
//! let state = closed(b)?;
//! let actions = [GroundAtom::new(wait, [b]), GroundAtom::new(push, [b])];
//! let ctx = Choice { vocab: &v, state: state.view(), actions: &actions, episode: 0, episodes: 1 };
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
//! assert_eq!(agent.choose(&ctx, &mut rng), 1, "push the unseen box");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use rand::{Rng, RngExt};
use relkin_engine::io::Goal;
use relkin_engine::{GroundAtom, StateView, Vocabulary};

pub mod nn;
pub mod planning;
pub mod random;
pub mod rules;

pub use nn::{ActionValue, Features, NnAgent, NnConfig, NnStats};
pub use planning::{Budget, PlanStats, PlannerKind, PlanningAgent, PlanningConfig};
pub use random::RandomAgent;
pub use rules::{Relearn, RuleAgent, Ties};

/// What an agent sees when it has to act.
#[derive(Clone, Copy, Debug)]
pub struct Choice<'a> {
    /// The vocabulary of the world (symbols and object names).
    pub vocab: &'a Vocabulary,
    /// The current state, derived facts included.
    pub state: StateView<'a>,
    /// The legal ground actions; [`Agent::choose`] returns an index into this
    /// slice. Never empty.
    pub actions: &'a [GroundAtom],
    /// The index of the current episode, 0-based (`0..episodes`).
    pub episode: usize,
    /// The number of episodes of the experiment (N of the ε schedule).
    pub episodes: usize,
}

/// One experience `(s, a, s', ρ)` as it is handed to [`Agent::learn`].
#[derive(Clone, Copy, Debug)]
pub struct Transition<'a> {
    /// The vocabulary of the world.
    pub vocab: &'a Vocabulary,
    /// The state before the action, derived facts included.
    pub pre: StateView<'a>,
    /// The executed ground action.
    pub action: &'a GroundAtom,
    /// The state after the action, derived facts included.
    pub post: StateView<'a>,
    /// The reward of the step (docs/experiments.md §2.3: +1 for a new joint,
    /// −0.1 otherwise; the chain bonus is not part of it unless the runner's
    /// `bonus_in_experience` flag says so).
    pub reward: f64,
    /// The index of the episode, 0-based.
    pub episode: usize,
}

/// What [`Agent::learn`] did with an experience.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LearnInfo {
    /// The experience was added to the model's memory (for the NN agent: it
    /// was not isomorphic to a stored one; for a rule learner: it was
    /// appended to the experience set).
    pub stored: bool,
    /// The model was re-learned (a rule learner's search ran). Always
    /// `false` for memory-based agents.
    pub relearned: bool,
    /// Wall-clock seconds spent in `learn`.
    pub seconds: f64,
}

/// Why an agent could not learn from an experience.
#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    /// The experience does not fit the vocabulary (a rule agent could not
    /// store it).
    #[error("storing the experience: {0}")]
    Experience(#[from] relkin_engine::ExperienceError),
    /// Re-learning the rules failed; the previous rules are kept.
    #[error("re-learning: {0}")]
    Learn(#[from] relkin_rules::LearnError),
}

/// A learning agent.
///
/// The protocol of one step: the runner calls [`choose`](Agent::choose) with
/// the current state and legal actions, executes the chosen action, and
/// calls [`learn`](Agent::learn) with the resulting transition. The trait is
/// object-safe (`Box<dyn Agent>` is an `Agent` too) and agents are `Send`,
/// so runs can be distributed over threads.
pub trait Agent: Send {
    /// The learner's name as used in the outputs (`random`, `nn`, `default`,
    /// `ts`).
    fn name(&self) -> &str;

    /// Choose one of `ctx.actions` (returns its index). Greedy agents return
    /// their greedy choice (exploration is added by [`EpsilonGreedy`]); ties
    /// are broken uniformly at random with `rng`.
    ///
    /// # Panics
    /// May panic if `ctx.actions` is empty.
    fn choose(&mut self, ctx: &Choice<'_>, rng: &mut dyn Rng) -> usize;

    /// Learn from one experience. An error leaves the agent usable (a rule
    /// agent keeps its previous rules); the runner records it.
    fn learn(&mut self, t: &Transition<'_>) -> Result<LearnInfo, AgentError>;

    /// The size of the model: stored unique experiences (NN), rules (rule
    /// learners), 0 (random).
    fn model_size(&self) -> usize;

    /// The agent's action values for `ctx.actions`, if it has any (for
    /// diagnostics and tests). Must not change what the agent will choose.
    fn values(&mut self, ctx: &Choice<'_>) -> Option<Vec<f64>> {
        let _ = ctx;
        None
    }

    /// The rule learner inside, if this is one (its rules and experiences
    /// are written out by the experiments and used to explain their
    /// behaviour); `None` for other agents.
    fn rule_agent(&self) -> Option<&RuleAgent> {
        None
    }

    /// A new episode starts, with `goal` as its task (a conjunction of
    /// ground literals to make true; `None`: the world's rewards alone).
    /// Agents that do not plan ignore it; the runner of an experiment with
    /// goals calls it before the episode's first choice.
    fn begin_episode(&mut self, goal: Option<&Goal>) {
        let _ = goal;
    }

    /// The planning agent inside, if this is one (its planning statistics
    /// are reported by the experiments); `None` for other agents.
    fn planning_agent(&self) -> Option<&PlanningAgent> {
        None
    }
}

impl<A: Agent + ?Sized> Agent for Box<A> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn choose(&mut self, ctx: &Choice<'_>, rng: &mut dyn Rng) -> usize {
        (**self).choose(ctx, rng)
    }
    fn learn(&mut self, t: &Transition<'_>) -> Result<LearnInfo, AgentError> {
        (**self).learn(t)
    }
    fn model_size(&self) -> usize {
        (**self).model_size()
    }
    fn values(&mut self, ctx: &Choice<'_>) -> Option<Vec<f64>> {
        (**self).values(ctx)
    }
    fn rule_agent(&self) -> Option<&RuleAgent> {
        (**self).rule_agent()
    }
    fn begin_episode(&mut self, goal: Option<&Goal>) {
        (**self).begin_episode(goal)
    }
    fn planning_agent(&self) -> Option<&PlanningAgent> {
        (**self).planning_agent()
    }
}

/// The exploration schedule ε(n) of the ε-greedy policy (docs/experiments.md
/// §2.4). ε depends only on the episode, so it is fixed within an episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Epsilon {
    /// ε(n) = exp(−rate · n / N) with N the number of episodes and n the
    /// episode number, 1-based (n = 1..N, ε(1) = 0.905, ε(N) = e⁻³ for
    /// rate 3) or 0-based (n = 0..N−1, ε = 1 in the first episode).
    Exponential {
        /// The decay rate (3 in the paper).
        rate: f64,
        /// Count episodes from 0 instead of 1.
        zero_based: bool,
    },
    /// The same ε in every episode (0 for a purely greedy evaluation; e⁻³ =
    /// the final value, for the generalisation test).
    Constant(f64),
}

impl Default for Epsilon {
    /// ε(n) = exp(−3n/N), n = 1..N.
    fn default() -> Epsilon {
        Epsilon::Exponential {
            rate: 3.0,
            zero_based: false,
        }
    }
}

impl Epsilon {
    /// ε = 0: always greedy.
    pub const ZERO: Epsilon = Epsilon::Constant(0.0);

    /// The 0-based variant of the default schedule (ε(0) = 1, ε(29) = 0.055
    /// for N = 30).
    pub fn zero_based() -> Epsilon {
        Epsilon::Exponential {
            rate: 3.0,
            zero_based: true,
        }
    }

    /// The value of the default schedule in the last episode (e⁻³), held
    /// constant.
    pub fn final_value() -> Epsilon {
        Epsilon::Constant((-3.0f64).exp())
    }

    /// ε in episode `episode` (0-based index) of `episodes`, clamped to
    /// [0, 1].
    pub fn at(&self, episode: usize, episodes: usize) -> f64 {
        let e = match *self {
            Epsilon::Exponential { rate, zero_based } => {
                let n = if zero_based { episode } else { episode + 1 } as f64;
                (-rate * n / episodes.max(1) as f64).exp()
            }
            Epsilon::Constant(e) => e,
        };
        if e.is_nan() { 0.0 } else { e.clamp(0.0, 1.0) }
    }
}

/// ε-greedy exploration around a greedy agent: with probability
/// ε([`Epsilon::at`]) a legal action uniformly at random, else the wrapped
/// agent's choice. Learning and the model are the wrapped agent's.
#[derive(Clone, Debug)]
pub struct EpsilonGreedy<A> {
    /// The greedy agent.
    pub inner: A,
    /// The schedule (may be changed between phases, e.g. to
    /// [`Epsilon::final_value`] for the generalisation test).
    pub epsilon: Epsilon,
    explored: u64,
    exploited: u64,
}

impl<A: Agent> EpsilonGreedy<A> {
    /// Wrap `inner` with the schedule `epsilon`.
    pub fn new(inner: A, epsilon: Epsilon) -> EpsilonGreedy<A> {
        EpsilonGreedy {
            inner,
            epsilon,
            explored: 0,
            exploited: 0,
        }
    }

    /// Number of random (exploratory) and of greedy choices made so far.
    pub fn counts(&self) -> (u64, u64) {
        (self.explored, self.exploited)
    }
}

impl<A: Agent> Agent for EpsilonGreedy<A> {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn choose(&mut self, ctx: &Choice<'_>, rng: &mut dyn Rng) -> usize {
        assert!(!ctx.actions.is_empty(), "no legal action to choose from");
        let eps = self.epsilon.at(ctx.episode, ctx.episodes);
        if eps > 0.0 && rng.random_bool(eps) {
            self.explored += 1;
            rng.random_range(0..ctx.actions.len())
        } else {
            self.exploited += 1;
            self.inner.choose(ctx, rng)
        }
    }

    fn learn(&mut self, t: &Transition<'_>) -> Result<LearnInfo, AgentError> {
        self.inner.learn(t)
    }

    fn model_size(&self) -> usize {
        self.inner.model_size()
    }

    fn values(&mut self, ctx: &Choice<'_>) -> Option<Vec<f64>> {
        self.inner.values(ctx)
    }

    fn rule_agent(&self) -> Option<&RuleAgent> {
        self.inner.rule_agent()
    }

    fn begin_episode(&mut self, goal: Option<&Goal>) {
        self.inner.begin_episode(goal)
    }

    fn planning_agent(&self) -> Option<&PlanningAgent> {
        self.inner.planning_agent()
    }
}

/// Tolerance under which two values count as tied in [`argmax_ties`]
/// (means of equal rewards can differ in the last bits).
pub const TIE_TOLERANCE: f64 = 1e-9;

/// The index of the lexicographically largest key (primary value first,
/// then the secondary one), each compared with [`TIE_TOLERANCE`]; ties are
/// broken uniformly at random with `rng` (which is drawn from only when
/// there is a tie). Greedy agents use it with (value, match score) or
/// (value, 0).
///
/// # Panics
/// If `keys` is empty.
pub fn argmax_ties(keys: &[(f64, f64)], rng: &mut dyn Rng) -> usize {
    assert!(!keys.is_empty(), "argmax of nothing");
    let mut best = keys[0];
    for &k in &keys[1..] {
        if k.0 > best.0 + TIE_TOLERANCE
            || ((k.0 - best.0).abs() <= TIE_TOLERANCE && k.1 > best.1 + TIE_TOLERANCE)
        {
            best = k;
        }
    }
    let tied = |k: &(f64, f64)| {
        (k.0 - best.0).abs() <= TIE_TOLERANCE && (k.1 - best.1).abs() <= TIE_TOLERANCE
    };
    let n = keys.iter().filter(|k| tied(k)).count();
    let pick = if n == 1 { 0 } else { rng.random_range(0..n) };
    keys.iter()
        .enumerate()
        .filter(|(_, k)| tied(k))
        .nth(pick)
        .map(|(i, _)| i)
        .expect("a tied key")
}

/// Hand-made chain fixtures shared by the unit tests and `tests/agents.rs`
/// (feature `test-fixtures`, which the crate's own dev-dependency turns on);
/// not part of the supported API.
#[cfg(any(test, feature = "test-fixtures"))]
#[doc(hidden)]
pub mod fixtures;

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn default_schedule_matches_the_corrected_paper_formula() {
        let e = Epsilon::default();
        assert!(
            (e.at(0, 30) - 0.904_837_418).abs() < 1e-6,
            "{}",
            e.at(0, 30)
        );
        assert!((e.at(29, 30) - (-3.0f64).exp()).abs() < 1e-12);
        assert!((e.at(29, 30) - 0.049_787).abs() < 1e-6);
        // Decreasing, strictly inside (0, 1).
        for n in 1..30 {
            assert!(e.at(n, 30) < e.at(n - 1, 30));
            assert!(e.at(n, 30) > 0.0 && e.at(n, 30) < 1.0);
        }
        let z = Epsilon::zero_based();
        assert_eq!(z.at(0, 30), 1.0);
        assert!((z.at(29, 30) - 0.055_023).abs() < 1e-6, "{}", z.at(29, 30));
        assert_eq!(Epsilon::ZERO.at(3, 30), 0.0);
        assert!((Epsilon::final_value().at(0, 100) - 0.049_787).abs() < 1e-6);
        assert_eq!(Epsilon::Constant(7.0).at(0, 1), 1.0);
    }

    #[test]
    fn argmax_breaks_ties_uniformly_and_respects_the_secondary_key() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        assert_eq!(
            argmax_ties(&[(0.0, 0.0), (1.0, 0.0), (0.5, 9.0)], &mut rng),
            1
        );
        // Primary tie (within tolerance) decided by the secondary key.
        let keys = [(-0.1, 3.0), (-0.30000000000000004 / 3.0, 5.0), (-0.2, 9.0)];
        assert_eq!(argmax_ties(&keys, &mut rng), 1);
        // Full ties: every tied index comes up, roughly uniformly.
        let keys = [(1.0, 2.0), (0.0, 9.0), (1.0, 2.0), (1.0, 2.0)];
        let mut counts = [0usize; 4];
        for _ in 0..3000 {
            counts[argmax_ties(&keys, &mut rng)] += 1;
        }
        assert_eq!(counts[1], 0);
        for &c in &[counts[0], counts[2], counts[3]] {
            assert!((900..1100).contains(&c), "{counts:?}");
        }
    }
}
