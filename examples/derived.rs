//! Derived predicates and the θ-subsumption matcher.
//!
//! Declares a small chain vocabulary by hand — a primitive `right(X Y)`
//! ("Y is right of X"), colours, and three derived symbols: `rightTC`, the
//! transitive closure of `right`; `numRight(X)`, the count of boxes right of
//! X; `rightMost(X)`, a conjunction over that count (`numRight(X) == 0`) —
//! derives a five-box state, and matches conjunctive queries against it with
//! [`relkin::engine::Query`]: every solution, a count with a cap, and the
//! unique-solution test the rule learner's covering test uses.
//!
//! Run it with
//!
//! ```sh
//! cargo run --release --example derived
//! ```

use relkin::engine::{
    Atom, Cmp, Definition, Deriver, Fact, Literal, NegationMode, ObjectId, Quantifier, Query,
    Range, State, SymbolKind, Term, Unique, Value, VarId, Vocabulary,
};
use std::error::Error;

fn var(i: u32) -> Term {
    Term::var(VarId(i))
}

fn main() -> Result<(), Box<dyn Error>> {
    let mut v = Vocabulary::new();
    let right = v.declare("right", 2, SymbolKind::Primitive, Range::Binary)?;
    let red = v.declare("red", 1, SymbolKind::Primitive, Range::Binary)?;
    let yellow = v.declare("yellow", 1, SymbolKind::Primitive, Range::Binary)?;

    // rightTC = transitive closure of right.
    let tc = v.declare("rightTC", 2, SymbolKind::Derived, Range::Binary)?;
    v.set_definition(tc, Definition::TransClosure { base: right });
    // numRight(X) = #{Y : rightTC(X Y)} (the free variable Y is counted).
    let num_right = v.declare("numRight", 1, SymbolKind::Derived, Range::Integers)?;
    v.set_definition(
        num_right,
        Definition::Count {
            body: Literal::pos(Atom::new(tc, [var(0), var(1)])),
        },
    );
    // rightMost(X) <=> numRight(X) == 0.
    let right_most = v.declare("rightMost", 1, SymbolKind::Derived, Range::Binary)?;
    v.set_definition(
        right_most,
        Definition::Conjunction {
            quantifier: Quantifier::Exists,
            body: vec![Literal::Cmp {
                atom: Atom::new(num_right, [var(0)]),
                cmp: Cmp::Eq,
                value: Value(0.0),
            }],
        },
    );

    // Five boxes b1 … b5 in a row; b2 and b4 red, b3 yellow.
    let boxes: Vec<ObjectId> = (1..=5).map(|i| v.intern_object(&format!("b{i}"))).collect();
    let mut facts: Vec<Fact> = boxes
        .windows(2)
        .map(|w| Fact::pred(right, [w[0], w[1]]))
        .collect();
    facts.push(Fact::pred(red, [boxes[1]]));
    facts.push(Fact::pred(red, [boxes[3]]));
    facts.push(Fact::pred(yellow, [boxes[2]]));

    let deriver = Deriver::new(&v)?;
    let all = deriver.derive(&v, facts.clone())?;
    println!(
        "{} primitive facts, {} after derivation ({} derivation levels)",
        facts.len(),
        all.len(),
        deriver.num_levels()
    );
    let state = State::new(all)?;
    let s = state.view();
    for &b in &boxes {
        let n = s.value(num_right, &[b]).map_or(0.0, |x| x.0);
        println!(
            "  {}: numRight {n}, rightMost {}",
            v.object_name(b),
            s.contains(right_most, &[b])
        );
    }

    let name = |o: &ObjectId| v.object_name(*o).to_string();

    // All solutions of: rightTC(X Y), red(Y), -yellow(X)  (X = var 0, Y = var 1).
    let q = Query::new(
        &[
            Literal::pos(Atom::new(tc, [var(0), var(1)])),
            Literal::pos(Atom::new(red, [var(1)])),
            Literal::neg(Atom::new(yellow, [var(0)])),
        ],
        2,
        &[],
        NegationMode::Existential,
    )?;
    let mut binding = q.new_binding();
    println!("\nrightTC(X Y), red(Y), -yellow(X):");
    for sol in q.solutions(s, &mut binding) {
        println!("  X = {}, Y = {}", name(&sol[0]), name(&sol[1]));
    }
    println!(
        "  count (cap 3): {}, count: {}",
        q.count(s, &mut binding, 3),
        q.count(s, &mut binding, usize::MAX)
    );

    // With X bound (as an action argument binds it): is there exactly one
    // red box right of X? `unique` stops at the second solution.
    let q = Query::new(
        &[
            Literal::pos(Atom::new(tc, [var(0), var(1)])),
            Literal::pos(Atom::new(red, [var(1)])),
            Literal::Distinct(var(0), var(1)),
        ],
        2,
        &[VarId(0)],
        NegationMode::Existential,
    )?;
    println!("\nunique Y with rightTC(X Y), red(Y), for each X:");
    let mut out = q.new_binding();
    for &b in &boxes {
        let mut binding = q.new_binding();
        binding[0] = b;
        let answer = match q.unique(s, &mut binding, &mut out) {
            Unique::None => "none".to_string(),
            Unique::One => format!("exactly one: {}", name(&out[1])),
            Unique::Many => "several".to_string(),
        };
        println!("  X = {}: {answer}", v.object_name(b));
    }
    Ok(())
}
