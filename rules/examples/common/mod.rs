//! What the rules crate's measurement examples share: the libPRADA fixture
//! data sets and the parsing of their `--name value` and `1-3,5` arguments.
//! (A module of the examples, not an example: it has no `main`.)

/// The fixtures folder of the repository.
pub const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures/libprada");

#[path = "../../../tests/support/fixture_sets.rs"]
mod fixture_sets;
/// The fixture data sets: (name, symbols, data).
pub use fixture_sets::FIXTURE_DATA;

/// The value after `name` in `args`.
pub fn arg(args: &[String], name: &str) -> Option<String> {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1).cloned())
}

/// A list such as `1-3,5` (inclusive ranges).
pub fn list(s: &str) -> Vec<u64> {
    let mut out = Vec::new();
    for part in s.split(',').filter(|p| !p.is_empty()) {
        match part.split_once('-') {
            Some((a, b)) => out.extend(a.parse::<u64>().unwrap()..=b.parse::<u64>().unwrap()),
            None => out.push(part.parse().unwrap()),
        }
    }
    out
}
