//! The crate's error type: every variant names the file or argument it concerns.

use std::path::PathBuf;

/// Errors of the benchmark machinery (I/O, file formats, arguments, sweep jobs).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An operating-system I/O failure on `path` while doing `action`.
    // The OS error is part of the message (not a `source`), so a `{:#}` chain prints it once.
    #[error("{}: cannot {action}: {io_error}", path.display())]
    Io {
        /// File or directory concerned.
        path: PathBuf,
        /// What was being attempted ("write", "read", "rename to", ...).
        action: &'static str,
        /// Underlying OS error (e.g. "No space left on device").
        io_error: std::io::Error,
    },
    /// A file exists but its content is wrong: `field` names the offending part.
    #[error("{}: {field}: {reason}", file.display())]
    Invalid {
        /// File concerned.
        file: PathBuf,
        /// Field, array or element inside the file.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// A command-line argument or in-memory value is unacceptable.
    #[error("{name}: {reason}")]
    Arg {
        /// Argument or parameter name.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// A sweep job failed on one grid point.
    #[error("sweep point {index} ({label}): {message}")]
    Job {
        /// Grid point index.
        index: usize,
        /// `name=value,...` of the point.
        label: String,
        /// The job's error chain, on one line.
        message: String,
    },
}

/// Result alias of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(
        file: impl Into<PathBuf>,
        field: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        Error::Invalid {
            file: file.into(),
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// Shorthand for [`Error::Io`].
    pub fn io(path: impl Into<PathBuf>, action: &'static str, io_error: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            action,
            io_error,
        }
    }

    /// Shorthand for [`Error::Arg`].
    pub fn arg(name: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Arg {
            name: name.into(),
            reason: reason.into(),
        }
    }
}
