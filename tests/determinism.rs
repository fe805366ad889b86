//! Determinism across processes: the same command with the same seed, run
//! as 5 separate processes with 1 worker thread and 5 with 2, writes
//! byte-identical outputs (every process has its own random hash-map seeds,
//! so no hash-map order may leak into an output). Timing fields (the
//! experiment's `learn_seconds`, the learner's `seconds`) are masked, see
//! `support::comparable`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

mod support;
use support::{Scratch, chain_data, comparable, files_under, relkin};

const PROCESSES: usize = 5;

/// One run: its label, its stdout and its output files (masked).
type Run = (String, Vec<u8>, BTreeMap<PathBuf, Vec<u8>>);
const THREADS: [usize; 2] = [1, 2];

/// Run `args` (with `{out}` replaced by a fresh output path per run) in
/// separate processes with 1 and 2 threads (`--threads` when `flag`, and
/// RAYON_NUM_THREADS always); returns stdout and the output files of each.
fn runs(dir: &Scratch, name: &str, args: &[&str], flag: bool) -> Vec<Run> {
    let mut out = Vec::new();
    for t in THREADS {
        for p in 0..PROCESSES {
            let run_dir = dir.0.join(format!("{name}-t{t}-p{p}"));
            std::fs::create_dir_all(&run_dir).unwrap();
            let target = run_dir.join("out");
            let mut a: Vec<String> = args
                .iter()
                .map(|s| s.replace("{out}", target.to_str().unwrap()))
                .collect();
            if flag {
                a.extend(["--threads".to_string(), t.to_string()]);
            }
            let o = relkin()
                .args(&a)
                .env("RAYON_NUM_THREADS", t.to_string())
                .output()
                .expect("run relkin");
            assert!(
                o.status.success(),
                "{name}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            let files = files_under(&run_dir)
                .into_iter()
                .map(|f| {
                    let bytes = std::fs::read(run_dir.join(&f)).unwrap();
                    let c = comparable(&f, &bytes);
                    (f, c)
                })
                .collect();
            // Paths of this run's outputs, as printed, are the same for all.
            let printed =
                String::from_utf8_lossy(&o.stdout).replace(run_dir.to_str().unwrap(), "<dir>");
            let stdout = comparable(Path::new("stdout.json"), printed.as_bytes());
            out.push((format!("{t} thread(s), process {p}"), stdout, files));
        }
    }
    out
}

/// Every run's stdout and files equal the first run's.
fn assert_identical(name: &str, runs: &[Run]) {
    let (first, out0, files0) = &runs[0];
    assert!(!files0.is_empty() || !out0.is_empty(), "{name}: no output");
    for (label, out, files) in &runs[1..] {
        assert!(
            out == out0,
            "{name}: stdout of {label} differs from {first}:\n{}\nvs\n{}",
            String::from_utf8_lossy(out),
            String::from_utf8_lossy(out0)
        );
        assert_eq!(
            files.keys().collect::<Vec<_>>(),
            files0.keys().collect::<Vec<_>>(),
            "{name}: files of {label}"
        );
        for (f, bytes) in files {
            assert!(
                bytes == &files0[f],
                "{name}: {} of {label} differs from {first}",
                f.display()
            );
        }
    }
}

#[test]
fn learn_is_deterministic_across_processes_and_threads() {
    let d = Scratch::new("det-learn");
    let (data, syms) = chain_data(&d, 3, 1);
    let r = runs(
        &d,
        "learn",
        &[
            "learn",
            "--symbols",
            &syms,
            "--data",
            &data,
            "--seed",
            "7",
            "--restarts",
            "3",
            "--max-rounds",
            "300",
            "--json",
            "-o",
            "{out}.rk",
        ],
        true,
    );
    assert_identical("learn", &r);
}

#[test]
fn symbolic_experiment_is_deterministic_across_processes_and_threads() {
    let d = Scratch::new("det-experiment");
    let r = runs(
        &d,
        "experiment",
        &[
            "experiment",
            "chain",
            "--symbolic",
            "--runs",
            "2",
            "--episodes",
            "2",
            "--restarts",
            "2",
            "--seed",
            "3",
            "--out",
            "{out}",
        ],
        true,
    );
    // The REPORT, which prints the wall time, is compared masked; stdout is the REPORT.
    let r: Vec<_> = r
        .into_iter()
        .map(|(l, out, f)| (l, comparable(Path::new("stdout.md"), &out), f))
        .collect();
    assert_identical("experiment --symbolic", &r);
}

#[test]
fn gen_is_deterministic_across_processes_and_threads() {
    let d = Scratch::new("det-gen");
    let r = runs(
        &d,
        "gen",
        &[
            "gen",
            "--world",
            "chain",
            "--episodes",
            "4",
            "--seed",
            "9",
            "-o",
            "{out}.dat",
            "--symbols-out",
            "{out}-symbols.dat",
        ],
        false,
    );
    assert_identical("gen", &r);
}

#[test]
fn score_and_cover_json_are_deterministic_across_processes_and_threads() {
    let d = Scratch::new("det-score");
    let (data, syms) = chain_data(&d, 3, 2);
    let rules = d.path("rules.rk");
    support::run_ok(&[
        "learn",
        "--symbols",
        &syms,
        "--data",
        &data,
        "--seed",
        "1",
        "--max-rounds",
        "300",
        "-o",
        &rules,
    ]);
    for cmd in ["score", "cover"] {
        let r = runs(
            &d,
            cmd,
            &[
                cmd,
                "--symbols",
                &syms,
                "--rules",
                &rules,
                "--data",
                &data,
                "--json",
            ],
            false,
        );
        assert_identical(cmd, &r);
    }
}
