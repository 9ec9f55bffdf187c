//! Shared test world: gravity along −z and a fixed box "robot" in the ROBOT group.
#![allow(dead_code)]

use rapier3d::prelude::*;
use sim::conventions::{DT, robot_groups};
use sim::partner::{Observation, Partner};

/// Half extents of the box robot (m): depth, width, height; centre height (m).
pub const BOX_HALF: [f32; 3] = [0.15, 0.2, 0.35];
pub const BOX_CENTRE_Z: f32 = 1.2;

/// An empty world at hugbench's rate and gravity.
pub fn empty_world() -> PhysicsWorld {
    let mut w = PhysicsWorld {
        gravity: Vec3::new(0.0, 0.0, -9.81),
        ..Default::default()
    };
    w.integration_parameters.dt = DT as f32;
    w
}

/// A world with a fixed box robot centred on the origin.
pub fn box_world() -> (PhysicsWorld, ColliderHandle) {
    box_world_sized(BOX_HALF)
}

/// A world with a fixed box robot of the given half extents (m).
pub fn box_world_sized(half: [f32; 3]) -> (PhysicsWorld, ColliderHandle) {
    let mut w = empty_world();
    let body =
        w.insert_body(RigidBodyBuilder::fixed().translation(Vec3::new(0.0, 0.0, BOX_CENTRE_Z)));
    let c = w.insert_collider(
        ColliderBuilder::cuboid(half[0], half[1], half[2]).collision_groups(robot_groups()),
        Some(body),
    );
    (w, c)
}

/// One physics step of the partner loop: observe, act, step. Returns the
/// observation made before acting.
pub fn tick(world: &mut PhysicsWorld, partner: &mut Partner, t: f64) -> Observation {
    let obs = partner.observe(world);
    partner.act(world, t, &obs);
    world.step();
    obs
}
