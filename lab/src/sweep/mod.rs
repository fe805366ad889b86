//! Sweeps: a grid of experiment cells (experiment, learner, score
//! parameters, seeds, …) described in a TOML file, run locally or as a Slurm
//! job array, resumable, and merged into one table, summary and report
//! (docs/sweeps.md).
//!
//! - [`spec`]: the description file; [`grid`]: its cells, their stable ids;
//! - [`kind`]: what a cell runs (the paper's protocols in [`paper`]; the
//!   extension point for further kinds such as PDDL domains);
//! - [`store`]: one folder per finished cell, written atomically;
//! - [`local`]: run the missing cells on this machine; [`slurm`]: job array
//!   and collector scripts, submitted with `sbatch`;
//! - [`collect`]: `sweep.csv`, `summary.json`, `REPORT.md` and a plot per
//!   swept parameter ([`plot`]).
//!
//! ```no_run
//! use relkin_lab::sweep::{Kinds, Sweep, collect, local};
//! let sweep = Sweep::load("examples/sweeps/small.toml".as_ref(), None, Kinds::builtin()).unwrap();
//! let opts = local::RunOptions { jobs: 2, threads_per_cell: 1 };
//! local::run_missing(&sweep, &opts, &|_event| {}).unwrap();
//! collect::collect(&sweep).write(&sweep).unwrap();
//! ```

pub mod collect;
pub mod grid;
pub mod kind;
pub mod local;
pub mod paper;
pub mod plot;
pub mod slurm;
pub mod spec;
pub mod store;
pub mod value;

#[cfg(test)]
mod tests;

pub use grid::{Cell, CellIndex};
pub use kind::{CellOutput, ExperimentKind, Kinds};
pub use spec::{Spec, SpecError};
pub use store::{CellRecord, CellState, Status, Store};
pub use value::{ParamDef, ParamType, Params, Value};

use std::path::{Path, PathBuf};
use thiserror::Error;

/// Errors of a sweep.
#[derive(Debug, Error)]
pub enum SweepError {
    /// The spec file is bad (file:line:col).
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// A request does not fit the sweep (a cell index out of range, a spec
    /// changed since its job array was submitted).
    #[error("{0}")]
    Usage(String),
    /// Reading or writing the sweep's folder failed (the message names the
    /// path).
    #[error("{0}")]
    Io(String),
    /// Talking to Slurm failed.
    #[error("{0}")]
    Slurm(String),
}

/// A sweep: its spec, its cells and its output folder.
pub struct Sweep {
    /// The spec.
    pub spec: Spec,
    /// The spec file (absolute when loaded from a file).
    pub spec_path: PathBuf,
    /// Every cell, in grid order.
    pub cells: Vec<Cell>,
    /// The output folder.
    pub store: Store,
    kinds: Kinds,
}

impl Sweep {
    /// Load the spec at `path`; the output folder is `out`, else the spec's
    /// `out`, else `sweeps/<name>` (relative paths: to the working folder).
    pub fn load(path: &Path, out: Option<&Path>, kinds: Kinds) -> Result<Sweep, SweepError> {
        let spec = Spec::load(path, &kinds)?;
        let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
        Sweep::new(spec, abs, out, kinds)
    }

    /// A sweep of a parsed spec.
    pub fn new(
        spec: Spec,
        spec_path: PathBuf,
        out: Option<&Path>,
        kinds: Kinds,
    ) -> Result<Sweep, SweepError> {
        let out = out
            .map(Path::to_path_buf)
            .or_else(|| spec.out.clone())
            .unwrap_or_else(|| Path::new("sweeps").join(&spec.name));
        let out = std::path::absolute(&out)
            .map_err(|e| SweepError::Io(format!("{}: {e}", out.display())))?;
        Ok(Sweep {
            cells: grid::cells(&spec),
            spec,
            spec_path,
            store: Store::new(out),
            kinds,
        })
    }

    /// The output folder.
    pub fn out(&self) -> &Path {
        self.store.out()
    }

    /// The cell at `index`.
    pub fn cell(&self, index: CellIndex) -> Result<&Cell, SweepError> {
        self.cells.get(index.0 as usize).ok_or_else(|| {
            SweepError::Usage(format!(
                "cell index {} is out of range: the sweep has {} cells (0..={})",
                index.0,
                self.cells.len(),
                self.cells.len().saturating_sub(1)
            ))
        })
    }

    /// The kind that runs `cell`.
    pub fn kind_of(&self, cell: &Cell) -> Option<&dyn ExperimentKind> {
        self.kinds.find(cell.experiment()).map(|(_, k)| k)
    }

    /// The cell's parameters with the kind's defaults filled in.
    pub fn resolve(&self, cell: &Cell) -> Params {
        match self.kind_of(cell) {
            Some(k) => Params::resolve(&cell.params, &k.parameters()),
            None => Params(cell.params.clone()),
        }
    }

    /// The state of every cell, in grid order.
    pub fn states(&self) -> Vec<CellState> {
        self.cells.iter().map(|c| self.store.state(c)).collect()
    }

    /// The cells without complete results (failed or missing), in order.
    pub fn missing(&self) -> Vec<CellIndex> {
        self.cells
            .iter()
            .filter(|c| !self.store.state(c).is_complete())
            .map(|c| c.index)
            .collect()
    }

    /// The headline metric: the spec's, else the first of the first cell's
    /// kind.
    pub fn metric(&self) -> String {
        self.spec.metric.clone().unwrap_or_else(|| {
            self.cells
                .first()
                .and_then(|c| self.kind_of(c))
                .and_then(|k| k.metrics().first().map(|(m, _)| m.to_string()))
                .unwrap_or_default()
        })
    }

    /// The metrics of the sweep's kinds, in the kinds' order, without
    /// repeats.
    pub fn metrics(&self) -> Vec<&'static str> {
        let mut seen: Vec<&'static str> = Vec::new();
        let mut kinds: Vec<&str> = Vec::new();
        for c in &self.cells {
            if let Some(k) = self.kind_of(c)
                && !kinds.contains(&k.name())
            {
                kinds.push(k.name());
                for (m, _) in k.metrics() {
                    if !seen.contains(&m) {
                        seen.push(m);
                    }
                }
            }
        }
        seen
    }

    /// The digest of the cell list ([`grid::fingerprint`]).
    pub fn fingerprint(&self) -> String {
        grid::fingerprint(&self.cells)
    }
}
