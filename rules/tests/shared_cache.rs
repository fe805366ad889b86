//! The runs of one action share the evaluator, the cache of evaluated rules
//! and the memo of generated candidates (search::Cache). Differential test:
//! a learn with several restarts (one shared cache for all runs of an
//! action) gives, action by action, exactly the result of the single-run
//! learns with seeds `seed … seed + restarts − 1` (each with a fresh cache):
//! the same winner, score, rules, default rule, and the same number of rounds
//! in every run (so every run took the same path).

use relkin_rules::synthetic::chain::Chain;
use relkin_rules::{LearnConfig, ScoreParams, learn};

#[test]
fn restarts_sharing_the_cache_equal_independent_single_runs() {
    let world = Chain::new(false);
    let restarts = 4;
    let mut checked = 0;
    for (n, data_seed) in [(60, 1), (120, 2), (200, 3), (120, 7)] {
        let data = world.generate(n, data_seed);
        for score in [ScoreParams::paper_ts(), ScoreParams::paper_pasula()] {
            let seed = 3 + data_seed;
            let base = LearnConfig::with_score(score)
                .with_seed(seed)
                .with_threads(Some(1));
            let shared = learn(&world.vocab, &data, &base.clone().with_restarts(restarts)).unwrap();
            let singles: Vec<_> = (0..restarts as u64)
                .map(|k| {
                    learn(
                        &world.vocab,
                        &data,
                        &base.clone().with_restarts(1).with_seed(seed + k),
                    )
                    .unwrap()
                })
                .collect();
            for a in &shared.per_action {
                let runs: Vec<_> = singles
                    .iter()
                    .map(|s| {
                        s.per_action
                            .iter()
                            .find(|b| b.action == a.action)
                            .expect("same actions")
                    })
                    .collect();
                let ctx = format!("n={n} data seed {data_seed} action {}", a.name);
                // The winner is the first run with the best score.
                let mut best = 0;
                for (k, r) in runs.iter().enumerate() {
                    if r.parts.score > runs[best].parts.score {
                        best = k;
                    }
                }
                assert_eq!(a.restart, best, "{ctx}");
                assert_eq!(a.parts, runs[best].parts, "{ctx}");
                assert_eq!(a.rounds, runs[best].rounds, "{ctx}");
                assert_eq!(a.rules, runs[best].rules, "{ctx}");
                assert_eq!(
                    a.total_rounds,
                    runs.iter().map(|r| r.rounds).sum::<usize>(),
                    "{ctx}: some run took another path"
                );
                let of = |rs: &relkin_rules::RuleSet| -> Vec<relkin_rules::Rule> {
                    rs.rules
                        .iter()
                        .filter(|r| r.action.symbol == a.action)
                        .cloned()
                        .collect()
                };
                assert_eq!(of(&shared.rules), of(&singles[best].rules), "{ctx}");
                assert_eq!(
                    shared.rules.action_defaults.get(&a.action),
                    singles[best].rules.action_defaults.get(&a.action),
                    "{ctx}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 8, "too few actions compared: {checked}");
}
