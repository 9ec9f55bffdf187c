//! Robot descriptions as data: the padded bimanual Panda URDF and its sensor
//! manifest, loaded and validated into a kinematic model.

pub mod error;

pub use error::{Error, Result};
