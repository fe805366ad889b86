//! Shared by the PDDL command-line tests (cli_pddl, cli_bench_domains):
//! running the built `relkin` binary, the PDDL fixtures, scratch folders and
//! the checks of an exit status.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run relkin with `args`, whatever its exit status.
pub fn relkin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_relkin"))
        .args(args)
        .output()
        .expect("run relkin")
}

/// A file of tests/fixtures/pddl.
pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/pddl")
        .join(name)
}

/// A path as a command-line argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// An empty scratch folder named after the test crate (`crate_tag`) and
/// the test (`name`), in the system's temporary folder.
pub fn tmpdir(crate_tag: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("relkin-{crate_tag}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The standard output of a run that must succeed (else its output and
/// error in the panic).
pub fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).unwrap()
}

/// The error of a run that must exit 2 with one line on stderr.
pub fn bad_input(out: &Output) -> String {
    let err = String::from_utf8(out.stderr.clone()).unwrap();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    err
}
