//! libPRADA / mbrrl2 text formats: symbols files, state files, SAS_SAS and
//! SASAS transition files and the planner's reward (goal) files
//! (`docs/formats.md` §4–§8 describes them as relkin reads and writes
//! them, and where it deviates from the reference).
//!
//! Every reader works line by line: a line is consumed before the next is
//! looked at, so no input can make a reader hang (the reference hangs on a `#`
//! after the literals of a state line; here it starts a comment).
//!
//! The readers and writers live in one module per kind of file:
//! [`literal`] (the literal syntax shared by all of them), [`symbols`],
//! [`state`], [`transitions`] and [`goal`]. Everything is re-exported here.

mod fast;
pub mod goal;
pub mod literal;
pub mod state;
pub mod symbols;
pub mod transitions;

pub use goal::{read_goal, write_goal};
pub use literal::{
    RawLiteral, libprada_object, parse_raw_list, parse_raw_literal, resolve_abstract,
    resolve_ground, resolve_symbol, write_literal, write_term,
};
pub use state::{
    parse_action_line, parse_state_line, read_state, write_fact, write_state, write_state_line,
};
pub use symbols::{read_symbols, write_symbols};
pub use transitions::{detect_layout, is_trajectory, read_transitions, write_transitions};

/// Is the line a `#` comment?
fn is_comment(line: &str) -> bool {
    line.trim_start().starts_with('#')
}

/// Is the line blank?
fn is_blank(line: &str) -> bool {
    line.trim().is_empty()
}
