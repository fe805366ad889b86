//! The reference's demo data: tasksensitive_example and relational_learn.

mod common;

use relkin_rules::{LearnConfig, ScoreParams, learn, score_rules};

#[test]
fn ts_demo_runs() {
    let (v, d) = common::ts_demo();
    for restarts in [1, 4, 16] {
        for score in [ScoreParams::paper_pasula(), ScoreParams::paper_ts()] {
            let mut cfg = LearnConfig::with_score(score.clone());
            cfg.restarts = restarts;
            let r = learn(&v, &d, &cfg).unwrap();
            println!("restarts {restarts}\n{}", common::show(&v, &r.rules));
            println!("{:?} {:?} {}", r.parts, r.stop_reason, r.seconds);
            println!("pasula {:?}", score_rules(&v, &d, &r.rules, &ScoreParams::paper_pasula()));
        }
    }
}

#[test]
fn blocks_demo_runs() {
    let (v, d) = common::blocks_demo();
    for restarts in [1, 4] {
        let mut cfg = LearnConfig::with_score(ScoreParams::libprada_demo());
        cfg.restarts = restarts;
        let r = learn(&v, &d, &cfg).unwrap();
        println!("restarts {restarts}\n{}", common::show(&v, &r.rules));
        println!("{:?} {:?} {} rounds {}", r.parts, r.stop_reason, r.seconds, r.rounds);
    }
}
