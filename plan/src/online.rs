//! Online execution: plan, act, observe, replan — in a simulator of the
//! true rules, which may differ from the planner's model.
//!
//! Each run starts in the start state; at every step the planner is asked
//! for a first action from the current state (horizon: the smaller of the
//! configured horizon and the steps left), the world samples an outcome
//! from its own rules, and the run ends at a goal state (absorbing
//! objective), at a failure, or after `max_steps` steps. An answer "wait"
//! spends a step without changing anything.

use crate::domain::{Domain, Step};
use crate::error::PlanError;
use crate::evaluate::Stat;
use crate::report::{Planner, Request};
use crate::space::Space;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use relkin_engine::Fact;

/// The online runs to do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OnlineConfig {
    /// Runs.
    pub runs: usize,
    /// Steps per run at most.
    pub max_steps: usize,
    /// The planner's horizon (each call plans for at most the steps left).
    pub horizon: usize,
    /// The seed of the world's outcomes and of every planning call.
    pub seed: u64,
}

/// What the online runs achieved.
#[derive(Clone, Debug, PartialEq)]
pub struct OnlineReport {
    /// Runs.
    pub runs: usize,
    /// Runs that reached the goal (`None` without a goal).
    pub successes: Option<usize>,
    /// Steps per run (until the goal or the end).
    pub steps: Stat,
    /// Discounted return per run in the world.
    pub reward: Stat,
    /// Seconds per planning call.
    pub call_seconds: Stat,
    /// The longest planning call.
    pub max_call_seconds: f64,
}

impl OnlineReport {
    /// The fraction of runs that reached the goal.
    pub fn success_rate(&self) -> Option<f64> {
        self.successes.map(|s| s as f64 / self.runs.max(1) as f64)
    }
}

/// A seed for `(seed, a, b)` (SplitMix64 of the mixed words).
pub fn mix_seed(seed: u64, a: u64, b: u64) -> u64 {
    let mut z =
        seed ^ a.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ b.wrapping_mul(0xc2b2_ae3d_27d4_eb4f);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Run `planner` (planning with `model`) online in `world` from `start`.
pub fn simulate(
    planner: &mut dyn Planner,
    model: &Domain<'_>,
    world: &Domain<'_>,
    start: &[Fact],
    cfg: &OnlineConfig,
) -> Result<OnlineReport, PlanError> {
    simulate_with(planner, model, world, start, cfg, |_, _| {})
}

/// [`simulate`], calling `progress(run, runs)` after every run.
pub fn simulate_with(
    planner: &mut dyn Planner,
    model: &Domain<'_>,
    world: &Domain<'_>,
    start: &[Fact],
    cfg: &OnlineConfig,
    mut progress: impl FnMut(usize, usize),
) -> Result<OnlineReport, PlanError> {
    let mut space = Space::new(world);
    let s0 = space.add(start)?;
    let gamma = world.semantics().discount;
    let has_goal = world.reward().has_goal();
    let mut out = OnlineReport {
        runs: cfg.runs,
        successes: has_goal.then_some(0),
        steps: Stat::default(),
        reward: Stat::default(),
        call_seconds: Stat::default(),
        max_call_seconds: 0.0,
    };
    for run in 0..cfg.runs {
        planner.reset();
        let mut rng = ChaCha8Rng::seed_from_u64(mix_seed(cfg.seed, run as u64, u64::MAX));
        let (mut node, mut scale, mut ret, mut reached) = (s0, 1.0, 0.0, false);
        let mut steps = 0;
        loop {
            ret += scale * space.reward(node);
            reached |= space.goal(node);
            if space.terminal(node, steps, cfg.max_steps) {
                break;
            }
            let facts = space.primitives(node);
            let request = Request {
                start: &facts,
                horizon: cfg.horizon.min(cfg.max_steps - steps).max(1),
                seed: mix_seed(cfg.seed, run as u64, steps as u64),
                evaluation: None,
            };
            let r = planner.plan(model, &request)?;
            out.call_seconds.push(r.seconds);
            out.max_call_seconds = out.max_call_seconds.max(r.seconds);
            let step = r.first_action.map_or(Step::Noop, Step::Act);
            let branches = space.step(node, &step)?;
            let b = Space::sample(&branches, &mut rng);
            ret += scale * b.reward;
            steps += 1;
            if b.fail {
                break;
            }
            scale *= gamma * b.weight;
            node = b.next;
        }
        if reached && let Some(s) = &mut out.successes {
            *s += 1;
        }
        out.steps.push(steps as f64);
        out.reward.push(ret);
        progress(run + 1, cfg.runs);
    }
    Ok(out)
}
