//! Replays the inputs the fuzzers found (`tests/fuzz_regressions/*/`, see
//! its README): each loads, or fails with the expected message, and
//! `relkin check` exits 0 or 2 with one line — never a panic, hang or
//! out-of-memory. What loads round-trips through the native syntax.

use relkin::engine::io::{self, Syntax, vocabularies_equal};
use relkin::engine::{Deriver, State, Vocabulary};
use relkin::pddl;
use relkin::rules::io as rules_io;
use std::path::{Path, PathBuf};
use std::process::Command;

fn cases() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_regressions");
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(&root)
        .expect("tests/fuzz_regressions")
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    dirs
}

/// The case's input file: the one named state/data/rules/goal/domain (a
/// case with a `learn` file holds data).
fn input(dir: &Path) -> (PathBuf, String) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let stem = p.file_stem().unwrap().to_string_lossy().to_string();
        if ["state", "data", "rules", "goal", "domain"].contains(&stem.as_str()) {
            return (p, stem);
        }
    }
    panic!("{}: no state/data/rules/goal/domain file", dir.display());
}

fn symbols(dir: &Path) -> Option<PathBuf> {
    ["symbols.dat", "symbols.rk"]
        .iter()
        .map(|f| dir.join(f))
        .find(|p| p.exists())
}

/// Load the case as the CLI would; on success, check its native round trip.
fn replay(dir: &Path) -> Result<(), String> {
    let (file, kind) = input(dir);
    let mut v = match symbols(dir) {
        Some(s) => io::load_symbols(&s, None).map_err(|e| e.to_string())?,
        None => Vocabulary::new(),
    };
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let nat = Syntax::Native;
    match kind.as_str() {
        "state" => {
            let facts = io::load_state(&file, None, &mut v).map_err(|e| err(&e))?;
            let d = Deriver::new(&v).map_err(|e| err(&e))?;
            let all = d.derive(&v, facts.clone()).map_err(|e| err(&e))?;
            State::new(all).map_err(|e| err(&e))?;
            let t = io::write_state(&v, &facts, nat).unwrap();
            let mut v2 = Vocabulary::new();
            assert_eq!(io::read_state(&t, nat, &mut v2, None).unwrap(), facts);
            assert!(vocabularies_equal(&v, &v2));
            if file.extension().is_some_and(|e| e == "dat") {
                // A libPRADA state also reads back from its libPRADA print.
                let t = io::write_state(&v, &facts, Syntax::LibPrada).unwrap();
                let mut v2 = v.clone();
                let back = io::read_state(&t, Syntax::LibPrada, &mut v2, None)
                    .unwrap_or_else(|e| panic!("libPRADA print does not read back: {e}\n{t}"));
                assert_eq!(back, facts);
            }
        }
        "data" => {
            let d = io::load_experiences(&file, None, &mut v, None).map_err(|e| err(&e))?;
            let t = io::write_experiences(&v, &d.experiences, nat, d.layout).unwrap();
            let mut v2 = Vocabulary::new();
            let back = io::read_experiences(&t, nat, &mut v2, None, None).unwrap();
            assert!(io::experience_sets_equal(&d.experiences, &back.experiences));
        }
        "rules" => {
            let rs = rules_io::load_rules(&file, None, &mut v).map_err(|e| err(&e))?;
            // The PPDDL export of what loads terminates.
            let _ = relkin::rules::to_ppddl(&v, &rs);
            let t = rules_io::write_rules(&v, &rs, nat).unwrap();
            let mut v2 = Vocabulary::new();
            let back = rules_io::read_rules(&t, nat, &mut v2, None).unwrap();
            assert_eq!(format!("{back:?}"), format!("{rs:?}"));
        }
        "goal" => {
            let g = io::load_goal(&file, None, &mut v).map_err(|e| err(&e))?;
            let t = io::write_goal(&v, &g, nat).unwrap();
            let mut v2 = Vocabulary::new();
            assert_eq!(io::read_goal(&t, nat, &mut v2, None).unwrap(), g);
        }
        "domain" => {
            // A PDDL domain: its syntax tree prints back to itself, and it
            // resolves (with its exact rules or an `unsupported:` error).
            let text = std::fs::read_to_string(&file).map_err(|e| err(&e))?;
            let d = pddl::parse::parse_domain(&text).map_err(|e| err(&e))?;
            let mut back = pddl::parse::parse_domain(&pddl::print::domain(&d)).unwrap();
            back.notes.clone_from(&d.notes);
            assert_eq!(back, d);
            pddl::Domain::from_text(&text).map_err(|e| err(&e))?;
        }
        _ => unreachable!(),
    }
    Ok(())
}

#[test]
fn every_fuzz_regression_loads_or_fails_cleanly() {
    let cases = cases();
    assert!(!cases.is_empty());
    for dir in cases {
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        let expect = std::fs::read_to_string(dir.join("expect"))
            .unwrap_or_else(|_| panic!("{name}: no expect file"));
        let want = expect.lines().next().unwrap_or("").trim();
        match (replay(&dir), want) {
            (Ok(()), "ok") => {}
            (Err(e), w) if w.strip_prefix("error: ").is_some_and(|m| e.contains(m)) => {
                assert!(!e.contains('\n'), "{name}: error on several lines: {e}");
            }
            (got, w) => panic!("{name}: expected `{w}`, got {got:?}"),
        }
        // The CLI reads it without panicking: exit 0, or 2 with one line.
        let (file, _) = input(&dir);
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_relkin"));
        cmd.arg("check").arg(&file);
        if let Some(s) = symbols(&dir) {
            cmd.arg("--symbols").arg(s);
        }
        let out = cmd.output().expect("run relkin check");
        let stderr = String::from_utf8_lossy(&out.stderr);
        match out.status.code() {
            Some(0) => {}
            Some(2) => assert_eq!(stderr.trim_end().lines().count(), 1, "{name}: {stderr}"),
            c => panic!("{name}: relkin check exited with {c:?}: {stderr}"),
        }
        if dir.join("learn").exists() {
            learn(&dir, &name, &file);
        }
    }
}

/// A case with a `learn` file: `relkin learn` with its arguments on the
/// case's data succeeds, and the rules it writes read back.
fn learn(dir: &Path, name: &str, data: &Path) {
    let args = std::fs::read_to_string(dir.join("learn")).unwrap();
    let out = std::env::temp_dir().join(format!("relkin-fuzzreg-{}-{name}.rk", std::process::id()));
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_relkin"));
    cmd.arg("learn").arg("--data").arg(data).arg("-o").arg(&out);
    if let Some(s) = symbols(dir) {
        cmd.arg("--symbols").arg(s);
    }
    let run = cmd
        .args(args.split_whitespace())
        .output()
        .expect("run relkin learn");
    assert!(
        run.status.success(),
        "{name}: relkin learn {args}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let mut v = Vocabulary::new();
    rules_io::load_rules(&out, None, &mut v).unwrap_or_else(|e| panic!("{name}: {e}"));
    let _ = std::fs::remove_file(&out);
}
