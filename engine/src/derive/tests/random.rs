//! Random stratifiable vocabularies and states: the deriver against the
//! naive fixpoint.

use super::oracle::{naive_derive_with, proposed_by};
use super::*;

#[derive(Clone, Copy)]
struct Info {
    id: SymbolId,
    arity: usize,
    func: bool,
    level: usize,
}

/// A random literal over the symbols of `pos`/`neg`/`funcs`, with
/// variables `0..nv`.
fn random_literal(
    rng: &mut ChaCha8Rng,
    pos_: &[Info],
    neg_: &[Info],
    funcs: &[Info],
    nv: u32,
) -> Literal {
    let term = |rng: &mut ChaCha8Rng| {
        if rng.random_bool(0.1) {
            Term::obj(ObjectId(rng.random_range(0..6)))
        } else {
            v(rng.random_range(0..nv))
        }
    };
    let atom_of = |rng: &mut ChaCha8Rng, i: &Info| {
        Atom::new(i.id, (0..i.arity).map(|_| term(rng)).collect::<Vec<_>>())
    };
    loop {
        let k = rng.random_range(0..20);
        if k < 11 && !pos_.is_empty() {
            let i = pos_[rng.random_range(0..pos_.len())];
            return Literal::pos(atom_of(rng, &i));
        } else if (11..15).contains(&k) && !neg_.is_empty() {
            let i = neg_[rng.random_range(0..neg_.len())];
            return Literal::neg(atom_of(rng, &i));
        } else if (15..18).contains(&k) && !funcs.is_empty() {
            let i = funcs[rng.random_range(0..funcs.len())];
            let atom = atom_of(rng, &i);
            if rng.random_bool(0.2) {
                return Literal::AnyValue { atom };
            }
            let c = [Cmp::Eq, Cmp::Ne, Cmp::Lt, Cmp::Le, Cmp::Gt, Cmp::Ge][rng.random_range(0..6)];
            return Literal::Cmp {
                atom,
                cmp: c,
                value: Value(rng.random_range(0..4) as f64),
            };
        } else if k >= 18 && nv >= 2 {
            let a = v(rng.random_range(0..nv));
            let b = v(rng.random_range(0..nv));
            return Literal::Distinct(a, b);
        }
    }
}

/// The kinds of definition [`random_vocab`] draws from, each with its weight.
const KINDS: [(Kind, u32); 11] = [
    (Kind::Clauses, 3),
    (Kind::Exists, 1),
    (Kind::All, 1),
    (Kind::Closure, 1),
    (Kind::Count, 1),
    (Kind::Sum, 1),
    (Kind::Avg, 1),
    (Kind::Max, 1),
    (Kind::Difference, 1),
    (Kind::Reward, 1),
    (Kind::Change, 1),
];

/// A kind of definition (the [`Definition`] variants, with the two
/// quantifiers of conjunctions apart).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(super) enum Kind {
    Clauses,
    Exists,
    All,
    Closure,
    Count,
    Sum,
    Avg,
    Max,
    Difference,
    Reward,
    Change,
}

impl Kind {
    /// The kind of a definition.
    pub(super) fn of(d: &Definition) -> Kind {
        match d {
            Definition::Clauses(_) => Kind::Clauses,
            Definition::Conjunction {
                quantifier: Quantifier::Exists,
                ..
            } => Kind::Exists,
            Definition::Conjunction { .. } => Kind::All,
            Definition::TransClosure { .. } => Kind::Closure,
            Definition::Count { .. } => Kind::Count,
            Definition::Sum { .. } => Kind::Sum,
            Definition::Avg { .. } => Kind::Avg,
            Definition::Max { .. } => Kind::Max,
            Definition::FunctionDifference { .. } => Kind::Difference,
            Definition::FunctionReward { .. } => Kind::Reward,
            Definition::FunctionChange { .. } => Kind::Change,
        }
    }

    /// Does a symbol of this kind take function values?
    fn is_function(self) -> bool {
        matches!(
            self,
            Kind::Count
                | Kind::Sum
                | Kind::Avg
                | Kind::Max
                | Kind::Difference
                | Kind::Reward
                | Kind::Change
        )
    }
}

fn random_kind(rng: &mut ChaCha8Rng) -> Kind {
    let total: u32 = KINDS.iter().map(|k| k.1).sum();
    let mut x = rng.random_range(0..total);
    for &(k, w) in &KINDS {
        if x < w {
            return k;
        }
        x -= w;
    }
    unreachable!()
}

/// A random stratifiable vocabulary: primitives z/0, a/1, b/1, e/2, r/2,
/// w/1 (function) and up to 6 derived symbols of every kind on nondecreasing
/// levels; negation, aggregates (counts, sums, averages, maxima,
/// differences, rewards, changes) and universal conjunctions read lower
/// levels only, positive literals of clauses and existential conjunctions
/// may read the same level (recursion).
pub(super) fn random_vocab(rng: &mut ChaCha8Rng) -> Vocabulary {
    let mut voc = Vocabulary::new();
    let mut infos = Vec::new();
    for (name, arity) in [("z", 0), ("a", 1), ("b", 1), ("e", 2), ("r", 2)] {
        let id = prim(&mut voc, name, arity);
        infos.push(Info {
            id,
            arity: arity as usize,
            func: false,
            level: 0,
        });
    }
    let w = func(&mut voc, "w", 1);
    infos.push(Info {
        id: w,
        arity: 1,
        func: true,
        level: 0,
    });
    let (a, b) = (infos[1].id, infos[2].id);
    let nd = rng.random_range(1..=6);
    let mut level = 1;
    let mut clause_syms = Vec::new();
    for k in 0..nd {
        if k > 0 && rng.random_bool(0.4) {
            level += 1;
        }
        let kind = random_kind(rng);
        let lower: Vec<Info> = infos.iter().copied().filter(|i| i.level < level).collect();
        let lower_preds: Vec<Info> = lower.iter().copied().filter(|i| !i.func).collect();
        let lower_funcs: Vec<Info> = lower.iter().copied().filter(|i| i.func).collect();
        // The base of an aggregate or a change (any lower symbol for sums,
        // averages and maxima, a lower function otherwise).
        let base = match kind {
            Kind::Sum | Kind::Avg | Kind::Max => Some(lower[rng.random_range(0..lower.len())]),
            Kind::Difference | Kind::Change => {
                Some(lower_funcs[rng.random_range(0..lower_funcs.len())])
            }
            _ => None,
        };
        let arity: usize = match kind {
            Kind::Closure => 2,
            Kind::Sum | Kind::Avg | Kind::Max => 0,
            Kind::Change => base.expect("base").arity,
            _ => rng.random_range(0..=2),
        };
        let func = kind.is_function();
        let range = match kind {
            Kind::Avg => Range::Reals,
            Kind::Reward if rng.random_bool(0.5) => Range::Reals,
            _ if func => Range::Integers,
            _ => Range::Binary,
        };
        let id = voc
            .declare(&format!("d{k}"), arity as u32, SymbolKind::Derived, range)
            .unwrap();
        let me = Info {
            id,
            arity,
            func,
            level,
        };
        let mut same_preds: Vec<Info> = infos
            .iter()
            .copied()
            .filter(|i| i.level <= level && !i.func)
            .collect();
        let same_funcs: Vec<Info> = infos
            .iter()
            .copied()
            .filter(|i| i.level <= level && i.func)
            .collect();
        let nv = (arity + rng.random_range(0..=2)).max(1) as u32;
        let body = |rng: &mut ChaCha8Rng, p: &[Info], f: &[Info]| -> Vec<Literal> {
            (0..rng.random_range(1..=3))
                .map(|_| random_literal(rng, p, &lower_preds, f, nv))
                .collect()
        };
        let def = match kind {
            Kind::Clauses => {
                // Datalog clauses, possibly reading themselves.
                same_preds.push(me);
                let mut clauses = Vec::new();
                for _ in 0..rng.random_range(1..=2) {
                    let mut c = body(rng, &same_preds, &same_funcs);
                    if rng.random_bool(0.25) {
                        // Non-linear recursion: a second reference to itself.
                        let args: Vec<Term> =
                            (0..arity).map(|_| v(rng.random_range(0..nv))).collect();
                        c.push(Literal::pos(Atom::new(id, args)));
                    }
                    range_restrict(rng, &mut c, 0..arity as u32, a, b);
                    clauses.push(c);
                }
                clause_syms.push((id, level, arity));
                Definition::Clauses(clauses)
            }
            Kind::Exists => {
                if rng.random_bool(0.3) {
                    same_preds.push(me);
                }
                exists(body(rng, &same_preds, &same_funcs))
            }
            Kind::All => all(body(rng, &lower_preds, &lower_funcs)),
            Kind::Closure => {
                let bases: Vec<Info> = same_preds
                    .iter()
                    .copied()
                    .filter(|i| i.arity == 2)
                    .collect();
                Definition::TransClosure {
                    base: bases[rng.random_range(0..bases.len())].id,
                }
            }
            Kind::Count => Definition::Count {
                body: random_literal(rng, &lower_preds, &lower_preds, &lower_funcs, nv),
            },
            Kind::Sum => Definition::Sum {
                base: base.expect("base").id,
            },
            Kind::Avg => Definition::Avg {
                base: base.expect("base").id,
            },
            Kind::Max => Definition::Max {
                base: base.expect("base").id,
            },
            Kind::Difference => {
                // d(own) = f(first) - f(second) for every substitution of a
                // restriction that mentions the own variables and those of
                // both atoms (often several substitutions per tuple).
                let f = base.expect("base");
                let nv = nv.max(2);
                let fatom = |rng: &mut ChaCha8Rng| {
                    Atom::new(
                        f.id,
                        (0..f.arity)
                            .map(|_| v(rng.random_range(0..nv)))
                            .collect::<Vec<_>>(),
                    )
                };
                let (first, second) = (fatom(rng), fatom(rng));
                let mut restriction: Vec<Literal> = (0..rng.random_range(0..=3))
                    .map(|_| random_literal(rng, &lower_preds, &lower_preds, &lower_funcs, nv))
                    .collect();
                let needed: BTreeSet<u32> = (0..arity as u32)
                    .chain(first.vars().chain(second.vars()).map(|x| x.0))
                    .collect();
                range_restrict(rng, &mut restriction, needed, a, b);
                Definition::FunctionDifference {
                    first,
                    second,
                    restriction,
                }
            }
            Kind::Reward => Definition::FunctionReward {
                value: Value([2.0, -1.0, 0.5][rng.random_range(0..3)]),
                body: (0..rng.random_range(0..=3))
                    .map(|_| random_literal(rng, &lower_preds, &lower_preds, &lower_funcs, nv))
                    .collect(),
            },
            Kind::Change => Definition::FunctionChange {
                base: base.expect("base").id,
            },
        };
        voc.set_definition(id, def);
        infos.push(me);
    }
    // Mutual recursion: clauses reading later symbols of their level.
    for (p, level, arity) in clause_syms {
        let later: Vec<Info> = infos
            .iter()
            .copied()
            .filter(|i| {
                i.id > p
                    && i.level == level
                    && !i.func
                    && voc.symbol(i.id).definition.as_ref().is_some_and(|d| {
                        !matches!(
                            d,
                            Definition::Conjunction {
                                quantifier: Quantifier::All,
                                ..
                            } | Definition::Count { .. }
                        )
                    })
            })
            .collect();
        if later.is_empty() || !rng.random_bool(0.5) {
            continue;
        }
        let q = later[rng.random_range(0..later.len())];
        let nv = (arity + 1) as u32;
        let mut c = vec![Literal::pos(Atom::new(
            q.id,
            (0..q.arity)
                .map(|_| v(rng.random_range(0..nv)))
                .collect::<Vec<_>>(),
        ))];
        range_restrict(rng, &mut c, 0..arity as u32, a, b);
        let Some(Definition::Clauses(mut cs)) = voc.symbol(p).definition.clone() else {
            unreachable!()
        };
        cs.push(c);
        voc.set_definition(p, Definition::Clauses(cs));
    }
    voc
}

/// Add `a(V)`/`b(V)` for every variable of `vars` no positive literal of
/// `c` binds.
fn range_restrict(
    rng: &mut ChaCha8Rng,
    c: &mut Vec<Literal>,
    vars: impl IntoIterator<Item = u32>,
    a: SymbolId,
    b: SymbolId,
) {
    for x in vars {
        let bound = c.iter().any(|l| {
            (l.is_positive_pred() || matches!(l, Literal::Cmp { .. } | Literal::AnyValue { .. }))
                && l.vars().contains(&VarId(x))
        });
        if !bound {
            c.push(pos(if rng.random_bool(0.5) { a } else { b }, &[x]));
        }
    }
}

fn random_state(rng: &mut ChaCha8Rng, voc: &Vocabulary) -> Vec<Fact> {
    let n = rng.random_range(0..=5u32);
    let mut facts = Vec::new();
    let s = |name: &str| voc.lookup(name).unwrap();
    if rng.random_bool(0.4) {
        facts.push(Fact::pred(s("z"), []));
    }
    for i in 0..n {
        for p in ["a", "b"] {
            if rng.random_bool(0.45) {
                facts.push(Fact::pred(s(p), [ObjectId(i)]));
            }
        }
        if rng.random_bool(0.6) {
            facts.push(Fact::func(s("w"), [ObjectId(i)], rng.random_range(0..4i64)));
        }
        for j in 0..n {
            for p in ["e", "r"] {
                if rng.random_bool(0.25) {
                    facts.push(Fact::pred(s(p), [ObjectId(i), ObjectId(j)]));
                }
            }
        }
    }
    facts
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn semi_naive_evaluation_equals_a_naive_fixpoint(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let voc = random_vocab(&mut rng);
        let d = Deriver::new(&voc);
        prop_assert!(d.is_ok(), "{:?}\n{:#?}", d.err(), voc.symbols().collect::<Vec<_>>());
        let d = d.unwrap();
        for _ in 0..4 {
            // A transition: the previous state, then the state itself with
            // the previous one as its predecessor (for `function_change`).
            let before = random_state(&mut rng, &voc);
            let facts = random_state(&mut rng, &voc);
            let got_before = d.derive(&voc, before.clone()).unwrap();
            let want_before = naive_derive_with(&voc, &before, None, &proposed_by(&got_before));
            let prev = State::new(got_before.clone()).unwrap();
            let got = d.derive_with_previous(&voc, facts.clone(), Some(prev.view())).unwrap();
            let want = naive_derive_with(&voc, &facts, Some(&want_before), &proposed_by(&got));
            for (state, got, want) in [(&before, &got_before, &want_before), (&facts, &got, &want)] {
                prop_assert!(
                    got == want,
                    "vocabulary {:#?}\nstate {:?}\ngot  {:?}\nwant {:?}",
                    voc.symbols().filter(|(_, s)| s.definition.is_some()).map(|(i, s)| (i, &s.name, &s.definition)).collect::<Vec<_>>(),
                    state,
                    derived_text(&voc, got),
                    derived_text(&voc, want),
                );
            }
        }
    }

    #[test]
    fn garbage_definitions_never_panic(seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut voc = Vocabulary::new();
        prim(&mut voc, "a", 1);
        prim(&mut voc, "e", 2);
        func(&mut voc, "w", 1);
        let term = |rng: &mut ChaCha8Rng| v(rng.random_range(0..5));
        let lit = |rng: &mut ChaCha8Rng| {
            let s = SymbolId(rng.random_range(0..9));
            let args: Vec<Term> = (0..rng.random_range(0..3)).map(|_| term(rng)).collect();
            let a = Atom::new(s, args);
            match rng.random_range(0..4) {
                0 => Literal::pos(a),
                1 => Literal::neg(a),
                2 => Literal::Cmp { atom: a, cmp: Cmp::Le, value: Value(1.0) },
                _ => Literal::AnyValue { atom: a },
            }
        };
        for k in 0..rng.random_range(1..5) {
            let arity = rng.random_range(0..3);
            let range = if rng.random_bool(0.5) { Range::Binary } else { Range::Integers };
            let body: Vec<Literal> = (0..rng.random_range(0..3)).map(|_| lit(&mut rng)).collect();
            let base = SymbolId(rng.random_range(0..9));
            let def = match rng.random_range(0..9) {
                0 => Definition::Clauses(vec![body]),
                1 => exists(body),
                2 => all(body),
                3 => Definition::TransClosure { base },
                4 => Definition::Count { body: lit(&mut rng) },
                5 => Definition::Sum { base },
                6 => Definition::FunctionChange { base },
                7 => Definition::FunctionReward { value: Value(1.0), body },
                _ => Definition::FunctionDifference { first: Atom::new(base, [v(1)]), second: Atom::new(base, [v(2)]), restriction: body },
            };
            derived(&mut voc, &format!("d{k}"), arity, range, def);
        }
        if let Ok(d) = Deriver::new(&voc) {
            let facts = random_state_small(&mut rng);
            let _ = d.derive(&voc, facts);
        }
    }
}

fn random_state_small(rng: &mut ChaCha8Rng) -> Vec<Fact> {
    let mut facts = Vec::new();
    for i in 0..4 {
        if rng.random_bool(0.5) {
            facts.push(Fact::pred(SymbolId(0), [ObjectId(i)]));
        }
        facts.push(Fact::func(SymbolId(2), [ObjectId(i)], i as i64));
        for j in 0..4 {
            if rng.random_bool(0.3) {
                facts.push(Fact::pred(SymbolId(1), [ObjectId(i), ObjectId(j)]));
            }
        }
    }
    facts
}

#[test]
fn random_vocabularies_use_every_kind_of_definition() {
    let mut seen = BTreeSet::new();
    for seed in 0..200 {
        let voc = random_vocab(&mut ChaCha8Rng::seed_from_u64(seed));
        seen.extend(
            voc.symbols()
                .filter_map(|(_, s)| s.definition.as_ref().map(Kind::of)),
        );
    }
    let every: BTreeSet<Kind> = KINDS.iter().map(|k| k.0).collect();
    assert_eq!(seen, every);
    assert_eq!(
        every.len(),
        11,
        "ten `Definition` variants, conjunctions twice"
    );
}
