//! Seeded blocks-world problems over the planner fixture's vocabulary
//! (`table`, `block`, `ball`, `on`, `upright`, `size`, …), for the
//! benchmarks and tests: `n` objects (about 60% blocks, the rest balls) on
//! a table, stacked into random towers (only blocks carry objects), every
//! object upright, and a goal like the demo's — a ball or block on a block
//! on a block, `on(a b) on(b c)` over three objects with nothing on them —
//! that four steps can reach (`grab(b) puton(c) grab(a) puton(b)`): planning
//! problems of any size whose difficulty stays that of the demo.

use crate::error::PlanError;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_engine::io::Goal;
use relkin_engine::{Atom, Fact, Literal, ObjectId, SymbolId, Term, Vocabulary};

/// A generated problem.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// The start state's primitive facts.
    pub start: Vec<Fact>,
    /// The goal.
    pub goal: Goal,
}

fn symbol(vocab: &Vocabulary, name: &str) -> Result<SymbolId, PlanError> {
    vocab
        .lookup(name)
        .ok_or_else(|| PlanError::parameter(format!("the vocabulary has no `{name}`")))
}

/// A problem with `n ≥ 3` objects (named `b1`…, the table `table`), from
/// `seed`; objects are interned into `vocab`.
pub fn problem(vocab: &mut Vocabulary, n: usize, seed: u64) -> Result<Problem, PlanError> {
    if n < 3 {
        return Err(PlanError::parameter("a blocks problem needs 3 objects"));
    }
    let [table, block, ball, on, upright, size] =
        ["table", "block", "ball", "on", "upright", "size"].map(|s| symbol(vocab, s));
    let (table, block, ball, on, upright, size) = (table?, block?, ball?, on?, upright?, size?);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let t = vocab.intern_object("table");
    let objs: Vec<ObjectId> = (1..=n)
        .map(|i| vocab.intern_object(&format!("b{i}")))
        .collect();
    // At least three blocks, so that a goal tower exists.
    let is_block: Vec<bool> = (0..n).map(|i| i < 3 || rng.random_bool(0.6)).collect();
    let mut facts = vec![Fact::pred(table, [t]), Fact::func(size, [t], 4i64)];
    // Tops of the towers that can carry something (blocks).
    let mut tops: Vec<usize> = Vec::new();
    let mut below: Vec<Option<usize>> = vec![None; n];
    let mut order: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        order.swap(i, rng.random_range(0..=i));
    }
    for &i in &order {
        let o = objs[i];
        facts.push(Fact::pred(if is_block[i] { block } else { ball }, [o]));
        facts.push(Fact::pred(upright, [o]));
        facts.push(Fact::func(size, [o], rng.random_range(1..=2i64)));
        let support = if !tops.is_empty() && rng.random_bool(0.5) {
            let k = rng.random_range(0..tops.len());
            Some(tops.swap_remove(k))
        } else {
            None
        };
        below[i] = support;
        facts.push(Fact::pred(on, [o, support.map_or(t, |s| objs[s])]));
        if is_block[i] {
            tops.push(i);
        }
    }
    // Objects with nothing on them.
    let clear: Vec<usize> = (0..n).filter(|&i| !below.contains(&Some(i))).collect();
    let blocks: Vec<usize> = clear.iter().copied().filter(|&i| is_block[i]).collect();
    if blocks.len() < 2 || clear.len() < 3 {
        // Unlucky towers: try the next seed.
        return problem(vocab, n, seed.wrapping_add(0x5eed));
    }
    let goal = loop {
        let c = blocks[rng.random_range(0..blocks.len())];
        let b = blocks[rng.random_range(0..blocks.len())];
        let a = clear[rng.random_range(0..clear.len())];
        if a == b || b == c || a == c {
            continue;
        }
        let lit = |x: usize, y: usize| {
            Literal::pos(Atom::new(on, [Term::obj(objs[x]), Term::obj(objs[y])]))
        };
        break Goal::All(vec![lit(a, b), lit(b, c)]);
    };
    facts.sort();
    Ok(Problem { start: facts, goal })
}
