//! Every search operator on hand-made experience sets.

mod common;

use common::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use relkin_engine::{Literal, Vocabulary};
use relkin_rules::data::ActionData;
use relkin_rules::eval::{Evaluated, Evaluator, RuleEval, RuleSpec};
use relkin_rules::operators::{ApproxState, Candidate, GenCtx, OperatorKind, generate};
use relkin_rules::search::{Cache, score_candidates};
use relkin_rules::state::SearchState;
use relkin_rules::{ScoreParams, TsParams};
use std::sync::Arc;

const SYMS: &str = "grab 1 action binary\ninc 1 action binary\nblock 1 primitive binary\ninhand 1 primitive binary\n\
on 2 primitive binary\nred 1 primitive binary\nbig 1 primitive binary\nsize 1 primitive integers\n";

/// grab: a red block on something is picked up; a non-red block is not (it
/// is glued); big is noise. inc: size goes up by one.
const DATA: &str = "\
block(a) block(b) on(a b) red(a) big(a) size(a)=1\ngrab(a)\nblock(a) block(b) inhand(a) red(a) big(a) size(a)=1\n1\n\
block(a) block(b) on(a b) red(a) size(a)=2\ngrab(a)\nblock(a) block(b) inhand(a) red(a) size(a)=2\n1\n\
block(c) block(b) on(c b) big(c) size(c)=1\ngrab(c)\nblock(c) block(b) on(c b) big(c) size(c)=1\n-1\n\
block(c) block(b) on(c b) size(c)=3\ngrab(c)\nblock(c) block(b) on(c b) size(c)=3\n-1\n\
block(a) size(a)=1\ninc(a)\nblock(a) size(a)=2\n0\n\
block(a) size(a)=2\ninc(a)\nblock(a) size(a)=3\n0\n\
block(a) red(a) size(a)=1\ninc(a)\nblock(a) red(a) size(a)=2\n0\n";

struct Fix {
    v: Vocabulary,
    d: relkin_engine::ExperienceSet,
}

fn fix() -> Fix {
    let (v, d) = world(SYMS, DATA);
    Fix { v, d }
}

fn data<'a>(f: &'a Fix, action: &str) -> ActionData<'a> {
    let a = f.v.lookup(action).unwrap();
    ActionData::new(&f.v, &f.d, a, &f.d.with_action(a), true, usize::MAX).unwrap()
}

fn params() -> ScoreParams {
    ScoreParams::pasula(0.01, 1e-7)
}

fn eval(ev: &Evaluator, action: relkin_engine::Atom, context: Vec<Literal>) -> Arc<RuleEval> {
    match ev.evaluate(&RuleSpec::scratch(action, context).expect("admissible")) {
        Evaluated::Rule(e) => e,
        other => panic!("rule covers nothing: {other:?}"),
    }
}

fn candidates(d: &ActionData, state: &SearchState, k: OperatorKind) -> Vec<Candidate> {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut approx = ApproxState::default();
    let mut ctx = GenCtx {
        data: d,
        state,
        rng: &mut rng,
        explain_only: None,
        approx: &mut approx,
        explain_limit: 0,
    };
    generate(k, &mut ctx)
}

fn contexts(cands: &[Candidate]) -> Vec<Vec<Vec<Literal>>> {
    cands
        .iter()
        .map(|c| c.add.iter().map(|s| s.key.context.clone()).collect())
        .collect()
}

fn best(
    d: &ActionData,
    ev: &Evaluator,
    s: &SearchState,
    cands: &[Candidate],
) -> Option<relkin_rules::state::Plan> {
    let mut cache = Cache::default();
    let plans = score_candidates(d, ev, s, cands, &mut cache, false);
    plans
        .into_iter()
        .fold(None, |b: Option<relkin_rules::state::Plan>, p| match b {
            Some(b) if b.score.score >= p.score.score => Some(b),
            _ => Some(p),
        })
}

#[test]
fn explain_experiences_builds_overfitted_rules_with_deictic_references() {
    let f = fix();
    let c_on = lits(&f.v, "on(X Y)");
    let c_negin = lits(&f.v, "-inhand(X)");
    let d = data(&f, "grab");
    let ev = Evaluator::new(&d, &params(), false);
    let s = SearchState::new(&d, &ev.params, ev.scorer.as_ref(), vec![]);
    let cands = candidates(&d, &s, OperatorKind::ExplainExperiences);
    assert_eq!(cands.len(), 4, "one per distinct unexplained experience");
    let first = &cands[0].add[0].key.context;
    assert!(
        first.contains(&c_on[0]),
        "the changed object b is a deictic reference: {first:?}"
    );
    // `-inhand(X)` holds in every pre-state of the action, so it cannot
    // discriminate anything and is deliberately left out; negations that do
    // discriminate (here `-red(X)` / `-big(X)` where they hold) stay.
    assert!(
        !first.contains(&c_negin[0]),
        "negations true in every pre-state are left out: {first:?}"
    );
    let negated: Vec<&Literal> = cands
        .iter()
        .flat_map(|c| c.add[0].key.context.iter())
        .filter(|l| l.is_negated_pred())
        .collect();
    assert!(
        !negated.is_empty(),
        "discriminating negated literals over the objects are included"
    );
    assert!(cands[0].must_cover.is_some());
    let p = best(&d, &ev, &s, &cands).unwrap();
    assert!(p.score.score > s.total.score);
}

#[test]
fn drop_literals_exhaustive_and_approximative() {
    let f = fix();
    let c = lits(&f.v, "on(X Y) red(X) big(X)");
    let d = data(&f, "grab");
    let ev = Evaluator::new(&d, &params(), false);
    let r = eval(&ev, pattern(&f.v, "grab"), c.clone());
    let s = SearchState::new(&d, &ev.params, ev.scorer.as_ref(), vec![r]);
    let cands = candidates(&d, &s, OperatorKind::DropLiterals);
    assert_eq!(cands.len(), 3);
    assert!(cands.iter().all(|c| c.reject_ambiguous));
    // Dropping big(X) generalises to both red experiences and improves.
    let p = best(&d, &ev, &s, &cands).unwrap();
    assert!(p.score.score > s.total.score);
    assert_eq!(p.add[0].covered.len(), 2);
    assert!(!p.add[0].rule.context.iter().any(|l| l == &c[2]));
    let approx = candidates(&d, &s, OperatorKind::DropLiteralsApprox);
    assert!(!approx.is_empty() && approx.len() <= 3);
}

#[test]
fn drop_references_and_drop_rules() {
    let f = fix();
    let c = lits(&f.v, "on(X Y) block(Y) red(X)");
    let d = data(&f, "grab");
    let ev = Evaluator::new(&d, &params(), false);
    let r = eval(&ev, pattern(&f.v, "grab"), c);
    let s = SearchState::new(&d, &ev.params, ev.scorer.as_ref(), vec![r]);
    let cands = candidates(&d, &s, OperatorKind::DropReferences);
    assert_eq!(contexts(&cands), vec![vec![lits(&f.v, "red(X)")]]);
    let cands = candidates(&d, &s, OperatorKind::DropRules);
    assert_eq!(cands.len(), 1);
    let p = best(&d, &ev, &s, &cands).unwrap();
    assert_eq!(p.remove.len(), 1);
    assert!(
        p.score.score < s.total.score,
        "the rule explains two changes"
    );
}

#[test]
fn add_literals_prunes_useless_literals_and_finds_red() {
    let f = fix();
    let red = lits(&f.v, "red(X)");
    let block = lits(&f.v, "block(X) -block(X)");
    let d = data(&f, "grab");
    let ev = Evaluator::new(&d, &params(), false);
    let r = eval(&ev, pattern(&f.v, "grab"), vec![]);
    let s = SearchState::new(&d, &ev.params, ev.scorer.as_ref(), vec![r]);
    let cands = candidates(&d, &s, OperatorKind::AddLiterals);
    let all: Vec<Literal> = cands
        .iter()
        .map(|c| c.add[0].key.context[0].clone())
        .collect();
    assert!(all.contains(&red[0]));
    assert!(
        !all.contains(&block[0]) && !all.contains(&block[1]),
        "block(X) holds everywhere: pruned"
    );
    let p = best(&d, &ev, &s, &cands).unwrap();
    assert!(p.score.score > s.total.score);
}

#[test]
fn add_references_binds_a_fresh_variable() {
    let f = fix();
    let on = lits(&f.v, "on(X Y)");
    let d = data(&f, "grab");
    let ev = Evaluator::new(&d, &params(), false);
    let r = eval(&ev, pattern(&f.v, "grab"), lits(&f.v, "red(X)"));
    let s = SearchState::new(&d, &ev.params, ev.scorer.as_ref(), vec![r]);
    let cands = candidates(&d, &s, OperatorKind::AddReferences);
    assert!(cands.iter().any(|c| c.add[0].key.context.contains(&on[0])));
    // With Y bound, the outcome can mention -on(X Y): a large improvement.
    let p = best(&d, &ev, &s, &cands).unwrap();
    assert!(p.score.score > s.total.score + 10.0);
}

#[test]
fn split_on_literals_and_on_conjunctions() {
    let f = fix();
    let (red, nred) = (lits(&f.v, "red(X)"), lits(&f.v, "-red(X)"));
    let d = data(&f, "grab");
    let ev = Evaluator::new(&d, &params(), false);
    let r = eval(&ev, pattern(&f.v, "grab"), lits(&f.v, "on(X Y)"));
    let s = SearchState::new(&d, &ev.params, ev.scorer.as_ref(), vec![r]);
    let cands = candidates(&d, &s, OperatorKind::SplitOnLiterals);
    let split = cands
        .iter()
        .find(|c| c.add.len() == 2 && c.add[0].key.context.contains(&red[0]))
        .expect("split on red");
    assert!(split.add[1].key.context.contains(&nred[0]));
    let p = best(&d, &ev, &s, &cands).unwrap();
    assert_eq!(p.add.len(), 2);
    assert!(p.score.score > s.total.score);
    let conj = candidates(&d, &s, OperatorKind::SplitOnLiteralConjunctions);
    assert!(!conj.is_empty());
    assert!(conj.iter().all(|c| c.add.len() == 3));
    let p = best(&d, &ev, &s, &conj).unwrap();
    assert!(p.add.len() >= 2);
}

#[test]
fn abstract_equality_operators_produce_offsets() {
    let f = fix();
    let d = data(&f, "inc");
    let ev = Evaluator::new(&d, &params(), false);
    let r = eval(&ev, pattern(&f.v, "inc"), lits(&f.v, "block(X)"));
    let s = SearchState::new(&d, &ev.params, ev.scorer.as_ref(), vec![r]);
    let cands = candidates(&d, &s, OperatorKind::AddAbstractEquality);
    assert_eq!(cands.len(), 1);
    let p = best(&d, &ev, &s, &cands).unwrap();
    let o = &p.add[0].rule.outcomes;
    assert_eq!(
        o.len(),
        1,
        "one offset outcome instead of one per value: {o:?}"
    );
    assert!(matches!(o[0].literals[0], Literal::Offset { .. }));
    assert!(p.score.score > s.total.score);
    // AbstractEquality: size(X)=1 with outcome size(X)=2 becomes size(X)=? / +1.
    let r = eval(&ev, pattern(&f.v, "inc"), lits(&f.v, "block(X) size(X)=1"));
    let s = SearchState::new(&d, &ev.params, ev.scorer.as_ref(), vec![r]);
    let cands = candidates(&d, &s, OperatorKind::AbstractEquality);
    assert_eq!(cands.len(), 1);
    assert!(
        cands[0].add[0]
            .key
            .context
            .iter()
            .any(|l| matches!(l, Literal::AnyValue { .. }))
    );
    let p = best(&d, &ev, &s, &cands).unwrap();
    assert!(p.score.score > s.total.score);
}

#[test]
fn numeric_split_generalise_range_interval_operators() {
    let f = fix();
    let d = data(&f, "inc");
    let ev = Evaluator::new(&d, &params(), false);
    let r = eval(&ev, pattern(&f.v, "inc"), lits(&f.v, "block(X)"));
    let s = SearchState::new(&d, &ev.params, ev.scorer.as_ref(), vec![r]);
    let eq = candidates(&d, &s, OperatorKind::SplitOnEqualities);
    assert_eq!(eq.len(), 1);
    assert_eq!(
        eq[0].add.len(),
        3,
        "one rule per observed size value 1, 2, 3"
    );
    let ineq = candidates(&d, &s, OperatorKind::SplitOnInequalities);
    assert_eq!(ineq.len(), 3);
    assert!(ineq.iter().all(|c| c.add.len() == 2));
    let r = eval(&ev, pattern(&f.v, "inc"), lits(&f.v, "block(X) size(X)=1"));
    let s = SearchState::new(&d, &ev.params, ev.scorer.as_ref(), vec![r]);
    assert_eq!(
        candidates(&d, &s, OperatorKind::GeneralizeEquality).len(),
        2
    );
    assert_eq!(candidates(&d, &s, OperatorKind::ChangeRange).len(), 2);
    let le = vec![Literal::Cmp {
        atom: lits(&f.v, "size(X)=3")[0].atom().unwrap().clone(),
        cmp: relkin_engine::Cmp::Le,
        value: relkin_engine::Value(3.0),
    }];
    let mut c = lits(&f.v, "block(X)");
    c.extend(le);
    let r = eval(&ev, pattern(&f.v, "inc"), c);
    let s = SearchState::new(&d, &ev.params, ev.scorer.as_ref(), vec![r]);
    assert_eq!(
        candidates(&d, &s, OperatorKind::MakeInterval).len(),
        2,
        "size >= 1 and size >= 2"
    );
}

#[test]
fn merge_rules_removes_a_useless_split() {
    let f = fix();
    let d = data(&f, "grab");
    let ts = params().with_kind(relkin_rules::ScoreKind::TaskSensitive(TsParams::new(1.0)));
    let ev = Evaluator::new(&d, &ts, false);
    // Among the non-red experiences, big/-big is a useless split.
    let a = eval(&ev, pattern(&f.v, "grab"), lits(&f.v, "-red(X) big(X)"));
    let b = eval(&ev, pattern(&f.v, "grab"), lits(&f.v, "-red(X) -big(X)"));
    let s = SearchState::new(&d, &ev.params, ev.scorer.as_ref(), vec![a, b]);
    let cands = candidates(&d, &s, OperatorKind::MergeRules);
    assert_eq!(contexts(&cands), vec![vec![lits(&f.v, "-red(X)")]]);
    let p = best(&d, &ev, &s, &cands).unwrap();
    assert_eq!(p.remove.len(), 2);
    assert!(p.score.score > s.total.score);
}

/// `turn(X)`: turning a key that is not yet open opens it (ρ = +1, `nd`
/// times); turning it again changes nothing (ρ = −0.1, but `open(X)` already
/// holds, so the discovery outcome covers it too; `nr` times); turning
/// anything else changes nothing (`nn` times).
const KEYS_SYMS: &str = "turn 1 action binary\nkey 1 primitive binary\nopen 1 primitive binary\n\
red 1 primitive binary\n";

fn keys_data(nd: usize, nr: usize, nn: usize) -> String {
    let mut s = String::new();
    for i in 0..nd {
        s += &format!("key(k{i})\nturn(k{i})\nkey(k{i}) open(k{i})\n1\n");
    }
    for i in 0..nr {
        s += &format!("key(k{i}) open(k{i})\nturn(k{i})\nkey(k{i}) open(k{i})\n-0.1\n");
    }
    for i in 0..nn {
        let red = if i % 2 == 0 { "red(b) " } else { "" };
        s += &format!("{red}key(k)\nturn(b)\n{red}key(k)\n-0.1\n");
    }
    s
}

#[test]
fn split_on_partitions_escapes_the_lumped_local_optimum() {
    let (v, dset) = world(KEYS_SYMS, &keys_data(1, 2, 8));
    let f = Fix { v, d: dset };
    let d = data(&f, "turn");
    let ts = ScoreParams::pasula(1e-5, 1e-7)
        .with_kind(relkin_rules::ScoreKind::TaskSensitive(TsParams::new(30.0)));
    let ev = Evaluator::new(&d, &ts, false);
    let lumped = eval(&ev, pattern(&f.v, "turn"), Vec::new());
    let s = SearchState::new(&d, &ev.params, ev.scorer.as_ref(), vec![lumped]);
    // Neither two-way split nor REF's conjunction split improves on the
    // rule that lumps the discoveries with the repeats and the no-ops.
    for k in [
        OperatorKind::SplitOnLiterals,
        OperatorKind::SplitOnLiteralConjunctions,
        OperatorKind::AddLiterals,
    ] {
        let cands = candidates(&d, &s, k);
        if let Some(p) = best(&d, &ev, &s, &cands) {
            assert!(
                p.score.score <= s.total.score,
                "{k}: {} > {}",
                p.score.score,
                s.total.score
            );
        }
    }
    // The three-way partition does, and it is the one that separates the
    // discovery from the repeat.
    let cands = candidates(&d, &s, OperatorKind::SplitOnLiteralPartitions);
    assert!(cands.iter().all(|c| c.add.len() == 3));
    let p = best(&d, &ev, &s, &cands).expect("candidates");
    assert!(p.score.score > s.total.score + 1.0, "{}", p.score.score);
    let mut got: Vec<Vec<Literal>> = cands
        .iter()
        .find(|c| {
            c.add
                .iter()
                .any(|r| r.key.context == lits(&f.v, "key(X) -open(X)"))
        })
        .expect("the key/open partition")
        .add
        .iter()
        .map(|r| r.key.context.clone())
        .collect();
    got.sort();
    let mut want = vec![
        lits(&f.v, "-key(X)"),
        lits(&f.v, "key(X) open(X)"),
        lits(&f.v, "key(X) -open(X)"),
    ];
    want.sort();
    assert_eq!(got, want);
    // Rules without a mixed outcome are not partitioned: the no-op rule, and
    // the rule of the repeats alone.
    for c in ["-key(X)", "key(X) open(X)"] {
        let r = eval(&ev, pattern(&f.v, "turn"), lits(&f.v, c));
        let s = SearchState::new(&d, &ev.params, ev.scorer.as_ref(), vec![r]);
        let cands = candidates(&d, &s, OperatorKind::SplitOnLiteralPartitions);
        assert!(cands.is_empty(), "{c}: {}", cands.len());
    }
}
