//! `relkin check` (being written).

use super::CliResult;

/// Arguments of `relkin check`.
#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// Files to check.
    pub files: Vec<std::path::PathBuf>,
}

/// Run `relkin check`.
pub fn run(_args: &CheckArgs) -> CliResult {
    Err(super::CliError::other("check: not implemented yet"))
}
