//! Robot descriptions as data: the padded bimanual Panda URDF and its sensor
//! manifest, loaded and validated into a kinematic model.
//!
//! The torso link is the root and is fixed in the world at identity (z up, facing +x,
//! left arm on +y). Each arm is a Franka Panda whose base (`{side}_link0`) is bolted to
//! the torso side at shoulder height; see `data/hugbot.urdf` and
//! `examples/generate_hugbot.rs` (which wrote it).

pub mod channel;
pub mod error;
mod kinematics;
mod manifest;
pub mod model;
mod urdf;

pub use channel::{ArmPart, Channel, Side};
pub use error::{Error, Result};
pub use model::{
    Collision, DOF, EMBRACE_LEFT, GROUP_COUNT, Joint, JointLimits, Link, REST_LEFT, RobotModel,
    SENSOR_COUNT, SensorSpec, Shape, fingerprint, mirror_arm_q,
};
