//! The libPRADA fixture data sets under `tests/fixtures/libprada`, shared by
//! the integration tests and the rules crate's measurement examples (which
//! include this file by path).

/// The fixture data sets: (name, symbols, data).
pub const FIXTURE_DATA: [(&str, &str, &str); 5] = [
    (
        "tasksensitive_example",
        "tasksensitive_example/symbols.dat",
        "tasksensitive_example/data.dat",
    ),
    (
        "relational_learn",
        "relational_learn/symbols.dat",
        "relational_learn/data.dat",
    ),
    (
        "playground",
        "playground/symbols.dat",
        "playground/data.dat",
    ),
    (
        "nonBinarySymbols",
        "relational_nonBinarySymbols/scaleSymbols.dat",
        "relational_nonBinarySymbols/scaleSamples.dat",
    ),
    (
        "incremental",
        "incremental/symbols.log",
        "incremental/transitions.log",
    ),
];
