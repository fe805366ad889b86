//! Unit tests of the rule readers and writers on the libPRADA fixtures.

use super::*;
use relkin_engine::io::load_symbols;
use std::path::PathBuf;

fn fixture(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/libprada")
        .join(rel)
}

const RULES: [(&str, &str, usize); 7] = [
    (
        "relational_learn/symbols.dat",
        "relational_learn/learned_rules.dat",
        3,
    ),
    (
        "relational_learn/symbols.dat",
        "relational_learn/current_learned_rules.dat",
        3,
    ),
    (
        "relational_basic/symbols.dat",
        "relational_basic/rules.dat",
        5,
    ),
    (
        "relational_plan/symbols.dat",
        "relational_plan/rules.dat",
        3,
    ),
    ("planner/symbols.dat", "planner/rules.dat", 3),
    ("playground/symbols.dat", "playground/rules.dat", 1),
    (
        "relational_nonBinarySymbols/scaleSymbols.dat",
        "relational_nonBinarySymbols/rules.dat",
        10,
    ),
];

#[test]
fn rule_fixtures_load_and_round_trip() {
    for (sym, file, n) in RULES {
        let mut v = load_symbols(&fixture(sym), None).unwrap();
        let rs = load_rules(&fixture(file), None, &mut v).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(rs.rules.len(), n, "{file}");
        for r in &rs.rules {
            let total = r.noise + r.outcomes.iter().map(|o| o.probability).sum::<f64>();
            assert!(r.noise > 0.0, "{file}: noise");
            assert!(total <= 1.02, "{file}: total {total}");
        }
        let text = write_rules(&v, &rs, Syntax::Native).unwrap();
        let mut v2 = Vocabulary::new();
        let back = read_rules(&text, Syntax::Native, &mut v2, None)
            .unwrap_or_else(|e| panic!("{file}: {e}\n{text}"));
        assert_eq!(back, rs, "{file}\n{text}");
        let text = write_rules(&v, &rs, Syntax::LibPrada).unwrap();
        let back = read_rules(&text, Syntax::LibPrada, &mut v, None)
            .unwrap_or_else(|e| panic!("{file}: {e}\n{text}"));
        assert_eq!(back.rules.len(), rs.rules.len());
        for (a, b) in back.rules.iter().zip(&rs.rules) {
            assert_eq!(a.action, b.action);
            assert_eq!(a.context, b.context);
            assert_eq!(a.outcomes.len(), b.outcomes.len());
            for (x, y) in a.outcomes.iter().zip(&b.outcomes) {
                assert_eq!(x.literals, y.literals);
                assert!(
                    (x.probability - y.probability).abs() <= 0.0006 + 1e-6,
                    "{file}"
                );
            }
        }
        let again = write_rules(&v, &back, Syntax::LibPrada).unwrap();
        assert_eq!(again, text, "{file}: libPRADA output is a fixed point");
    }
}

#[test]
fn reference_repairs() {
    let mut v = load_symbols(&fixture("relational_basic/symbols.dat"), None).unwrap();
    let rs = load_rules(&fixture("relational_basic/rules.dat"), None, &mut v).unwrap();
    // No default rule: a generated one.
    assert_eq!(rs.default, crate::rule::DefaultRule::default());
    // Missing noise: the remaining mass.
    assert!((rs.rules[0].noise - (1.0 - 0.833679)).abs() < 1e-12);
    // `==` comparison.
    assert!(
        rs.rules[0]
            .context
            .iter()
            .any(|l| matches!(l, Literal::Cmp { .. }))
    );
    // An empty outcome line is the no-change outcome.
    assert!(rs.rules[1].outcomes[2].literals.is_empty());
    let mut v = load_symbols(&fixture("relational_plan/symbols.dat"), None).unwrap();
    let rs = load_rules(&fixture("relational_plan/rules.dat"), None, &mut v).unwrap();
    let r = &rs.rules[2];
    assert_eq!(r.noise, 1e-6);
    assert_eq!(r.outcomes[0].probability, 1.0 - 1e-6);
    let mut v = load_symbols(
        &fixture("relational_nonBinarySymbols/scaleSymbols.dat"),
        None,
    )
    .unwrap();
    let rs = load_rules(
        &fixture("relational_nonBinarySymbols/rules.dat"),
        None,
        &mut v,
    )
    .unwrap();
    assert!((rs.default.no_change - 0.05).abs() < 1e-12);
    assert!(
        rs.rules[6]
            .outcomes
            .iter()
            .flat_map(|o| &o.literals)
            .any(|l| matches!(l, Literal::Offset { delta, .. } if delta.0 == -1.0))
    );
}

#[test]
fn per_action_container_dumps_give_per_action_default_rules() {
    let dump = "# ============================ \npush_forward\n# *** RULES ***\n##### default()\n# 0    (50%, 1/2)\nCONTEXT: \nOUT:\n  0.95     # [1 ] (1/1 = 100%)\n  0.05 <noise>    # [] (0/1 = 0%)\nACHTUNG!!! Noisy default rule used to model!!\n##### push_forward(X)\n# 1    (50%, 1/2)\nCONTEXT: rig(Y X) \nOUT:\n  1 rev(X Y) rev(Y X) -rig(X Y) -rig(Y X)     # [0 ] (1/1 = 100%)\n  1e-05 <noise>    # [] (0/1 = 0%)\n\n#  *** 2 EXPERIENCES (experience:rule-id) ***\n# 0:1   (weight=1)\n# 1:default   (weight=1)\n\n# ============================ \npush_right\n# *** RULES ***\n##### default()\n# 0    (0%, 0/2)\nCONTEXT: \nOUT:\n  0.5     # [] (0/0 = 100%)\n  0.5 <noise>    # [] (0/0 = 100%)\n##### push_right(X)\n# 1    (1e+02%, 2/2)\nCONTEXT: rightOf(X Y) \nOUT:\n  0.5 prism(X Y) prism(Y X) -rig(X Y) -rig(Y X)     # [1 ] (1/2 = 50%)\n  0.5     # [0 ] (1/2 = 50%)\n  1e-05 <noise>    # [] (0/2 = 0%)\n";
    let mut v = load_symbols(&fixture("tasksensitive_example/symbols.dat"), None).unwrap();
    let rs = read_rules(dump, Syntax::LibPrada, &mut v, None).unwrap();
    let (pf, pr) = (
        v.lookup("push_forward").unwrap(),
        v.lookup("push_right").unwrap(),
    );
    assert_eq!(rs.rules.len(), 2);
    assert_eq!(rs.action_defaults[&pf].no_change, 0.95);
    assert_eq!(rs.action_defaults[&pr].no_change, 0.5);
    assert_eq!(rs.default, crate::rule::DefaultRule::default());
    assert_eq!(rs.rules[1].outcomes.len(), 2);
    assert!(rs.rules[1].outcomes[1].literals.is_empty());
    assert_eq!(rs.rules[1].noise, 1e-5);
    // Per-action default rules survive the libPRADA rules format (as comments).
    let text = write_rules(&v, &rs, Syntax::LibPrada).unwrap();
    assert!(
        text.contains("# relkin default rule: push_forward 0.95 0.05"),
        "{text}"
    );
    let back = read_rules(&text, Syntax::LibPrada, &mut v, None).unwrap();
    assert_eq!(back.action_defaults, rs.action_defaults);
}

/// Found by the `roundtrip_libprada` fuzz target: a dump whose default rule
/// is numbered `# 5` (with no outcomes: all noise) lost that number in the
/// native syntax, so parse∘print was not the identity (and `relkin cover`
/// would have printed the converted file's default rule as #0). The global
/// default rule now states its number natively, `default 5:`.
#[test]
fn a_numbered_default_rule_keeps_its_number_in_every_syntax() {
    let dump = "# *** RULES ***\n##### default()\n# 5    (0%, 0/29)\nCONTEXT: \nOUT:\n \n";
    let mut v = load_symbols(&fixture("relational_learn/symbols.dat"), None).unwrap();
    let rs = read_rules(dump, Syntax::LibPrada, &mut v, None).unwrap();
    assert_eq!(rs.number(None), 5);
    assert_eq!((rs.default.no_change, rs.default.noise), (0.0, 1.0));
    let text = write_rules(&v, &rs, Syntax::Native).unwrap();
    assert!(
        text.contains("  default 5: 0 no-change, 1 noise.\n"),
        "{text}"
    );
    let mut v2 = Vocabulary::new();
    assert_eq!(
        read_rules(&text, Syntax::Native, &mut v2, None).unwrap(),
        rs
    );
    let lp = write_rules(&v, &rs, Syntax::LibPrada).unwrap();
    assert_eq!(
        read_rules(&lp, Syntax::LibPrada, &mut v, None)
            .unwrap()
            .number(None),
        5
    );

    // `default 0:` is the usual numbering; only the global default rule has
    // a number.
    let head = "symbols:\n  action grab/1.\n  primitive on/2.\nrules:\n";
    let mut v3 = Vocabulary::new();
    let usual = read_rules(
        &format!("{head}  default 0: 0.5 no-change, 0.5 noise.\n"),
        Syntax::Native,
        &mut v3,
        None,
    )
    .unwrap();
    assert_eq!(usual.numbers, None);
    let mut v4 = Vocabulary::new();
    let e = read_rules(
        &format!("{head}  default 5 grab: 0.5 no-change, 0.5 noise.\n"),
        Syntax::Native,
        &mut v4,
        None,
    )
    .unwrap_err();
    assert!(e.to_string().contains("expected `:`"), "{e}");
}

/// Translating a rule set to a vocabulary that declares the same symbols in
/// another order changes every id but not one character of the printed
/// rules (print ∘ translate = print), on every fixture.
#[test]
fn translated_rules_print_the_same_over_a_reordered_vocabulary() {
    use relkin_engine::{Range, SymbolKind};
    for (syms, rules, _) in RULES {
        let mut from = load_symbols(&fixture(syms), None).unwrap();
        let text = std::fs::read_to_string(fixture(rules)).unwrap();
        let rs = read_rules(&text, Syntax::LibPrada, &mut from, None).unwrap();
        let mut to = Vocabulary::new();
        to.declare("zz_unrelated", 1, SymbolKind::Primitive, Range::Binary)
            .unwrap();
        let all: Vec<_> = from.symbols().map(|(_, s)| s.clone()).collect();
        for s in all.iter().rev() {
            to.declare(&s.name, s.arity, s.kind, s.range.clone())
                .unwrap();
        }
        let moved = rs.translate(&from, &mut to).unwrap();
        if let Some(r) = rs.rules.first() {
            assert_ne!(r.action.symbol, moved.rules[0].action.symbol, "{rules}");
        }
        let printed = native::write_rules(&from, &rs, false);
        if let Some(r) = rs.rules.first() {
            assert!(
                printed.contains(&from.symbol(r.action.symbol).name),
                "{printed}"
            );
        }
        assert_eq!(printed, native::write_rules(&to, &moved, false), "{rules}");
    }
}

/// A native rules file with its own `symbols:` section read into a
/// vocabulary that numbers the same symbols otherwise is moved by name (the
/// same printed rules); a symbol the vocabulary lacks is an error at the
/// file's `symbols:` header.
#[test]
fn native_rules_read_into_another_numbering_by_name() {
    use relkin_engine::{Range, SymbolKind};
    let (syms, rules, _) = RULES[2];
    let mut from = load_symbols(&fixture(syms), None).unwrap();
    let text = std::fs::read_to_string(fixture(rules)).unwrap();
    let rs = read_rules(&text, Syntax::LibPrada, &mut from, None).unwrap();
    let native_text = write_rules(&from, &rs, Syntax::Native).unwrap();
    assert!(native_text.contains("symbols:"));
    let reordered = |skip: Option<&str>| {
        let mut to = Vocabulary::new();
        to.declare("zz_unrelated", 1, SymbolKind::Primitive, Range::Binary)
            .unwrap();
        let all: Vec<_> = from.symbols().map(|(_, s)| s.clone()).collect();
        for s in all.iter().rev().filter(|s| Some(s.name.as_str()) != skip) {
            to.declare(&s.name, s.arity, s.kind, s.range.clone())
                .unwrap();
        }
        to
    };
    let mut to = reordered(None);
    let read = read_rules(&native_text, Syntax::Native, &mut to, None).unwrap();
    assert_eq!(
        to.lookup("zz_unrelated").map(|s| s.index()),
        Some(0),
        "kept"
    );
    assert_eq!(
        native::write_rules(&from, &rs, false),
        native::write_rules(&to, &read, false)
    );
    let act = &from.symbol(rs.rules[0].action.symbol).name;
    let mut lacking = reordered(Some(act));
    let e = read_rules(
        &native_text,
        Syntax::Native,
        &mut lacking,
        Some(Path::new("r.rk")),
    )
    .unwrap_err()
    .to_string();
    let line = native_text
        .lines()
        .position(|l| l.starts_with("symbols:"))
        .unwrap()
        + 1;
    assert_eq!(
        e,
        format!("r.rk:{line}:1: symbol `{act}` is not in the target vocabulary")
    );
}
