//! The blocks, chain and scale worlds of the libPRADA fixtures.

use super::*;

// -----------------------------------------------------------------------
// Blocks world (test/relational_learn/symbols.dat).

/// The actions and first primitives of the blocks and scale worlds, in
/// their declaration order; returns `(table, on, inhand)`.
fn blocks_prims(voc: &mut Vocabulary) -> (SymbolId, SymbolId, SymbolId) {
    voc.declare("grab", 1, SymbolKind::Action, Range::Binary)
        .unwrap();
    voc.declare("puton", 1, SymbolKind::Action, Range::Binary)
        .unwrap();
    let table = prim(voc, "table", 1);
    prim(voc, "block", 1);
    prim(voc, "ball", 1);
    let on = prim(voc, "on", 2);
    let inhand = prim(voc, "inhand", 1);
    (table, on, inhand)
}

/// The derived symbols the blocks and scale worlds share; returns
/// `(clear, above, aboveNotable)`.
fn blocks_derived(
    voc: &mut Vocabulary,
    (table, on, inhand): (SymbolId, SymbolId, SymbolId),
) -> (SymbolId, SymbolId, SymbolId) {
    // clear 1 conjunction binary <-- All Y -on(Y X)
    let clear = derived(voc, "clear", 1, Range::Binary, all(vec![neg(on, &[Y, X])]));
    // inhandNil 0 conjunction binary <-- All X -inhand(X)
    derived(
        voc,
        "inhandNil",
        0,
        Range::Binary,
        all(vec![neg(inhand, &[X])]),
    );
    // above 2 transclosure binary <-- + on
    let above = derived(
        voc,
        "above",
        2,
        Range::Binary,
        Definition::TransClosure { base: on },
    );
    // aboveNotable 2 conjunction binary <-- above(X Y) -table(Y)
    let an = derived(
        voc,
        "aboveNotable",
        2,
        Range::Binary,
        exists(vec![pos(above, &[X, Y]), neg(table, &[Y])]),
    );
    (clear, above, an)
}

/// `relational_learn/symbols.dat`, built by hand.
pub(super) fn blocks() -> Vocabulary {
    let mut voc = Vocabulary::new();
    let base = blocks_prims(&mut voc);
    prim(&mut voc, "upright", 1);
    prim(&mut voc, "out", 1);
    func(&mut voc, "size", 1);
    let (_, _, an) = blocks_derived(&mut voc, base);
    // height 1 count integers <-- Num Y aboveNotable(X Y)
    let height = derived(
        &mut voc,
        "height",
        1,
        Range::Integers,
        Definition::Count {
            body: pos(an, &[X, Y]),
        },
    );
    // sum_height 0 sum integers <-- Sum height
    derived(
        &mut voc,
        "sum_height",
        0,
        Range::Integers,
        Definition::Sum { base: height },
    );
    voc
}

/// `relational_learn/data.dat`, t=0 (with the derived literals the file lists).
const BLOCKS_T0: &str = "table(60) block(65) block(66) block(67) block(68) block(69) block(70) size(60)=4 size(65)=3 size(66)=3 size(67)=3 size(68)=3 size(69)=3 size(70)=3 on(65 60) on(66 60) on(67 60) on(68 60) on(69 68) on(70 69) upright(60) upright(65) upright(66) upright(67) upright(68) upright(69) upright(70) clear(65) clear(66) clear(67) clear(70) inhandNil()";
/// t=1: block 65 in hand.
const BLOCKS_T1: &str = "table(60) block(65) block(66) block(67) block(68) block(69) block(70) size(60)=4 size(65)=3 size(66)=3 size(67)=3 size(68)=3 size(69)=3 size(70)=3 inhand(65) on(66 60) on(67 60) on(68 60) on(69 68) on(70 69) upright(60) upright(66) upright(67) upright(68) upright(69) upright(70) clear(65) clear(66) clear(67) clear(70)";

#[test]
fn blocks_world_first_state_by_hand() {
    let mut voc = blocks();
    let got = derive_text(&mut voc, BLOCKS_T0);
    let want = set(&[
        "clear(65)",
        "clear(66)",
        "clear(67)",
        "clear(70)",
        "inhandNil()",
        "above(65 60)",
        "above(66 60)",
        "above(67 60)",
        "above(68 60)",
        "above(69 68)",
        "above(69 60)",
        "above(70 69)",
        "above(70 68)",
        "above(70 60)",
        "aboveNotable(69 68)",
        "aboveNotable(70 69)",
        "aboveNotable(70 68)",
        "height(60)=0",
        "height(65)=0",
        "height(66)=0",
        "height(67)=0",
        "height(68)=0",
        "height(69)=1",
        "height(70)=2",
        "sum_height()=3",
    ]);
    assert_eq!(got, want);
    // The derived literals the data file lists for clear and inhandNil.
    let mut v2 = blocks();
    let facts = parse(&mut v2, BLOCKS_T0);
    let listed = derived_text(&v2, &facts);
    assert_eq!(
        listed,
        set(&[
            "clear(65)",
            "clear(66)",
            "clear(67)",
            "clear(70)",
            "inhandNil()"
        ])
    );
}

#[test]
fn blocks_world_holding_a_block() {
    let mut voc = blocks();
    let got = derive_text(&mut voc, BLOCKS_T1);
    assert!(!got.contains("inhandNil()"));
    for c in ["clear(65)", "clear(66)", "clear(67)", "clear(70)"] {
        assert!(got.contains(c), "{c}");
    }
    assert!(!got.contains("clear(68)") && !got.contains("clear(60)"));
    assert!(got.contains("height(65)=0") && got.contains("height(70)=2"));
    assert!(got.contains("sum_height()=3"));
    assert!(!got.iter().any(|f| f.starts_with("above(65")));
}

#[test]
fn arity_two_existential_conjunctions_never_relate_an_object_to_itself() {
    let mut voc = blocks();
    let on = voc.lookup("on").unwrap();
    // Free variables must be distinct from the arguments too.
    derived(
        &mut voc,
        "onOn",
        2,
        Range::Binary,
        exists(vec![pos(on, &[X, Z]), pos(on, &[Z, Y])]),
    );
    derived(
        &mut voc,
        "onThen",
        2,
        Range::Binary,
        exists(vec![pos(on, &[X, Y]), pos(on, &[Y, Z])]),
    );
    let dl = Definition::Clauses(vec![vec![pos(on, &[X, Z]), pos(on, &[Z, Y])]]);
    derived(&mut voc, "onOnDl", 2, Range::Binary, dl);
    // A cycle: above(a a) holds, aboveNotable(a a) must not.
    let got = derive_text(
        &mut voc,
        "block(1) block(2) block(3) on(1 2) on(2 1) on(2 3)",
    );
    for x in ["1", "2"] {
        assert!(got.contains(&format!("above({x} {x})")));
        assert!(!got.contains(&format!("aboveNotable({x} {x})")));
    }
    assert!(got.contains("aboveNotable(1 2)") && got.contains("aboveNotable(2 1)"));
    assert!(got.contains("aboveNotable(1 3)") && got.contains("aboveNotable(2 3)"));
    assert!(!got.iter().any(|f| f.starts_with("aboveNotable(3")));
    // onOn(X Y) <- on(X Z) on(Z Y): only 1 -> 2 -> 3 has X, Y, Z distinct.
    let on_on: Vec<_> = got.iter().filter(|f| f.starts_with("onOn(")).collect();
    assert_eq!(on_on, vec!["onOn(1 3)"]);
    // onThen(X Y) <- on(X Y) on(Y Z): (1 2) via Z = 3; (2 1) would need Z ∉ {2, 1}.
    let then: Vec<_> = got.iter().filter(|f| f.starts_with("onThen(")).collect();
    assert_eq!(then, vec!["onThen(1 2)"]);
    // The Datalog version has no distinctness rule.
    let dl: Vec<_> = got.iter().filter(|f| f.starts_with("onOnDl(")).collect();
    assert_eq!(dl, vec!["onOnDl(1 1)", "onOnDl(1 3)", "onOnDl(2 2)"]);
}

// -----------------------------------------------------------------------
// Chain world (test/tasksensitive_example/symbols.dat).

fn chain() -> Vocabulary {
    let mut voc = Vocabulary::new();
    for a in [
        "push_backward",
        "push_down",
        "push_forward",
        "push_left",
        "push_right",
        "push_up",
    ] {
        voc.declare(a, 1, SymbolKind::Action, Range::Binary)
            .unwrap();
    }
    voc.declare("doNothing", 0, SymbolKind::Action, Range::Binary)
        .unwrap();
    for p in ["prism", "rev", "rig", "undef", "uncert"] {
        prim(&mut voc, p, 2);
    }
    for p in ["box", "sphere", "small", "middle", "big"] {
        prim(&mut voc, p, 1);
    }
    let right_of = prim(&mut voc, "rightOf", 2);
    prim(&mut voc, "above", 2);
    prim(&mut voc, "infrontOf", 2);
    prim(&mut voc, "reward", 0);
    voc.declare(
        "color",
        1,
        SymbolKind::Primitive,
        Range::IntegerSet((0..=5).collect()),
    )
    .unwrap();
    prim(&mut voc, "neighbor", 2);
    // right 2 transclosure binary <-- + rightOf
    let right = derived(
        &mut voc,
        "right",
        2,
        Range::Binary,
        Definition::TransClosure { base: right_of },
    );
    // numLeft 1 count integers <-- Num Y right(Y X)
    derived(
        &mut voc,
        "numLeft",
        1,
        Range::Integers,
        Definition::Count {
            body: pos(right, &[Y, X]),
        },
    );
    // numRight 1 count integers <-- Num Y right(X Y)
    let nr = derived(
        &mut voc,
        "numRight",
        1,
        Range::Integers,
        Definition::Count {
            body: pos(right, &[X, Y]),
        },
    );
    // rightMost 1 conjunction binary <-- numRight(X)=0
    derived(
        &mut voc,
        "rightMost",
        1,
        Range::Binary,
        exists(vec![cmp(nr, &[X], Cmp::Eq, 0.0)]),
    );
    voc
}

#[test]
fn chain_world_first_state() {
    let mut voc = chain();
    let got = derive_text(
        &mut voc,
        "rig(31 32) rig(32 31) rig(32 33) rig(33 32) middle(31) middle(32) big(33) rightOf(31 32) rightOf(32 33) neighbor(31 32) neighbor(32 33)",
    );
    let want = set(&[
        "right(31 32)",
        "right(31 33)",
        "right(32 33)",
        "numLeft(31)=0",
        "numLeft(32)=1",
        "numLeft(33)=2",
        "numRight(31)=2",
        "numRight(32)=1",
        "numRight(33)=0",
        "rightMost(33)",
    ]);
    assert_eq!(got, want);
    let d = Deriver::new(&voc).unwrap();
    // right; counts; rightMost reads a count of the same stratum.
    assert_eq!(d.num_levels(), 3);
}

// -----------------------------------------------------------------------
// Scale world (test/relational_nonBinarySymbols/scaleSymbols.dat).

fn scale() -> Vocabulary {
    let mut voc = Vocabulary::new();
    let base = blocks_prims(&mut voc);
    prim(&mut voc, "out", 1);
    voc.declare(
        "size",
        1,
        SymbolKind::Primitive,
        Range::IntegerSet(vec![1, 2, 3, 4]),
    )
    .unwrap();
    prim(&mut voc, "scale", 1);
    let pan = prim(&mut voc, "scalePan", 1);
    let part1 = prim(&mut voc, "scalePart1", 2);
    let part2 = prim(&mut voc, "scalePart2", 2);
    voc.declare(
        "scaleBalance",
        1,
        SymbolKind::Primitive,
        Range::IntegerSet(vec![1, 2, 3, 4, 5]),
    )
    .unwrap();
    let (clear, above, an) = blocks_derived(&mut voc, base);
    derived(
        &mut voc,
        "aboveScalePan",
        1,
        Range::Binary,
        exists(vec![pos(above, &[X, Y]), pos(pan, &[Y])]),
    );
    derived(
        &mut voc,
        "aboveScalePart1",
        2,
        Range::Binary,
        exists(vec![
            pos(above, &[X, Z]),
            pos(clear, &[X]),
            pos(part1, &[Z, Y]),
        ]),
    );
    derived(
        &mut voc,
        "aboveScalePart2",
        2,
        Range::Binary,
        exists(vec![
            pos(above, &[X, Z]),
            pos(clear, &[X]),
            pos(part2, &[Z, Y]),
        ]),
    );
    // numAbove 1 count integers <-- Num Y aboveNotable(Y X)
    let num_above = derived(
        &mut voc,
        "numAbove",
        1,
        Range::Integers,
        Definition::Count {
            body: pos(an, &[Y, X]),
        },
    );
    // scaleTowerDiff 1 function_difference integers <-- numAbove(Y) numAbove(Z) scalePart1(Y X) scalePart2(Z X)
    derived(
        &mut voc,
        "scaleTowerDiff",
        1,
        Range::Integers,
        Definition::FunctionDifference {
            first: atom(num_above, &[Y]),
            second: atom(num_above, &[Z]),
            restriction: vec![pos(part1, &[Y, X]), pos(part2, &[Z, X])],
        },
    );
    voc
}

#[test]
fn scale_world_equals_the_reference_output() {
    let mut nonzero = 0;
    for line in [SCALE_LINE_1, SCALE_LINE_3, SCALE_LINE_9, SCALE_LINE_25] {
        let mut voc = scale();
        let facts = parse(&mut voc, line);
        let printed = derived_text(&voc, &facts);
        let d = Deriver::new(&voc).unwrap();
        // Derived literals in the input are discarded and recomputed.
        let out = d.derive(&voc, facts).unwrap();
        let got = derived_text(&voc, &out);
        assert_eq!(got, printed);
        nonzero += got
            .iter()
            .filter(|f| f.starts_with("scaleTowerDiff") && !f.ends_with("=0"))
            .count();
    }
    // Lines 9 and 25 have towers of different heights (−1 and −2).
    assert!(nonzero >= 2);
    let mut voc = scale();
    let got = derive_text(&mut voc, SCALE_LINE_25);
    assert!(got.contains("scaleTowerDiff(71)=-2"), "{got:?}");
}

#[test]
fn function_difference_counts_undefined_as_zero_and_keeps_the_first_value() {
    let mut voc = Vocabulary::new();
    let f = func(&mut voc, "f", 1);
    let p = prim(&mut voc, "p", 2);
    let q = prim(&mut voc, "q", 2);
    derived(
        &mut voc,
        "d",
        1,
        Range::Integers,
        Definition::FunctionDifference {
            first: atom(f, &[Y]),
            second: atom(f, &[Z]),
            restriction: vec![pos(p, &[Y, X]), pos(q, &[Z, X])],
        },
    );
    // d(s) = f(b) - f(a) = 5 - 2; d(t) = f(c) - f(a) with f(c) undefined = -2;
    // d(u) has two substitutions (Z = a and Z = b): one value only.
    let got = derive_text(
        &mut voc,
        "f(a)=2 f(b)=5 p(a s) q(b s) p(a t) q(c t) p(a u) q(a u) q(b u)",
    );
    let ds: Vec<_> = got
        .iter()
        .filter(|x| x.starts_with("d("))
        .cloned()
        .collect();
    assert_eq!(ds.len(), 3, "{ds:?}");
    assert!(got.contains("d(s)=3") && got.contains("d(t)=-2"));
    assert!(got.contains("d(u)=0") || got.contains("d(u)=3"));
}

// -----------------------------------------------------------------------
// Lines of `relational_nonBinarySymbols/scaleSamples.dat` (libPRADA fixtures): states
// with the derived literals the reference implementation computed.
const SCALE_LINE_1: &str = "table(60) block(65) block(66) block(67) block(68) block(69) block(82) block(83) block(84) block(85) on(65 60) on(66 60) on(67 60) on(68 60) on(69 60) on(74 72) on(75 73) on(80 78) on(81 79) on(82 65) on(83 66) on(84 67) on(85 68) scale(71) scale(77) scalePan(72) scalePan(73) scalePan(78) scalePan(79) scalePart1(72 71) scalePart1(78 77) scalePart2(73 71) scalePart2(79 77) clear(69) clear(71) clear(74) clear(75) clear(77) clear(80) clear(81) clear(82) clear(83) clear(84) clear(85) inhandNil() above(65 60) above(66 60) above(67 60) above(68 60) above(69 60) above(74 72) above(75 73) above(80 78) above(81 79) above(82 60) above(82 65) above(83 60) above(83 66) above(84 60) above(84 67) above(85 60) above(85 68) aboveNotable(74 72) aboveNotable(75 73) aboveNotable(80 78) aboveNotable(81 79) aboveNotable(82 65) aboveNotable(83 66) aboveNotable(84 67) aboveNotable(85 68) aboveScalePan(74) aboveScalePan(75) aboveScalePan(80) aboveScalePan(81) aboveScalePart1(74 71) aboveScalePart1(80 77) aboveScalePart2(75 71) aboveScalePart2(81 77) size(60)=4 size(65)=1 size(66)=1 size(67)=2 size(68)=2 size(69)=1 size(82)=1 size(83)=1 size(84)=2 size(85)=2 scaleBalance(71)=3 scaleBalance(77)=3 numAbove(60)=0 numAbove(65)=1 numAbove(66)=1 numAbove(67)=1 numAbove(68)=1 numAbove(69)=0 numAbove(71)=0 numAbove(72)=1 numAbove(73)=1 numAbove(74)=0 numAbove(75)=0 numAbove(77)=0 numAbove(78)=1 numAbove(79)=1 numAbove(80)=0 numAbove(81)=0 numAbove(82)=0 numAbove(83)=0 numAbove(84)=0 numAbove(85)=0 scaleTowerDiff(71)=0 scaleTowerDiff(77)=0 ";
const SCALE_LINE_3: &str = "table(60) block(65) block(66) block(67) block(68) block(69) block(82) block(83) block(84) block(85) on(65 60) on(66 60) on(67 60) on(68 60) on(69 60) on(74 72) on(75 73) on(80 78) on(81 79) on(82 65) on(83 66) on(84 67) inhand(85) scale(71) scale(77) scalePan(72) scalePan(73) scalePan(78) scalePan(79) scalePart1(72 71) scalePart1(78 77) scalePart2(73 71) scalePart2(79 77) clear(68) clear(69) clear(71) clear(74) clear(75) clear(77) clear(80) clear(81) clear(82) clear(83) clear(84) clear(85) above(65 60) above(66 60) above(67 60) above(68 60) above(69 60) above(74 72) above(75 73) above(80 78) above(81 79) above(82 60) above(82 65) above(83 60) above(83 66) above(84 60) above(84 67) aboveNotable(74 72) aboveNotable(75 73) aboveNotable(80 78) aboveNotable(81 79) aboveNotable(82 65) aboveNotable(83 66) aboveNotable(84 67) aboveScalePan(74) aboveScalePan(75) aboveScalePan(80) aboveScalePan(81) aboveScalePart1(74 71) aboveScalePart1(80 77) aboveScalePart2(75 71) aboveScalePart2(81 77) size(60)=4 size(65)=1 size(66)=1 size(67)=2 size(68)=2 size(69)=1 size(82)=1 size(83)=1 size(84)=2 size(85)=2 scaleBalance(71)=3 scaleBalance(77)=3 numAbove(60)=0 numAbove(65)=1 numAbove(66)=1 numAbove(67)=1 numAbove(68)=0 numAbove(69)=0 numAbove(71)=0 numAbove(72)=1 numAbove(73)=1 numAbove(74)=0 numAbove(75)=0 numAbove(77)=0 numAbove(78)=1 numAbove(79)=1 numAbove(80)=0 numAbove(81)=0 numAbove(82)=0 numAbove(83)=0 numAbove(84)=0 numAbove(85)=0 scaleTowerDiff(71)=0 scaleTowerDiff(77)=0 ";
const SCALE_LINE_9: &str = "table(60) block(65) block(66) block(67) block(68) block(69) block(82) block(83) block(84) block(85) on(65 60) on(66 60) on(67 60) on(68 60) on(69 74) on(74 72) on(75 73) on(80 78) on(81 79) on(82 65) on(83 66) on(84 67) on(85 84) scale(71) scale(77) scalePan(72) scalePan(73) scalePan(78) scalePan(79) scalePart1(72 71) scalePart1(78 77) scalePart2(73 71) scalePart2(79 77) clear(68) clear(69) clear(71) clear(75) clear(77) clear(80) clear(81) clear(82) clear(83) clear(85) inhandNil() above(65 60) above(66 60) above(67 60) above(68 60) above(69 72) above(69 74) above(74 72) above(75 73) above(80 78) above(81 79) above(82 60) above(82 65) above(83 60) above(83 66) above(84 60) above(84 67) above(85 60) above(85 67) above(85 84) aboveNotable(69 72) aboveNotable(69 74) aboveNotable(74 72) aboveNotable(75 73) aboveNotable(80 78) aboveNotable(81 79) aboveNotable(82 65) aboveNotable(83 66) aboveNotable(84 67) aboveNotable(85 67) aboveNotable(85 84) aboveScalePan(69) aboveScalePan(74) aboveScalePan(75) aboveScalePan(80) aboveScalePan(81) aboveScalePart1(69 71) aboveScalePart1(80 77) aboveScalePart2(75 71) aboveScalePart2(81 77) size(60)=4 size(65)=1 size(66)=1 size(67)=2 size(68)=2 size(69)=1 size(82)=1 size(83)=1 size(84)=2 size(85)=2 scaleBalance(71)=2 scaleBalance(77)=3 numAbove(60)=0 numAbove(65)=1 numAbove(66)=1 numAbove(67)=2 numAbove(68)=0 numAbove(69)=0 numAbove(71)=0 numAbove(72)=2 numAbove(73)=1 numAbove(74)=1 numAbove(75)=0 numAbove(77)=0 numAbove(78)=1 numAbove(79)=1 numAbove(80)=0 numAbove(81)=0 numAbove(82)=0 numAbove(83)=0 numAbove(84)=1 numAbove(85)=0 scaleTowerDiff(71)=-1 scaleTowerDiff(77)=0 ";
const SCALE_LINE_25: &str = "table(60) block(65) block(66) block(67) block(68) block(69) block(82) block(83) block(84) block(85) on(65 69) on(66 60) on(67 60) on(68 60) on(69 74) on(74 72) on(75 73) on(80 78) on(81 79) on(82 60) on(83 65) on(84 75) on(85 60) scale(71) scale(77) scalePan(72) scalePan(73) scalePan(78) scalePan(79) scalePart1(72 71) scalePart1(78 77) scalePart2(73 71) scalePart2(79 77) clear(66) clear(67) clear(68) clear(71) clear(77) clear(80) clear(81) clear(82) clear(83) clear(84) clear(85) inhandNil() above(65 69) above(65 72) above(65 74) above(66 60) above(67 60) above(68 60) above(69 72) above(69 74) above(74 72) above(75 73) above(80 78) above(81 79) above(82 60) above(83 65) above(83 69) above(83 72) above(83 74) above(84 73) above(84 75) above(85 60) aboveNotable(65 69) aboveNotable(65 72) aboveNotable(65 74) aboveNotable(69 72) aboveNotable(69 74) aboveNotable(74 72) aboveNotable(75 73) aboveNotable(80 78) aboveNotable(81 79) aboveNotable(83 65) aboveNotable(83 69) aboveNotable(83 72) aboveNotable(83 74) aboveNotable(84 73) aboveNotable(84 75) aboveScalePan(65) aboveScalePan(69) aboveScalePan(74) aboveScalePan(75) aboveScalePan(80) aboveScalePan(81) aboveScalePan(83) aboveScalePan(84) aboveScalePart1(80 77) aboveScalePart1(83 71) aboveScalePart2(81 77) aboveScalePart2(84 71) size(60)=4 size(65)=1 size(66)=1 size(67)=2 size(68)=2 size(69)=1 size(82)=1 size(83)=1 size(84)=2 size(85)=2 scaleBalance(71)=2 scaleBalance(77)=3 numAbove(60)=0 numAbove(65)=1 numAbove(66)=0 numAbove(67)=0 numAbove(68)=0 numAbove(69)=2 numAbove(71)=0 numAbove(72)=4 numAbove(73)=2 numAbove(74)=3 numAbove(75)=1 numAbove(77)=0 numAbove(78)=1 numAbove(79)=1 numAbove(80)=0 numAbove(81)=0 numAbove(82)=0 numAbove(83)=0 numAbove(84)=0 numAbove(85)=0 scaleTowerDiff(71)=-2 scaleTowerDiff(77)=0 ";
