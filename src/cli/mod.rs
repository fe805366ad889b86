//! Subcommands of the `relkin` tool. Each module has an `…Args` struct
//! (clap) and a `run` function.

pub mod bench;
pub mod bench_domains;
pub mod check;
pub mod convert;
pub mod experiment;
pub mod learn;
pub mod pddl;
pub mod plan;
pub mod sim;
pub mod sweep;
pub mod symbols;

use std::fmt;

/// An error of a subcommand: one readable line, and an exit status
/// (2 for bad input, 1 for other failures).
#[derive(Debug)]
pub struct CliError {
    /// The message (one line, names the file and position where known).
    pub message: String,
    /// Exit status.
    pub code: u8,
}

impl CliError {
    /// Bad input (exit status 2).
    pub fn input(message: impl fmt::Display) -> CliError {
        CliError {
            message: message.to_string(),
            code: 2,
        }
    }
    /// Another failure (exit status 1).
    pub fn other(message: impl fmt::Display) -> CliError {
        CliError {
            message: message.to_string(),
            code: 1,
        }
    }
    /// The exit status.
    pub fn exit_code(&self) -> u8 {
        self.code
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// Result of a subcommand.
pub type CliResult = Result<(), CliError>;

/// Run `f` on a rayon pool of `threads` workers (at least one), or on the
/// global pool (all cores) for `None`.
pub fn with_threads<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> Result<T, CliError> {
    match threads {
        Some(n) => Ok(rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build()
            .map_err(CliError::other)?
            .install(f)),
        None => Ok(f()),
    }
}
