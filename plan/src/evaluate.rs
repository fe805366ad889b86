//! Exact evaluation of a policy: its expected discounted reward and the
//! probability that it reaches the goal within the horizon, by enumerating
//! its outcome tree, or by seeded simulation when the tree is too large.
//!
//! With `R(s)` the state reward, `ρ` an outcome's reward, `w` its value
//! factor (κ below noise) and `T` the terminal test of [`Space::terminal`]:
//!
//! ```text
//! V(s,t) = R(s) + [¬T(s,t)] Σ_o p_o (ρ_o + [¬fail_o] γ w_o V(s_o, t+1))
//! G(s,t) = [goal(s)] + [¬goal(s) ∧ ¬T(s,t)] Σ_o p_o [¬fail_o] G(s_o, t+1)
//! ```

use crate::error::PlanError;
use crate::policy::Policy;
use crate::space::{NodeId, Space};
use hashbrown::HashMap;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// How to evaluate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvalConfig {
    /// Largest number of tree nodes to enumerate before falling back to
    /// simulation.
    pub max_nodes: usize,
    /// Simulated runs of the fallback.
    pub runs: usize,
    /// Seed of the fallback.
    pub seed: u64,
}

impl Default for EvalConfig {
    /// 200,000 nodes, then 10,000 runs, seed 0.
    fn default() -> Self {
        EvalConfig {
            max_nodes: 200_000,
            runs: 10_000,
            seed: 0,
        }
    }
}

/// How a value was obtained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Exactly, by enumerating this many nodes of the outcome tree.
    Enumeration {
        /// Nodes visited.
        nodes: usize,
    },
    /// By simulation (mean of `runs` runs, with standard errors).
    Simulation {
        /// Runs.
        runs: usize,
        /// Standard error of the value.
        value_se: f64,
        /// Standard error of the goal probability.
        goal_se: f64,
    },
}

/// The value of a policy from a state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation {
    /// Expected discounted reward.
    pub value: f64,
    /// Probability of reaching the goal within the horizon (`None` without
    /// a goal conjunction).
    pub goal_probability: Option<f64>,
    /// How it was computed.
    pub method: Method,
}

/// Evaluate `policy` from `start` at step 0 over `horizon` steps: exactly if
/// the outcome tree has at most `cfg.max_nodes` nodes, else by simulation.
pub fn evaluate<P: Policy>(
    space: &mut Space<'_, '_>,
    start: NodeId,
    horizon: usize,
    policy: &P,
    cfg: &EvalConfig,
) -> Result<Evaluation, PlanError> {
    let has_goal = space.domain().reward().has_goal();
    let goal = |g: f64| has_goal.then_some(g);
    let mut e = Enumerator {
        horizon,
        gamma: space.domain().semantics().discount,
        left: cfg.max_nodes,
        nodes: 0,
        memo: HashMap::new(),
    };
    if let Some((v, g)) = e.value(space, policy.clone(), start, 0)? {
        return Ok(Evaluation {
            value: v,
            goal_probability: goal(g),
            method: Method::Enumeration { nodes: e.nodes },
        });
    }
    let s = simulate(space, start, horizon, policy, cfg.runs, cfg.seed)?;
    Ok(Evaluation {
        value: s.value.mean(),
        goal_probability: goal(s.goal.mean()),
        method: Method::Simulation {
            runs: cfg.runs,
            value_se: s.value.std_error(),
            goal_se: s.goal.std_error(),
        },
    })
}

struct Enumerator {
    horizon: usize,
    gamma: f64,
    left: usize,
    nodes: usize,
    memo: HashMap<(NodeId, u32), (f64, f64)>,
}

impl Enumerator {
    /// `(V, G)` of the policy from `(node, t)`; `None` when over budget.
    fn value<P: Policy>(
        &mut self,
        space: &mut Space<'_, '_>,
        mut policy: P,
        node: NodeId,
        t: usize,
    ) -> Result<Option<(f64, f64)>, PlanError> {
        let markov = policy.markov();
        if markov && let Some(&r) = self.memo.get(&(node, t as u32)) {
            return Ok(Some(r));
        }
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        self.nodes += 1;
        let goal = space.goal(node);
        let mut v = space.reward(node);
        let mut g = f64::from(u8::from(goal));
        if !space.terminal(node, t, self.horizon) {
            let step = policy.act(space, node, t)?;
            let branches = space.step(node, &step)?;
            for b in branches.iter() {
                v += b.prob * b.reward;
                if b.fail {
                    continue;
                }
                let Some((cv, cg)) = self.value(space, policy.clone(), b.next, t + 1)? else {
                    return Ok(None);
                };
                v += b.prob * self.gamma * b.weight * cv;
                if !goal {
                    g += b.prob * cg;
                }
            }
        }
        if markov {
            self.memo.insert((node, t as u32), (v, g));
        }
        Ok(Some((v, g)))
    }
}

/// A running mean and variance (Welford).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stat {
    n: usize,
    mean: f64,
    m2: f64,
}

impl Stat {
    /// Add a sample.
    pub fn push(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }
    /// Number of samples.
    pub fn count(&self) -> usize {
        self.n
    }
    /// The mean (0 without samples).
    pub fn mean(&self) -> f64 {
        self.mean
    }
    /// The standard error of the mean (0 with fewer than two samples).
    pub fn std_error(&self) -> f64 {
        if self.n < 2 {
            0.0
        } else {
            (self.m2 / (self.n - 1) as f64 / self.n as f64).sqrt()
        }
    }
}

/// Results of simulated runs of a policy.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Runs {
    /// Discounted return.
    pub value: Stat,
    /// Goal reached (0/1).
    pub goal: Stat,
    /// Steps taken before stopping.
    pub steps: Stat,
}

/// One simulated episode of `policy` from `(start, 0)`: `(return, goal
/// reached, steps)`.
pub fn run_once<P: Policy, R: rand::Rng + ?Sized>(
    space: &mut Space<'_, '_>,
    start: NodeId,
    horizon: usize,
    mut policy: P,
    rng: &mut R,
) -> Result<(f64, bool, usize), PlanError> {
    let gamma = space.domain().semantics().discount;
    let (mut node, mut t, mut scale, mut ret) = (start, 0usize, 1.0f64, 0.0f64);
    let mut reached = false;
    loop {
        ret += scale * space.reward(node);
        reached |= space.goal(node);
        if space.terminal(node, t, horizon) {
            break;
        }
        let step = policy.act(space, node, t)?;
        let branches = space.step(node, &step)?;
        let b = Space::sample(&branches, rng);
        ret += scale * b.reward;
        t += 1;
        if b.fail {
            break;
        }
        scale *= gamma * b.weight;
        node = b.next;
    }
    Ok((ret, reached, t))
}

/// `runs` simulated episodes of `policy` from `start`, seeded.
pub fn simulate<P: Policy>(
    space: &mut Space<'_, '_>,
    start: NodeId,
    horizon: usize,
    policy: &P,
    runs: usize,
    seed: u64,
) -> Result<Runs, PlanError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Runs::default();
    for _ in 0..runs {
        let (v, g, n) = run_once(space, start, horizon, policy.clone(), &mut rng)?;
        out.value.push(v);
        out.goal.push(f64::from(u8::from(g)));
        out.steps.push(n as f64);
    }
    Ok(out)
}
