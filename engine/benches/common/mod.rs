//! The 10-box chain world shared by the benchmarks: the vocabulary of the
//! reference's `tasksensitive_example/symbols.dat` (a transitive closure, two
//! counts, two conjunctions over counts) plus 21 pair conjunctions, and 64
//! states of 10 boxes in a row with varying sizes and joints.

use relkin_engine::{
    Atom, Cmp, Definition, Deriver, ExperienceSet, Fact, GroundAtom, Literal, ObjectId, Quantifier,
    Range, SymbolId, SymbolKind, Term, Value, VarId, Vocabulary,
};

pub const BOXES: u32 = 10;
pub const STATES: u32 = 64;

fn var(i: u32) -> Term {
    Term::var(VarId(i))
}

fn pos(s: SymbolId, vars: &[u32]) -> Literal {
    Literal::pos(Atom::new(s, vars.iter().map(|&i| var(i))))
}

fn neg(s: SymbolId, vars: &[u32]) -> Literal {
    Literal::neg(Atom::new(s, vars.iter().map(|&i| var(i))))
}

fn exists(body: Vec<Literal>) -> Definition {
    Definition::Conjunction {
        quantifier: Quantifier::Exists,
        body,
    }
}

fn derived(
    voc: &mut Vocabulary,
    name: &str,
    arity: u32,
    range: Range,
    def: Definition,
) -> SymbolId {
    let id = voc
        .declare(name, arity, SymbolKind::Derived, range)
        .expect("fresh symbol");
    voc.set_definition(id, def);
    id
}

/// The chain vocabulary with 21 extra pair conjunctions.
pub fn vocabulary() -> Vocabulary {
    let mut voc = Vocabulary::new();
    for a in ["push_left", "push_right", "push_forward", "push_backward"] {
        voc.declare(a, 1, SymbolKind::Action, Range::Binary)
            .expect("fresh symbol");
    }
    let prim = |voc: &mut Vocabulary, name: &str, arity: u32| {
        voc.declare(name, arity, SymbolKind::Primitive, Range::Binary)
            .expect("fresh symbol")
    };
    let joints = [
        prim(&mut voc, "rig", 2),
        prim(&mut voc, "rev", 2),
        prim(&mut voc, "prism", 2),
    ];
    prim(&mut voc, "box", 1);
    let sizes = [
        prim(&mut voc, "small", 1),
        prim(&mut voc, "middle", 1),
        prim(&mut voc, "big", 1),
    ];
    let right_of = prim(&mut voc, "rightOf", 2);
    let nb = prim(&mut voc, "neighbor", 2);
    let right = derived(
        &mut voc,
        "right",
        2,
        Range::Binary,
        Definition::TransClosure { base: right_of },
    );
    let count = |voc: &mut Vocabulary, name: &str, body: Literal| {
        derived(voc, name, 1, Range::Integers, Definition::Count { body })
    };
    let nl = count(&mut voc, "numLeft", pos(right, &[1, 0]));
    let nr = count(&mut voc, "numRight", pos(right, &[0, 1]));
    for (name, f) in [("leftMost", nl), ("rightMost", nr)] {
        let body = vec![Literal::Cmp {
            atom: Atom::new(f, [var(0)]),
            cmp: Cmp::Eq,
            value: Value(0.0),
        }];
        derived(&mut voc, name, 1, Range::Binary, exists(body));
    }
    let mut k = 0;
    let mut pair = |voc: &mut Vocabulary, body: Vec<Literal>| {
        derived(voc, &format!("pc{k}"), 2, Range::Binary, exists(body));
        k += 1;
    };
    for &j in &joints {
        for &sz in &sizes {
            pair(&mut voc, vec![pos(j, &[0, 1]), pos(sz, &[1])]);
        }
        pair(&mut voc, vec![pos(j, &[0, 1]), pos(right, &[0, 1])]);
        pair(&mut voc, vec![pos(j, &[0, 2]), pos(nb, &[2, 1])]);
        pair(&mut voc, vec![pos(j, &[0, 1]), neg(nb, &[0, 1])]);
        pair(&mut voc, vec![pos(right, &[0, 1]), neg(j, &[0, 1])]);
    }
    voc
}

/// The primitive facts of state `t`: 10 boxes in a row with varying sizes
/// and joints, sorted (as `ExperienceSet::push` passes them).
pub fn state(voc: &mut Vocabulary, t: u32) -> Vec<Fact> {
    let s = |voc: &Vocabulary, n: &str| voc.lookup(n).expect("symbol");
    let objs: Vec<ObjectId> = (0..BOXES)
        .map(|i| voc.intern_object(&(31 + i).to_string()))
        .collect();
    let mut facts = Vec::new();
    for i in 0..BOXES as usize {
        let o = objs[i];
        facts.push(Fact::pred(s(voc, "box"), [o]));
        let size = ["small", "middle", "big"][(i + t as usize) % 3];
        facts.push(Fact::pred(s(voc, size), [o]));
        if let Some(&p) = objs.get(i + 1) {
            let j = s(voc, ["rig", "rev", "prism"][(i * 7 + t as usize) % 3]);
            for (a, b) in [(o, p), (p, o)] {
                facts.push(Fact::pred(j, [a, b]));
                facts.push(Fact::pred(s(voc, "neighbor"), [a, b]));
            }
            facts.push(Fact::pred(s(voc, "rightOf"), [o, p]));
        }
    }
    facts.sort();
    facts
}

/// The world, ready to measure.
pub struct World {
    /// The vocabulary (with the states' objects).
    pub voc: Vocabulary,
    /// Its deriver.
    pub deriver: Deriver,
    /// The primitive facts of the 64 states.
    pub states: Vec<Vec<Fact>>,
    /// Their derivations.
    pub derived: Vec<Vec<Fact>>,
}

/// Build the world and derive its states once.
pub fn world() -> World {
    let mut voc = vocabulary();
    let states: Vec<Vec<Fact>> = (0..STATES).map(|t| state(&mut voc, t)).collect();
    let deriver = Deriver::new(&voc).expect("chain definitions");
    let derived = states
        .iter()
        .map(|s| deriver.derive(&voc, s.clone()).expect("derivation"))
        .collect();
    World {
        voc,
        deriver,
        states,
        derived,
    }
}

/// Push one experience per state (`push_left` of its first object, to the
/// next state).
pub fn push_experiences(w: &World, set: &mut ExperienceSet) {
    let act = w.voc.lookup("push_left").expect("action");
    for (t, s) in w.states.iter().enumerate() {
        let next = w.states[(t + 1) % w.states.len()].clone();
        let a = GroundAtom::new(act, [s[0].atom.args[0]]);
        set.push(&w.voc, &w.deriver, s.clone(), a, next, [0.0], 1.0)
            .expect("experience");
    }
}
