//! `Model::with_rules`: a model started from a rule set (e.g. read from a
//! file) predicts as the rule set does, and an update warm-starts from it.

use relkin_rules::model::predict;
use relkin_rules::synthetic::chain::Chain;
use relkin_rules::{LearnConfig, Model, learn};

#[test]
fn a_model_started_from_rules_predicts_as_the_rules() {
    let chain = Chain::new(false);
    let data = chain.generate(300, 4);
    let cfg = LearnConfig::default().with_threads(Some(1));
    let learned = learn(&chain.vocab, &data, &cfg).unwrap().rules;
    assert!(!learned.rules.is_empty());
    let model = Model::new(cfg.clone()).with_rules(learned.clone());
    assert_eq!(model.rules().rules.len(), learned.rules.len());
    for (i, e) in data.iter().enumerate() {
        let want = predict(&chain.vocab, &learned, data.pre(i), &e.action);
        let got = model.predict(&chain.vocab, data.pre(i), &e.action);
        assert_eq!(got.outcomes, want.outcomes, "experience {i}");
        assert_eq!(got.noise, want.noise);
        assert_eq!(got.rule.is_some(), want.rule.is_some());
    }
    // Updating with all the data re-learns every action, never scoring
    // below learning from scratch.
    let mut m = Model::new(cfg.clone()).with_rules(learned);
    let r = m.update(&chain.vocab, &data, 0..data.len()).unwrap();
    let scratch = learn(&chain.vocab, &data, &cfg).unwrap();
    assert!(!r.relearned.is_empty());
    assert!(r.parts.score >= scratch.parts.score - 1e-9);
}
