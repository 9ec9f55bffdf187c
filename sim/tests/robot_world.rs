//! Physics oracles of the robot world: holding a pose, m·g on a pad, no contact → no force,
//! harder motors → larger force.

use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rapier3d::prelude::*;
use robots::{RobotModel, Side, mirror_arm_q};
use sim::convert::iso_to_rapier;
use sim::robot::{RobotWorld, SimConfig};
use sim::sensor::{SensorConfig, SensorModel};

fn embrace_q(model: &RobotModel) -> Vec<f64> {
    let mut q = model.rest_q();
    let right = mirror_arm_q(&robots::EMBRACE_LEFT);
    for i in 0..7 {
        q[model.arm_dofs(Side::Left)[i]] = robots::EMBRACE_LEFT[i];
        q[model.arm_dofs(Side::Right)[i]] = right[i];
    }
    q
}

#[test]
fn holds_rest_pose_without_contact_and_reads_nothing() {
    let model = RobotModel::builtin().unwrap();
    let mut w = RobotWorld::new(&model, &SimConfig::default()).unwrap();
    let rest = model.rest_q();
    let mut max_force: f64 = 0.0;
    for _ in 0..240 {
        w.step();
        max_force = w.pad_forces_n().iter().fold(max_force, |a, f| a.max(*f));
    }
    let q = w.q();
    for d in 0..model.dof() {
        assert!(
            (q[d] - rest[d]).abs() < 1e-3,
            "dof {d}: {} vs {}",
            q[d],
            rest[d]
        );
    }
    assert_eq!(max_force, 0.0, "a pad read force without any contact");
    // Simulated link poses agree with the model's FK.
    let fk = model.link_poses(&q).unwrap();
    for (i, (a, b)) in w.link_poses().iter().zip(&fk).enumerate() {
        assert!(
            (a.translation.vector - b.translation.vector).norm() < 1e-3,
            "{}: {} vs {}",
            model.links()[i].name,
            a.translation.vector,
            b.translation.vector
        );
    }
    assert!((w.time_s() - 1.0).abs() < 1e-9);
}

/// Box of mass m placed on an upward-facing hand pad (embrace pose). Oracle: the pad's
/// normal force is m·g·(n·z) — the pad normal's vertical share — within 2 %, both from
/// the solver (mean over 0.5 s) and after the foam lag (before quantisation).
#[test]
fn mass_resting_on_a_pad_reads_m_g() {
    let model = RobotModel::builtin().unwrap();
    let q = embrace_q(&model);
    let idx = model
        .sensors()
        .iter()
        .position(|s| s.name == "left_hand_1")
        .unwrap();
    for m in [0.5, 2.0] {
        // Full Panda torques so the wrist (12 N·m) holds the load still: the oracle
        // needs static equilibrium.
        let cfg = SimConfig {
            torque_scale: 1.0,
            ..SimConfig::default()
        };
        let mut w = RobotWorld::with_q(&model, &cfg, &q).unwrap();
        let pose = model.sensor_poses(&q).unwrap()[idx];
        let pad = &model.sensors()[idx];
        let mut iso = pose;
        iso.translation.vector =
            (pose * nalgebra::Point3::new(0.0, 0.0, pad.half_extents.z + 0.02 + 0.001)).coords;
        let body = w.physics.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(iso_to_rapier(&iso))
                .build(),
        );
        let col = ColliderBuilder::cuboid(0.04, 0.04, 0.02)
            .mass(m as f32)
            .friction(0.8)
            .collision_groups(sim::conventions::prop_groups())
            .build();
        w.physics
            .colliders
            .insert_with_parent(col, body, &mut w.physics.bodies);
        let mut sensors = SensorModel::new(&model, &SensorConfig::default()).unwrap();
        let mut solver = Vec::new();
        let mut lagged = Vec::new();
        for k in 0..360 {
            w.step();
            if (k + 1) % 8 == 0 {
                let mean = w.take_mean_pad_forces();
                let r = sensors.update(&mean, &w.q()).unwrap();
                if k >= 240 {
                    solver.push(mean[idx]);
                    lagged.push(r[idx]);
                }
            }
        }
        let pose_now = model.sensor_poses(&w.q()).unwrap()[idx];
        let nz = (pose_now.rotation * Vector3::z()).z;
        let want = m * 9.81 * nz;
        let avg = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let (fs, fl) = (avg(&solver), avg(&lagged));
        println!(
            "m = {m} kg: solver {fs:.3} N, lagged {fl:.3} N, m·g·n_z {:.3} N",
            m * 9.81 * nz
        );
        assert!(nz > 0.95, "pad not facing up: n_z = {nz}");
        let qd_max = w.qd().iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(qd_max < 1e-2, "arm still moving: {qd_max} rad/s");
        assert!(
            (fs - want).abs() < 0.02 * want,
            "m = {m}: solver {fs} N vs m·g·n_z {want} N"
        );
        // The lagged reading adds the wrist's documented self-deformation term.
        let extra = sensors.self_deformation_n(&w.q()).unwrap()[idx];
        assert!(
            (fl - extra - want).abs() < 0.02 * want,
            "m = {m}: lagged {fl} N − {extra} N vs {want} N"
        );
        assert!(
            w.foam_force_n() < 1e-6,
            "load leaked to the foam: {} N",
            w.foam_force_n()
        );
    }
}

/// No contact: the raw readings stay at the noise floor (noise 0.15 N = 0.5 count sd).
#[test]
fn no_contact_reads_only_the_noise_floor() {
    let model = RobotModel::builtin().unwrap();
    let mut w = RobotWorld::new(&model, &SimConfig::default()).unwrap();
    let mut sensors = SensorModel::new(&model, &SensorConfig::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut max_raw = 0;
    for _ in 0..30 {
        for _ in 0..8 {
            w.step();
        }
        let f = w.take_mean_pad_forces();
        assert!(f.iter().all(|v| *v == 0.0));
        let raw = sensors.read(&f, &w.q(), &mut rng).unwrap();
        max_raw = max_raw.max(*raw.iter().max().unwrap());
    }
    assert!(max_raw <= 2, "noise floor reached {max_raw} counts");
}

/// The left arm swings forward (j1) into a fixed block in front of a forearm pad.
/// More motor torque → more force on the arm's pads, strictly increasing.
#[test]
fn force_rises_with_motor_torque() {
    let model = RobotModel::builtin().unwrap();
    let rest = model.rest_q();
    let idx = model
        .sensors()
        .iter()
        .position(|s| s.name == "left_forearm_distal_3")
        .unwrap();
    let pose = model.sensor_poses(&rest).unwrap()[idx];
    let pad = &model.sensors()[idx];
    let n = pose.rotation * Vector3::z();
    assert!(n.x > 0.9, "pad should face forward, n = {n}");
    let mut forces = Vec::new();
    for scale in [0.05, 0.1, 0.2, 0.4] {
        let cfg = SimConfig {
            torque_scale: scale,
            ..SimConfig::default()
        };
        let mut w = RobotWorld::new(&model, &cfg).unwrap();
        let mut iso = pose;
        iso.translation.vector =
            (pose * nalgebra::Point3::new(0.0, 0.0, pad.half_extents.z + 0.002 + 0.05)).coords;
        let block = w
            .physics
            .bodies
            .insert(RigidBodyBuilder::fixed().pose(iso_to_rapier(&iso)).build());
        let col = ColliderBuilder::cuboid(0.15, 0.15, 0.05)
            .collision_groups(sim::conventions::prop_groups())
            .build();
        w.physics
            .colliders
            .insert_with_parent(col, block, &mut w.physics.bodies);
        let mut t = rest.clone();
        t[model.arm_dofs(Side::Left)[0]] -= 0.6; // swing forward, well past the block
        w.set_dof_targets(&t).unwrap();
        let left: Vec<usize> = (0..model.sensors().len())
            .filter(|i| {
                model.sensors()[*i]
                    .channel
                    .is_some_and(|c| c.side == Side::Left)
            })
            .collect();
        let mut sum = 0.0;
        for k in 0..360 {
            w.step();
            if k >= 240 {
                let f = w.pad_forces_n();
                sum += left.iter().map(|i| f[*i]).sum::<f64>();
            }
        }
        forces.push(sum / 120.0);
        println!(
            "torque_scale {scale}: left-arm pad force {:.2} N",
            sum / 120.0
        );
    }
    for p in forces.windows(2) {
        assert!(
            p[1] > p[0] * 1.3,
            "force did not rise with torque: {forces:?}"
        );
    }
    assert!(forces[0] > 1.0, "no pressing force at all: {forces:?}");
}

/// A kinematic body pushed into a torso pad cannot be solved against the fixed torso:
/// it reads 0 N and is reported by `unsolved_pad_contacts`; a dynamic body pushed the
/// same way reads its push force and is not reported.
#[test]
fn unsolvable_torso_contacts_are_reported_not_silent() {
    let model = RobotModel::builtin().unwrap();
    let idx = model
        .sensors()
        .iter()
        .position(|s| s.name == "chest_centre_2")
        .unwrap();
    let pose = model.sensor_poses(&model.rest_q()).unwrap()[idx];
    let pad = &model.sensors()[idx];
    for kinematic in [true, false] {
        let mut w = RobotWorld::new(&model, &SimConfig::default()).unwrap();
        let mut iso = pose;
        // Kinematic: 2 mm into the pad. Dynamic: resting on the face, pushed with 10 N.
        let depth = if kinematic { -0.002 } else { 0.0005 };
        iso.translation.vector =
            (pose * nalgebra::Point3::new(0.0, 0.0, pad.half_extents.z + 0.01 + depth)).coords;
        let builder = if kinematic {
            RigidBodyBuilder::kinematic_position_based()
        } else {
            RigidBodyBuilder::dynamic()
                .gravity_scale(0.0)
                .lock_rotations()
        };
        let body = w
            .physics
            .bodies
            .insert(builder.pose(iso_to_rapier(&iso)).build());
        let col = ColliderBuilder::cuboid(0.03, 0.03, 0.01)
            .mass(0.2)
            .collision_groups(sim::conventions::prop_groups())
            .build();
        w.physics
            .colliders
            .insert_with_parent(col, body, &mut w.physics.bodies);
        if !kinematic && let Some(rb) = w.physics.bodies.get_mut(body) {
            let n = pose.rotation * Vector3::z();
            rb.add_force(sim::convert::vec_to_rapier(&(-n * 10.0)), true);
        }
        let mut f = 0.0;
        for k in 0..120 {
            w.step();
            if k >= 60 {
                f += w.pad_forces_n()[idx] / 60.0;
            }
        }
        let unsolved = w.unsolved_pad_contacts();
        if kinematic {
            assert_eq!(f, 0.0);
            assert!(
                unsolved.iter().any(|(i, _)| *i == idx),
                "kinematic contact not reported: {unsolved:?}"
            );
        } else {
            assert!((f - 10.0).abs() < 0.2, "dynamic push read {f} N");
            assert!(unsolved.is_empty(), "{unsolved:?}");
        }
    }
}

/// Two identical runs (arms swinging into a block) give bit-identical joint angles and
/// pad forces: the world is reproducible (rapier's enhanced-determinism feature).
#[test]
fn identical_runs_are_bit_identical() {
    let model = RobotModel::builtin().unwrap();
    let run = || {
        let mut w = RobotWorld::new(&model, &SimConfig::default()).unwrap();
        let block = w.physics.bodies.insert(
            RigidBodyBuilder::fixed()
                .translation(Vec3::new(0.45, 0.55, 0.75))
                .build(),
        );
        let col = ColliderBuilder::cuboid(0.05, 0.2, 0.3)
            .collision_groups(sim::conventions::prop_groups())
            .build();
        w.physics
            .colliders
            .insert_with_parent(col, block, &mut w.physics.bodies);
        let mut t = [0.0; 12];
        for (k, d) in model.commanded_dofs().iter().enumerate() {
            t[k] = model.rest_q()[*d] - if k == 0 { 0.8 } else { 0.0 };
        }
        w.set_targets(&t).unwrap();
        let mut trace = Vec::new();
        for _ in 0..120 {
            w.step();
            trace.extend(w.q());
            trace.extend(w.pad_forces_n());
        }
        trace
    };
    let (a, b) = (run(), run());
    // Not vacuous: the arm does hit the block.
    let max_force = a
        .chunks(75)
        .map(|c| c[14..].iter().sum::<f64>())
        .fold(0.0, f64::max);
    assert!(
        max_force > 1.0,
        "no contact in the determinism run: {max_force}"
    );
    assert_eq!(
        a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        b.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
}

/// Two equal boxes rest on the two hands' upward pads; only the left one is attributed.
/// Oracle: the attributed share is the whole force on the left pad and nothing on the
/// right, and the split reading gives the whole readings exactly as `read` does (same
/// draws), while the reading without the attributed share drops the left box's load.
#[test]
fn attributed_colliders_are_split_from_the_pad_forces() {
    let model = RobotModel::builtin().unwrap();
    let q = embrace_q(&model);
    let cfg = SimConfig {
        torque_scale: 1.0,
        ..SimConfig::default()
    };
    let mut w = RobotWorld::with_q(&model, &cfg, &q).unwrap();
    let poses = model.sensor_poses(&q).unwrap();
    let mut boxes = Vec::new();
    let mut pads = Vec::new();
    // Each hand's most upward-facing pad.
    for side in ["left_hand", "right_hand"] {
        let up = |i: usize| (poses[i].rotation * Vector3::z()).z;
        let idx = (0..61)
            .filter(|&i| model.sensors()[i].name.starts_with(side))
            .max_by(|&a, &b| up(a).total_cmp(&up(b)))
            .unwrap();
        let pad = &model.sensors()[idx];
        let mut iso = poses[idx];
        iso.translation.vector = (poses[idx]
            * nalgebra::Point3::new(0.0, 0.0, pad.half_extents.z + 0.02 + 0.001))
        .coords;
        let body = w.physics.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(iso_to_rapier(&iso))
                .build(),
        );
        let col = ColliderBuilder::cuboid(0.04, 0.04, 0.02)
            .mass(1.0)
            .friction(0.8)
            .collision_groups(sim::conventions::prop_groups())
            .build();
        boxes.push(
            w.physics
                .colliders
                .insert_with_parent(col, body, &mut w.physics.bodies),
        );
        pads.push(idx);
    }
    w.set_attributed_colliders(vec![boxes[0]]);
    let mut split = SensorModel::new(&model, &SensorConfig::default()).unwrap();
    let mut plain = split.clone();
    let (mut rng_a, mut rng_b) = (ChaCha8Rng::seed_from_u64(3), ChaCha8Rng::seed_from_u64(3));
    let (mut whole, mut rest) = ([0u8; 61], [0u8; 61]);
    let (mut total, mut apart) = ([0.0; 61], [0.0; 61]);
    for k in 0..360 {
        w.step();
        if (k + 1) % 8 == 0 {
            (total, apart) = w.take_mean_pad_forces_split();
            let q_now = w.q();
            (whole, rest) = split
                .read_split(&total, &apart, &q_now, &mut rng_a)
                .unwrap();
            assert_eq!(whole, plain.read(&total, &q_now, &mut rng_b).unwrap());
        }
    }
    let (l, r) = (pads[0], pads[1]);
    println!(
        "left pad {:.3} N (attributed {:.3}), right pad {:.3} N (attributed {:.3}); raw whole {} / {}, without {} / {}",
        total[l], apart[l], total[r], apart[r], whole[l], whole[r], rest[l], rest[r]
    );
    assert!(
        total[l] > 5.0 && total[r] > 5.0,
        "boxes not resting on the pads"
    );
    assert_eq!(apart[l], total[l]);
    assert_eq!(apart[r], 0.0);
    assert!(apart.iter().enumerate().all(|(i, a)| i == l || *a == 0.0));
    assert_eq!(rest[r], whole[r]);
    assert!(whole[l] >= 20, "left box reads {}", whole[l]);
    // What remains on the left pad is the wrist's self-deformation and noise only.
    let extra = split.self_deformation_n(&w.q()).unwrap()[l] / 0.3;
    assert!(
        (f64::from(rest[l]) - extra).abs() <= 2.0,
        "left pad without the box {} raw vs self-deformation {extra:.1}",
        rest[l]
    );
    for i in 0..61 {
        assert!(rest[i] <= whole[i], "sensor {i}");
    }
}

/// A hand meeting a broad surface end-on (fingertips on a partner's back) loads its
/// pads, not the bare foam of its end cap: the hand's pad prism reaches past the tip.
/// A 0.4 m square plate (2 kg, no gravity) is sent along the hand's axis onto its tip,
/// square to the axis and tilted 25°. Oracle: over the impact, the hand pads carry at
/// least 90 % of the force on the hand (pads + foam), and some of it.
#[test]
fn hand_met_end_on_reads_on_its_pads() {
    let model = RobotModel::builtin().unwrap();
    // Left arm in the embrace, right arm at rest (out of the plate's way).
    let mut q = model.rest_q();
    for i in 0..7 {
        q[model.arm_dofs(Side::Left)[i]] = robots::EMBRACE_LEFT[i];
    }
    let hand_link = model
        .links()
        .iter()
        .position(|l| l.name == "left_link7")
        .unwrap();
    let hand_pads = model.channel_sensors(robots::Channel::ALL[0]);
    for tilt_deg in [0.0f64, 25.0] {
        let cfg = SimConfig {
            torque_scale: 1.0,
            ..SimConfig::default()
        };
        let mut w = RobotWorld::with_q(&model, &cfg, &q).unwrap();
        let link = w.link_poses()[hand_link];
        let axis = link.rotation * Vector3::z();
        let side = link.rotation * Vector3::x();
        // Foam tip: capsule end (z 0.25) plus its 8 cm radius.
        let tip = link * nalgebra::Point3::new(0.0, 0.0, 0.33);
        let normal = nalgebra::UnitQuaternion::from_axis_angle(
            &nalgebra::Unit::new_normalize(side),
            tilt_deg.to_radians(),
        ) * axis;
        // Plate face 3 cm beyond the tip, facing the hand.
        let rot = nalgebra::UnitQuaternion::rotation_between(&Vector3::z(), &normal).unwrap();
        let centre = tip.coords + axis * 0.03 + normal * 0.01;
        let iso = nalgebra::Isometry3::from_parts(centre.into(), rot);
        let speed = 0.2;
        let body = w.physics.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(iso_to_rapier(&iso))
                .linvel(Vec3::new(
                    (-axis.x * speed) as f32,
                    (-axis.y * speed) as f32,
                    (-axis.z * speed) as f32,
                ))
                .gravity_scale(0.0)
                .build(),
        );
        let col = ColliderBuilder::cuboid(0.2, 0.2, 0.01)
            .mass(2.0)
            .collision_groups(sim::conventions::prop_groups())
            .build();
        w.physics
            .colliders
            .insert_with_parent(col, body, &mut w.physics.bodies);
        let (mut pads_n, mut foam_n) = (0.0, 0.0);
        for _ in 0..240 {
            w.step();
            let f = w.pad_forces_n();
            pads_n += hand_pads.iter().map(|&i| f[i]).sum::<f64>();
            foam_n += w.foam_force_by_link_n()[hand_link];
        }
        let share = pads_n / (pads_n + foam_n).max(1e-12);
        println!(
            "tilt {tilt_deg}°: hand pads {pads_n:.1} N·steps, hand foam {foam_n:.1} N·steps, pad share {share:.3}"
        );
        assert!(
            pads_n > 0.0,
            "tilt {tilt_deg}°: the plate never met the hand pads"
        );
        assert!(
            share >= 0.9,
            "tilt {tilt_deg}°: the end cap's foam took {foam_n:.1} of {:.1} N·steps",
            pads_n + foam_n
        );
    }
}
