//! `Model::refresh`: keeping a learned rule set's parameters current when a
//! new experience is explained (docs/algorithm.md §9.3, "covered → append the
//! experience and refresh outcome probabilities/values by counting").

use relkin_rules::model::Model;
use relkin_rules::synthetic::chain::Chain;
use relkin_rules::{LearnConfig, ScoreParams};

fn learned(n: usize, seed: u64) -> (Chain, relkin_engine::ExperienceSet, Model) {
    let world = Chain::new(true);
    let data = world.generate(n, seed);
    let mut model = Model::new(LearnConfig::classic(ScoreParams::paper_ts()));
    model.update(&world.vocab, &data, 0..data.len()).unwrap();
    (world, data, model)
}

/// Refreshing with data the rules were just fitted on changes nothing: the
/// refit is the learner's own maximum-likelihood fit.
#[test]
fn refresh_reproduces_the_learners_fit() {
    for seed in [3, 4] {
        let (world, data, mut model) = learned(250, seed);
        let before = model.rules().clone();
        let mut refreshed = 0;
        for i in 0..data.len() {
            if let Some(r) = model.refresh(&world.vocab, &data, i) {
                refreshed += 1;
                let (a, b) = (&before.rules[r], &model.rules().rules[r]);
                assert_eq!(a.context, b.context);
                assert!(
                    (a.noise - b.noise).abs() < 1e-9,
                    "rule {r} (experience {i}): noise {} vs {}\n{a:?}\n{b:?}",
                    a.noise,
                    b.noise
                );
                for (x, y) in a.outcomes.iter().zip(&b.outcomes) {
                    assert_eq!(x.literals, y.literals);
                    assert!((x.probability - y.probability).abs() < 1e-9);
                    match (x.reward, y.reward) {
                        (Some(p), Some(q)) => assert!((p - q).abs() < 1e-9, "{p} vs {q}"),
                        (p, q) => assert_eq!(p, q),
                    }
                }
            }
        }
        assert!(refreshed > data.len() / 2, "most experiences are explained");
    }
}

/// More weight on an explained experience moves its rule's parameters to
/// the weighted counts: probability = explained weight of the outcome over
/// the rule's weight, reward = the weighted mean, value accordingly.
#[test]
fn refresh_counts_new_evidence() {
    let (world, mut data, mut model) = learned(250, 7);
    // An experience explained by a rule with one non-noise outcome.
    let i = (0..data.len())
        .find(|&i| {
            let ex = model.explain(&world.vocab, &data, i);
            ex.outcome == Some(0)
                && ex
                    .rule
                    .is_some_and(|r| model.rules().rules[r].outcomes.len() == 1)
        })
        .expect("a single-outcome rule explains something");
    data.get_mut(i).weight = 25.0;
    let r = model.refresh(&world.vocab, &data, i).expect("explained");
    // Brute force over the rule's explained experiences.
    let (mut total, mut covered, mut reward) = (0.0, 0.0, 0.0);
    for j in 0..data.len() {
        let ex = model.explain(&world.vocab, &data, j);
        if ex.rule != Some(r) {
            continue;
        }
        let e = data.get(j);
        total += e.weight;
        if ex.outcome == Some(0) {
            covered += e.weight;
            reward += e.weight * e.reward();
        }
    }
    let rule = &model.rules().rules[r];
    assert!(covered >= 25.0);
    // REF's noise floor moves 1e-5 from the outcome to the noise.
    assert!((rule.outcomes[0].probability - (covered / total - 1e-5)).abs() < 1e-9);
    assert!((rule.noise - (1.0 - covered / total + 1e-5)).abs() < 1e-9);
    assert!((rule.outcomes[0].reward.unwrap() - reward / covered).abs() < 1e-9);
}

/// An experience that falls to the default rule refreshes nothing: in a
/// model that has learned nothing yet every experience does.
#[test]
fn refresh_ignores_default_rule_experiences() {
    let (world, data, learned) = learned(250, 9);
    let mut model = Model::new(learned.config().clone());
    let before = model.rules().clone();
    for i in 0..data.len() {
        assert!(model.explain(&world.vocab, &data, i).rule.is_none());
        assert_eq!(model.refresh(&world.vocab, &data, i), None);
    }
    assert_eq!(&before, model.rules());
    assert_eq!(model.refresh(&world.vocab, &data, data.len()), None);
}

/// A model started from given rules (`Model::with_rules`) holds them,
/// values and explains with them like the model that learned them, and
/// goes on learning from them.
#[test]
fn a_model_started_from_given_rules_uses_and_refreshes_them() {
    let (world, data, learned) = learned(250, 5);
    let cfg = LearnConfig::classic(ScoreParams::paper_ts());
    // Put the actions in reverse order (each action's rules in their
    // order): the model groups them by action symbol again.
    let mut given = learned.rules().clone();
    given
        .rules
        .sort_by_key(|r| std::cmp::Reverse(r.action.symbol));
    assert_ne!(given.rules, learned.rules().rules);
    let mut model = Model::new(cfg).with_rules(given);
    assert_eq!(model.rules().rules, learned.rules().rules);
    assert!(model.rule_stats().iter().all(|s| s.weight == 0.0));
    for i in 0..data.len() {
        let e = data.get(i);
        assert_eq!(
            model.value(&world.vocab, data.pre(i), &e.action),
            learned.value(&world.vocab, data.pre(i), &e.action),
            "experience {i}"
        );
    }
    // Refreshing counts the evidence into the given rules.
    let explained = (0..data.len())
        .filter(|&i| model.refresh(&world.vocab, &data, i).is_some())
        .count();
    assert!(explained > data.len() / 2, "{explained} explained");
    assert!(model.rule_stats().iter().any(|s| s.weight > 0.0));
    // An update re-learns the actions of the new experiences.
    let report = model.update(&world.vocab, &data, 0..data.len()).unwrap();
    assert!(!report.relearned.is_empty());
}
