//! The crate's error type.

use std::path::PathBuf;

/// Errors of the `bip` crate. Messages name the demonstration, DoF, field or file at fault.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A configuration field has an invalid value.
    #[error("invalid config field `{field}`: {reason}")]
    Config {
        /// Dotted path of the field, e.g. `ols.tolerance`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// Training data or an argument has the wrong shape or content.
    #[error("invalid data: {0}")]
    Data(String),
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// File concerned.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// A model file could not be parsed or does not match what the caller expects.
    #[error("model file {}: {reason}", path.display())]
    ModelFile {
        /// File concerned (empty when parsing from a string).
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A numerical step failed (e.g. a covariance that is not positive definite).
    #[error("numerical failure: {0}")]
    Numerical(String),
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, Error>;

pub(crate) fn data_err(msg: impl Into<String>) -> Error {
    Error::Data(msg.into())
}

pub(crate) fn config_err(field: &str, reason: impl Into<String>) -> Error {
    Error::Config {
        field: field.to_string(),
        reason: reason.into(),
    }
}
