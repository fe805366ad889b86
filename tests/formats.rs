//! Integration tests of the text formats: every libPRADA fixture loads with
//! its vocabulary; libPRADA write → read gives the same model back; native
//! print → parse is exact, on every fixture and on random models.

use proptest::prelude::*;
use relkin::engine::io::common::experience_sets_equivalent;
use relkin::engine::io::{
    self, DataLayout, FileKind, Goal, Syntax, detect_kind, detect_syntax, experience_sets_equal,
    vocabularies_equal,
};
use relkin::engine::{
    Atom, Cmp, Definition, Deriver, ExperienceSet, Fact, GroundAtom, Literal, ObjectId, Quantifier,
    Range, Symbol, SymbolId, SymbolKind, Term, Value, VarId, Vocabulary,
};
use relkin::rules::{DefaultRule, Outcome, Rule, RuleSet};
mod common;

use common::{FILES, fixture};
use std::path::PathBuf;

fn symbols(rel: &str) -> Vocabulary {
    io::load_symbols(&fixture(rel), None).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_fixture_is_listed_and_detected() {
    let mut on_disk = Vec::new();
    for dir in std::fs::read_dir(fixture("")).unwrap() {
        let dir = dir.unwrap().path();
        if !dir.is_dir() {
            continue;
        }
        for f in std::fs::read_dir(&dir).unwrap() {
            let f = f.unwrap().path();
            let rel = f
                .strip_prefix(fixture(""))
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            on_disk.push(rel);
        }
    }
    on_disk.sort();
    for rel in &on_disk {
        let text = io::read_text(&fixture(rel)).unwrap();
        assert_eq!(
            detect_syntax(Some(&fixture(rel)), &text),
            Syntax::LibPrada,
            "{rel}"
        );
        let listed = FILES.iter().find(|f| f.1 == rel);
        if rel.ends_with("learn.log") || rel.ends_with("learn.log.info") {
            assert_eq!(
                detect_kind(&text, Syntax::LibPrada, None),
                Some(FileKind::Log),
                "{rel}"
            );
            continue;
        }
        let (sym, _, kind) = listed.unwrap_or_else(|| panic!("fixture {rel} is not listed"));
        let v = symbols(sym);
        assert_eq!(
            detect_kind(&text, Syntax::LibPrada, Some(&v)),
            Some(*kind),
            "{rel}"
        );
    }
    assert_eq!(on_disk.len(), FILES.len() + 2, "fixtures: {on_disk:?}");
}

#[test]
fn transition_fixtures_have_the_expected_experiences() {
    let load = |sym: &str, data: &str| {
        let mut v = symbols(sym);
        let d = io::load_experiences(&fixture(data), None, &mut v, None)
            .unwrap_or_else(|e| panic!("{e}"));
        (v, d)
    };
    let (v, d) = load(
        "tasksensitive_example/symbols.dat",
        "tasksensitive_example/data.dat",
    );
    assert_eq!(d.experiences.len(), 4);
    assert_eq!(d.layout, DataLayout::SasSas);
    let rewards: Vec<f64> = d.experiences.iter().map(|e| e.reward()).collect();
    assert_eq!(rewards, vec![-0.01, 1.0, 1.0, -0.01]);
    let push_right = v.lookup("push_right").unwrap();
    assert_eq!(d.experiences.with_action(push_right), vec![0, 2]);
    assert_eq!(v.num_objects(), 3);

    let (v, d) = load("relational_learn/symbols.dat", "relational_learn/data.dat");
    assert_eq!(d.layout, DataLayout::Sasas);
    assert_eq!(d.experiences.len(), 29);
    // A trajectory: each post-state is the next pre-state; no rewards.
    for i in 1..29 {
        assert!(d.experiences.post(i - 1) == d.experiences.pre(i));
    }
    assert!(d.experiences.iter().all(|e| e.rewards.is_empty()));
    // Derived literals in the file (`clear(65)`, `inhandNil()`) are not kept as given: the
    // primitive facts of state 0 are exactly the non-derived literals of its line.
    let clear = v.lookup("clear").unwrap();
    let first = d.experiences.pre(0);
    let prim = first
        .facts()
        .filter(|f| v.is_primitive(f.atom.symbol))
        .count();
    assert_eq!(
        prim,
        1 + 6 + 7 + 6 + 7,
        "table, blocks, sizes, ons and uprights"
    );
    let _ = clear;

    let (_, d) = load(
        "relational_nonBinarySymbols/scaleSymbols.dat",
        "relational_nonBinarySymbols/scaleSamples.dat",
    );
    assert_eq!(d.layout, DataLayout::Sasas);
    assert_eq!(d.experiences.len(), 160);

    let (_, d) = load("incremental/symbols.log", "incremental/transitions.log");
    assert_eq!(
        d.experiences.len(),
        5,
        "duplicate `#` indices are fine, commented blocks skipped"
    );
    assert!(d.experiences.iter().all(|e| e.rewards.as_slice() == [0.0]));
    let (_, d) = load("incremental/symbols.log", "incremental/transitions_new.log");
    assert_eq!(d.experiences.len(), 1);

    let (v, d) = load("playground/symbols.dat", "playground/data.dat");
    assert_eq!(d.experiences.len(), 1);
    let on = v.lookup("on").unwrap();
    let (o70, o61) = (
        v.lookup_object("70").unwrap(),
        v.lookup_object("61").unwrap(),
    );
    assert!(
        d.experiences.pre(0).contains(on, &[o70, o61]),
        "comma-separated arguments"
    );
    assert!(
        d.experiences
            .post(0)
            .contains(v.lookup("inhand").unwrap(), &[o70])
    );
}

#[test]
fn symbols_fixtures_have_their_definitions() {
    let v = symbols("relational_learn/symbols.dat");
    let def = |n: &str| v.symbol(v.lookup(n).unwrap()).definition.clone().unwrap();
    assert!(matches!(
        def("clear"),
        Definition::Conjunction {
            quantifier: Quantifier::All,
            ..
        }
    ));
    assert!(matches!(
        def("inhandNil"),
        Definition::Conjunction {
            quantifier: Quantifier::All,
            ..
        }
    ));
    assert!(matches!(def("above"), Definition::TransClosure { .. }));
    assert!(
        matches!(def("aboveNotable"), Definition::Conjunction { quantifier: Quantifier::Exists, ref body } if body.len() == 2)
    );
    assert!(matches!(def("height"), Definition::Count { .. }));
    assert!(matches!(def("sum_height"), Definition::Sum { .. }));
    let v = symbols("relational_nonBinarySymbols/scaleSymbols.dat");
    let size = v.symbol(v.lookup("size").unwrap());
    assert_eq!(size.range, Range::IntegerSet(vec![1, 2, 3, 4]));
    assert!(
        v.lookup("upright").is_none(),
        "commented-out symbols are skipped"
    );
    let d = v
        .symbol(v.lookup("scaleTowerDiff").unwrap())
        .definition
        .clone()
        .unwrap();
    assert!(
        matches!(d, Definition::FunctionDifference { ref restriction, .. } if restriction.len() == 2)
    );
    let v = symbols("relational_basic/used_symbols.dat");
    let gas = v.symbol(v.lookup("gas").unwrap());
    assert_eq!(
        gas.range,
        Range::IntegerSet((0..=5).collect()),
        "default integer_set"
    );
    let v = symbols("tasksensitive_example/symbols.dat");
    let rm = v
        .symbol(v.lookup("rightMost").unwrap())
        .definition
        .clone()
        .unwrap();
    assert!(
        matches!(rm, Definition::Conjunction { ref body, .. } if matches!(body[0], Literal::Cmp { cmp: Cmp::Eq, .. }))
    );
}

/// Load a fixture as the model its kind says, then check both syntaxes.
#[test]
fn libprada_write_read_reproduces_every_fixture_and_native_is_exact() {
    for &(sym, file, kind) in FILES {
        let path = fixture(file);
        let mut v = symbols(sym);
        match kind {
            FileKind::Symbols => {
                let v = symbols(file);
                let text = io::write_symbols(&v, Syntax::LibPrada).unwrap();
                let back = io::read_symbols(&text, Syntax::LibPrada, None).unwrap();
                assert!(vocabularies_equal(&v, &back), "{file}");
                let text = io::write_symbols(&v, Syntax::Native).unwrap();
                let back = io::read_symbols(&text, Syntax::Native, None).unwrap();
                assert!(vocabularies_equal(&v, &back), "{file}");
                assert_eq!(io::write_symbols(&back, Syntax::Native).unwrap(), text);
            }
            FileKind::Transitions => {
                let d = io::load_experiences(&path, None, &mut v, None).unwrap();
                let text =
                    io::write_experiences(&v, &d.experiences, Syntax::LibPrada, d.layout).unwrap();
                let mut v2 = symbols(sym);
                let back =
                    io::read_experiences(&text, Syntax::LibPrada, &mut v2, None, None).unwrap();
                assert_eq!(back.layout, d.layout, "{file}");
                assert!(
                    experience_sets_equivalent(&v, &d.experiences, &v2, &back.experiences),
                    "{file}"
                );
                let text =
                    io::write_experiences(&v, &d.experiences, Syntax::Native, d.layout).unwrap();
                let mut v3 = Vocabulary::new();
                let back =
                    io::read_experiences(&text, Syntax::Native, &mut v3, None, None).unwrap();
                assert!(vocabularies_equal(&v, &v3), "{file}");
                assert!(
                    experience_sets_equal(&d.experiences, &back.experiences),
                    "{file}"
                );
            }
            FileKind::State => {
                let facts = io::load_state(&path, None, &mut v).unwrap();
                assert!(!facts.is_empty());
                let text = io::write_state(&v, &facts, Syntax::LibPrada).unwrap();
                let mut v2 = v.clone();
                assert_eq!(
                    io::read_state(&text, Syntax::LibPrada, &mut v2, None).unwrap(),
                    facts,
                    "{file}"
                );
                let text = io::write_state(&v, &facts, Syntax::Native).unwrap();
                let mut v3 = Vocabulary::new();
                assert_eq!(
                    io::read_state(&text, Syntax::Native, &mut v3, None).unwrap(),
                    facts,
                    "{file}"
                );
                assert!(vocabularies_equal(&v, &v3));
            }
            FileKind::Goal => {
                let g = io::load_goal(&path, None, &mut v).unwrap();
                for syn in [Syntax::LibPrada, Syntax::Native] {
                    let text = io::write_goal(&v, &g, syn).unwrap();
                    let mut v2 = if syn == Syntax::Native {
                        Vocabulary::new()
                    } else {
                        v.clone()
                    };
                    assert_eq!(
                        io::read_goal(&text, syn, &mut v2, None).unwrap(),
                        g,
                        "{file}"
                    );
                }
            }
            FileKind::Rules => {
                let rs = relkin::rules::io::load_rules(&path, None, &mut v).unwrap();
                let text = relkin::rules::io::write_rules(&v, &rs, Syntax::Native).unwrap();
                let mut v2 = Vocabulary::new();
                let back =
                    relkin::rules::io::read_rules(&text, Syntax::Native, &mut v2, None).unwrap();
                assert_eq!(back, rs, "{file}");
                assert!(vocabularies_equal(&v, &v2));
                let text = relkin::rules::io::write_rules(&v, &rs, Syntax::LibPrada).unwrap();
                let back =
                    relkin::rules::io::read_rules(&text, Syntax::LibPrada, &mut v, None).unwrap();
                assert_same_model(&rs, &back, file);
            }
            FileKind::Log => unreachable!(),
        }
    }
}

/// Same rules, outcomes and defaults; probabilities equal up to the 3
/// significant digits of the libPRADA writer.
fn assert_same_model(a: &RuleSet, b: &RuleSet, file: &str) {
    let close = |x: f64, y: f64| (x - y).abs() <= 5e-3 * x.abs() + 2e-6;
    assert!(close(a.default.no_change, b.default.no_change), "{file}");
    assert_eq!(a.action_defaults.len(), b.action_defaults.len(), "{file}");
    assert_eq!(a.rules.len(), b.rules.len(), "{file}");
    for (x, y) in a.rules.iter().zip(&b.rules) {
        assert_eq!(x.action, y.action, "{file}");
        assert_eq!(x.context, y.context, "{file}");
        assert_eq!(x.outcomes.len(), y.outcomes.len(), "{file}");
        for (o, p) in x.outcomes.iter().zip(&y.outcomes) {
            assert_eq!(o.literals, p.literals, "{file}");
            assert!(
                close(o.probability, p.probability),
                "{file}: {} vs {}",
                o.probability,
                p.probability
            );
        }
        assert!(
            close(x.noise, y.noise) || (x.noise < 1e-3 && y.noise < 1e-3),
            "{file}"
        );
    }
}

#[test]
fn rules_fixtures_follow_the_reference_reader() {
    let mut v = symbols("relational_learn/symbols.dat");
    let rs =
        relkin::rules::io::load_rules(&fixture("relational_learn/learned_rules.dat"), None, &mut v)
            .unwrap();
    let dump = relkin::rules::io::load_rules(
        &fixture("relational_learn/current_learned_rules.dat"),
        None,
        &mut v,
    )
    .unwrap();
    // The dump and the rules file hold the same model.
    assert_same_model(&rs, &dump, "learned vs dump");
    let puton = v.lookup("puton").unwrap();
    assert_eq!(rs.rules[0].action.symbol, puton);
    assert_eq!(rs.rules[0].outcomes[0].literals.len(), 3);
    assert_eq!(rs.rules[0].outcomes[0].probability, 0.71);
    assert_eq!(rs.rules[0].noise, 0.29);

    let mut v = symbols("relational_basic/symbols.dat");
    let rs = relkin::rules::io::load_rules(&fixture("relational_basic/rules.dat"), None, &mut v)
        .unwrap();
    assert_eq!(
        rs.default,
        DefaultRule::default(),
        "no default rule in the file: the generated one"
    );
    assert_eq!(rs.rules.len(), 5);
    let size = v.lookup("size").unwrap();
    assert!(rs.rules[0].context.contains(&Literal::Cmp {
        atom: Atom::new(size, [Term::var(VarId(0))]),
        cmp: Cmp::Eq,
        value: Value(4.0)
    }));

    let mut v = symbols("playground/symbols.dat");
    let rs = relkin::rules::io::load_rules(&fixture("playground/rules.dat"), None, &mut v).unwrap();
    assert_eq!(rs.rules.len(), 1, "the commented-out rule is skipped");
    assert_eq!(rs.rules[0].noise, 1e-6, "zero noise becomes 1e-6");
    assert!((rs.rules[0].outcomes[0].probability - (0.649315 - 1e-6)).abs() < 1e-12);
}

#[test]
fn documentation_example_parses() {
    let doc =
        std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("docs/formats.md"))
            .unwrap();
    let start = doc.find("## 9. Native syntax").unwrap();
    let block = &doc[start..];
    let b = block.find("```\n").unwrap() + 4;
    let e = block[b..].find("```").unwrap();
    let text = &block[b..b + e];
    assert_eq!(detect_syntax(None, text), Syntax::Native);
    let mut v = Vocabulary::new();
    let rs = relkin::rules::io::read_rules(text, Syntax::Native, &mut v, None)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(rs.rules.len(), 2);
    assert_eq!(rs.action_defaults.len(), 1);
    assert_eq!(rs.rules[0].outcomes[1].reward, Some(1.5));
    let mut v = Vocabulary::new();
    let d = io::read_experiences(text, Syntax::Native, &mut v, None, None).unwrap();
    assert_eq!(d.experiences.len(), 2);
    assert_eq!(d.experiences.get(1).rewards.as_slice(), [1.0, 0.5]);
    assert_eq!(d.experiences.get(1).weight, 2.0);
    let above = v.symbol(v.lookup("above").unwrap());
    assert!(matches!(&above.definition, Some(Definition::Clauses(c)) if c.len() == 2));
    // Datalog clauses that are a transitive closure become a libPRADA transclosure.
    let text = io::write_symbols(&v, Syntax::LibPrada).unwrap();
    assert!(
        text.contains("above 2 transclosure binary  <-- + on"),
        "{text}"
    );
}

// ---------------------------------------------------------------------------
// Random models
// ---------------------------------------------------------------------------

fn name_strategy() -> impl Strategy<Value = String> {
    "[a-z][a-zA-Z0-9_]{0,6}"
}

fn object_name_strategy() -> impl Strategy<Value = String> {
    prop_oneof![
        "[a-z][a-z0-9_]{0,4}",
        "[1-9][0-9]{1,3}",
        "[A-Z][a-z]{0,3}",
        " ?[a-z' \\\\.-]{1,5}",
    ]
}

fn value_strategy() -> impl Strategy<Value = f64> {
    prop_oneof![
        (-5i64..6).prop_map(|i| i as f64),
        -1e6f64..1e6,
        Just(1e-10),
        Just(0.1 + 0.2),
        Just(-0.0),
    ]
}

fn range_strategy() -> impl Strategy<Value = Range> {
    prop_oneof![
        Just(Range::Integers),
        Just(Range::Reals),
        proptest::collection::vec(-3i64..10, 0..4).prop_map(Range::IntegerSet),
    ]
}

/// A symbol spec: (kind 0 action / 1 primitive / 2 derived, arity, range).
#[derive(Clone, Debug)]
struct Spec {
    name: String,
    kind: u8,
    arity: u32,
    range: Range,
    def_choice: u32,
    seed: Vec<u32>,
}

fn spec_strategy() -> impl Strategy<Value = Spec> {
    (
        name_strategy(),
        0u8..3,
        0u32..4,
        prop_oneof![3 => Just(Range::Binary), 1 => range_strategy()],
        0u32..1000,
        proptest::collection::vec(0u32..1000, 12),
    )
        .prop_map(|(name, kind, arity, range, def_choice, seed)| Spec {
            name,
            kind,
            arity,
            range,
            def_choice,
            seed,
        })
}

/// A literal over an earlier symbol `s` with variables below `nvars`.
fn body_literal(
    v: &Vocabulary,
    s: SymbolId,
    nvars: u32,
    seed: &mut impl Iterator<Item = u32>,
) -> Literal {
    let sym = v.symbol(s);
    let mut next = || seed.next().unwrap_or(0);
    let args: Vec<Term> = (0..sym.arity)
        .map(|_| {
            let k = next();
            if k % 7 == 6 && v.num_objects() > 0 {
                Term::obj(ObjectId::from(k as usize % v.num_objects()))
            } else {
                Term::var(VarId(k % nvars.max(1)))
            }
        })
        .collect();
    let atom = Atom::new(s, args);
    if sym.range.is_binary() {
        if next() % 3 == 0 {
            Literal::neg(atom)
        } else {
            Literal::pos(atom)
        }
    } else {
        match next() % 3 {
            0 => Literal::AnyValue { atom },
            _ => Literal::Cmp {
                atom,
                cmp: [Cmp::Eq, Cmp::Ne, Cmp::Lt, Cmp::Le, Cmp::Gt, Cmp::Ge][next() as usize % 6],
                value: Value((next() % 7) as f64 - 2.0),
            },
        }
    }
}

/// Build a valid vocabulary from specs: definitions refer to earlier
/// symbols only (plus positive self-recursion in Datalog clauses).
fn build_vocab(specs: Vec<Spec>, objects: Vec<String>) -> Vocabulary {
    let mut v = Vocabulary::new();
    for o in &objects {
        v.intern_object(o);
    }
    for sp in specs {
        if v.lookup(&sp.name).is_some() {
            continue;
        }
        let earlier: Vec<SymbolId> = v
            .symbols()
            .filter(|(_, s)| s.kind != SymbolKind::Action)
            .map(|(i, _)| i)
            .collect();
        let kind = match sp.kind {
            0 => SymbolKind::Action,
            1 => SymbolKind::Primitive,
            _ => SymbolKind::Derived,
        };
        let mut range = if kind == SymbolKind::Action {
            Range::Binary
        } else {
            sp.range.clone()
        };
        let mut seed = sp.seed.iter().copied().cycle();
        let mut arity = sp.arity;
        let def = if kind == SymbolKind::Derived && !earlier.is_empty() {
            let pick = |k: u32| earlier[k as usize % earlier.len()];
            let funcs: Vec<SymbolId> = earlier
                .iter()
                .copied()
                .filter(|&s| v.symbol(s).is_function())
                .collect();
            let preds2: Vec<SymbolId> = earlier
                .iter()
                .copied()
                .filter(|&s| v.symbol(s).is_predicate() && v.symbol(s).arity == 2)
                .collect();
            let nvars = arity + 2;
            let lits =
                |n: u32,
                 seed: &mut std::iter::Cycle<std::iter::Copied<std::slice::Iter<'_, u32>>>|
                 -> Vec<Literal> {
                    (0..n)
                        .map(|_| body_literal(&v, pick(seed.next().unwrap()), nvars, seed))
                        .collect()
                };
            match sp.def_choice % 10 {
                0 => Some(Definition::Conjunction {
                    quantifier: Quantifier::All,
                    body: lits(sp.def_choice % 3, &mut seed),
                }),
                1 => Some(Definition::Conjunction {
                    quantifier: Quantifier::Exists,
                    body: lits(1 + sp.def_choice % 3, &mut seed),
                }),
                2 | 3 => {
                    // Clauses, possibly recursive through positive literals of the symbol itself.
                    let n = sp.def_choice % 3;
                    let mut cs: Vec<Vec<Literal>> =
                        (0..n).map(|k| lits(k + 1, &mut seed)).collect();
                    if sp.def_choice % 2 == 0 && !cs.is_empty() {
                        let me = SymbolId::from(v.num_symbols());
                        cs[0].push(Literal::pos(Atom::new(
                            me,
                            (0..arity).map(|i| Term::var(VarId((i + 1) % nvars))),
                        )));
                        range = Range::Binary;
                    }
                    Some(Definition::Clauses(cs))
                }
                4 if !preds2.is_empty() => {
                    arity = 2;
                    range = Range::Binary;
                    Some(Definition::TransClosure {
                        base: preds2[sp.def_choice as usize % preds2.len()],
                    })
                }
                5 => Some(Definition::Count {
                    body: lits(1, &mut seed).pop().unwrap(),
                }),
                6 if !funcs.is_empty() => {
                    let base = funcs[sp.def_choice as usize % funcs.len()];
                    Some(match sp.def_choice % 4 {
                        0 => Definition::Sum { base },
                        1 => Definition::Avg { base },
                        2 => Definition::Max { base },
                        _ => Definition::FunctionChange { base },
                    })
                }
                7 if !funcs.is_empty() => {
                    let f = funcs[sp.def_choice as usize % funcs.len()];
                    let fa = v.symbol(f).arity;
                    let atom = |seed: &mut std::iter::Cycle<
                        std::iter::Copied<std::slice::Iter<'_, u32>>,
                    >| {
                        Atom::new(
                            f,
                            (0..fa).map(|_| Term::var(VarId(seed.next().unwrap() % nvars))),
                        )
                    };
                    Some(Definition::FunctionDifference {
                        first: atom(&mut seed),
                        second: atom(&mut seed),
                        restriction: lits(sp.def_choice % 3, &mut seed),
                    })
                }
                8 => Some(Definition::FunctionReward {
                    value: Value((sp.def_choice % 5) as f64 * 0.25 - 0.5),
                    body: lits(sp.def_choice % 3, &mut seed),
                }),
                _ => None,
            }
        } else {
            None
        };
        // A derived symbol needs a definition.
        let kind = if kind == SymbolKind::Derived && def.is_none() {
            SymbolKind::Primitive
        } else {
            kind
        };
        v.add(Symbol {
            name: sp.name,
            arity,
            kind,
            range,
            definition: def,
        })
        .unwrap();
    }
    v
}

fn vocab_strategy() -> impl Strategy<Value = Vocabulary> {
    (
        proptest::collection::vec(spec_strategy(), 1..14),
        proptest::collection::vec(object_name_strategy(), 0..5),
    )
        .prop_map(|(specs, objects)| build_vocab(specs, objects))
}

/// A vocabulary of actions and primitives only, and experiences over it.
fn experiences_strategy() -> impl Strategy<Value = (Vocabulary, ExperienceSet)> {
    (
        proptest::collection::vec((name_strategy(), 0u32..3, 0u8..3), 2..8),
        proptest::collection::vec(object_name_strategy(), 1..6),
        proptest::collection::vec(
            (
                proptest::collection::vec(
                    (
                        0usize..100,
                        proptest::collection::vec(0usize..100, 3),
                        value_strategy(),
                    ),
                    0..8,
                ),
                (0usize..100, proptest::collection::vec(0usize..100, 3)),
                proptest::collection::vec(
                    (
                        0usize..100,
                        proptest::collection::vec(0usize..100, 3),
                        value_strategy(),
                    ),
                    0..8,
                ),
                proptest::collection::vec(value_strategy(), 0..3),
                prop_oneof![Just(1.0), 0.0f64..10.0],
            ),
            0..6,
        ),
    )
        .prop_map(|(syms, objects, exps)| {
            let mut v = Vocabulary::new();
            let _ = v.declare("act", 1, SymbolKind::Action, Range::Binary);
            let _ = v.declare("prim", 1, SymbolKind::Primitive, Range::Binary);
            for (name, arity, k) in syms {
                let (kind, range) = match k {
                    0 => (SymbolKind::Action, Range::Binary),
                    1 => (SymbolKind::Primitive, Range::Binary),
                    _ => (SymbolKind::Primitive, Range::Reals),
                };
                let _ = v.declare(&name, arity, kind, range);
            }
            let objs: Vec<ObjectId> = objects.iter().map(|o| v.intern_object(o)).collect();
            let actions: Vec<SymbolId> = v.actions().collect();
            let prims: Vec<SymbolId> = v
                .symbols()
                .filter(|(_, s)| s.kind == SymbolKind::Primitive)
                .map(|(i, _)| i)
                .collect();
            let deriver = Deriver::new(&v).unwrap();
            let mut set = ExperienceSet::new();
            let facts = |spec: &[(usize, Vec<usize>, f64)]| -> Vec<Fact> {
                let mut out: Vec<Fact> = Vec::new();
                for (s, args, val) in spec {
                    let s = prims[s % prims.len()];
                    let sym = v.symbol(s);
                    let args: Vec<ObjectId> = args
                        .iter()
                        .take(sym.arity as usize)
                        .map(|&a| objs[a % objs.len()])
                        .collect();
                    let atom = GroundAtom::new(s, args);
                    if out.iter().any(|f| f.atom == atom) {
                        continue;
                    }
                    out.push(Fact {
                        atom,
                        value: Value(if sym.is_function() { *val } else { 1.0 }),
                    });
                }
                out
            };
            for (pre, (a, args), post, rewards, weight) in exps {
                let a = actions[a % actions.len()];
                let args: Vec<ObjectId> = args
                    .iter()
                    .take(v.symbol(a).arity as usize)
                    .map(|&i| objs[i % objs.len()])
                    .collect();
                set.push(
                    &v,
                    &deriver,
                    facts(&pre),
                    GroundAtom::new(a, args),
                    facts(&post),
                    rewards,
                    weight,
                )
                .unwrap();
            }
            (v, set)
        })
}

fn rules_strategy() -> impl Strategy<Value = (Vocabulary, RuleSet)> {
    (
        vocab_strategy(),
        proptest::collection::vec(proptest::collection::vec(0u32..1000, 24), 0..5),
        proptest::collection::vec(0.0f64..1.0, 4),
        proptest::option::of(value_strategy()),
    )
        .prop_map(|(mut v, rule_seeds, ps, reward)| {
            if v.actions().next().is_none() {
                v.declare("act_x", 2, SymbolKind::Action, Range::Binary)
                    .unwrap();
            }
            let actions: Vec<SymbolId> = v.actions().collect();
            let ctx_syms: Vec<SymbolId> = v
                .symbols()
                .filter(|(_, s)| s.kind != SymbolKind::Action)
                .map(|(i, _)| i)
                .collect();
            let prims: Vec<SymbolId> = v
                .symbols()
                .filter(|(_, s)| s.kind == SymbolKind::Primitive)
                .map(|(i, _)| i)
                .collect();
            let mut rs = RuleSet {
                default: DefaultRule {
                    no_change: ps[0],
                    noise: 1.0 - ps[0],
                    rewards: (reward, None),
                },
                ..RuleSet::default()
            };
            rs.action_defaults.insert(
                actions[0],
                DefaultRule {
                    no_change: ps[1],
                    noise: ps[2],
                    rewards: (None, reward),
                },
            );
            for seed in rule_seeds {
                let mut it = seed.iter().copied().cycle();
                let mut next = || it.next().unwrap();
                let a = actions[next() as usize % actions.len()];
                let arity = v.symbol(a).arity;
                // Action variables, possibly repeated.
                let action = Atom::new(
                    a,
                    (0..arity).map(|i| Term::var(VarId(if next() % 5 == 0 { 0 } else { i }))),
                );
                let nvars = arity + 1 + next() % 12;
                let mut context = Vec::new();
                if !ctx_syms.is_empty() {
                    for _ in 0..next() % 4 {
                        let s = ctx_syms[next() as usize % ctx_syms.len()];
                        let mut seedv: Vec<u32> = (0..8).map(|_| next()).collect();
                        for x in &mut seedv {
                            if *x % 7 == 6 {
                                *x += 1; // no objects in rules
                            }
                        }
                        context.push(body_literal(&v, s, nvars, &mut seedv.into_iter()));
                    }
                    if next() % 4 == 0 {
                        context.push(Literal::Distinct(
                            Term::var(VarId(0)),
                            Term::var(VarId(next() % nvars)),
                        ));
                    }
                }
                let mut probe = Rule {
                    action: action.clone(),
                    context: context.clone(),
                    outcomes: vec![],
                    noise: 0.0,
                    noise_reward: None,
                };
                let bound: Vec<VarId> = {
                    let mut b: Vec<VarId> = probe.action.vars().collect();
                    for l in &probe.context {
                        b.extend(l.vars());
                    }
                    b
                };
                let mut outcomes = Vec::new();
                for k in 0..next() % 3 {
                    let mut lits = Vec::new();
                    if !prims.is_empty() && !bound.is_empty() {
                        for _ in 0..next() % 3 {
                            let s = prims[next() as usize % prims.len()];
                            let sym = v.symbol(s);
                            let atom = Atom::new(
                                s,
                                (0..sym.arity)
                                    .map(|_| Term::var(bound[next() as usize % bound.len()])),
                            );
                            lits.push(if sym.is_function() {
                                if next() % 2 == 0 {
                                    Literal::Offset {
                                        atom,
                                        delta: Value(next() as f64 % 5.0 - 2.0),
                                    }
                                } else {
                                    Literal::Cmp {
                                        atom,
                                        cmp: Cmp::Eq,
                                        value: Value(next() as f64 % 5.0),
                                    }
                                }
                            } else if next() % 2 == 0 {
                                Literal::pos(atom)
                            } else {
                                Literal::neg(atom)
                            });
                        }
                    }
                    outcomes.push(Outcome {
                        literals: lits,
                        probability: ps[(k as usize + 1) % 4] * 0.5,
                        reward: if k == 1 { reward } else { None },
                    });
                }
                probe.outcomes = outcomes;
                probe.noise = ps[3];
                probe.noise_reward = reward;
                rs.rules.push(probe);
            }
            (v, rs)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn native_vocabularies_round_trip_exactly(v in vocab_strategy()) {
        let text = io::write_symbols(&v, Syntax::Native).unwrap();
        let back = io::read_symbols(&text, Syntax::Native, None);
        prop_assert!(back.is_ok(), "{}\n{}", back.unwrap_err(), text);
        let back = back.unwrap();
        prop_assert!(vocabularies_equal(&v, &back), "{}", text);
        prop_assert_eq!(io::write_symbols(&back, Syntax::Native).unwrap(), text);
    }

    #[test]
    fn native_experiences_round_trip_exactly((v, set) in experiences_strategy()) {
        let text = io::write_experiences(&v, &set, Syntax::Native, DataLayout::SasSas).unwrap();
        let mut v2 = Vocabulary::new();
        let back = io::read_experiences(&text, Syntax::Native, &mut v2, None, None);
        prop_assert!(back.is_ok(), "{}\n{}", back.as_ref().unwrap_err(), text);
        let back = back.unwrap();
        prop_assert!(vocabularies_equal(&v, &v2), "{}", text);
        prop_assert!(experience_sets_equal(&set, &back.experiences), "{}", text);
    }

    #[test]
    fn native_rule_sets_round_trip_exactly((v, rs) in rules_strategy()) {
        let text = relkin::rules::io::write_rules(&v, &rs, Syntax::Native).unwrap();
        let mut v2 = Vocabulary::new();
        let back = relkin::rules::io::read_rules(&text, Syntax::Native, &mut v2, None);
        prop_assert!(back.is_ok(), "{}\n{}", back.as_ref().unwrap_err(), text);
        prop_assert_eq!(back.unwrap(), rs, "{}", text);
        prop_assert!(vocabularies_equal(&v, &v2));
    }
}

#[test]
fn libprada_rules_output_is_a_fixed_point() {
    // What libPRADA syntax can hold (≤ 10 variables, no `!=`) reads back to a
    // model whose libPRADA text is the same.
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: 128,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]),
    );
    let written = std::cell::Cell::new(0usize);
    runner
        .run(&rules_strategy(), |(v, rs)| {
            if let Ok(text) = relkin::rules::io::write_rules(&v, &rs, Syntax::LibPrada) {
                written.set(written.get() + 1);
                let mut v2 = v.clone();
                let back = relkin::rules::io::read_rules(&text, Syntax::LibPrada, &mut v2, None);
                prop_assert!(back.is_ok(), "{}\n{}", back.as_ref().unwrap_err(), text);
                let back = back.unwrap();
                prop_assert_eq!(back.rules.len(), rs.rules.len());
                let again = relkin::rules::io::write_rules(&v, &back, Syntax::LibPrada).unwrap();
                prop_assert_eq!(again, text);
            }
            Ok(())
        })
        .unwrap();
    assert!(
        written.get() >= 16,
        "only {} of 128 random rule sets were writable",
        written.get()
    );
}

#[test]
fn goal_forms_round_trip() {
    let mut v = symbols("relational_nonBinarySymbols/scaleSymbols.dat");
    let on = v.lookup("on").unwrap();
    let a = v.intern_object("61");
    let b = v.intern_object("62");
    let goals = [
        Goal::Literal(Literal::pos(Atom::new(on, [Term::obj(a), Term::obj(b)]))),
        Goal::All(vec![Literal::neg(Atom::new(
            on,
            [Term::obj(b), Term::obj(a)],
        ))]),
        Goal::Maximize(v.lookup("scaleBalance").unwrap()),
    ];
    for g in goals {
        for syn in [Syntax::LibPrada, Syntax::Native] {
            let text = io::write_goal(&v, &g, syn).unwrap();
            let mut v2 = v.clone();
            assert_eq!(
                io::read_goal(&text, syn, &mut v2, None).unwrap(),
                g,
                "{text}"
            );
        }
    }
}
