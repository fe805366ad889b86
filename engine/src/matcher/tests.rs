use super::*;
use crate::literal::{Atom, Fact};
use crate::state::State;
use proptest::prelude::*;

fn v(i: u32) -> Term {
    Term::var(VarId(i))
}
fn o(i: u32) -> ObjectId {
    ObjectId(i)
}
fn pos(s: u32, args: &[Term]) -> Literal {
    Literal::pos(Atom::new(SymbolId(s), args.iter().copied()))
}
fn neg(s: u32, args: &[Term]) -> Literal {
    Literal::neg(Atom::new(SymbolId(s), args.iter().copied()))
}

const BLOCK: u32 = 0;
const INHAND: u32 = 1;
const ON: u32 = 2;
const SIZE: u32 = 3;

/// The guide's example: `puton(X)` with context `block(X), inhand(Y)`.
#[test]
fn guide_example_unique_covering() {
    let q = Query::new(
        &[
            pos(BLOCK, &[v(0)]),
            pos(INHAND, &[v(1)]),
            Literal::Distinct(v(1), v(0)),
        ],
        2,
        &[VarId(0)],
        NegationMode::Existential,
    )
    .unwrap();
    let a = o(10);
    let mut b = q.new_binding();
    b[0] = a;
    let mut out = q.new_binding();
    let s1 = State::new(vec![
        Fact::pred(SymbolId(BLOCK), [a]),
        Fact::pred(SymbolId(INHAND), [o(11)]),
    ])
    .unwrap();
    assert_eq!(q.unique(s1.view(), &mut b, &mut out), Unique::One);
    assert_eq!(out, vec![a, o(11)]);
    let s2 = State::new(vec![Fact::pred(SymbolId(BLOCK), [a])]).unwrap();
    assert_eq!(q.unique(s2.view(), &mut b, &mut out), Unique::None);
    let s3 = State::new(vec![
        Fact::pred(SymbolId(BLOCK), [a]),
        Fact::pred(SymbolId(INHAND), [o(11)]),
        Fact::pred(SymbolId(INHAND), [o(12)]),
    ])
    .unwrap();
    assert_eq!(q.unique(s3.view(), &mut b, &mut out), Unique::Many);
    // A deictic reference may not bind the action argument.
    let s4 = State::new(vec![
        Fact::pred(SymbolId(BLOCK), [a]),
        Fact::pred(SymbolId(INHAND), [a]),
    ])
    .unwrap();
    assert_eq!(q.unique(s4.view(), &mut b, &mut out), Unique::None);
    // The binding is restored.
    assert_eq!(b, vec![a, ObjectId::NONE]);
}

#[test]
fn two_references_may_bind_the_same_object() {
    let q = Query::new(
        &[pos(ON, &[v(0), v(1)]), pos(ON, &[v(0), v(2)])],
        3,
        &[VarId(0)],
        NegationMode::Existential,
    )
    .unwrap();
    let s = State::new(vec![Fact::pred(SymbolId(ON), [o(1), o(2)])]).unwrap();
    let mut b = q.new_binding();
    b[0] = o(1);
    assert_eq!(q.solutions(s.view(), &mut b), vec![vec![o(1), o(2), o(2)]]);
}

#[test]
fn negation_modes_differ_on_free_variables() {
    // clear(X) <- -on(Y, X)
    let lits = [pos(BLOCK, &[v(0)]), neg(ON, &[v(1), v(0)])];
    let s = State::new(vec![
        Fact::pred(SymbolId(BLOCK), [o(1)]),
        Fact::pred(SymbolId(BLOCK), [o(2)]),
        Fact::pred(SymbolId(ON), [o(2), o(1)]),
    ])
    .unwrap();
    let uni = Query::new(&lits, 2, &[], NegationMode::Universal).unwrap();
    let mut b = uni.new_binding();
    assert_eq!(
        uni.solutions(s.view(), &mut b),
        vec![vec![o(2), ObjectId::NONE]]
    );
    let ex = Query::new(&lits, 2, &[], NegationMode::Existential).unwrap();
    let mut sols = ex.solutions(s.view(), &mut b);
    sols.sort();
    // X=1: Y=1 (on(1,1) false); X=2: Y=1, Y=2.
    assert_eq!(
        sols,
        vec![vec![o(1), o(1)], vec![o(2), o(1)], vec![o(2), o(2)]]
    );
}

#[test]
fn function_literals_filter_and_generate() {
    let s = State::new(vec![
        Fact::func(SymbolId(SIZE), [o(1)], 4i64),
        Fact::func(SymbolId(SIZE), [o(2)], 2i64),
        Fact::pred(SymbolId(BLOCK), [o(2)]),
    ])
    .unwrap();
    let big = Literal::Cmp {
        atom: Atom::new(SymbolId(SIZE), [v(0)]),
        cmp: Cmp::Ge,
        value: Value(3.0),
    };
    let q = Query::new(
        std::slice::from_ref(&big),
        1,
        &[],
        NegationMode::Existential,
    )
    .unwrap();
    let mut b = q.new_binding();
    assert_eq!(q.solutions(s.view(), &mut b), vec![vec![o(1)]]);
    let q = Query::new(
        &[pos(BLOCK, &[v(0)]), big],
        1,
        &[],
        NegationMode::Existential,
    )
    .unwrap();
    assert_eq!(q.count(s.view(), &mut b, 10), 0);
    let any = Literal::AnyValue {
        atom: Atom::new(SymbolId(SIZE), [v(0)]),
    };
    let q = Query::new(&[any], 1, &[], NegationMode::Existential).unwrap();
    assert_eq!(q.count(s.view(), &mut b, 10), 2);
    assert_eq!(q.count(s.view(), &mut b, 1), 1);
}

#[test]
fn bad_queries_are_rejected() {
    assert!(matches!(
        Query::new(&[pos(ON, &[v(0), v(5)])], 2, &[], NegationMode::Existential),
        Err(QueryError::VarOutOfRange { var: 5, .. })
    ));
    let off = Literal::Offset {
        atom: Atom::new(SymbolId(SIZE), [v(0)]),
        delta: Value(1.0),
    };
    assert!(matches!(
        Query::new(&[off], 1, &[], NegationMode::Existential),
        Err(QueryError::Offset)
    ));
}

// ---------------------------------------------------------------------------
// Differential property test: the indexed matcher against brute force.

/// Symbols of the random vocabulary: (arity, is_function).
const SYMS: [(usize, bool); 6] = [
    (0, false),
    (1, false),
    (2, false),
    (3, false),
    (1, true),
    (2, true),
];

fn holds(l: &Literal, s: &StateView<'_>, b: &[ObjectId], universal: &[bool]) -> bool {
    let g = |t: Term| -> ObjectId {
        match (t.as_var(), t.as_obj()) {
            (Some(v), _) => b[v.index()],
            (_, Some(o)) => o,
            _ => unreachable!(),
        }
    };
    match l {
        Literal::Pred {
            atom,
            positive: true,
        } => {
            let key: Vec<_> = atom.args.iter().map(|&t| g(t)).collect();
            s.contains(atom.symbol, &key)
        }
        Literal::Pred {
            atom,
            positive: false,
        } => {
            // Universal variables range over every object (and anything else:
            // only listed tuples can match).
            let t = s.tuples(atom.symbol, atom.args.len());
            !(0..t.len()).any(|i| {
                let tup = t.get(i);
                let mut seen: Vec<(u32, ObjectId)> = Vec::new();
                atom.args.iter().zip(tup).all(|(&a, &ob)| match a.as_var() {
                    Some(v) if universal[v.index()] => {
                        if let Some(&(_, p)) = seen.iter().find(|(w, _)| *w == v.0) {
                            p == ob
                        } else {
                            seen.push((v.0, ob));
                            true
                        }
                    }
                    _ => g(a) == ob,
                })
            })
        }
        Literal::Cmp { atom, cmp, value } => {
            let key: Vec<_> = atom.args.iter().map(|&t| g(t)).collect();
            s.value(atom.symbol, &key)
                .is_some_and(|x| cmp.holds(x, *value))
        }
        Literal::AnyValue { atom } => {
            let key: Vec<_> = atom.args.iter().map(|&t| g(t)).collect();
            s.value(atom.symbol, &key).is_some()
        }
        Literal::Distinct(x, y) => {
            let univ = |t: Term| t.as_var().is_some_and(|v| universal[v.index()]);
            !univ(*x) && !univ(*y) && g(*x) != g(*y)
        }
        Literal::Offset { .. } => unreachable!(),
    }
}

fn brute(
    lits: &[Literal],
    num_vars: usize,
    pre: &[ObjectId],
    mode: NegationMode,
    s: &StateView<'_>,
) -> Vec<Vec<ObjectId>> {
    let mut mentioned = vec![false; num_vars];
    let mut binding_lit = vec![false; num_vars];
    for l in lits {
        for v in l.vars() {
            mentioned[v.index()] = true;
            if l.is_positive_pred() || matches!(l, Literal::Cmp { .. } | Literal::AnyValue { .. }) {
                binding_lit[v.index()] = true;
            }
        }
    }
    let universal: Vec<bool> = (0..num_vars)
        .map(|i| {
            mode == NegationMode::Universal
                && mentioned[i]
                && !binding_lit[i]
                && pre[i] == ObjectId::NONE
        })
        .collect();
    let free: Vec<usize> = (0..num_vars)
        .filter(|&i| mentioned[i] && !universal[i] && pre[i] == ObjectId::NONE)
        .collect();
    let objs = s.objects();
    let mut out = Vec::new();
    let mut b = pre.to_vec();
    let total = objs.len().pow(free.len() as u32);
    for mut code in 0..total {
        for &v in &free {
            b[v] = objs[code % objs.len()];
            code /= objs.len();
        }
        if lits.iter().all(|l| holds(l, s, &b, &universal)) {
            out.push(b.clone());
        }
    }
    if free.is_empty() && objs.is_empty() && lits.iter().all(|l| holds(l, s, &b, &universal)) {
        out.push(b.clone());
    }
    out.sort();
    out.dedup();
    out
}

fn arb_term(nvars: u32) -> impl Strategy<Value = Term> {
    prop_oneof![
        4 => (0..nvars).prop_map(|i| Term::var(VarId(i))),
        1 => (0u32..5).prop_map(|i| Term::obj(ObjectId(i))),
    ]
}

fn arb_literal(nvars: u32) -> impl Strategy<Value = Literal> {
    (
        0..SYMS.len(),
        prop::collection::vec(arb_term(nvars), 3),
        0u8..6,
        -1i64..4,
    )
        .prop_map(move |(s, terms, kind, val)| {
            let (arity, func) = SYMS[s];
            let atom = Atom::new(SymbolId(s as u32), terms[..arity].iter().copied());
            if func {
                match kind {
                    0 => Literal::AnyValue { atom },
                    k => Literal::Cmp {
                        atom,
                        cmp: [Cmp::Eq, Cmp::Ne, Cmp::Lt, Cmp::Le, Cmp::Gt, Cmp::Ge][k as usize - 1],
                        value: Value(val as f64),
                    },
                }
            } else if kind == 5 {
                Literal::Distinct(terms[0], terms[1])
            } else {
                Literal::Pred {
                    atom,
                    positive: kind < 3,
                }
            }
        })
}

fn arb_state() -> impl Strategy<Value = Vec<Fact>> {
    prop::collection::vec(
        (0..SYMS.len(), prop::collection::vec(0u32..5, 3), 0i64..4),
        0..30,
    )
    .prop_map(|raw| {
        let mut facts: Vec<Fact> = raw
            .into_iter()
            .map(|(s, args, val)| {
                let (arity, func) = SYMS[s];
                let args = args[..arity].iter().map(|&a| ObjectId(a));
                if func {
                    Fact::func(SymbolId(s as u32), args, val)
                } else {
                    Fact::pred(SymbolId(s as u32), args)
                }
            })
            .collect();
        // One value per function atom.
        facts.sort_by(|a, b| a.atom.cmp(&b.atom));
        facts.dedup_by(|a, b| a.atom == b.atom);
        facts
    })
}

/// The variables of `0..nv` whose bit is set in `mask` (bound before the
/// query runs), and the binding that gives each of them its value from
/// `vals` and leaves the others `NONE`.
fn pre_binding(nv: usize, mask: u8, vals: &[u32]) -> (Vec<VarId>, Vec<ObjectId>) {
    let bound: Vec<VarId> = (0..nv as u32)
        .filter(|i| mask & (1 << i) != 0)
        .map(VarId)
        .collect();
    let mut pre = vec![ObjectId::NONE; nv];
    for v in &bound {
        pre[v.index()] = ObjectId(vals[v.index()]);
    }
    (bound, pre)
}

/// The solutions of the general plan alone, in its order.
fn general_solutions(q: &Query, view: StateView<'_>, b: &mut [ObjectId]) -> Vec<Vec<ObjectId>> {
    let mut out = Vec::new();
    q.for_each_general(view, b, |s| {
        out.push(s.to_vec());
        true
    });
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    #[test]
    fn indexed_matcher_equals_brute_force(
        facts in arb_state(),
        lits in prop::collection::vec(arb_literal(4), 1..6),
        pre_mask in 0u8..16,
        pre_vals in prop::collection::vec(0u32..6, 4),
        universal in any::<bool>(),
    ) {
        let state = State::new(facts).unwrap();
        let view = state.view();
        let mode = if universal { NegationMode::Universal } else { NegationMode::Existential };
        let nv = 4;
        let (bound, pre) = pre_binding(nv, pre_mask, &pre_vals);
        // Universal mode is only defined with negated free variables that no
        // positive literal binds; skip Distinct constraints on such variables.
        let q = Query::with_stats(&lits, nv, &bound, mode, &view).unwrap();
        let mut b = pre.clone();
        let mut got = q.solutions(view, &mut b);
        prop_assert_eq!(&b, &pre, "binding restored");
        // The general plan alone gives the same solutions in the same order
        // (the bit-parallel plan, when it applies, binds in the same order).
        let general = general_solutions(&q, view, &mut b);
        prop_assert_eq!(&b, &pre, "binding restored (general)");
        prop_assert_eq!(&general, &got, "general plan");
        // Every query of predicates (arity <= 2) and inequalities has a bit
        // plan in existential mode.
        let simple = lits.iter().all(|l| match l {
            Literal::Pred { atom, .. } => atom.args.len() <= 2,
            Literal::Distinct(..) => true,
            _ => false,
        });
        if simple && !universal {
            prop_assert!(q.bits.is_some(), "bit plan expected");
        }
        // Variables never mentioned stay NONE in both.
        got.sort();
        let want = brute(&lits, nv, &pre, mode, &view);
        prop_assert_eq!(&got, &want);
        let n = got.len();
        for cap in 0..4 {
            prop_assert_eq!(q.count(view, &mut b, cap), n.min(cap));
        }
        let mut out = q.new_binding();
        let u = q.unique(view, &mut b, &mut out);
        match n {
            0 => prop_assert_eq!(u, Unique::None),
            1 => { prop_assert_eq!(u, Unique::One); prop_assert_eq!(&out, &want[0]); }
            _ => prop_assert_eq!(u, Unique::Many),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// States padded with extra objects (a symbol no literal uses) so that
    /// every mask width (8, 16, 32, 64 bits) and the fallback occur.
    #[test]
    fn every_mask_width_equals_brute_force(
        facts in arb_state(),
        pad in prop_oneof![Just(0u32), Just(6), Just(14), Just(30), Just(62)],
        lits in prop::collection::vec(arb_literal(3), 1..6),
        pre_mask in 0u8..8,
        pre_vals in prop::collection::vec(0u32..6, 3),
    ) {
        let mut facts = facts;
        for i in 0..pad {
            facts.push(Fact::pred(SymbolId(SYMS.len() as u32), [ObjectId(100 + i)]));
        }
        let state = State::new(facts).unwrap();
        let view = state.view();
        let nv = 3;
        let mode = NegationMode::Existential;
        let (bound, pre) = pre_binding(nv, pre_mask, &pre_vals);
        let q = Query::with_stats(&lits, nv, &bound, mode, &view).unwrap();
        let mut b = pre.clone();
        let got = q.solutions(view, &mut b);
        prop_assert_eq!(&b, &pre, "binding restored");
        let general = general_solutions(&q, view, &mut b);
        prop_assert_eq!(&b, &pre, "binding restored (general)");
        prop_assert_eq!(&general, &got, "general plan");
        let mut got = got;
        got.sort();
        prop_assert_eq!(&got, &brute(&lits, nv, &pre, mode, &view));
    }
}

/// Queries on states with more than 64 objects take the general plan; on
/// smaller states the bit plan. Both agree with brute force.
#[test]
fn large_states_fall_back_to_the_general_plan() {
    let lits = [
        pos(ON, &[v(0), v(1)]),
        neg(BLOCK, &[v(1)]),
        Literal::Distinct(v(1), v(2)),
        pos(ON, &[v(2), v(0)]),
        neg(INHAND, &[v(2)]),
    ];
    let q = Query::new(&lits, 3, &[VarId(0)], NegationMode::Existential).unwrap();
    assert!(q.bits.is_some());
    for n in [3u32, 8, 9, 16, 17, 32, 33, 64, 65, 100] {
        let mut facts = Vec::new();
        for i in 0..n {
            facts.push(Fact::pred(SymbolId(ON), [o(i), o((i + 1) % n)]));
            facts.push(Fact::pred(SymbolId(ON), [o(i), o((i * 7 + 3) % n)]));
            if i % 3 == 0 {
                facts.push(Fact::pred(SymbolId(BLOCK), [o(i)]));
            }
            if i % 5 == 0 {
                facts.push(Fact::pred(SymbolId(INHAND), [o(i)]));
            }
        }
        let state = State::new(facts).unwrap();
        let view = state.view();
        assert_eq!(view.mask_width() > 0, n <= 64);
        for a in [0, 1, n - 1, n + 5] {
            let mut pre = q.new_binding();
            pre[0] = o(a);
            let mut b = pre.clone();
            let mut got = q.solutions(view, &mut b);
            assert_eq!(b, pre);
            got.sort();
            let want = brute(&lits, 3, &pre, NegationMode::Existential, &view);
            assert_eq!(got, want, "n = {n}, a = {a}");
        }
    }
}

/// Ground literals, constants outside the state and repeated variables in the
/// bit plan.
#[test]
fn bit_plan_ground_and_repeated_terms() {
    let s = State::new(vec![
        Fact::pred(SymbolId(ON), [o(1), o(1)]),
        Fact::pred(SymbolId(ON), [o(1), o(2)]),
        Fact::pred(SymbolId(ON), [o(2), o(3)]),
        Fact::pred(SymbolId(BLOCK), [o(2)]),
        Fact::pred(SymbolId(7), []),
    ])
    .unwrap();
    let view = s.view();
    let t = |o: u32| Term::obj(ObjectId(o));
    let cases: Vec<Vec<Literal>> = vec![
        vec![pos(ON, &[v(0), v(0)])],
        vec![neg(ON, &[v(0), v(0)]), pos(BLOCK, &[v(0)])],
        vec![pos(ON, &[t(1), v(0)]), neg(ON, &[v(0), t(9)])],
        vec![pos(ON, &[v(0), t(9)])],
        vec![neg(ON, &[v(0), t(9)]), pos(ON, &[t(2), t(3)])],
        vec![pos(ON, &[v(0), v(1)]), neg(ON, &[t(2), t(3)])],
        vec![Literal::Distinct(v(0), t(9)), pos(BLOCK, &[v(0)])],
        vec![Literal::Distinct(v(0), v(0)), pos(BLOCK, &[v(0)])],
        vec![Literal::Distinct(t(1), t(2)), pos(BLOCK, &[v(0)])],
        vec![Literal::Distinct(t(2), t(2)), pos(BLOCK, &[v(0)])],
        vec![pos(7, &[]), pos(ON, &[v(1), v(0)])],
        vec![neg(7, &[]), pos(ON, &[v(1), v(0)])],
        vec![
            pos(BLOCK, &[t(2)]),
            neg(BLOCK, &[t(1)]),
            neg(INHAND, &[v(0)]),
        ],
    ];
    for lits in cases {
        let q = Query::new(&lits, 2, &[], NegationMode::Existential).unwrap();
        assert!(q.bits.is_some(), "{lits:?}");
        let mut b = q.new_binding();
        let mut got = q.solutions(view, &mut b);
        got.sort();
        let want = brute(&lits, 2, &b, NegationMode::Existential, &view);
        assert_eq!(got, want, "{lits:?}");
    }
}
