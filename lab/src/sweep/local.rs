//! Running cells on this machine: one cell ([`run_cell`], what a Slurm array
//! task does) or every cell without complete results ([`run_missing`],
//! several at once).
//!
//! A cell runs in a staging folder and is moved into place with its record
//! ([`super::store`]); an error or a panic of the experiment is recorded as
//! the cell's failure and the other cells go on.

use super::kind::CellProgress;
use super::store::{CellRecord, Status};
use super::{Cell, CellIndex, Sweep, SweepError};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// What [`run_missing`] reports while it runs.
#[derive(Clone, Copy, Debug)]
pub enum Event<'a> {
    /// A cell started.
    Started(&'a Cell),
    /// A cell finished (complete or failed).
    Finished(&'a Cell, &'a CellRecord),
}

/// How [`run_missing`] runs.
#[derive(Clone, Copy, Debug)]
pub struct RunOptions {
    /// Cells at once (at least 1).
    pub jobs: usize,
    /// Threads of each cell (at least 1; results do not depend on it).
    pub threads_per_cell: usize,
}

/// What [`run_missing`] did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunSummary {
    /// Cells of the sweep.
    pub cells: usize,
    /// Cells that already had complete results.
    pub skipped: usize,
    /// Cells run now.
    pub ran: usize,
    /// Cells run now that failed.
    pub failed: Vec<CellIndex>,
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Run the cell at `index` in the current rayon pool, whatever its state,
/// and store its record; returns the record (complete or failed). Errs only
/// when the sweep's folder cannot be written or the index is bad.
pub fn run_cell(
    sweep: &Sweep,
    index: CellIndex,
    progress: CellProgress<'_>,
) -> Result<CellRecord, SweepError> {
    let cell = sweep.cell(index)?;
    let params = sweep.resolve(cell);
    let staged = sweep.store.stage(cell).map_err(SweepError::Io)?;
    let t = Instant::now();
    let result = match sweep.kind_of(cell) {
        Some(kind) => catch_unwind(AssertUnwindSafe(|| {
            kind.run(cell.experiment(), &params, &staged, progress)
        }))
        .unwrap_or_else(|p| Err(format!("panicked: {}", panic_text(p.as_ref())))),
        None => Err(format!("no kind runs `{}`", cell.experiment())),
    };
    let wall = t.elapsed().as_secs_f64();
    let mut rec = match result {
        Ok(out) => {
            let mut r = CellRecord::new(cell, &params, Status::Complete);
            r.metrics = out
                .metrics
                .into_iter()
                .map(|(k, v)| (k, v.is_finite().then_some(v)))
                .collect();
            r.timings = out.timings;
            r
        }
        Err(e) => {
            let mut r = CellRecord::new(cell, &params, Status::Failed);
            r.error = Some(e);
            r
        }
    };
    rec.timings.insert("wall_seconds".into(), wall);
    sweep
        .store
        .commit(cell, &staged, &rec)
        .map_err(SweepError::Io)?;
    Ok(rec)
}

/// Run every cell without complete results (missing or failed), `jobs` at
/// once in index order, each on its own pool of `threads_per_cell` threads.
/// A failing cell is recorded and the others go on; an I/O error of the
/// sweep's folder is returned after the other cells finished.
pub fn run_missing(
    sweep: &Sweep,
    opts: &RunOptions,
    progress: &(dyn Fn(Event<'_>) + Sync),
) -> Result<RunSummary, SweepError> {
    let todo = sweep.missing();
    let mut summary = RunSummary {
        cells: sweep.cells.len(),
        skipped: sweep.cells.len() - todo.len(),
        ..RunSummary::default()
    };
    let next = AtomicUsize::new(0);
    let failed = Mutex::new(Vec::new());
    let errors = Mutex::new(Vec::new());
    let workers = opts.jobs.clamp(1, todo.len().max(1));
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                let pool = match rayon::ThreadPoolBuilder::new()
                    .num_threads(opts.threads_per_cell.max(1))
                    .build()
                {
                    Ok(p) => p,
                    Err(e) => {
                        push(&errors, SweepError::Io(format!("thread pool: {e}")));
                        return;
                    }
                };
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&index) = todo.get(k) else { break };
                    let Ok(cell) = sweep.cell(index) else { break };
                    progress(Event::Started(cell));
                    match pool.install(|| run_cell(sweep, index, &|_, _| {})) {
                        Ok(rec) => {
                            if rec.status == Status::Failed {
                                push(&failed, index);
                            }
                            progress(Event::Finished(cell, &rec));
                        }
                        Err(e) => push(&errors, e),
                    }
                }
            });
        }
    });
    // Only fails when a staging folder is left (another run is active).
    let _ = std::fs::remove_dir(sweep.store.tmp_dir());
    summary.ran = todo.len();
    summary.failed = failed.into_inner().unwrap_or_default();
    summary.failed.sort();
    if let Some(e) = errors.into_inner().unwrap_or_default().into_iter().next() {
        return Err(e);
    }
    Ok(summary)
}

fn push<T>(m: &Mutex<Vec<T>>, x: T) {
    match m.lock() {
        Ok(mut v) => v.push(x),
        Err(p) => p.into_inner().push(x),
    }
}
