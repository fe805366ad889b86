//! The planning agent: a rule learner that acts by planning with the rules
//! it has learned so far (docs/planning.md §6).
//!
//! [`PlanningAgent`] wraps a [`RuleAgent`], which learns exactly as it does
//! on its own (every experience, the same re-learning trigger, the same
//! model). At every choice it compiles the current rules into a
//! [`Domain`], asks a planner ([`PlannerKind`], from relkin-plan) for the
//! first action of a plan and takes it if it is a legal action. Otherwise —
//! no plan, the planner prefers waiting, the goal already holds, the
//! planner's action is not legal here, or the planner failed — it falls
//! back to the wrapped agent's greedy choice, so it is never worse at
//! exploring than the greedy agent when its rules know nothing yet.
//!
//! What it plans for:
//! * with a goal (given by [`Agent::begin_episode`], e.g. "the prismatic
//!   joint is believed"): reach it, with the rules' outcome rewards and the
//!   discount of the [`Semantics`] counted beside it;
//! * without one: the discounted sum of the rules' outcome rewards (the
//!   mean rewards the learner attached to each outcome). The replanner needs
//!   a goal; without one it fails and the agent acts greedily.
//!
//! Every planning call is seeded from the runner's `rng` (one `u64` drawn
//! per choice, before anything else), and the planners have no time limit
//! by default, so the agent's choices are deterministic for a seed.

use super::{Agent, AgentError, Choice, LearnInfo, RuleAgent, Transition};
use rand::{Rng, RngExt};
use relkin_engine::io::Goal;
pub use relkin_plan::{Budget, PlannerKind};
use relkin_plan::{Domain, PlanError, PlanReport, Planner, Request, Semantics};
use std::time::Instant;

/// How a [`PlanningAgent`] plans.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct PlanningConfig {
    /// The planner (relkin-plan's [`PlannerKind`]; expectimax, exponential
    /// in the horizon, is legal but rarely affordable at every step).
    pub planner: PlannerKind,
    /// Steps planned ahead at every choice.
    pub horizon: usize,
    /// The planner's budget per call ([`Budget`]: samples of the sampling
    /// planners, the replanner's expanded states per search, a time limit;
    /// the default — each planner's own budget, no time limit — keeps the
    /// agent deterministic; with a time limit its choices depend on the
    /// machine).
    pub budget: Budget,
    /// How the rules are read and what is optimised (noise, discount,
    /// objective, outcome rewards).
    pub semantics: Semantics,
}

impl Default for PlanningConfig {
    /// The replanner, horizon 4 (twice the chain task's two steps), the
    /// planner's own budget, no time limit, the default semantics (noise =
    /// no change, γ = 0.95, absorbing goals, outcome rewards counted).
    fn default() -> Self {
        PlanningConfig {
            planner: PlannerKind::default(),
            horizon: 4,
            budget: Budget::default(),
            semantics: Semantics::default(),
        }
    }
}

impl PlanningConfig {
    /// The same configuration with another planner.
    pub fn with_planner(mut self, planner: PlannerKind) -> PlanningConfig {
        self.planner = planner;
        self
    }

    /// The same configuration with another horizon.
    pub fn with_horizon(mut self, horizon: usize) -> PlanningConfig {
        self.horizon = horizon;
        self
    }

    /// The same configuration with another budget per call.
    pub fn with_budget(mut self, budget: Budget) -> PlanningConfig {
        self.budget = budget;
        self
    }

    /// The same configuration with other semantics.
    pub fn with_semantics(mut self, semantics: Semantics) -> PlanningConfig {
        self.semantics = semantics;
        self
    }
}

/// What a [`PlanningAgent`] did so far (summed over every episode).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlanStats {
    /// Planning calls (one per choice).
    pub calls: usize,
    /// Choices that took the planner's first action.
    pub planned: usize,
    /// Choices that fell back to the greedy rule choice (no plan, waiting,
    /// goal holds, an illegal action, or an error).
    pub fallbacks: usize,
    /// Fallbacks because the planner's action was not a legal action of the
    /// state (a rule that generalises to argument tuples the world does not
    /// offer).
    pub illegal: usize,
    /// Fallbacks because planning failed (e.g. a derived symbol PRADA cannot
    /// track, or the replanner without a goal).
    pub errors: usize,
    /// The first planning error, if any.
    pub first_error: Option<String>,
    /// Wall-clock seconds spent planning (compiling the rules and the
    /// planner's call).
    pub seconds: f64,
}

impl PlanStats {
    /// The change from `before` to `self` (for per-episode records).
    pub fn since(&self, before: &PlanStats) -> PlanStats {
        PlanStats {
            calls: self.calls - before.calls,
            planned: self.planned - before.planned,
            fallbacks: self.fallbacks - before.fallbacks,
            illegal: self.illegal - before.illegal,
            errors: self.errors - before.errors,
            first_error: if self.errors > before.errors {
                self.first_error.clone()
            } else {
                None
            },
            seconds: self.seconds - before.seconds,
        }
    }
}

/// A rule learner that acts by planning with its current rules, greedy
/// when planning finds nothing (see the [module docs](self)).
pub struct PlanningAgent {
    name: String,
    learner: RuleAgent,
    config: PlanningConfig,
    planner: Box<dyn Planner + Send>,
    goal: Option<Goal>,
    episode: Option<usize>,
    stats: PlanStats,
}

impl PlanningAgent {
    /// Plan with `config` on top of `learner`; named `<learner>+plan`.
    pub fn new(learner: RuleAgent, config: PlanningConfig) -> PlanningAgent {
        let planner = config.planner.build(config.budget);
        PlanningAgent {
            name: format!("{}+plan", learner.name()),
            learner,
            config,
            planner,
            goal: None,
            episode: None,
            stats: PlanStats::default(),
        }
    }

    /// The same agent with another name.
    pub fn named(mut self, name: &str) -> PlanningAgent {
        self.name = name.to_string();
        self
    }

    /// The rule learner inside.
    pub fn learner(&self) -> &RuleAgent {
        &self.learner
    }

    /// The configuration.
    pub fn config(&self) -> &PlanningConfig {
        &self.config
    }

    /// The current episode's goal.
    pub fn goal(&self) -> Option<&Goal> {
        self.goal.as_ref()
    }

    /// What the agent did so far.
    pub fn stats(&self) -> &PlanStats {
        &self.stats
    }

    /// One planning call from `ctx.state` with the current rules, towards
    /// the current goal, over the legal actions of `ctx` (the world's action
    /// set is taken to be the same in the states ahead), seeded by `seed` (what [`Agent::choose`] does before
    /// it picks an action; also for diagnostics). Does not count in
    /// [`PlanningAgent::stats`].
    pub fn plan(&mut self, ctx: &Choice<'_>, seed: u64) -> Result<PlanReport, PlanError> {
        let domain = Domain::new(
            ctx.vocab,
            self.learner.model().rules(),
            self.goal.as_ref(),
            self.config.semantics,
        )?
        .with_actions(ctx.actions.iter().cloned());
        let facts = domain.primitives(ctx.state);
        let request = Request::new(&facts, self.config.horizon, seed).without_evaluation();
        self.planner.plan(&domain, &request)
    }
}

impl Agent for PlanningAgent {
    fn name(&self) -> &str {
        &self.name
    }

    fn choose(&mut self, ctx: &Choice<'_>, rng: &mut dyn Rng) -> usize {
        assert!(!ctx.actions.is_empty(), "no legal action to choose from");
        if self.episode != Some(ctx.episode) {
            // A runner that never calls `begin_episode`: still a new episode.
            self.episode = Some(ctx.episode);
            self.planner.reset();
        }
        let seed: u64 = rng.random();
        let start = Instant::now();
        let report = self.plan(ctx, seed);
        self.stats.seconds += start.elapsed().as_secs_f64();
        self.stats.calls += 1;
        let chosen = match report {
            Ok(r) => match r.first_action {
                Some(a) => {
                    let i = ctx.actions.iter().position(|b| *b == a);
                    if i.is_none() {
                        self.stats.illegal += 1;
                    }
                    i
                }
                None => None,
            },
            Err(e) => {
                self.stats.errors += 1;
                self.stats.first_error.get_or_insert_with(|| e.to_string());
                None
            }
        };
        match chosen {
            Some(i) => {
                self.stats.planned += 1;
                i
            }
            None => {
                self.stats.fallbacks += 1;
                // A plan that cannot be executed must not be continued.
                self.planner.reset();
                self.learner.choose(ctx, rng)
            }
        }
    }

    fn learn(&mut self, t: &Transition<'_>) -> Result<LearnInfo, AgentError> {
        self.learner.learn(t)
    }

    fn model_size(&self) -> usize {
        self.learner.model_size()
    }

    fn values(&mut self, ctx: &Choice<'_>) -> Option<Vec<f64>> {
        self.learner.values(ctx)
    }

    fn rule_agent(&self) -> Option<&RuleAgent> {
        Some(&self.learner)
    }

    fn begin_episode(&mut self, goal: Option<&Goal>) {
        self.goal = goal.cloned();
        self.episode = None;
        self.planner.reset();
    }

    fn planning_agent(&self) -> Option<&PlanningAgent> {
        Some(self)
    }
}
