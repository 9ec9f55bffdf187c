//! The rapier world of hugbench: robot bodies and force-sensing pads, synthetic
//! partners, the overhead camera and pose estimator, the scripted operator, and
//! episode recording. See `conventions` for frames, rates and collision groups.

pub mod conventions;
pub mod convert;
pub mod error;

pub use error::{Error, Result};
