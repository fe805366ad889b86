//! Errors of the PDDL readers, the translation to rules and the simulator.
//!
//! Every error about an input file is a [`PddlError`]: a kind (syntax,
//! unsupported construct, invalid content) and the engine's located
//! [`ParseError`], so that it prints as one line `file:line:col: message`
//! like every other reader of relkin. Messages of unsupported constructs
//! start with `unsupported: ` and name the construct.

use relkin_engine::io::{ParseError, Pos};
use std::fmt;
use std::path::{Path, PathBuf};

/// What kind of problem a [`PddlError`] reports.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The text is not well-formed (parentheses, tokens, section layout).
    Syntax,
    /// A construct of PDDL/PPDDL that relkin does not support; `feature`
    /// names it (e.g. `:durative-action`, `forall in an effect`).
    Unsupported {
        /// The construct.
        feature: String,
    },
    /// Well-formed but wrong: an undeclared predicate, a wrong arity, an
    /// unknown type or object, probabilities that sum to more than 1, …
    Invalid,
}

/// An error in a PDDL domain or problem, located in its file.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct PddlError {
    /// The kind of error.
    pub kind: ErrorKind,
    /// Where, and the one-line message.
    pub error: ParseError,
}

impl fmt::Display for PddlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.error, f)
    }
}

impl PddlError {
    /// A syntax error at `pos` about `token`.
    pub fn syntax(pos: Pos, token: &str, message: impl Into<String>) -> PddlError {
        PddlError {
            kind: ErrorKind::Syntax,
            error: ParseError::new(pos, token, message),
        }
    }

    /// Invalid content at `pos` about `token`.
    pub fn invalid(pos: Pos, token: &str, message: impl Into<String>) -> PddlError {
        PddlError {
            kind: ErrorKind::Invalid,
            error: ParseError::new(pos, token, message),
        }
    }

    /// An unsupported construct at `pos`: the message is
    /// `unsupported: <feature>` followed by `why` (if not empty).
    pub fn unsupported(pos: Pos, token: &str, feature: &str, why: &str) -> PddlError {
        let message = if why.is_empty() {
            format!("unsupported: {feature}")
        } else {
            format!("unsupported: {feature} ({why})")
        };
        PddlError {
            kind: ErrorKind::Unsupported {
                feature: feature.to_string(),
            },
            error: ParseError::new(pos, token, message),
        }
    }

    /// The same error, naming `file` (if it names none yet).
    pub fn in_file(mut self, file: Option<&Path>) -> PddlError {
        self.error = self.error.in_file(file);
        self
    }

    /// Is this an unsupported construct?
    pub fn is_unsupported(&self) -> bool {
        matches!(self.kind, ErrorKind::Unsupported { .. })
    }

    /// The position (line 0 when the error concerns the whole file).
    pub fn pos(&self) -> Pos {
        self.error.pos()
    }
}

impl From<PddlError> for ParseError {
    fn from(e: PddlError) -> ParseError {
        e.error
    }
}

/// An error loading a PDDL file: it could not be read, or it is not valid.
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
    /// The file does not parse, is not valid or uses an unsupported construct.
    #[error(transparent)]
    Pddl(#[from] PddlError),
}

impl LoadError {
    /// The PDDL error, if this is one.
    pub fn as_pddl(&self) -> Option<&PddlError> {
        match self {
            LoadError::Pddl(e) => Some(e),
            LoadError::Io { .. } => None,
        }
    }
}

/// Read a file as UTF-8 text.
pub fn read_file(path: &Path) -> Result<String, LoadError> {
    let bytes = std::fs::read(path).map_err(|source| LoadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    match String::from_utf8(bytes) {
        Ok(s) => Ok(s),
        Err(e) => {
            let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
            let text = String::from_utf8_lossy(good);
            let line = text.split('\n').count() as u32;
            let col = text.rsplit('\n').next().map_or(0, |l| l.chars().count()) as u32 + 1;
            Err(
                PddlError::syntax(Pos::new(line, col), "", "the file is not UTF-8 text")
                    .in_file(Some(path))
                    .into(),
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unsupported_errors_name_the_feature_and_print_located() {
        let e = PddlError::unsupported(Pos::new(3, 7), "forall", "forall in an effect", "why")
            .in_file(Some(Path::new("d.pddl")));
        assert!(e.is_unsupported());
        assert_eq!(
            e.to_string(),
            "d.pddl:3:7: unsupported: forall in an effect (why)"
        );
    }
}
