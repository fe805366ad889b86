//! GLIB's data protocol (Chitnis et al., AAAI 2021) on a domain in
//! pddlgym's layout, with relkin's exact simulator: the training stream of
//! random exploration and the held-out test pairs. See `docs/benchmarks.md`
//! §2 for what GLIB does and where this follows or departs from it.

use super::BenchError;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_engine::GroundAtom;
use relkin_pddl::explore::Transition;
use relkin_pddl::layout::DomainFiles;
use relkin_pddl::{ActionMode, Applicability, Distribution, Domain, Instance, Simulator, State};
use std::collections::BTreeMap;

/// How exploration picks actions: pddlgym's action space of the domain.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum ActionSpace {
    /// Every ground action (pddlgym's `LiteralSpace` without a validity
    /// test: each action symbol over pairwise distinct objects of its
    /// types, uniformly); an invalid action is a no-op transition.
    All,
    /// The valid ground actions only (pddlgym's `dynamic_action_space`).
    Valid,
    /// GLIB's "random exploration, up to half of it no-ops": each step
    /// draws a ground action uniformly from all of them (as [`All`](Self::All));
    /// a drawn action that is invalid (a no-op) is kept only if afterwards
    /// the walk's invalid actions are at most share × (steps + 1), the
    /// share [`DomainSettings::max_no_op_share`] ([`MAX_NO_OP_SHARE`],
    /// 0.1; at ½: invalid ≤ valid + 1, so on every prefix of n steps at
    /// most ⌊(n + 1)/2⌋ no-ops); otherwise the step takes an action drawn uniformly from the
    /// valid ones instead, from the same seeded generator. The counts run
    /// over the whole stream (not per episode). Where no action is valid
    /// and the cap is reached, the episode ends, as for `Valid`.
    Mixed,
}

/// The running counts of a [`ActionSpace::Mixed`] walk (invalid and valid
/// actions taken so far) and its cap.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct NoOpCap {
    /// Invalid (no-op) actions taken.
    pub invalid: usize,
    /// Valid actions taken.
    pub valid: usize,
    /// The largest share of invalid actions ([`DomainSettings::max_no_op_share`]).
    pub share: f64,
}

impl NoOpCap {
    /// No steps yet, at most `share` of them invalid.
    pub fn new(share: f64) -> NoOpCap {
        NoOpCap {
            invalid: 0,
            valid: 0,
            share,
        }
    }
    /// Whether one more invalid action keeps invalid ≤ share × (steps + 1).
    fn admits_invalid(&self) -> bool {
        (self.invalid + 1) as f64 <= self.share * (self.invalid + self.valid + 2) as f64
    }
}

/// The default [`DomainSettings::max_no_op_share`], within GLIB's "up to
/// half": measured in `docs/benchmarks.md` §4 (10 seeds), a tenth keeps the
/// exact distance at valid walks' level (at or below the ndr anchor) while
/// the rules learn the preconditions they need to plan; at half the
/// distance at 100 transitions is that of 50 valid ones (river 0.114
/// against 0.074).
pub const MAX_NO_OP_SHARE: f64 = 0.1;

impl ActionSpace {
    /// Its label in reports: [`name`](Self::name), for `mixed` with the
    /// cap when it is not the default (`mixed(0.25)`).
    pub fn label(self, max_no_op_share: f64) -> String {
        match self {
            ActionSpace::Mixed if max_no_op_share != MAX_NO_OP_SHARE => {
                format!("mixed({max_no_op_share})")
            }
            _ => self.name().to_string(),
        }
    }
    /// Its name in reports: `all`, `valid` or `mixed`.
    pub fn name(self) -> &'static str {
        match self {
            ActionSpace::All => "all",
            ActionSpace::Valid => "valid",
            ActionSpace::Mixed => "mixed",
        }
    }
    /// The space named `all`, `valid` or `mixed` (`None` for anything else).
    pub fn parse(name: &str) -> Option<ActionSpace> {
        match name {
            "all" => Some(ActionSpace::All),
            "valid" => Some(ActionSpace::Valid),
            "mixed" => Some(ActionSpace::Mixed),
            _ => None,
        }
    }
}

/// The operators-as-actions domains that pddlgym 0.0.7 registers without a
/// dynamic action space (every other one has it).
const STATIC_OPERATOR_SPACES: [&str; 4] = [
    "easygripper",
    "onearmedgripper",
    "tinyonearmedgripper",
    "lifelong_tiny_gripper",
];

/// The per-domain settings of the protocol.
#[derive(Clone, Debug, PartialEq)]
pub struct DomainSettings {
    /// How exploration of the training problems picks actions.
    pub action_space: ActionSpace,
    /// How exploration of the test problems picks actions (GLIB: the same).
    pub test_action_space: ActionSpace,
    /// The cap of [`ActionSpace::Mixed`] walks: the largest share of
    /// invalid actions ([`MAX_NO_OP_SHARE`]).
    pub max_no_op_share: f64,
    /// GLIB's `max_train_episode_length`: a training episode is reset once
    /// more than this many steps were taken (so it has at most this + 1
    /// steps), or at a goal state.
    pub episode_len: usize,
    /// Steps of a planning run (GLIB's `max_test_episode_length`) and the
    /// planner's horizon.
    pub horizon: usize,
}

impl DomainSettings {
    /// GLIB's settings for a domain: episodes of 25 steps (8 on tireworld),
    /// planning runs of 25 steps, and pddlgym's action space of the domain —
    /// all ground actions for domains with action predicates (pddlgym's
    /// default), the valid ones for domains whose operators are the actions
    /// (pddlgym registers those with a dynamic action space, except the four
    /// gripper variants of `STATIC_OPERATOR_SPACES`).
    pub fn glib(name: &str, domain: &Domain) -> DomainSettings {
        let action_space = match domain.mode {
            ActionMode::Operators if !STATIC_OPERATOR_SPACES.contains(&name) => ActionSpace::Valid,
            _ => ActionSpace::All,
        };
        DomainSettings {
            action_space,
            test_action_space: action_space,
            max_no_op_share: MAX_NO_OP_SHARE,
            episode_len: if name == "tireworld" { 8 } else { 25 },
            horizon: 25,
        }
    }
}

/// A domain with its training and test problems, loaded.
#[derive(Clone, Debug)]
pub struct LoadedDomain {
    /// The domain's name (its file stem).
    pub name: String,
    /// The domain (its vocabulary interns every problem's objects).
    pub domain: Domain,
    /// The training problems (`<name>/`), in file order.
    pub train: Vec<Instance>,
    /// The test problems (`<name>_test/`), in file order.
    pub test: Vec<Instance>,
    /// The protocol's settings.
    pub settings: DomainSettings,
}

impl LoadedDomain {
    /// Load a domain and its problems (GLIB's settings).
    pub fn load(files: &DomainFiles) -> Result<LoadedDomain, BenchError> {
        let load_err = |e: relkin_pddl::LoadError| BenchError::Load(e.to_string());
        let mut domain = Domain::load(&files.domain).map_err(load_err)?;
        if let Err(e) = domain.rules() {
            return Err(BenchError::Load(format!(
                "{}: the domain has no exact rules: {e}",
                files.domain.display()
            )));
        }
        let mut load = |paths: &[std::path::PathBuf]| -> Result<Vec<Instance>, BenchError> {
            paths
                .iter()
                .map(|p| Instance::load(&mut domain, p).map_err(load_err))
                .collect()
        };
        let train = load(&files.train)?;
        let test = load(&files.test)?;
        for (what, v) in [("training", &train), ("test", &test)] {
            if v.is_empty() {
                return Err(BenchError::Load(format!(
                    "{}: domain `{}` has no {what} problems (`{}{}/`)",
                    files.domain.display(),
                    files.name,
                    files.name,
                    if what == "test" { "_test" } else { "" }
                )));
            }
        }
        let settings = DomainSettings::glib(&files.name, &domain);
        Ok(LoadedDomain {
            name: files.name.clone(),
            domain,
            train,
            test,
            settings,
        })
    }

    /// The simulator of training (`test: false`) or test problem `k`.
    pub fn sim(&self, test: bool, k: usize) -> Simulator<'_> {
        let inst = if test { &self.test[k] } else { &self.train[k] };
        Simulator::new(&self.domain, inst)
    }
}

/// An exploration action in `state`: `None` if the action space is empty
/// there (no valid action; for `Mixed`: none once the no-op cap is
/// reached). `cap` holds the counts of a `Mixed` walk and is updated.
fn explore_action(
    sim: &Simulator<'_>,
    space: ActionSpace,
    state: &State,
    cap: &mut NoOpCap,
    rng: &mut ChaCha8Rng,
) -> Result<Option<GroundAtom>, relkin_pddl::SimError> {
    let uniform_valid = |rng: &mut ChaCha8Rng| {
        let valid = sim.applicable(state);
        (!valid.is_empty()).then(|| valid[rng.random_range(0..valid.len())].clone())
    };
    Ok(match space {
        ActionSpace::All => sim.random_action(rng),
        ActionSpace::Valid => uniform_valid(rng),
        ActionSpace::Mixed => {
            let Some(a) = sim.random_action(rng) else {
                return Ok(None);
            };
            let invalid = sim.applicability(state, &a)? == Applicability::Inapplicable;
            if !invalid {
                cap.valid += 1;
                Some(a)
            } else if cap.admits_invalid() {
                cap.invalid += 1;
                Some(a)
            } else {
                let v = uniform_valid(rng);
                cap.valid += usize::from(v.is_some());
                v
            }
        }
    })
}

/// The training stream of one seed.
#[derive(Clone, Debug)]
pub struct TrainStream {
    /// The transitions, in order (reward 1 for a transition into a goal
    /// state, else 0); a training size `n` uses the first `n`.
    pub transitions: Vec<Transition>,
    /// The training problem of each transition.
    pub problems: Vec<usize>,
    /// Episodes started.
    pub episodes: usize,
    /// Episodes that reached their goal.
    pub goals: usize,
}

impl TrainStream {
    /// How many of the first `n` transitions change nothing.
    pub fn no_ops(&self, n: usize) -> usize {
        self.transitions[..n.min(self.transitions.len())]
            .iter()
            .filter(|t| t.pre == t.post)
            .count()
    }
}

/// GLIB's training data: `n` transitions of random exploration. Each episode
/// starts in the initial state of a training problem drawn uniformly
/// (pddlgym's `reset`), takes actions from the domain's action space and
/// ends at a goal state or once more than `episode_len` steps were taken
/// (GLIB's `episode_time_step > max_train_episode_length`), or where the
/// valid action space is empty.
pub fn training_stream(d: &LoadedDomain, n: usize, seed: u64) -> Result<TrainStream, BenchError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = TrainStream {
        transitions: Vec::with_capacity(n),
        problems: Vec::with_capacity(n),
        episodes: 0,
        goals: 0,
    };
    let mut cur: Option<(usize, State, usize)> = None;
    let mut empty_starts = 0usize;
    let mut cap = NoOpCap::new(d.settings.max_no_op_share);
    while out.transitions.len() < n {
        let (k, state, steps) = match cur.take() {
            Some(c) if c.2 <= d.settings.episode_len => c,
            _ => {
                out.episodes += 1;
                let k = rng.random_range(0..d.train.len());
                (k, d.train[k].init.clone(), 0)
            }
        };
        let sim = d.sim(false, k);
        let Some(action) =
            explore_action(&sim, d.settings.action_space, &state, &mut cap, &mut rng)?
        else {
            if steps == 0 {
                empty_starts += 1;
                if empty_starts > 1000 {
                    return Err(BenchError::Protocol(format!(
                        "{}: no action in the initial states of the training problems",
                        d.name
                    )));
                }
            }
            continue;
        };
        let post = sim.sample(&state, &action, &mut rng)?;
        let goal = sim.goal_reached(&post);
        out.transitions.push(Transition {
            pre: state,
            action,
            post: post.clone(),
            reward: Some(if goal { 1.0 } else { 0.0 }),
        });
        out.problems.push(k);
        if goal {
            out.goals += 1;
        } else {
            cur = Some((k, post, steps + 1));
        }
    }
    Ok(out)
}

/// A held-out (state, action) pair with the true successor distribution.
#[derive(Clone, Debug)]
pub struct TestPair {
    /// The test problem.
    pub problem: usize,
    /// The state.
    pub state: State,
    /// The action.
    pub action: GroundAtom,
    /// The successor observed when the pair was collected (GLIB's sampled
    /// estimate compares a predicted sample with it).
    pub observed: State,
    /// The true successor distribution (enumerated by the simulator).
    pub truth: Distribution,
}

impl TestPair {
    /// Whether the action surely changes nothing (an invalid action).
    pub fn is_no_op(&self) -> bool {
        self.truth.outcomes.len() == 1 && self.truth.outcomes[0].1 == self.state
    }
}

/// The test pairs of a domain and how they were collected.
#[derive(Clone, Debug)]
pub struct TestSet {
    /// The pairs, in collection order.
    pub pairs: Vec<TestPair>,
    /// Exploration steps taken.
    pub steps: usize,
    /// Pairs per action symbol (by name).
    pub per_action: BTreeMap<String, usize>,
    /// `false` if the step budget ran out before every action symbol had
    /// its pairs.
    pub complete: bool,
}

/// Steps of exploration after which [`test_pairs`] stops with what it has.
pub const TEST_STEP_BUDGET: usize = 200_000;

/// GLIB's held-out pairs (its `_initialize_variational_distance_transitions`):
/// random exploration of the test problems (an episode starts in a test
/// problem drawn uniformly and ends at a goal state or after `1000 / (test
/// problems)` steps); a transition is kept if its action symbol has fewer
/// than `per_action` pairs and it changes something or fewer than half of
/// the symbol's pairs (+ 1) are no-ops; collection stops when every action
/// symbol that has ground actions has `per_action` pairs (or after
/// [`TEST_STEP_BUDGET`] steps).
pub fn test_pairs(d: &LoadedDomain, per_action: usize, seed: u64) -> Result<TestSet, BenchError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let names: Vec<String> = d
        .domain
        .actions
        .iter()
        .map(|a| d.domain.vocab.symbol(a.symbol).name.clone())
        .collect();
    let index: BTreeMap<relkin_engine::SymbolId, usize> = d
        .domain
        .actions
        .iter()
        .enumerate()
        .map(|(i, a)| (a.symbol, i))
        .collect();
    // Action symbols without any ground action in any test problem can never
    // be sampled: they are not waited for.
    let needed: Vec<bool> = d
        .domain
        .actions
        .iter()
        .map(|a| {
            d.test.iter().any(|inst| {
                a.types.iter().all(|&t| !inst.of_type(t).is_empty())
                    && a.types.len() <= inst.objects.len()
            })
        })
        .collect();
    let mut total = vec![0usize; names.len()];
    let mut no_op = vec![0usize; names.len()];
    let mut pairs = Vec::new();
    let episode = (1000 / d.test.len()).max(1);
    let mut steps = 0usize;
    let mut cap = NoOpCap::new(d.settings.max_no_op_share);
    let done = |total: &[usize]| {
        total
            .iter()
            .zip(&needed)
            .all(|(&c, &n)| !n || c >= per_action)
    };
    while !done(&total) && steps < TEST_STEP_BUDGET {
        let k = rng.random_range(0..d.test.len());
        let sim = d.sim(true, k);
        let mut state = d.test[k].init.clone();
        for _ in 0..episode {
            let Some(action) = explore_action(
                &sim,
                d.settings.test_action_space,
                &state,
                &mut cap,
                &mut rng,
            )?
            else {
                break;
            };
            steps += 1;
            let post = sim.sample(&state, &action, &mut rng)?;
            let a = index[&action.symbol];
            let null = post == state;
            let keep =
                (!null || (no_op[a] as f64) < total[a] as f64 / 2.0 + 1.0) && total[a] < per_action;
            if keep {
                total[a] += 1;
                no_op[a] += usize::from(null);
                let truth = Distribution::new(sim.outcomes(&state, &action)?, 0.0);
                pairs.push(TestPair {
                    problem: k,
                    state: state.clone(),
                    action,
                    observed: post.clone(),
                    truth,
                });
            }
            if sim.goal_reached(&post) || steps >= TEST_STEP_BUDGET {
                break;
            }
            state = post;
        }
    }
    Ok(TestSet {
        complete: done(&total),
        per_action: names.into_iter().zip(total).collect(),
        pairs,
        steps,
    })
}
