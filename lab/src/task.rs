//! Task experiments (docs/experiments.md §10): every episode has a goal —
//! in the chain world "reveal the prismatic joint", which needs the lock
//! (the revolute joint) opened first — and a step budget. The greedy
//! task-sensitive rule agent, the same learner acting by planning towards
//! the goal with the rules it has learned so far ([`PlanningAgent`]) and
//! the random agent meet the same chains; all of them learn from every step.
//!
//! ```
//! use relkin_lab::experiment::Backend;
//! use relkin_lab::task::{TaskProtocol, run_task};
//! let mut t = TaskProtocol::prismatic(2014);
//! t.base.backend = Backend::Symbolic;
//! t.base.runs = 1;
//! t.base.episodes = 2;
//! let records = run_task(&t, &|_, _| {}).unwrap();
//! assert_eq!(records.len(), 3 * 2); // random, ts, ts+plan × 2 episodes
//! assert!(records.iter().all(|r| r.episode.actions <= t.budget));
//! ```

use crate::experiment::{
    ExperimentError, Learner, Protocol, make_agent, make_sim, mix, objects, run_episode,
};
use crate::report::EpisodeRecord;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use relkin_agents::{Agent, EpsilonGreedy, PlanStats, PlanningAgent, PlanningConfig, RuleAgent};
use relkin_engine::io::Goal;
use relkin_plan::reward;
use relkin_sim::Simulator;
use relkin_sim::relational::Relational;
use relkin_sim::world::{JointKind, WorldKind};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The agents of a task experiment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TaskAgent {
    /// Uniform random actions.
    Random,
    /// The task-sensitive rule learner, ε-greedy on its rules' values.
    Greedy,
    /// The same learner, ε-greedy, acting by planning towards the goal.
    Planning,
}

impl TaskAgent {
    /// All three, in the order of the report.
    pub const ALL: [TaskAgent; 3] = [TaskAgent::Random, TaskAgent::Greedy, TaskAgent::Planning];

    /// The name in records and reports (`random`, `ts`, `ts+plan`).
    pub fn name(self) -> &'static str {
        match self {
            TaskAgent::Random => "random",
            TaskAgent::Greedy => "ts",
            TaskAgent::Planning => "ts+plan",
        }
    }
}

/// A task experiment: the chain protocol's settings ([`Protocol`]: runs,
/// episodes, seed, simulator, ε, re-learning), a step budget per episode
/// and the planning agent's configuration.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct TaskProtocol {
    /// The shared settings (its `name` is the experiment's, its
    /// `action_cap` is ignored: the budget caps the episodes).
    pub base: Protocol,
    /// Actions per episode; an episode that has not reached the goal by
    /// then fails.
    pub budget: usize,
    /// How the planning agent plans.
    pub planning: PlanningConfig,
    /// The agents to run.
    pub agents: Vec<TaskAgent>,
}

impl TaskProtocol {
    /// "Reveal the prismatic joint" on 4-box chains: the paper's chain
    /// protocol (30 × 5, physics, seed `seed`), a budget of 10 actions (5×
    /// the optimum), the default planner, all three agents.
    pub fn prismatic(seed: u64) -> TaskProtocol {
        let mut base = Protocol::paper(WorldKind::Chain, seed);
        base.name = "prismatic".into();
        TaskProtocol {
            base,
            budget: 10,
            planning: PlanningConfig::default(),
            agents: TaskAgent::ALL.to_vec(),
        }
    }
}

/// One episode of one agent in a task experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskRecord {
    /// The episode as every experiment records it (`capped`: the budget ran
    /// out).
    pub episode: EpisodeRecord,
    /// Whether the goal held when the episode ended.
    pub reached: bool,
    /// Planning calls in the episode (0 for agents that do not plan).
    pub plan_calls: usize,
    /// Choices that took the planner's action.
    pub planned: usize,
    /// Choices that fell back to the greedy rule choice.
    pub fallbacks: usize,
    /// Fallbacks because the planner's action was not legal in the state.
    #[serde(default)]
    pub illegal: usize,
    /// Fallbacks because planning failed.
    #[serde(default)]
    pub plan_errors: usize,
    /// The first planning error of the episode, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plan_error: Option<String>,
    /// Seconds spent planning in the episode.
    pub plan_seconds: f64,
}

impl TaskRecord {
    /// Actions until the goal, or `None` if it was not reached.
    pub fn steps_to_goal(&self) -> Option<usize> {
        self.reached.then_some(self.episode.actions)
    }
}

/// The goal of a chain episode: its prismatic joint is believed.
fn prismatic_goal(rel: &Relational, sim: &dyn Simulator) -> Result<Goal, ExperimentError> {
    let world = sim.world();
    let c = world
        .joints()
        .find(|c| c.kind == JointKind::Prismatic)
        .ok_or_else(|| ExperimentError::Protocol("a chain without a prismatic joint".into()))?;
    Ok(rel.joint_goal(world, c.id)?)
}

/// Whether `goal` (a literal or a conjunction of ground literals) holds in
/// `sim`'s observed state.
fn holds(rel: &Relational, sim: &dyn Simulator, goal: &Goal) -> Result<bool, ExperimentError> {
    let state = rel.observe(sim)?;
    let all = |ls: &[relkin_engine::Literal]| ls.iter().all(|l| reward::holds(state.view(), l));
    match goal {
        Goal::Literal(l) => Ok(all(std::slice::from_ref(l))),
        Goal::All(ls) => Ok(all(ls)),
        Goal::Maximize(_) => Err(ExperimentError::Protocol(
            "a task's goal must be a conjunction of literals".into(),
        )),
    }
}

/// A fresh agent of a task experiment; the rule agents are those of the
/// chain protocol ([`make_agent`]), the planning agent wraps the same
/// task-sensitive learner.
pub fn make_task_agent(
    agent: TaskAgent,
    rel: &Relational,
    seed: u64,
    t: &TaskProtocol,
) -> Box<dyn Agent> {
    let p = &t.base;
    match agent {
        TaskAgent::Random => make_agent(Learner::Random, rel, seed, p),
        TaskAgent::Greedy => make_agent(Learner::Ts, rel, seed, p),
        TaskAgent::Planning => {
            let learner = RuleAgent::task_sensitive(rel.deriver().clone(), seed, p.relearn)
                .with_restarts(p.restarts)
                .with_ties(p.ties);
            Box::new(EpsilonGreedy::new(
                PlanningAgent::new(learner, t.planning.clone()),
                p.epsilon,
            ))
        }
    }
}

/// Run every (run, agent) job of a task experiment; `progress` is called
/// after each finished episode with (episodes done, episodes in all).
/// Records are sorted by (agent, run, episode). The chains of a run are
/// the chain protocol's ([`objects`]), the same for every agent; the rule
/// agents of a run share their seed.
pub fn run_task(
    t: &TaskProtocol,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<TaskRecord>, ExperimentError> {
    let p = &t.base;
    if p.world != WorldKind::Chain {
        return Err(ExperimentError::Protocol(
            "the prismatic task needs the chain world".into(),
        ));
    }
    if p.episodes == 0 || p.runs == 0 || t.agents.is_empty() || t.budget == 0 {
        return Err(ExperimentError::Protocol(
            "episodes, runs, agents and the budget must be non-empty".into(),
        ));
    }
    let rel = Relational::new(p.world)?;
    let jobs: Vec<(usize, TaskAgent)> = (0..p.runs)
        .flat_map(|r| t.agents.iter().map(move |&a| (r, a)))
        .collect();
    let total = jobs.len() * p.episodes;
    let done = AtomicUsize::new(0);
    let results: Vec<Result<Vec<TaskRecord>, ExperimentError>> = jobs
        .par_iter()
        .map(|&(run, which)| {
            let objs = objects(p, run)?;
            // The task's own streams (0x7a5c…), shared by the two rule agents.
            let learner = if which == TaskAgent::Random { 0 } else { 1 };
            let seed = mix(p.seed, run as u64, 0x7a5c_0000 + learner);
            let mut agent = make_task_agent(which, &rel, seed, t);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut recs = Vec::with_capacity(p.episodes);
            for (e, obj) in objs.iter().enumerate() {
                let sim_seed = mix(p.seed, run as u64, 0x7a5c_1000 + e as u64);
                let mut sim = make_sim(p.backend, obj, sim_seed, p.options);
                let goal = prismatic_goal(&rel, sim.as_ref())?;
                let eps = if which == TaskAgent::Random {
                    1.0
                } else {
                    p.epsilon.at(e, p.episodes)
                };
                agent.begin_episode(Some(&goal));
                let before = plan_stats(agent.as_ref());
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
                    t.budget,
                )?;
                rec.learner = which.name().to_string();
                let s = plan_stats(agent.as_ref()).since(&before);
                recs.push(TaskRecord {
                    reached: holds(&rel, sim.as_ref(), &goal)?,
                    episode: rec,
                    plan_calls: s.calls,
                    planned: s.planned,
                    fallbacks: s.fallbacks,
                    illegal: s.illegal,
                    plan_errors: s.errors,
                    plan_error: s.first_error,
                    plan_seconds: s.seconds,
                });
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            }
            Ok(recs)
        })
        .collect();
    let mut records = Vec::with_capacity(total);
    for r in results {
        records.extend(r?);
    }
    records.sort_by(|a, b| {
        let key = |r: &TaskRecord| {
            let rank = TaskAgent::ALL
                .iter()
                .position(|x| x.name() == r.episode.learner);
            (rank, r.episode.run, r.episode.episode)
        };
        key(a).cmp(&key(b))
    });
    Ok(records)
}

fn plan_stats(agent: &dyn Agent) -> PlanStats {
    agent
        .planning_agent()
        .map(|p| p.stats().clone())
        .unwrap_or_default()
}

/// The task experiment under a suite's settings: `base` is the chain
/// protocol the suite runs (its runs, episodes, seed, simulator, learner
/// settings).
pub fn prismatic_from(base: &Protocol) -> TaskProtocol {
    let mut t = TaskProtocol::prismatic(base.seed);
    let name = t.base.name.clone();
    t.base = Protocol {
        name,
        learners: Vec::new(),
        ..base.clone()
    };
    t
}
