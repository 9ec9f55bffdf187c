//! World conventions shared by every part of the simulation.
//!
//! - Frame: right-handed, z up, ground plane at z = 0, metres.
//! - The robot's torso is fixed near the origin and faces +x; its left arm is on +y.
//! - A partner starts about 2 m in front of the robot (x ≈ +2) and faces −x.
//! - The overhead camera sits above and behind the partner and looks back at the robot.
//! - Physics runs at [`PHYSICS_HZ`]; perception, control and recording at [`SAMPLE_HZ`].

use rapier3d::prelude::{Group, InteractionGroups, InteractionTestMode};

/// Physics rate (Hz). 240 Hz keeps partner limbs from tunnelling through 4 cm foam
/// at walking speed (≤ 1.5 m/s moves 6 mm per step).
pub const PHYSICS_HZ: u32 = 240;
/// Sampling / control rate (Hz), as in the paper (camera and sensors at 30 Hz).
pub const SAMPLE_HZ: u32 = 30;
/// Physics steps per sample.
pub const SUBSTEPS: u32 = PHYSICS_HZ / SAMPLE_HZ;
/// Physics time step (s).
pub const DT: f64 = 1.0 / PHYSICS_HZ as f64;
/// Sampling period (s).
pub const SAMPLE_DT: f64 = 1.0 / SAMPLE_HZ as f64;
/// Gravity along −z (m/s²).
pub const GRAVITY: f64 = 9.81;

/// Collision membership of robot links and pads.
pub const ROBOT: Group = Group::GROUP_1;
/// Collision membership of partner segments.
pub const PARTNER: Group = Group::GROUP_2;
/// Collision membership of the ground, probes and test props (cylinders, weights).
pub const PROP: Group = Group::GROUP_3;

/// Robot colliders touch partners and props, never each other (multibody
/// self-contacts between overlapping foam blow up the solver).
pub fn robot_groups() -> InteractionGroups {
    InteractionGroups::new(ROBOT, PARTNER | PROP, InteractionTestMode::And)
}

/// Partner colliders touch the robot and props, never each other.
pub fn partner_groups() -> InteractionGroups {
    InteractionGroups::new(PARTNER, ROBOT | PROP, InteractionTestMode::And)
}

/// Props touch the robot and partners, and each other.
pub fn prop_groups() -> InteractionGroups {
    InteractionGroups::new(PROP, ROBOT | PARTNER | PROP, InteractionTestMode::And)
}
