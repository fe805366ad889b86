//! Shared by the integration tests: the reference's fixture files in the repository.

use relkin::engine::io::FileKind;
use std::path::PathBuf;

/// The path of a fixture file.
pub fn fixture(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/libprada")
        .join(rel)
}

/// Every model file of the fixtures, with its vocabulary and what it holds.
pub const FILES: &[(&str, &str, FileKind)] = &[
    (
        "tasksensitive_example/symbols.dat",
        "tasksensitive_example/symbols.dat",
        FileKind::Symbols,
    ),
    (
        "tasksensitive_example/symbols.dat",
        "tasksensitive_example/data.dat",
        FileKind::Transitions,
    ),
    (
        "relational_learn/symbols.dat",
        "relational_learn/symbols.dat",
        FileKind::Symbols,
    ),
    (
        "relational_learn/symbols.dat",
        "relational_learn/data.dat",
        FileKind::Transitions,
    ),
    (
        "relational_learn/symbols.dat",
        "relational_learn/learned_rules.dat",
        FileKind::Rules,
    ),
    (
        "relational_learn/symbols.dat",
        "relational_learn/current_learned_rules.dat",
        FileKind::Rules,
    ),
    (
        "relational_basic/symbols.dat",
        "relational_basic/symbols.dat",
        FileKind::Symbols,
    ),
    (
        "relational_basic/used_symbols.dat",
        "relational_basic/used_symbols.dat",
        FileKind::Symbols,
    ),
    (
        "relational_basic/symbols.dat",
        "relational_basic/state.dat",
        FileKind::State,
    ),
    (
        "relational_basic/symbols.dat",
        "relational_basic/rules.dat",
        FileKind::Rules,
    ),
    (
        "relational_plan/symbols.dat",
        "relational_plan/symbols.dat",
        FileKind::Symbols,
    ),
    (
        "relational_plan/symbols.dat",
        "relational_plan/state.dat",
        FileKind::State,
    ),
    (
        "relational_plan/symbols.dat",
        "relational_plan/rules.dat",
        FileKind::Rules,
    ),
    (
        "planner/symbols.dat",
        "planner/symbols.dat",
        FileKind::Symbols,
    ),
    ("planner/symbols.dat", "planner/state.dat", FileKind::State),
    ("planner/symbols.dat", "planner/rules.dat", FileKind::Rules),
    ("planner/symbols.dat", "planner/reward.dat", FileKind::Goal),
    (
        "playground/symbols.dat",
        "playground/symbols.dat",
        FileKind::Symbols,
    ),
    (
        "playground/symbols.dat",
        "playground/data.dat",
        FileKind::Transitions,
    ),
    (
        "playground/symbols.dat",
        "playground/rules.dat",
        FileKind::Rules,
    ),
    (
        "relational_nonBinarySymbols/scaleSymbols.dat",
        "relational_nonBinarySymbols/scaleSymbols.dat",
        FileKind::Symbols,
    ),
    (
        "relational_nonBinarySymbols/scaleSymbols.dat",
        "relational_nonBinarySymbols/scaleSamples.dat",
        FileKind::Transitions,
    ),
    (
        "relational_nonBinarySymbols/scaleSymbols.dat",
        "relational_nonBinarySymbols/state.dat",
        FileKind::State,
    ),
    (
        "relational_nonBinarySymbols/scaleSymbols.dat",
        "relational_nonBinarySymbols/rules.dat",
        FileKind::Rules,
    ),
    (
        "incremental/symbols.log",
        "incremental/symbols.log",
        FileKind::Symbols,
    ),
    (
        "incremental/symbols.log",
        "incremental/transitions.log",
        FileKind::Transitions,
    ),
    (
        "incremental/symbols.log",
        "incremental/transitions_new.log",
        FileKind::Transitions,
    ),
];
