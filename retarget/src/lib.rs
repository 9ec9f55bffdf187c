//! Motion retargeting with force matching (after Kaplish & Yamane 2019): the robot
//! follows a reference motion of joints 1–6 of both arms and wraps in or backs off
//! along its pads' normals until its 8 channel forces match reference forces, within
//! joint position, velocity and torque (motor-lead) limits, a per-sensor force cap
//! and a minimum hand–hand distance. Physics-free: kinematics come from `robots`.
//! See `controller` for the control law.

pub mod config;
pub mod controller;
pub mod dls;
pub mod error;
pub mod hands;
pub mod limits;
pub mod pads;

pub use config::{MotorLeadLaw, RAW_FULL_SCALE, RetargetConfig};
pub use controller::{CHANNELS, COMMANDED, Mode, Retargeter, SENSOR_COUNT, TickInput, TickOutput};
pub use error::{Error, Result};
