//! Datalog clauses, errors, aggregates, rewards, changes and universal
//! conjunctions.

use super::oracle::naive_derive;
use super::worlds::blocks;
use super::*;

// -----------------------------------------------------------------------
// Datalog clauses.

/// `above` as Datalog and as a transitive closure of `on`, plus
/// `covered`/`top` with negation over the recursive predicate.
fn datalog() -> (Vocabulary, SymbolId, SymbolId) {
    let mut voc = Vocabulary::new();
    let block = prim(&mut voc, "block", 1);
    let on = prim(&mut voc, "on", 2);
    let tc = derived(
        &mut voc,
        "aboveTc",
        2,
        Range::Binary,
        Definition::TransClosure { base: on },
    );
    let above = voc
        .declare("above", 2, SymbolKind::Derived, Range::Binary)
        .unwrap();
    // above(X,Y) :- on(X,Y).  above(X,Y) :- on(X,Z), above(Z,Y).
    voc.set_definition(
        above,
        Definition::Clauses(vec![
            vec![pos(on, &[X, Y])],
            vec![pos(on, &[X, Z]), pos(above, &[Z, Y])],
        ]),
    );
    // covered(X) :- above(Y, X).  top(X) :- block(X), -covered(X).
    let covered = derived(
        &mut voc,
        "covered",
        1,
        Range::Binary,
        Definition::Clauses(vec![vec![pos(above, &[Y, X])]]),
    );
    derived(
        &mut voc,
        "top",
        1,
        Range::Binary,
        Definition::Clauses(vec![vec![pos(block, &[X]), neg(covered, &[X])]]),
    );
    // notAbove(X,Y) :- block(X), block(Y), -above(X,Y).
    derived(
        &mut voc,
        "notAbove",
        2,
        Range::Binary,
        Definition::Clauses(vec![vec![
            pos(block, &[X]),
            pos(block, &[Y]),
            neg(above, &[X, Y]),
        ]]),
    );
    (voc, tc, above)
}

#[test]
fn datalog_above_equals_transclosure_and_negation_is_stratified() {
    let (mut voc, _, _) = datalog();
    let got = derive_text(
        &mut voc,
        "block(a) block(b) block(c) block(d) on(a b) on(b c) on(c t) on(d t)",
    );
    let above: BTreeSet<String> = got
        .iter()
        .filter_map(|f| f.strip_prefix("above("))
        .map(|s| s.to_string())
        .collect();
    let tc: BTreeSet<String> = got
        .iter()
        .filter_map(|f| f.strip_prefix("aboveTc("))
        .map(|s| s.to_string())
        .collect();
    assert_eq!(above, tc);
    assert_eq!(
        above,
        set(&["a b)", "a c)", "a t)", "b c)", "b t)", "c t)", "d t)"])
    );
    let tops: Vec<_> = got.iter().filter(|f| f.starts_with("top(")).collect();
    assert_eq!(tops, vec!["top(a)", "top(d)"]);
    assert!(got.contains("notAbove(c a)") && got.contains("notAbove(a a)"));
    assert!(!got.contains("notAbove(a c)"));
    let d = Deriver::new(&voc).unwrap();
    assert_eq!(d.num_levels(), 3);
}

#[test]
fn mutual_recursion_and_recursive_conjunctions() {
    // even/odd path lengths over `e`, with a recursive existential
    // conjunction and a recursive transitive closure in one component.
    let mut voc = Vocabulary::new();
    let e = prim(&mut voc, "e", 2);
    let even = voc
        .declare("even", 2, SymbolKind::Derived, Range::Binary)
        .unwrap();
    let odd = voc
        .declare("odd", 2, SymbolKind::Derived, Range::Binary)
        .unwrap();
    let tc = voc
        .declare("tc", 2, SymbolKind::Derived, Range::Binary)
        .unwrap();
    voc.set_definition(
        odd,
        Definition::Clauses(vec![
            vec![pos(e, &[X, Y])],
            vec![pos(even, &[X, Z]), pos(e, &[Z, Y])],
        ]),
    );
    voc.set_definition(
        even,
        exists(vec![pos(odd, &[X, Z]), pos(tc, &[Z, Y]), pos(e, &[Z, Y])]),
    );
    voc.set_definition(tc, Definition::TransClosure { base: odd });
    let d = Deriver::new(&voc).unwrap();
    assert_eq!(d.num_levels(), 1);
    let mut v2 = voc.clone();
    let facts = parse(&mut v2, "e(1 2) e(2 3) e(3 4) e(4 1)");
    let got = derived_text(&v2, &d.derive(&v2, facts.clone()).unwrap());
    let want = naive_derive(&v2, &facts);
    assert_eq!(got, derived_text(&v2, &want));
    assert!(got.contains("odd(1 4)") && got.contains("even(1 3)") && got.contains("tc(1 1)"));
}

#[test]
fn cycles_through_negation_or_aggregation_are_rejected() {
    let mut voc = Vocabulary::new();
    let a = prim(&mut voc, "a", 1);
    let p = voc
        .declare("p", 1, SymbolKind::Derived, Range::Binary)
        .unwrap();
    let q = voc
        .declare("q", 1, SymbolKind::Derived, Range::Binary)
        .unwrap();
    voc.set_definition(
        p,
        Definition::Clauses(vec![vec![pos(a, &[X]), neg(q, &[X])]]),
    );
    voc.set_definition(q, Definition::Clauses(vec![vec![pos(p, &[X])]]));
    let err = Deriver::new(&voc).unwrap_err();
    assert!(matches!(err, VocabError::NotStratifiable(_)), "{err:?}");
    assert!(err.to_string().contains("not stratifiable"), "{err}");
    // Through a count.
    let mut voc = Vocabulary::new();
    let a = prim(&mut voc, "a", 1);
    let p = voc
        .declare("p", 1, SymbolKind::Derived, Range::Binary)
        .unwrap();
    let c = voc
        .declare("c", 1, SymbolKind::Derived, Range::Integers)
        .unwrap();
    voc.set_definition(c, Definition::Count { body: pos(p, &[Y]) });
    voc.set_definition(
        p,
        Definition::Clauses(vec![vec![pos(a, &[X]), cmp(c, &[X], Cmp::Gt, 0.0)]]),
    );
    assert!(matches!(
        Deriver::new(&voc),
        Err(VocabError::NotStratifiable(_))
    ));
}

fn bad_reason(def: Definition, arity: u32, range: Range) -> String {
    let mut voc = Vocabulary::new();
    prim(&mut voc, "a", 1);
    prim(&mut voc, "e", 2);
    func(&mut voc, "w", 1);
    voc.declare("act", 1, SymbolKind::Action, Range::Binary)
        .unwrap();
    derived(&mut voc, "p", arity, range, def);
    match Deriver::new(&voc) {
        Err(VocabError::BadDefinition { name, reason }) => {
            assert_eq!(name, "p");
            reason
        }
        other => panic!("expected a bad definition, got {other:?}"),
    }
}

#[test]
fn bad_definitions_are_errors() {
    let (a, e, w, act) = (SymbolId(0), SymbolId(1), SymbolId(2), SymbolId(3));
    let cl = |body: Vec<Literal>| Definition::Clauses(vec![body]);
    let r = bad_reason(cl(vec![pos(e, &[X])]), 1, Range::Binary);
    assert!(r.contains("arity 2"), "{r}");
    let r = bad_reason(cl(vec![pos(SymbolId(99), &[X])]), 1, Range::Binary);
    assert!(r.contains("unknown symbol"), "{r}");
    let r = bad_reason(cl(vec![pos(a, &[X]), neg(e, &[X, Y])]), 2, Range::Binary);
    assert!(r.contains("range-restricted") && r.contains('Y'), "{r}");
    let r = bad_reason(cl(vec![]), 1, Range::Binary);
    assert!(r.contains("range-restricted"), "{r}");
    let r = bad_reason(cl(vec![pos(w, &[X])]), 1, Range::Binary);
    assert!(r.contains("is a function"), "{r}");
    let r = bad_reason(exists(vec![cmp(a, &[X], Cmp::Eq, 1.0)]), 1, Range::Binary);
    assert!(r.contains("is a predicate"), "{r}");
    let r = bad_reason(exists(vec![pos(act, &[X])]), 1, Range::Binary);
    assert!(r.contains("action"), "{r}");
    let r = bad_reason(exists(vec![pos(a, &[X])]), 1, Range::Integers);
    assert!(r.contains("range"), "{r}");
    let r = bad_reason(Definition::Count { body: pos(a, &[X]) }, 1, Range::Binary);
    assert!(r.contains("range"), "{r}");
    let r = bad_reason(Definition::TransClosure { base: a }, 2, Range::Binary);
    assert!(r.contains("arity 2"), "{r}");
    let r = bad_reason(Definition::TransClosure { base: e }, 1, Range::Binary);
    assert!(r.contains("arity 2"), "{r}");
    let r = bad_reason(Definition::Sum { base: w }, 1, Range::Integers);
    assert!(r.contains("arity 0"), "{r}");
    let r = bad_reason(
        Definition::FunctionDifference {
            first: atom(w, &[Y]),
            second: atom(w, &[Z]),
            restriction: vec![pos(e, &[Y, X])],
        },
        1,
        Range::Integers,
    );
    assert!(r.contains("Z is not bound"), "{r}");
    let r = bad_reason(Definition::FunctionChange { base: e }, 1, Range::Integers);
    assert!(r.contains("function_change"), "{r}");
    let off = Literal::Offset {
        atom: atom(w, &[X]),
        delta: Value(1.0),
    };
    let r = bad_reason(exists(vec![off]), 1, Range::Binary);
    assert!(r.contains("offset"), "{r}");
    let r = bad_reason(exists(vec![pos(a, &[40])]), 1, Range::Binary);
    assert!(r.contains("out of range"), "{r}");
    // A function_change of itself is a positive cycle through a function.
    let mut voc = Vocabulary::new();
    let c = voc
        .declare("c", 1, SymbolKind::Derived, Range::Integers)
        .unwrap();
    voc.set_definition(c, Definition::FunctionChange { base: c });
    let err = Deriver::new(&voc).unwrap_err();
    assert!(
        err.to_string().contains("cannot be defined recursively"),
        "{err}"
    );
}

#[test]
fn input_arity_mismatch_is_an_error() {
    let voc = blocks();
    let d = Deriver::new(&voc).unwrap();
    let on = voc.lookup("on").unwrap();
    let err = d
        .derive(&voc, vec![Fact::pred(on, [ObjectId(1)])])
        .unwrap_err();
    assert!(
        matches!(err, StateError::ArityMismatch { a: 2, b: 1, .. }),
        "{err:?}"
    );
}

// -----------------------------------------------------------------------
// Aggregates, rewards, changes, 0-ary symbols.

#[test]
fn aggregates_rewards_changes_and_nullary_literals() {
    let mut voc = blocks();
    let size = voc.lookup("size").unwrap();
    let on = voc.lookup("on").unwrap();
    let block = voc.lookup("block").unwrap();
    let nil = voc.lookup("inhandNil").unwrap();
    let inhand = voc.lookup("inhand").unwrap();
    derived(
        &mut voc,
        "avgSize",
        0,
        Range::Reals,
        Definition::Avg { base: size },
    );
    derived(
        &mut voc,
        "maxSize",
        0,
        Range::Integers,
        Definition::Max { base: size },
    );
    derived(
        &mut voc,
        "sumSize",
        0,
        Range::Integers,
        Definition::Sum { base: size },
    );
    derived(
        &mut voc,
        "holding",
        0,
        Range::Integers,
        Definition::FunctionReward {
            value: Value(5.0),
            body: vec![pos(inhand, &[X])],
        },
    );
    derived(
        &mut voc,
        "stacked",
        1,
        Range::Integers,
        Definition::FunctionReward {
            value: Value(2.0),
            body: vec![pos(on, &[X, Y]), pos(block, &[Y])],
        },
    );
    derived(
        &mut voc,
        "sizeChange",
        1,
        Range::Integers,
        Definition::FunctionChange { base: size },
    );
    // A 0-ary derived literal in a body.
    derived(
        &mut voc,
        "free",
        1,
        Range::Binary,
        exists(vec![pos(block, &[X]), pos(nil, &[])]),
    );
    derived(
        &mut voc,
        "busy",
        0,
        Range::Binary,
        exists(vec![neg(nil, &[])]),
    );
    let d = Deriver::new(&voc).unwrap();
    assert!(d.needs_previous());

    let got = derive_text(
        &mut voc,
        "table(1) block(2) block(3) size(1)=4 size(2)=1 size(3)=2 on(2 1) on(3 2)",
    );
    for f in [
        "avgSize()=2.3333333333333335",
        "maxSize()=4",
        "sumSize()=7",
        "holding()=0",
        "stacked(1)=0",
        "stacked(2)=0",
        "stacked(3)=2",
        "sizeChange(1)=0",
        "sizeChange(2)=0",
        "free(2)",
        "free(3)",
    ] {
        assert!(got.contains(f), "{f} missing from {got:?}");
    }
    assert!(!got.contains("busy()"));
    let got = derive_text(&mut voc, "block(2) inhand(2)");
    assert!(got.contains("holding()=5") && got.contains("busy()") && got.contains("sumSize()=0"));
    assert!(
        !got.iter()
            .any(|f| f.starts_with("avgSize") || f.starts_with("maxSize") || f.starts_with("free"))
    );
    // With a previous state: post − pre where both are defined, else 0.
    let mut v2 = voc.clone();
    let prev_facts = parse(&mut v2, "size(1)=4 size(2)=3");
    let prev = State::new(d.derive(&v2, prev_facts).unwrap()).unwrap();
    let facts = parse(&mut v2, "size(1)=1 size(2)=3 size(3)=2");
    let out = d
        .derive_with_previous(&v2, facts, Some(prev.view()))
        .unwrap();
    let got = derived_text(&v2, &out);
    for f in ["sizeChange(1)=-3", "sizeChange(2)=0", "sizeChange(3)=0"] {
        assert!(got.contains(f), "{f} missing from {got:?}");
    }
    // Empty states.
    let out = d.derive(&voc, Vec::new()).unwrap();
    let got = derived_text(&voc, &out);
    assert!(
        got.contains("inhandNil()")
            && got.contains("sum_height()=0")
            && got.contains("holding()=0")
    );
}

#[test]
fn universal_conjunctions_quantify_positive_free_variables_too() {
    let mut voc = Vocabulary::new();
    let a = prim(&mut voc, "a", 1);
    let e = prim(&mut voc, "e", 2);
    let w = func(&mut voc, "w", 1);
    // everyone(X) <- All Y: e(X Y); small(X, Y) <- All: -e(X Y) w(Z) < 3.
    derived(
        &mut voc,
        "everyone",
        1,
        Range::Binary,
        all(vec![pos(e, &[X, Y])]),
    );
    derived(
        &mut voc,
        "apart",
        2,
        Range::Binary,
        all(vec![neg(e, &[X, Y]), cmp(w, &[Z], Cmp::Lt, 3.0)]),
    );
    derived(&mut voc, "allA", 0, Range::Binary, all(vec![pos(a, &[X])]));
    let got = derive_text(&mut voc, "a(1) a(2) e(1 1) e(1 2) e(2 1) w(1)=0 w(2)=2");
    assert!(got.contains("everyone(1)") && !got.contains("everyone(2)"));
    // Pairwise distinct arguments only; e(2 2) is absent but (2 2) is not a tuple.
    assert!(!got.iter().any(|f| f.starts_with("apart(")), "{got:?}");
    assert!(got.contains("allA()"));
    let got = derive_text(&mut voc, "a(1) a(2) e(1 1) w(1)=0 w(2)=2");
    assert!(got.contains("apart(1 2)") && got.contains("apart(2 1)"));
    let got = derive_text(&mut voc, "a(1) e(1 2) w(1)=0 w(2)=2");
    assert!(!got.contains("allA()"));
    let got = derive_text(&mut voc, "a(1) e(2 2) w(1)=0 w(2)=7");
    assert!(
        !got.iter().any(|f| f.starts_with("apart(")),
        "w(2)=7 violates w(Z)<3"
    );
}

// -----------------------------------------------------------------------
// Counts: parity with libPRADA for arity 1.

/// libPRADA's count (reason::derive_count): listed literals of the base
/// symbol whose argument at the own variable's position equals t.
fn ref_count(state: &[(u32, u32)], t: u32, own_pos: usize) -> usize {
    state
        .iter()
        .filter(|&&(a, b)| if own_pos == 0 { a == t } else { b == t })
        .count()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn arity_one_counts_agree_with_libprada(edges in prop::collection::vec((0u32..6, 0u32..6), 0..20)) {
        let mut voc = Vocabulary::new();
        let r = prim(&mut voc, "r", 2);
        let left = derived(&mut voc, "numLeft", 1, Range::Integers, Definition::Count { body: pos(r, &[Y, X]) });
        let right = derived(&mut voc, "numRight", 1, Range::Integers, Definition::Count { body: pos(r, &[X, Y]) });
        let d = Deriver::new(&voc).unwrap();
        let facts: Vec<Fact> = edges.iter().map(|&(a, b)| Fact::pred(r, [ObjectId(a), ObjectId(b)])).collect();
        let mut uniq = edges.clone();
        uniq.sort();
        uniq.dedup();
        let out = d.derive(&voc, facts).unwrap();
        let state = State::new(out).unwrap();
        let view = state.view();
        for &o in view.objects() {
            prop_assert_eq!(view.value(left, &[o]), Some(Value(ref_count(&uniq, o.0, 1) as f64)));
            prop_assert_eq!(view.value(right, &[o]), Some(Value(ref_count(&uniq, o.0, 0) as f64)));
        }
        prop_assert_eq!(view.count(left), view.objects().len());
    }

    #[test]
    fn datalog_closure_equals_transclosure(edges in prop::collection::vec((0u32..8, 0u32..8), 0..24)) {
        let (voc, tc, above) = datalog();
        let on = voc.lookup("on").unwrap();
        let d = Deriver::new(&voc).unwrap();
        let facts: Vec<Fact> = edges.iter().map(|&(a, b)| Fact::pred(on, [ObjectId(a), ObjectId(b)])).collect();
        let out = d.derive(&voc, facts).unwrap();
        let of = |s: SymbolId| -> Vec<_> { out.iter().filter(|f| f.atom.symbol == s).map(|f| f.atom.args.clone()).collect() };
        prop_assert_eq!(of(tc), of(above));
    }
}
