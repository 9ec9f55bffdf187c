//! The partner's articulated capsule body in the rapier world.
//!
//! One multibody per partner, rooted at a fixed anchor on the ground at the start
//! pose:
//! - torso (dynamic; rounded box for the trunk plus a ball head), on a prismatic
//!   joint along the partner's forward axis driven by a force-limited position motor
//!   (the "driven pelvis"; the unmodelled legs' mass rides with it);
//! - per arm: shoulder flexion (about the partner's −y axis, positive raises the arm
//!   forward), shoulder adduction (about the upper arm's x axis, vertical once the arm
//!   is raised forward: the humerus is held 90° internally rotated, as in an
//!   embrace), elbow flexion about the same axis; the hand is rigid on the forearm.
//!   Each joint has a torque-limited position motor, so a squeeze is a torque limit
//!   the solver turns into contact forces.
//!
//! Arm angles in this module's API are *inward*: positive adduction and elbow flexion
//! close the arm towards the body's midline, on either side.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::Rotation as Quat;
use rapier3d::prelude::*;

use super::segments::{BodyGeometry, Side};
use super::spec::PartnerSpec;
use crate::conventions::partner_groups;
use crate::convert::{iso_from_rapier, iso_to_rapier, vec_to_rapier};
use crate::{Error, Result};

/// Keypoints given by [`PartnerBody::keypoints_3d`]: OpenPose BODY_25 indices 1–8.
pub const KEYPOINT_COUNT: usize = 8;
/// Names of the keypoints, in order (BODY_25 indices 1..=8).
pub const KEYPOINT_NAMES: [&str; KEYPOINT_COUNT] = [
    "neck",
    "right_shoulder",
    "right_elbow",
    "right_wrist",
    "left_shoulder",
    "left_elbow",
    "left_wrist",
    "mid_hip",
];

/// Joint order within an arm.
pub const FLEXION: usize = 0;
/// Shoulder adduction (inward positive).
pub const ADDUCTION: usize = 1;
/// Elbow flexion (inward positive).
pub const ELBOW: usize = 2;

/// Maximal joint torques of the 75 kg, 1.75 m reference adult (N·m), scaled per body
/// by [`BodyGeometry::strength_scale`]: shoulder flexion, horizontal adduction and
/// elbow flexion (isometric strength of adults, rounded).
pub const REFERENCE_MAX_TORQUE_NM: [f64; 3] = [70.0, 60.0, 55.0];
/// Motor stiffness (N·m/rad) and damping (N·m·s/rad) of the reference adult.
const ARM_KP: [f64; 3] = [150.0, 150.0, 60.0];
const ARM_KD: [f64; 3] = [20.0, 20.0, 5.0];
/// Inward joint limits (rad).
const ARM_LIMITS: [[f64; 2]; 3] = [[-0.6, 2.9], [-1.2, 1.5], [0.0, 2.6]];

/// Torso drive: natural frequency (Hz) and damping ratio of the pelvis servo.
const DRIVE_HZ: f64 = 2.0;
const DRIVE_ZETA: f64 = 1.0;

/// Mass of the torso's surface shell (kg), its spring stiffness (N/m), damping
/// ratio and travel (m): soft tissue compressing ~3 mm under a 100 N hug.
const SHELL_MASS_KG: f64 = 1.0;
const SHELL_STIFFNESS_N_M: f64 = 30_000.0;
const SHELL_DAMPING_RATIO: f64 = 1.0;
const SHELL_TRAVEL_M: f64 = 0.015;

/// Which part of the body a collider or pose belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SegmentKind {
    Torso,
    Head,
    RightUpperArm,
    RightForearm,
    RightHand,
    LeftUpperArm,
    LeftForearm,
    LeftHand,
}

impl SegmentKind {
    /// The arm a segment belongs to, if any.
    pub fn side(self) -> Option<Side> {
        match self {
            SegmentKind::Torso | SegmentKind::Head => None,
            SegmentKind::RightUpperArm | SegmentKind::RightForearm | SegmentKind::RightHand => {
                Some(Side::Right)
            }
            _ => Some(Side::Left),
        }
    }
}

/// Shape of a segment in its own frame (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SegmentShape {
    /// Capsule between two points.
    Capsule {
        a: Point3<f64>,
        b: Point3<f64>,
        radius: f64,
    },
    /// Box with rounded edges; the half extents include the corner radius.
    RoundBox {
        half_extents: Vector3<f64>,
        corner_radius: f64,
    },
    /// Sphere at the frame origin.
    Ball { radius: f64 },
}

/// World pose and shape of one segment, for rendering and the camera.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentPose {
    pub kind: SegmentKind,
    /// Segment frame in the world.
    pub pose: Isometry3<f64>,
    pub shape: SegmentShape,
}

#[derive(Debug, Clone)]
struct Arm {
    side: Side,
    upper: RigidBodyHandle,
    fore: RigidBodyHandle,
    joints: [MultibodyJointHandle; 3],
}

/// A spawned partner body: handles into the world plus its geometry.
#[derive(Debug, Clone)]
pub struct PartnerBody {
    geometry: BodyGeometry,
    anchor_pose: Isometry3<f64>,
    torso: RigidBodyHandle,
    drive: MultibodyJointHandle,
    arms: [Arm; 2],
    colliders: Vec<(ColliderHandle, SegmentKind)>,
    bodies: Vec<RigidBodyHandle>,
    max_torque_nm: [f64; 3],
    drive_gains: (f64, f64),
    torso_mass_kg: f64,
}

fn frame_for_axis(origin: Vector3<f64>, axis: Vector3<f64>) -> (Pose, Pose) {
    let rot = Quat::from_rotation_arc(Vec3::X, vec_to_rapier(&axis).normalize());
    (
        Pose::from_parts(vec_to_rapier(&origin), rot),
        Pose::from_parts(Vec3::ZERO, rot),
    )
}

fn iso_at(p: Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(p), UnitQuaternion::identity())
}

fn link_mut(
    world: &mut PhysicsWorld,
    h: MultibodyJointHandle,
) -> Option<&mut rapier3d::dynamics::MultibodyLink> {
    let (mb, id) = world.multibody_joints.get_mut(h)?;
    mb.link_mut(id)
}

fn link_coord(world: &PhysicsWorld, h: MultibodyJointHandle, i: usize) -> f64 {
    world
        .multibody_joints
        .get(h)
        .and_then(|(mb, id)| mb.link(id))
        .map(|l| l.joint.coords()[i] as f64)
        .unwrap_or(f64::NAN)
}

impl PartnerBody {
    /// Builds the body of `spec` standing at `anchor` (a ground pose: z = 0, rotation
    /// about z only; the partner's forward axis is the anchor's x axis).
    pub fn spawn(
        world: &mut PhysicsWorld,
        spec: &PartnerSpec,
        anchor: Isometry3<f64>,
    ) -> Result<Self> {
        spec.validate()?;
        let g = BodyGeometry::new(&spec.body);
        let scale = g.strength_scale();
        let groups = partner_groups();
        let anchor_r = iso_to_rapier(&anchor);
        let anchor_h = world.insert_body(RigidBodyBuilder::fixed().pose(anchor_r));
        let mut bodies = vec![anchor_h];

        // Torso: trunk box and head ball on one dynamic body at mid-hip height.
        let torso_local = iso_at(Vector3::new(0.0, 0.0, g.hip_height_m));
        let torso_world = anchor * torso_local;
        let torso = world.insert_body(
            RigidBodyBuilder::dynamic()
                .pose(iso_to_rapier(&torso_world))
                .additional_mass((g.legs_mass_kg + g.trunk_mass_kg - SHELL_MASS_KG) as f32)
                .can_sleep(false),
        );
        bodies.push(torso);
        let [hx, hy, hz] = g.torso_half_extents_m;
        let r = g.torso_corner_radius_m;
        let mut colliders = Vec::new();
        // The trunk's mass rides on the torso body; its surface is a light shell on a
        // stiff, damped spring along the forward axis (soft tissue), so that walking
        // into the robot loads it over tens of milliseconds instead of one step.
        let shell = world.insert_body(
            RigidBodyBuilder::dynamic()
                .pose(iso_to_rapier(&torso_world))
                .can_sleep(false),
        );
        bodies.push(shell);
        let c = world.insert_collider(
            ColliderBuilder::round_cuboid(
                (hx - r) as f32,
                (hy - r) as f32,
                (hz - r) as f32,
                r as f32,
            )
            .translation(Vec3::new(
                0.0,
                0.0,
                (g.torso_centre_height_m - g.hip_height_m) as f32,
            ))
            .mass(SHELL_MASS_KG as f32)
            .friction(0.6)
            .collision_groups(groups),
            Some(shell),
        );
        colliders.push((c, SegmentKind::Torso));

        let c = world.insert_collider(
            ColliderBuilder::ball(g.head_radius_m as f32)
                .translation(Vec3::new(
                    0.0,
                    0.0,
                    (g.head_centre_height_m - g.hip_height_m) as f32,
                ))
                .mass(g.head_mass_kg as f32)
                .friction(0.6)
                .collision_groups(groups),
            Some(torso),
        );
        colliders.push((c, SegmentKind::Head));

        let torso_mass =
            g.mass_kg - 2.0 * (g.upper_arm_mass_kg + g.forearm_mass_kg + g.hand_mass_kg);
        let w = 2.0 * std::f64::consts::PI * DRIVE_HZ;
        let drive_gains = (torso_mass * w * w, 2.0 * DRIVE_ZETA * torso_mass * w);
        let drive_joint = GenericJointBuilder::new(JointAxesMask::LOCKED_PRISMATIC_AXES)
            .local_frame1(iso_to_rapier(&torso_local))
            .local_frame2(Pose::IDENTITY)
            .motor_model(JointAxis::LinX, MotorModel::ForceBased)
            .motor_position(
                JointAxis::LinX,
                0.0,
                drive_gains.0 as f32,
                drive_gains.1 as f32,
            )
            .motor_max_force(JointAxis::LinX, (3.0 * g.mass_kg) as f32)
            .build();
        let drive = world
            .insert_multibody_joint(anchor_h, torso, drive_joint)
            .ok_or_else(|| Error::Invalid {
                field: "partner".into(),
                reason: "rapier refused the torso drive joint".into(),
            })?;

        let shell_damping =
            2.0 * SHELL_DAMPING_RATIO * (SHELL_STIFFNESS_N_M * SHELL_MASS_KG).sqrt();
        let shell_joint = GenericJointBuilder::new(JointAxesMask::LOCKED_PRISMATIC_AXES)
            .limits(
                JointAxis::LinX,
                [-SHELL_TRAVEL_M as f32, SHELL_TRAVEL_M as f32],
            )
            .motor_model(JointAxis::LinX, MotorModel::ForceBased)
            .motor_position(
                JointAxis::LinX,
                0.0,
                SHELL_STIFFNESS_N_M as f32,
                shell_damping as f32,
            )
            .motor_max_force(JointAxis::LinX, f32::MAX)
            .build();
        world
            .insert_multibody_joint(torso, shell, shell_joint)
            .ok_or_else(|| Error::Invalid {
                field: "partner".into(),
                reason: "rapier refused the torso shell joint".into(),
            })?;

        let max_torque_nm = REFERENCE_MAX_TORQUE_NM.map(|t| t * scale);
        let mut arms = Vec::with_capacity(2);
        for side in [Side::Right, Side::Left] {
            let s = side.y_sign();
            // In-body positions relative to the torso origin (mid-hip).
            let shoulder = Vector3::new(
                0.0,
                s * g.shoulder_half_width_m,
                g.shoulder_height_m - g.hip_height_m,
            );
            let shoulder_world = torso_world * iso_at(shoulder);
            let link = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .pose(iso_to_rapier(&shoulder_world))
                    .additional_mass_properties(MassProperties::new(
                        Vec3::ZERO,
                        0.1,
                        Vec3::splat(1e-4),
                    ))
                    .can_sleep(false),
            );
            let upper = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .pose(iso_to_rapier(&shoulder_world))
                    .can_sleep(false),
            );
            let (ua_l, ua_r) = (g.upper_arm_length_m, g.upper_arm_radius_m);
            let c = world.insert_collider(
                ColliderBuilder::capsule_from_endpoints(
                    Vec3::new(0.0, 0.0, -ua_r as f32),
                    Vec3::new(0.0, 0.0, (-ua_l + ua_r) as f32),
                    ua_r as f32,
                )
                .mass(g.upper_arm_mass_kg as f32)
                .friction(0.7)
                .collision_groups(groups),
                Some(upper),
            );
            colliders.push((
                c,
                if s < 0.0 {
                    SegmentKind::RightUpperArm
                } else {
                    SegmentKind::LeftUpperArm
                },
            ));
            let elbow_world = shoulder_world * iso_at(Vector3::new(0.0, 0.0, -ua_l));
            let fore = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .pose(iso_to_rapier(&elbow_world))
                    .can_sleep(false),
            );
            bodies.extend([link, upper, fore]);
            let (fa_l, fa_r) = (g.forearm_length_m, g.forearm_radius_m);
            let c = world.insert_collider(
                ColliderBuilder::capsule_from_endpoints(
                    Vec3::new(0.0, 0.0, -fa_r as f32),
                    Vec3::new(0.0, 0.0, (-fa_l + fa_r) as f32),
                    fa_r as f32,
                )
                .mass(g.forearm_mass_kg as f32)
                .friction(0.7)
                .collision_groups(groups),
                Some(fore),
            );
            colliders.push((
                c,
                if s < 0.0 {
                    SegmentKind::RightForearm
                } else {
                    SegmentKind::LeftForearm
                },
            ));
            let (h_l, h_r) = (g.hand_length_m, g.hand_radius_m);
            let c = world.insert_collider(
                ColliderBuilder::capsule_from_endpoints(
                    Vec3::new(0.0, 0.0, (-fa_l - h_r) as f32),
                    Vec3::new(0.0, 0.0, (-fa_l - h_l + h_r) as f32),
                    h_r as f32,
                )
                .mass(g.hand_mass_kg as f32)
                .friction(0.7)
                .collision_groups(groups),
                Some(fore),
            );
            colliders.push((
                c,
                if s < 0.0 {
                    SegmentKind::RightHand
                } else {
                    SegmentKind::LeftHand
                },
            ));

            // Joints. Inward = +q on the right arm (y < 0), −q on the left.
            let specs: [(RigidBodyHandle, RigidBodyHandle, Vector3<f64>, Vector3<f64>); 3] = [
                (torso, link, shoulder, -Vector3::y()),
                (link, upper, Vector3::zeros(), Vector3::x()),
                (upper, fore, Vector3::new(0.0, 0.0, -ua_l), Vector3::x()),
            ];
            let mut joints = Vec::with_capacity(3);
            for (j, (parent, child, origin, axis)) in specs.into_iter().enumerate() {
                let (f1, f2) = frame_for_axis(origin, axis);
                let lim = inward_to_joint_limits(side, j, ARM_LIMITS[j]);
                let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                    .local_frame1(f1)
                    .local_frame2(f2)
                    .limits(JointAxis::AngX, [lim[0] as f32, lim[1] as f32])
                    .motor_model(JointAxis::AngX, MotorModel::ForceBased)
                    .motor_position(
                        JointAxis::AngX,
                        0.0,
                        (ARM_KP[j] * scale) as f32,
                        (ARM_KD[j] * scale) as f32,
                    )
                    .motor_max_force(JointAxis::AngX, (0.3 * max_torque_nm[j]) as f32)
                    .build();
                let h = world
                    .insert_multibody_joint(parent, child, joint)
                    .ok_or_else(|| Error::Invalid {
                        field: "partner".into(),
                        reason: "rapier refused an arm joint".into(),
                    })?;
                joints.push(h);
            }
            let joints: [MultibodyJointHandle; 3] = [joints[0], joints[1], joints[2]];
            arms.push(Arm {
                side,
                upper,
                fore,
                joints,
            });
        }
        let left = arms.pop();
        let right = arms.pop();
        let (Some(right), Some(left)) = (right, left) else {
            return Err(Error::Invalid {
                field: "partner".into(),
                reason: "arm construction failed".into(),
            });
        };
        Ok(Self {
            geometry: g,
            anchor_pose: anchor,
            torso,
            drive,
            arms: [right, left],
            colliders,
            bodies,
            max_torque_nm,
            drive_gains,
            torso_mass_kg: torso_mass,
        })
    }

    /// Removes every body, collider and joint of the partner from `world`.
    pub fn despawn(self, world: &mut PhysicsWorld) {
        // Children first, so that rapier never re-roots a half-removed multibody.
        for h in self.bodies.into_iter().rev() {
            world.remove_body(h);
        }
    }

    /// Derived geometry and masses.
    pub fn geometry(&self) -> &BodyGeometry {
        &self.geometry
    }

    /// The anchor (start) pose on the ground.
    pub fn anchor_pose(&self) -> &Isometry3<f64> {
        &self.anchor_pose
    }

    /// Unit forward direction of the partner in the world.
    pub fn forward(&self) -> Vector3<f64> {
        self.anchor_pose.rotation * Vector3::x()
    }

    /// Handle of the torso body.
    pub fn torso_handle(&self) -> RigidBodyHandle {
        self.torso
    }

    /// Every collider of the partner with its segment.
    pub fn colliders(&self) -> &[(ColliderHandle, SegmentKind)] {
        &self.colliders
    }

    /// Maximal shoulder-flexion, adduction and elbow torques of this body (N·m).
    pub fn max_torque_nm(&self) -> [f64; 3] {
        self.max_torque_nm
    }

    /// Mass moved by the torso drive (kg).
    pub fn torso_mass_kg(&self) -> f64 {
        self.torso_mass_kg
    }

    /// Distance walked forward from the anchor (m), the drive joint's coordinate.
    pub fn walked_m(&self, world: &PhysicsWorld) -> f64 {
        link_coord(world, self.drive, 0)
    }

    /// Where the torso drive comes to rest, without overshoot, when the partner
    /// walking at `speed_m_s` stops at `walked_m`: a critically damped servo with
    /// initial velocity v settles monotonically onto a target v/ω ahead.
    pub fn stopping_point(&self, walked_m: f64, speed_m_s: f64) -> f64 {
        walked_m + speed_m_s / (2.0 * std::f64::consts::PI * DRIVE_HZ)
    }

    /// Commands the torso drive: target distance along the forward axis (m), target
    /// velocity (m/s) and force limit (N).
    pub fn set_drive(
        &self,
        world: &mut PhysicsWorld,
        target_m: f64,
        velocity_m_s: f64,
        max_force_n: f64,
    ) {
        let (kp, kd) = self.drive_gains;
        if let Some(link) = link_mut(world, self.drive) {
            link.joint.data.set_motor(
                JointAxis::LinX,
                target_m as f32,
                velocity_m_s as f32,
                kp as f32,
                kd as f32,
            );
            link.joint
                .data
                .set_motor_max_force(JointAxis::LinX, max_force_n.max(0.0) as f32);
        }
    }

    /// Commands one arm: inward target angles (flexion, adduction, elbow; rad) and
    /// torque limits (N·m).
    pub fn set_arm(
        &self,
        world: &mut PhysicsWorld,
        side: Side,
        target_rad: [f64; 3],
        max_torque_nm: [f64; 3],
    ) {
        let scale = self.geometry.strength_scale();
        let arm = &self.arms[side_index(side)];
        for j in 0..3 {
            let q = inward_to_joint(side, j, target_rad[j]);
            if let Some(link) = link_mut(world, arm.joints[j]) {
                link.joint.data.set_motor_position(
                    JointAxis::AngX,
                    q as f32,
                    (ARM_KP[j] * scale) as f32,
                    (ARM_KD[j] * scale) as f32,
                );
                link.joint
                    .data
                    .set_motor_max_force(JointAxis::AngX, max_torque_nm[j].max(0.0) as f32);
            }
        }
    }

    /// Current inward angles (flexion, adduction, elbow; rad) of one arm.
    pub fn arm_angles(&self, world: &PhysicsWorld, side: Side) -> [f64; 3] {
        let arm = &self.arms[side_index(side)];
        std::array::from_fn(|j| inward_to_joint(side, j, link_coord(world, arm.joints[j], 3)))
    }

    fn pose_of(&self, world: &PhysicsWorld, h: RigidBodyHandle) -> Isometry3<f64> {
        world
            .bodies
            .get(h)
            .map(|b| iso_from_rapier(b.position()))
            .unwrap_or(self.anchor_pose)
    }

    /// World pose of the torso body (origin at the mid-hip).
    pub fn torso_pose(&self, world: &PhysicsWorld) -> Isometry3<f64> {
        self.pose_of(world, self.torso)
    }

    /// World point at the centre of the chest front surface.
    pub fn chest_front(&self, world: &PhysicsWorld) -> Point3<f64> {
        let g = &self.geometry;
        self.torso_pose(world)
            * Point3::new(
                g.chest_front_m(),
                0.0,
                0.75 * (g.shoulder_height_m - g.hip_height_m),
            )
    }

    /// Poses and shapes of all segments, for rendering.
    pub fn segment_poses(&self, world: &PhysicsWorld) -> Vec<SegmentPose> {
        let g = &self.geometry;
        let torso = self.torso_pose(world);
        let mut out = vec![
            SegmentPose {
                kind: SegmentKind::Torso,
                pose: torso
                    * iso_at(Vector3::new(
                        0.0,
                        0.0,
                        g.torso_centre_height_m - g.hip_height_m,
                    )),
                shape: SegmentShape::RoundBox {
                    half_extents: Vector3::from(g.torso_half_extents_m),
                    corner_radius: g.torso_corner_radius_m,
                },
            },
            SegmentPose {
                kind: SegmentKind::Head,
                pose: torso
                    * iso_at(Vector3::new(
                        0.0,
                        0.0,
                        g.head_centre_height_m - g.hip_height_m,
                    )),
                shape: SegmentShape::Ball {
                    radius: g.head_radius_m,
                },
            },
        ];
        for arm in &self.arms {
            let right = arm.side == Side::Right;
            let upper = self.pose_of(world, arm.upper);
            let fore = self.pose_of(world, arm.fore);
            let capsule = |len: f64, r: f64| SegmentShape::Capsule {
                a: Point3::new(0.0, 0.0, -r),
                b: Point3::new(0.0, 0.0, -len + r),
                radius: r,
            };
            out.push(SegmentPose {
                kind: if right {
                    SegmentKind::RightUpperArm
                } else {
                    SegmentKind::LeftUpperArm
                },
                pose: upper,
                shape: capsule(g.upper_arm_length_m, g.upper_arm_radius_m),
            });
            out.push(SegmentPose {
                kind: if right {
                    SegmentKind::RightForearm
                } else {
                    SegmentKind::LeftForearm
                },
                pose: fore,
                shape: capsule(g.forearm_length_m, g.forearm_radius_m),
            });
            out.push(SegmentPose {
                kind: if right {
                    SegmentKind::RightHand
                } else {
                    SegmentKind::LeftHand
                },
                pose: fore * iso_at(Vector3::new(0.0, 0.0, -g.forearm_length_m)),
                shape: capsule(g.hand_length_m, g.hand_radius_m),
            });
        }
        out
    }

    /// BODY_25 keypoints 1–8 in the world (see [`KEYPOINT_NAMES`]).
    pub fn keypoints_3d(&self, world: &PhysicsWorld) -> [Point3<f64>; KEYPOINT_COUNT] {
        let g = &self.geometry;
        let torso = self.torso_pose(world);
        let up = g.shoulder_height_m - g.hip_height_m;
        let arm_points = |arm: &Arm| {
            let s = arm.side.y_sign();
            let shoulder = torso * Point3::new(0.0, s * g.shoulder_half_width_m, up);
            let fore = self.pose_of(world, arm.fore);
            (
                shoulder,
                fore * Point3::origin(),
                fore * Point3::new(0.0, 0.0, -g.forearm_length_m),
            )
        };
        let (rs, re, rw) = arm_points(&self.arms[0]);
        let (ls, le, lw) = arm_points(&self.arms[1]);
        [
            torso * Point3::new(0.0, 0.0, g.neck_height_m - g.hip_height_m),
            rs,
            re,
            rw,
            ls,
            le,
            lw,
            torso * Point3::origin(),
        ]
    }
}

fn side_index(side: Side) -> usize {
    match side {
        Side::Right => 0,
        Side::Left => 1,
    }
}

/// Inward angle → joint coordinate (flexion is the same on both sides).
fn inward_to_joint(side: Side, joint: usize, q: f64) -> f64 {
    if joint == FLEXION {
        q
    } else {
        -side.y_sign() * q
    }
}

fn inward_to_joint_limits(side: Side, joint: usize, lim: [f64; 2]) -> [f64; 2] {
    let (a, b) = (
        inward_to_joint(side, joint, lim[0]),
        inward_to_joint(side, joint, lim[1]),
    );
    [a.min(b), a.max(b)]
}
