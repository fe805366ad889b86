//! PRADA and A-PRADA (Lang & Toussaint 2010): sample action sequences, score
//! each by approximate inference over the grounded rules (the
//! [`frontier`]), keep the best; A-PRADA then deletes actions while that
//! improves the score.
//!
//! Sampling: at step `t` every ground action is weighted by the probability
//! that one of its *manipulating* rules (a non-noise outcome that changes
//! something) explains it under the current belief; waiting has weight
//! [`Prada::wait_weight`], except at `t = 0`, where only actions that a
//! non-default rule explains in the (known) start state can be drawn. Every
//! sequence is scored over the whole horizon (waiting after its end), so
//! sequences of different lengths compare fairly — the reference drops the
//! final state of a shortened A-PRADA sequence.
//!
//! PRADA's score follows the [`crate::Objective`] as far as the factored
//! frontier can ([`FrontierValue`]); the report's exact value is under the
//! configured objective.

pub mod frontier;
mod sample;

pub use frontier::{Belief, Frontier, FrontierValue};

use crate::domain::{Domain, Step};
use crate::error::PlanError;
use crate::ground::{GoalForm, Grounding};
use crate::policy::Sequence;
use crate::report::{Clock, Estimate, Outcome, PlanReport, Planner, Request, StopReason, finish};
use crate::space::Space;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use relkin_engine::GroundAtom;
use std::time::Duration;

/// PRADA: the best of `samples` sampled sequences.
#[derive(Clone, Debug, PartialEq)]
pub struct Prada {
    /// Sequences sampled per call.
    pub samples: usize,
    /// Time limit per call.
    pub time_limit: Option<Duration>,
    /// Sampling weight of waiting at `t > 0` (the reference: 1, the weight of
    /// its `doNothing` rule; here 0 by default: waiting inside a sequence
    /// rarely helps, and A-PRADA's deletions produce the sequences that end
    /// by waiting).
    pub wait_weight: f64,
}

impl Default for Prada {
    /// 2,000 samples (the reference demo uses 500, with which PRADA finds
    /// the demo's plan for about two seeds in three), no time limit, waiting
    /// weight 0.
    fn default() -> Self {
        Prada {
            samples: 2000,
            time_limit: None,
            wait_weight: 0.0,
        }
    }
}

/// A-PRADA: PRADA, then action deletion.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct APrada {
    /// The sampling stage.
    pub prada: Prada,
}

/// Values closer than this are equal.
const EPS: f64 = 1e-12;

/// Ground `domain` over `start` and check that the frontier can track it.
fn grounding(
    domain: &Domain<'_>,
    space: &Space<'_, '_>,
    start: crate::space::NodeId,
    name: &'static str,
) -> Result<Grounding, PlanError> {
    let g = Grounding::new(domain, space.view(start));
    if let Some(why) = &g.atoms.unsupported {
        return Err(PlanError::unsupported(
            name,
            format!("the factored frontier cannot track {why}"),
        ));
    }
    Ok(g)
}

/// The factored-frontier value of `steps` from `start` over `horizon`
/// steps (the score PRADA gives a sequence).
pub fn frontier_value(
    domain: &Domain<'_>,
    start: &[relkin_engine::Fact],
    steps: &[Step],
    horizon: usize,
) -> Result<FrontierValue, PlanError> {
    let mut space = Space::new(domain);
    let s0 = space.add(start)?;
    let g = grounding(domain, &space, s0, "prada")?;
    let mut f = Frontier::new(&g, domain);
    Ok(f.value(steps, horizon))
}

struct Sampled {
    steps: Vec<Step>,
    value: FrontierValue,
    samples: usize,
    stop: StopReason,
}

impl Prada {
    /// Sample sequences; the best, or waiting if nothing beats it.
    fn search(
        &self,
        f: &mut Frontier<'_>,
        first: &[GroundAtom],
        horizon: usize,
        seed: u64,
        clock: &Clock,
    ) -> Sampled {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let wait = f.value(&[], horizon);
        let sampler = sample::Sampler {
            samples: self.samples,
            wait_weight: self.wait_weight,
            first,
            horizon,
        };
        let found = sampler.run(f, &mut rng, clock);
        match found.best {
            Some((steps, v)) if v.value > wait.value + EPS => Sampled {
                steps,
                value: v,
                samples: found.samples,
                stop: found.stop,
            },
            _ => Sampled {
                steps: Vec::new(),
                value: wait,
                samples: found.samples,
                stop: if found.stop == StopReason::TimeLimit {
                    found.stop
                } else {
                    StopReason::NoPlan
                },
            },
        }
    }

    fn run(
        &self,
        name: &'static str,
        refine: bool,
        domain: &Domain<'_>,
        request: &Request<'_>,
    ) -> Result<PlanReport, PlanError> {
        let clock = Clock::start(self.time_limit);
        let mut space = Space::new(domain);
        let start = space.add(request.start)?;
        let first: Vec<GroundAtom> = space.actions(start).to_vec();
        let g = grounding(domain, &space, start, name)?;
        let mut f = Frontier::new(&g, domain);
        let has_goal = domain.reward().has_goal();
        let mut found = if domain.absorbing() && space.goal(start) {
            Sampled {
                steps: Vec::new(),
                value: f.value(&[], request.horizon),
                samples: 0,
                stop: StopReason::GoalHolds,
            }
        } else if g.goal == GoalForm::Unreachable && !domain.semantics().outcome_rewards {
            Sampled {
                steps: Vec::new(),
                value: f.value(&[], request.horizon),
                samples: 0,
                stop: StopReason::NoPlan,
            }
        } else {
            self.search(&mut f, &first, request.horizon, request.seed, &clock)
        };
        if refine && !found.steps.is_empty() {
            let (steps, value) =
                delete_actions(&mut f, found.steps, found.value, &first, request.horizon);
            found.steps = steps;
            found.value = value;
        }
        let mut plan = found.steps;
        while plan.last() == Some(&Step::Noop) {
            plan.pop();
        }
        let first_step = plan.first().cloned().unwrap_or(Step::Noop);
        let out = Outcome {
            first: first_step,
            policy: Sequence(plan.clone()),
            plan,
            estimate: Estimate {
                value: found.value.value,
                goal_probability: has_goal.then_some(found.value.goal),
                std_error: None,
            },
            stop: found.stop,
            work: found.samples,
        };
        finish(name, &mut space, start, request, &clock, out)
    }
}

/// A-PRADA's refinement: from `t = 0`, delete step `t` (shifting the rest
/// forward) while that raises the full-horizon value; never make the first
/// step one that no rule explains in the start state.
fn delete_actions(
    f: &mut Frontier<'_>,
    mut steps: Vec<Step>,
    mut value: FrontierValue,
    first: &[GroundAtom],
    horizon: usize,
) -> (Vec<Step>, FrontierValue) {
    let len = |s: &[Step]| {
        s.iter()
            .rposition(|x| *x != Step::Noop)
            .map_or(0, |i| i + 1)
    };
    let mut t = 0;
    while t + 1 < horizon && t < len(&steps) && len(&steps) > 1 {
        let mut cand = steps.clone();
        cand.remove(t);
        let ok_first = match cand.first() {
            Some(Step::Act(a)) => first.binary_search(a).is_ok(),
            _ => false,
        };
        let v = f.value(&cand, horizon);
        if ok_first && v.value > value.value + EPS {
            steps = cand;
            value = v;
        } else {
            t += 1;
        }
    }
    (steps, value)
}

impl Planner for Prada {
    fn name(&self) -> &'static str {
        "prada"
    }
    fn plan(
        &mut self,
        domain: &Domain<'_>,
        request: &Request<'_>,
    ) -> Result<PlanReport, PlanError> {
        self.run("prada", false, domain, request)
    }
}

impl Planner for APrada {
    fn name(&self) -> &'static str {
        "aprada"
    }
    fn plan(
        &mut self,
        domain: &Domain<'_>,
        request: &Request<'_>,
    ) -> Result<PlanReport, PlanError> {
        self.prada.run("aprada", true, domain, request)
    }
}
