//! Where a command's vocabulary comes from when `--symbols` is not given:
//! the first input file's own `symbols:` section (native files), else a
//! `symbols.dat` or `symbols.rk` beside the first input file.

use super::CliError;
use relkin::engine::Vocabulary;
use relkin::engine::io::{self, LoadError, Syntax, detect_syntax};
use std::path::Path;

/// A load error as a CLI error: bad input exits 2, an unreadable file 1.
pub fn load_error(e: LoadError) -> CliError {
    match e {
        LoadError::Parse(p) => CliError::input(p),
        io @ LoadError::Io { .. } => CliError::other(io),
    }
}

/// The vocabulary of a command that reads `files` (in the order it reads
/// them): the `symbols` file if given; else the symbols section of the
/// first of `files` that is a native file with one; else `symbols.dat` or
/// `symbols.rk` in the folder of the first file. Without any of them, an
/// input error that names the first file and says to pass `--symbols`.
pub fn vocabulary(
    symbols: Option<&Path>,
    syntax: Option<Syntax>,
    files: &[&Path],
) -> Result<Vocabulary, CliError> {
    if let Some(s) = symbols {
        return io::load_symbols(s, syntax).map_err(load_error);
    }
    for (i, f) in files.iter().enumerate() {
        // An unreadable file is reported when the command reads it.
        let Ok(text) = std::fs::read_to_string(f) else {
            continue;
        };
        let native = syntax.unwrap_or_else(|| detect_syntax(Some(f), &text)) == Syntax::Native;
        if native && io::native::has_symbols_section(&text) {
            // The first file read brings its own symbols: start empty
            // rather than parse it twice.
            if i == 0 {
                return Ok(Vocabulary::new());
            }
            return io::read_symbols(&text, Syntax::Native, Some(f)).map_err(CliError::input);
        }
    }
    let Some(first) = files.first() else {
        return Err(CliError::input("no input file: pass --symbols FILE"));
    };
    let dir = first.parent().unwrap_or(Path::new(""));
    for name in ["symbols.dat", "symbols.rk"] {
        let cand = dir.join(name);
        if cand.is_file() && cand != *first {
            return io::load_symbols(&cand, None).map_err(load_error);
        }
    }
    Err(CliError::input(format!(
        "{}: needs a vocabulary: pass --symbols FILE (it has no `symbols:` section and there is no symbols.dat or symbols.rk beside it)",
        first.display()
    )))
}
