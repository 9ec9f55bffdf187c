//! The validated robot model: links, joints, collision shapes and sensor pads.

use nalgebra::{Isometry3, Matrix3, Point3, Vector3};

use crate::channel::{Channel, Side};
use crate::error::{Error, Result};
use crate::{manifest, urdf};

/// Number of force sensors the robot carries (DESIGN §2).
pub const SENSOR_COUNT: usize = 61;
/// Number of sensor groups (8 arm parts, chest ×3, back ×3).
pub const GROUP_COUNT: usize = 14;
/// Number of actuated joints (two 7-DoF arms).
pub const DOF: usize = 14;

/// The built-in URDF (torso + two padded Pandas).
pub const BUILTIN_URDF: &str = include_str!("../data/hugbot.urdf");
/// The built-in sensor manifest.
pub const BUILTIN_MANIFEST: &str = include_str!("../data/hugbot_sensors.toml");

/// Position (rad), velocity (rad/s) and torque (N·m) limits of a revolute joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    pub effort: f64,
}

/// A joint from `parent` link to `child` link.
#[derive(Debug, Clone)]
pub struct Joint {
    pub name: String,
    /// Index of the parent link.
    pub parent: usize,
    /// Index of the child link.
    pub child: usize,
    /// Child joint frame in the parent link frame (at q = 0).
    pub origin: Isometry3<f64>,
    /// Unit rotation axis in the joint frame (revolute joints).
    pub axis: Vector3<f64>,
    /// `None` for fixed joints.
    pub limits: Option<JointLimits>,
    /// Index into q for actuated (revolute) joints.
    pub dof: Option<usize>,
}

/// A primitive collision shape, foam included.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Capsule along local z; `half_length` is half the distance between the sphere centres (m).
    Capsule { radius: f64, half_length: f64 },
    /// Box with half sizes (m).
    Box { half_extents: Vector3<f64> },
}

/// A collision shape placed in its link frame.
#[derive(Debug, Clone)]
pub struct Collision {
    pub origin: Isometry3<f64>,
    pub shape: Shape,
}

impl Collision {
    /// A capsule's segment endpoints (link frame) and radius; `None` for other shapes.
    pub fn capsule_segment(&self) -> Option<(Point3<f64>, Point3<f64>, f64)> {
        match self.shape {
            Shape::Capsule {
                radius,
                half_length,
            } => Some((
                self.origin * Point3::new(0.0, 0.0, -half_length),
                self.origin * Point3::new(0.0, 0.0, half_length),
                radius,
            )),
            _ => None,
        }
    }
}

/// A rigid link.
#[derive(Debug, Clone)]
pub struct Link {
    pub name: String,
    /// kg.
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: Point3<f64>,
    /// Inertia about the centre of mass, link axes (kg·m²).
    pub inertia: Matrix3<f64>,
    pub collisions: Vec<Collision>,
    /// Index of the joint whose child this link is; `None` for the root (torso).
    pub parent_joint: Option<usize>,
}

/// One force-sensing pad.
#[derive(Debug, Clone)]
pub struct SensorSpec {
    pub name: String,
    /// Index of the carrying link.
    pub link: usize,
    pub link_name: String,
    /// Pad centre in the link frame; local +z is the outward normal.
    pub pose: Isometry3<f64>,
    /// Pad box half sizes (m); z is half the thickness.
    pub half_extents: Vector3<f64>,
    /// Index into [`RobotModel::groups`].
    pub group: usize,
    /// Operator channel for arm sensors; `None` on chest and back.
    pub channel: Option<Channel>,
}

/// Torso + two Panda arms + 61 sensor pads, validated.
#[derive(Debug, Clone)]
pub struct RobotModel {
    pub(crate) links: Vec<Link>,
    pub(crate) joints: Vec<Joint>,
    /// Joints sorted so that every joint comes after the joint of its parent link.
    pub(crate) joint_order: Vec<usize>,
    /// Joint index of each dof.
    pub(crate) dof_joint: Vec<usize>,
    pub(crate) arm_dofs: [[usize; 7]; 2],
    pub(crate) sensors: Vec<SensorSpec>,
    pub(crate) groups: Vec<String>,
    pub(crate) root: usize,
    /// [`fingerprint`] of the URDF and manifest text the model was parsed from.
    pub(crate) fingerprint: String,
}

/// FNV-1a 64 of `text`, as 16 hex digits: a stable fingerprint (not a secure hash)
/// for telling whether two descriptions, configs or files are the same.
pub fn fingerprint(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

impl RobotModel {
    /// The embedded hugbot description.
    pub fn builtin() -> Result<Self> {
        Self::from_strs(
            BUILTIN_URDF,
            "hugbot.urdf",
            BUILTIN_MANIFEST,
            "hugbot_sensors.toml",
        )
    }

    /// Load a URDF and a sensor manifest from files.
    pub fn load(urdf_path: &std::path::Path, manifest_path: &std::path::Path) -> Result<Self> {
        let read = |p: &std::path::Path| {
            std::fs::read_to_string(p).map_err(|source| Error::Io {
                path: p.to_path_buf(),
                source,
            })
        };
        let u = read(urdf_path)?;
        let m = read(manifest_path)?;
        Self::from_strs(
            &u,
            &urdf_path.display().to_string(),
            &m,
            &manifest_path.display().to_string(),
        )
    }

    /// Parse and validate a URDF and a manifest given as text; the names appear in errors.
    pub fn from_strs(
        urdf: &str,
        urdf_name: &str,
        manifest: &str,
        manifest_name: &str,
    ) -> Result<Self> {
        let kin = urdf::parse(urdf, urdf_name)?;
        let (sensors, groups) = manifest::parse(manifest, manifest_name, &kin.links)?;
        Ok(RobotModel {
            links: kin.links,
            joints: kin.joints,
            joint_order: kin.joint_order,
            dof_joint: kin.dof_joint,
            arm_dofs: kin.arm_dofs,
            sensors,
            groups,
            root: kin.root,
            fingerprint: fingerprint(&format!("{urdf}\u{0}{manifest}")),
        })
    }

    /// [`fingerprint`] of the URDF and sensor-manifest text this model was built
    /// from: an edited pad pose, size or link gives another value. Datasets record it,
    /// so that demos simulated with another robot are not reused.
    pub fn fingerprint(&self) -> &str {
        &self.fingerprint
    }

    pub fn links(&self) -> &[Link] {
        &self.links
    }

    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Index of the root link (the torso, fixed in the world at identity).
    pub fn root(&self) -> usize {
        self.root
    }

    /// Joint indices in topological order (parents before children).
    pub fn joint_order(&self) -> &[usize] {
        &self.joint_order
    }

    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Number of actuated revolute joints (14).
    pub fn dof(&self) -> usize {
        self.dof_joint.len()
    }

    /// Joint index of a dof.
    pub fn dof_joint(&self, dof: usize) -> Option<usize> {
        self.dof_joint.get(dof).copied()
    }

    /// Dof indices of joints 1..7 of that arm.
    pub fn arm_dofs(&self, side: Side) -> [usize; 7] {
        match side {
            Side::Left => self.arm_dofs[0],
            Side::Right => self.arm_dofs[1],
        }
    }

    /// L j1..j6 then R j1..j6 (joint 7 is held).
    pub fn commanded_dofs(&self) -> [usize; 12] {
        let mut out = [0; 12];
        for (k, side) in Side::ALL.iter().enumerate() {
            let a = self.arm_dofs(*side);
            out[6 * k..6 * k + 6].copy_from_slice(&a[..6]);
        }
        out
    }

    /// Limits of a dof. Panics only on a dof index ≥ [`RobotModel::dof`] (a programming error).
    pub fn limits(&self, dof: usize) -> &JointLimits {
        match &self.joints[self.dof_joint[dof]].limits {
            Some(l) => l,
            // Validation guarantees every dof joint is revolute with limits.
            None => unreachable!("dof joint without limits"),
        }
    }

    /// Rest configuration: arms hanging forward/down beside the torso, inside all limits.
    ///
    /// Left arm (rad): j1 −0.35 (swing forward), j2 1.30 (down from sideways),
    /// j3 0, j4 −0.60 (elbow slightly bent), j5 0, j6 2.70 (hand in line with the
    /// forearm, slightly flexed), j7 0. The right arm is its mirror image (see
    /// [`mirror_arm_q`]).
    pub fn rest_q(&self) -> Vec<f64> {
        let left = REST_LEFT;
        let right = mirror_arm_q(&left);
        let mut q = vec![0.0; self.dof()];
        for i in 0..7 {
            q[self.arm_dofs[0][i]] = left[i];
            q[self.arm_dofs[1][i]] = right[i];
        }
        // Stay inside limits even for a custom URDF with narrower ranges.
        for (d, v) in q.iter_mut().enumerate() {
            let l = self.limits(d);
            *v = v.clamp(l.lower, l.upper);
        }
        q
    }

    pub fn sensors(&self) -> &[SensorSpec] {
        &self.sensors
    }

    /// The 14 group names, in manifest order.
    pub fn groups(&self) -> &[String] {
        &self.groups
    }

    /// Sensor indices feeding an operator channel.
    pub fn channel_sensors(&self, ch: Channel) -> Vec<usize> {
        self.sensors
            .iter()
            .enumerate()
            .filter(|(_, s)| s.channel == Some(ch))
            .map(|(i, _)| i)
            .collect()
    }

    /// Sensor indices of a group.
    pub fn group_sensors(&self, group: usize) -> Vec<usize> {
        self.sensors
            .iter()
            .enumerate()
            .filter(|(_, s)| s.group == group)
            .map(|(i, _)| i)
            .collect()
    }
}

/// Left-arm rest angles j1..j7 (rad).
pub const REST_LEFT: [f64; 7] = [-0.35, 1.30, 0.0, -0.60, 0.0, 2.70, 0.0];

/// A closed embrace of the left arm (rad, j1..j7): upper arm forward at shoulder height,
/// elbow and wrist bent inward so forearm and hand close ≈ 0.3–0.6 m in front of the
/// chest (room for a 0.25–0.45 m deep torso); the hands' tips stop about 4 cm apart
/// at the midline (their pads reach past the tips; with the elbow at −0.9 they
/// overlapped). Right arm: [`mirror_arm_q`].
pub const EMBRACE_LEFT: [f64; 7] = [-1.45, 1.5, 0.0, -0.7, 0.0, 2.4, 0.0];

/// Map one arm's joint angles to the mirror-image pose of the other arm.
///
/// The two arm bases are mirror images through the sagittal plane (y → −y), which in
/// each base frame is the plane containing the whole arm at q = 0. Joints whose axis
/// lies in that plane at q = 0 (1, 3, 5, 7) change sign; joints normal to it (2, 4, 6)
/// keep theirs.
pub fn mirror_arm_q(q: &[f64; 7]) -> [f64; 7] {
    [-q[0], q[1], -q[2], q[3], -q[4], q[5], -q[6]]
}
