//! The learner end to end: the reference's demo data, control (seed,
//! threads, limits, round log), incremental vs batch, the improved search,
//! models, PPDDL export, and bad input.

mod common;

use common::*;
use relkin_engine::{Literal, Vocabulary};
use relkin_rules::model::{Model, UpdateMode, ValueReading};
use relkin_rules::synthetic::chain::Chain;
use relkin_rules::{
    LearnConfig, LearnError, OperatorWeights, RoundLog, RuleSet, ScoreParams, StopReason, Strategy,
    learn, learn_from_rules, score_rules, to_ppddl,
};
use std::sync::{Arc, Mutex};

fn uses(vocab: &Vocabulary, rs: &RuleSet, action: &str, sym: &str, positive: bool) -> bool {
    let a = vocab.lookup(action).unwrap();
    let s = vocab.lookup(sym).unwrap();
    rs.rules_for(a).any(|(_, r)| {
        r.context
            .iter()
            .any(|l| matches!(l, Literal::Pred { atom, positive: p } if atom.symbol == s && *p == positive))
    })
}

/// docs/lab-notes.md §2.1: with α 1e-5, p_min 1e-7, β 30 the TS learner separates
/// the revolute discovery (`-rev`) from the no-change push (`rev`); Pasula's
/// lumps both into one rule whose outcome re-asserts `rev` on the no-change
/// experience. Scores at least the reference's (TS −9.03720, Pasula
/// −1.38643, printed to 5 decimals).
#[test]
fn tasksensitive_example_reproduces_the_reference() {
    let (v, d) = ts_demo();
    let ts = learn(&v, &d, &LearnConfig::classic(ScoreParams::paper_ts())).unwrap();
    println!("TS\n{}", show(&v, &ts.rules));
    let pf = v.lookup("push_forward").unwrap();
    assert_eq!(ts.rules.rules_for(pf).count(), 2);
    assert!(uses(&v, &ts.rules, "push_forward", "rev", true));
    assert!(uses(&v, &ts.rules, "push_forward", "rev", false));
    assert!(ts.parts.score >= -9.03720 - 5e-6, "{:?}", ts.parts);
    let pas = learn(&v, &d, &LearnConfig::classic(ScoreParams::paper_pasula())).unwrap();
    println!("Pasula\n{}", show(&v, &pas.rules));
    assert_eq!(pas.rules.rules_for(pf).count(), 1);
    assert!(
        !uses(&v, &pas.rules, "push_forward", "rev", true)
            && !uses(&v, &pas.rules, "push_forward", "rev", false)
    );
    let p = score_rules(&v, &d, &pas.rules, &ScoreParams::paper_pasula());
    assert!(p.score >= -1.38643 - 5e-6, "{p:?}");
    // Every experience is explained by a non-default rule in both.
    for rs in [&ts.rules, &pas.rules] {
        for i in 0..d.len() {
            assert!(
                relkin_rules::coverage::explaining_rule(rs, d.pre(i), &d.get(i).action).is_some()
            );
        }
    }
}

/// relational_learn (blocks world, α 0.5, p_min 1e-10, p_min^NID 1e-11): the
/// reference's final score is −108.317 (learn.log); our rules score higher and
/// say the same (puton: a held block goes onto X; grab: a clear block on
/// something is picked up; grab on a non-clear block: noise).
#[test]
fn relational_learn_beats_the_reference() {
    let (mut v, d) = blocks_demo();
    let p = ScoreParams::libprada_demo();
    let r = learn(&v, &d, &LearnConfig::classic(p.clone())).unwrap();
    println!("{}\n{:?}", show(&v, &r.rules), r.parts);
    assert!(r.parts.score > -108.317);
    assert!(uses(&v, &r.rules, "puton", "inhand", true));
    assert!(uses(&v, &r.rules, "grab", "clear", true));
    // The reference's learned_rules.dat, re-scored by our engine.
    let reference = RuleSet {
        rules: vec![
            rule(
                &mut v,
                "puton(X)",
                "inhand(Y)",
                &[(0.71, "on(Y X) upright(Y) -inhand(Y)")],
                0.29,
            ),
            rule(
                &mut v,
                "grab(X)",
                "on(X Y) clear(X)",
                &[(0.79, "inhand(X) -on(X Y) -upright(X)")],
                0.21,
            ),
            rule(&mut v, "grab(X)", "-clear(X)", &[], 1.0),
        ],
        ..Default::default()
    };
    let theirs = score_rules(&v, &d, &reference, &p);
    println!("reference rules re-scored: {theirs:?}");
    assert!(r.parts.score >= theirs.score);
}

fn chain_data(n: usize, seed: u64) -> (Chain, relkin_engine::ExperienceSet) {
    let c = Chain::new(false);
    let d = c.generate(n, seed);
    (c, d)
}

#[test]
fn identical_output_for_identical_seed_whatever_the_thread_count() {
    let (c, d) = chain_data(200, 3);
    let mut cfg = LearnConfig::classic(ScoreParams::paper_ts());
    cfg.seed = 42;
    cfg.restarts = 3;
    cfg.threads = Some(1);
    let a = learn(&c.vocab, &d, &cfg).unwrap();
    cfg.threads = Some(2);
    let b = learn(&c.vocab, &d, &cfg).unwrap();
    cfg.threads = None;
    let e = learn(&c.vocab, &d, &cfg).unwrap();
    assert_eq!(a.rules, b.rules);
    assert_eq!(a.rules, e.rules);
    assert_eq!(a.parts, b.parts);
    assert_eq!(a.rounds, b.rounds);
    cfg.seed = 43;
    let f = learn(&c.vocab, &d, &cfg).unwrap();
    assert!(
        f.rules != a.rules || f.rounds != a.rounds,
        "a different seed takes a different path"
    );
}

#[test]
fn limits_stop_reasons_and_round_log() {
    let (c, d) = chain_data(150, 5);
    let mut cfg = LearnConfig::classic(ScoreParams::paper_pasula());
    cfg.max_rounds = Some(7);
    let buf: Arc<Mutex<Vec<u8>>> = Arc::new(Mutex::new(Vec::new()));
    cfg.log = Some(RoundLog::new(
        relkin_rules::LogFormat::Csv,
        relkin_rules::LogTarget::Writer(buf.clone()),
    ));
    let r = learn(&c.vocab, &d, &cfg).unwrap();
    assert_eq!(r.stop_reason, StopReason::RoundLimit);
    assert!(r.per_action.iter().all(|a| a.rounds <= 7));
    let text = String::from_utf8(buf.lock().unwrap().clone()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with("action,restart,round,operator"));
    assert_eq!(
        lines.len() - 1,
        r.per_action.iter().map(|a| a.rounds).sum::<usize>()
    );
    cfg.max_rounds = None;
    cfg.time_limit = Some(std::time::Duration::ZERO);
    cfg.log = None;
    let r = learn(&c.vocab, &d, &cfg).unwrap();
    assert_eq!(r.stop_reason, StopReason::TimeLimit);
    assert_eq!(r.rounds, 0);
    cfg.time_limit = None;
    let path = std::env::temp_dir().join(format!("relkin-rounds-{}.jsonl", std::process::id()));
    cfg.log = Some(RoundLog::file(&path));
    let r = learn(&c.vocab, &d, &cfg).unwrap();
    assert_eq!(r.stop_reason, StopReason::LocalOptimum);
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().count(), r.rounds);
    assert!(
        text.lines()
            .all(|l| l.starts_with("{\"action\":") && l.contains("\"score\":"))
    );
    let _ = std::fs::remove_file(&path);
}

#[test]
fn pzk_strategy_is_a_local_optimum_too() {
    let (v, d) = ts_demo();
    let mut cfg = LearnConfig::classic(ScoreParams::paper_ts());
    cfg.strategy = Strategy::Pzk;
    let r = learn(&v, &d, &cfg).unwrap();
    assert_eq!(r.stop_reason, StopReason::LocalOptimum);
    assert!(r.parts.score >= -9.03720 - 1e-4, "{:?}", r.parts);
    assert!(uses(&v, &r.rules, "push_forward", "rev", false));
}

/// The reference's search (its operator weights, one run) gets stuck
/// (docs/lab-notes.md §2.4, §3.3): our search with 4 parallel restarts scores higher in
/// most cases and by far in total (the TS runs, where the reference explains
/// discoveries as noise); warm-starting our operators (MergeRules,
/// exhaustive DropLiterals) from the reference's optimum never loses.
#[test]
fn improved_search_beats_the_reference_search() {
    let mut gains = Vec::new();
    for (seed, n) in [(1u64, 400usize), (2, 300), (7, 600)] {
        let (c, d) = chain_data(n, seed);
        for score in [ScoreParams::paper_ts(), ScoreParams::paper_pasula()] {
            let reference = learn(&c.vocab, &d, &LearnConfig::reference(score.clone())).unwrap();
            let ours = learn_from_rules(
                &c.vocab,
                &d,
                &LearnConfig::classic(score.clone()),
                &reference.rules,
            )
            .unwrap();
            assert!(ours.parts.score >= reference.parts.score - 1e-9);
            let mut cfg = LearnConfig::classic(score.clone());
            cfg.restarts = 4;
            let restarts = learn(&c.vocab, &d, &cfg).unwrap();
            println!(
                "seed {seed} n {n}: reference {:.4} ({} rules), ours from it {:.4} ({} rules), ours 4 restarts {:.4}",
                reference.parts.score,
                reference.rules.rules.len(),
                ours.parts.score,
                ours.rules.rules.len(),
                restarts.parts.score
            );
            gains.push(restarts.parts.score - reference.parts.score);
        }
    }
    // Not every single case (restarts are random), but clearly overall.
    assert!(gains.iter().sum::<f64>() > 10.0, "{gains:?}");
    assert!(
        gains.iter().filter(|&&g| g > 1e-6).count() >= 3,
        "{gains:?}"
    );
}

/// Incremental updates re-learn only the actions with new data and score at
/// least as well as batch learning on the same data (several seeds, both
/// scores); from-scratch updates equal batch learning.
#[test]
fn incremental_versus_batch() {
    for (seed, score) in [
        (11, ScoreParams::paper_ts()),
        (12, ScoreParams::paper_ts()),
        (13, ScoreParams::paper_ts()),
        (14, ScoreParams::paper_pasula()),
        (15, ScoreParams::paper_pasula()),
    ] {
        let (c, d) = chain_data(300, seed);
        let cfg = LearnConfig::classic(score.clone());
        let mut model = Model::new(cfg.clone());
        let cuts = [0, 100, 200, 290, 300];
        for w in cuts.windows(2) {
            // The data so far (the generator's sets are nested).
            let so_far = c.generate(w[1], seed);
            assert!((0..w[1]).all(|i| so_far.get(i).action == d.get(i).action));
            let before = model.rules().clone();
            let rep = model.update(&c.vocab, &so_far, w[0]..w[1]).unwrap();
            let acts: std::collections::BTreeSet<_> =
                (w[0]..w[1]).map(|i| d.get(i).action.symbol).collect();
            assert_eq!(rep.relearned, acts.iter().copied().collect::<Vec<_>>());
            for (a, _) in c.vocab.symbols().filter(|(a, _)| !acts.contains(a)) {
                let old: Vec<_> = before.rules_for(a).map(|(_, r)| r.clone()).collect();
                let new: Vec<_> = model.rules().rules_for(a).map(|(_, r)| r.clone()).collect();
                assert_eq!(old, new, "untouched action re-learned");
            }
            // At every stage, at least batch learning on the data so far.
            let inc = score_rules(&c.vocab, &so_far, model.rules(), &score);
            let batch = learn(&c.vocab, &so_far, &cfg).unwrap();
            assert!(
                inc.score >= batch.parts.score - 1e-9 * batch.parts.score.abs(),
                "seed {seed}, {} experiences: incremental {} < batch {}",
                w[1],
                inc.score,
                batch.parts.score
            );
        }
        let inc = score_rules(&c.vocab, &d, model.rules(), &score);
        let batch = learn(&c.vocab, &d, &cfg).unwrap();
        println!(
            "seed {seed}: incremental {:.5} batch {:.5}",
            inc.score, batch.parts.score
        );
        assert!((inc.score - model.parts().score).abs() < 1e-6 * inc.score.abs().max(1.0));
        // From-scratch updates equal batch learning.
        let mut scratch = Model::new(cfg.clone()).with_mode(UpdateMode::FromScratch);
        scratch.update(&c.vocab, &d, 0..300).unwrap();
        assert!(
            (score_rules(&c.vocab, &d, scratch.rules(), &score).score - batch.parts.score).abs()
                < 1e-6
        );
        assert!(
            inc.score >= batch.parts.score - 1e-9 * batch.parts.score.abs(),
            "seed {seed}: incremental {} < batch {}",
            inc.score,
            batch.parts.score
        );
    }
}

#[test]
fn model_explains_predicts_and_values() {
    let (v, d) = ts_demo();
    let mut m = Model::new(LearnConfig::classic(ScoreParams::paper_ts()));
    m.update(&v, &d, 0..d.len()).unwrap();
    for i in 0..d.len() {
        let ex = m.explain(&v, &d, i);
        let r = ex.rule.expect("explained by a rule");
        let o = ex.outcome.expect("a non-noise outcome reproduces s'");
        let e = d.get(i);
        let pred = m.predict(&v, d.pre(i), &e.action);
        assert_eq!(pred.rule, Some(r));
        let post: Vec<_> = d
            .post(i)
            .facts()
            .filter(|f| v.is_primitive(f.atom.symbol))
            .collect();
        assert_eq!(
            pred.outcomes[o].1, post,
            "predicted successor of the explaining outcome"
        );
        let total: f64 = pred.outcomes.iter().map(|x| x.0).sum::<f64>() + pred.noise;
        assert!((total - 1.0).abs() < 1e-9);
    }
    // push_forward(33) on the unexplored chain: the discovery rule, value ≈ +1;
    // on the explored one: no change, value −0.01.
    let v1 = m.value(&v, d.pre(1), &d.get(1).action);
    let v3 = m.value(&v, d.pre(3), &d.get(3).action);
    assert!(
        (v1 - 1.0).abs() < 1e-3 && (v3 + 0.01).abs() < 1e-3,
        "{v1} {v3}"
    );
    let m2 = m.clone().with_value_reading(ValueReading::PlainMean);
    assert!((m2.value(&v, d.pre(1), &d.get(1).action) - 1.0).abs() < 1e-12);
    // Per-outcome mean rewards are stored in the rules.
    assert!(
        m.rules()
            .rules
            .iter()
            .all(|r| r.outcomes.iter().all(|o| o.reward.is_some()))
    );
}

// --- PPDDL ------------------------------------------------------------------

#[derive(Debug, Clone, PartialEq)]
enum Sx {
    Atom(String),
    List(Vec<Sx>),
}

fn parse_sx(text: &str) -> Vec<Sx> {
    let mut stack: Vec<Vec<Sx>> = vec![Vec::new()];
    let mut tok = String::new();
    let flush = |tok: &mut String, stack: &mut Vec<Vec<Sx>>| {
        if !tok.is_empty() {
            stack
                .last_mut()
                .unwrap()
                .push(Sx::Atom(std::mem::take(tok)));
        }
    };
    for line in text.lines() {
        let line = line.split(';').next().unwrap();
        for ch in line.chars() {
            match ch {
                '(' => {
                    flush(&mut tok, &mut stack);
                    stack.push(Vec::new());
                }
                ')' => {
                    flush(&mut tok, &mut stack);
                    let l = stack.pop().expect("balanced");
                    stack.last_mut().expect("balanced").push(Sx::List(l));
                }
                c if c.is_whitespace() => flush(&mut tok, &mut stack),
                c => tok.push(c),
            }
        }
        flush(&mut tok, &mut stack);
    }
    assert_eq!(stack.len(), 1, "unbalanced parentheses");
    stack.pop().unwrap()
}

fn atom(s: &Sx) -> &str {
    match s {
        Sx::Atom(a) => a,
        _ => panic!("not an atom: {s:?}"),
    }
}

fn list(s: &Sx) -> &[Sx] {
    match s {
        Sx::List(l) => l,
        _ => panic!("not a list: {s:?}"),
    }
}

#[test]
fn ppddl_export_parses_back() {
    let (v, d) = blocks_demo();
    let r = learn(&v, &d, &LearnConfig::classic(ScoreParams::libprada_demo())).unwrap();
    let text = to_ppddl(&v, &r.rules);
    let top = parse_sx(&text);
    assert_eq!(top.len(), 1);
    let dom = list(&top[0]);
    assert_eq!(atom(&dom[0]), "define");
    assert_eq!(
        list(&dom[1]).iter().map(atom).collect::<Vec<_>>(),
        ["domain", "relkin"]
    );
    let preds: Vec<String> = dom
        .iter()
        .filter_map(|s| match s {
            Sx::List(l) if l.first() == Some(&Sx::Atom(":predicates".into())) => Some(
                l[1..]
                    .iter()
                    .map(|p| atom(&list(p)[0]).to_string())
                    .collect::<Vec<_>>(),
            ),
            _ => None,
        })
        .flatten()
        .collect();
    let actions: Vec<&[Sx]> = dom
        .iter()
        .filter_map(|s| match s {
            Sx::List(l) if l.first() == Some(&Sx::Atom(":action".into())) => Some(&l[..]),
            _ => None,
        })
        .collect();
    let defaults = actions
        .iter()
        .filter(|a| atom(&a[1]).ends_with("__default"))
        .count();
    assert_eq!(actions.len() - defaults, r.rules.rules.len());
    assert_eq!(defaults, 2, "grab and puton");
    for a in &actions {
        let params: Vec<&str> = list(&a[3]).iter().map(atom).collect();
        let mut i = 4;
        while i < a.len() {
            let key = atom(&a[i]);
            let body = &a[i + 1];
            // Every predicate used is declared; every variable is a parameter.
            fn walk<'a>(s: &'a Sx, out: &mut Vec<&'a [Sx]>) {
                if let Sx::List(l) = s {
                    out.push(l);
                    l.iter().for_each(|x| walk(x, out));
                }
            }
            let mut all = Vec::new();
            walk(body, &mut all);
            for l in &all {
                let Some(Sx::Atom(h)) = l.first() else {
                    continue;
                };
                if [
                    "and",
                    "not",
                    "=",
                    "probabilistic",
                    "increase",
                    "decrease",
                    "assign",
                ]
                .contains(&h.as_str())
                {
                    continue;
                }
                assert!(preds.contains(h), "undeclared {h}");
                for x in &l[1..] {
                    assert!(params.contains(&atom(x)), "unbound {x:?}");
                }
            }
            if key == ":effect"
                && let Sx::List(l) = body
                && l.first() == Some(&Sx::Atom("probabilistic".into()))
            {
                let total: f64 = l[1..]
                    .iter()
                    .step_by(2)
                    .map(|p| atom(p).parse::<f64>().unwrap())
                    .sum();
                assert!(total <= 1.0 + 1e-9 && total > 0.0, "probabilities {total}");
            }
            i += 2;
        }
    }
}

#[test]
fn bad_input_gives_typed_errors_not_panics() {
    let (v, mut d) = ts_demo();
    let mut cfg = LearnConfig::classic(ScoreParams::paper_ts());
    cfg.score.p_min = 2.0;
    assert!(matches!(learn(&v, &d, &cfg), Err(LearnError::Params(_))));
    cfg.score.p_min = 1e-7;
    cfg.score.alpha = f64::NAN;
    assert!(matches!(learn(&v, &d, &cfg), Err(LearnError::Params(_))));
    cfg.score.alpha = 1e-5;
    cfg.threads = Some(0);
    assert!(matches!(learn(&v, &d, &cfg), Err(LearnError::Params(_))));
    cfg.threads = None;
    d.get_mut(0).weight = f64::NAN;
    assert!(matches!(learn(&v, &d, &cfg), Err(LearnError::Data(_))));
    d.get_mut(0).weight = 0.0;
    assert!(learn(&v, &d, &cfg).is_ok(), "zero weights are skipped");
    let empty = relkin_engine::ExperienceSet::new();
    let r = learn(&v, &empty, &cfg).unwrap();
    assert!(r.rules.rules.is_empty() && r.parts.score == 0.0);
    // p_min = 0 and p_min^NID = 0 are allowed (scores may be −∞), no panic.
    cfg.score = ScoreParams::pasula(0.1, 0.0);
    let r = learn(&v, &d, &cfg).unwrap();
    assert!(!r.parts.score.is_nan());
    let _ = OperatorWeights::reference();
}
