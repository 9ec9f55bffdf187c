//! Robot model → rapier bodies, colliders and one multibody.
//!
//! Links joined by fixed joints share a body (the arm bases merge into the fixed
//! torso); every revolute joint becomes a multibody link with a torque-limited,
//! force-based position motor about its axis.

use nalgebra::{Isometry3, SymmetricEigen};
use rapier3d::prelude::*;
use robots::{RobotModel, Shape};

use super::config::SimConfig;
use crate::conventions::{self, robot_groups};
use crate::convert::{iso_to_rapier, point_to_rapier, rot_to_rapier, vec_to_rapier};
use crate::error::{Error, Result};

/// Handles created for the robot.
pub(crate) struct Built {
    /// Body of each model link.
    pub link_body: Vec<RigidBodyHandle>,
    /// Link frame in its body's frame.
    pub link_offset: Vec<Isometry3<f64>>,
    /// Multibody joint of each dof.
    pub dof_joint: Vec<MultibodyJointHandle>,
    /// Foam colliders (link index of each).
    pub foam: Vec<(ColliderHandle, usize)>,
    /// One collider per sensor pad.
    pub pads: Vec<ColliderHandle>,
    pub ground: Option<ColliderHandle>,
    /// Motor stiffness, damping (N·m/rad, N·m·s/rad) and torque cap (N·m) per dof.
    pub gains: Vec<(f64, f64, f64)>,
}

/// Rotation taking rapier's revolute axis (local X) onto `axis`.
fn x_to(axis: &nalgebra::Vector3<f64>) -> Pose {
    Pose::from_parts(
        Vec3::ZERO,
        Rotation::from_rotation_arc(Vec3::X, vec_to_rapier(axis).normalize()),
    )
}

/// Mass properties of a model link, placed in its body frame.
fn link_mass(link: &robots::Link, offset: &Isometry3<f64>) -> MassProperties {
    if link.mass <= 0.0 {
        return MassProperties::default();
    }
    let eig = SymmetricEigen::new(link.inertia);
    let mut frame = eig.eigenvectors;
    if frame.determinant() < 0.0 {
        frame.column_mut(2).neg_mut();
    }
    let rot = nalgebra::UnitQuaternion::from_matrix(&frame);
    let principal = eig.eigenvalues.map(|v| v.max(1e-9));
    let local = MassProperties::with_principal_inertia_frame(
        point_to_rapier(&link.com),
        link.mass as f32,
        vec_to_rapier(&principal),
        rot_to_rapier(&rot),
    );
    local.transform_by(&iso_to_rapier(offset))
}

fn shape_builder(shape: &Shape) -> ColliderBuilder {
    match shape {
        Shape::Capsule {
            radius,
            half_length,
        } => ColliderBuilder::capsule_z(*half_length as f32, *radius as f32),
        Shape::Box { half_extents } => ColliderBuilder::cuboid(
            half_extents.x as f32,
            half_extents.y as f32,
            half_extents.z as f32,
        ),
    }
}

pub(crate) fn build(
    world: &mut PhysicsWorld,
    model: &RobotModel,
    cfg: &SimConfig,
    q0: &[f64],
) -> Result<Built> {
    let poses = model.link_poses(q0)?;
    let n = model.links().len();
    let root = model.root();
    let mut link_body: Vec<Option<RigidBodyHandle>> = vec![None; n];
    let mut link_offset = vec![Isometry3::identity(); n];
    let mut mass: Vec<MassProperties> = Vec::new();
    let mut body_links: Vec<(RigidBodyHandle, usize)> = Vec::new(); // (body, index into mass)

    // Torso root: fixed at identity.
    let torso = world.bodies.insert(RigidBodyBuilder::fixed().build());
    link_body[root] = Some(torso);
    // Assign bodies in topological order.
    let mut parent_body_of_joint: Vec<Option<(RigidBodyHandle, Isometry3<f64>)>> =
        vec![None; model.joints().len()];
    for &k in model.joint_order() {
        let j = &model.joints()[k];
        let (pb, poff) = match link_body[j.parent] {
            Some(b) => (b, link_offset[j.parent]),
            None => {
                return Err(Error::Invalid {
                    field: format!("joint {}", j.name),
                    reason: "parent link has no body".into(),
                });
            }
        };
        if j.dof.is_none() {
            link_body[j.child] = Some(pb);
            link_offset[j.child] = poff * j.origin;
        } else {
            let gravity = if cfg.gravity_compensation { 0.0 } else { 1.0 };
            let body = RigidBodyBuilder::dynamic()
                .pose(iso_to_rapier(&poses[j.child]))
                .gravity_scale(gravity)
                .can_sleep(false)
                .build();
            let h = world.bodies.insert(body);
            link_body[j.child] = Some(h);
            link_offset[j.child] = Isometry3::identity();
            parent_body_of_joint[k] = Some((pb, poff));
            body_links.push((h, mass.len()));
            mass.push(MassProperties::default());
        }
    }
    let link_body: Vec<RigidBodyHandle> = link_body
        .into_iter()
        .enumerate()
        .map(|(i, b)| {
            b.ok_or_else(|| Error::Invalid {
                field: format!("link {}", model.links()[i].name),
                reason: "not connected".into(),
            })
        })
        .collect::<Result<_>>()?;

    // Mass: sum of the links merged into each dynamic body (fixed-joint children included).
    for (i, link) in model.links().iter().enumerate() {
        if let Some((_, m)) = body_links.iter().find(|(b, _)| *b == link_body[i]) {
            mass[*m] += link_mass(link, &link_offset[i]);
        }
    }
    for (b, m) in &body_links {
        if mass[*m].mass() <= 0.0 {
            return Err(Error::Invalid {
                field: "robot mass".into(),
                reason: "a moving link has no mass".into(),
            });
        }
        if let Some(rb) = world.bodies.get_mut(*b) {
            rb.set_additional_mass_properties(mass[*m], false);
        }
    }

    // Colliders: foam shapes and pads, massless (mass comes from the URDF inertials).
    let friction = cfg.foam_friction as f32;
    let mut foam = Vec::new();
    for (i, link) in model.links().iter().enumerate() {
        for c in &link.collisions {
            let col = shape_builder(&c.shape)
                .position(iso_to_rapier(&(link_offset[i] * c.origin)))
                .density(0.0)
                .friction(friction)
                .restitution(0.0)
                .collision_groups(robot_groups())
                .build();
            foam.push((
                world
                    .colliders
                    .insert_with_parent(col, link_body[i], &mut world.bodies),
                i,
            ));
        }
    }
    let mut pads = Vec::with_capacity(model.sensors().len());
    for s in model.sensors() {
        let col = ColliderBuilder::cuboid(
            s.half_extents.x as f32,
            s.half_extents.y as f32,
            s.half_extents.z as f32,
        )
        .position(iso_to_rapier(&(link_offset[s.link] * s.pose)))
        .density(0.0)
        .friction(friction)
        .restitution(0.0)
        .collision_groups(robot_groups())
        // Also detect (unsolvable) contacts with fixed/kinematic bodies, so that
        // `unsolved_pad_contacts` can report them instead of silently reading 0 N.
        .active_collision_types(ActiveCollisionTypes::all())
        .build();
        pads.push(
            world
                .colliders
                .insert_with_parent(col, link_body[s.link], &mut world.bodies),
        );
    }

    // Multibody joints, parents first.
    let mut dof_joint: Vec<Option<MultibodyJointHandle>> = vec![None; model.dof()];
    let mut gains = vec![(0.0, 0.0, 0.0); model.dof()];
    for &k in model.joint_order() {
        let j = &model.joints()[k];
        let (Some(d), Some(lim), Some((pb, poff))) = (j.dof, j.limits, parent_body_of_joint[k])
        else {
            continue;
        };
        let torque = lim.effort * cfg.torque_scale;
        let kp = torque * cfg.kp_per_torque;
        let kd = torque * cfg.kd_per_torque;
        gains[d] = (kp, kd, torque);
        let frame = x_to(&j.axis);
        let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
            .local_frame1(iso_to_rapier(&(poff * j.origin)) * frame)
            .local_frame2(frame)
            .limits(JointAxis::AngX, [lim.lower as f32, lim.upper as f32])
            .motor_model(JointAxis::AngX, MotorModel::ForceBased)
            .motor_position(JointAxis::AngX, q0[d] as f32, kp as f32, kd as f32)
            .motor_max_force(JointAxis::AngX, torque as f32)
            .build();
        let h = world
            .multibody_joints
            .insert(pb, link_body[j.child], joint, true)
            .ok_or_else(|| Error::Invalid {
                field: format!("joint {}", j.name),
                reason: "rapier refused the multibody joint".into(),
            })?;
        dof_joint[d] = Some(h);
    }
    let dof_joint: Vec<MultibodyJointHandle> = dof_joint
        .into_iter()
        .enumerate()
        .map(|(d, h)| {
            h.ok_or_else(|| Error::Invalid {
                field: format!("dof {d}"),
                reason: "no joint".into(),
            })
        })
        .collect::<Result<_>>()?;

    // Start at q0: set the generalized coordinates and place the bodies.
    set_coordinates(world, &dof_joint, q0);

    let ground = if cfg.ground {
        // A thick slab rather than a half-space: same contacts, simpler to place.
        let g = ColliderBuilder::cuboid(50.0, 50.0, 0.5)
            .translation(Vec3::new(0.0, 0.0, -0.5))
            .friction(friction)
            .collision_groups(conventions::prop_groups())
            .build();
        Some(world.colliders.insert(g))
    } else {
        None
    };
    Ok(Built {
        link_body,
        link_offset,
        dof_joint,
        foam,
        pads,
        ground,
        gains,
    })
}

/// Set joint angles (rad, one per dof) directly, zero the joint velocities and move
/// the link bodies there.
pub(crate) fn set_coordinates(
    world: &mut PhysicsWorld,
    dof_joint: &[MultibodyJointHandle],
    q: &[f64],
) {
    for (d, h) in dof_joint.iter().enumerate() {
        if let Some((mb, id)) = world.multibody_joints.get_mut(*h)
            && let Some(link) = mb.link_mut(id)
        {
            let delta = q[d] as f32 - link.joint.coords()[3];
            link.joint.apply_displacement(&[delta]);
        }
    }
    for h in dof_joint {
        if let Some((mb, _)) = world.multibody_joints.get_mut(*h) {
            mb.generalized_velocity_mut().fill(0.0);
            mb.forward_kinematics(&world.bodies, false);
            mb.update_rigid_bodies(&mut world.bodies, true);
        }
    }
}
