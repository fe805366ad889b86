//! Errors of the readers and writers.

use std::fmt;
use std::path::{Path, PathBuf};

/// A position in a text: 1-based line and column (columns count characters).
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Pos {
    /// Line, from 1.
    pub line: u32,
    /// Column, from 1, in characters.
    pub column: u32,
}

impl Pos {
    /// A position.
    pub fn new(line: u32, column: u32) -> Pos {
        Pos { line, column }
    }
}

/// A syntax or validation error in an input file, located at a line and
/// column and naming the offending token.
///
/// Its `Display` is one line, `file:line:col: message`, e.g.
/// ``data.dat:12:5: unknown symbol `foo` (expected a symbol of the vocabulary)``.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct ParseError {
    /// The file, where known.
    pub file: Option<PathBuf>,
    /// Line, from 1 (0 when the error concerns the whole file).
    pub line: u32,
    /// Column, from 1 (0 when the error concerns the whole file or line).
    pub column: u32,
    /// The offending token as written (possibly shortened), or
    /// `end of file` / `end of line`; empty when there is none.
    pub token: String,
    /// What is wrong (one line; mentions the token).
    pub message: String,
}

/// Longest token text kept in an error.
const MAX_TOKEN: usize = 40;

/// A printable, one-line, shortened form of a token for error messages.
pub fn show_token(text: &str) -> String {
    let mut out = String::new();
    for (n, c) in text.chars().enumerate() {
        if n >= MAX_TOKEN {
            out.push('…');
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

impl ParseError {
    /// An error at `pos` about `token` (shortened and made printable).
    pub fn new(pos: Pos, token: &str, message: impl Into<String>) -> ParseError {
        ParseError {
            file: None,
            line: pos.line,
            column: pos.column,
            token: show_token(token),
            message: one_line(message.into()),
        }
    }

    /// An error that concerns a whole file (no position).
    pub fn whole_file(message: impl Into<String>) -> ParseError {
        ParseError {
            file: None,
            line: 0,
            column: 0,
            token: String::new(),
            message: one_line(message.into()),
        }
    }

    /// An error at the end of `text` (e.g. "no `rules:` section").
    pub fn at_end(text: &str, message: impl Into<String>) -> ParseError {
        let line = text.split('\n').count();
        let last = text.rsplit('\n').next().unwrap_or("");
        let last = last.strip_suffix('\r').unwrap_or(last);
        let col = last.chars().count() + 1;
        ParseError::new(
            Pos::new(
                u32::try_from(line).unwrap_or(u32::MAX),
                u32::try_from(col).unwrap_or(u32::MAX),
            ),
            "end of file",
            message,
        )
    }

    /// The same error, naming `file` (if it names none yet).
    pub fn in_file(mut self, file: Option<&Path>) -> ParseError {
        if self.file.is_none() {
            self.file = file.map(Path::to_path_buf);
        }
        self
    }

    /// The position.
    pub fn pos(&self) -> Pos {
        Pos::new(self.line, self.column)
    }
}

fn one_line(s: String) -> String {
    if s.contains(['\n', '\r']) {
        s.replace(['\n', '\r'], " ")
    } else {
        s
    }
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(p) = &self.file {
            write!(f, "{}:", p.display())?;
        }
        if self.line > 0 {
            write!(f, "{}:", self.line)?;
            if self.column > 0 {
                write!(f, "{}:", self.column)?;
            }
        }
        if self.file.is_some() || self.line > 0 {
            f.write_str(" ")?;
        }
        f.write_str(&self.message)
    }
}

/// An error loading a file: it could not be read, or it does not parse.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// Reading the file failed.
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The file does not parse or is not valid.
    #[error(transparent)]
    Parse(#[from] ParseError),
}

impl LoadError {
    /// The parse error, if this is one.
    pub fn as_parse(&self) -> Option<&ParseError> {
        match self {
            LoadError::Parse(e) => Some(e),
            LoadError::Io { .. } => None,
        }
    }
}

/// A model that cannot be written in the requested syntax (e.g. an object
/// name that libPRADA cannot represent).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct WriteError {
    /// What cannot be written, and why.
    pub message: String,
}

impl WriteError {
    /// A new error.
    pub fn new(message: impl Into<String>) -> WriteError {
        WriteError {
            message: one_line(message.into()),
        }
    }
}
