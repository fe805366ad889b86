//! The `relkin` command-line tool.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod cli;

/// The binary's allocator: mimalloc (its v2 series). Learning allocates and
/// frees many small rules, queries and candidates; with glibc's malloc that
/// bookkeeping cost about a sixth of a learn's CPU time. The v2 series keeps
/// the loading bound of tests/resources.rs (10^5 rules within 5x the file),
/// which the v3 series did not. Measurements: docs/architecture.md,
/// "Allocator".
#[global_allocator]
static ALLOC: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// relkin: learn kinematic background knowledge as NID rules.
#[derive(Parser, Debug)]
#[command(name = "relkin", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Parse and validate symbols, states, transitions and rules files.
    Check(cli::check::CheckArgs),
    /// Convert between the native and the libPRADA syntax.
    Convert(cli::convert::ConvertArgs),
    /// Learn NID rules from experiences.
    #[command(long_about = relkin::rules::options::LEARN_SUMMARY)]
    Learn(cli::learn::LearnArgs),
    /// Score a rule set on experiences.
    #[command(long_about = relkin::rules::options::SCORE_SUMMARY)]
    Score(cli::learn::ScoreArgs),
    /// Show which rules cover and explain each experience.
    Cover(cli::learn::CoverArgs),
    /// Predict the outcomes of an action in a state.
    Predict(cli::learn::PredictArgs),
    /// Plan with a rule set: PRADA, A-PRADA, UCT, determinised replanning or expectimax.
    Plan(cli::plan::PlanArgs),
    /// Export a rule set (PPDDL).
    Export(cli::learn::ExportArgs),
    /// Run actions in a world and print what is perceived.
    Sim(cli::sim::SimArgs),
    /// Generate random-exploration experiences and the world's symbols.
    Gen(cli::sim::GenArgs),
    /// Run one of the paper's experiments (chain, furniture, generalize, compactness).
    Experiment(cli::experiment::ExperimentArgs),
    /// Run all of the paper's experiments: records, summary, figures and REPORT.md.
    Reproduce(cli::experiment::ReproduceArgs),
    /// Time the benchmark workloads (coverage, learn, physics) once each.
    Bench(cli::bench::BenchArgs),
    /// The PDDL benchmark: GLIB's protocol on pddlgym's domains (distances, planning, time).
    BenchDomains(cli::bench_domains::BenchDomainsArgs),
    /// Grids of experiment cells, run locally or as a Slurm job array.
    Sweep(cli::sweep::SweepArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Check(a) => cli::check::run(a),
        Command::Convert(a) => cli::convert::run(a),
        Command::Learn(a) => cli::learn::run_learn(a),
        Command::Score(a) => cli::learn::run_score(a),
        Command::Cover(a) => cli::learn::run_cover(a),
        Command::Predict(a) => cli::learn::run_predict(a),
        Command::Plan(a) => cli::plan::run(a),
        Command::Export(a) => cli::learn::run_export(a),
        Command::Sim(a) => cli::sim::run_sim(a),
        Command::Gen(a) => cli::sim::run_gen(a),
        Command::Experiment(a) => cli::experiment::run_experiment(a),
        Command::Reproduce(a) => cli::experiment::run_reproduce(a),
        Command::Bench(a) => cli::bench::run(a),
        Command::BenchDomains(a) => cli::bench_domains::run(a),
        Command::Sweep(a) => cli::sweep::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("relkin: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
