//! `relkin sweep plan|run|run-cell|slurm|collect`: grids of experiment cells
//! run locally or as a Slurm job array (docs/sweeps.md). The work is done by
//! `relkin::lab::sweep`; this module parses arguments and prints.

use super::{CliError, CliResult};
use relkin::lab::sweep::local::{self, Event, RunOptions};
use relkin::lab::sweep::slurm::{self, SlurmOptions};
use relkin::lab::sweep::{CellIndex, CellState, Kinds, Status, Sweep, SweepError, collect};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// Arguments of `relkin sweep`.
#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: SweepCommand,
}

/// The subcommands of `relkin sweep`.
#[derive(clap::Subcommand, Debug)]
pub enum SweepCommand {
    /// List the cells and which of them have complete results.
    Plan(Common),
    /// Run the cells without complete results here, then collect.
    Run(RunArgs),
    /// Run one cell (what each Slurm array task does).
    RunCell(RunCellArgs),
    /// Write (and with --submit, submit) a Slurm job array for the missing
    /// cells and a collector job after it.
    Slurm(SlurmArgs),
    /// Merge the cells into sweep.csv, summary.json and REPORT.md.
    Collect(Common),
}

/// The spec and the output folder.
#[derive(clap::Args, Debug)]
pub struct Common {
    /// The sweep description (TOML).
    pub spec: PathBuf,
    /// Output folder (default: the spec's `out`, else sweeps/<name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Arguments of `relkin sweep run`.
#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// Spec and output folder.
    #[command(flatten)]
    pub common: Common,
    /// Cells at once (default: every local core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Threads per cell (default: the cores divided by --jobs, at least 1).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Arguments of `relkin sweep run-cell`.
#[derive(clap::Args, Debug)]
pub struct RunCellArgs {
    /// Spec and output folder.
    #[command(flatten)]
    pub common: Common,
    /// The cell's index (as `relkin sweep plan` lists it).
    #[arg(long)]
    pub index: u32,
    /// Threads of the cell (default: rayon's choice).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Refuse to run unless the spec still has this cell list (written into
    /// job arrays by `relkin sweep slurm`).
    #[arg(long)]
    pub fingerprint: Option<String>,
    /// Run the cell even if it already has complete results.
    #[arg(long)]
    pub force: bool,
}

/// Arguments of `relkin sweep slurm`.
#[derive(clap::Args, Debug)]
pub struct SlurmArgs {
    /// Spec and output folder.
    #[command(flatten)]
    pub common: Common,
    /// Slurm partition (default: the cluster's default).
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit of each task, in Slurm's syntax (e.g. 1:00:00).
    #[arg(long)]
    pub time: Option<String>,
    /// CPUs per array task (the cell's threads).
    #[arg(long, default_value_t = 1)]
    pub cpus_per_task: usize,
    /// Further #SBATCH options, verbatim (repeatable), e.g. --sbatch=--mem=2G.
    #[arg(long = "sbatch", allow_hyphen_values = true)]
    pub sbatch: Vec<String>,
    /// The relkin executable the jobs run (default: this one).
    #[arg(long)]
    pub relkin: Option<PathBuf>,
    /// Submit with sbatch and print the job ids.
    #[arg(long)]
    pub submit: bool,
}

fn err(e: SweepError) -> CliError {
    match e {
        SweepError::Spec(_) | SweepError::Usage(_) => CliError::input(e),
        _ => CliError::other(e),
    }
}

fn load(c: &Common) -> Result<Sweep, CliError> {
    Sweep::load(&c.spec, c.out.as_deref(), Kinds::builtin()).map_err(err)
}

/// The swept parameters of a cell, `k=v k=v`.
fn describe(sweep: &Sweep, index: CellIndex) -> String {
    let c = &sweep.cells[index.0 as usize];
    sweep
        .spec
        .grid
        .iter()
        .map(|a| format!("{}={}", a.name, c.params[&a.name]))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Run `relkin sweep …`.
pub fn run(a: &SweepArgs) -> CliResult {
    match &a.command {
        SweepCommand::Plan(c) => plan(c),
        SweepCommand::Run(r) => run_local(r),
        SweepCommand::RunCell(r) => run_cell(r),
        SweepCommand::Slurm(s) => run_slurm(s),
        SweepCommand::Collect(c) => {
            let sweep = load(c)?;
            collect_and_print(&sweep)
        }
    }
}

fn plan(c: &Common) -> CliResult {
    let sweep = load(c)?;
    let states = sweep.states();
    let n = |w: &str| states.iter().filter(|s| s.word() == w).count();
    println!(
        "sweep {}: {} cells, {} complete, {} failed, {} missing; output {}",
        sweep.spec.name,
        sweep.cells.len(),
        n("complete"),
        n("failed"),
        n("missing"),
        sweep.out().display()
    );
    let w = sweep.cells.iter().map(|c| c.id.len()).max().unwrap_or(0);
    for (cell, s) in sweep.cells.iter().zip(&states) {
        let note = match s {
            CellState::Failed(r) => format!("  ({})", r.error.clone().unwrap_or_default()),
            _ => String::new(),
        };
        println!(
            "{:>5}  {:<w$}  {:<8}  {}{note}",
            cell.index.0,
            cell.id,
            s.word(),
            describe(&sweep, cell.index)
        );
    }
    let staged = sweep.store.staged();
    if !staged.is_empty() {
        println!(
            "{} cell(s) being written or left by killed runs in {}",
            staged.len(),
            sweep.store.tmp_dir().display()
        );
    }
    Ok(())
}

fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

fn run_local(r: &RunArgs) -> CliResult {
    let sweep = load(&r.common)?;
    let jobs = r.jobs.unwrap_or_else(cores).max(1);
    let opts = RunOptions {
        jobs,
        threads_per_cell: r.threads.unwrap_or((cores() / jobs).max(1)),
    };
    let todo = sweep.missing().len();
    let total = sweep.cells.len();
    eprintln!(
        "sweep {}: {todo} of {total} cells to run, {jobs} at once",
        sweep.spec.name
    );
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(todo as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("[{bar:40}] {pos}/{len} cells, {elapsed}")
                .expect("template")
                .progress_chars("=> "),
        );
        b
    });
    let done = Mutex::new(0usize);
    let t = Instant::now();
    let summary = local::run_missing(&sweep, &opts, &|e| {
        if let Event::Finished(cell, rec) = e {
            let k = {
                let mut d = done.lock().unwrap_or_else(|p| p.into_inner());
                *d += 1;
                *d
            };
            let what = match rec.status {
                Status::Complete => "complete".to_string(),
                Status::Failed => format!("FAILED: {}", rec.error.clone().unwrap_or_default()),
            };
            let line = format!(
                "[{k}/{todo}] #{} {} {} ({:.1} s) {what}",
                cell.index.0,
                cell.id,
                describe(&sweep, cell.index),
                rec.timings.get("wall_seconds").copied().unwrap_or(0.0)
            );
            match &bar {
                Some(b) => {
                    b.println(line);
                    b.inc(1);
                }
                None => eprintln!("{line}"),
            }
        }
    })
    .map_err(err)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    eprintln!(
        "ran {} cells in {:.1} s ({} already complete)",
        summary.ran,
        t.elapsed().as_secs_f64(),
        summary.skipped
    );
    collect_and_print(&sweep)?;
    if summary.failed.is_empty() {
        Ok(())
    } else {
        Err(CliError::other(format!(
            "{} cell(s) failed: {} (see summary.json; `relkin sweep run` retries them)",
            summary.failed.len(),
            summary
                .failed
                .iter()
                .map(|i| format!("#{}", i.0))
                .collect::<Vec<_>>()
                .join(", ")
        )))
    }
}

fn run_cell(r: &RunCellArgs) -> CliResult {
    let sweep = load(&r.common)?;
    if let Some(f) = &r.fingerprint
        && *f != sweep.fingerprint()
    {
        return Err(CliError::input(format!(
            "{}: the spec's cells changed since the job was written (fingerprint {} ≠ {f}); write the job again with `relkin sweep slurm`",
            r.common.spec.display(),
            sweep.fingerprint()
        )));
    }
    let index = CellIndex(r.index);
    let cell = sweep.cell(index).map_err(err)?;
    if !r.force && sweep.store.state(cell).is_complete() {
        println!("cell #{} {} is already complete", r.index, cell.id);
        return Ok(());
    }
    let go = || local::run_cell(&sweep, index, &|_, _| {});
    let rec = super::with_threads(r.threads, go)?.map_err(err)?;
    let secs = rec.timings.get("wall_seconds").copied().unwrap_or(0.0);
    match rec.status {
        Status::Complete => {
            println!(
                "cell #{} {} ({}) complete in {secs:.1} s",
                r.index,
                cell.id,
                describe(&sweep, index)
            );
            Ok(())
        }
        Status::Failed => Err(CliError::other(format!(
            "cell #{} {} failed: {}",
            r.index,
            cell.id,
            rec.error.unwrap_or_default()
        ))),
    }
}

fn run_slurm(s: &SlurmArgs) -> CliResult {
    let sweep = load(&s.common)?;
    let relkin = match &s.relkin {
        Some(p) => std::path::absolute(p).map_err(CliError::other)?,
        None => std::env::current_exe().map_err(CliError::other)?,
    };
    let opts = SlurmOptions {
        partition: s.partition.clone(),
        time: s.time.clone(),
        cpus_per_task: s.cpus_per_task,
        relkin,
        extra: s.sbatch.clone(),
    };
    let scripts = slurm::write_scripts(&sweep, &opts).map_err(err)?;
    let show = |p: &Path| p.display().to_string();
    match &scripts.array {
        Some(a) => println!(
            "array script {} ({} of {} cells: --array={})",
            show(a),
            scripts.indices.len(),
            sweep.cells.len(),
            slurm::array_ranges(&scripts.indices)
        ),
        None => println!("every cell is complete: only the collector"),
    }
    println!("collector script {}", show(&scripts.collect));
    if !s.submit {
        match &scripts.array {
            Some(a) => println!(
                "submit with: jid=$(sbatch --parsable {}) && sbatch --dependency=afterany:$jid {}",
                show(a),
                show(&scripts.collect)
            ),
            None => println!("submit with: sbatch {}", show(&scripts.collect)),
        }
        return Ok(());
    }
    let sub = slurm::submit(&scripts).map_err(err)?;
    if let Some(a) = &sub.array {
        println!("array job {a}");
    }
    println!("collector job {}", sub.collect);
    Ok(())
}

fn collect_and_print(sweep: &Sweep) -> CliResult {
    let c = collect::collect(sweep);
    c.write(sweep).map_err(err)?;
    println!(
        "sweep {}: {} cells, {} complete, {} failed, {} missing; sweep.csv, summary.json, REPORT.md in {}",
        sweep.spec.name,
        sweep.cells.len(),
        c.complete,
        c.failed,
        c.missing,
        sweep.out().display()
    );
    Ok(())
}
