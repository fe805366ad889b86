//! The native relkin format (`.rk`): sections of `.`-terminated statements,
//! Datalog clauses for derived predicates, `#` and `%` comments. See
//! `docs/formats.md` §9–§10 in the repository for the full description.
//!
//! Printing is canonical (variables `X Y Z V W U X6 X7 …`, floats in Rust's
//! shortest round-trip form), and `parse(print(x)) == x` holds exactly for
//! vocabularies, experience sets, states and goals (and, in relkin-rules, rule
//! sets).
//!
//! [`parser`] holds the token cursor every section parser uses (the rules
//! crate's too), [`document`] the file structure and the data sections,
//! [`symbols`] the `symbols:` section and [`write`](mod@write) the printers. Everything
//! is re-exported here.

pub mod document;
pub mod parser;
pub mod symbols;
pub mod write;

pub use crate::io::lexer::fmt_value;
pub use document::{NativeDocument, SectionHook, data_file, has_symbols_section, parse_document};
pub use parser::{Parser, TermMode, VarScope};
pub use write::{
    object_text, write_atom, write_experiences, write_fact, write_facts, write_goal, write_literal,
    write_literals, write_objects, write_state, write_symbols_section, write_term,
    write_vocabulary,
};

/// The section keywords of the native format.
pub const SECTIONS: [&str; 6] = [
    "symbols",
    "objects",
    "experiences",
    "rules",
    "state",
    "goal",
];
