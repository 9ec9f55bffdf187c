//! What the partner senses of the robot: contact forces from the narrow phase
//! (solver impulses / dt between partner colliders and ROBOT-group colliders) and the
//! free distance in front of the chest (ray casts against the ROBOT group).

use nalgebra::{Point3, Vector3};
use rapier3d::prelude::*;

use super::body::PartnerBody;
use super::segments::Side;
use crate::conventions::{PARTNER, ROBOT};
use crate::convert::{point_to_rapier, vec_from_rapier, vec_to_rapier};

/// Total partner–robot normal force above which the two count as touching (N).
/// Speculative contacts carry zero impulse; solver jitter stays well below this.
pub const CONTACT_THRESHOLD_N: f64 = 1.0;
/// Clearance below which an arm counts as near the robot (m).
pub const NEAR_MARGIN_M: f64 = 0.04;
/// Clearance below which an arm counts as approaching the robot (m).
pub const APPROACH_MARGIN_M: f64 = 0.15;

/// Which scene queries an observation makes besides the contact forces (ray casts
/// for the chest gap, shape intersections for arm proximity).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Senses {
    pub chest_gap: bool,
    pub arm_proximity: bool,
}

impl Senses {
    /// Every query.
    pub const ALL: Senses = Senses {
        chest_gap: true,
        arm_proximity: true,
    };
}

/// One tick's perception. `Default` is "nothing sensed" (no contact, nothing ahead).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Observation {
    /// Sum of normal contact force magnitudes between the partner and the robot (N).
    pub robot_force_n: f64,
    /// Part of it on the torso and head (N).
    pub torso_force_n: f64,
    /// Part of it on the right upper arm, forearm and hand (N).
    pub right_arm_force_n: f64,
    /// Part of it on the left arm (N).
    pub left_arm_force_n: f64,
    /// The robot's squeeze as the partner feels it: the forward components (towards
    /// the robot) of the robot's forces on the torso, summed over contact manifolds
    /// that push forward — the robot's arms pressing the back. The robot's chest,
    /// pushing the partner backwards, does not count (N).
    pub felt_squeeze_n: f64,
    /// Free distance from the chest front to the robot straight ahead (m), if any
    /// robot collider lies within 5 m.
    pub chest_gap_m: Option<f64>,
    /// Whether any part of the right / left arm is within [`NEAR_MARGIN_M`] of a
    /// robot collider (what the partner sees of its arms' clearance).
    pub arm_near_robot: [bool; 2],
    /// Whether any part of the right / left arm is within [`APPROACH_MARGIN_M`] of
    /// a robot collider (the arm is about to meet the robot).
    pub arm_approaching_robot: [bool; 2],
}

impl Observation {
    /// Whether the partner touches the robot at all.
    pub fn in_contact(&self) -> bool {
        self.robot_force_n > CONTACT_THRESHOLD_N
    }

    /// Whether the torso (or head) touches the robot.
    pub fn torso_in_contact(&self) -> bool {
        self.torso_force_n > CONTACT_THRESHOLD_N
    }

    /// Contact force on one arm (N).
    pub fn arm_force_n(&self, side: Side) -> f64 {
        match side {
            Side::Right => self.right_arm_force_n,
            Side::Left => self.left_arm_force_n,
        }
    }

    /// Measures everything: contact forces, chest gap and arm proximity of `body` in
    /// `world` (after a step).
    pub fn measure(world: &PhysicsWorld, body: &PartnerBody) -> Observation {
        Self::measure_with(world, body, Senses::ALL)
    }

    /// Measures the contact forces, and the scene queries selected by `senses`
    /// (fields not selected keep their `Default` values).
    pub fn measure_with(world: &PhysicsWorld, body: &PartnerBody, senses: Senses) -> Observation {
        let dt = world.integration_parameters.dt as f64;
        let forward = body.forward();
        let mut obs = Observation::default();
        for &(handle, kind) in body.colliders() {
            for pair in world.narrow_phase.contact_pairs_with(handle) {
                let (other, partner_is_first) = if pair.collider1 == handle {
                    (pair.collider2, true)
                } else {
                    (pair.collider1, false)
                };
                let Some(other_c) = world.colliders.get(other) else {
                    continue;
                };
                if !other_c.collision_groups().memberships.intersects(ROBOT) {
                    continue;
                }
                for m in pair.solver_manifolds() {
                    let impulse: f64 = m.points.iter().map(|p| p.data.impulse as f64).sum();
                    if impulse <= 0.0 {
                        continue;
                    }
                    let f = impulse / dt;
                    // The normal points from collider 1 to collider 2; the solver
                    // pushes collider 2 along it.
                    let n = vec_from_rapier(m.data.normal);
                    let on_partner = if partner_is_first { -n } else { n } * f;
                    match kind.side() {
                        None => {
                            obs.torso_force_n += f;
                            obs.felt_squeeze_n += on_partner.dot(&forward).max(0.0);
                        }
                        Some(Side::Right) => obs.right_arm_force_n += f,
                        Some(Side::Left) => obs.left_arm_force_n += f,
                    }
                    obs.robot_force_n += f;
                }
            }
        }
        if senses.chest_gap {
            obs.chest_gap_m = chest_gap(world, body, &forward);
        }
        if senses.arm_proximity {
            obs.arm_near_robot = arm_near(world, body, NEAR_MARGIN_M);
            obs.arm_approaching_robot = arm_near(world, body, APPROACH_MARGIN_M);
        }
        obs
    }
}

/// Whether each arm (right, left) has a segment within the margin of the robot:
/// the segment capsules, inflated by the margin, intersected with ROBOT colliders.
fn arm_near(world: &PhysicsWorld, body: &PartnerBody, margin_m: f64) -> [bool; 2] {
    let filter = QueryFilter::default().groups(InteractionGroups::new(
        PARTNER,
        ROBOT,
        InteractionTestMode::And,
    ));
    let mut near = [false; 2];
    for &(handle, kind) in body.colliders() {
        let Some(k) = kind.side().map(|s| if s == Side::Right { 0 } else { 1 }) else {
            continue;
        };
        if near[k] {
            continue;
        }
        let Some(c) = world.colliders.get(handle) else {
            continue;
        };
        let Some(cap) = c.shape().as_capsule() else {
            continue;
        };
        let inflated = Capsule::new(cap.segment.a, cap.segment.b, cap.radius + margin_m as f32);
        near[k] = world
            .intersect_shape(*c.position(), &inflated, filter)
            .next()
            .is_some();
    }
    near
}

/// Shortest robot distance ahead of the chest front, over three rays (upper chest,
/// mid chest, belly).
fn chest_gap(world: &PhysicsWorld, body: &PartnerBody, forward: &Vector3<f64>) -> Option<f64> {
    let g = body.geometry();
    let torso = body.torso_pose(world);
    let filter = QueryFilter::default().groups(InteractionGroups::new(
        PARTNER,
        ROBOT,
        InteractionTestMode::And,
    ));
    let dir = vec_to_rapier(forward);
    let mut best: Option<f64> = None;
    for frac in [0.2, 0.55, 0.9] {
        let origin: Point3<f64> = torso
            * Point3::new(
                g.chest_front_m() + 1e-3,
                0.0,
                frac * (g.shoulder_height_m - g.hip_height_m),
            );
        let ray = Ray::new(point_to_rapier(&origin), dir);
        if let Some((_, toi)) = world.cast_ray(&ray, 5.0, true, filter) {
            let d = toi as f64;
            best = Some(best.map_or(d, |b: f64| b.min(d)));
        }
    }
    best
}
