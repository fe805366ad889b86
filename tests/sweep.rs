//! `relkin sweep` on this machine: resuming after a killed run, the Slurm
//! scripts without a scheduler, the shipped example, bad input.
//! (`tests/slurm.rs` runs the scripts on a real Slurm.)

use serde_json::Value as Json;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn relkin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_relkin"))
        .args(args)
        .output()
        .expect("run relkin")
}

fn ok(args: &[&str]) -> String {
    let o = relkin(args);
    assert!(
        o.status.success(),
        "relkin {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).to_string()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("relkin-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn read_json(p: &Path) -> Json {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn without_timings(mut j: Json) -> Json {
    j.as_object_mut().unwrap().remove("timings");
    j
}

/// 6 symbolic cells: 3 fast random ones, then 3 task-sensitive ones.
const SPEC: &str = r#"
name = "resume"
[fixed]
backend = "symbolic"
runs = 1
episodes = 2
restarts = 1
[grid]
experiment = ["chain"]
learner = ["random", "ts"]
seed = [1, 2, 3]
"#;

fn entries(d: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(d)
        .map(|r| r.flatten().map(|e| e.path()).collect())
        .unwrap_or_default()
}

#[test]
fn a_killed_run_leaves_whole_cells_and_the_next_run_does_the_rest() {
    let d = tmp("resume");
    let spec = d.join("s.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let out = d.join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_relkin"))
        .args(["sweep", "run", s(&spec), "--out", s(&out), "--jobs", "1"])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Kill it (SIGKILL) while it writes the first task-sensitive cell.
    let t = Instant::now();
    let busy = || entries(&out.join("cells")).len() >= 3 && !entries(&out.join("tmp")).is_empty();
    while !busy() {
        assert!(
            t.elapsed() < Duration::from_secs(120),
            "the run never got to cell 3"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = entries(&out.join("cells"));
    assert!(done.len() >= 3 && done.len() < 6, "{done:?}");
    for c in &done {
        assert!(c.join("cell.json").exists(), "half-written {}", c.display());
    }
    let plan = ok(&["sweep", "plan", s(&spec), "--out", s(&out)]);
    assert!(
        plan.contains(&format!("6 cells, {} complete", done.len())),
        "{plan}"
    );
    assert!(plan.contains("left by killed runs"), "{plan}");
    let before: Vec<Vec<u8>> = done
        .iter()
        .map(|c| std::fs::read(c.join("cell.json")).unwrap())
        .collect();

    let o = relkin(&["sweep", "run", s(&spec), "--out", s(&out), "--jobs", "2"]);
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!("{} of 6 cells to run", 6 - done.len())),
        "{err}"
    );
    for (c, b) in done.iter().zip(&before) {
        assert_eq!(
            &std::fs::read(c.join("cell.json")).unwrap(),
            b,
            "{} re-ran",
            c.display()
        );
    }
    // A third run has nothing to do.
    let o = relkin(&["sweep", "run", s(&spec), "--out", s(&out)]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("0 of 6 cells to run"));

    // The same as one uninterrupted run.
    let fresh = d.join("fresh");
    ok(&["sweep", "run", s(&spec), "--out", s(&fresh), "--jobs", "2"]);
    let a = read_json(&out.join("summary.json"));
    assert_eq!(a["complete"], 6);
    assert_eq!(
        without_timings(a),
        without_timings(read_json(&fresh.join("summary.json")))
    );
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 7);
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(
        report.contains("![final_reward by learner](plots/learner.png)"),
        "{report}"
    );
}

#[test]
fn slurm_scripts_cover_the_missing_cells_with_absolute_paths() {
    let d = tmp("scripts");
    let spec = d.join("s.toml");
    std::fs::write(&spec, SPEC.replace("\"ts\"", "\"nn\"")).unwrap();
    let out = d.join("out");
    ok(&[
        "sweep",
        "run-cell",
        s(&spec),
        "--out",
        s(&out),
        "--index",
        "1",
    ]);
    let printed = ok(&[
        "sweep",
        "slurm",
        s(&spec),
        "--out",
        s(&out),
        "--partition",
        "short",
        "--time",
        "0:30:00",
        "--cpus-per-task",
        "2",
        "--sbatch=--mem=1G",
    ]);
    assert!(printed.contains("5 of 6 cells: --array=0,2-5"), "{printed}");
    assert!(
        printed.contains("sbatch --dependency=afterany:$jid"),
        "{printed}"
    );
    let a = std::fs::read_to_string(out.join("slurm/array.sh")).unwrap();
    for line in [
        "#SBATCH --array=0,2-5\n",
        "#SBATCH --partition=short\n",
        "#SBATCH --time=0:30:00\n",
        "#SBATCH --cpus-per-task=2\n",
        "#SBATCH --mem=1G\n",
    ] {
        assert!(a.contains(line), "{line} in {a}");
    }
    let exe = std::fs::canonicalize(env!("CARGO_BIN_EXE_relkin")).unwrap();
    assert!(
        a.contains(&format!(
            "exec '{}' sweep run-cell '{}'",
            exe.display(),
            spec.display()
        )),
        "{a}"
    );
    assert!(a.contains("--index \"$SLURM_ARRAY_TASK_ID\""), "{a}");
    let c = std::fs::read_to_string(out.join("slurm/collect.sh")).unwrap();
    assert!(
        c.contains(&format!(
            "sweep collect '{}' --out '{}'",
            spec.display(),
            out.display()
        )),
        "{c}"
    );
    assert!(out.join("slurm/logs").is_dir());

    // The fingerprint in the script refuses a changed spec.
    let fp = a.split("--fingerprint ").nth(1).unwrap().trim().to_string();
    ok(&[
        "sweep",
        "run-cell",
        s(&spec),
        "--out",
        s(&out),
        "--index",
        "0",
        "--fingerprint",
        &fp,
    ]);
    std::fs::write(&spec, SPEC.replace("[1, 2, 3]", "[1, 2, 4]")).unwrap();
    let o = relkin(&[
        "sweep",
        "run-cell",
        s(&spec),
        "--out",
        s(&out),
        "--index",
        "0",
        "--fingerprint",
        &fp,
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("changed since the job was written"));
}

#[test]
fn the_shipped_small_sweep_has_eight_symbolic_cells() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/sweeps/small.toml");
    let out = tmp("small");
    let plan = ok(&["sweep", "plan", s(&spec), "--out", s(&out)]);
    assert!(plan.contains("sweep small: 8 cells, 0 complete"), "{plan}");
    let text = std::fs::read_to_string(&spec).unwrap();
    assert!(text.contains("backend = \"symbolic\""));
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let d = tmp("bad");
    let spec = d.join("bad.toml");
    std::fs::write(
        &spec,
        "name = \"b\"\n[grid]\nexperiment = [\"chain\"]\nlearner = [\"ts\", \"tss\"]\n",
    )
    .unwrap();
    let o = relkin(&["sweep", "plan", s(&spec)]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("bad.toml:4:18: `learner` must be one of random, nn, default, ts, got tss"),
        "{err}"
    );

    std::fs::write(&spec, SPEC).unwrap();
    let o = relkin(&[
        "sweep",
        "run-cell",
        s(&spec),
        "--out",
        s(&d),
        "--index",
        "6",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("out of range: the sweep has 6 cells"));

    let o = relkin(&["sweep", "plan", s(&d.join("none.toml"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("none.toml:1:1: cannot read"));
}

#[test]
fn docs_list_every_parameter_and_metric_of_the_paper_experiments() {
    use relkin::lab::sweep::ExperimentKind;
    use relkin::lab::sweep::paper::PaperKind;
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/sweeps.md"))
        .unwrap();
    for d in PaperKind.parameters() {
        let row = doc
            .lines()
            .find(|l| l.starts_with(&format!("| `{}` |", d.name)))
            .unwrap_or_else(|| panic!("docs/sweeps.md has no row for `{}`", d.name));
        let default = d.default.to_string();
        let default = default.strip_suffix(".0").unwrap_or(&default);
        assert!(
            row.contains(&format!("| {default} |")),
            "default {default} in {row}"
        );
    }
    for (m, _) in PaperKind.metrics() {
        assert!(doc.contains(&format!("| `{m}` |")), "metric {m}");
    }
}
