//! The rapier world of hugbench: robot bodies and force-sensing pads, synthetic
//! partners, the overhead camera and pose estimator, the scripted operator, and
//! episode recording. See `conventions` for frames, rates and collision groups.

pub mod calibration;
pub mod camera;
pub mod conventions;
pub mod convert;
pub mod episode;
pub mod error;
pub mod operator;
pub mod partner;
pub mod record;
pub mod robot;
pub mod sensor;

pub use error::{Error, Result};
