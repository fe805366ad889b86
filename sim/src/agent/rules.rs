//! The rule-learning agents (experiments.md §5.3–5.4): Pasula's learner with
//! the default score and the task-sensitive learner, on top of
//! relkin-rules' incremental [`Model`].
//!
//! The agent keeps every experience. After each one it asks whether the
//! current rules *explain* it; if not, it re-learns the rule set of that
//! action symbol incrementally (warm-started from its current rules). The
//! greedy action maximises the value of the explaining rule (the mean reward
//! of each outcome's experiences, weighted by the outcome probabilities),
//! ties broken uniformly at random.
//!
//! Two readings of "explained" ([`Relearn`]): the *loose* one of the
//! reference (a unique non-default rule with a non-noise outcome that
//! reproduces s′) and a *reward-aware* one that additionally requires the
//! experience's reward to equal the mean reward that outcome predicts. Under
//! the loose reading, repeating a revealing action on an already open joint
//! reproduces s′ (the outcome re-asserts literals that already hold), so the
//! rules' structure is not revised; but every explained experience refreshes
//! the explaining rule's outcome probabilities and values by counting
//! ([`Model::refresh`], experiments.md §5.3), so such a rule loses its value
//! as the repeats fail. With that refresh the loose trigger is the default:
//! measured (symbolic, seed 2014, 5 runs × 30 episodes) it did as well or
//! better in the chain world (TS final reward 3.31 vs 3.19) and on long
//! chains (TS 2.11 ± 0.31 vs 2.69 ± 4.62 actions) and re-learns far less
//! often; see the issue notes for the furniture comparison.

use super::{Agent, Choice, LearnInfo, Transition, argmax_ties};
use rand::Rng;
use relkin_engine::{Deriver, ExperienceSet, StateView};
use relkin_rules::{LearnConfig, Model, ScoreParams};
use std::time::Instant;

/// When a rule agent re-learns.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Relearn {
    /// When no unique non-default rule with a non-noise outcome reproduces
    /// the post-state (default).
    #[default]
    Loose,
    /// As `Loose`, and also when the explaining outcome's mean reward differs
    /// from the experience's reward.
    RewardAware,
}

/// A rule-learning agent.
pub struct RuleAgent {
    name: String,
    model: Model,
    data: ExperienceSet,
    deriver: Deriver,
    trigger: Relearn,
    relearns: usize,
}

impl RuleAgent {
    /// A rule agent named `name` learning with `cfg`; `deriver` must belong to
    /// the world's vocabulary.
    pub fn new(name: &str, cfg: LearnConfig, deriver: Deriver, trigger: Relearn) -> RuleAgent {
        RuleAgent {
            name: name.to_string(),
            model: Model::new(cfg),
            data: ExperienceSet::new(),
            deriver,
            trigger,
            relearns: 0,
        }
    }

    /// The default (Pasula-score) learner with the paper's α and p_min.
    pub fn pasula(deriver: Deriver, seed: u64, trigger: Relearn) -> RuleAgent {
        let cfg = LearnConfig {
            seed,
            ..LearnConfig::with_score(ScoreParams::paper_pasula())
        };
        RuleAgent::new("default", cfg, deriver, trigger)
    }

    /// The task-sensitive learner with the paper's α, p_min and β.
    pub fn task_sensitive(deriver: Deriver, seed: u64, trigger: Relearn) -> RuleAgent {
        let cfg = LearnConfig {
            seed,
            ..LearnConfig::with_score(ScoreParams::paper_ts())
        };
        RuleAgent::new("ts", cfg, deriver, trigger)
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The experiences seen so far.
    pub fn data(&self) -> &ExperienceSet {
        &self.data
    }

    /// How many times the rules were re-learned.
    pub fn relearns(&self) -> usize {
        self.relearns
    }

    fn explained(&self, t: &Transition<'_>, i: usize) -> bool {
        let ex = self.model.explain(t.vocab, &self.data, i);
        let (Some(r), Some(o)) = (ex.rule, ex.outcome) else {
            return false;
        };
        match self.trigger {
            Relearn::Loose => true,
            Relearn::RewardAware => {
                let predicted = self.model.rules().rules[r].outcomes[o].reward;
                predicted.is_some_and(|p| (p - t.reward).abs() < 1e-9)
            }
        }
    }

    fn value(&self, ctx: &Choice<'_>, state: StateView<'_>, a: usize) -> f64 {
        self.model.value(ctx.vocab, state, &ctx.actions[a])
    }
}

impl Agent for RuleAgent {
    fn name(&self) -> &str {
        &self.name
    }

    fn choose(&mut self, ctx: &Choice<'_>, rng: &mut dyn Rng) -> usize {
        let keys: Vec<(f64, f64)> = (0..ctx.actions.len())
            .map(|a| (self.value(ctx, ctx.state, a), 0.0))
            .collect();
        argmax_ties(&keys, rng)
    }

    fn learn(&mut self, t: &Transition<'_>) -> LearnInfo {
        let start = Instant::now();
        let pushed = self.data.push(
            t.vocab,
            &self.deriver,
            t.pre.facts().collect(),
            t.action.clone(),
            t.post.facts().collect(),
            [t.reward],
            1.0,
        );
        let Ok(i) = pushed else {
            return LearnInfo::default();
        };
        let mut relearned = false;
        if self.explained(t, i) {
            // Covered: keep the rules, refresh the explaining rule's outcome
            // probabilities and values by counting (experiments.md §5.3).
            self.model.refresh(t.vocab, &self.data, i);
        } else if self.model.update(t.vocab, &self.data, i..i + 1).is_ok() {
            relearned = true;
            self.relearns += 1;
        }
        LearnInfo {
            stored: true,
            relearned,
            seconds: start.elapsed().as_secs_f64(),
        }
    }

    fn model_size(&self) -> usize {
        self.model.rules().rules.len()
    }

    fn values(&mut self, ctx: &Choice<'_>) -> Option<Vec<f64>> {
        Some(
            (0..ctx.actions.len())
                .map(|a| self.value(ctx, ctx.state, a))
                .collect(),
        )
    }

    fn rule_agent(&self) -> Option<&RuleAgent> {
        Some(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Simulator;
    use crate::relational::Relational;
    use crate::symbolic::SymbolicSim;
    use crate::world::{ChainSpec, WorldKind, WorldOptions};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use relkin_engine::GroundAtom;

    /// Random episodes on 4-box chains; after every experience that did not
    /// trigger a re-learning, the agent's rules must equal its rules before
    /// the experience, refreshed by counting (experiments.md §5.3).
    #[test]
    fn explained_experiences_refresh_the_explaining_rule() {
        let rel = Relational::new(WorldKind::Chain).unwrap();
        let v = rel.vocab();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for trigger in [Relearn::Loose, Relearn::RewardAware] {
            let mut agent = RuleAgent::task_sensitive(rel.deriver().clone(), 1, trigger);
            let (mut kept, mut changed) = (0, 0);
            for _ in 0..8 {
                let spec = ChainSpec::random(4, &mut rng).unwrap();
                let mut sim = SymbolicSim::new(&spec.into(), WorldOptions::default());
                let mut state = rel.state(&sim.primitive_literals()).unwrap();
                for _ in 0..25 {
                    if sim.done() {
                        break;
                    }
                    let acts = sim.legal_actions();
                    let a = &acts[rng.random_range(0..acts.len())];
                    let atom: GroundAtom = rel.action(sim.world(), a).unwrap();
                    let out = sim.step(a).unwrap();
                    let post = rel.state(&sim.primitive_literals()).unwrap();
                    let before = agent.model().clone();
                    let info = agent.learn(&Transition {
                        vocab: v,
                        pre: state.view(),
                        action: &atom,
                        post: post.view(),
                        reward: out.reward,
                        episode: 0,
                    });
                    if !info.relearned {
                        kept += 1;
                        let mut expected = before.clone();
                        expected.refresh(v, agent.data(), agent.data().len() - 1);
                        assert_eq!(expected.rules(), agent.model().rules());
                        changed += usize::from(before.rules() != agent.model().rules());
                    }
                    state = post;
                }
            }
            assert!(
                kept > 20 && changed > 10,
                "{trigger:?}: {kept} kept, {changed} changed"
            );
        }
    }
}
