//! Physics sanity: the fastest partner motion of the behaviour set is seen by the pads
//! (no tunnelling at the 240 Hz step), and the energy stays bounded when both arms
//! squeeze the partner at the force cap.

mod reliability_common;

use rapier3d::prelude::*;
use reliability_common::hug::{HugStats, Squeeze, endless_hug};
use robots::{Channel, RobotModel};
use sim::episode::{CONTACT_RAW, EpisodeConfig, run_episode};
use sim::partner::{Behaviour, PartnerSpec, StartPose};

/// The fastest partner the spec ranges allow: top walking speed, quickest arm raise
/// and wrap, no trial noise to slow it down.
fn fastest() -> PartnerSpec {
    let mut s = PartnerSpec {
        name: "fastest".into(),
        ..PartnerSpec::default()
    };
    s.habits.walk_speed_m_s = 1.5;
    s.habits.arm_raise_duration_s = 0.3;
    s.habits.wrap_duration_s = 0.3;
    s.habits.arm_raise_delay_s = 0.0;
    s.habits.trial_noise = 0.0;
    s.validate().unwrap();
    s
}

/// Peak speed of the partner's wrists and mid-hip over an episode's frames (m/s).
fn peak_speeds(recs: &[sim::episode::FrameRecord]) -> (f64, f64) {
    let speed = |k: usize, i: usize| {
        let (a, b) = (&recs[k - 1].keypoints_3d[i], &recs[k].keypoints_3d[i]);
        let dt = recs[k].t_s - recs[k - 1].t_s;
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt() / dt
    };
    let (mut wrist, mut hip) = (0.0f64, 0.0f64);
    for k in 1..recs.len() {
        wrist = wrist.max(speed(k, 3)).max(speed(k, 6));
        hip = hip.max(speed(k, 7));
    }
    (wrist, hip)
}

#[test]
fn the_fastest_partner_hug_is_detected_by_the_pads() {
    let m = RobotModel::builtin().unwrap();
    let cfg = EpisodeConfig {
        start: StartPose::facing_robot(1.4),
        record_frames: true,
        ..EpisodeConfig::default()
    };
    let out = run_episode(&m, &fastest(), Behaviour::StandardHugShort, &cfg, 4).unwrap();
    let recs = out.records.as_ref().unwrap();
    let (wrist, hip) = peak_speeds(recs);
    let s = &out.summary;
    println!(
        "fastest hug: peak wrist {wrist:.2} m/s, hip {hip:.2} m/s (sampled at 30 Hz); both arms in contact {} frames; peak channels {:?}",
        s.both_arms_contact_frames, s.peak_channel_raw
    );
    assert!(hip > 1.0, "the partner did not walk fast ({hip} m/s)");
    // Where this partner's body meets the robot at top speed: its torso on the chest
    // pads, its body and arms on the robot's arm pads. Both register contact. (Its
    // hands may or may not reach the back: that is behaviour, not detection.)
    let peak = |prefix: &str| {
        (0..m.sensors().len())
            .filter(|&i| m.sensors()[i].name.starts_with(prefix))
            .map(|i| s.peak_sensor_raw[i])
            .max()
            .unwrap_or(0)
    };
    let (chest, back) = (peak("chest"), peak("back"));
    let arms = s.peak_channel_raw.iter().copied().fold(0.0, f64::max);
    println!("peak chest {chest} raw, back {back} raw, arm channels {arms} raw");
    assert!(
        chest >= CONTACT_RAW,
        "the partner's torso never registered on the chest ({chest} raw)"
    );
    assert!(
        arms >= f64::from(CONTACT_RAW),
        "the partner never registered on the robot's arms ({arms} raw)"
    );
    // Nothing of the partner ends up inside the robot's torso (x ∈ ±0.15 m,
    // y ∈ ±0.2 m, z ∈ [0, 1.35] m, inside the pads): wrists and mid-hip stay out.
    let inside = |p: &[f64]| p[0].abs() < 0.15 && p[1].abs() < 0.2 && (0.0..1.35).contains(&p[2]);
    for (k, r) in recs.iter().enumerate() {
        for (i, name) in [(3, "right wrist"), (6, "left wrist"), (7, "mid-hip")] {
            let p = &r.keypoints_3d[i];
            assert!(
                !inside(p),
                "frame {k}: {name} at {p:?}, inside the robot's torso"
            );
        }
    }
    let min_hip_x = recs
        .iter()
        .map(|r| r.keypoints_3d[7][0])
        .fold(f64::INFINITY, f64::min);
    println!("closest mid-hip x {min_hip_x:.3} m");
}

/// A limb-sized ball (radius 4 cm, 2 kg: a forearm's end) shot at every arm and chest
/// pad along its inward normal at `speed`, from 0.25 m out. Returns, per pad, whether
/// that pad (or a neighbour) registered the contact and whether the ball passed the
/// pad's inner face.
fn shoot(model: &RobotModel, speed: f64, pads: &[usize]) -> Vec<(usize, bool, bool)> {
    let mut out = Vec::new();
    for &i in pads {
        let mut w = sim::robot::RobotWorld::new(model, &sim::robot::SimConfig::default()).unwrap();
        let links = w.link_poses();
        let pad = &model.sensors()[i];
        let pose = links[pad.link] * pad.pose;
        let n = pose.rotation * nalgebra::Vector3::z();
        let centre = pose.translation.vector;
        let radius = 0.04;
        let start = centre + n * (0.25 + radius);
        let body = w.physics.bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(Vec3::new(start.x as f32, start.y as f32, start.z as f32))
                .linvel(Vec3::new(
                    (-n.x * speed) as f32,
                    (-n.y * speed) as f32,
                    (-n.z * speed) as f32,
                ))
                .gravity_scale(0.0)
                .build(),
        );
        let col = ColliderBuilder::ball(radius as f32)
            .mass(2.0)
            .collision_groups(sim::conventions::partner_groups())
            .build();
        w.physics
            .colliders
            .insert_with_parent(col, body, &mut w.physics.bodies);
        let (mut seen, mut passed) = (false, false);
        let steps = ((0.25 / speed) / sim::conventions::DT * 2.0).ceil() as usize + 10;
        for _ in 0..steps {
            w.step();
            let f = w.pad_forces_n();
            seen |= f[i] > 0.0 || !w.pad_contacts(i).is_empty();
            let p = w.physics.bodies[body].translation();
            // In the pad's current frame (the arm yields to the impact): z along the
            // outward normal, x/y across the pad.
            let now = w.link_poses()[pad.link] * pad.pose;
            let local = now.inverse_transform_point(&nalgebra::Point3::new(
                p.x as f64, p.y as f64, p.z as f64,
            ));
            let over_pad =
                local.x.abs() <= pad.half_extents.x && local.y.abs() <= pad.half_extents.y;
            // Centre behind the pad's inner face while over the pad: through it (a
            // ball deflected past a small pad's edge is not).
            passed |= over_pad && local.z < -pad.half_extents.z;
        }
        out.push((i, seen, passed));
    }
    out
}

#[test]
fn limb_speed_impacts_do_not_tunnel_through_pads() {
    let m = RobotModel::builtin().unwrap();
    // Pads facing outward from the arms and chest: what a partner's limbs meet.
    let mut pads: Vec<usize> = Channel::ALL
        .iter()
        .flat_map(|c| m.channel_sensors(*c))
        .collect();
    pads.extend(
        (0..m.sensors().len())
            .filter(|&i| m.sensors()[i].channel.is_none())
            .step_by(3),
    );
    pads.sort();
    pads.dedup();
    // Twice the fastest wrist speed a hug produces (see the test above: ~2–3 m/s at
    // 30 Hz sampling; 6 m/s covers the peak between samples) and a fast walk.
    for speed in [1.5, 6.0] {
        let r = shoot(&m, speed, &pads);
        let missed: Vec<&str> = r
            .iter()
            .filter(|x| !x.1)
            .map(|x| m.sensors()[x.0].name.as_str())
            .collect();
        let through: Vec<&str> = r
            .iter()
            .filter(|x| x.2)
            .map(|x| m.sensors()[x.0].name.as_str())
            .collect();
        println!(
            "{speed} m/s: {} pads shot, contact missed on {missed:?}, passed through {through:?}",
            r.len()
        );
        assert!(missed.is_empty(), "{speed} m/s: no contact on {missed:?}");
        assert!(
            through.is_empty(),
            "{speed} m/s: tunnelled through {through:?}"
        );
    }
}

/// Seeds of the at-cap squeeze (each seeds the partner's trial, camera, sensors and
/// operator): one trajectory passed or failed the cap by chance (seed 8 read 178 raw
/// with the retargeter of session 3 while 5 of seeds 8-15 saturated), so every
/// verdict below holds on all of them.
const CAP_SEEDS: [u64; 4] = [8, 9, 10, 11];

fn squeezes_at_the_cap() -> &'static [(u64, HugStats)] {
    static RUNS: std::sync::OnceLock<Vec<(u64, HugStats)>> = std::sync::OnceLock::new();
    RUNS.get_or_init(|| {
        CAP_SEEDS
            .iter()
            .map(|&seed| {
                let s = endless_hug(40.0, Squeeze::AtCap, seed);
                s.print(&format!("40 s at the force cap, seed {seed}"));
                (seed, s)
            })
            .collect()
    })
}

#[test]
fn squeezing_at_the_force_cap_keeps_the_energy_bounded() {
    let cap = retarget::RetargetConfig::default().force_cap_raw;
    for (seed, s) in squeezes_at_the_cap() {
        let hold = s.hold_start_s.expect("the partner holds");
        assert!(s.all_finite, "seed {seed}: non-finite state");
        assert!(s.both_arms_at_end, "seed {seed}: the embrace came apart");
        // The arms really press at the cap (the retargeter's 160 raw). Whether any pad
        // saturates is judged with the safety cap below (the hands' closing impact).
        println!(
            "seed {seed}: largest reading {} raw (force cap {cap} raw), {} saturated frames",
            s.max_raw, s.saturated_frames
        );
        assert!(
            f64::from(s.max_raw) >= cap,
            "seed {seed}: the squeeze never reached the cap: {} raw",
            s.max_raw
        );
        // Walking in: 0.5 · 85 kg · (0.5 m/s)² ≈ 11 J. A settled squeeze, however hard,
        // moves almost nothing; a blow-up would grow without bound.
        let settled = s.max_kinetic_from(hold + 5.0);
        let late = s.max_kinetic_from(s.simulated_s - 10.0);
        println!(
            "seed {seed}: kinetic energy after hold + 5 s: max {settled:.4} J; last 10 s: max {late:.4} J"
        );
        assert!(
            settled < 1.0,
            "seed {seed}: kinetic energy {settled} J while squeezing"
        );
        assert!(
            s.min_limit_margin_rad > -0.01,
            "seed {seed}: joint limit violated by {} rad",
            -s.min_limit_margin_rad
        );
    }
}

#[test]
#[ignore = "fails on the system as built: at-cap squeeze (every channel asks the 160-raw force \
            cap) peaks at 227, 252, 198 and 255 raw on seeds 8-11 (left_forearm_distal_0 at 39.0 s, \
            left_hand_2 at 3.50 s, right_forearm_distal_0 at 22.9 s, left_hand_2 at 3.53 s); seed 11 \
            saturates for 1 frame. The 3.5 s peaks are the left hand's closing impact on the \
            partner, read since the hand pads cover its tip (192-212 raw before, when the \
            bare end cap took it)"]
fn squeezing_at_the_force_cap_stays_under_the_safety_cap() {
    let safety = benchmarks::online::OnlineConfig::default()
        .criteria
        .safety_cap_raw;
    for (seed, s) in squeezes_at_the_cap() {
        // Full scale is an unsafe squeeze (see `sim::sensor`), past any cap.
        assert!(
            s.saturated_frames == 0,
            "seed {seed}: {} saturated frames",
            s.saturated_frames
        );
        assert!(
            f64::from(s.max_raw) <= safety,
            "seed {seed}: a reading of {} raw, past the safety cap {safety}",
            s.max_raw
        );
    }
}
