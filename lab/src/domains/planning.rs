//! Planning success: a planner plans with a rule set (learned or true) and
//! acts in the exact simulator of each test problem (GLIB tests its learned
//! operators the same way, with FF-Replan on the probabilistic domains).

use super::protocol::LoadedDomain;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use relkin_engine::GroundAtom;
use relkin_engine::io::Goal;
use relkin_plan::online::mix_seed;
use relkin_plan::replan::Search;
use relkin_plan::{
    Domain as PlanDomain, PlanError, PlanReport, Planner, Replan, ReplanConfig, Request, Semantics,
    StopReason,
};
use relkin_rules::RuleSet;

/// How planning runs are done.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanSettings {
    /// Runs per test problem (outcomes are random).
    pub runs: usize,
    /// Expanded states per search of the replanner.
    pub max_nodes: usize,
    /// States the replanner holds per call (bounds its memory and time).
    pub max_states: usize,
    /// The replanner's search: A* with weight 1 (the most likely plan if
    /// `h_FF` does not mislead), weighted A*, greedy best-first (FF's
    /// and FF-Replan's choice), or greedy then A* for a cheaper plan
    /// (anytime; docs/benchmarks.md §4.3).
    pub search: Search,
    /// Call the planner at every step, even when the state did not change
    /// since its last search (the result is the same; for tests).
    pub search_again: bool,
}

impl Default for PlanSettings {
    /// 5 runs per problem, 10,000 expansions per search, 50,000 states
    /// per call, A* (weight 1).
    fn default() -> Self {
        PlanSettings {
            runs: 5,
            max_nodes: 10_000,
            max_states: 50_000,
            search: ReplanConfig::default().search,
            search_again: false,
        }
    }
}

/// What the planning runs achieved.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlanOutcome {
    /// Runs done (test problems with a conjunctive goal × runs).
    pub runs: usize,
    /// Runs that reached the goal within the horizon.
    pub successes: usize,
    /// Test problems left out: their goal is not a conjunction of literals.
    pub skipped_problems: usize,
    /// Runs ended by a planner error (counted as failures); the first
    /// message.
    pub errors: usize,
    /// The first planner error.
    pub first_error: Option<String>,
    /// Steps planned (one per step of every run, those that repeated the
    /// last plan's action without calling the planner included).
    pub calls: usize,
    /// States the calls interned, summed over the calls.
    pub states: usize,
    /// The most states one call interned.
    pub max_call_states: usize,
    /// Steps that took the last searched plan's first action again without
    /// calling the planner (the state had not changed; [`plan_success`]).
    pub repeated: usize,
}

impl PlanOutcome {
    /// The fraction of runs that reached the goal (NaN without runs).
    pub fn rate(&self) -> f64 {
        if self.runs == 0 {
            f64::NAN
        } else {
            self.successes as f64 / self.runs as f64
        }
    }
}

/// The replanner used: determinised replanning (all outcomes, `−ln p`
/// costs, `h_FF`, the settings' search) within the steps left, no PRADA
/// fallback — when
/// the search finds no plan the run fails at once (waiting changes nothing
/// and the search is deterministic, so every later call would find none
/// either).
pub fn planner(settings: &PlanSettings) -> Replan {
    Replan::new(ReplanConfig {
        max_nodes: settings.max_nodes,
        max_states: settings.max_states,
        search: settings.search,
        fallback: None,
        ..ReplanConfig::default()
    })
}

/// The planning model of test problem `k` of `d` under `rules`, towards
/// `goal`: the rules with the problem's action space
/// ([`relkin_pddl::sim::Simulator::ground_actions`]) as the actions a
/// planner may choose.
pub fn plan_model<'a>(
    d: &'a LoadedDomain,
    rules: &'a RuleSet,
    goal: &Goal,
    k: usize,
) -> Result<PlanDomain<'a>, PlanError> {
    Ok(
        PlanDomain::new(&d.domain.vocab, rules, Some(goal), Semantics::default())?
            .with_actions(d.sim(true, k).ground_actions()),
    )
}

/// Plan with `rules` on every test problem of `d`, `settings.runs` times
/// each, acting in the exact simulator; a run succeeds if a goal state is
/// reached within `d.settings.horizon` steps. The planner chooses among
/// the problem's action space (each action applied to distinct objects of
/// its parameters' types, [`relkin_pddl::sim::Simulator::ground_actions`]),
/// as an agent in pddlgym does: the agent knows its own action space
/// whatever its model, and learned rules whose contexts do not type their
/// arguments would otherwise ground over every tuple of objects. Seeds: run `r` of problem `k`
/// draws the simulator's outcomes and the planner's choices from `(seed, k,
/// r)`.
pub fn plan_success(
    d: &LoadedDomain,
    rules: &RuleSet,
    settings: &PlanSettings,
    seed: u64,
) -> PlanOutcome {
    let mut out = PlanOutcome::default();
    let horizon = d.settings.horizon;
    for (k, inst) in d.test.iter().enumerate() {
        let Some(goal) = inst.goal.to_engine() else {
            out.skipped_problems += 1;
            continue;
        };
        let sim = d.sim(true, k);
        let model = match plan_model(d, rules, &goal, k) {
            Ok(m) => m,
            Err(e) => {
                out.runs += settings.runs;
                out.errors += settings.runs;
                out.first_error.get_or_insert_with(|| e.to_string());
                continue;
            }
        };
        let mut replan = planner(settings);
        for r in 0..settings.runs {
            out.runs += 1;
            replan.reset();
            let run_seed = mix_seed(seed, k as u64, r as u64);
            let mut rng = ChaCha8Rng::seed_from_u64(run_seed);
            let mut state = inst.init.clone();
            let mut reached = sim.goal_reached(&state);
            let mut last: Option<Searched> = None;
            for t in 0..horizon {
                if reached {
                    break;
                }
                let facts = state.facts();
                let left = horizon - t;
                // The state did not change since a search found a plan
                // from it that fits in the steps left: searching again
                // would find the same plan (the search is deterministic,
                // and a tighter depth bound only drops states deeper than
                // that plan), so its first action is taken again.
                let repeated = last
                    .as_ref()
                    .filter(|l| !settings.search_again && l.facts == facts && l.len <= left)
                    .map(|l| l.action.clone());
                out.calls += 1;
                let action = if let Some(a) = repeated {
                    out.repeated += 1;
                    Some(a)
                } else {
                    let request = Request::new(&facts, left, mix_seed(run_seed, t as u64, 1))
                        .without_evaluation();
                    match replan.plan(&model, &request) {
                        Ok(report) => {
                            out.states += report.states;
                            out.max_call_states = out.max_call_states.max(report.states);
                            last = fresh_plan(&report).map(|(action, len)| Searched {
                                facts: facts.clone(),
                                len,
                                action,
                            });
                            report.first_action
                        }
                        Err(e) => {
                            out.errors += 1;
                            out.first_error.get_or_insert_with(|| e.to_string());
                            None
                        }
                    }
                };
                let Some(action) = action else {
                    break;
                };
                match sim.sample(&state, &action, &mut rng) {
                    Ok(next) => state = next,
                    Err(e) => {
                        out.errors += 1;
                        out.first_error.get_or_insert_with(|| e.to_string());
                        break;
                    }
                }
                reached = sim.goal_reached(&state);
            }
            out.successes += usize::from(reached);
        }
    }
    out
}

/// The last search of a run: the state it started from, its plan's length
/// and first action.
struct Searched {
    facts: Vec<relkin_engine::Fact>,
    len: usize,
    action: GroundAtom,
}

/// The first action and length of the plan a call found by a search of
/// its own (not by continuing the previous plan).
fn fresh_plan(report: &PlanReport) -> Option<(GroundAtom, usize)> {
    let first = report.first_action.clone()?;
    (report.stop == StopReason::Solved
        && report.plan.first().and_then(|s| s.action()) == Some(&first))
    .then_some((first, report.plan.len()))
}
