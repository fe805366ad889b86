//! End-to-end runs of `relkin experiment` on the symbolic worlds: the output
//! files and their schema, and determinism across thread counts.

use std::path::Path;
use std::process::Command;

/// Run `relkin experiment <args…> --out <out>` and require success.
fn relkin_experiment(args: &[&str], out: &Path) {
    let status = Command::new(env!("CARGO_BIN_EXE_relkin"))
        .arg("experiment")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("run relkin");
    assert!(
        status.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&status.stderr)
    );
}

fn run(out: &Path, threads: usize, extra: &[&str]) {
    let threads = threads.to_string();
    let mut args = vec!["chain", "--symbolic", "--runs", "2", "--episodes", "6"];
    args.extend(["--seed", "7", "--threads", &threads]);
    args.extend(extra);
    relkin_experiment(&args, out);
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("relkin-exp-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn short_chain_experiment_writes_every_file_with_its_schema() {
    let out = tmp("schema");
    run(&out, 2, &[]);
    let csv = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "experiment",
        "run",
        "learner",
        "episode",
        "reward",
        "actions",
        "model_size",
        "learn_seconds",
    ] {
        assert!(header.contains(&col), "missing column {col}");
    }
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2 * 4 * 6, "runs x learners x episodes");
    let li = header.iter().position(|c| *c == "learner").unwrap();
    for l in ["random", "nn", "default", "ts"] {
        assert_eq!(rows.iter().filter(|r| r[li] == l).count(), 12);
    }
    let ai = header.iter().position(|c| *c == "actions").unwrap();
    assert!(
        rows.iter().all(|r| r[ai].parse::<usize>().unwrap() >= 2),
        "every chain needs two actions"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for l in ["random", "nn", "default", "ts"] {
        let s = &summary["chain"][l];
        for key in [
            "final_reward_mean",
            "final_reward_sd",
            "actions_mean",
            "actions_sd",
            "model_size_mean",
            "model_size_sd",
            "learn_seconds",
        ] {
            assert!(s[key].is_number(), "summary.chain.{l}.{key} missing: {s}");
        }
    }
    assert_eq!(summary["chain"]["random"]["model_size_mean"], 0.0);
    assert!(summary["chain"]["ts"]["model_size_mean"].as_f64().unwrap() > 0.0);
    let png = std::fs::read(out.join("chain.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(report.contains("| ts |") && report.contains("Paper:"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn records_do_not_depend_on_the_thread_count() {
    let (a, b) = (tmp("t1"), tmp("t2"));
    run(&a, 1, &["--learners", "nn,ts"]);
    run(&b, 2, &["--learners", "nn,ts"]);
    // Learning times differ between runs; every other column must not.
    let strip = |p: &Path| -> Vec<String> {
        let csv = std::fs::read_to_string(p.join("episodes.csv")).unwrap();
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let time = header
            .iter()
            .position(|&h| h == "learn_seconds")
            .expect("a learn_seconds column");
        csv.lines()
            .map(|l| {
                let mut c: Vec<&str> = l.split(',').collect();
                assert_eq!(c.len(), header.len(), "{l}");
                c.remove(time);
                c.join(",")
            })
            .collect()
    };
    assert_eq!(strip(&a), strip(&b));
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

/// `relkin experiment compactness`: both worlds in the summary, and the chain
/// again after the generalisation test; NN never stores more experiences
/// than it saw (one per action), and it never forgets one.
#[test]
fn compactness_reports_both_worlds_and_nn_stores_at_most_what_it_saw() {
    let out = tmp("compactness");
    let args = [
        "compactness",
        "--symbolic",
        "--runs",
        "2",
        "--episodes",
        "2",
    ];
    let more = [
        "--max-elements",
        "2",
        "--seed",
        "3",
        "--restarts",
        "2",
        "--generalize-chains",
        "2",
    ];
    relkin_experiment(&[&args[..], &more[..]].concat(), &out);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let at = |world: &str, k: &str| summary["compactness"][world][k].as_f64();
    for world in ["chain", "furniture", "chain_after_generalize"] {
        let c = &summary["compactness"][world];
        let num = |k: &str| {
            c[k].as_f64()
                .unwrap_or_else(|| panic!("compactness.{world}.{k} missing: {c}"))
        };
        let (stored, seen, ts) = (
            num("nn_experiences_mean"),
            num("nn_actions_mean"),
            num("ts_rules_mean"),
        );
        assert!(
            stored > 0.0 && stored <= seen,
            "{world}: {stored} stored of {seen}"
        );
        assert!((num("ratio_nn_over_ts") - stored / ts).abs() < 1e-12);
    }
    // Two long chains per run, at least two actions each, all seen by NN.
    let (seen_a, seen_c) = (
        at("chain", "nn_actions_mean").unwrap(),
        at("chain_after_generalize", "nn_actions_mean").unwrap(),
    );
    assert!(seen_c >= seen_a + 4.0, "seen {seen_a} then {seen_c}");
    let (stored_a, stored_c) = (
        at("chain", "nn_experiences_mean").unwrap(),
        at("chain_after_generalize", "nn_experiences_mean").unwrap(),
    );
    assert!(stored_c > stored_a, "stored {stored_a} then {stored_c}");
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(report.contains("NN experiences seen"), "{report}");
    assert!(report.contains("2 search run(s)"), "{report}");
    let _ = std::fs::remove_dir_all(&out);
}
