//! Behaviours: the phase sequence of a standard hug and the signatures of the five
//! edge cases, against a fixed box robot.

mod partner_common;

use nalgebra::Point3;
use partner_common::*;
use sim::conventions::DT;
use sim::partner::*;

struct Trace {
    phases: Vec<Phase>,
    keypoints: Vec<[Point3<f64>; KEYPOINT_COUNT]>,
    walked: Vec<f64>,
    force: Vec<f64>,
    flexion: Vec<f64>,
    truth: GroundTruth,
    plan: TrialPlan,
}

fn simulate(behaviour: Behaviour, seconds: f64, noise: f64, start: StartPose) -> Trace {
    let (mut w, _) = box_world();
    let mut spec = PartnerSpec::default();
    spec.habits.trial_noise = noise;
    let trial = Trial {
        behaviour,
        seed: 17,
    };
    let mut p = Partner::spawn(&mut w, &spec, start, &trial).expect("spawn");
    let mut tr = Trace {
        phases: Vec::new(),
        keypoints: Vec::new(),
        walked: Vec::new(),
        force: Vec::new(),
        flexion: Vec::new(),
        truth: GroundTruth::default(),
        plan: p.plan().clone(),
    };
    let mut t = 0.0;
    while t < seconds {
        let obs = tick(&mut w, &mut p, t);
        t += DT;
        if tr.phases.last() != Some(&p.phase()) {
            tr.phases.push(p.phase());
        }
        tr.keypoints.push(p.keypoints_3d(&w));
        tr.walked.push(p.body().walked_m(&w));
        tr.force.push(obs.robot_force_n);
        let a = p.arm_angles(&w);
        tr.flexion.push(a[0][0].min(a[1][0]));
    }
    tr.truth = *p.ground_truth();
    tr
}

fn max_keypoint_motion(tr: &Trace) -> f64 {
    let first = tr.keypoints[0];
    tr.keypoints
        .iter()
        .flat_map(|k| k.iter().zip(first.iter()).map(|(a, b)| (a - b).norm()))
        .fold(0.0, f64::max)
}

#[test]
fn standard_short_hug_runs_through_every_phase_in_order() {
    let tr = simulate(
        Behaviour::StandardHugShort,
        14.0,
        0.1,
        StartPose::standard(),
    );
    assert_eq!(
        tr.phases,
        vec![
            Phase::Waiting,
            Phase::Approaching,
            Phase::Wrapping,
            Phase::Holding,
            Phase::Releasing,
            Phase::SteppingBack,
            Phase::Done
        ]
    );
    let g = tr.truth;
    let times = [
        g.walk_start_s,
        g.arm_raise_start_s,
        g.arm_raise_end_s,
        g.contact_s,
        g.squeeze_start_s,
        g.release_start_s,
        g.step_back_start_s,
        g.done_s,
    ];
    let times: Vec<f64> = times
        .iter()
        .map(|t| t.expect("every event happens"))
        .collect();
    assert!(
        times.windows(2).all(|w| w[0] <= w[1]),
        "events out of order: {times:?}"
    );
    // The hold lasts the plan's hold time (to one step).
    let hold = g.release_start_s.unwrap_or(0.0) - g.squeeze_start_s.unwrap_or(0.0);
    assert!(
        (hold - tr.plan.hold_s).abs() < 2.0 * DT,
        "hold {hold} vs plan {}",
        tr.plan.hold_s
    );
    // Contact during the hold; none once stepped back.
    let last = *tr.force.last().unwrap_or(&1.0);
    assert!(tr.force.iter().cloned().fold(0.0, f64::max) > 10.0);
    assert!(
        last < CONTACT_THRESHOLD_N,
        "still touching at the end: {last} N"
    );
    // Stepped back by the plan's distance (within 5 cm).
    let peak = tr.walked.iter().cloned().fold(f64::MIN, f64::max);
    let end = *tr.walked.last().unwrap_or(&0.0);
    assert!(
        ((peak - end) - tr.plan.step_back_m).abs() < 0.05,
        "stepped back {}",
        peak - end
    );
}

#[test]
fn long_hug_holds_longer_than_short() {
    let short = simulate(
        Behaviour::StandardHugShort,
        7.0,
        0.0,
        StartPose::facing_robot(1.2),
    );
    let long = simulate(
        Behaviour::StandardHugLong,
        9.0,
        0.0,
        StartPose::facing_robot(1.2),
    );
    let hold = |tr: &Trace| {
        tr.truth.release_start_s.unwrap_or(f64::NAN) - tr.truth.squeeze_start_s.unwrap_or(0.0)
    };
    let h = Habits::default();
    assert!((hold(&short) - h.short_hold_s).abs() < 2.0 * DT);
    assert!((hold(&long) - h.long_hold_s).abs() < 2.0 * DT);
}

#[test]
fn doing_nothing_produces_no_motion() {
    let tr = simulate(Behaviour::DoingNothing, 5.0, 0.1, StartPose::standard());
    assert_eq!(tr.phases, vec![Phase::Idle]);
    let motion = max_keypoint_motion(&tr);
    assert!(motion < 1e-3, "keypoints moved {motion} m");
    assert!(tr.force.iter().all(|&f| f == 0.0));
    assert_eq!(tr.truth, GroundTruth::default());
}

#[test]
fn hugging_air_moves_the_arms_but_not_the_body_and_touches_nothing() {
    let tr = simulate(
        Behaviour::HuggingAirWithoutMoving,
        8.0,
        0.1,
        StartPose::standard(),
    );
    assert_eq!(
        tr.phases,
        vec![
            Phase::Waiting,
            Phase::RaisingArms,
            Phase::Wrapping,
            Phase::Holding,
            Phase::Releasing,
            Phase::LoweringArms,
            Phase::Done
        ]
    );
    let peak_flexion = tr.flexion.iter().cloned().fold(f64::MIN, f64::max);
    assert!(peak_flexion > 0.9, "arms rose only to {peak_flexion} rad");
    let walked = tr.walked.iter().map(|w| w.abs()).fold(0.0, f64::max);
    assert!(walked < 0.01, "pelvis moved {walked} m");
    assert!(tr.force.iter().all(|&f| f == 0.0), "touched the robot");
    assert!(tr.truth.walk_start_s.is_none() && tr.truth.contact_s.is_none());
    // The wrists travel: arm motion is visible to the camera.
    let wrist_motion = tr
        .keypoints
        .iter()
        .map(|k| (k[3] - tr.keypoints[0][3]).norm())
        .fold(0.0, f64::max);
    assert!(wrist_motion > 0.3, "right wrist moved {wrist_motion} m");
}

#[test]
fn hugging_without_contact_embraces_without_touching() {
    let tr = simulate(
        Behaviour::HuggingWithoutContact,
        14.0,
        0.1,
        StartPose::standard(),
    );
    assert!(
        tr.phases.contains(&Phase::Holding) && tr.phases.contains(&Phase::Done),
        "{:?}",
        tr.phases
    );
    assert!(tr.truth.contact_s.is_none());
    let peak = tr.force.iter().cloned().fold(0.0, f64::max);
    let touching = tr
        .force
        .iter()
        .filter(|&&f| f > CONTACT_THRESHOLD_N)
        .count();
    assert!(
        peak < 5.0 && touching < 24,
        "peak {peak} N, {touching} steps touching"
    );
    // Close to the robot with the arms up.
    let closest = tr.walked.iter().cloned().fold(f64::MIN, f64::max);
    assert!(closest > 1.4, "stopped {closest} m into the approach");
    let peak_flexion = tr.flexion.iter().cloned().fold(f64::MIN, f64::max);
    assert!(peak_flexion > 0.9);
}

#[test]
fn delay_before_hugging_starts_late_by_the_edge_delay() {
    let tr = simulate(
        Behaviour::DelayBeforeHugging,
        6.0,
        0.0,
        StartPose::standard(),
    );
    let h = Habits::default();
    let start = tr.truth.walk_start_s.expect("walks");
    assert!(
        (start - (h.start_delay_s + h.edge_delay_s)).abs() < 2.0 * DT,
        "walk start {start}"
    );
    // No motion before it.
    let before = (start / DT) as usize - 2;
    let motion = tr.keypoints[..before]
        .iter()
        .map(|k| (k[0] - tr.keypoints[0][0]).norm())
        .fold(0.0, f64::max);
    assert!(motion < 1e-3);
}

#[test]
fn delay_after_raising_arms_pauses_with_arms_up() {
    let tr = simulate(
        Behaviour::DelayAfterRaisingArms,
        9.0,
        0.0,
        StartPose::standard(),
    );
    assert!(
        tr.phases.contains(&Phase::PausedArmsRaised),
        "{:?}",
        tr.phases
    );
    let h = Habits::default();
    let up = tr.truth.arm_raise_end_s.expect("arms up");
    let contact = tr.truth.contact_s.expect("contact after the pause");
    assert!(contact > up + h.edge_delay_s);
    // The pelvis stands still (within 2 cm of servo settling) during the pause.
    let i0 = (up / DT) as usize + 60;
    let i1 = ((up + h.edge_delay_s) / DT) as usize - 1;
    let (lo, hi) = tr.walked[i0..i1]
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(hi - lo < 0.02, "moved {} m while paused", hi - lo);
    assert!(
        tr.flexion[i0..i1].iter().all(|&f| f > 0.8),
        "arms not up during the pause"
    );
}

#[test]
fn identical_trials_are_bit_identical_and_seeds_differ() {
    let a = simulate(Behaviour::StandardHugShort, 4.5, 0.1, StartPose::standard());
    let b = simulate(Behaviour::StandardHugShort, 4.5, 0.1, StartPose::standard());
    assert_eq!(a.keypoints, b.keypoints);
    assert_eq!(a.force, b.force);
    let (mut w, _) = box_world();
    let spec = PartnerSpec::default();
    let p1 = Partner::spawn(
        &mut w,
        &spec,
        StartPose::standard(),
        &Trial {
            behaviour: Behaviour::StandardHugShort,
            seed: 1,
        },
    )
    .expect("spawn");
    let p2 = Partner::spawn(
        &mut w,
        &spec,
        StartPose::standard(),
        &Trial {
            behaviour: Behaviour::StandardHugShort,
            seed: 2,
        },
    )
    .expect("spawn");
    assert_ne!(p1.plan(), p2.plan());
}

#[test]
fn despawn_removes_everything() {
    let (mut w, _) = box_world();
    let (bodies, colliders) = (w.bodies.len(), w.colliders.len());
    let spec = PartnerSpec::default();
    let trial = Trial {
        behaviour: Behaviour::StandardHugShort,
        seed: 1,
    };
    let mut p = Partner::spawn(&mut w, &spec, StartPose::standard(), &trial).expect("spawn");
    for i in 0..24 {
        tick(&mut w, &mut p, i as f64 * DT);
    }
    assert!(w.bodies.len() > bodies);
    p.despawn(&mut w);
    assert_eq!((w.bodies.len(), w.colliders.len()), (bodies, colliders));
    assert_eq!(w.multibody_joints.multibodies().count(), 0);
    w.step();
}

/// Mean wrist height (m) and mean minimum arm force (N) over a short hug's hold.
fn hold_wrists(wrap: WrapStyle) -> (f64, f64) {
    let (mut w, _) = box_world();
    let mut spec = PartnerSpec::default();
    spec.habits.trial_noise = 0.0;
    spec.habits.wrap = wrap;
    let trial = Trial {
        behaviour: Behaviour::StandardHugShort,
        seed: 2,
    };
    let mut p = Partner::spawn(&mut w, &spec, StartPose::facing_robot(1.2), &trial).expect("spawn");
    let (mut z, mut f, mut n) = (0.0, 0.0, 0);
    let mut t = 0.0;
    while t < 9.0 && p.phase() != Phase::Releasing {
        let obs = tick(&mut w, &mut p, t);
        t += DT;
        if p.phase() == Phase::Holding {
            let k = p.keypoints_3d(&w);
            z += 0.5 * (k[3].z + k[6].z);
            f += obs.right_arm_force_n.min(obs.left_arm_force_n);
            n += 1;
        }
    }
    assert!(n > 100, "{wrap:?}: hold of {n} steps");
    (z / n as f64, f / n as f64)
}

#[test]
fn over_arm_wraps_sit_higher_than_under_arm_wraps_and_both_squeeze() {
    let (z_under, f_under) = hold_wrists(WrapStyle::Under);
    let (z_over, f_over) = hold_wrists(WrapStyle::Over);
    assert!(
        z_over > z_under + 0.1,
        "wrists at {z_over} m (over) vs {z_under} m (under)"
    );
    assert!(
        f_under > 5.0 && f_over > 5.0,
        "arm forces {f_under} N (under), {f_over} N (over)"
    );
}
