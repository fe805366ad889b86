//! Property: the score of a candidate computed by decomposition (only the
//! touched rules' terms and the default rule's sums change) equals full
//! rescoring of the resulting rule set from the data, to 1e-9 relative, on
//! random operator sequences.

use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_engine::{Deriver, ExperienceSet, Fact};
use relkin_rules::data::ActionData;
use relkin_rules::eval::Evaluator;
use relkin_rules::operators::{ApproxState, GenCtx, OperatorKind, generate};
use relkin_rules::search::{Cache, score_candidates};
use relkin_rules::state::SearchState;
use relkin_rules::synthetic::chain::Chain;
use relkin_rules::{ScoreKind, ScoreParams, TsParams, Variance, score_rules};

fn only_action(
    v: &relkin_engine::Vocabulary,
    d: &ExperienceSet,
    a: relkin_engine::SymbolId,
) -> ExperienceSet {
    let deriver = Deriver::new(v).unwrap();
    let prim = |s: relkin_engine::StateView| -> Vec<Fact> {
        s.facts()
            .filter(|f| v.is_primitive(f.atom.symbol))
            .collect()
    };
    let mut out = ExperienceSet::new();
    for i in d.with_action(a) {
        let e = d.get(i);
        out.push(
            v,
            &deriver,
            prim(d.pre(i)),
            e.action.clone(),
            prim(d.post(i)),
            e.rewards.iter().copied(),
            e.weight,
        )
        .unwrap();
    }
    out
}

const OPS: [OperatorKind; 12] = [
    OperatorKind::ExplainExperiences,
    OperatorKind::ExplainExperiences,
    OperatorKind::DropLiterals,
    OperatorKind::DropLiteralsApprox,
    OperatorKind::DropReferences,
    OperatorKind::DropRules,
    OperatorKind::AddLiterals,
    OperatorKind::AddReferences,
    OperatorKind::SplitOnLiterals,
    OperatorKind::SplitOnLiteralConjunctions,
    OperatorKind::SplitOnLiteralPartitions,
    OperatorKind::MergeRules,
];

fn check(seed: u64, n: usize, score: ScoreParams, action: usize) -> Result<(), TestCaseError> {
    let chain = Chain::new(seed.is_multiple_of(2));
    let all = chain.generate(n, seed);
    let a = chain.actions[action];
    let d = only_action(&chain.vocab, &all, a);
    let data = ActionData::new(&chain.vocab, &d, a, &d.with_action(a), true, usize::MAX).unwrap();
    let ev = Evaluator::new(&data, &score, false);
    let mut state = SearchState::new(&data, &ev.params, ev.scorer.as_ref(), vec![]);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut approx = ApproxState::default();
    let mut cache = Cache::default();
    let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs()).max(1e-300);
    let mut checked = 0;
    for step in 0..12 {
        let k = if step == 0 {
            OperatorKind::ExplainExperiences
        } else {
            OPS[rng.random_range(0..OPS.len())]
        };
        let cands = {
            let mut g = ChaCha8Rng::seed_from_u64(rng.random());
            let mut ctx = GenCtx {
                data: &data,
                state: &state,
                rng: &mut g,
                explain_only: None,
                approx: &mut approx,
                explain_limit: 0,
            };
            generate(k, &mut ctx)
        };
        let plans = score_candidates(&data, &ev, &state, &cands, &mut cache, false);
        if plans.is_empty() {
            continue;
        }
        // Check a few random candidates, then move to a random one.
        for _ in 0..3 {
            let p = &plans[rng.random_range(0..plans.len())];
            let mut next = state.clone();
            next.apply(&data, &ev.params, ev.scorer.as_ref(), p.clone());
            let full = score_rules(&chain.vocab, &d, &next.rule_set(&data), &score);
            prop_assert!(
                rel(p.score.score, full.score) <= 1e-9,
                "{k:?}: delta {} vs full {}",
                p.score.score,
                full.score
            );
            prop_assert!(rel(next.total.score, full.score) <= 1e-9);
            checked += 1;
        }
        let p = plans[rng.random_range(0..plans.len())].clone();
        state.apply(&data, &ev.params, ev.scorer.as_ref(), p);
    }
    prop_assert!(
        checked >= 3 || data.len() < 5,
        "only {checked} candidates checked"
    );
    eprintln!("checked {checked}, final rules {}", state.rules.len());
    Ok(())
}

fn score_for(kind: u8) -> ScoreParams {
    match kind {
        0 => ScoreParams::paper_pasula(),
        1 => ScoreParams::paper_ts(),
        _ => {
            let mut t = TsParams::new(5.0);
            t.beta_outcome = 2.0;
            t.beta_negrew = 0.5;
            t.variance = Variance::Sample;
            t.weigh_nid_by_no_exp = true;
            ScoreParams::pasula(0.1, 1e-4)
                .with_p_min_nid(1e-6)
                .with_kind(ScoreKind::TaskSensitive(t))
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]
    #[test]
    fn delta_scores_equal_full_rescoring(seed in 0u64..10_000, n in 20usize..120, kind in 0u8..3, action in 0usize..6) {
        check(seed, n, score_for(kind), action)?;
    }
}
