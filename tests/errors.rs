//! Error behaviour of the readers: on every fixture (libPRADA and its native
//! conversion), truncations and random byte mutations give `Ok` or a located
//! `ParseError` — never a panic, never a hang; and hand-made bad inputs give
//! messages naming the file, line, column and offending token.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use relkin::engine::Vocabulary;
use relkin::engine::io::{self, FileKind, ParseError, Syntax};
use std::path::Path;

mod common;

use common::{FILES, fixture};

/// Longest prefix of a file used (truncations of a prefix are truncations of the file).
const PREFIX: usize = 12_000;

struct Case {
    name: String,
    vocab: Vocabulary,
    kind: FileKind,
    syntax: Syntax,
    bytes: Vec<u8>,
}

/// Every fixture in libPRADA syntax, and converted to native syntax.
fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    for &(sym, file, kind) in FILES {
        let vocab = io::load_symbols(&fixture(sym), None).unwrap();
        let bytes = std::fs::read(fixture(file)).unwrap();
        let text = String::from_utf8(bytes.clone()).unwrap();
        let mut v = vocab.clone();
        let native = match kind {
            FileKind::Symbols => io::write_symbols(
                &io::read_symbols(&text, Syntax::LibPrada, None).unwrap(),
                Syntax::Native,
            ),
            FileKind::State => {
                let f = io::read_state(&text, Syntax::LibPrada, &mut v, None).unwrap();
                io::write_state(&v, &f, Syntax::Native)
            }
            FileKind::Transitions => {
                let d = io::read_experiences(&text, Syntax::LibPrada, &mut v, None, None).unwrap();
                io::write_experiences(&v, &d.experiences, Syntax::Native, d.layout)
            }
            FileKind::Rules => {
                let r =
                    relkin::rules::io::read_rules(&text, Syntax::LibPrada, &mut v, None).unwrap();
                relkin::rules::io::write_rules(&v, &r, Syntax::Native)
            }
            FileKind::Goal => {
                let g = io::read_goal(&text, Syntax::LibPrada, &mut v, None).unwrap();
                io::write_goal(&v, &g, Syntax::Native)
            }
            FileKind::Log => unreachable!(),
        }
        .unwrap();
        let cut = |mut b: Vec<u8>| {
            b.truncate(PREFIX);
            b
        };
        out.push(Case {
            name: file.to_string(),
            vocab: vocab.clone(),
            kind,
            syntax: Syntax::LibPrada,
            bytes: cut(bytes),
        });
        out.push(Case {
            name: format!("{file} (native)"),
            vocab,
            kind,
            syntax: Syntax::Native,
            bytes: cut(native.into_bytes()),
        });
    }
    out
}

/// Parse `bytes` as `kind`; `Ok` or the error.
fn parse(case: &Case, bytes: &[u8]) -> Result<(), ParseError> {
    let file = Some(Path::new("in.txt"));
    let text = io::decode(bytes, file)?;
    let mut v = case.vocab.clone();
    match case.kind {
        FileKind::Symbols => io::read_symbols(text, case.syntax, file).map(|_| ()),
        FileKind::State => io::read_state(text, case.syntax, &mut v, file).map(|_| ()),
        FileKind::Transitions => {
            io::read_experiences(text, case.syntax, &mut v, None, file).map(|_| ())
        }
        FileKind::Rules => {
            relkin::rules::io::read_rules(text, case.syntax, &mut v, file).map(|_| ())
        }
        FileKind::Goal => io::read_goal(text, case.syntax, &mut v, file).map(|_| ()),
        FileKind::Log => unreachable!(),
    }
}

/// An error must be located and printable as one line naming the token.
fn check_located(case: &str, e: &ParseError, input: &[u8]) -> Result<(), String> {
    let lines = input.split(|&b| b == b'\n').count() as u32;
    let shown = e.to_string();
    let ok = e.line >= 1
        && e.line <= lines.max(1)
        && e.column >= 1
        && !e.token.is_empty()
        && !e.message.is_empty()
        && e.file.as_deref() == Some(Path::new("in.txt"))
        && shown.starts_with(&format!("in.txt:{}:{}: ", e.line, e.column))
        && !shown.contains('\n');
    if ok {
        Ok(())
    } else {
        Err(format!(
            "{case}: badly located error {e:?} (input has {lines} lines)"
        ))
    }
}

#[test]
fn fixtures_parse_whole() {
    for c in cases() {
        // The prefix cut may split a block; the whole file must parse.
        if c.bytes.len() < PREFIX {
            parse(&c, &c.bytes).unwrap_or_else(|e| panic!("{}: {e}", c.name));
        }
    }
}

#[test]
fn truncations_give_ok_or_a_located_error() {
    let mut errors = 0;
    for c in cases() {
        let step = (c.bytes.len() / 150).max(1);
        for end in (0..c.bytes.len()).step_by(step) {
            let input = &c.bytes[..end];
            if let Err(e) = parse(&c, input) {
                errors += 1;
                check_located(&c.name, &e, input).unwrap();
            }
        }
    }
    assert!(
        errors > 100,
        "truncations should break many files, got {errors} errors"
    );
}

/// Characters of more than one byte, some of them whitespace.
const UNICODE: &[&str] = &["é", "€", "\u{a0}", "\u{2028}", "𝔛", "\u{3000}", "ß("];

/// Bytes that matter to the lexers, and some that are not UTF-8.
const INTERESTING: &[u8] = b"()(),,##==--++<>?.:\n\n\r \t0123456789XYZxa_'%{}!/\xff\xc3";

#[test]
fn random_mutations_give_ok_or_a_located_error() {
    let cases = cases();
    let n = cases.len();
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: 1500,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[42; 32]),
    );
    let strategy = (
        0..n,
        proptest::collection::vec(
            (
                any::<prop::sample::Index>(),
                0u8..3,
                prop_oneof![
                    3 => prop::sample::select(INTERESTING),
                    1 => any::<u8>(),
                ],
            ),
            1..6,
        ),
    );
    let errors = std::cell::Cell::new(0usize);
    runner
        .run(&strategy, |(k, muts)| {
            let c = &cases[k];
            let mut b = c.bytes.clone();
            // Keep the mutated inputs small so that the run stays fast.
            b.truncate(3000);
            for (at, op, byte) in muts {
                if b.is_empty() {
                    b.push(byte);
                    continue;
                }
                let i = at.index(b.len());
                match op {
                    0 => b[i] = byte,
                    1 => b.insert(i, byte),
                    2 => {
                        b.remove(i);
                    }
                    _ => {
                        // A multi-byte character (valid UTF-8 where `i` is a boundary).
                        let u = UNICODE[byte as usize % UNICODE.len()].as_bytes();
                        b.splice(i..i, u.iter().copied());
                    }
                }
            }
            if let Err(e) = parse(c, &b) {
                errors.set(errors.get() + 1);
                prop_assert!(
                    check_located(&c.name, &e, &b).is_ok(),
                    "{}",
                    check_located(&c.name, &e, &b).unwrap_err()
                );
            }
            Ok(())
        })
        .unwrap();
    assert!(
        errors.get() > 300,
        "mutations should break many inputs, got {}",
        errors.get()
    );
}

// ---------------------------------------------------------------------------
// Hand-made bad inputs
// ---------------------------------------------------------------------------

fn blocks() -> Vocabulary {
    io::load_symbols(&fixture("relational_learn/symbols.dat"), None).unwrap()
}

fn data_err(text: &str, syntax: Syntax) -> ParseError {
    let mut v = blocks();
    io::read_experiences(text, syntax, &mut v, None, Some(Path::new("data.dat"))).unwrap_err()
}

fn state_err(text: &str, syntax: Syntax) -> ParseError {
    let mut v = blocks();
    io::read_state(text, syntax, &mut v, Some(Path::new("state.dat"))).unwrap_err()
}

#[test]
fn unknown_symbol() {
    let e = data_err(
        "table(60) on(61 60)\ngrab(61)\n# c\ntable(60) foo(61)\n",
        Syntax::LibPrada,
    );
    assert_eq!(
        e.to_string(),
        "data.dat:4:11: unknown symbol `foo` (not declared in the symbols file)"
    );
    assert_eq!(e.token, "foo");
    let e = state_err("state: table(t),\n  foo(a).", Syntax::Native);
    assert_eq!((e.line, e.column, e.token.as_str()), (2, 3, "foo"), "{e}");
    assert!(
        e.to_string()
            .starts_with("state.dat:2:3: unknown symbol `foo`"),
        "{e}"
    );
}

#[test]
fn wrong_arity() {
    let e = state_err("table(60) on(61)", Syntax::LibPrada);
    assert_eq!((e.line, e.column), (1, 11), "{e}");
    assert!(e.message.contains("`on` takes 2, got 1"), "{e}");
    assert!(e.token.starts_with("on"), "{e:?}");
    let e = state_err("state: on(a, b, c).", Syntax::Native);
    assert_eq!((e.line, e.column, e.token.as_str()), (1, 8, "on"), "{e}");
    assert!(e.message.contains("`on` takes 2, got 3"), "{e}");
    let e = io::read_symbols(
        "on 2 primitive binary\np 1 conjunction binary <-- on(X)\n",
        Syntax::LibPrada,
        Some(Path::new("s.dat")),
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("s.dat:2:28: wrong number of arguments"),
        "{e}"
    );
}

#[test]
fn bad_number() {
    let e = state_err("table(60) size(60)=x4", Syntax::LibPrada);
    assert_eq!(
        e.to_string(),
        "state.dat:1:20: bad number `x4` after `=` (expected a number like `3` or `-0.5`)"
    );
    let e = state_err("state: size(a) = 4x.", Syntax::Native);
    assert_eq!((e.line, e.column, e.token.as_str()), (1, 18, "4x"), "{e}");
    assert!(e.message.contains("bad number `4x`"), "{e}");
    let e = io::read_symbols(
        "p x primitive binary\n",
        Syntax::LibPrada,
        Some(Path::new("s.dat")),
    )
    .unwrap_err();
    assert_eq!((e.line, e.column, e.token.as_str()), (1, 3, "x"), "{e}");
    let mut v = blocks();
    let e = relkin::rules::io::read_rules(
        "ACTION:\n  grab(X)\nCONTEXT:\n  --\nOUTCOMES:\n  1.5 inhand(X)\n",
        Syntax::LibPrada,
        &mut v,
        Some(Path::new("r.dat")),
    )
    .unwrap_err();
    assert_eq!((e.line, e.column, e.token.as_str()), (6, 3, "1.5"), "{e}");
    assert!(e.message.contains("not between 0 and 1"), "{e}");
}

#[test]
fn unclosed_parenthesis() {
    let e = state_err("table(60) on(61 60", Syntax::LibPrada);
    assert_eq!((e.line, e.column), (1, 13), "{e}");
    assert!(e.message.contains("unclosed parenthesis"), "{e}");
    assert!(
        e.to_string()
            .starts_with("state.dat:1:13: unclosed parenthesis in `on(61 60`"),
        "{e}"
    );
    let e = state_err("state: table(t), on(a, b.\n", Syntax::Native);
    assert_eq!((e.line, e.column, e.token.as_str()), (1, 20, "("), "{e}");
    assert!(e.message.contains("unclosed parenthesis after `on`"), "{e}");
}

#[test]
fn cyclic_definitions() {
    let e = io::read_symbols(
        "on 2 primitive binary\na 1 conjunction binary <-- b(X)\nb 1 conjunction binary <-- a(X) on(X Y)\n",
        Syntax::LibPrada,
        Some(Path::new("s.dat")),
    )
    .unwrap_err();
    assert_eq!((e.line, e.token.as_str()), (2, "a"), "{e}");
    assert!(
        e.to_string()
            .starts_with("s.dat:2:5: cyclic definition of `a` (through a, b)"),
        "{e}"
    );
    // Datalog clauses may be recursive, but not through negation.
    let ok = "symbols:\n primitive on/2.\n above(X, Y) :- on(X, Y).\n above(X, Y) :- on(X, Z), above(Z, Y).\n";
    assert!(io::read_symbols(ok, Syntax::Native, None).is_ok());
    let bad = "symbols:\n primitive on/2.\n p(X) :- on(X, Y), -q(X).\n q(X) :- p(X).\n";
    let e = io::read_symbols(bad, Syntax::Native, Some(Path::new("s.rk"))).unwrap_err();
    assert!(e.to_string().starts_with("s.rk:3:2: "), "{e}");
    assert!(e.message.contains("stratifiable"), "{e}");
    let bad = "symbols:\n primitive on/2.\n p(X) := some q(X) = 0.\n q(X) := count p(X).\n";
    let e = io::read_symbols(bad, Syntax::Native, Some(Path::new("s.rk"))).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("s.rk:3:2: cyclic definition of `p`"),
        "{e}"
    );
}

#[test]
fn other_errors_name_their_token() {
    let mut v = blocks();
    // An outcome variable bound by neither the action nor the context.
    let e = relkin::rules::io::read_rules(
        "rules:\n  rule grab(X):\n    outcome 1: inhand(Y).\n    noise 0.\n",
        Syntax::Native,
        &mut v,
        Some(Path::new("r.rk")),
    )
    .unwrap_err();
    assert_eq!(
        (e.line, e.column, e.token.as_str()),
        (3, 16, "inhand"),
        "{e}"
    );
    // Objects in rules.
    let e =
        relkin::rules::io::read_rules("rules:\n  rule grab(a):\n", Syntax::Native, &mut v, None)
            .unwrap_err();
    assert_eq!((e.line, e.column, e.token.as_str()), (2, 13, "a"), "{e}");
    // A negated literal in a state.
    let e = state_err("table(60) -on(61 60)", Syntax::LibPrada);
    assert_eq!((e.column, e.token.as_str()), (11, "-on(61 60)"), "{e}");
    // Two values for one function atom.
    let e = state_err("size(60)=1 size(60)=2", Syntax::LibPrada);
    assert_eq!(e.column, 12, "{e}");
    // A missing action line.
    let e = data_err("table(60)\n", Syntax::LibPrada);
    assert_eq!((e.line, e.token.as_str()), (2, "end of file"), "{e}");
    // A `#` after the literals of a state line is a comment, not a hang.
    let mut v = blocks();
    let d = io::read_experiences(
        "table(60) # note\ngrab(60) # note\ntable(60) # x\n+1\n",
        Syntax::LibPrada,
        &mut v,
        None,
        None,
    )
    .unwrap();
    assert_eq!(
        d.experiences.get(0).rewards.as_slice(),
        [1.0],
        "`+1` is a reward"
    );
    // Invalid UTF-8.
    let e = io::decode(b"on(61 60)\ntab\xffle(60)", Some(Path::new("x.dat"))).unwrap_err();
    assert_eq!(
        e.to_string(),
        "x.dat:2:4: invalid UTF-8 (byte \\xff); files must be UTF-8 text"
    );
}
