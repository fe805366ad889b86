//! The experiment harness (docs/experiments.md §7.1): N episodes × R runs, a new
//! object per episode, the same object sequence for every learner, each
//! learner ε-greedy with its own random stream; per-episode records.
//!
//! Runs are independent jobs (one per run × learner) executed in parallel
//! with rayon; every random choice flows from the protocol's seed, so the
//! records are identical whatever the thread count.

use crate::report::EpisodeRecord;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use relkin_agents::{
    Agent, Choice, Epsilon, EpsilonGreedy, NnAgent, NnConfig, RandomAgent, Relearn, RuleAgent,
    Ties, Transition,
};
use relkin_engine::GroundAtom;
use relkin_rules::{ScoreKind, ScoreParams};
use relkin_sim::Simulator;
use relkin_sim::relational::{Relational, RelationalError};
use relkin_sim::symbolic::SymbolicSim;
use relkin_sim::world::{
    ChainSpec, FurnitureSpec, ObjectSpec, Sampling, WorldKind, WorldOptions, episode_reward,
};
use std::sync::atomic::{AtomicUsize, Ordering};
use thiserror::Error;

/// The four learners of the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Learner {
    /// Uniform random actions.
    Random,
    /// Nearest neighbour by subgraph isomorphism.
    Nn,
    /// Pasula's rule learner with the default score.
    Default,
    /// The task-sensitive rule learner.
    Ts,
}

impl Learner {
    /// All four, in the order of the paper's figures.
    pub const ALL: [Learner; 4] = [Learner::Random, Learner::Nn, Learner::Default, Learner::Ts];

    /// The name used in files (`random`, `nn`, `default`, `ts`).
    pub fn name(self) -> &'static str {
        match self {
            Learner::Random => "random",
            Learner::Nn => "nn",
            Learner::Default => "default",
            Learner::Ts => "ts",
        }
    }
}

/// Which simulator executes the actions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Backend {
    /// The pure-symbolic twin.
    Symbolic,
    /// rapier3d physics with perception.
    #[default]
    Physics,
}

/// An experiment protocol. Start from [`Protocol::paper`] and change the
/// fields you need (the struct is `#[non_exhaustive]`, so new settings can
/// be added without breaking callers).
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct Protocol {
    /// Experiment name written into the records.
    pub name: String,
    /// The world.
    pub world: WorldKind,
    /// Episodes per run (N).
    pub episodes: usize,
    /// Independent runs (R).
    pub runs: usize,
    /// Seed of everything.
    pub seed: u64,
    /// Simulator.
    pub backend: Backend,
    /// Safety cap on actions per episode (capped episodes are flagged).
    pub action_cap: usize,
    /// Chain length (chain world).
    pub chain_len: usize,
    /// Cupboard sampling (furniture world).
    pub sampling: Sampling,
    /// Largest number of elements of a cupboard (1–4; 4 = the paper's set).
    pub max_elements: usize,
    /// The ε schedule of the learning agents.
    pub epsilon: Epsilon,
    /// Relearn trigger of the rule agents.
    pub relearn: Relearn,
    /// Independent search runs per re-learning of the rule agents (the best
    /// is kept; [`relkin_rules::LearnConfig::restarts`]); 3 in
    /// [`Protocol::paper`] (the paper does not say; one run leaves the rules
    /// learned on 4-box chains positional more often).
    pub restarts: usize,
    /// How the rule agents break ties between equally valued actions.
    pub ties: Ties,
    /// Changes to the rule learners' score parameters (none: the paper's).
    pub score: ScoreOverride,
    /// The learners to run.
    pub learners: Vec<Learner>,
    /// World options (rewards, action domain).
    pub options: WorldOptions,
}

impl Protocol {
    /// The paper's protocol for a world: 30 episodes, 5 runs, all learners.
    pub fn paper(world: WorldKind, seed: u64) -> Protocol {
        Protocol {
            name: match world {
                WorldKind::Chain => "chain".into(),
                WorldKind::Furniture => "furniture".into(),
            },
            world,
            episodes: 30,
            runs: 5,
            seed,
            backend: Backend::Physics,
            action_cap: 5000,
            chain_len: 4,
            sampling: Sampling::UniformOverSet,
            max_elements: 4,
            epsilon: Epsilon::default(),
            relearn: Relearn::default(),
            restarts: 3,
            ties: Ties::default(),
            score: ScoreOverride::default(),
            learners: Learner::ALL.to_vec(),
            options: WorldOptions::default(),
        }
    }
}

/// Changes to the score parameters of the rule learners; `None` keeps the
/// paper's value (α = 1e-5, p_min = 1e-7, β = 30; docs/algorithm.md).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ScoreOverride {
    /// Penalty weight α of both rule learners.
    pub alpha: Option<f64>,
    /// Noise probability p_min of both rule learners (that of the default
    /// rule too).
    pub p_min: Option<f64>,
    /// β of the task-sensitive learner (λ_NID = 100·β as in
    /// [`relkin_rules::TsParams::new`]); Pasula's score has none.
    pub beta: Option<f64>,
}

impl ScoreOverride {
    /// `score` with these changes.
    pub fn apply(&self, mut score: ScoreParams) -> ScoreParams {
        if let Some(a) = self.alpha {
            score.alpha = a;
        }
        if let Some(p) = self.p_min {
            score.p_min = p;
            score.p_min_nid = p;
        }
        if let (Some(b), ScoreKind::TaskSensitive(ts)) = (self.beta, &mut score.kind) {
            ts.betas = vec![b];
            ts.nid_factor = 100.0 * b;
        }
        score
    }
}

/// Errors of an experiment.
#[derive(Debug, Error)]
pub enum ExperimentError {
    /// The relational layer failed.
    #[error(transparent)]
    Relational(#[from] RelationalError),
    /// The simulator rejected an action.
    #[error(transparent)]
    Sim(#[from] relkin_sim::SimError),
    /// A protocol setting is out of range.
    #[error("bad protocol: {0}")]
    Protocol(String),
    /// Writing an output failed (the message names the file).
    #[error("{0}")]
    Io(String),
}

/// A learner after its run, with its run index.
pub struct Trained {
    /// Run index.
    pub run: usize,
    /// Which learner.
    pub learner: Learner,
    /// The agent, with everything it learned.
    pub agent: Box<dyn Agent>,
}

/// The records and the trained agents of a protocol.
pub struct Outcome {
    /// One record per run × learner × episode, sorted by (learner, run, episode).
    pub records: Vec<EpisodeRecord>,
    /// The agents at the end of each run.
    pub trained: Vec<Trained>,
}

/// SplitMix64 mixing of the protocol seed with two words: the independent
/// streams of experiments.md §7.1.
pub(crate) fn mix(seed: u64, a: u64, b: u64) -> u64 {
    // SplitMix64 over the three words: independent streams per (run, learner).
    let mut z =
        seed ^ a.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ b.wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The object sequence of one run (shared by all learners).
pub fn objects(p: &Protocol, run: usize) -> Result<Vec<ObjectSpec>, ExperimentError> {
    let mut rng = ChaCha8Rng::seed_from_u64(mix(p.seed, run as u64, 0x0b1ec7));
    (0..p.episodes)
        .map(|_| random_object(p, &mut rng))
        .collect()
}

fn random_object(p: &Protocol, rng: &mut ChaCha8Rng) -> Result<ObjectSpec, ExperimentError> {
    Ok(match p.world {
        WorldKind::Chain => ChainSpec::random(p.chain_len, rng)
            .map_err(|e| ExperimentError::Protocol(e.to_string()))?
            .into(),
        WorldKind::Furniture => {
            if !(1..=4).contains(&p.max_elements) {
                return Err(ExperimentError::Protocol(format!(
                    "max_elements must be 1..=4, got {}",
                    p.max_elements
                )));
            }
            loop {
                let f = FurnitureSpec::random(rng, p.sampling);
                if f.elements().len() <= p.max_elements {
                    break f.into();
                }
            }
        }
    })
}

/// A simulator for `object`.
pub fn make_sim(
    backend: Backend,
    object: &ObjectSpec,
    seed: u64,
    options: WorldOptions,
) -> Box<dyn Simulator> {
    match backend {
        Backend::Symbolic => Box::new(SymbolicSim::new(object, options)),
        #[cfg(feature = "physics")]
        Backend::Physics => {
            let cfg = relkin_sim::physics::PhysicsConfig::with_seed(seed).with_options(options);
            Box::new(relkin_sim::physics::PhysicsSim::new(object, cfg))
        }
        #[cfg(not(feature = "physics"))]
        Backend::Physics => {
            let _ = seed;
            Box::new(SymbolicSim::new(object, options))
        }
    }
}

/// The NN agent's configuration in the experiments: every state literal is a
/// feature except the chain world's `rightTC`, an auxiliary closure (it only
/// defines `numLeft`/`numRight`) that is not among the paper's relations and
/// would connect every pair of boxes, defeating the connected matching that
/// docs/experiments.md §6.3 prescribes (and making it exponential).
pub fn nn_config() -> NnConfig {
    NnConfig::default().with_exclude(["rightTC"])
}

/// A fresh agent (ε-greedy except the random one).
pub fn make_agent(learner: Learner, rel: &Relational, seed: u64, p: &Protocol) -> Box<dyn Agent> {
    match learner {
        Learner::Random => Box::new(RandomAgent::new()),
        Learner::Nn => Box::new(EpsilonGreedy::new(NnAgent::new(nn_config()), p.epsilon)),
        Learner::Default | Learner::Ts => {
            let agent = if learner == Learner::Default {
                RuleAgent::pasula(rel.deriver().clone(), seed, p.relearn)
            } else {
                RuleAgent::task_sensitive(rel.deriver().clone(), seed, p.relearn)
            };
            let score = p.score.apply(agent.model().config().score.clone());
            Box::new(EpsilonGreedy::new(
                agent
                    .with_score(score)
                    .with_restarts(p.restarts)
                    .with_ties(p.ties),
                p.epsilon,
            ))
        }
    }
}

/// Run one episode of `agent` in `sim` (already reset to the object).
#[allow(clippy::too_many_arguments)]
pub fn run_episode(
    sim: &mut dyn Simulator,
    rel: &Relational,
    agent: &mut dyn Agent,
    rng: &mut ChaCha8Rng,
    experiment: &str,
    run: usize,
    episode: usize,
    episodes: usize,
    epsilon: f64,
    cap: usize,
) -> Result<EpisodeRecord, ExperimentError> {
    let vocab = rel.vocab();
    let mut rewards = Vec::new();
    let mut relearns = 0;
    let mut learn_seconds = 0.0;
    let (mut learn_errors, mut learn_error) = (0, None);
    let mut state = rel.observe(&*sim)?;
    while !sim.done() && rewards.len() < cap {
        let actions = sim.legal_actions();
        let atoms: Vec<GroundAtom> = actions
            .iter()
            .map(|a| rel.action(a))
            .collect::<Result<_, _>>()?;
        let ctx = Choice {
            vocab,
            state: state.view(),
            actions: &atoms,
            episode,
            episodes,
        };
        let i = agent.choose(&ctx, rng).min(atoms.len() - 1);
        let out = sim.step(&actions[i])?;
        let post = rel.observe(&*sim)?;
        let info = agent.learn(&Transition {
            vocab,
            pre: state.view(),
            action: &atoms[i],
            post: post.view(),
            reward: out.reward,
            episode,
        });
        match info {
            Ok(info) => {
                relearns += usize::from(info.relearned);
                learn_seconds += info.seconds;
            }
            Err(e) => {
                learn_errors += 1;
                learn_error.get_or_insert_with(|| e.to_string());
            }
        }
        rewards.push(out.reward);
        state = post;
    }
    let world = sim.world();
    Ok(EpisodeRecord {
        experiment: experiment.to_string(),
        run,
        learner: agent.name().to_string(),
        episode: episode + 1,
        epsilon,
        reward: episode_reward(&rewards, world),
        reward_sum: rewards.iter().sum(),
        actions: rewards.len(),
        joints_found: sim.belief().found_count(),
        joints: world.joint_count(),
        capped: !sim.done(),
        model_size: agent.model_size(),
        relearns,
        learn_errors,
        learn_error,
        learn_seconds,
        parts: world.parts().len(),
    })
}

/// Run every (run, learner) job of a protocol; `progress` is called after
/// each finished episode with (episodes done, episodes in all).
pub fn run_protocol(
    p: &Protocol,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Outcome, ExperimentError> {
    if p.episodes == 0 || p.runs == 0 || p.learners.is_empty() {
        return Err(ExperimentError::Protocol(
            "episodes, runs and learners must be non-empty".into(),
        ));
    }
    let rel = Relational::new(p.world)?;
    let jobs: Vec<(usize, Learner)> = (0..p.runs)
        .flat_map(|r| p.learners.iter().map(move |&l| (r, l)))
        .collect();
    let total = jobs.len() * p.episodes;
    let done = AtomicUsize::new(0);
    let results: Vec<Result<(Vec<EpisodeRecord>, Trained), ExperimentError>> = jobs
        .par_iter()
        .map(|&(run, learner)| {
            let objs = objects(p, run)?;
            let seed = mix(p.seed, run as u64, learner as u64 + 1);
            let mut agent = make_agent(learner, &rel, seed, p);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut recs = Vec::with_capacity(p.episodes);
            for (e, obj) in objs.iter().enumerate() {
                let sim_seed = mix(p.seed, run as u64, 1000 + e as u64);
                let mut sim = make_sim(p.backend, obj, sim_seed, p.options);
                let eps = if learner == Learner::Random {
                    1.0
                } else {
                    p.epsilon.at(e, p.episodes)
                };
                let mut rec = run_episode(
                    sim.as_mut(),
                    &rel,
                    agent.as_mut(),
                    &mut rng,
                    &p.name,
                    run,
                    e,
                    p.episodes,
                    eps,
                    p.action_cap,
                )?;
                rec.learner = learner.name().to_string();
                recs.push(rec);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            }
            Ok((
                recs,
                Trained {
                    run,
                    learner,
                    agent,
                },
            ))
        })
        .collect();
    let mut records = Vec::new();
    let mut trained = Vec::new();
    for r in results {
        let (recs, t) = r?;
        records.extend(recs);
        trained.push(t);
    }
    records.sort_by(|a, b| {
        (a.learner.as_str(), a.run, a.episode).cmp(&(b.learner.as_str(), b.run, b.episode))
    });
    Ok(Outcome { records, trained })
}

/// The generalisation test (docs/experiments.md §7.3): every trained chain agent
/// keeps learning on `per_run` new chains of length `lengths` (uniform), at
/// its schedule's final ε (e⁻³ by default); one record per chain
/// (`episode` = chain index).
pub fn generalize(
    p: &Protocol,
    trained: &mut [Trained],
    per_run: usize,
    lengths: std::ops::RangeInclusive<usize>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<EpisodeRecord>, ExperimentError> {
    let rel = Relational::new(WorldKind::Chain)?;
    let total = trained.len() * per_run;
    let done = AtomicUsize::new(0);
    let results: Vec<Result<Vec<EpisodeRecord>, ExperimentError>> = trained
        .par_iter_mut()
        .map(|t| {
            let mut orng = ChaCha8Rng::seed_from_u64(mix(p.seed, t.run as u64, 0x6e4e));
            let mut rng =
                ChaCha8Rng::seed_from_u64(mix(p.seed, t.run as u64, 0x6e4f + t.learner as u64));
            let mut recs = Vec::with_capacity(per_run);
            for k in 0..per_run {
                let n = orng.random_range(lengths.clone());
                let obj: ObjectSpec = ChainSpec::random(n, &mut orng)
                    .map_err(|e| ExperimentError::Protocol(e.to_string()))?
                    .into();
                let mut sim = make_sim(
                    p.backend,
                    &obj,
                    mix(p.seed, t.run as u64, 5000 + k as u64),
                    p.options,
                );
                let eps = if t.learner == Learner::Random {
                    1.0
                } else {
                    p.epsilon.at(p.episodes - 1, p.episodes)
                };
                let mut agent: Box<dyn Agent> = match t.learner {
                    Learner::Random => Box::new(RandomAgent::new()),
                    _ => Box::new(FinalEpsilon {
                        inner: &mut *t.agent,
                    }),
                };
                let mut rec = run_episode(
                    sim.as_mut(),
                    &rel,
                    agent.as_mut(),
                    &mut rng,
                    "generalize",
                    t.run,
                    k,
                    per_run,
                    eps,
                    p.action_cap,
                )?;
                rec.learner = t.learner.name().to_string();
                recs.push(rec);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            }
            Ok(recs)
        })
        .collect();
    let mut records = Vec::new();
    for r in results {
        records.extend(r?);
    }
    records.sort_by(|a, b| {
        (a.learner.as_str(), a.run, a.episode).cmp(&(b.learner.as_str(), b.run, b.episode))
    });
    Ok(records)
}

/// Runs a trained (ε-greedy) agent as in the last episode of its schedule,
/// i.e. at the schedule's final ε (e⁻³ for the default schedule), whatever
/// episode index the caller is at.
struct FinalEpsilon<'a> {
    inner: &'a mut dyn Agent,
}

impl Agent for FinalEpsilon<'_> {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn choose(&mut self, ctx: &Choice<'_>, rng: &mut dyn rand::Rng) -> usize {
        let last = Choice {
            episode: ctx.episodes.saturating_sub(1),
            ..*ctx
        };
        self.inner.choose(&last, rng)
    }
    fn learn(
        &mut self,
        t: &Transition<'_>,
    ) -> Result<relkin_agents::LearnInfo, relkin_agents::AgentError> {
        self.inner.learn(t)
    }
    fn model_size(&self) -> usize {
        self.inner.model_size()
    }
    fn rule_agent(&self) -> Option<&RuleAgent> {
        self.inner.rule_agent()
    }
}
