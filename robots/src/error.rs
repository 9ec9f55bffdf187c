//! Errors of the `robots` crate. Every variant names the file and the element.

use std::path::PathBuf;

/// A robot description that could not be loaded or is inconsistent.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file does not parse, or an element in it is invalid.
    #[error("{file}: {element}: {reason}")]
    Invalid {
        file: String,
        element: String,
        reason: String,
    },
}

/// Result alias of the `robots` crate.
pub type Result<T> = std::result::Result<T, Error>;
