//! Shared by relkin's fuzz targets (see `fuzz/README.md`): the vocabularies
//! the readers run against, the layout of a fuzz input (a selector byte, then
//! UTF-8 text) and the checks every target applies to what the readers
//! return.
//!
//! Nothing here may panic on any input except through a failed check: a
//! panic is what libFuzzer reports as a crash.

pub mod model;
pub mod pddl;
pub mod roundtrip;

use relkin_engine::io::{self, ParseError, Syntax};
use relkin_engine::{Deriver, Fact, State, Vocabulary};
use std::sync::OnceLock;

/// The libPRADA symbols files of the fixtures (`tests/fixtures/libprada`):
/// the chain world with closures and counts, the blocks world with
/// universal conjunctions and a sum, the scale world with value sets and a
/// function difference, a 0-ary value-set function, and `default` declared
/// as an action.
const LIBPRADA_SYMBOLS: [&str; 5] = [
    include_str!("../../tests/fixtures/libprada/tasksensitive_example/symbols.dat"),
    include_str!("../../tests/fixtures/libprada/relational_learn/symbols.dat"),
    include_str!("../../tests/fixtures/libprada/relational_nonBinarySymbols/scaleSymbols.dat"),
    include_str!("../../tests/fixtures/libprada/relational_basic/used_symbols.dat"),
    include_str!("../../tests/fixtures/libprada/incremental/symbols.log"),
];

/// `docs/formats.md`, whose native example (§9.1) has Datalog clauses, `avg`/`max`
/// free kinds and every section.
const FORMAT_DOC: &str = include_str!("../../docs/formats.md");

/// The native example of `docs/formats.md` (the first code block after
/// `## 9. Native syntax`).
pub fn native_example() -> &'static str {
    let start = FORMAT_DOC
        .find("## 9. Native syntax")
        .expect("native section");
    let block = &FORMAT_DOC[start..];
    let b = block.find("```\n").expect("code block") + 4;
    let e = block[b..].find("```").expect("end of code block");
    &block[b..b + e]
}

/// The vocabularies a selector byte chooses from: the libPRADA fixtures,
/// then the native example's.
pub fn vocabularies() -> &'static [Vocabulary] {
    static V: OnceLock<Vec<Vocabulary>> = OnceLock::new();
    V.get_or_init(|| {
        let mut v: Vec<Vocabulary> = LIBPRADA_SYMBOLS
            .iter()
            .map(|t| io::read_symbols(t, Syntax::LibPrada, None).expect("fixture symbols"))
            .collect();
        v.push(io::read_symbols(native_example(), Syntax::Native, None).expect("doc example"));
        v
    })
}

/// A whole fuzz input as text; invalid UTF-8 is rejected through
/// [`io::decode`], whose error is checked.
pub fn text(data: &[u8]) -> Option<&str> {
    match io::decode(data, None) {
        Ok(text) => Some(text),
        Err(e) => {
            check_error_shape(&e);
            None
        }
    }
}

/// Split a fuzz input into its selector byte and its text. Invalid UTF-8 is
/// rejected through [`io::decode`], whose error is checked.
pub fn split(data: &[u8]) -> Option<(u8, &str)> {
    let (&sel, rest) = data.split_first()?;
    Some((sel, text(rest)?))
}

/// The vocabulary to read `text` against, chosen by `selector` (its low
/// bits): one of [`vocabularies`], or, for the next value, the symbols file
/// that precedes the first NUL of `text` (libPRADA or native, detected),
/// with the rest of `text` to read. `None` when that symbols file does not
/// parse (its error checked).
pub fn with_vocab(selector: u8, text: &str) -> Option<(Vocabulary, &str)> {
    let fixtures = vocabularies();
    let k = selector as usize % (fixtures.len() + 1);
    if k < fixtures.len() {
        return Some((fixtures[k].clone(), text));
    }
    let (symbols, rest) = text.split_once('\0').unwrap_or((text, ""));
    let syntax = io::detect_syntax(None, symbols);
    match io::read_symbols(symbols, syntax, None) {
        Ok(v) => Some((v, rest)),
        Err(e) => {
            check_error(symbols, &e);
            None
        }
    }
}

/// A reader target's input: the selector byte, the vocabulary it chooses
/// ([`with_vocab`]) and the text to read.
pub fn vocab_input(data: &[u8]) -> Option<(u8, Vocabulary, &str)> {
    let (sel, text) = split(data)?;
    let (v, text) = with_vocab(sel, text)?;
    Some((sel, v, text))
}

/// Check an error's shape: a non-empty message on one line.
pub fn check_error_shape(e: &ParseError) {
    let shown = e.to_string();
    assert!(!e.message.is_empty(), "empty error message: {e:?}");
    assert!(
        !shown.contains(['\n', '\r']),
        "error message on several lines: {shown:?}"
    );
}

/// Check a reader's error on `text`: [`check_error_shape`], and its position
/// lies in `text` (a line that exists, a column at most one past the end of
/// that line).
pub fn check_error(text: &str, e: &ParseError) {
    check_error_shape(e);
    if e.line == 0 {
        return;
    }
    let line = io::lexer::lines(text).nth(e.line as usize - 1);
    let Some((_, line)) = line else {
        panic!(
            "error on line {} of a text of {} lines: {e:?}",
            e.line,
            io::lexer::lines(text).count()
        );
    };
    let width = line.chars().count() as u32;
    assert!(
        e.column <= width + 1,
        "error at column {} of a line of {width} characters: {e:?}",
        e.column
    );
}

/// Derive the full state of `facts` as `relkin predict` does (errors are
/// fine; a panic is not).
pub fn derive_state(v: &Vocabulary, facts: Vec<Fact>) -> Option<State> {
    let d = Deriver::new(v).ok()?;
    let all = d.derive(v, facts).ok()?;
    State::new(all).ok()
}

/// Compare two values for exact equality, NaN equal to NaN: `==`, or else
/// the same `Debug` text (Rust prints floats in a round-trip exact form).
pub fn same<T: PartialEq + std::fmt::Debug>(a: &T, b: &T) -> bool {
    a == b || format!("{a:?}") == format!("{b:?}")
}
