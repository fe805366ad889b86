//! The sweep's folder: one folder per finished cell, written atomically.
//!
//! ```text
//! <out>/cells/<id>/cell.json   the cell's record (complete or failed)
//! <out>/cells/<id>/…           its files (episodes.csv, REPORT.md, rules/, …)
//! <out>/tmp/<id>-<host>-<pid>  a cell being written (renamed into cells/)
//! ```
//!
//! A cell is written into `tmp/` and renamed into `cells/` only when its
//! record is written, so a killed run leaves no half-written cell: a cell
//! folder exists exactly when its record does.

use super::grid::Cell;
use super::value::Params;
use relkin_engine::io::write_atomic;
use serde::{Deserialize, Serialize};
use serde_json::Value as Json;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The format tag of `cell.json`.
pub const CELL_FORMAT: &str = "relkin-sweep-cell/1";

/// The record file in every cell folder.
pub const RECORD: &str = "cell.json";

/// How a cell ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Its metrics are complete.
    Complete,
    /// It failed; the record holds the error.
    Failed,
}

/// `cell.json`: what a cell was and what it produced.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CellRecord {
    /// [`CELL_FORMAT`].
    pub format: String,
    /// The cell's id.
    pub id: String,
    /// The cell's index when it ran (informative: indices change with the
    /// grid, ids do not).
    pub index: u32,
    /// The parameters the spec set.
    pub params: Json,
    /// Every parameter the experiment read, defaults included.
    pub resolved: Json,
    /// How it ended.
    pub status: Status,
    /// Its metrics (`null` for undefined ones); empty when it failed.
    pub metrics: BTreeMap<String, Option<f64>>,
    /// The error of a failed cell.
    pub error: Option<String>,
    /// Seconds: `wall_seconds` and what the experiment measured.
    pub timings: BTreeMap<String, f64>,
    /// Where and how it ran (host, process, Slurm job).
    pub provenance: BTreeMap<String, String>,
}

impl CellRecord {
    /// A record of `cell`.
    pub fn new(cell: &Cell, resolved: &Params, status: Status) -> CellRecord {
        CellRecord {
            format: CELL_FORMAT.into(),
            id: cell.id.clone(),
            index: cell.index.0,
            params: Json::Object(
                cell.params
                    .iter()
                    .map(|(k, v)| (k.clone(), v.to_json()))
                    .collect(),
            ),
            resolved: resolved.to_json(),
            status,
            metrics: BTreeMap::new(),
            error: None,
            timings: BTreeMap::new(),
            provenance: provenance(),
        }
    }

    /// The metric `name` (NaN when missing or undefined).
    pub fn metric(&self, name: &str) -> f64 {
        self.metrics
            .get(name)
            .copied()
            .flatten()
            .unwrap_or(f64::NAN)
    }
}

/// Host, process id and, under Slurm, the job and array task.
fn provenance() -> BTreeMap<String, String> {
    let mut p = BTreeMap::new();
    p.insert("host".into(), hostname());
    p.insert("pid".into(), std::process::id().to_string());
    for (k, var) in [
        ("slurm_job", "SLURM_ARRAY_JOB_ID"),
        ("slurm_task", "SLURM_ARRAY_TASK_ID"),
    ] {
        if let Ok(v) = std::env::var(var) {
            p.insert(k.into(), v);
        }
    }
    p
}

/// The machine's name (for provenance and staging folders).
pub fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .ok()
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "host".into())
}

/// What the folder holds for one cell.
#[derive(Clone, Debug, PartialEq)]
pub enum CellState {
    /// Finished with complete results.
    Complete(Box<CellRecord>),
    /// Finished with an error.
    Failed(Box<CellRecord>),
    /// Not run (or killed, or its record unreadable).
    Missing,
}

impl CellState {
    /// Whether the cell has complete results.
    pub fn is_complete(&self) -> bool {
        matches!(self, CellState::Complete(_))
    }
    /// The word of `relkin sweep plan`.
    pub fn word(&self) -> &'static str {
        match self {
            CellState::Complete(_) => "complete",
            CellState::Failed(_) => "failed",
            CellState::Missing => "missing",
        }
    }
}

/// The folders of a sweep.
#[derive(Clone, Debug)]
pub struct Store {
    out: PathBuf,
}

/// An I/O error naming the path.
pub(crate) fn io_err(path: &Path, e: std::io::Error) -> String {
    format!("{}: {e}", path.display())
}

impl Store {
    /// The store in `out`.
    pub fn new(out: impl Into<PathBuf>) -> Store {
        Store { out: out.into() }
    }
    /// The output folder.
    pub fn out(&self) -> &Path {
        &self.out
    }
    /// The folder of a finished cell.
    pub fn cell_dir(&self, cell: &Cell) -> PathBuf {
        self.out.join("cells").join(&cell.id)
    }
    /// The staging folder.
    pub fn tmp_dir(&self) -> PathBuf {
        self.out.join("tmp")
    }

    /// What the folder holds for `cell`.
    pub fn state(&self, cell: &Cell) -> CellState {
        let path = self.cell_dir(cell).join(RECORD);
        let Ok(text) = std::fs::read_to_string(&path) else {
            return CellState::Missing;
        };
        match serde_json::from_str::<CellRecord>(&text) {
            Ok(r) if r.id == cell.id && r.format == CELL_FORMAT => match r.status {
                Status::Complete => CellState::Complete(Box::new(r)),
                Status::Failed => CellState::Failed(Box::new(r)),
            },
            _ => CellState::Missing,
        }
    }

    /// A fresh, empty staging folder for `cell`.
    pub fn stage(&self, cell: &Cell) -> Result<PathBuf, String> {
        let tmp = self.tmp_dir();
        std::fs::create_dir_all(&tmp).map_err(|e| io_err(&tmp, e))?;
        let dir = tmp.join(format!("{}-{}-{}", cell.id, hostname(), std::process::id()));
        if dir.exists() {
            std::fs::remove_dir_all(&dir).map_err(|e| io_err(&dir, e))?;
        }
        std::fs::create_dir_all(&dir).map_err(|e| io_err(&dir, e))?;
        Ok(dir)
    }

    /// Write `record` into the staging folder `staged` and move the folder
    /// to the cell's place, replacing a failed attempt. When another process
    /// completed the cell meanwhile, its folder stays and `staged` goes.
    pub fn commit(&self, cell: &Cell, staged: &Path, record: &CellRecord) -> Result<(), String> {
        let text = serde_json::to_string_pretty(record).map_err(|e| e.to_string())? + "\n";
        let rp = staged.join(RECORD);
        write_atomic(&rp, text).map_err(|e| io_err(&rp, e))?;
        let dest = self.cell_dir(cell);
        let parent = self.out.join("cells");
        std::fs::create_dir_all(&parent).map_err(|e| io_err(&parent, e))?;
        if self.state(cell).is_complete() {
            std::fs::remove_dir_all(staged).map_err(|e| io_err(staged, e))?;
            return Ok(());
        }
        if dest.exists() {
            std::fs::remove_dir_all(&dest).map_err(|e| io_err(&dest, e))?;
        }
        match std::fs::rename(staged, &dest) {
            Ok(()) => Ok(()),
            // Lost a race against another process finishing the same cell.
            Err(_) if self.state(cell).is_complete() => {
                std::fs::remove_dir_all(staged).map_err(|e| io_err(staged, e))
            }
            Err(e) => Err(io_err(&dest, e)),
        }
    }

    /// Staging folders left in `tmp/` (cells being written, or abandoned by
    /// killed runs; safe to delete when no run is active).
    pub fn staged(&self) -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(self.tmp_dir())
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
            .collect();
        v.sort();
        v
    }
}
