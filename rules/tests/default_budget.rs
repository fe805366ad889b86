//! The learner's default search budget never scores below the best of 8
//! single runs (issue 12 §1): per action it runs the searches of the single
//! runs with seeds 1 … 8 and keeps the best, so the sum over actions is at
//! least each single run's total. The data sets are the ones where single
//! runs stop in poor local optima: the reference's demo (seeds 1 and 13 of
//! Pasula's learner stop at −12.95064, the reference gets −1.38643) and chain
//! data whose single-run scores spread widely.

mod common;

use common::ts_demo;
use relkin_engine::{ExperienceSet, Vocabulary};
use relkin_rules::synthetic::chain::Chain;
use relkin_rules::{LearnConfig, ScoreParams, learn};

/// The default configuration's score and the best of the single runs with
/// seeds 1 … 8 (each `LearnConfig::classic` with that seed).
fn default_and_best_single(v: &Vocabulary, d: &ExperienceSet, score: &ScoreParams) -> (f64, f64) {
    let default = learn(v, d, &LearnConfig::with_score(score.clone()))
        .unwrap()
        .parts
        .score;
    let best = (1..=8)
        .map(|s| {
            learn(v, d, &LearnConfig::classic(score.clone()).with_seed(s))
                .unwrap()
                .parts
                .score
        })
        .fold(f64::NEG_INFINITY, f64::max);
    (default, best)
}

fn at_least(got: f64, want: f64) -> bool {
    got >= want - 1e-6 * want.abs()
}

#[test]
fn the_demo_reaches_the_reference_whatever_single_runs_do() {
    let (v, d) = ts_demo();
    let pasula = ScoreParams::paper_pasula();
    // Single runs: seed 1 stops in the local optimum.
    let one = |s: u64| {
        learn(&v, &d, &LearnConfig::classic(pasula.clone()).with_seed(s))
            .unwrap()
            .parts
            .score
    };
    assert!((one(1) - -12.95064).abs() < 1e-4, "{}", one(1));
    // The default, and the default with seeds 1 and 13 (the seeds whose
    // single runs stop at −12.95064): the reference's −1.38643.
    for cfg in [
        LearnConfig::with_score(pasula.clone()),
        LearnConfig::with_score(pasula.clone()).with_seed(13),
    ] {
        let got = learn(&v, &d, &cfg).unwrap().parts.score;
        assert!(got >= -1.38644, "seed {}: {got}", cfg.seed);
    }
    for score in [ScoreParams::paper_ts(), pasula] {
        let (got, best) = default_and_best_single(&v, &d, &score);
        assert!(at_least(got, best), "{got} < best single {best}");
    }
}

#[test]
fn chain_data_default_is_at_least_the_best_of_8_single_runs() {
    let world = Chain::new(false);
    // (size, data seed): chain100 seeds 5 and 4 are where single TS runs
    // spread most (−11.6 … −66.6 and −8.3 … −19.1).
    for (n, s) in [(100, 5), (100, 4)] {
        let d = world.generate(n, s);
        for score in [ScoreParams::paper_ts(), ScoreParams::paper_pasula()] {
            let (got, best) = default_and_best_single(&world.vocab, &d, &score);
            assert!(
                at_least(got, best),
                "n={n} seed {s}: {got} < best single {best}"
            );
        }
    }
}
