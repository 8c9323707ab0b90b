//! The crate's one error type.
//!
//! Every fallible operation on user data (files, JSON, parameters, shapes read from disk)
//! returns [`Error`]. Messages say what was expected and what was found, and name the file,
//! the case and the field where there is one. Pure tensor functions do not return errors:
//! they panic on contract violations, with a message that names the function and the shapes.

use std::path::{Path, PathBuf};

/// Result alias for this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong when reading, validating or writing user data.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An I/O operation on `path` failed.
    #[error("{}: {action}: {source}", path.display())]
    Io {
        /// The file or directory concerned.
        path: PathBuf,
        /// What was being done ("reading", "creating directory", ...).
        action: &'static str,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A file could not be parsed at all (syntax error, wrong top-level structure).
    #[error("{}: {message}", path.display())]
    Parse {
        /// The file concerned.
        path: PathBuf,
        /// What was expected and what was found, with line and column where known.
        message: String,
    },
    /// A value in a file or argument is well-formed but not acceptable.
    #[error("{location}: {message}")]
    Invalid {
        /// Where: file, case id and field, as far as known.
        location: String,
        /// What was expected and what was found.
        message: String,
    },
    /// A training run produced a non-finite loss term; the last good checkpoint is kept.
    #[error(
        "row {row}: training diverged at step {step}: the `{term}` loss term is {value}; the last good checkpoint ({checkpoint}) is kept"
    )]
    Diverged {
        /// The experiment row.
        row: String,
        /// The optimiser step (0-based) whose loss was not finite.
        step: u64,
        /// The first non-finite term.
        term: String,
        /// Its value (NaN or infinite).
        value: f64,
        /// Where the last good checkpoint is, or "none" before the first.
        checkpoint: String,
    },
}

impl Error {
    /// An [`Error::Io`] for `path`.
    pub fn io(path: impl AsRef<Path>, action: &'static str, source: std::io::Error) -> Self {
        Error::Io { path: path.as_ref().to_path_buf(), action, source }
    }

    /// An [`Error::Parse`] for `path`.
    pub fn parse(path: impl AsRef<Path>, message: impl Into<String>) -> Self {
        Error::Parse { path: path.as_ref().to_path_buf(), message: message.into() }
    }

    /// An [`Error::Invalid`] at `location`.
    pub fn invalid(location: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Invalid { location: location.into(), message: message.into() }
    }
}
