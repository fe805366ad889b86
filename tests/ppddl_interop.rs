//! The PPDDL export loads in real PDDL readers: rules learned from every
//! fixture data set (and the fixtures' own rules files) are exported with
//! `relkin export --ppddl` (PPDDL) and `--ppddl --fond` (the `oneof`
//! determinisation), and `tests/python/parse_domains.py` parses the first
//! with pddlgym's `PDDLDomainParser` and the second with the `pddl` package.
//!
//! The interpreter is `$RELKIN_PYTHON` (a venv with `pddlgym` and `pddl`);
//! without it the test prints why it skips. With it, a missing package or a
//! parse failure fails the test.

#[path = "support/fixture_sets.rs"]
mod fixture_sets;

use std::path::{Path, PathBuf};
use std::process::Command;

const FIX: &str = "tests/fixtures/libprada";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn relkin(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_relkin"))
        .args(args)
        .output()
        .expect("run relkin");
    assert!(
        out.status.success(),
        "relkin {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("relkin-ppddl-{}-{name}", std::process::id()))
}

/// Export `rules` both ways; returns the two files and the number of
/// actions the domain must have (one per rule, one default per action
/// symbol with rules or a default rule).
fn export(name: &str, symbols: &Path, rules: &Path) -> (PathBuf, PathBuf) {
    let (ppddl, fond) = (tmp(&format!("{name}.ppddl")), tmp(&format!("{name}.pddl")));
    let s = symbols.to_str().unwrap();
    let r = rules.to_str().unwrap();
    relkin(&[
        "export",
        "--symbols",
        s,
        "--ppddl",
        r,
        "-o",
        ppddl.to_str().unwrap(),
    ]);
    relkin(&[
        "export",
        "--symbols",
        s,
        "--ppddl",
        r,
        "--fond",
        "-o",
        fond.to_str().unwrap(),
    ]);
    (ppddl, fond)
}

#[test]
fn exports_of_learned_and_fixture_rules_load_in_pddlgym_and_pddl() {
    let Ok(python) = std::env::var("RELKIN_PYTHON") else {
        eprintln!("skipped: RELKIN_PYTHON is not set (a python with pddlgym and pddl)");
        return;
    };
    let fix = root().join(FIX);
    // (name, symbols, data): rules learned from each fixture data set.
    let learned = fixture_sets::FIXTURE_DATA;
    let mut files: Vec<(String, PathBuf, PathBuf)> = Vec::new();
    let mut with_numbers = 0;
    for (name, syms, data) in learned {
        let rules = tmp(&format!("{name}.rk"));
        relkin(&[
            "learn",
            "--symbols",
            fix.join(syms).to_str().unwrap(),
            "--data",
            fix.join(data).to_str().unwrap(),
            "--seed",
            "1",
            "--restarts",
            "1",
            "--max-rounds",
            "150",
            "-o",
            rules.to_str().unwrap(),
        ]);
        let text = std::fs::read_to_string(&rules).unwrap();
        if text.contains(" += ") || text.contains(") = ") {
            with_numbers += 1;
        }
        let (p, f) = export(name, &fix.join(syms), &rules);
        files.push((name.to_string(), p, f));
        let _ = std::fs::remove_file(&rules);
    }
    // The function-literal encoding is exercised, not only plain predicates.
    assert!(with_numbers >= 1, "no learned rules with function literals");
    // The fixtures' own rules files.
    for (name, syms, rules) in [
        ("planner", "planner/symbols.dat", "planner/rules.dat"),
        (
            "relational_plan",
            "relational_plan/symbols.dat",
            "relational_plan/rules.dat",
        ),
        (
            "relational_basic",
            "relational_basic/symbols.dat",
            "relational_basic/rules.dat",
        ),
        (
            "playground_rules",
            "playground/symbols.dat",
            "playground/rules.dat",
        ),
        (
            "nonBinary_rules",
            "relational_nonBinarySymbols/scaleSymbols.dat",
            "relational_nonBinarySymbols/rules.dat",
        ),
        (
            "learned_rules",
            "relational_learn/symbols.dat",
            "relational_learn/learned_rules.dat",
        ),
    ] {
        let (p, f) = export(name, &fix.join(syms), &fix.join(rules));
        files.push((name.to_string(), p, f));
    }
    let mut cmd = Command::new(&python);
    cmd.arg(root().join("tests/python/parse_domains.py"));
    for (_, p, f) in &files {
        cmd.arg(p).arg(f);
    }
    let out = cmd.output().expect("run $RELKIN_PYTHON");
    assert!(
        out.status.success(),
        "a PDDL reader rejects an export:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), files.len(), "{stdout}");
    for ((name, p, f), line) in files.iter().zip(&lines) {
        // Both readers see every action of the file.
        let text = std::fs::read_to_string(p).unwrap();
        let actions = text.matches("(:action ").count();
        assert!(actions > 0, "{name}: no actions");
        let want = |k: &str| line.contains(&format!("\"{k}\": {actions}"));
        assert!(
            want("pddlgym_operators") && want("pddl_actions"),
            "{name}: {actions} actions, readers saw {line}"
        );
        eprintln!("{name}: {line}");
        let _ = std::fs::remove_file(p);
        let _ = std::fs::remove_file(f);
    }
}
