//! What a trained rule agent learned, measured on its own experiences: the
//! numbers REPORT.md uses to explain the task-sensitive vs default gap from
//! the learned rules rather than from their scores.
//!
//! The regularity at stake (docs/experiments.md §7.5): an outcome such as
//! "+revolute(X, Y)" reproduces the post-state both when the action opens a
//! joint (ρ = +1) and when it merely moves a joint that is already open
//! (ρ = −0.1, nothing changes). Pasula's likelihood cannot tell the two
//! apart, so its rules may lump them into one outcome whose mean reward
//! lies between −0.1 and +1 — the greedy agent then keeps repeating the
//! action, because that rule still beats every rule predicting "no change"
//! (−0.1). The reward variance term of the task-sensitive score splits them
//! (a context with the joint's belief literal, e.g. `-revolute(X, Y)`).
//! [`RuleSetStats`] counts exactly these lumped ("mixed") outcomes.

use relkin_agents::RuleAgent;
use relkin_engine::Vocabulary;
use relkin_rules::RuleSet;
use std::collections::BTreeMap;

/// Statistics of a rule agent's rules over its experiences.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RuleSetStats {
    /// Non-default rules.
    pub rules: usize,
    /// Experiences stored.
    pub experiences: usize,
    /// (rule, outcome) pairs that explain a joint discovery (ρ > 0) and a
    /// failure (ρ ≤ 0) alike.
    pub mixed_outcomes: usize,
    /// Failures (ρ ≤ 0) explained by a mixed outcome: repeats of a revealing
    /// action that the rules could not tell from the first success.
    pub mixed_failures: usize,
    /// Rules with a mixed outcome whose value (docs/algorithm.md §9.4) is above the
    /// step reward (−0.1 in the worlds): they attract the greedy choice.
    pub attracting: usize,
    /// The rule with the most mixed failures, rendered as text, if any.
    pub example: Option<String>,
}

/// Measure `agent`'s rules on its experiences.
pub fn rule_set_stats(vocab: &Vocabulary, agent: &RuleAgent, step_reward: f64) -> RuleSetStats {
    let model = agent.model();
    let data = agent.data();
    // (rule, outcome) -> (successes, failures).
    let mut by: BTreeMap<(usize, usize), (usize, usize)> = BTreeMap::new();
    for i in 0..data.len() {
        let ex = model.explain(vocab, data, i);
        if let (Some(r), Some(o)) = (ex.rule, ex.outcome) {
            let c = by.entry((r, o)).or_default();
            if data.get(i).reward() > 0.0 {
                c.0 += 1;
            } else {
                c.1 += 1;
            }
        }
    }
    let rules = model.rules();
    let mixed: Vec<((usize, usize), usize)> = by
        .iter()
        .filter(|&(_, &(s, f))| s > 0 && f > 0)
        .map(|(&k, &(_, f))| (k, f))
        .collect();
    let mut attracting: Vec<usize> = mixed
        .iter()
        .map(|&((r, _), _)| r)
        .filter(|&r| relkin_rules::model::rule_value(&rules.rules[r]) > step_reward + 1e-9)
        .collect();
    attracting.dedup();
    let example = mixed
        .iter()
        .max_by_key(|&&((r, o), f)| (f, std::cmp::Reverse((r, o))))
        .and_then(|&((r, _), _)| render_rule(vocab, rules, r));
    RuleSetStats {
        rules: rules.rules.len(),
        experiences: data.len(),
        mixed_outcomes: mixed.len(),
        mixed_failures: mixed.iter().map(|&(_, f)| f).sum(),
        attracting: attracting.len(),
        example,
    }
}

/// One rule in the native syntax (its `rule …` block only).
fn render_rule(vocab: &Vocabulary, rules: &RuleSet, r: usize) -> Option<String> {
    let one = RuleSet {
        rules: vec![rules.rules.get(r)?.clone()],
        ..RuleSet::default()
    };
    let text = relkin_rules::io::native::write_rules(vocab, &one, false);
    let start = text.find("  rule ")?;
    Some(
        text[start..]
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join(" "),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use relkin_agents::{Agent, Relearn, Transition};
    use relkin_engine::GroundAtom;
    use relkin_rules::LearnConfig;
    use relkin_sim::relational::Relational;
    use relkin_sim::world::WorldKind;

    /// A Pasula agent that sees a joint revealed and then pushed again (open
    /// already) lumps both into one outcome (mixed); the counts say so.
    #[test]
    fn counts_outcomes_that_lump_discoveries_and_repeats() {
        use relkin_sim::Simulator;
        use relkin_sim::symbolic::SymbolicSim;
        use relkin_sim::world::{ChainSpec, Size, WorldOptions};
        let rel = Relational::new(WorldKind::Chain).unwrap();
        let v = rel.vocab();
        let spec = ChainSpec::with_default_colours(vec![Size::Small; 4], 1).unwrap();
        // Without SplitOnLiteralPartitions: with it, the search may also
        // end at the split `rigid(X,Y) → revolute` / `isRevolute(X) → ∅`,
        // which Pasula's score rates about the same (the likelihood is 1
        // either way), and there is nothing to count.
        let mut cfg = LearnConfig::classic(relkin_rules::ScoreParams::paper_pasula()).with_seed(1);
        cfg.weights.set(
            relkin_rules::operators::OperatorKind::SplitOnLiteralPartitions,
            0.0,
        );
        let mut agent = RuleAgent::new("default", cfg, rel.deriver().clone(), Relearn::Loose);
        let mut sim = SymbolicSim::new(&spec.into(), WorldOptions::default());
        // The revealing push on the end box, then the same push again.
        let a = sim
            .legal_actions()
            .into_iter()
            .find(|a| {
                let mut s = sim.clone();
                s.step(a).map(|o| o.reward > 0.0).unwrap_or(false)
            })
            .expect("a revealing action");
        for _ in 0..3 {
            let pre = rel.observe(&sim).unwrap();
            let atom: GroundAtom = rel.action(&a).unwrap();
            let out = sim.step(&a).unwrap();
            let post = rel.observe(&sim).unwrap();
            agent
                .learn(&Transition {
                    vocab: v,
                    pre: pre.view(),
                    action: &atom,
                    post: post.view(),
                    reward: out.reward,
                    episode: 0,
                })
                .unwrap();
        }
        let s = rule_set_stats(v, &agent, -0.1);
        assert_eq!(s.experiences, 3);
        assert!(s.rules >= 1);
        assert_eq!(s.mixed_outcomes, 1, "{s:?}");
        assert_eq!(s.mixed_failures, 2);
        assert_eq!(s.attracting, 1);
        assert!(s.example.as_deref().is_some_and(|t| t.starts_with("rule ")));
    }
}
