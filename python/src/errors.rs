//! The Python exceptions of relkin's errors: located input errors are
//! `relkin.ParseError` (a `ValueError` whose message is the one line
//! `file:line:col: message` the command line prints, with the position as
//! attributes), unreadable files are `OSError`s (`FileNotFoundError` for a
//! missing one), bad arguments `ValueError`s.

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use relkin_engine::io::{LoadError, ParseError as EngineParseError};
use std::path::Path;

pyo3::create_exception!(
    relkin,
    ParseError,
    PyValueError,
    "Bad input, located: the message is `file:line:col: message` (the line the command \
line prints), and the attributes `path` (or None), `line` and `column` (1-based; 0 when the \
error concerns a whole file or line) and `token` (the offending text) say where."
);

/// A located input error as `relkin.ParseError`.
pub fn parse_error(py: Python<'_>, e: &EngineParseError) -> PyErr {
    let err = ParseError::new_err(e.to_string());
    let v = err.value(py);
    let path = e.file.as_ref().map(|p| p.display().to_string());
    // Setting attributes on a fresh exception object cannot fail but for
    // memory exhaustion; the message stands on its own.
    let _ = v.setattr("path", path);
    let _ = v.setattr("line", e.line);
    let _ = v.setattr("column", e.column);
    let _ = v.setattr("token", e.token.clone());
    err
}

/// A file that could not be read as an `OSError`.
pub fn io_error(path: &Path, source: &std::io::Error) -> PyErr {
    let msg = format!("{}: cannot read: {source}", path.display());
    if source.kind() == std::io::ErrorKind::NotFound {
        PyFileNotFoundError::new_err(msg)
    } else {
        PyOSError::new_err(msg)
    }
}

/// An engine load error.
pub fn load_error(py: Python<'_>, e: LoadError) -> PyErr {
    match e {
        LoadError::Io { path, source } => io_error(&path, &source),
        LoadError::Parse(p) => parse_error(py, &p),
    }
}

/// A PDDL load error.
pub fn pddl_load_error(py: Python<'_>, e: relkin_pddl::LoadError) -> PyErr {
    match e {
        relkin_pddl::LoadError::Io { path, source } => io_error(&path, &source),
        relkin_pddl::LoadError::Pddl(p) => parse_error(py, &p.error),
    }
}

/// A bad argument.
pub fn value_error(msg: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(msg.to_string())
}

/// Another failure (writing a file, a thread pool).
pub fn runtime_error(msg: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(msg.to_string())
}

/// Writing a file failed.
pub fn write_error(path: &Path, e: &std::io::Error) -> PyErr {
    PyOSError::new_err(format!("{}: cannot write: {e}", path.display()))
}
