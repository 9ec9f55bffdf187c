//! A closed embrace around a free torso-sized body: the squeeze lands on the pads
//! (not on unsensed foam) and, at the default quarter torques, loaded pads read hug-level
//! forces (tens of newtons), far below the ~350 N of full Panda torques.

use rapier3d::prelude::*;
use robots::{Channel, RobotModel, Side, mirror_arm_q};
use sim::robot::{RobotWorld, SimConfig};

fn squeeze(model: &RobotModel, torque_scale: f64) -> (Vec<f64>, f64) {
    let cfg = SimConfig {
        torque_scale,
        ..SimConfig::default()
    };
    let mut w = RobotWorld::new(model, &cfg).unwrap();
    // Torso stand-in: 0.25 m deep × 0.36 m wide box, 30 kg, floating (gravity off),
    // rotations locked, moving only along x, just in front of the chest.
    let body = w.physics.bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(Vec3::new(0.158 + 0.125 + 0.02, 0.0, 1.15))
            .gravity_scale(0.0)
            .lock_rotations()
            // Stands on its legs: free only forward/back (x), as a partner leaning in.
            .enabled_translations(true, false, false)
            .linear_damping(2.0)
            .build(),
    );
    let col = ColliderBuilder::cuboid(0.125, 0.18, 0.25)
        .mass(30.0)
        .friction(0.8)
        .collision_groups(sim::conventions::partner_groups())
        .build();
    w.physics
        .colliders
        .insert_with_parent(col, body, &mut w.physics.bodies);
    // Close past the body: the embrace with the elbows bent further.
    let mut left = robots::EMBRACE_LEFT;
    left[3] = -1.8;
    let right = mirror_arm_q(&left);
    let mut t = model.rest_q();
    for i in 0..7 {
        t[model.arm_dofs(Side::Left)[i]] = left[i];
        t[model.arm_dofs(Side::Right)[i]] = right[i];
    }
    w.set_dof_targets(&t).unwrap();
    let mut mean = vec![0.0; model.sensors().len()];
    let mut foam = 0.0;
    let steps = 240 * 3;
    for k in 0..steps {
        w.step();
        if k >= steps - 120 {
            for (m, f) in mean.iter_mut().zip(w.pad_forces_n()) {
                *m += f / 120.0;
            }
            foam += w.foam_force_n() / 120.0;
            if k == steps - 1 {
                for (l, f) in w.foam_force_by_link_n().iter().enumerate() {
                    if *f > 0.1 {
                        println!("foam {} {f:.2} N", model.links()[l].name);
                    }
                }
            }
        }
    }
    (mean, foam)
}

#[test]
fn embrace_squeeze_lands_on_pads_at_hug_level() {
    let model = RobotModel::builtin().unwrap();
    let (f, foam) = squeeze(&model, 0.25);
    let total: f64 = f.iter().sum();
    for (i, s) in model.sensors().iter().enumerate() {
        if f[i] > 0.5 {
            println!("{:<26} {:7.2} N", s.name, f[i]);
        }
    }
    println!("pads {total:.1} N, foam {foam:.1} N");
    let arm: f64 = Channel::ALL
        .iter()
        .flat_map(|c| model.channel_sensors(*c))
        .map(|i| f[i])
        .sum();
    assert!(arm > 20.0, "arms barely press: {arm} N");
    assert!(foam < 0.1 * total, "{foam} N of {total} N on unsensed foam");
    let max = f.iter().cloned().fold(0.0, f64::max);
    assert!((10.0..=150.0).contains(&max), "loaded pad reads {max} N");
}
