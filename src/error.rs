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
    ///
    /// The OS error is part of this message and deliberately not a `source`: `{:#}` chains
    /// (anyhow in the binary) would print it twice.
    #[error("{}: {action}: {cause}", path.display())]
    Io {
        /// The file or directory concerned: the path the user gave or its final name, never
        /// the hidden temporary sibling it is written through.
        path: PathBuf,
        /// What was being done ("reading", "creating directory", ...).
        action: &'static str,
        /// The underlying error.
        cause: std::io::Error,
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
    /// Some rows of a `reproduce` invocation did not train (diverged, or kept as runs of
    /// another configuration); the others ran.
    #[error("reproduce: {message}")]
    RunsFailed {
        /// Which rows, and why.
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

/// Exit status of a check that ran and found a failure (a golden case, `verify`).
pub const EXIT_CHECK_FAILED: u8 = 1;
/// Exit status of bad input: an argument, a file or a path the user gave.
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit status of a run that failed while working: divergence, an I/O failure.
pub const EXIT_RUN_FAILED: u8 = 3;

impl Error {
    /// The process exit status for this error: [`EXIT_BAD_INPUT`] for a file, value, path or
    /// argument that is not acceptable (a path that does not exist, or is of the wrong kind:
    /// a file where a folder is expected or the other way round, a symbolic-link loop, a name
    /// the file system refuses), [`EXIT_RUN_FAILED`] for other I/O failures (permission
    /// denied, a full disk), divergence and rows that did not train.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Parse { .. } | Error::Invalid { .. } => EXIT_BAD_INPUT,
            Error::Io { cause, .. } if is_bad_path(cause) => EXIT_BAD_INPUT,
            Error::Io { .. } | Error::Diverged { .. } | Error::RunsFailed { .. } => EXIT_RUN_FAILED,
        }
    }

    /// An [`Error::Io`] for `path`.
    pub fn io(path: impl AsRef<Path>, action: &'static str, source: std::io::Error) -> Self {
        Error::Io { path: path.as_ref().to_path_buf(), action, cause: source }
    }

    /// An [`Error::Parse`] for `path`.
    pub fn parse(path: impl AsRef<Path>, message: impl Into<String>) -> Self {
        Error::Parse { path: path.as_ref().to_path_buf(), message: message.into() }
    }

    /// The same error with every path under `from` named under `to` instead: a file written
    /// through a hidden work folder is reported by the path the user will see.
    pub fn with_path_prefix(self, from: &Path, to: &Path) -> Self {
        let swap = |path: PathBuf| match path.strip_prefix(from) {
            Ok(rest) => to.join(rest),
            Err(_) => path,
        };
        let (from_text, to_text) = (from.display().to_string(), to.display().to_string());
        match self {
            Error::Io { path, action, cause } => Error::Io { path: swap(path), action, cause },
            Error::Parse { path, message } => Error::Parse { path: swap(path), message },
            Error::Invalid { location, message } => Error::Invalid {
                location: match location.strip_prefix(&from_text) {
                    Some(rest) => format!("{to_text}{rest}"),
                    None => location,
                },
                message,
            },
            Error::Diverged { row, step, term, value, checkpoint } => Error::Diverged {
                row,
                step,
                term,
                value,
                checkpoint: match checkpoint.strip_prefix(&from_text) {
                    Some(rest) => format!("{to_text}{rest}"),
                    None => checkpoint,
                },
            },
            other => other,
        }
    }

    /// An [`Error::Invalid`] at `location`.
    pub fn invalid(location: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Invalid { location: location.into(), message: message.into() }
    }
}

/// Whether an OS error says that a path the user gave is missing or of the wrong kind (bad
/// input), rather than that working on it failed.
fn is_bad_path(cause: &std::io::Error) -> bool {
    use std::io::ErrorKind;
    #[cfg(unix)]
    if cause.raw_os_error().is_some_and(|code| code == libc::ELOOP || code == libc::ENAMETOOLONG) {
        return true;
    }
    matches!(
        cause.kind(),
        ErrorKind::NotFound
            | ErrorKind::NotADirectory
            | ErrorKind::IsADirectory
            | ErrorKind::AlreadyExists
            | ErrorKind::InvalidFilename
    )
}
