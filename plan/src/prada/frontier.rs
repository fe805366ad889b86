//! The factored frontier (Lang & Toussaint 2010): a belief `b(v)` per
//! ground atom (the probability that a predicate holds, the expectation of
//! a function), propagated through the ground rules of the chosen action as
//! if atoms were independent.
//!
//! For action `a` with ground rules grouped by lifted rule `r`:
//!
//! ```text
//! φ_g    = Π_{l ∈ ctx(g)} b(l)                          (g's context holds)
//! u_r    = Σ_{g ∈ r} φ_g Π_{g' ∈ r, g' ≠ g} (1 − φ_g')    (r covers uniquely)
//! ψ_g    = φ_g Π_{g' ∈ r, g' ≠ g} (1 − φ_g') Π_{r' ≠ r} (1 − u_r')
//! b'(v)  = b(v) + Σ_g ψ_g (I_g(v, true) − I_g(v) b(v))
//! ```
//!
//! with `I_g(v, true)` the probability of `g`'s outcomes that make `v`
//! true and `I_g(v)` of those that mention `v` at all. `ψ_g` is the
//! probability that `g` is the rule explaining `a` under relkin's covering
//! semantics (a rule covers when exactly one of its groundings applies, and
//! explains when it is the only rule that covers); the reference's PRADA
//! multiplies over all ground rules of the action instead, which differs
//! only when one rule has several applicable groundings. Derived atoms are
//! recomputed from their formulas after every step. With probability
//! `1 − Σ_g ψ_g` the default rule applies, which changes nothing.

use crate::domain::{Domain, Step};
use crate::ground::{ActionRules, FnEffect, GoalForm, Grounding};
use crate::semantics::{NoiseModel, Semantics};
use relkin_engine::GroundAtom;
use relkin_rules::RuleSet;

/// A belief state: atom beliefs, the value factor (κ below noise) and the
/// probability of not having failed.
#[derive(Clone, Debug, PartialEq)]
pub struct Belief {
    /// Per atom of the grounding.
    pub b: Vec<f64>,
    /// The product of the value factors so far (expected).
    pub mass: f64,
    /// The probability that no noise outcome failed the episode.
    pub alive: f64,
}

/// The factored frontier of a grounding under a semantics.
pub struct Frontier<'g> {
    g: &'g Grounding,
    rules: &'g RuleSet,
    semantics: Semantics,
    absorbing: bool,
    /// Scratch: per atom, Σ ψ I(v, true) and Σ ψ I(v); atoms touched.
    acc: Vec<(f64, f64)>,
    touched: Vec<u32>,
}

/// The value of an action sequence under the factored frontier.
///
/// With `m_t` the expected value factor, `ρ̂_t` the expected outcome reward
/// of step `t` and `M_t = max_{t' ≤ t} R̂(b_t')`:
/// cumulative objective `Σ_{t=0}^{H} γ^t m_t R̂(b_t) + Σ_{t<H} γ^t m_t ρ̂_t`
/// (the reference's); absorbing objective `Σ_t γ^t m_t (M_t − M_{t−1}) + …`,
/// reading the probability of having reached the goal by `t` as `M_t` (exact
/// when the goal, once reached, is not left).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontierValue {
    /// The score.
    pub value: f64,
    /// The estimated probability of reaching the goal within the horizon:
    /// `M_H` (absorbing) or `R̂(b_H)` (cumulative), times the probability of
    /// not having failed.
    pub goal: f64,
}

/// A sequence's score so far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Score {
    value: f64,
    disc: f64,
    /// `M_t`.
    best: f64,
    /// `max_t R̂(b_t) · alive_t` and its last term.
    goal: f64,
    last: f64,
}

impl<'g> Frontier<'g> {
    /// A frontier over `g`, grounded from `domain`.
    pub fn new(g: &'g Grounding, domain: &Domain<'g>) -> Frontier<'g> {
        Frontier {
            g,
            rules: domain.rules(),
            semantics: *domain.semantics(),
            absorbing: domain.absorbing(),
            acc: vec![(0.0, 0.0); g.atoms.len()],
            touched: Vec::new(),
        }
    }

    /// The semantics.
    pub fn semantics(&self) -> &Semantics {
        &self.semantics
    }

    /// The grounding.
    pub fn grounding(&self) -> &'g Grounding {
        self.g
    }

    /// The belief of the start state.
    pub fn initial(&self) -> Belief {
        Belief {
            b: self.g.initial.clone(),
            mass: 1.0,
            alive: 1.0,
        }
    }

    /// The expected state reward R̂(b): the product of the goal literals'
    /// beliefs, or the expected value of the maximised function.
    pub fn reward(&self, b: &[f64]) -> f64 {
        match &self.g.goal {
            GoalForm::Nothing | GoalForm::Unreachable => 0.0,
            GoalForm::All(ls) => ls
                .iter()
                .map(|&(a, pos)| {
                    if pos {
                        b[a.index()]
                    } else {
                        1.0 - b[a.index()]
                    }
                })
                .product(),
            GoalForm::Maximize(ids, c) => c + ids.iter().map(|a| b[a.index()]).sum::<f64>(),
        }
    }

    /// `ψ_g` of the ground rules of `a` (pairs `(ground rule, ψ)`, ψ > 0).
    pub fn psi(&self, b: &[f64], a: &ActionRules, out: &mut Vec<(u32, f64)>) {
        out.clear();
        let phi = |k: u32| -> f64 {
            self.g.rules[k as usize]
                .context
                .iter()
                .map(|&(x, pos)| {
                    if pos {
                        b[x.index()]
                    } else {
                        1.0 - b[x.index()]
                    }
                })
                .product()
        };
        // Per group: its groundings `(rule, φ, no other grounding applies)`
        // and u.
        type Group = (Vec<(u32, f64, f64)>, f64);
        let mut groups: Vec<Group> = Vec::with_capacity(a.groups.len());
        for grp in &a.groups {
            let phis: Vec<(u32, f64)> = grp.iter().map(|&k| (k, phi(k))).collect();
            let excl = exclusive(&phis.iter().map(|x| 1.0 - x.1).collect::<Vec<_>>());
            let mut u = 0.0;
            let mut members = Vec::new();
            for ((k, p), e) in phis.into_iter().zip(excl) {
                if p > 0.0 {
                    u += p * e;
                    members.push((k, p, e));
                }
            }
            groups.push((members, u));
        }
        let others = exclusive(&groups.iter().map(|g| 1.0 - g.1).collect::<Vec<_>>());
        for ((members, _), o) in groups.into_iter().zip(others) {
            for (k, p, e) in members {
                let psi = p * e * o;
                if psi > 0.0 {
                    out.push((k, psi));
                }
            }
        }
    }

    /// The sampling weight of an action: Σ ψ over its manipulating rules.
    pub fn weight(&self, psi: &[(u32, f64)]) -> f64 {
        psi.iter()
            .filter(|(k, _)| self.g.rules[*k as usize].manipulating())
            .map(|x| x.1)
            .sum()
    }

    /// Apply `step` to the belief; returns the expected outcome reward of the
    /// step (before discounting and the value factor).
    pub fn apply(&mut self, bel: &mut Belief, step: &Step, psi: &[(u32, f64)]) -> f64 {
        let Step::Act(action) = step else {
            return 0.0;
        };
        let w: f64 = psi.iter().map(|x| x.1).sum();
        let renorm = matches!(self.semantics.noise, NoiseModel::Renormalise);
        let mut reward = 0.0;
        let mut noise = 0.0;
        self.touched.clear();
        for &(k, psi) in psi {
            let g = &self.g.rules[k as usize];
            // Renormalised: the noise outcome is dropped, the others scaled.
            let (scale, noise_p) = match (renorm, g.noise < 1.0) {
                (true, true) => (1.0 / (1.0 - g.noise), 0.0),
                (true, false) => (0.0, 0.0),
                (false, _) => (1.0, g.noise),
            };
            noise += psi * noise_p;
            reward += psi * noise_p * g.noise_reward;
            for o in &g.outcomes {
                let p = o.prob * scale * psi;
                reward += p * o.reward;
                for &(x, val) in &o.effects {
                    let e = &mut self.acc[x.index()];
                    if e.1 == 0.0 {
                        self.touched.push(x.0);
                    }
                    e.0 += if val { p } else { 0.0 };
                    e.1 += p;
                }
                for &(x, eff) in &o.fn_effects {
                    let cur = bel.b[x.index()];
                    bel.b[x.index()] += match eff {
                        FnEffect::Set(v) => p * (v - cur),
                        FnEffect::Add(d) => p * d,
                    };
                }
            }
        }
        for &x in &self.touched {
            let (t, all) = std::mem::take(&mut self.acc[x as usize]);
            let v = &mut bel.b[x as usize];
            *v = (*v + t - all * *v).clamp(0.0, 1.0);
        }
        // The default rule explains the rest.
        let d = self.default_for(action);
        if !renorm {
            noise += (1.0 - w).max(0.0) * d.noise;
        }
        reward += (1.0 - w).max(0.0) * d.reward;
        match self.semantics.noise {
            NoiseModel::NoChange { kappa } => bel.mass *= 1.0 - (1.0 - kappa) * noise,
            NoiseModel::Fail => {
                bel.mass *= 1.0 - noise;
                bel.alive *= 1.0 - noise;
            }
            NoiseModel::Renormalise => {}
        }
        self.g.derive(&mut bel.b);
        reward
    }

    /// The default rule of `action`: its noise probability and expected
    /// reward under the semantics.
    fn default_for(&self, action: &GroundAtom) -> DefaultPart {
        let d = self.rules.default_for(action.symbol);
        let on = self.semantics.outcome_rewards;
        let r = |x: Option<f64>| if on { x.unwrap_or(0.0) } else { 0.0 };
        match self.semantics.noise {
            NoiseModel::Renormalise => DefaultPart {
                noise: 0.0,
                reward: if d.no_change > 0.0 {
                    r(d.rewards.0)
                } else {
                    0.0
                },
            },
            _ => DefaultPart {
                noise: d.noise,
                reward: d.no_change * r(d.rewards.0) + d.noise * r(d.rewards.1),
            },
        }
    }

    /// The ψ of `step` in `bel` (empty for waiting or an action without
    /// ground rules).
    pub fn psi_of(&self, bel: &Belief, step: &Step, out: &mut Vec<(u32, f64)>) {
        out.clear();
        if let Step::Act(a) = step
            && let Some(ar) = self.g.action(a)
        {
            self.psi(&bel.b, ar, out);
        }
    }

    /// The score of the start belief (its state reward at `t = 0`).
    pub fn start(&self, bel: &Belief) -> Score {
        let mut s = Score {
            value: 0.0,
            disc: 1.0,
            best: 0.0,
            goal: 0.0,
            last: 0.0,
        };
        self.state_reward(&mut s, bel);
        s
    }

    fn state_reward(&self, s: &mut Score, bel: &Belief) {
        let r = self.reward(&bel.b);
        s.last = r * bel.alive;
        s.goal = s.goal.max(s.last);
        if self.absorbing {
            s.value += s.disc * bel.mass * (r - s.best).max(0.0);
            s.best = s.best.max(r);
        } else {
            s.value += s.disc * bel.mass * r;
        }
    }

    /// Apply `step` (with its ψ) to `bel` and add the step's outcome reward
    /// and the next state's reward to `s`.
    pub fn advance(&mut self, s: &mut Score, bel: &mut Belief, step: &Step, psi: &[(u32, f64)]) {
        let m = bel.mass;
        let rho = self.apply(bel, step, psi);
        s.value += s.disc * m * rho;
        s.disc *= self.semantics.discount;
        self.state_reward(s, bel);
    }

    /// The value of a finished score.
    pub fn finish(&self, s: &Score) -> FrontierValue {
        FrontierValue {
            value: s.value,
            goal: if self.absorbing { s.goal } else { s.last },
        }
    }

    /// The value of `steps` over `horizon` steps (waiting after the list).
    pub fn value(&mut self, steps: &[Step], horizon: usize) -> FrontierValue {
        let mut bel = self.initial();
        let mut s = self.start(&bel);
        let mut psi = Vec::new();
        for t in 0..horizon {
            let step = steps.get(t).cloned().unwrap_or(Step::Noop);
            self.psi_of(&bel, &step, &mut psi);
            self.advance(&mut s, &mut bel, &step, &psi);
        }
        self.finish(&s)
    }
}

struct DefaultPart {
    noise: f64,
    reward: f64,
}

/// `out[i] = Π_{j ≠ i} x[j]` by prefix and suffix products.
fn exclusive(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut out = vec![1.0; n];
    let mut acc = 1.0;
    for i in 0..n {
        out[i] = acc;
        acc *= x[i];
    }
    acc = 1.0;
    for i in (0..n).rev() {
        out[i] *= acc;
        acc *= x[i];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::exclusive;

    #[test]
    fn exclusive_products_leave_one_factor_out() {
        assert_eq!(exclusive(&[2.0, 3.0, 5.0]), vec![15.0, 10.0, 6.0]);
        assert_eq!(exclusive(&[0.0, 3.0]), vec![3.0, 0.0]);
        assert!(exclusive(&[]).is_empty());
    }
}
