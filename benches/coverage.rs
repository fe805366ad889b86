//! Coverage benchmark: θ-subsumption tests of 4–8-literal contexts with 1–3
//! deictic references against 10,000 states of 10-box chains in the chain
//! vocabulary of experiments.md (primitive and derived literals), as the
//! learner's covering test runs them (action variable bound, unique mode with
//! "dref ≠ action object" constraints, stop at the second solution).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::seq::IndexedRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin::engine::{
    Atom, Literal, NegationMode, ObjectId, Query, StateId, StatePool, SymbolId, Term, Unique, VarId,
};
use relkin::sim::Simulator;
use relkin::sim::relational::Relational;
use relkin::sim::symbolic::SymbolicSim;
use relkin::sim::world::{ChainSpec, WorldKind, WorldOptions};
use std::hint::black_box;

struct Workload {
    pool: StatePool,
    /// Per state: the object the action variable is bound to.
    action_objects: Vec<ObjectId>,
    queries: Vec<Query>,
}

fn workload(states: usize, rules: usize, seed: u64) -> Workload {
    let rel = Relational::new(WorldKind::Chain).expect("chain vocabulary");
    let vocab = rel.vocab();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut pool = StatePool::new();
    let mut action_objects = Vec::with_capacity(states);
    for _ in 0..states {
        let spec = ChainSpec::random(10, &mut rng).expect("chain");
        let mut sim = SymbolicSim::new(&spec.into(), WorldOptions::default());
        // A few random exploration steps so beliefs vary.
        for _ in 0..rng.random_range(0..6) {
            let acts = sim.legal_actions();
            let a = *acts.choose(&mut rng).expect("actions");
            sim.step(&a).expect("step");
        }
        let facts = rel.facts(&sim.primitive_literals()).expect("facts");
        let all = rel.deriver().derive(vocab, facts).expect("derive");
        let id = pool.push_sorted(&all).expect("state");
        let objs = pool.view(id).objects();
        action_objects.push(*objs.choose(&mut rng).expect("objects"));
    }
    // Rules: contexts lifted from random states, as ExplainExperiences builds
    // them, then thinned to 4–8 literals.
    let mut queries = Vec::new();
    while queries.len() < rules {
        let sid = StateId(rng.random_range(0..states as u32));
        let s = pool.view(sid);
        let objs = s.objects().to_vec();
        let ndrefs = rng.random_range(1..=3usize);
        let mut chosen: Vec<ObjectId> = vec![*objs.choose(&mut rng).expect("obj")];
        while chosen.len() < 1 + ndrefs {
            let o = *objs.choose(&mut rng).expect("obj");
            if !chosen.contains(&o) {
                chosen.push(o);
            }
        }
        let var_of = |o: ObjectId| {
            chosen
                .iter()
                .position(|&c| c == o)
                .map(|i| Term::var(VarId(i as u32)))
        };
        let mut pos: Vec<Literal> = Vec::new();
        for f in s.facts() {
            if vocab.symbol(f.atom.symbol).is_function() {
                continue;
            }
            let args: Option<Vec<Term>> = f.atom.args.iter().map(|&o| var_of(o)).collect();
            if let Some(args) = args {
                pos.push(Literal::pos(Atom::new(f.atom.symbol, args)));
            }
        }
        // Keep a literal per dref that mentions it, then fill up to 4–8.
        let want = rng.random_range(4..=8usize);
        let mut ctx: Vec<Literal> = Vec::new();
        let mut ok = true;
        for d in 1..=ndrefs as u32 {
            let with_d: Vec<&Literal> = pos
                .iter()
                .filter(|l| l.vars().contains(&VarId(d)))
                .collect();
            match with_d.choose(&mut rng) {
                Some(l) => ctx.push((*l).clone()),
                None => ok = false,
            }
        }
        if !ok {
            continue;
        }
        while ctx.len() < want {
            if rng.random_bool(0.3) {
                // A negated unary literal over a bound variable, false here.
                let v = rng.random_range(0..=ndrefs as u32);
                let unary: Vec<SymbolId> = vocab
                    .symbols()
                    .filter(|(_, sy)| sy.is_predicate() && sy.arity == 1)
                    .map(|(i, _)| i)
                    .collect();
                let sym = *unary.choose(&mut rng).expect("unary");
                if !s.contains(sym, &[chosen[v as usize]]) {
                    ctx.push(Literal::neg(Atom::new(sym, [Term::var(VarId(v))])));
                }
            } else if let Some(l) = pos.choose(&mut rng)
                && !ctx.contains(l)
            {
                ctx.push(l.clone());
            }
        }
        for d in 1..=ndrefs as u32 {
            ctx.push(Literal::Distinct(Term::var(VarId(d)), Term::var(VarId(0))));
        }
        let q = Query::with_stats(&ctx, 1 + ndrefs, &[VarId(0)], NegationMode::Existential, &s)
            .expect("query");
        queries.push(q);
    }
    Workload {
        pool,
        action_objects,
        queries,
    }
}

fn run(w: &Workload) -> usize {
    let mut unique = 0;
    let mut b = [ObjectId::NONE; 4];
    let mut out = [ObjectId::NONE; 4];
    for q in &w.queries {
        for (id, &a) in w.pool.ids().zip(&w.action_objects) {
            b.fill(ObjectId::NONE);
            b[0] = a;
            if q.unique(w.pool.view(id), &mut b[..q.num_vars()], &mut out) == Unique::One {
                unique += 1;
            }
        }
    }
    unique
}

fn bench(c: &mut Criterion) {
    let w = workload(10_000, 16, 2014);
    let facts: usize = w.pool.ids().map(|id| w.pool.view(id).num_facts()).sum();
    let tests = w.queries.len() * w.pool.len();
    eprintln!(
        "coverage workload: {} states, {:.0} facts per state on average, {} rules, {} tests, {} unique",
        w.pool.len(),
        facts as f64 / w.pool.len() as f64,
        w.queries.len(),
        tests,
        run(&w)
    );
    let mut g = c.benchmark_group("coverage");
    g.throughput(Throughput::Elements(tests as u64));
    g.sample_size(10);
    g.bench_function("10-box chains, 16 rules x 10k states", |b| {
        b.iter(|| black_box(run(&w)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
