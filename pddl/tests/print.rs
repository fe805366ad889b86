//! `parse(print(x)) == x` for domains and problems (positions aside).

mod common;

use proptest::prelude::*;
use relkin_pddl::ast::{
    Action, At, AtomF, Domain, Effect, Formula, PredicateDecl, Probability, Problem, Term,
    TypedName,
};
use relkin_pddl::{parse, print};

fn typed(name: &str, ty: &str) -> TypedName {
    TypedName {
        name: name.into(),
        ty: ty.into(),
        at: At::default(),
    }
}

fn term() -> impl Strategy<Value = Term> {
    prop_oneof![
        prop::sample::select(vec!["?x", "?y", "?z"]).prop_map(|s| Term::Var(s.into())),
        prop::sample::select(vec!["a", "b"]).prop_map(|s| Term::Name(s.into())),
    ]
}

fn atom() -> impl Strategy<Value = AtomF> {
    (
        prop::sample::select(vec!["p", "q", "on-top"]),
        prop::collection::vec(term(), 0..3),
    )
        .prop_map(|(p, args)| AtomF {
            pred: p.into(),
            args,
            at: At::default(),
        })
}

fn vars() -> impl Strategy<Value = Vec<TypedName>> {
    prop::collection::vec(
        (
            prop::sample::select(vec!["?u", "?v"]),
            prop::sample::select(vec!["object", "block"]),
        )
            .prop_map(|(n, t)| typed(n, t)),
        1..3,
    )
}

fn formula() -> impl Strategy<Value = Formula> {
    let leaf = prop_oneof![
        atom().prop_map(Formula::Atom),
        (term(), term()).prop_map(|(a, b)| Formula::Eq(a, b, At::default())),
    ];
    leaf.prop_recursive(4, 24, 3, |inner| {
        prop_oneof![
            inner
                .clone()
                .prop_map(|x| Formula::Not(Box::new(x), At::default())),
            prop::collection::vec(inner.clone(), 0..3)
                .prop_map(|xs| Formula::And(xs, At::default())),
            prop::collection::vec(inner.clone(), 0..3)
                .prop_map(|xs| Formula::Or(xs, At::default())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Formula::Imply(
                Box::new(a),
                Box::new(b),
                At::default()
            )),
            (vars(), inner.clone()).prop_map(|(v, x)| Formula::Exists(
                v,
                Box::new(x),
                At::default()
            )),
            (vars(), inner).prop_map(|(v, x)| Formula::Forall(v, Box::new(x), At::default())),
        ]
    })
}

fn probability() -> impl Strategy<Value = Probability> {
    prop::sample::select(vec![
        ("0.1", 0.1),
        ("1/3", 1.0 / 3.0),
        (".25", 0.25),
        ("0", 0.0),
    ])
    .prop_map(|(t, v)| Probability {
        value: v,
        text: t.into(),
    })
}

fn effect() -> impl Strategy<Value = Effect> {
    let leaf = prop_oneof![
        atom().prop_map(Effect::Add),
        atom().prop_map(|a| Effect::Del(a, At::default())),
    ];
    leaf.prop_recursive(4, 24, 3, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..3)
                .prop_map(|xs| Effect::And(xs, At::default())),
            prop::collection::vec((probability(), inner.clone()), 1..3)
                .prop_map(|bs| Effect::Prob(bs, At::default())),
            (formula(), inner.clone()).prop_map(|(c, x)| Effect::When(
                c,
                Box::new(x),
                At::default()
            )),
            (vars(), inner).prop_map(|(v, x)| Effect::Forall(v, Box::new(x), At::default())),
        ]
    })
}

fn domain(pre: Option<Formula>, eff: Option<Effect>, action_preds: bool) -> Domain {
    Domain {
        name: "d".into(),
        requirements: vec![":strips".into(), ":typing".into()],
        types: vec![typed("block", "object")],
        constants: vec![typed("a", "block"), typed("b", "object")],
        predicates: vec![PredicateDecl {
            name: "p".into(),
            params: vec![typed("?x", "block")],
            at: At::default(),
        }],
        action_predicates: action_preds.then(|| vec![("p".to_string(), At::default())]),
        derived: Vec::new(),
        actions: vec![Action {
            name: "act".into(),
            params: vec![typed("?x", "block"), typed("?y", "object")],
            precondition: pre,
            effect: eff,
            at: At::default(),
        }],
        notes: Vec::new(),
        at: At::default(),
    }
}

proptest! {
    #[test]
    fn printed_domains_read_back_to_the_same_tree(
        pre in prop::option::of(formula()),
        eff in prop::option::of(effect()),
        action_preds in any::<bool>(),
    ) {
        let d = domain(pre, eff, action_preds);
        let text = print::domain(&d);
        let back = parse::parse_domain(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert_eq!(back, d, "{}", text);
    }

    #[test]
    fn printed_problems_read_back_to_the_same_tree(goal in prop::option::of(formula()), init in prop::collection::vec(atom(), 0..4)) {
        let init: Vec<AtomF> = init
            .into_iter()
            .map(|mut a| {
                for t in &mut a.args {
                    *t = Term::Name(t.text().trim_start_matches('?').into());
                }
                a
            })
            .collect();
        let p = Problem {
            name: "p1".into(),
            domain: "d".into(),
            objects: vec![typed("a", "block"), typed("c", "object")],
            init,
            goal,
            at: At::default(),
        };
        let text = print::problem(&p);
        let back = parse::parse_problem(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert_eq!(back, p, "{}", text);
    }
}

#[test]
fn every_pddlgym_file_prints_back_to_itself() {
    let Some(dir) = common::pddlgym_dir() else {
        return;
    };
    let mut n = 0;
    for path in common::domain_files(&dir) {
        let text = std::fs::read_to_string(&path).unwrap();
        let d = parse::parse_domain(&text).unwrap();
        let mut back = parse::parse_domain(&print::domain(&d)).unwrap();
        back.notes = d.notes.clone();
        assert_eq!(back, d, "{}", path.display());
        for p in common::problem_files(&path).into_iter().take(5) {
            let t = std::fs::read_to_string(&p).unwrap();
            let x = parse::parse_problem(&t).unwrap();
            assert_eq!(
                parse::parse_problem(&print::problem(&x)).unwrap(),
                x,
                "{}",
                p.display()
            );
            n += 1;
        }
    }
    assert!(n > 300, "{n} problems");
}
