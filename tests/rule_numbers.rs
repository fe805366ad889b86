//! `relkin cover` and `relkin predict` number rules as the rules file does:
//! for each fixture rules file, the number printed for a covering rule is
//! the number in that rule's `# Rule #N` header (the rule's position when
//! the file has no headers), the default rule is rule #0, and a native copy
//! of the file keeps the numbers.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const FIX: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/libprada");

fn relkin(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_relkin"))
        .args(args)
        .output()
        .expect("run relkin");
    assert!(
        out.status.success(),
        "relkin {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("relkin-numbers-{}-{name}", std::process::id()))
}

/// `relkin cover --json`: per experience, the covering rules' numbers and
/// the explaining rule's number with its default flag.
fn cover(symbols: &str, rules: &Path, data: &str) -> Vec<(Vec<u64>, u64, bool)> {
    relkin(&[
        "cover",
        "--symbols",
        symbols,
        "--rules",
        rules.to_str().unwrap(),
        "--data",
        data,
        "--json",
    ])
    .lines()
    .map(|l| {
        let v: Value = serde_json::from_str(l).unwrap();
        let covering = v["covering"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c[0].as_u64().unwrap())
            .collect();
        (
            covering,
            v["explained_by"].as_u64().unwrap(),
            v["default"].as_bool().unwrap(),
        )
    })
    .collect()
}

/// The non-default rule blocks of a libPRADA rules file with their numbers:
/// the `# Rule #N` header before each `ACTION:` (commented-out rules have
/// none), or the position for files without headers.
fn blocks(text: &str) -> Vec<(u64, String)> {
    let mut out = Vec::new();
    let mut header: Option<u64> = None;
    let mut cur: Option<(u64, String)> = None;
    let mut position = 0;
    for line in text.lines() {
        let t = line.trim();
        if let Some(rest) = t.strip_prefix("# Rule #") {
            header = rest.split_whitespace().next().and_then(|n| n.parse().ok());
            out.extend(cur.take());
            continue;
        }
        if t.starts_with("ACTION:") {
            out.extend(cur.take());
            position += 1;
            cur = Some((header.take().unwrap_or(position), String::new()));
        }
        if let Some((_, body)) = &mut cur {
            body.push_str(line);
            body.push('\n');
        }
    }
    out.extend(cur);
    out.retain(|(_, body)| !body.contains("default()"));
    out
}

#[test]
fn cover_prints_the_numbers_of_the_rules_file() {
    let cases = [
        (
            "relational_learn/symbols.dat",
            "relational_learn/learned_rules.dat",
            "relational_learn/data.dat",
        ),
        (
            "playground/symbols.dat",
            "playground/rules.dat",
            "playground/data.dat",
        ),
        (
            "playground/symbols.dat",
            "relational_basic/rules.dat",
            "relational_learn/data.dat",
        ),
        (
            "relational_nonBinarySymbols/scaleSymbols.dat",
            "relational_nonBinarySymbols/rules.dat",
            "relational_nonBinarySymbols/scaleSamples.dat",
        ),
    ];
    let mut checked = 0;
    for (syms, rules, data) in cases {
        let (syms, data) = (format!("{FIX}/{syms}"), format!("{FIX}/{data}"));
        let path = Path::new(FIX).join(rules);
        let full = cover(&syms, &path, &data);
        let text = std::fs::read_to_string(&path).unwrap();
        let bl = blocks(&text);
        assert!(!bl.is_empty(), "{rules}: no rules");
        let numbers: Vec<u64> = bl.iter().map(|b| b.0).collect();
        for (n, body) in &bl {
            // The rule alone, under its own header: exactly the experiences
            // it covers there are those the full file says rule #n covers.
            let one = tmp(&format!("{n}.dat"));
            std::fs::write(&one, format!("# Rule #{n}\n{body}")).unwrap();
            let alone = cover(&syms, &one, &data);
            for (i, (f, a)) in full.iter().zip(&alone).enumerate() {
                assert_eq!(
                    f.0.contains(n),
                    !a.0.is_empty(),
                    "{rules}: experience {i}: rule #{n} covers it alone but the file's cover says {:?}",
                    f.0
                );
                assert!(a.0.iter().all(|x| x == n), "{rules}: {:?}", a.0);
                checked += usize::from(!a.0.is_empty());
            }
            let _ = std::fs::remove_file(&one);
        }
        for (i, (cov, by, default)) in full.iter().enumerate() {
            assert!(
                cov.iter().all(|c| numbers.contains(c)),
                "{rules} {i}: {cov:?}"
            );
            if *default {
                assert_eq!(*by, 0, "{rules} {i}: the default rule is rule #0");
            } else {
                assert!(cov.contains(by), "{rules} {i}");
            }
        }
    }
    assert!(checked > 20, "only {checked} covered experiences checked");
}

#[test]
fn playground_keeps_rule_3_in_text_native_and_predict() {
    let syms = format!("{FIX}/playground/symbols.dat");
    let rules = format!("{FIX}/playground/rules.dat");
    let data = format!("{FIX}/playground/data.dat");
    // The file's only rule is `# Rule #3` (rule #2 is commented out).
    let text = relkin(&[
        "cover",
        "--symbols",
        &syms,
        "--rules",
        &rules,
        "--data",
        &data,
    ]);
    assert!(
        text.contains("covered by [rule #3 (1)]; explained by rule #3"),
        "{text}"
    );
    let native = tmp("playground.rk");
    relkin(&[
        "convert",
        &rules,
        "--symbols",
        &syms,
        "--to",
        "native",
        "-o",
        native.to_str().unwrap(),
    ]);
    let n = std::fs::read_to_string(&native).unwrap();
    assert!(n.contains("rule 3 grab(X):"), "{n}");
    assert_eq!(cover(&syms, &native, &data)[0].1, 3);
    // Back to libPRADA: the header is still `# Rule #3`.
    let back = tmp("playground.dat");
    relkin(&[
        "convert",
        native.to_str().unwrap(),
        "--symbols",
        &syms,
        "--to",
        "libprada",
        "-o",
        back.to_str().unwrap(),
    ]);
    let b = std::fs::read_to_string(&back).unwrap();
    assert!(b.contains("# Rule #3"), "{b}");
    // predict names the same rule.
    let state = tmp("state.dat");
    let first = std::fs::read_to_string(&data).unwrap();
    let pre = first
        .lines()
        .find(|l| l.contains('(') && !l.starts_with('#'))
        .unwrap();
    std::fs::write(&state, pre).unwrap();
    let p: Value = serde_json::from_str(&relkin(&[
        "predict",
        "--symbols",
        &syms,
        "--rules",
        &rules,
        "--state",
        state.to_str().unwrap(),
        "--action",
        "grab(70)",
        "--json",
    ]))
    .unwrap();
    assert_eq!(p["rule"], 3, "{p}");
    assert_eq!(p["default"], false, "{p}");
    for f in [native, back, state] {
        let _ = std::fs::remove_file(f);
    }
}
