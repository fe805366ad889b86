//! The `relkin` command-line tool.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod cli;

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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Check(a) => cli::check::run(a),
        Command::Convert(a) => cli::convert::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("relkin: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
