//! Semantics: covering, the default rule, outcome coverage, probabilities,
//! score parity on hand-computed fixtures, compression invariance.

mod common;

use common::*;
use relkin_engine::{Fact, GroundAtom, State};
use relkin_rules::bits::Bits;
use relkin_rules::outcomes::{self, Sample, fit};
use relkin_rules::score::default_probabilities;
use relkin_rules::{DefaultRule, Outcome, Rule, RuleSet, ScoreParams, cover, score_rules};

const SYMS: &str = "puton 1 action binary\ngrab 1 action binary\nblock 1 primitive binary\ninhand 1 primitive binary\non 2 primitive binary\nred 1 primitive binary\n";

fn rs(rules: Vec<Rule>) -> RuleSet {
    RuleSet {
        rules,
        ..Default::default()
    }
}

#[test]
fn guide_example_unique_covering() {
    let mut v = read_symbols(SYMS);
    let r = Rule {
        context: ctx(&mut v, "block(X) inhand(Y)"),
        ..Rule::empty(pattern(&v, "puton"))
    };
    let set = rs(vec![r]);
    let a = v.intern_object("a");
    let puton_a = GroundAtom::new(v.lookup("puton").unwrap(), [a]);
    let state = |v: &mut relkin_engine::Vocabulary, s: &str| State::new(parse_facts(v, s)).unwrap();
    let s1 = state(&mut v, "block(a) inhand(b)");
    let c = cover(&v, &set, s1.view(), &puton_a);
    assert_eq!(c.covering, vec![(0, 1)]);
    assert_eq!(c.explained_by, Some(0));
    let s2 = state(&mut v, "block(a)");
    let c = cover(&v, &set, s2.view(), &puton_a);
    assert!(c.covering.is_empty());
    assert_eq!(c.explained_by, None);
    let s3 = state(&mut v, "block(a) inhand(b) inhand(c)");
    let c = cover(&v, &set, s3.view(), &puton_a);
    assert_eq!(
        c.covering,
        vec![(0, 2)],
        "two substitutions: covered, but not uniquely"
    );
    assert_eq!(c.explained_by, None);
    // A dref may not bind an action argument: with inhand(a) only, Y cannot be a.
    let s4 = state(&mut v, "block(a) inhand(a)");
    assert_eq!(cover(&v, &set, s4.view(), &puton_a).explained_by, None);
    let s5 = state(&mut v, "block(a) inhand(a) inhand(b)");
    assert_eq!(cover(&v, &set, s5.view(), &puton_a).explained_by, Some(0));
}

#[test]
fn two_drefs_may_bind_one_object_and_two_covering_rules_give_the_default() {
    let mut v = read_symbols(SYMS);
    let r = Rule {
        context: ctx(&mut v, "on(X Y) on(X Z)"),
        ..Rule::empty(pattern(&v, "grab"))
    };
    let a = v.intern_object("a");
    let grab_a = GroundAtom::new(v.lookup("grab").unwrap(), [a]);
    let s = State::new(parse_facts(&mut v, "on(a b)")).unwrap();
    let set = rs(vec![r.clone()]);
    let c = cover(&v, &set, s.view(), &grab_a);
    assert_eq!(
        c.covering,
        vec![(0, 1)],
        "Y = Z = b is the one substitution"
    );
    assert_eq!(c.explained_by, Some(0));
    let other = Rule {
        context: ctx(&mut v, "on(X Y)"),
        ..Rule::empty(pattern(&v, "grab"))
    };
    let set = rs(vec![r, other]);
    let c = cover(&v, &set, s.view(), &grab_a);
    assert_eq!(c.covering.len(), 2);
    assert_eq!(
        c.explained_by, None,
        "two covering rules: the default rule explains"
    );
}

#[test]
fn default_rule_clipping_and_likelihood() {
    let d = default_probabilities(1.0, 0.0);
    assert!((d.noise - 0.05).abs() < 1e-15 && (d.no_change - 0.95).abs() < 1e-15);
    let d = default_probabilities(0.0, 3.0);
    assert!((d.noise - 0.95).abs() < 1e-15);
    let d = default_probabilities(3.0, 1.0);
    assert!((d.noise - 0.25).abs() < 1e-15);
    assert_eq!(default_probabilities(0.0, 0.0), DefaultRule::default());
    let p = ScoreParams::libprada_demo();
    let d = default_probabilities(3.0, 1.0);
    let ll = p.default_log_likelihood(&d, 3.0, 1.0);
    let want = 3.0 * (0.75f64 * 100.0 * 1e-11).ln() + (0.25f64 * 1e-11).ln();
    assert!((ll - want).abs() < 1e-9 * want.abs());
}

/// Two grab experiences: e0 moves a from b into the hand, e1 changes nothing.
const DATA: &str = "block(a) block(b) on(a b)\ngrab(a)\nblock(a) block(b) inhand(a)\n1\n\
block(a) block(b) on(a b) inhand(a)\ngrab(a)\nblock(a) block(b) on(a b) inhand(a)\n-1\n";

#[test]
fn no_change_is_covered_by_the_empty_and_by_a_reasserting_outcome() {
    let (mut v, d) = world(SYMS, DATA);
    let a = v.intern_object("a");
    let b = v.intern_object("b");
    let delta = relkin_rules::data::delta_of(d.get(1));
    assert!(delta.is_empty());
    let s = Sample {
        pre: d.pre(1),
        post: d.post(1),
        delta: &delta,
        binding: &[a, b],
        weight: 1.0,
    };
    assert!(outcomes::covers(&v, &[], &s));
    let (o1, o2) = (ctx(&mut v, "inhand(X)"), ctx(&mut v, "-on(X Y)"));
    let o3 = ctx(&mut v, "inhand(X) -on(X Y)");
    assert!(outcomes::covers(&v, &o1, &s), "re-asserting inhand(a)");
    assert!(!outcomes::covers(&v, &o2, &s));
    let delta0 = relkin_rules::data::delta_of(d.get(0));
    let s0 = Sample {
        pre: d.pre(0),
        post: d.post(0),
        delta: &delta0,
        binding: &[a, b],
        weight: 1.0,
    };
    assert!(!outcomes::covers(&v, &[], &s0));
    assert!(!outcomes::covers(&v, &o1, &s0), "must mention every change");
    assert!(outcomes::covers(&v, &o3, &s0));
    // Strictly, only the empty outcome explains the no-change experience;
    // the exact change set explains e0, a superset of it does not.
    assert!(outcomes::covers_strictly(&v, &[], &s));
    assert!(
        !outcomes::covers_strictly(&v, &o1, &s),
        "re-assertion is vacuous"
    );
    assert!(outcomes::covers_strictly(&v, &o3, &s0));
    assert!(!outcomes::covers_strictly(&v, &[], &s0));
    let o4 = ctx(&mut v, "inhand(X) -on(X Y) block(Y)");
    assert!(outcomes::covers(&v, &o4, &s0));
    assert!(
        !outcomes::covers_strictly(&v, &o4, &s0),
        "block(b) held before"
    );
    // Score: a rule with both outcomes sums them for the no-change experience.
    let r = Rule {
        context: ctx(&mut v, "on(X Y)"),
        outcomes: vec![
            Outcome {
                literals: ctx(&mut v, "inhand(X) -on(X Y)"),
                probability: 0.5,
                reward: None,
            },
            Outcome {
                literals: vec![],
                probability: 0.3,
                reward: None,
            },
            Outcome {
                literals: ctx(&mut v, "inhand(X)"),
                probability: 0.15,
                reward: None,
            },
        ],
        noise: 0.05,
        ..Rule::empty(pattern(&v, "grab"))
    };
    let p = ScoreParams::pasula(0.1, 1e-3);
    let got = score_rules(&v, &d, &rs(vec![r]), &p);
    // e0: 0.5 + 1e-3·0.05; e1: 0.3 + 0.15 + 1e-3·0.05; penalty 0.1·(1 + 2 + 1).
    let want_ll = (0.5f64 + 5e-5).ln() + (0.45f64 + 5e-5).ln();
    assert!((got.log_likelihood - want_ll).abs() < 1e-12);
    assert!((got.penalty - 0.4).abs() < 1e-12);
    assert!((got.score - (want_ll - 0.4)).abs() < 1e-12);
}

#[test]
fn probabilities_disjoint_counts_and_overlapping_em_kkt() {
    // Disjoint rows: counts.
    let mut r0 = Bits::zeros(5);
    let mut r1 = Bits::zeros(5);
    for i in [0, 1, 2] {
        r0.set(i, true);
    }
    r1.set(3, true);
    let w = [1.0, 1.0, 2.0, 1.0, 3.0];
    let f = fit(&[r0, r1], &w, 1e-7);
    assert!((f.probs[0] - 4.0 / 8.0).abs() < 1e-15);
    assert!((f.probs[1] - 1.0 / 8.0).abs() < 1e-15);
    assert!((f.noise - 3.0 / 8.0).abs() < 1e-15);
    // Overlapping rows: A covers {0,1,2}, B covers {1,2,3}, C covers {3,4}.
    let mk = |ix: &[usize]| {
        let mut b = Bits::zeros(5);
        ix.iter().for_each(|&i| b.set(i, true));
        b
    };
    let rows = [mk(&[0, 1, 2]), mk(&[1, 2, 3]), mk(&[3, 4])];
    let w = [2.0, 1.0, 1.0, 1.0, 1.0];
    let f = fit(&rows, &w, 1e-7);
    let total: f64 = f.probs.iter().sum::<f64>() + f.noise;
    assert!((total - 1.0).abs() < 1e-12);
    // KKT of max Σ w log(Σ_covering p): ∂ℓ/∂p_o = Σ_e w_e C[o][e]/L(e) equals
    // Σ w (the multiplier) where p_o > 0 and is ≤ it where p_o = 0.
    let n: f64 = w.iter().sum();
    let l: Vec<f64> = (0..5)
        .map(|e| {
            rows.iter()
                .zip(&f.probs)
                .filter(|(r, _)| r.get(e))
                .map(|(_, p)| p)
                .sum()
        })
        .collect();
    for (o, row) in rows.iter().enumerate() {
        let g: f64 = (0..5).filter(|&e| row.get(e)).map(|e| w[e] / l[e]).sum();
        if f.probs[o] > 1e-6 {
            assert!(
                (g - n).abs() < 1e-6 * n,
                "gradient {g} vs {n} for outcome {o}"
            );
        } else {
            assert!(g <= n * (1.0 + 1e-6));
        }
    }
}

#[test]
fn score_parity_hand_computed_pasula_and_ts() {
    let (mut v, d) = world(SYMS, DATA);
    // Rule covering e0 only (-inhand(X)), one outcome p = 0.9, noise 0.1.
    let r = Rule {
        context: ctx(&mut v, "on(X Y) -inhand(X)"),
        outcomes: vec![Outcome {
            literals: ctx(&mut v, "inhand(X) -on(X Y)"),
            probability: 0.9,
            reward: None,
        }],
        noise: 0.1,
        ..Rule::empty(pattern(&v, "grab"))
    };
    let grab = v.lookup("grab").unwrap();
    let mut set = rs(vec![r]);
    set.action_defaults.insert(
        grab,
        DefaultRule {
            no_change: 0.8,
            noise: 0.2,
            rewards: (None, None),
        },
    );
    let (alpha, p_min, p_nid) = (1e-3, 1e-4, 1e-6);
    let p = ScoreParams::pasula(alpha, p_min).with_p_min_nid(p_nid);
    let got = score_rules(&v, &d, &set, &p);
    // e0 by the rule: 0.9 + p_min·0.1; e1 (no change) by the default: 0.8·100·p_nid.
    let ll = (0.9 + p_min * 0.1f64).ln() + (0.8 * 100.0 * p_nid).ln();
    let want = ll - alpha * 4.0;
    assert!(
        (got.score - want).abs() < 1e-9 * want.abs(),
        "{} vs {want}",
        got.score
    );
    // TS, β = 2, λ_NID = 3: both E_r and E_0 hold one experience: variance 0.
    let mut ts = relkin_rules::TsParams::new(2.0);
    ts.nid_factor = 3.0;
    let pt = p
        .clone()
        .with_kind(relkin_rules::ScoreKind::TaskSensitive(ts.clone()));
    let got = score_rules(&v, &d, &set, &pt);
    assert!((got.score - want).abs() < 1e-9 * want.abs());
    // Without rules, E_0 = {e0 (change, reward 1), e1 (no change, reward -1)}:
    // Pasula: log(0.2·p_nid) + log(0.8·100·p_nid); variance (population) = 1.
    let only_default = RuleSet {
        rules: vec![],
        ..set.clone()
    };
    let got = score_rules(&v, &d, &only_default, &pt);
    let ll = (0.2 * p_nid).ln() + (0.8 * 100.0 * p_nid).ln();
    let want = ll - 2.0 * 3.0 * 1.0;
    assert!((got.score - want).abs() < 1e-9 * want.abs());
    assert!((got.variance - 6.0).abs() < 1e-12);
    // weigh_nid_by_no_exp multiplies by n(E_0) = 2; sample variance = 2.
    ts.weigh_nid_by_no_exp = true;
    ts.variance = relkin_rules::Variance::Sample;
    let pt2 = p
        .clone()
        .with_kind(relkin_rules::ScoreKind::TaskSensitive(ts));
    let got = score_rules(&v, &d, &only_default, &pt2);
    assert!((got.variance - 2.0 * 3.0 * 2.0 * 2.0).abs() < 1e-12);
    // Multi-task: two reward functions, one β each.
    let mut ts3 = relkin_rules::TsParams::new(2.0);
    ts3.betas = vec![2.0, 5.0];
    ts3.nid_factor = 1.0;
    let mut d2 = d.clone();
    d2.get_mut(0).rewards = smallvec::smallvec![1.0, 3.0];
    d2.get_mut(1).rewards = smallvec::smallvec![-1.0, 3.0];
    let pt3 = p.with_kind(relkin_rules::ScoreKind::TaskSensitive(ts3));
    let got = score_rules(&v, &d2, &only_default, &pt3);
    assert!(
        (got.variance - 2.0).abs() < 1e-12,
        "second reward constant: {}",
        got.variance
    );
}

#[test]
fn compression_invariance() {
    let (v, d) = common::ts_demo();
    // Duplicate every experience three times.
    let mut big = relkin_engine::ExperienceSet::new();
    let deriver = relkin_engine::Deriver::new(&v).unwrap();
    let prim = |s: relkin_engine::StateView| -> Vec<Fact> {
        s.facts()
            .filter(|f| v.is_primitive(f.atom.symbol))
            .collect()
    };
    for _ in 0..3 {
        for i in 0..d.len() {
            let e = d.get(i);
            big.push(
                &v,
                &deriver,
                prim(d.pre(i)),
                e.action.clone(),
                prim(d.post(i)),
                e.rewards.iter().copied(),
                1.0,
            )
            .unwrap();
        }
    }
    for score in [ScoreParams::paper_pasula(), ScoreParams::paper_ts()] {
        let mut cfg = relkin_rules::LearnConfig::classic(score.clone());
        cfg.restarts = 2;
        let r = relkin_rules::learn(&v, &big, &cfg).unwrap();
        let full = score_rules(&v, &big, &r.rules, &score);
        assert!(
            (full.score - r.parts.score).abs() <= 1e-9 * full.score.abs().max(1.0),
            "{full:?} vs {:?}",
            r.parts
        );
        cfg.compress = false;
        let r2 = relkin_rules::learn(&v, &big, &cfg).unwrap();
        let full2 = score_rules(&v, &big, &r2.rules, &score);
        assert!((full2.score - r2.parts.score).abs() <= 1e-9 * full2.score.abs().max(1.0));
        assert!(
            (full2.score - full.score).abs() <= 1e-9 * full.score.abs().max(1.0),
            "{} vs {}",
            full2.score,
            full.score
        );
    }
}
