//! Cancellation: a set [`Cancel`] flag stops every search run before its
//! next round with `StopReason::Interrupted`, and what the runs found so far
//! is returned (the Python package sets it on a keyboard interrupt).

use relkin_rules::synthetic::chain::Chain;
use relkin_rules::{Cancel, LearnConfig, Progress, ProgressEvent, StopReason, learn};

#[test]
fn a_flag_set_before_learning_stops_every_run_before_its_first_round() {
    let chain = Chain::new(false);
    let data = chain.generate(200, 3);
    let cancel = Cancel::new();
    cancel.cancel();
    let cfg = LearnConfig::default().with_cancel(cancel);
    let r = learn(&chain.vocab, &data, &cfg).unwrap();
    assert_eq!(r.stop_reason, StopReason::Interrupted);
    assert_eq!(r.rounds, 0);
    assert!(r.rules.rules.is_empty());
    assert!(
        r.per_action
            .iter()
            .all(|a| a.stop_reason == StopReason::Interrupted)
    );
}

#[test]
fn a_flag_set_during_learning_stops_early_with_the_rules_found_so_far() {
    let chain = Chain::new(false);
    let data = chain.generate(400, 5);
    let full = learn(
        &chain.vocab,
        &data,
        &LearnConfig::default().with_threads(Some(1)),
    )
    .unwrap();
    assert_eq!(full.stop_reason, StopReason::LocalOptimum);
    // Cancel after the third round of any run.
    let cancel = Cancel::new();
    let flag = cancel.clone();
    let progress = Progress::new(move |e| {
        if let ProgressEvent::Round { round: 3, .. } = e {
            flag.cancel();
        }
    });
    let cfg = LearnConfig::default()
        .with_threads(Some(1))
        .with_cancel(cancel)
        .with_progress(progress);
    let r = learn(&chain.vocab, &data, &cfg).unwrap();
    assert_eq!(r.stop_reason, StopReason::Interrupted);
    assert!(r.rounds < full.rounds, "{} vs {}", r.rounds, full.rounds);
    // Every run stopped after at most 3 rounds; the result is a valid
    // (worse or equal) rule set, scored like any other.
    assert!(r.per_action.iter().all(|a| a.rounds <= 3));
    assert!(r.parts.score <= full.parts.score + 1e-9);
    assert_eq!(StopReason::Interrupted.as_str(), "interrupted");
}
