//! Errors of the `sim` crate.

use std::path::PathBuf;

/// Everything that can go wrong building or running a simulation.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The robot description could not be loaded or validated.
    #[error(transparent)]
    Robot(#[from] robots::Error),
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A file was read but its content is wrong.
    #[error("{}: field `{field}`: {reason}", path.display())]
    Parse {
        path: PathBuf,
        field: String,
        reason: String,
    },
    /// The retargeting controller rejected its configuration or a tick's input.
    #[error("retarget: {0}")]
    Retarget(#[from] retarget::Error),
    /// A configuration or spec value is out of range.
    #[error("invalid `{field}`: {reason}")]
    Invalid { field: String, reason: String },
}

/// Result alias of the `sim` crate.
pub type Result<T> = std::result::Result<T, Error>;
