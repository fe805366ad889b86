//! `relkin convert` (being written).

use super::CliResult;

/// Arguments of `relkin convert`.
#[derive(clap::Args, Debug)]
pub struct ConvertArgs {
    /// Input file.
    pub input: std::path::PathBuf,
}

/// Run `relkin convert`.
pub fn run(_args: &ConvertArgs) -> CliResult {
    Err(super::CliError::other("convert: not implemented yet"))
}
