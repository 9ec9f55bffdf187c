//! The built-in robot: structure, limits, rest pose, geometry of the embrace.

use robots::{Channel, GROUP_COUNT, RobotModel, SENSOR_COUNT, Shape, Side, mirror_arm_q};

#[test]
fn builtin_has_61_sensors_14_groups_14_dof() {
    let m = RobotModel::builtin().unwrap();
    assert_eq!(m.sensors().len(), SENSOR_COUNT);
    assert_eq!(m.groups().len(), GROUP_COUNT);
    assert_eq!(m.dof(), 14);
    assert_eq!(m.links()[m.root()].name, "torso");
    let count = |pred: &dyn Fn(&str) -> bool| {
        m.sensors()
            .iter()
            .filter(|s| pred(&m.groups()[s.group]))
            .count()
    };
    assert_eq!(count(&|g| g.starts_with("chest")), 12);
    assert_eq!(count(&|g| g.starts_with("back")), 15);
    for side in Side::ALL {
        let n = |part: robots::ArmPart| m.channel_sensors(Channel { side, part }).len();
        assert_eq!(n(robots::ArmPart::Hand), 4);
        assert_eq!(n(robots::ArmPart::ForearmDistal), 4);
        assert_eq!(n(robots::ArmPart::ForearmProximal), 4);
        assert_eq!(n(robots::ArmPart::UpperArm), 5);
    }
}

#[test]
fn limits_are_pandas_and_rest_is_inside() {
    let m = RobotModel::builtin().unwrap();
    let l = m.limits(m.arm_dofs(Side::Right)[3]);
    assert_eq!(
        (l.lower, l.upper, l.velocity, l.effort),
        (-3.0718, -0.0698, 2.175, 87.0)
    );
    let l = m.limits(m.arm_dofs(Side::Left)[6]);
    assert_eq!(
        (l.lower, l.upper, l.velocity, l.effort),
        (-2.8973, 2.8973, 2.61, 12.0)
    );
    let q = m.rest_q();
    for (d, v) in q.iter().enumerate() {
        let l = m.limits(d);
        assert!(l.lower < *v && *v < l.upper, "dof {d} = {v}");
    }
    assert_eq!(m.commanded_dofs(), [0, 1, 2, 3, 4, 5, 7, 8, 9, 10, 11, 12]);
}

#[test]
fn arms_mirror_each_other() {
    let m = RobotModel::builtin().unwrap();
    let mut q = m.rest_q();
    let left = [-1.2, 1.3, 0.4, -1.4, 0.2, 2.3, -0.5];
    let right = mirror_arm_q(&left);
    for i in 0..7 {
        q[m.arm_dofs(Side::Left)[i]] = left[i];
        q[m.arm_dofs(Side::Right)[i]] = right[i];
    }
    let poses = m.sensor_poses(&q).unwrap();
    for (i, s) in m.sensors().iter().enumerate() {
        let Some(ch) = s.channel else { continue };
        if ch.side != Side::Left {
            continue;
        }
        // Some pad of the mirrored group sits at the mirror image (face order may differ).
        let a = poses[i].translation.vector;
        let twin = m
            .channel_sensors(Channel {
                side: Side::Right,
                part: ch.part,
            })
            .into_iter()
            .any(|j| {
                let b = poses[j].translation.vector;
                (a.x - b.x).abs() < 1e-9 && (a.y + b.y).abs() < 1e-9 && (a.z - b.z).abs() < 1e-9
            });
        assert!(twin, "{} has no mirror twin", s.name);
    }
}

/// Rest pose: hands below the shoulders and in front of the torso front face.
/// Closed embrace ([`robots::EMBRACE_LEFT`], right mirrored): the forearms
/// and hands close in front of the chest with room for a 0.25–0.45 m deep torso.
#[test]
fn rest_hangs_forward_and_embrace_encircles_a_torso() {
    let m = RobotModel::builtin().unwrap();
    let hand_centres = |q: &[f64]| {
        let p = m.sensor_poses(q).unwrap();
        let idx = m.channel_sensors(Channel {
            side: Side::Left,
            part: robots::ArmPart::Hand,
        });
        idx.iter()
            .map(|i| p[*i].translation.vector)
            .sum::<nalgebra::Vector3<f64>>()
            / idx.len() as f64
    };
    let rest = hand_centres(&m.rest_q());
    assert!(rest.z < 0.9 && rest.x > 0.2, "rest hand at {rest}");

    let mut q = m.rest_q();
    let left = robots::EMBRACE_LEFT;
    let right = mirror_arm_q(&left);
    for i in 0..7 {
        q[m.arm_dofs(Side::Left)[i]] = left[i];
        q[m.arm_dofs(Side::Right)[i]] = right[i];
    }
    let hand = hand_centres(&q);
    // Hand near the midline, far enough forward for a deep torso behind which it closes.
    assert!(
        hand.y.abs() < 0.2 && hand.x > 0.15 + 0.45 + 0.08,
        "embrace hand at {hand}"
    );
    // Distal forearm pads at shoulder height, their faces at least 0.25 m (the shallowest
    // torso) in front of the chest; the hands close beyond the deepest (0.45 m).
    let p = m.sensor_poses(&q).unwrap();
    for i in m.channel_sensors(Channel {
        side: Side::Left,
        part: robots::ArmPart::ForearmDistal,
    }) {
        let t = p[i].translation.vector;
        assert!(
            t.x - 0.11 > 0.15 + 0.25 && (t.z - 1.2).abs() < 0.15,
            "forearm pad {} at {t}",
            m.sensors()[i].name
        );
    }
}

/// Every padded arm stretch is circumscribed by its pads: points on the capsule's
/// cylinder surface lie inside the pad prism (so contacts meet a pad first).
#[test]
fn arm_pads_enclose_their_capsules() {
    let m = RobotModel::builtin().unwrap();
    for ch in Channel::ALL {
        let idx = m.channel_sensors(ch);
        let link = &m.links()[m.sensors()[idx[0]].link];
        let Some(Shape::Capsule { radius, .. }) = link.collisions.first().map(|c| c.shape) else {
            panic!("{} has no capsule", link.name)
        };
        let (z0, z1) = idx
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &i| {
                let s = &m.sensors()[i];
                (
                    a.min(s.pose.translation.z - s.half_extents.y),
                    b.max(s.pose.translation.z + s.half_extents.y),
                )
            });
        for k in 0..72 {
            let phi = k as f64 * 5f64.to_radians();
            for z in [z0 + 1e-3, (z0 + z1) / 2.0, z1 - 1e-3] {
                let p = nalgebra::Point3::new(radius * phi.cos(), radius * phi.sin(), z);
                let covered = idx.iter().any(|&i| {
                    let s = &m.sensors()[i];
                    let local = s.pose.inverse() * p;
                    // Under the pad's outer face and within its footprint.
                    local.z <= s.half_extents.z
                        && local.x.abs() <= s.half_extents.x + 1e-9
                        && local.y.abs() <= s.half_extents.y + 1e-9
                });
                assert!(
                    covered,
                    "{}: surface point at φ = {phi:.2}, z = {z:.3} not under a pad",
                    ch.name()
                );
            }
        }
    }
}

#[test]
fn the_fingerprint_follows_the_description_text() {
    let a = RobotModel::builtin().unwrap();
    let b = RobotModel::from_strs(
        robots::model::BUILTIN_URDF,
        "u",
        robots::model::BUILTIN_MANIFEST,
        "m",
    )
    .unwrap();
    assert_eq!(a.fingerprint(), b.fingerprint(), "names play no part");
    assert_eq!(a.fingerprint().len(), 16);
    // One pad moved by 0.1 mm.
    let moved = robots::model::BUILTIN_MANIFEST.replacen(
        "xyz = [0.078000000, 0.000000000, 0.205000000]",
        "xyz = [0.078000000, 0.000000000, 0.205100000]",
        1,
    );
    assert_ne!(moved, robots::model::BUILTIN_MANIFEST);
    let c = RobotModel::from_strs(robots::model::BUILTIN_URDF, "u", &moved, "m").unwrap();
    assert_ne!(a.fingerprint(), c.fingerprint());
}
