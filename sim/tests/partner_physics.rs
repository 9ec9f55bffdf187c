//! Partner physics against a fixed box robot: stops at contact, presses, squeezes
//! with a physical torque limit, feels and answers a robot's squeeze.

mod partner_common;

use partner_common::*;
use rapier3d::prelude::*;
use sim::conventions::{DT, robot_groups};
use sim::partner::*;

fn quiet(mut spec: PartnerSpec) -> PartnerSpec {
    spec.habits.trial_noise = 0.0;
    spec
}

/// Runs a partner in the box world until `until` (s) or until `stop` returns true,
/// calling `each` after every step.
fn run(
    world: &mut PhysicsWorld,
    p: &mut Partner,
    until: f64,
    mut each: impl FnMut(&PhysicsWorld, &Partner, &Observation, f64) -> bool,
) -> f64 {
    let mut t = 0.0;
    while t < until {
        let obs = tick(world, p, t);
        t += DT;
        if each(world, p, &obs, t) {
            break;
        }
    }
    t
}

#[test]
fn walks_to_the_box_stops_at_contact_and_presses_it() {
    let (mut w, box_c) = box_world();
    let spec = quiet(PartnerSpec::default());
    let trial = Trial {
        behaviour: Behaviour::StandardHugLong,
        seed: 1,
    };
    let mut p = Partner::spawn(&mut w, &spec, StartPose::standard(), &trial).expect("spawn");
    let box_front = BOX_HALF[0] as f64;
    let mut min_front = f64::INFINITY;
    let mut max_walked = f64::MIN;
    let mut hold: Vec<(f64, f64, f64, f64)> = Vec::new(); // (t, walked, torso N, min arm N)
    let mut pair_impulse = 0.0f64;
    let mut peak_torso = 0.0f64;
    run(&mut w, &mut p, 11.0, |w, p, obs, t| {
        peak_torso = peak_torso.max(obs.torso_force_n);
        let torso_c = p.body().colliders()[0].0;
        if let Some(pair) = w.contact_pair(torso_c, box_c) {
            pair_impulse = pair_impulse.max(pair.total_impulse_magnitude() as f64);
        }
        min_front = min_front.min(p.torso_front(w).x);
        max_walked = max_walked.max(p.body().walked_m(w));
        if p.phase() == Phase::Holding {
            hold.push((
                t,
                p.body().walked_m(w),
                obs.torso_force_n,
                obs.right_arm_force_n.min(obs.left_arm_force_n),
            ));
        }
        p.phase() == Phase::Releasing
    });
    let gt = *p.ground_truth();
    let contact = gt.contact_s.expect("contact");
    assert!(hold.len() > 240, "held only {} steps: {gt:?}", hold.len());
    // Stopped at the box: the chest front never went more than 2 cm into it, and the
    // pelvis never went further than the lean allowed past the contact point.
    assert!(
        min_front > box_front - 0.02,
        "chest front reached x = {min_front}"
    );
    let contact_walked = 2.0 - box_front - spec.body.chest_depth_m / 2.0;
    assert!(
        max_walked < contact_walked + 0.05,
        "walked {max_walked} m, contact at {contact_walked} m"
    );
    assert!(contact < hold[0].0);
    // Static at the end of the hold: the pelvis moves less than 5 mm in the last second.
    let t_end = hold[hold.len() - 1].0;
    let last: Vec<&(f64, f64, f64, f64)> = hold.iter().filter(|h| h.0 > t_end - 1.0).collect();
    let (lo, hi) = last
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), h| (a.min(h.1), b.max(h.1)));
    assert!(
        hi - lo < 0.005,
        "pelvis moved {} m in the last second of the hold",
        hi - lo
    );
    // It presses: a solver impulse on the torso–box pair at least as large as the lean,
    // and both arms squeezing at the end of the hold. (Whether the chest stays on the
    // box while the arms squeeze depends on the box: the upper arms of a partner
    // narrower than the box bear on its front edges.)
    assert!(
        pair_impulse > 0.0,
        "no solver impulse between torso and box"
    );
    assert!(
        peak_torso > spec.habits.chest_press_n,
        "peak torso force {peak_torso} N"
    );
    let arm = last.iter().map(|h| h.3).sum::<f64>() / last.len() as f64;
    assert!(arm > 5.0, "arm force {arm} N");
}

/// Mean contact force on the arms over the last second of a 2 s hold.
fn hold_arm_force(strength: f64) -> f64 {
    let (mut w, _) = box_world();
    let mut spec = quiet(PartnerSpec::default());
    spec.habits.squeeze_strength = strength;
    spec.habits.long_hold_s = 2.0;
    let trial = Trial {
        behaviour: Behaviour::StandardHugLong,
        seed: 1,
    };
    let mut p = Partner::spawn(&mut w, &spec, StartPose::facing_robot(1.2), &trial).expect("spawn");
    let mut forces = Vec::new();
    run(&mut w, &mut p, 10.0, |_, p, obs, t| {
        if let (Phase::Holding, Some(s0)) = (p.phase(), p.ground_truth().squeeze_start_s)
            && t > s0 + 1.0
        {
            forces.push(obs.right_arm_force_n + obs.left_arm_force_n);
        }
        p.phase() == Phase::Releasing
    });
    assert!(forces.len() > 100, "hold too short: {}", forces.len());
    forces.iter().sum::<f64>() / forces.len() as f64
}

#[test]
fn squeezes_harder_with_higher_strength() {
    let weak = hold_arm_force(0.2);
    let strong = hold_arm_force(0.6);
    println!("arm force over the hold: strength 0.2 → {weak:.1} N, 0.6 → {strong:.1} N");
    // The arms are blocked, so the force follows the torque limit (3× here).
    assert!(weak > 5.0, "weak squeeze {weak} N");
    assert!(strong > 2.0 * weak, "strong {strong} N vs weak {weak} N");
}

/// A dynamic ROBOT-group plate behind the partner's back, pushed forward with
/// `force_n`: a stand-in for the robot's arms squeezing.
fn add_back_plate(w: &mut PhysicsWorld, p: &Partner, force_n: f64) -> RigidBodyHandle {
    let torso = p.body().torso_pose(w);
    let g = p.body().geometry();
    let back_x = torso.translation.x + g.chest_front_m() + 0.03;
    let h = w.insert_body(
        RigidBodyBuilder::dynamic()
            .translation(Vec3::new(
                back_x as f32,
                0.0,
                (g.torso_centre_height_m) as f32,
            ))
            .gravity_scale(0.0)
            .locked_axes(
                LockedAxes::ROTATION_LOCKED
                    | LockedAxes::TRANSLATION_LOCKED_Y
                    | LockedAxes::TRANSLATION_LOCKED_Z,
            )
            .can_sleep(false),
    );
    w.insert_collider(
        ColliderBuilder::cuboid(0.02, 0.1, 0.1)
            .mass(2.0)
            .collision_groups(robot_groups()),
        Some(h),
    );
    if let Some(b) = w.bodies.get_mut(h) {
        b.add_force(Vec3::new(-force_n as f32, 0.0, 0.0), true);
    }
    h
}

/// Squeeze level and arm force at the end of a hold while a plate pushes the back.
fn answer_to_robot(gain: f64, plate_force_n: f64) -> (f64, f64, f64) {
    let (mut w, _) = box_world();
    let mut spec = quiet(PartnerSpec::default());
    spec.habits.response_gain = gain;
    spec.habits.squeeze_strength = 0.2;
    spec.habits.long_hold_s = 3.0;
    let trial = Trial {
        behaviour: Behaviour::StandardHugLong,
        seed: 1,
    };
    let mut p = Partner::spawn(&mut w, &spec, StartPose::facing_robot(1.2), &trial).expect("spawn");
    let mut t = 0.0;
    let mut plate = None;
    let (mut felt, mut arm, mut n, mut level) = (0.0, 0.0, 0, 0.0);
    while t < 12.0 && p.phase() != Phase::Releasing {
        let obs = tick(&mut w, &mut p, t);
        t += DT;
        if p.phase() == Phase::Holding && plate.is_none() {
            plate = Some(add_back_plate(&mut w, &p, plate_force_n));
        }
        if let Some(s0) = p.ground_truth().squeeze_start_s
            && t > s0 + 2.0
            && p.phase() == Phase::Holding
        {
            felt += obs.felt_squeeze_n;
            arm += obs.right_arm_force_n + obs.left_arm_force_n;
            n += 1;
            level = p.squeeze_level();
        }
    }
    assert!(n > 100, "hold too short ({n} samples)");
    (level, felt / n as f64, arm / n as f64)
}

#[test]
fn feels_the_robots_squeeze_and_answers_it() {
    let plate = 80.0;
    let (level0, felt0, arm0) = answer_to_robot(0.0, plate);
    let (level1, felt1, arm1) = answer_to_robot(3.0, plate);
    println!(
        "plate {plate} N: gain 0 felt {felt0:.1} N level {level0:.3} arms {arm0:.1} N; \
         gain 3 felt {felt1:.1} N level {level1:.3} arms {arm1:.1} N"
    );
    // The felt squeeze is the plate's push (within 10 %): the solver's impulse on the
    // back, read from the narrow phase.
    assert!(
        (felt0 - plate).abs() < 0.1 * plate,
        "felt {felt0} N for a {plate} N plate"
    );
    assert!(
        (felt1 - plate).abs() < 0.1 * plate,
        "felt {felt1} N for a {plate} N plate"
    );
    // Gain 0 keeps the preferred strength; gain 3 answers with
    // 0.2 · (1 + 3 · tanh(felt / 100 N)).
    assert!((level0 - 0.2).abs() < 1e-9, "level {level0}");
    let expected = 0.2 * (1.0 + 3.0 * (felt1 / 100.0).tanh());
    assert!(
        (level1 - expected).abs() < 0.02,
        "level {level1}, expected {expected}"
    );
    assert!(
        arm1 > 1.5 * arm0,
        "answering partner's arm force {arm1} N vs {arm0} N"
    );
}

/// Time at which the chest front first reaches x = 1 m walking in an empty world,
/// and the time of the first torso contact against a narrow post.
fn approach_times(spec: &PartnerSpec) -> (f64, f64) {
    let spec = quiet(spec.clone());
    let trial = Trial {
        behaviour: Behaviour::StandardHugShort,
        seed: 3,
    };
    let mut w = empty_world();
    let mut p = Partner::spawn(&mut w, &spec, StartPose::standard(), &trial).expect("spawn");
    let mut reach = f64::NAN;
    run(&mut w, &mut p, 6.0, |w, p, _, t| {
        if p.torso_front(w).x <= 1.0 {
            reach = t;
            return true;
        }
        false
    });
    // A narrow post, so that the arms pass it and the chest meets it first.
    let (mut w, _) = box_world_sized([0.1, 0.08, 0.35]);
    let mut p = Partner::spawn(&mut w, &spec, StartPose::standard(), &trial).expect("spawn");
    let mut torso_contact = f64::NAN;
    run(&mut w, &mut p, 8.0, |_, _, obs, t| {
        if obs.torso_in_contact() {
            torso_contact = t;
            return true;
        }
        false
    });
    (reach, torso_contact)
}

#[test]
fn larger_partners_reach_the_robot_earlier() {
    let small = PartnerSpec::at_percentile(Sex::Female, 0.05).expect("small");
    let large = PartnerSpec::at_percentile(Sex::Male, 0.95).expect("large");
    let (reach_s, contact_s) = approach_times(&small);
    let (reach_l, contact_l) = approach_times(&large);
    println!(
        "chest at x = 1 m: small {reach_s:.3} s, large {reach_l:.3} s; \
         chest contact: small {contact_s:.3} s, large {contact_l:.3} s"
    );
    assert!(
        reach_l < reach_s,
        "reach: large {reach_l} s, small {reach_s} s"
    );
    assert!(
        contact_l < contact_s,
        "contact: large {contact_l} s, small {contact_s} s"
    );
    // The head start is the chest depth difference at walking speed (same habits).
    let dd = large.body.chest_depth_m - small.body.chest_depth_m;
    let expected = 0.5 * dd / large.habits.walk_speed_m_s;
    assert!(
        ((reach_s - reach_l) - expected).abs() < 0.05,
        "head start {} s, expected {expected} s",
        reach_s - reach_l
    );
}
