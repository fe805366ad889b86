//! `relkin learn`, `score`, `cover`, `predict` and `export` on the reference's
//! task-sensitive demo data (paper parameters: α 1e-5, p_min 1e-7, β 30).

use std::path::PathBuf;
use std::process::Command;

const DEMO: &str = "tests/fixtures/libprada/tasksensitive_example";

fn relkin(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_relkin"))
        .args(args)
        .output()
        .expect("run relkin")
}

fn demo(f: &str) -> String {
    format!("{}/{DEMO}/{f}", env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("relkin-cli-learn-{}-{name}", std::process::id()))
}

fn json(out: &std::process::Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn learn_then_score_cover_predict_and_export() {
    let (syms, data) = (demo("symbols.dat"), demo("data.dat"));
    let rules = tmp("rules.rk");
    let r = rules.to_str().unwrap();
    let learned = json(&relkin(&[
        "learn",
        "--symbols",
        &syms,
        "--data",
        &data,
        "--score",
        "ts",
        "--alpha",
        "1e-5",
        "--pmin",
        "1e-7",
        "--beta",
        "30",
        "--seed",
        "1",
        // One search run ends in the local optimum −20.60 (default rule
        // explaining the no-ops) for about one seed in six: measured 9/60
        // seeds before SplitOnLiteralPartitions and 11/60 after; seed 1 is
        // one of them now. Restarts are the remedy, so the test uses them.
        "--restarts",
        "4",
        "--json",
        "-o",
        r,
    ]));
    for k in [
        "score",
        "log_likelihood",
        "penalty",
        "variance",
        "rules",
        "stop_reason",
        "rounds",
        "seconds",
    ] {
        assert!(!learned[k].is_null(), "learn --json lacks {k}: {learned}");
    }
    // The reference's TS score on this data is −9.03720 (higher is better).
    assert!(learned["score"].as_f64().unwrap() >= -9.0373, "{learned}");
    let scored = json(&relkin(&[
        "score",
        "--symbols",
        &syms,
        "--rules",
        r,
        "--data",
        &data,
        "--score",
        "ts",
        "--json",
    ]));
    assert!((scored["score"].as_f64().unwrap() - learned["score"].as_f64().unwrap()).abs() < 1e-6);

    let out = relkin(&[
        "cover",
        "--symbols",
        &syms,
        "--rules",
        r,
        "--data",
        &data,
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<serde_json::Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 4);
    for (i, l) in lines.iter().enumerate() {
        assert_eq!(l["experience"], i);
        assert!(l["action"].as_str().unwrap().starts_with("push_"));
        // The learned rules explain every demo experience with a unique rule.
        let by = l["explained_by"].as_u64().expect("a rule, not the default");
        assert!(
            l["covering"]
                .as_array()
                .unwrap()
                .iter()
                .any(|c| c[0] == by && c[1] == 1)
        );
    }

    // The discovery push_forward(33) in the first state is predicted with value ≈ +1.
    let state = tmp("state.dat");
    let first_state = std::fs::read_to_string(&data)
        .unwrap()
        .lines()
        .nth(1)
        .unwrap()
        .to_string();
    std::fs::write(&state, first_state).unwrap();
    let p = json(&relkin(&[
        "predict",
        "--symbols",
        &syms,
        "--rules",
        r,
        "--state",
        state.to_str().unwrap(),
        "--action",
        "push_forward(33)",
        "--json",
    ]));
    assert!((p["value"].as_f64().unwrap() - 1.0).abs() < 1e-3, "{p}");
    assert!(
        p["outcomes"][0]["state"]
            .as_str()
            .unwrap()
            .contains("rev(32 33)"),
        "{p}"
    );

    let pddl = tmp("domain.ppddl");
    let out = relkin(&[
        "export",
        "--symbols",
        &syms,
        "--ppddl",
        r,
        "-o",
        pddl.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&pddl).unwrap();
    assert!(text.contains("(define (domain") && text.contains("probabilistic"));
    for f in [rules, state, pddl] {
        let _ = std::fs::remove_file(f);
    }
}

#[test]
fn bad_parameters_and_files_exit_2_with_one_line() {
    let out = relkin(&[
        "learn",
        "--symbols",
        &demo("symbols.dat"),
        "--data",
        "/nonexistent.dat",
        "-o",
        "/tmp/x",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&out.stderr).lines().count(), 1);
    let out = relkin(&[
        "learn",
        "--symbols",
        &demo("symbols.dat"),
        "--data",
        &demo("data.dat"),
        "--alpha",
        "-1",
        "-o",
        "/tmp/x",
    ]);
    assert_eq!(out.status.code(), Some(2));
}

/// Issue 12 §1: at its defaults `relkin learn` reaches the reference's
/// Pasula score on its demo (−1.38643), also with the seeds whose single
/// runs stop at −12.95064 (1 and 13), and never scores below the best of the
/// single runs with seeds 1 … 8 (`--restarts 1 --seed k`).
#[test]
fn default_learn_never_loses_to_single_runs() {
    let (syms, data) = (demo("symbols.dat"), demo("data.dat"));
    let run = |extra: &[&str]| -> f64 {
        let out = tmp(&format!("budget-{}.rk", extra.join("-")));
        let mut args = vec![
            "learn",
            "--symbols",
            &syms,
            "--data",
            &data,
            "--score",
            "pasula",
            "--json",
            "-o",
        ];
        let o = out.to_str().unwrap().to_string();
        args.push(&o);
        args.extend_from_slice(extra);
        let v = json(&relkin(&args));
        let _ = std::fs::remove_file(&out);
        v["score"].as_f64().unwrap()
    };
    let default = run(&[]);
    assert!(default >= -1.38644, "{default}");
    for seed in ["1", "13"] {
        let s = run(&["--seed", seed]);
        assert!(s >= -1.38644, "--seed {seed}: {s}");
    }
    let single_1 = run(&["--restarts", "1", "--seed", "1"]);
    assert!((single_1 - -12.95064).abs() < 1e-4, "{single_1}");
    for k in 1..=8 {
        let s = run(&["--restarts", "1", "--seed", &k.to_string()]);
        assert!(
            default >= s - 1e-6 * s.abs(),
            "seed {k}: {s} > default {default}"
        );
    }
}

/// Without `--symbols`, the vocabulary is the input's own `symbols:` section
/// (native files) or the `symbols.dat` beside it; the rules and scores are
/// those of the explicit flag, and a file with neither is refused, naming
/// the file.
#[test]
fn symbols_default_to_the_inputs_own_section_or_the_file_beside_them() {
    let (syms, data) = (demo("symbols.dat"), demo("data.dat"));
    let learn = |extra: &[&str], data: &str, out: &str| {
        let mut args = vec![
            "learn", "--data", data, "--score", "ts", "--seed", "3", "-o", out, "--json",
        ];
        args.extend_from_slice(extra);
        json(&relkin(&args))
    };
    // libPRADA data: symbols.dat beside it.
    let (a, b) = (tmp("flag.rk"), tmp("beside.rk"));
    let with_flag = learn(&["--symbols", &syms], &data, a.to_str().unwrap());
    let beside = learn(&[], &data, b.to_str().unwrap());
    assert_eq!(with_flag["score"], beside["score"]);
    let rules_flag = std::fs::read_to_string(&a).unwrap();
    assert_eq!(rules_flag, std::fs::read_to_string(&b).unwrap());

    // Native data with its own symbols section, in a folder without
    // symbols.dat: the same experiences, so the same rules.
    let dir = tmp("own");
    std::fs::create_dir_all(&dir).unwrap();
    let native = dir.join("data.rk");
    let conv = relkin(&[
        "convert",
        "--symbols",
        &syms,
        &data,
        "--to",
        "native",
        "-o",
        native.to_str().unwrap(),
    ]);
    assert!(
        conv.status.success(),
        "{}",
        String::from_utf8_lossy(&conv.stderr)
    );
    assert!(
        std::fs::read_to_string(&native)
            .unwrap()
            .contains("symbols:")
    );
    let c = tmp("own.rk");
    let own = learn(&[], native.to_str().unwrap(), c.to_str().unwrap());
    assert_eq!(own["score"], with_flag["score"]);
    assert_eq!(own["rules"], with_flag["rules"]);
    // score and cover take the rules file's section too.
    let scored = json(&relkin(&[
        "score",
        "--rules",
        c.to_str().unwrap(),
        "--data",
        native.to_str().unwrap(),
        "--score",
        "ts",
        "--json",
    ]));
    let (s, l) = (
        scored["score"].as_f64().unwrap(),
        own["score"].as_f64().unwrap(),
    );
    assert!((s - l).abs() < 1e-9 * l.abs().max(1.0), "{s} vs {l}");

    // libPRADA data alone in a folder: exit 2, one line naming the file.
    let lonely_dir = tmp("lonely");
    std::fs::create_dir_all(&lonely_dir).unwrap();
    let lonely = lonely_dir.join("data.dat");
    std::fs::copy(&data, &lonely).unwrap();
    let out = relkin(&[
        "learn",
        "--data",
        lonely.to_str().unwrap(),
        "-o",
        "/dev/null",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("data.dat: needs a vocabulary: pass --symbols"),
        "{err}"
    );
    for p in [&a, &b, &c] {
        let _ = std::fs::remove_file(p);
    }
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&lonely_dir);
}
