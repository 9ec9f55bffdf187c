//! Errors of the `retarget` crate. Every variant names the field it is about.

/// A configuration, model or tick input the controller cannot work with.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A `RetargetConfig` field is out of range.
    #[error("invalid config field `{field}`: {reason}")]
    Config { field: &'static str, reason: String },
    /// A `TickInput` field is malformed (wrong length, NaN, negative force, ...).
    #[error("invalid tick input `{field}`: {reason}")]
    Input { field: &'static str, reason: String },
    /// The robot model does not have the structure the controller needs.
    #[error("robot model unsuitable for retargeting: {element}: {reason}")]
    Model { element: String, reason: String },
    /// The kinematic model rejected a query.
    #[error(transparent)]
    Robot(#[from] robots::Error),
}

/// Result alias of the `retarget` crate.
pub type Result<T> = std::result::Result<T, Error>;
