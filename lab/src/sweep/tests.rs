//! The runners, the store and the collector on a toy kind of experiment
//! (registered through the extension point): failures and panics recorded
//! per cell, resuming, atomic cells, order independence of the merge.

use super::kind::{CellOutput, CellProgress, ExperimentKind, Kinds};
use super::local::{self, RunOptions};
use super::value::{ParamDef, ParamType, Params, Value};
use super::{CellIndex, CellState, Status, Sweep, collect, spec};
use serde_json::Value as Json;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// `toy`: metric `score` = seed² / 10 + x; fails for seed 3, panics for
/// seed 4 (when `fragile` = 1); counts its runs.
struct Toy {
    runs: &'static AtomicUsize,
}

impl ExperimentKind for Toy {
    fn name(&self) -> &str {
        "toy"
    }
    fn experiments(&self) -> Vec<String> {
        vec!["toy".into()]
    }
    fn parameters(&self) -> Vec<ParamDef> {
        vec![
            ParamDef {
                name: "seed",
                ty: ParamType::Int { min: 0, max: 100 },
                default: Value::Int(0),
                doc: "seed",
            },
            ParamDef {
                name: "x",
                ty: ParamType::Float {
                    min: 0.0,
                    max: 10.0,
                },
                default: Value::Float(0.5),
                doc: "offset",
            },
            ParamDef {
                name: "fragile",
                ty: ParamType::Int { min: 0, max: 1 },
                default: Value::Int(0),
                doc: "whether seeds 3 and 4 break",
            },
        ]
    }
    fn metrics(&self) -> Vec<(&'static str, &'static str)> {
        vec![("score", "seed² / 10 + x"), ("undefined", "always NaN")]
    }
    fn run(
        &self,
        _experiment: &str,
        p: &Params,
        dir: &Path,
        _progress: CellProgress<'_>,
    ) -> Result<CellOutput, String> {
        self.runs.fetch_add(1, Ordering::SeqCst);
        let seed = p.int("seed")?;
        std::fs::write(dir.join("partial.txt"), "written before the end")
            .map_err(|e| e.to_string())?;
        if p.int("fragile")? == 1 {
            if seed == 3 {
                return Err("seed 3 is unlucky".into());
            }
            if seed == 4 {
                panic!("seed 4 panics");
            }
        }
        let mut o = CellOutput::default();
        o.metrics
            .insert("score".into(), (seed * seed) as f64 / 10.0 + p.float("x")?);
        o.metrics.insert("undefined".into(), f64::NAN);
        o.timings.insert("toy_seconds".into(), seed as f64 * 0.01);
        Ok(o)
    }
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("relkin-sweep-unit-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn sweep(text: &str, out: &Path, runs: &'static AtomicUsize) -> Sweep {
    let mut kinds = Kinds::empty();
    kinds.register(Toy { runs });
    let s = spec::parse(text, Path::new("toy.toml"), &kinds).unwrap();
    Sweep::new(s, PathBuf::from("toy.toml"), Some(out), kinds).unwrap()
}

const SPEC: &str = "name = 'toy'\n[fixed]\nfragile = 1\n[grid]\nexperiment = ['toy']\nx = [0.5, 2]\nseed = {from = 1, to = 5}\n";

fn without_timings(mut j: Json) -> Json {
    j.as_object_mut().unwrap().remove("timings");
    j
}

#[test]
fn failures_and_panics_are_recorded_per_cell_and_retried() {
    static RUNS: AtomicUsize = AtomicUsize::new(0);
    let out = tmp("fail");
    let sw = sweep(SPEC, &out, &RUNS);
    assert_eq!(sw.cells.len(), 10);
    let opts = RunOptions {
        jobs: 3,
        threads_per_cell: 1,
    };
    let s = local::run_missing(&sw, &opts, &|_| {}).unwrap();
    assert_eq!((s.ran, s.skipped), (10, 0));
    // Seeds 3 and 4 of both x values: indices 2, 3, 7, 8.
    let failed: Vec<u32> = s.failed.iter().map(|i| i.0).collect();
    assert_eq!(failed, [2, 3, 7, 8]);
    let states = sw.states();
    match &states[2] {
        CellState::Failed(r) => assert_eq!(r.error.as_deref(), Some("seed 3 is unlucky")),
        other => panic!("{other:?}"),
    }
    match &states[3] {
        CellState::Failed(r) => assert!(r.error.as_ref().unwrap().contains("seed 4 panics")),
        other => panic!("{other:?}"),
    }
    let c = collect::collect(&sw);
    assert_eq!((c.complete, c.failed, c.missing), (6, 4, 0));
    let failed = c.summary["failed"].as_array().unwrap();
    assert_eq!(failed.len(), 4);
    assert_eq!(failed[0]["error"], "seed 3 is unlucky");
    // Groups by x (seed pooled): x = 0.5 has seeds 1, 2, 5 complete.
    let g = &c.summary["groups"][0];
    assert_eq!(g["params"]["x"], 0.5);
    assert_eq!(g["complete"], 3);
    let m = &g["metrics"]["score"];
    assert_eq!(m["n"], 3);
    let want = (0.1 + 0.4 + 2.5) / 3.0 + 0.5;
    assert!((m["mean"].as_f64().unwrap() - want).abs() < 1e-12);
    // A metric no cell defines is left out.
    assert!(g["metrics"].get("undefined").is_none());
    // A second run retries exactly the failed cells.
    let before = RUNS.load(Ordering::SeqCst);
    let s = local::run_missing(&sw, &opts, &|_| {}).unwrap();
    assert_eq!((s.ran, s.skipped, s.failed.len()), (4, 6, 4));
    assert_eq!(RUNS.load(Ordering::SeqCst) - before, 4);
}

#[test]
fn a_cell_folder_exists_only_with_its_record() {
    static RUNS: AtomicUsize = AtomicUsize::new(0);
    let out = tmp("atomic");
    let sw = sweep(SPEC, &out, &RUNS);
    // A run killed mid-cell leaves a staging folder, never a cell folder.
    let cell = &sw.cells[0];
    let staged = sw.store.stage(cell).unwrap();
    std::fs::write(staged.join("episodes.csv"), "half").unwrap();
    assert_eq!(sw.store.state(cell), CellState::Missing);
    assert!(!sw.store.cell_dir(cell).exists());
    assert_eq!(sw.store.staged().len(), 1);
    // A cell folder with a corrupt record counts as missing.
    let d = sw.store.cell_dir(&sw.cells[1]);
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("cell.json"), "{ half").unwrap();
    assert_eq!(sw.missing().len(), 10);
    // Running cell 0 replaces its staging folder and commits.
    let rec = local::run_cell(&sw, CellIndex(0), &|_, _| {}).unwrap();
    assert_eq!(rec.status, Status::Complete);
    assert!(sw.store.cell_dir(cell).join("partial.txt").exists());
    assert!(sw.store.staged().is_empty());
    assert!(sw.store.state(cell).is_complete());
    // A failed attempt is replaced by a later success.
    let fragile = &sw.cells[2];
    assert_eq!(
        local::run_cell(&sw, CellIndex(2), &|_, _| {})
            .unwrap()
            .status,
        Status::Failed
    );
    let sound = sweep(&SPEC.replace("fragile = 1", "fragile = 0"), &out, &RUNS);
    // Another fixed value, other ids: the fragile cell stays failed.
    assert!(matches!(sw.store.state(fragile), CellState::Failed(_)));
    assert!(sound.cells.iter().all(|c| c.id != fragile.id));
    assert!(local::run_cell(&sw, CellIndex(99), &|_, _| {}).is_err());
}

#[test]
fn the_merge_does_not_depend_on_the_order_or_the_parallelism() {
    static RUNS: AtomicUsize = AtomicUsize::new(0);
    let spec = SPEC.replace("fragile = 1", "fragile = 0");
    let a = sweep(&spec, &tmp("order-a"), &RUNS);
    local::run_missing(
        &a,
        &RunOptions {
            jobs: 4,
            threads_per_cell: 1,
        },
        &|_| {},
    )
    .unwrap();
    let b = sweep(&spec, &tmp("order-b"), &RUNS);
    for i in (0..b.cells.len() as u32).rev() {
        local::run_cell(&b, CellIndex(i), &|_, _| {}).unwrap();
    }
    let (ca, cb) = (collect::collect(&a), collect::collect(&b));
    assert_eq!(ca.complete, 10);
    assert_eq!(
        without_timings(ca.summary.clone()),
        without_timings(cb.summary.clone())
    );
    // Timings are there, apart.
    assert!(ca.summary["timings"]["groups"][0]["timings"]["toy_seconds"]["mean"].is_number());
    // The CSV differs only in its timing columns.
    let strip = |csv: &str| -> Vec<String> {
        csv.lines()
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                f[..f.len() - 3].join(",")
            })
            .collect()
    };
    assert_eq!(strip(&ca.csv), strip(&cb.csv));
    assert!(
        ca.csv
            .lines()
            .next()
            .unwrap()
            .ends_with("toy_seconds,wall_seconds,error")
    );
    // Writing puts every file in place.
    ca.write(&a).unwrap();
    for f in ["sweep.csv", "summary.json", "REPORT.md"] {
        assert!(a.out().join(f).exists(), "{f}");
    }
    let report = std::fs::read_to_string(a.out().join("REPORT.md")).unwrap();
    assert!(report.contains("| x | score |"), "{report}");
    assert!(report.contains("![score by x](plots/x.png)"), "{report}");
}
