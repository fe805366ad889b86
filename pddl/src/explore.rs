//! Transitions for the learner: random exploration of a problem with the
//! exact simulator, from an explicit seed.
//!
//! GLIB's protocol: episodes start in the problem's initial state; each step
//! takes a random action and samples its successor. [`Policy::Random`] picks
//! among *all* ground actions (pddlgym's action space: pairwise distinct
//! arguments; an invalid action is a no-op transition), [`Policy::Applicable`]
//! among the applicable ones. An episode ends after `horizon` steps, when the goal
//! is reached, or (for `Applicable`) in a state where nothing applies.

use crate::domain::Domain;
use crate::instance::{Instance, State};
use crate::sim::{SimError, Simulator};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_engine::{Deriver, ExperienceError, ExperienceSet, GroundAtom};

/// How actions are chosen.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Policy {
    /// Uniformly among all ground actions (pairwise distinct arguments;
    /// invalid ones are no-ops).
    Random,
    /// Uniformly among the applicable ground actions.
    Applicable,
}

/// What to generate.
#[derive(Clone, Debug, PartialEq)]
pub struct GenConfig {
    /// Number of transitions.
    pub n: usize,
    /// How actions are chosen.
    pub policy: Policy,
    /// Reward 1 for a transition into a goal state (else 0); without it the
    /// transitions have no reward.
    pub goal_reward: bool,
    /// Steps per episode (`None`: episodes end only at the goal or a dead end).
    pub horizon: Option<usize>,
    /// The seed of every random choice.
    pub seed: u64,
}

impl Default for GenConfig {
    fn default() -> GenConfig {
        GenConfig {
            n: 100,
            policy: Policy::Random,
            goal_reward: false,
            horizon: Some(25),
            seed: 0,
        }
    }
}

/// One transition.
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    /// The state before.
    pub pre: State,
    /// The ground action.
    pub action: GroundAtom,
    /// The state after.
    pub post: State,
    /// The goal reward, if asked for.
    pub reward: Option<f64>,
}

/// What a generation did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct GenReport {
    /// Transitions generated.
    pub transitions: usize,
    /// Of them, transitions that changed nothing.
    pub no_ops: usize,
    /// Episodes started.
    pub episodes: usize,
    /// Episodes that reached the goal.
    pub goals: usize,
    /// `true` if generation stopped early: nothing applies in the initial
    /// state.
    pub stuck: bool,
}

/// Errors turning transitions into experiences.
#[derive(Debug, thiserror::Error)]
pub enum GenError {
    /// The simulator failed (an ambiguous action, too many outcomes).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The domain's derived predicates cannot be evaluated (its rules were
    /// refused).
    #[error("the domain's derived predicates cannot be evaluated: {0}")]
    Derived(String),
    /// An experience could not be stored.
    #[error(transparent)]
    Experience(#[from] ExperienceError),
}

/// Generate `cfg.n` transitions of `instance`.
pub fn generate(
    domain: &Domain,
    instance: &Instance,
    cfg: &GenConfig,
) -> Result<(Vec<Transition>, GenReport), SimError> {
    let sim = Simulator::new(domain, instance);
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let mut out = Vec::with_capacity(cfg.n);
    let mut report = GenReport::default();
    let mut state = instance.init.clone();
    let mut steps = 0usize;
    report.episodes = usize::from(cfg.n > 0);
    while out.len() < cfg.n {
        let action = match cfg.policy {
            Policy::Random => sim.random_action(&mut rng),
            Policy::Applicable => {
                let choices = sim.applicable(&state);
                (!choices.is_empty()).then(|| choices[rng.random_range(0..choices.len())].clone())
            }
        };
        let Some(action) = action else {
            if steps == 0 {
                report.stuck = true;
                break;
            }
            state = instance.init.clone();
            steps = 0;
            report.episodes += 1;
            continue;
        };
        let post = sim.sample(&state, &action, &mut rng)?;
        let goal = sim.goal_reached(&post);
        if post == state {
            report.no_ops += 1;
        }
        out.push(Transition {
            pre: state,
            action,
            post: post.clone(),
            reward: cfg.goal_reward.then_some(if goal { 1.0 } else { 0.0 }),
        });
        state = post;
        steps += 1;
        let end = goal || cfg.horizon.is_some_and(|h| steps >= h);
        if goal {
            report.goals += 1;
        }
        if end && out.len() < cfg.n {
            state = instance.init.clone();
            steps = 0;
            report.episodes += 1;
        }
    }
    report.transitions = out.len();
    Ok((out, report))
}

/// The transitions as experiences over the domain's vocabulary (derived
/// facts computed).
pub fn to_experiences(
    domain: &Domain,
    transitions: &[Transition],
) -> Result<ExperienceSet, GenError> {
    let deriver = Deriver::new(&domain.vocab).map_err(|e| GenError::Derived(e.to_string()))?;
    let mut set = ExperienceSet::new();
    for t in transitions {
        set.push(
            &domain.vocab,
            &deriver,
            t.pre.facts(),
            t.action.clone(),
            t.post.facts(),
            t.reward,
            1.0,
        )?;
    }
    Ok(set)
}
