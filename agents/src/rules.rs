//! The rule-learning agents (docs/experiments.md §6.4–§6.5): Pasula's learner with
//! the default score and the task-sensitive learner, on top of
//! relkin-rules' incremental [`Model`].
//!
//! The agent keeps every experience. After each one it asks whether the
//! current rules *explain* it; if not, it re-learns the rule set of that
//! action symbol incrementally (warm-started from its current rules). The
//! greedy action maximises the value of the explaining rule (the mean reward
//! of each outcome's experiences, weighted by the outcome probabilities);
//! ties are broken by the evidence behind the value, then at random
//! ([`Ties`]).
//!
//! Four readings of "explained" ([`Relearn`]), all requiring a unique
//! non-default rule with a non-noise outcome that reproduces s′
//! (docs/experiments.md §6.5):
//! - *loose* (the reference's): nothing more. Every explained experience
//!   refreshes the explaining rule's outcome probabilities and values by
//!   counting ([`Model::refresh`], docs/algorithm.md §9.3).
//! - *strict*: the outcome must reproduce s′ with exactly the experience's
//!   changes, so repeating a revealing action on an already open joint is
//!   unexplained. An outcome that already explained an experience of the
//!   rule's training data vacuously counts as explaining
//!   ([`relkin_rules::Explanation::precedent`]).
//! - *reward-aware*: the outcome's mean reward must also equal the reward.
//! - *likely* (the default): as strict, and the explaining outcome must be
//!   one of the rule's most probable ones, so a failure absorbed by a rare
//!   no-change outcome triggers re-learning.
//!
//! The measurements behind the default trigger and tie-break (strict
//! against loose, the ties × trigger table) are in docs/lab-notes.md
//! §5.3–§5.5.

use super::{Agent, AgentError, Choice, LearnInfo, Transition, argmax_ties};
use rand::Rng;
use relkin_engine::{Deriver, ExperienceSet, StateView};
use relkin_rules::{LearnConfig, Model, RuleSet, ScoreParams};
use std::time::Instant;

/// When a rule agent re-learns.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Relearn {
    /// When no unique non-default rule with a non-noise outcome reproduces
    /// the post-state.
    Loose,
    /// As `Loose`, and also when the explaining outcome's mean reward differs
    /// from the experience's reward.
    RewardAware,
    /// When no non-noise outcome of a unique non-default rule reproduces the
    /// post-state with exactly the experience's changes: an outcome that
    /// only re-asserts facts that already held (repeating a revealing action
    /// on an open joint) does not explain the experience, unless the rule
    /// was learned from data in which that outcome already explained an
    /// experience so (the learner has seen such evidence and kept the rule;
    /// [`relkin_rules::Explanation::precedent`]).
    Strict,
    /// As `Strict`, and the explaining outcome must also be one of the
    /// rule's most probable outcomes: an experience the rule calls unlikely
    /// (a failure absorbed by a rare no-change outcome of a rule that mostly
    /// reveals a joint) re-learns, instead of lowering the rule's value by
    /// about 1/n per repeat. The default.
    #[default]
    Likely,
}

/// How a rule agent breaks ties between actions of equal value.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Ties {
    /// Uniformly at random (docs/experiments.md §6.1, §6.4).
    Random,
    /// By the value shrunk towards 0 by the evidence behind it,
    /// V · w / (w + 1) with w the weight of the experiences the explaining
    /// rule explains, then at random: of two rules promising +1 the one with
    /// the longer record goes first, of two promising −0.1 the one with the
    /// shorter. Actions no experience speaks for keep the value 0. The
    /// default.
    #[default]
    Evidence,
}

impl Ties {
    /// The greedy choice's key of an action of value `v` with evidence of
    /// weight `w` behind it (compared lexicographically, exact ties random).
    pub fn key(self, v: f64, w: f64) -> (f64, f64) {
        match self {
            Ties::Random => (v, 0.0),
            Ties::Evidence => (v, v * w / (w + 1.0)),
        }
    }
}

/// A rule-learning agent.
pub struct RuleAgent {
    name: String,
    model: Model,
    data: ExperienceSet,
    deriver: Deriver,
    trigger: Relearn,
    ties: Ties,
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
            ties: Ties::default(),
            relearns: 0,
        }
    }

    /// Break ties between equally valued actions by `ties`.
    pub fn with_ties(mut self, ties: Ties) -> RuleAgent {
        self.ties = ties;
        self
    }

    /// The default (Pasula-score) learner with the paper's α and p_min.
    pub fn pasula(deriver: Deriver, seed: u64, trigger: Relearn) -> RuleAgent {
        let cfg = LearnConfig::classic(ScoreParams::paper_pasula()).with_seed(seed);
        RuleAgent::new("default", cfg, deriver, trigger)
    }

    /// The task-sensitive learner with the paper's α, p_min and β.
    pub fn task_sensitive(deriver: Deriver, seed: u64, trigger: Relearn) -> RuleAgent {
        let cfg = LearnConfig::classic(ScoreParams::paper_ts()).with_seed(seed);
        RuleAgent::new("ts", cfg, deriver, trigger)
    }

    /// Run `n` independent searches per re-learning and keep the best
    /// (`n` is at least 1). Resets the model: call it before learning.
    pub fn with_restarts(mut self, n: usize) -> RuleAgent {
        let cfg = self.model.config().clone().with_restarts(n.max(1));
        self.model = Model::new(cfg);
        self
    }

    /// Learn with the score parameters `score` (α, p_min, β; the kind of
    /// score included). Resets the model: call it before learning.
    pub fn with_score(mut self, score: ScoreParams) -> RuleAgent {
        let cfg = self.model.config().clone().with_score_params(score);
        self.model = Model::new(cfg);
        self
    }

    /// Start from `rules` (hand-written or loaded background knowledge)
    /// instead of no rules ([`Model::with_rules`]); learning goes on from
    /// them. Call it after [`RuleAgent::with_restarts`], which resets the
    /// model.
    pub fn with_rules(mut self, rules: RuleSet) -> RuleAgent {
        self.model = Model::new(self.model.config().clone()).with_rules(rules);
        self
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
            Relearn::Strict => ex.strict.is_some() || ex.precedent,
            Relearn::Likely => {
                let Some(o) = ex.strict.or(ex.precedent.then_some(o)) else {
                    return false;
                };
                let outs = &self.model.rules().rules[r].outcomes;
                let most = outs.iter().map(|x| x.probability).fold(0.0, f64::max);
                outs[o].probability >= most - 1e-12
            }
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
            .map(|a| {
                let (v, w) = self
                    .model
                    .value_and_evidence(ctx.vocab, ctx.state, &ctx.actions[a]);
                self.ties.key(v, w)
            })
            .collect();
        argmax_ties(&keys, rng)
    }

    fn learn(&mut self, t: &Transition<'_>) -> Result<LearnInfo, AgentError> {
        let start = Instant::now();
        let i = self.data.push(
            t.vocab,
            &self.deriver,
            t.pre.facts().collect(),
            t.action.clone(),
            t.post.facts().collect(),
            [t.reward],
            1.0,
        )?;
        let mut relearned = false;
        if self.explained(t, i) {
            // Covered: keep the rules, refresh the explaining rule's outcome
            // probabilities and values by counting (docs/algorithm.md §9.3).
            self.model.refresh(t.vocab, &self.data, i);
        } else {
            self.model.update(t.vocab, &self.data, i..i + 1)?;
            relearned = true;
            self.relearns += 1;
        }
        Ok(LearnInfo {
            stored: true,
            relearned,
            seconds: start.elapsed().as_secs_f64(),
        })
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
    #[test]
    fn evidence_keys_order_records() {
        let k = |v, w| Ties::Evidence.key(v, w);
        assert!(k(1.0, 5.0) > k(1.0, 1.0), "more successes first");
        assert!(k(-0.1, 1.0) > k(-0.1, 5.0), "fewer failures first");
        assert!(
            k(1.0, 0.0).1 == 0.0 && k(0.0, 3.0).1 == 0.0,
            "no evidence or no value: no bonus"
        );
        assert!(k(0.5, 100.0) < k(0.6, 0.5), "the value comes first");
        assert_eq!(Ties::Random.key(1.0, 5.0), Ties::Random.key(1.0, 1.0));
    }
}
