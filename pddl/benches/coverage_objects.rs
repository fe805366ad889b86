//! Coverage on large domain states: ns per (rule, state) covering test for
//! blocks-world states with 10, 50, 200 and 1,000 blocks (random piles of
//! 1–4 blocks, one robot), as the learner and the benchmark run it (the
//! rule's query compiled once, the action bound, unique mode with "dref ≠
//! action object", stop at the second solution).
//!
//! The rules: the exact rules of the exploding-blocks domain of the tests
//! (`tests/fixtures/pddl/boom.pddl`, types, negations, the robot as a
//! deictic reference) and four learned-style contexts whose deictic
//! references follow `on` up and down a pile.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_engine::{
    Atom, Deriver, GroundAtom, Literal, ObjectId, StateId, StatePool, Term, VarId, Vocabulary,
};
use relkin_pddl::{Domain, State};
use relkin_rules::Rule;
use relkin_rules::coverage::{NoStats, RuleQuery};
use std::hint::black_box;

/// A blocks state: `n` blocks in random piles of 1–4, one robot.
fn state(d: &Domain, n: usize, rng: &mut ChaCha8Rng) -> State {
    let v = &d.vocab;
    let s = |x: &str| v.lookup(x).unwrap();
    let robot = v.lookup_object("robot").unwrap();
    let mut atoms = vec![
        GroundAtom::new(s("robot"), [robot]),
        GroundAtom::new(s("handempty"), [robot]),
    ];
    let blocks: Vec<ObjectId> = (0..n)
        .map(|i| v.lookup_object(&format!("b{i}")).unwrap())
        .collect();
    let mut i = 0;
    while i < n {
        let h = rng.random_range(1..=4usize).min(n - i);
        atoms.push(GroundAtom::new(s("ontable"), [blocks[i]]));
        for k in 0..h {
            atoms.push(GroundAtom::new(s("block"), [blocks[i + k]]));
            if k > 0 {
                atoms.push(GroundAtom::new(s("on"), [blocks[i + k], blocks[i + k - 1]]));
            }
        }
        atoms.push(GroundAtom::new(s("clear"), [blocks[i + h - 1]]));
        if rng.random_bool(0.1) {
            atoms.push(GroundAtom::new(s("destroyed"), [blocks[i]]));
        }
        i += h;
    }
    State::new(atoms)
}

fn lit(v: &Vocabulary, name: &str, args: &[u32], positive: bool) -> Literal {
    let atom = Atom::new(
        v.lookup(name).unwrap(),
        args.iter().map(|&i| Term::var(VarId(i))),
    );
    if positive {
        Literal::pos(atom)
    } else {
        Literal::neg(atom)
    }
}

/// Learned-style rules: deictic references along the piles.
fn learned(v: &Vocabulary) -> Vec<Rule> {
    let act = |name: &str, k: usize| Rule::action_pattern(v.lookup(name).unwrap(), k);
    let rule = |action: Atom, context: Vec<Literal>| Rule {
        action,
        context,
        outcomes: Vec::new(),
        noise: 1.0,
        noise_reward: None,
    };
    vec![
        rule(
            act("pickup", 1),
            vec![lit(v, "on", &[1, 0], true), lit(v, "clear", &[1], true)],
        ),
        rule(
            act("pickup", 1),
            vec![lit(v, "on", &[0, 1], true), lit(v, "on", &[1, 2], true)],
        ),
        rule(
            act("stack", 2),
            vec![lit(v, "on", &[2, 1], true), lit(v, "clear", &[0], false)],
        ),
        rule(
            act("pickup", 1),
            vec![lit(v, "holding", &[1], true), lit(v, "clear", &[0], false)],
        ),
    ]
}

fn bench(c: &mut Criterion) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/pddl/boom.pddl");
    let mut g = c.benchmark_group("coverage_objects");
    g.sample_size(10);
    for n in [10usize, 50, 200, 1000] {
        let mut d = Domain::load(&path).unwrap();
        for i in 0..n {
            d.vocab.intern_object(&format!("b{i}"));
        }
        d.vocab.intern_object("robot");
        let deriver = Deriver::new(&d.vocab).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
        let states = (20_000 / n).max(50);
        let mut pool = StatePool::new();
        let mut actions: Vec<(StateId, Vec<ObjectId>)> = Vec::new();
        for _ in 0..states {
            let s = state(&d, n, &mut rng);
            let facts = deriver.derive(&d.vocab, s.facts()).unwrap();
            let id = pool.push_sorted(&facts).unwrap();
            let b = |rng: &mut ChaCha8Rng| {
                d.vocab
                    .lookup_object(&format!("b{}", rng.random_range(0..n)))
                    .unwrap()
            };
            let (x, y) = (b(&mut rng), b(&mut rng));
            actions.push((id, vec![x, y]));
        }
        let mut rules: Vec<Rule> = d.rules().unwrap().rules.clone();
        rules.extend(learned(&d.vocab));
        let queries: Vec<(RuleQuery, usize, relkin_engine::SymbolId)> = rules
            .iter()
            .map(|r| {
                (
                    RuleQuery::new(r, false, &NoStats).unwrap(),
                    r.action.args.len(),
                    r.action.symbol,
                )
            })
            .collect();
        let tests = (states * queries.len()) as u64;
        let run = || {
            let mut unique = 0usize;
            for (id, args) in &actions {
                let view = pool.view(*id);
                for (q, k, sym) in &queries {
                    let a = GroundAtom::new(*sym, args[..*k].iter().copied());
                    unique += usize::from(q.unique(view, &a).is_some());
                }
            }
            unique
        };
        eprintln!(
            "{n} blocks: {states} states of {:.0} facts, {} rules, {tests} tests, {} unique",
            pool.ids().map(|i| pool.view(i).num_facts()).sum::<usize>() as f64 / states as f64,
            queries.len(),
            run()
        );
        g.throughput(Throughput::Elements(tests));
        g.bench_with_input(BenchmarkId::new("blocks", n), &n, |b, _| {
            b.iter(|| black_box(run()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
