//! Kinematic tests of the controller on the built-in robot model (no physics): the
//! pad Jacobian rows against finite differences, damped least-squares steps against
//! forward kinematics, and the control law's directions, caps and limits.

use approx::assert_relative_eq;
use nalgebra::{Point3, Vector3};
use retarget::dls::{self, TaskMatrix, TaskVector};
use retarget::pads::{LinkJacobian, channel_pads};
use retarget::{Error, Mode, RetargetConfig, Retargeter, SENSOR_COUNT, TickInput};
use robots::{RobotModel, Side};

fn model() -> RobotModel {
    RobotModel::builtin().expect("builtin model")
}

fn commanded_of(model: &RobotModel, q: &[f64]) -> [f64; 12] {
    let mut r = [0.0; 12];
    for (k, &dof) in model.commanded_dofs().iter().enumerate() {
        r[k] = q[dof];
    }
    r
}

fn with_commanded(model: &RobotModel, q: &[f64], t: &[f64; 12]) -> Vec<f64> {
    let mut out = q.to_vec();
    for (k, &dof) in model.commanded_dofs().iter().enumerate() {
        out[dof] = t[k];
    }
    out
}

fn arm_cols(model: &RobotModel, side: Side) -> [usize; 6] {
    let d = model.arm_dofs(side);
    [d[0], d[1], d[2], d[3], d[4], d[5]]
}

/// Mean pad centre of a channel and mean outward normal of its pads, world frame.
fn channel_centre(model: &RobotModel, q: &[f64], c: usize) -> (Point3<f64>, Vector3<f64>) {
    let poses = model.sensor_poses(q).expect("sensor poses");
    let sensors = model.channel_sensors(robots::Channel::ALL[c]);
    let mut p = Vector3::zeros();
    let mut n = Vector3::zeros();
    for &s in &sensors {
        p += poses[s].translation.vector;
        n += poses[s].rotation * Vector3::z();
    }
    let k = sensors.len() as f64;
    (Point3::from(p / k), n / k)
}

/// The per-pad press rows (speed along the outward normal) averaged over a channel (what the controller uses before
/// contact).
fn channel_row(model: &RobotModel, q: &[f64], c: usize) -> nalgebra::RowVector6<f64> {
    let pads = channel_pads(model).expect("pads");
    let side = robots::Channel::ALL[c].side;
    let cols = arm_cols(model, side);
    let link_poses = model.link_poses(q).expect("poses");
    let mut row = nalgebra::RowVector6::zeros();
    for (j, &link) in pads[c].links.iter().enumerate() {
        let origin = link_poses[link].translation.vector.into();
        let jac = LinkJacobian::new(model, q, link, origin, &cols).expect("jacobian");
        let pose = link_poses[link] * pads[c].poses[j];
        let press = pose.rotation * Vector3::z();
        row += jac.normal_row(&pose.translation.vector.into(), &press);
    }
    row / pads[c].links.len() as f64
}

#[test]
fn pad_rows_match_finite_differences() {
    let model = model();
    let q = model.rest_q();
    let pads = channel_pads(&model).expect("pads");
    let poses0 = model.sensor_poses(&q).expect("poses");
    for (c, ch_pads) in pads.iter().enumerate() {
        let side = robots::Channel::ALL[c].side;
        let cols = arm_cols(&model, side);
        let row = channel_row(&model, &q, c);
        for (j, &col) in cols.iter().enumerate() {
            let h = 1e-6;
            let mut qh = q.clone();
            qh[col] += h;
            let poses1 = model.sensor_poses(&qh).expect("poses");
            // Mean displacement of the channel's pads along their normals at q.
            let mut fd = 0.0;
            for &s in &ch_pads.sensors {
                let press = poses0[s].rotation * Vector3::z();
                fd += press.dot(&(poses1[s].translation.vector - poses0[s].translation.vector)) / h;
            }
            fd /= ch_pads.sensors.len() as f64;
            assert_relative_eq!(row[j], fd, epsilon = 1e-5);
        }
    }
}

/// Press row, centre and outward normal (world) of one pad.
fn pad_row(
    model: &RobotModel,
    q: &[f64],
    s: usize,
) -> (nalgebra::RowVector6<f64>, Point3<f64>, Vector3<f64>) {
    let spec = &model.sensors()[s];
    let side = spec.channel.expect("arm pad").side;
    let cols = arm_cols(model, side);
    let link_poses = model.link_poses(q).expect("poses");
    let origin = link_poses[spec.link].translation.vector.into();
    let jac = LinkJacobian::new(model, q, spec.link, origin, &cols).expect("jacobian");
    let pose = link_poses[spec.link] * spec.pose;
    let press = pose.rotation * Vector3::z();
    let p: Point3<f64> = pose.translation.vector.into();
    (jac.normal_row(&p, &press), p, press)
}

const GOAL_M: f64 = 0.01;

/// Normal-displacement task on one pad per left-arm channel: the pad indices, the
/// true (forward-kinematics) error and the linearised rows at any q.
struct PadTask<'a> {
    model: &'a RobotModel,
    pads: Vec<usize>,
    goals: Vec<(Point3<f64>, Vector3<f64>)>,
}

impl<'a> PadTask<'a> {
    fn new(model: &'a RobotModel, q: &[f64], pads: Vec<usize>) -> Self {
        let goals = pads
            .iter()
            .map(|&s| {
                let (_, p, n) = pad_row(model, q, s);
                (p + n * GOAL_M, n)
            })
            .collect();
        Self { model, pads, goals }
    }
    fn error(&self, q: &[f64]) -> TaskVector {
        let mut e = TaskVector::zeros();
        for i in 0..self.pads.len() {
            let (_, p, _) = pad_row(self.model, q, self.pads[i]);
            let (goal, n) = self.goals[i];
            e[i] = n.dot(&(goal - p));
        }
        e
    }
    fn rows(&self, q: &[f64]) -> TaskMatrix {
        let mut a = TaskMatrix::zeros();
        for i in 0..self.pads.len() {
            a.set_row(i, &pad_row(self.model, q, self.pads[i]).0);
        }
        a
    }
    fn step(&self, q: &[f64], lambda: f64) -> Vec<f64> {
        let cols = arm_cols(self.model, Side::Left);
        let dq = dls::solve(&self.rows(q), &self.error(q), lambda);
        let mut q1 = q.to_vec();
        for (j, &col) in cols.iter().enumerate() {
            q1[col] += dq[j];
        }
        q1
    }
}

#[test]
fn dls_step_reduces_pad_task_error() {
    // Move one pad of each left-arm channel GOAL_M along its own outward normal (fixed
    // at the start). Pads 1 point in mixed directions (hand forward, forearm and upper
    // arm backward): a conflicting task, but one DLS step must still shrink the true
    // forward-kinematics error, for any damping.
    let model = model();
    let q = model.rest_q();
    let mixed: Vec<usize> = (0..4)
        .map(|c| model.channel_sensors(robots::Channel::ALL[c])[1])
        .collect();
    let task = PadTask::new(&model, &q, mixed);
    let e0 = task.error(&q);
    for lambda in [0.01, 0.05, 0.2] {
        let e1 = task.error(&task.step(&q, lambda));
        assert!(
            e1.norm() < e0.norm(),
            "lambda {lambda}: error {} -> {}",
            e0.norm(),
            e1.norm()
        );
    }
}

#[test]
fn dls_iteration_converges_on_a_consistent_pad_task() {
    // The inner pads (normal most towards −y, the other arm) of the left hand, distal
    // forearm and upper arm pressed 1 cm towards the midline. At rest these pads'
    // rows involve only joints 2, 4 and 6 (a planar task), so three channels are
    // independent (all four would be rank 3: no exact solution). Iterated damped
    // steps converge for the default damping and more.
    let model = model();
    let q = model.rest_q();
    let poses = model.sensor_poses(&q).expect("poses");
    let inner: Vec<usize> = [0, 1, 3]
        .into_iter()
        .map(|c| {
            let s = model.channel_sensors(robots::Channel::ALL[c]);
            let y = |i: usize| (poses[i].rotation * Vector3::z()).y;
            s.into_iter()
                .min_by(|&a, &b| y(a).total_cmp(&y(b)))
                .expect("pads")
        })
        .collect();
    let task = PadTask::new(&model, &q, inner);
    let e0 = task.error(&q);
    for lambda in [0.05, 0.2] {
        let mut qk = q.clone();
        let mut last = e0.norm();
        for _ in 0..40 {
            qk = task.step(&qk, lambda);
            let e = task.error(&qk).norm();
            assert!(
                e <= last + 1e-12,
                "lambda {lambda}: error rose {last} -> {e}"
            );
            last = e;
        }
        assert!(
            last < 0.05 * e0.norm(),
            "lambda {lambda}: {last} of {}",
            e0.norm()
        );
    }
}

fn input(model: &RobotModel, q: &[f64]) -> TickInput {
    TickInput {
        dt: 1.0 / 30.0,
        reference_q: commanded_of(model, q),
        reference_force: [0.0; 8],
        measured: [0.0; SENSOR_COUNT],
        q: q.to_vec(),
    }
}

#[test]
fn follows_the_reference_motion_without_forces() {
    let model = model();
    let mut ctl = Retargeter::new(&model, RetargetConfig::default()).expect("ctl");
    let q = model.rest_q();
    let mut inp = input(&model, &q);
    for k in 0..12 {
        inp.reference_q[k] += 0.1;
    }
    let mut out = ctl.tick(&inp).expect("tick");
    for _ in 0..30 {
        out = ctl.tick(&inp).expect("tick");
    }
    assert_eq!(out.mode, [Mode::FollowMotion; 2]);
    assert!(!out.capped);
    for k in 0..12 {
        assert_relative_eq!(out.targets[k], inp.reference_q[k], epsilon = 1e-12);
    }
    assert_eq!(out.infeasible, [0.0; 8]);
}

/// Runs ticks of the same input: the measured joints held where they are (blocked
/// arms, or motors that have not moved yet).
fn run_held(ctl: &mut Retargeter, inp: &TickInput, ticks: usize) -> retarget::TickOutput {
    let mut out = ctl.tick(inp).expect("tick");
    for _ in 1..ticks {
        out = ctl.tick(inp).expect("tick");
    }
    out
}

/// Runs ticks where the robot tracks its targets exactly (q = previous targets).
fn run_kinematic(
    model: &RobotModel,
    ctl: &mut Retargeter,
    inp: &mut TickInput,
    ticks: usize,
) -> retarget::TickOutput {
    let mut out = ctl.tick(inp).expect("tick");
    for _ in 1..ticks {
        inp.q = with_commanded(model, &inp.q, &out.targets);
        out = ctl.tick(inp).expect("tick");
    }
    inp.q = with_commanded(model, &inp.q, &out.targets);
    out
}

#[test]
fn reference_force_without_contact_wraps_towards_the_embrace_axis() {
    let model = model();
    let mut ctl = Retargeter::new(&model, RetargetConfig::default()).expect("ctl");
    let q0 = model.rest_q();
    let mut inp = input(&model, &q0);
    inp.reference_force[0] = 50.0; // left hand
    let out = run_kinematic(&model, &mut ctl, &mut inp, 5);
    assert_eq!(out.mode, [Mode::TrackForce, Mode::FollowMotion]);
    // Before contact the pads facing the embrace axis lead: the hand closes in on it.
    let axis = RetargetConfig::default().embrace_axis_m;
    let to_axis = |p: Point3<f64>| ((p.x - axis[0]).powi(2) + (p.y - axis[1]).powi(2)).sqrt();
    let (p0, _) = channel_centre(&model, &q0, 0);
    let (p1, _) = channel_centre(&model, &inp.q, 0);
    let closer = to_axis(p0) - to_axis(p1);
    assert!(closer > 0.005, "hand closed in by {closer} m");
    // Right arm untouched.
    let r0 = commanded_of(&model, &q0);
    assert_eq!(out.targets[6..], r0[6..]);
}

/// With `contact_above_common_mode`, a channel whose pads all read alike (the robot's
/// own foam, squeezed by its joints) is not in contact: asked for force, the hand
/// approaches the embrace axis as if it read nothing. Without it the uniform reading
/// counts as contact, the four pads' normals cancel in the row, and the hand hardly
/// moves. A pad reading more than the others is still contact either way.
#[test]
fn a_reading_all_pads_share_is_not_contact_with_the_common_mode_option() {
    let model = model();
    let q0 = model.rest_q();
    let hand = model.channel_sensors(robots::Channel::ALL[0]);
    let axis = RetargetConfig::default().embrace_axis_m;
    let to_axis = |p: Point3<f64>| ((p.x - axis[0]).powi(2) + (p.y - axis[1]).powi(2)).sqrt();
    let (p0, _) = channel_centre(&model, &q0, 0);
    let closing = |common_mode: bool, readings: &[f64]| {
        let cfg = RetargetConfig {
            contact_above_common_mode: common_mode,
            ..RetargetConfig::default()
        };
        let mut ctl = Retargeter::new(&model, cfg).expect("ctl");
        let mut inp = input(&model, &q0);
        inp.reference_force[0] = 30.0; // left hand
        for (&s, &r) in hand.iter().zip(readings) {
            inp.measured[s] = r;
        }
        let out = run_kinematic(&model, &mut ctl, &mut inp, 5);
        assert_eq!(out.mode[0], Mode::TrackForce);
        let (p1, _) = channel_centre(&model, &inp.q, 0);
        to_axis(p0) - to_axis(p1)
    };
    let untouched = closing(true, &[0.0; 4]);
    let uniform = [4.0; 4];
    let with_option = closing(true, &uniform);
    let without = closing(false, &uniform);
    println!(
        "free {untouched:.4} m, uniform with the option {with_option:.4} m, without {without:.4} m"
    );
    assert!(untouched > 0.005, "{untouched}");
    assert_relative_eq!(with_option, untouched, epsilon = 1e-12);
    assert!(
        without.abs() < 0.2 * untouched,
        "without the option the hand closed in by {without} m (free approach {untouched} m)"
    );
    // One pad over the others is contact: the approach speed no longer applies.
    let one_side = closing(true, &[4.0, 4.0, 20.0, 4.0]);
    assert!(
        (one_side - untouched).abs() > 1e-4,
        "{one_side} vs {untouched}"
    );
}

/// The common reading is the least loaded pad's, and only for a channel whose pads
/// can tile a link all round (3 or more): with two, a body on one side may load both.
#[test]
fn a_channel_floor_is_its_least_loaded_pad_when_it_has_three_or_more() {
    let model = model();
    let pads = channel_pads(&model).expect("pads");
    let hand = &pads[0];
    assert!(hand.sensors.len() >= retarget::pads::COMMON_MODE_MIN_PADS);
    let mut measured = [0.0; SENSOR_COUNT];
    for (i, &s) in hand.sensors.iter().enumerate() {
        measured[s] = 4.0 + i as f64;
    }
    assert_eq!(hand.floor(&measured), 4.0);
    let mut two = hand.clone();
    two.sensors.truncate(2);
    two.links.truncate(2);
    two.poses.truncate(2);
    assert_eq!(two.floor(&measured), 0.0);
}

/// With `approach_full_force_raw` set, a channel asking a quarter of that force
/// approaches at a quarter of the speed (free space, so the solve is linear in the
/// commanded speed); at or above it, at the full speed, as without the option.
#[test]
fn approach_slows_in_proportion_to_a_faint_force_demand() {
    let model = model();
    let q0 = model.rest_q();
    let step = |full: f64, force: f64| {
        let cfg = RetargetConfig {
            approach_full_force_raw: full,
            ..RetargetConfig::default()
        };
        let mut ctl = Retargeter::new(&model, cfg).expect("ctl");
        let mut inp = input(&model, &q0);
        inp.reference_force[0] = force; // left hand
        let out = ctl.tick(&inp).expect("tick");
        let r0 = commanded_of(&model, &q0);
        (0..6).map(|k| out.targets[k] - r0[k]).collect::<Vec<f64>>()
    };
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let full_speed = step(0.0, 5.0);
    assert!(norm(&full_speed) > 1e-4, "no approach step: {full_speed:?}");
    let faint = step(20.0, 5.0);
    for (a, b) in faint.iter().zip(&full_speed) {
        assert!(
            (a - 0.25 * b).abs() < 1e-9 * b.abs().max(1.0),
            "{faint:?} vs {full_speed:?}"
        );
    }
    assert_eq!(step(20.0, 30.0), step(0.0, 30.0));
}

#[test]
fn over_cap_backs_off_whatever_the_reference() {
    let model = model();
    let mut ctl = Retargeter::new(&model, RetargetConfig::default()).expect("ctl");
    let q0 = model.rest_q();
    let mut inp = input(&model, &q0);
    inp.reference_force[0] = 200.0;
    let hand = model.channel_sensors(robots::Channel::ALL[0]);
    inp.measured[hand[0]] = 180.0; // above the 160 cap
    let out = run_kinematic(&model, &mut ctl, &mut inp, 5);
    assert!(out.capped);
    assert!(out.infeasible[0] > 0.0);
    let poses0 = model.sensor_poses(&q0).expect("poses");
    let poses1 = model.sensor_poses(&inp.q).expect("poses");
    let n_out = poses0[hand[0]].rotation * Vector3::z();
    let moved =
        -n_out.dot(&(poses1[hand[0]].translation.vector - poses0[hand[0]].translation.vector));
    assert!(moved > 0.004, "loaded pad backed off by {moved} m");
}

#[test]
fn torso_over_cap_stops_only_the_arms_that_touch_when_asked() {
    let model = model();
    let chest = (0..SENSOR_COUNT)
        .find(|&s| model.groups()[model.sensors()[s].group].starts_with("chest"))
        .expect("a chest pad");
    let upper_left = model.channel_sensors(robots::Channel::ALL[3])[0];
    let q0 = model.rest_q();
    let rest = commanded_of(&model, &q0);
    // The partner presses a chest pad over the cap while the reference closes the
    // arms; the measured joints stay at rest (the motors have not moved yet).
    let run = |contact_raw: f64, left_reads: f64| {
        let cfg = RetargetConfig {
            torso_cap_arm_contact_raw: contact_raw,
            ..RetargetConfig::default()
        };
        let lead = cfg.cap_motor_lead_rad;
        let mut ctl = Retargeter::new(&model, cfg).expect("ctl");
        let mut inp = input(&model, &q0);
        for k in 0..12 {
            inp.reference_q[k] += 0.1;
        }
        inp.measured[chest] = 200.0;
        inp.measured[upper_left] = left_reads;
        let out = run_held(&mut ctl, &inp, 31);
        assert!(out.capped);
        let pinned = |arm: usize| {
            (0..6).all(|j| (out.targets[6 * arm + j] - rest[6 * arm + j]).abs() <= lead + 1e-12)
        };
        let follows = |arm: usize| {
            (0..6).all(|j| (out.targets[6 * arm + j] - inp.reference_q[6 * arm + j]).abs() < 1e-9)
        };
        (pinned(0), follows(0), pinned(1), follows(1))
    };
    // 0: both arms stop, touching or not.
    assert_eq!(run(0.0, 0.0), (true, false, true, false));
    // Only arms that read at least 20 raw (the default): neither touches, both follow
    // the reference.
    assert_eq!(run(20.0, 0.0), (false, true, false, true));
    // The left upper arm reads 30 raw: the left arm stops, the right one follows.
    assert_eq!(run(20.0, 30.0), (true, false, false, true));
    // 10 raw is below the threshold: the left arm is not taken as touching.
    assert_eq!(run(20.0, 10.0), (false, true, false, true));
    assert_eq!(RetargetConfig::default().torso_cap_arm_contact_raw, 20.0);
}

/// A reference posture 0.3 rad ahead of an arm the partner blocks (measured joints
/// fixed) while the left hand reads far over its reference: with
/// `over_reference_lead_raw` (default 20 raw) the left targets come to within the motor
/// lead of the measured joints; with 0 they keep the reference's lead. The right arm, not over
/// its reference, follows the reference either way.
#[test]
fn an_arm_over_its_reference_force_holds_its_targets_near_the_measured_joints() {
    let model = model();
    let hand_left = model.channel_sensors(robots::Channel::ALL[0])[0];
    let q0 = model.rest_q();
    let rest = commanded_of(&model, &q0);
    let run = |margin: f64, reads: f64| {
        let cfg = RetargetConfig {
            over_reference_lead_raw: margin,
            ..RetargetConfig::default()
        };
        let lead = cfg.max_motor_lead_rad;
        let mut ctl = Retargeter::new(&model, cfg).expect("ctl");
        let mut inp = input(&model, &q0);
        for k in 0..12 {
            inp.reference_q[k] += 0.3;
        }
        inp.reference_force = [30.0; 8];
        inp.measured[hand_left] = reads;
        let out = run_held(&mut ctl, &inp, 31);
        let within = |arm: usize| {
            (0..6).all(|j| (out.targets[6 * arm + j] - rest[6 * arm + j]).abs() <= lead[j] + 1e-12)
        };
        let largest_lead = |arm: usize| {
            (0..6)
                .map(|j| (out.targets[6 * arm + j] - rest[6 * arm + j]).abs())
                .fold(0.0, f64::max)
        };
        (within(0), largest_lead(0), largest_lead(1))
    };
    // Off: the blocked left arm keeps (nearly) the reference's lead.
    let (within, left, right) = run(0.0, 120.0);
    assert!(!within && left > 0.25, "left lead {left}");
    assert!(right > 0.25, "right lead {right}");
    // On (20 raw, the default), 90 raw over the reference: the left arm is held near
    // the measured joints.
    let (within, left, right) = run(20.0, 120.0);
    assert!(within, "left lead {left}");
    assert!(right > 0.25, "right lead {right}");
    // On, but only 10 raw over (inside the margin): no hold.
    let (within, left, _) = run(20.0, 40.0);
    assert!(!within && left > 0.25, "left lead {left}");
    assert_eq!(RetargetConfig::default().over_reference_lead_raw, 20.0);
}

#[test]
fn a_back_driven_arm_over_its_reference_yields_past_the_rate_limit() {
    // The partner drives the left arm's joints 0.2 rad in one tick, over five rate
    // steps, while its hand reads far over the reference. Rate limited, the targets
    // trail the measured joints by more than the motor lead (the motors push back at
    // full torque); with the yield they come to within the lead of them.
    let model = model();
    let hand_left = model.channel_sensors(robots::Channel::ALL[0])[0];
    let q0 = model.rest_q();
    let left = model.arm_dofs(Side::Left);
    let mut pushed = q0.clone();
    for &d in &left[..6] {
        pushed[d] += 0.2;
    }
    let run = |yield_on: bool| {
        let cfg = RetargetConfig {
            yield_beyond_rate_limit: yield_on,
            ..RetargetConfig::default()
        };
        let lead = cfg.max_motor_lead_rad;
        let mut ctl = Retargeter::new(&model, cfg).expect("ctl");
        let mut inp = input(&model, &q0);
        inp.reference_force = [30.0; 8];
        inp.measured[hand_left] = 120.0;
        ctl.tick(&inp).expect("tick");
        inp.q = pushed.clone();
        let out = ctl.tick(&inp).expect("tick");
        let measured = commanded_of(&model, &pushed);
        let largest_lead = (0..6)
            .map(|j| (out.targets[j] - measured[j]).abs() - lead[j])
            .fold(f64::NEG_INFINITY, f64::max);
        // The right arm (no channel over its reference) is never moved past a step.
        let step = ctl.config().velocity_fraction
            * model.limits(model.arm_dofs(Side::Right)[0]).velocity
            / 30.0;
        assert!((out.targets[6] - measured[6]).abs() <= step + 1e-12);
        largest_lead
    };
    let (off, on) = (run(false), run(true));
    println!("lead beyond the bound: rate limited {off:.3} rad, yielding {on:.3} rad");
    assert!(off > 0.05, "rate limited: {off}");
    assert!(on <= 1e-12, "yielding: {on}");
    assert!(!RetargetConfig::default().yield_beyond_rate_limit);
}

#[test]
fn above_reference_backs_off_and_release_returns_to_reference() {
    let model = model();
    let cfg = RetargetConfig::default();
    let mut ctl = Retargeter::new(&model, cfg.clone()).expect("ctl");
    let q0 = model.rest_q();
    let mut inp = input(&model, &q0);
    // Build up a pressing offset, then drop the reference: release mode, the offset
    // returns to 0 no faster than the release speed plus the back-off law allow.
    inp.reference_force[3] = 60.0;
    run_kinematic(&model, &mut ctl, &mut inp, 10);
    let built = ctl.offsets();
    assert!(built[..6].iter().any(|o| o.abs() > 1e-3));
    inp.reference_force[3] = 0.0;
    let out = ctl.tick(&inp).expect("tick");
    assert_eq!(out.mode[0], Mode::Release);
    let after = ctl.offsets();
    for j in 0..6 {
        let step = (after[j] - built[j]).abs();
        assert!(step <= cfg.release_speed_rad_per_s * inp.dt + 1e-12);
        assert!(after[j].abs() <= built[j].abs());
    }
    let out = run_kinematic(&model, &mut ctl, &mut inp, 60);
    assert_eq!(out.mode[0], Mode::FollowMotion);
    assert_eq!(ctl.offsets(), [0.0; 12]);
    let r = commanded_of(&model, &q0);
    for (t, r) in out.targets.iter().zip(r) {
        assert_relative_eq!(*t, r, epsilon = 1e-12);
    }
}

#[test]
fn blocked_arm_reports_infeasible_force() {
    // The robot does not move (a rigid obstacle, or saturated motors): the offset
    // grows only up to the motor-lead proxy, then the shortfall is reported.
    let model = model();
    let cfg = RetargetConfig::default();
    let mut ctl = Retargeter::new(&model, cfg.clone()).expect("ctl");
    let q0 = model.rest_q();
    let mut inp = input(&model, &q0);
    inp.reference_force[1] = 80.0;
    let forearm = model.channel_sensors(robots::Channel::ALL[1]);
    inp.measured[forearm[0]] = 20.0;
    let mut out = ctl.tick(&inp).expect("tick");
    for _ in 0..200 {
        out = ctl.tick(&inp).expect("tick");
    }
    for (j, o) in ctl.offsets()[..6].iter().enumerate() {
        assert!(o.abs() <= cfg.max_motor_lead_rad[j] + 1e-12);
    }
    assert_relative_eq!(out.infeasible[1], 60.0, epsilon = 1e-12);
    assert_eq!(out.infeasible[0], 0.0);
}

#[test]
fn hands_never_close_in_below_the_minimum_distance() {
    let model = model();
    let cfg = RetargetConfig {
        min_hand_distance_m: 5.0, // any approach of the hands is refused
        ..RetargetConfig::default()
    };
    let mut ctl = Retargeter::new(&model, cfg).expect("ctl");
    let q0 = model.rest_q();
    let mut inp = input(&model, &q0);
    inp.reference_force = [60.0; 8];
    let hand = |c: usize| {
        let s = model.channel_sensors(robots::Channel::ALL[c])[0];
        let spec = &model.sensors()[s];
        retarget::hands::HandShape::of_link(&model, spec.link, spec.pose.translation.vector.into())
    };
    let (hl, hr) = (hand(0), hand(4));
    assert!(hl.radius > 0.0 && hr.radius > 0.0, "hands have capsules");
    let hand_distance =
        |q: &[f64]| retarget::hands::clearance(&hl, &hr, &model.link_poses(q).expect("poses"));
    let mut d = hand_distance(&q0);
    for _ in 0..40 {
        let out = ctl.tick(&inp).expect("tick");
        inp.q = with_commanded(&model, &inp.q, &out.targets);
        let d1 = hand_distance(&inp.q);
        assert!(d1 >= d - 1e-12, "hands closed in: {d} -> {d1}");
        d = d1;
    }
}

#[test]
fn bad_inputs_are_errors_naming_the_field() {
    let model = model();
    let mut ctl = Retargeter::new(&model, RetargetConfig::default()).expect("ctl");
    let good = input(&model, &model.rest_q());
    let field = |r: retarget::Result<retarget::TickOutput>| match r {
        Err(Error::Input { field, .. }) => field,
        other => panic!("expected an input error, got {other:?}"),
    };
    let mut i = good.clone();
    i.dt = f64::NAN;
    assert_eq!(field(ctl.tick(&i)), "dt");
    i.dt = -0.1;
    assert_eq!(field(ctl.tick(&i)), "dt");
    let mut i = good.clone();
    i.reference_q[3] = f64::INFINITY;
    assert_eq!(field(ctl.tick(&i)), "reference_q");
    let mut i = good.clone();
    i.reference_force[2] = -1.0;
    assert_eq!(field(ctl.tick(&i)), "reference_force");
    i.reference_force[2] = f64::NAN;
    assert_eq!(field(ctl.tick(&i)), "reference_force");
    let mut i = good.clone();
    i.measured[60] = f64::NAN;
    assert_eq!(field(ctl.tick(&i)), "measured");
    let mut i = good.clone();
    i.q.pop();
    assert_eq!(field(ctl.tick(&i)), "q");
    let mut i = good.clone();
    i.q.push(0.0);
    assert_eq!(field(ctl.tick(&i)), "q");
    let mut i = good.clone();
    i.q[0] = f64::NAN;
    assert_eq!(field(ctl.tick(&i)), "q");
    // A rejected tick leaves the controller usable.
    assert!(ctl.tick(&good).is_ok());
}

#[test]
fn invalid_config_is_rejected_by_new() {
    let model = model();
    let cfg = RetargetConfig {
        dls_damping_m: 0.0,
        ..RetargetConfig::default()
    };
    match Retargeter::new(&model, cfg) {
        Err(Error::Config { field, .. }) => assert_eq!(field, "dls_damping_m"),
        other => panic!("expected a config error, got {other:?}"),
    }
}

/// Both arms at a left-arm posture (right mirrored, the rest of the model at rest).
fn both_arms(model: &RobotModel, left: [f64; 7]) -> Vec<f64> {
    let right = robots::mirror_arm_q(&left);
    let mut q = model.rest_q();
    for i in 0..7 {
        q[model.arm_dofs(Side::Left)[i]] = left[i];
        q[model.arm_dofs(Side::Right)[i]] = right[i];
    }
    q
}

/// A closed embrace whose hands overlap (capsule clearance about −13 cm): the model's
/// `robots::EMBRACE_LEFT` before its elbow was opened to −0.7 rad for the longer hand
/// pads. Left arm j1..j7 (rad); right mirrored.
const JOINED_EMBRACE_LEFT: [f64; 7] = [-1.45, 1.5, 0.0, -0.9, 0.0, 2.4, 0.0];

/// The reference closes from an open embrace (hands 15 cm apart) to `JOINED_EMBRACE_LEFT`,
/// where the hands' capsules overlap, with 50 raw requested on every channel and no
/// contact: the hand check must hold the arms back. Runs 60 ticks (the close takes
/// 30) with `cfg`; returns the controller, the last input, the open reference and the
/// smallest hand clearance seen.
fn close_onto_joined_hands(
    model: &RobotModel,
    cfg: RetargetConfig,
) -> (Retargeter, TickInput, [f64; 12], f64) {
    let mut ctl = Retargeter::new(model, cfg).expect("ctl");
    let mut open = JOINED_EMBRACE_LEFT;
    open[3] += 0.3;
    open[0] += 0.1;
    let q_open = both_arms(model, open);
    let r_open = commanded_of(model, &q_open);
    let r_closed = commanded_of(model, &both_arms(model, JOINED_EMBRACE_LEFT));
    let hand = |c: usize| {
        let s = model.channel_sensors(robots::Channel::ALL[c])[0];
        let spec = &model.sensors()[s];
        retarget::hands::HandShape::of_link(model, spec.link, spec.pose.translation.vector.into())
    };
    let (hl, hr) = (hand(0), hand(4));
    let clearance =
        |q: &[f64]| retarget::hands::clearance(&hl, &hr, &model.link_poses(q).expect("poses"));
    let closed_clearance = clearance(&both_arms(model, JOINED_EMBRACE_LEFT));
    assert!(
        closed_clearance < 0.0,
        "reference joins the hands: {closed_clearance}"
    );
    let mut inp = input(model, &q_open);
    inp.reference_force = [50.0; 8];
    let mut min_clearance = f64::INFINITY;
    for tick in 0..60 {
        let s = (tick as f64 / 30.0).min(1.0);
        for k in 0..12 {
            inp.reference_q[k] = r_open[k] + (r_closed[k] - r_open[k]) * s;
        }
        let out = ctl.tick(&inp).expect("tick");
        inp.q = with_commanded(model, &inp.q, &out.targets);
        min_clearance = min_clearance.min(clearance(&inp.q));
    }
    (ctl, inp, r_open, min_clearance)
}

#[test]
fn hand_hold_in_offsets_holds_back_a_reference_that_joins_the_hands() {
    // With the opt-in `hand_hold_in_offsets` the offsets record the held-back part,
    // so targets stay reference + offset; and on release (no force, reference back
    // open) the arms return to the reference.
    let model = model();
    let cfg = RetargetConfig {
        hand_hold_in_offsets: true,
        ..RetargetConfig::default()
    };
    let (mut ctl, mut inp, r_open, min_clearance) = close_onto_joined_hands(&model, cfg);
    println!("smallest hand clearance while closing {min_clearance:.3} m");
    assert!(min_clearance >= RetargetConfig::default().min_hand_distance_m - 1e-9);
    let held = ctl.offsets();
    let out = ctl.tick(&inp).expect("tick");
    for k in 0..12 {
        // Held back: the targets are the reference plus the recorded offset.
        assert_relative_eq!(
            out.targets[k],
            inp.reference_q[k] + ctl.offsets()[k],
            epsilon = 1e-9
        );
    }
    assert!(held.iter().any(|o| o.abs() > 0.05), "offsets {held:?}");
    // Release: no force, reference back open.
    inp.reference_force = [0.0; 8];
    inp.reference_q = r_open;
    let out = run_kinematic(&model, &mut ctl, &mut inp, 90);
    assert_eq!(out.mode, [Mode::FollowMotion; 2]);
    for (t, r) in out.targets.iter().zip(r_open) {
        assert_relative_eq!(*t, r, epsilon = 1e-9);
    }
}

#[test]
fn without_hand_hold_the_targets_freeze_at_the_hand_check() {
    // With `hand_hold_in_offsets` off (the default until the cap changes): the hands
    // are kept apart as well, but the offsets do not record the held-back reference,
    // so the targets part from reference + offset and stop moving: every later step
    // is the same violating one (the freeze retarget/NOTES.md describes).
    let model = model();
    let cfg = RetargetConfig {
        hand_hold_in_offsets: false,
        ..RetargetConfig::default()
    };
    let (mut ctl, inp, _, min_clearance) = close_onto_joined_hands(&model, cfg);
    println!("smallest hand clearance while closing {min_clearance:.3} m");
    assert!(min_clearance >= RetargetConfig::default().min_hand_distance_m - 1e-9);
    let a = ctl.tick(&inp).expect("tick");
    let b = ctl.tick(&inp).expect("tick");
    let gap = (0..12)
        .map(|k| (a.targets[k] - (inp.reference_q[k] + ctl.offsets()[k])).abs())
        .fold(0.0, f64::max);
    let moved = (0..12)
        .map(|k| (b.targets[k] - a.targets[k]).abs())
        .fold(0.0, f64::max);
    println!("target vs reference + offset: {gap:.3} rad; target change per tick {moved:.2e} rad");
    assert!(gap > 0.05, "{gap}");
    assert_eq!(moved, 0.0, "targets still move");
}

#[test]
fn hand_hold_unwinds_once_the_reference_stops_closing_the_hands() {
    // The reference closes onto joined hands (the hand check holds the arms back),
    // then opens back to a posture where the hands have room. Every pad reads its
    // reference (50 raw), so the force law commands nothing and the force offsets
    // stay 0: whatever the targets still differ from the reference is the held-back
    // part of the close. Once the hands are beyond the hand row's guard it must
    // unwind to 0 (at the release speed, within the step limit), and the hands must
    // never come closer than the minimum. (Before the hand-hold component it stayed
    // in the offsets: 0.167 rad left.)
    let model = model();
    let cfg = RetargetConfig {
        hand_hold_in_offsets: true,
        ..RetargetConfig::default()
    };
    let mut ctl = Retargeter::new(&model, cfg.clone()).expect("ctl");
    let mut open = JOINED_EMBRACE_LEFT;
    open[3] += 0.3;
    open[0] += 0.1;
    let q_open = both_arms(&model, open);
    let r_open = commanded_of(&model, &q_open);
    let r_closed = commanded_of(&model, &both_arms(&model, JOINED_EMBRACE_LEFT));
    let hand = |c: usize| {
        let s = model.channel_sensors(robots::Channel::ALL[c])[0];
        let spec = &model.sensors()[s];
        retarget::hands::HandShape::of_link(&model, spec.link, spec.pose.translation.vector.into())
    };
    let (hl, hr) = (hand(0), hand(4));
    let clearance =
        |q: &[f64]| retarget::hands::clearance(&hl, &hr, &model.link_poses(q).expect("poses"));
    let reference_at = |s: f64| -> [f64; 12] {
        std::array::from_fn(|k| r_open[k] + (r_closed[k] - r_open[k]) * s)
    };
    // Back to the most closed posture on the path whose hands are 1 cm beyond the
    // hand row's guard (2 + 3 cm).
    let s_back = (0..=20)
        .map(|i| i as f64 / 20.0)
        .filter(|&s| clearance(&with_commanded(&model, &q_open, &reference_at(s))) >= 0.06)
        .fold(0.0, f64::max);
    let back_clearance = clearance(&with_commanded(&model, &q_open, &reference_at(s_back)));
    println!("reference opens back to s = {s_back:.2} (hand clearance {back_clearance:.3} m)");
    assert!(s_back > 0.2, "{s_back}");
    let mut inp = input(&model, &q_open);
    inp.reference_force = [50.0; 8];
    inp.measured = [50.0; SENSOR_COUNT];
    let speed: Vec<f64> = model
        .commanded_dofs()
        .iter()
        .map(|&d| cfg.velocity_fraction * model.limits(d).velocity)
        .collect();
    let mut min_clearance = f64::INFINITY;
    let mut prev = commanded_of(&model, &q_open);
    let mut held = 0.0f64;
    let mut gap_end = f64::INFINITY;
    // 30 ticks closing, 20 held closed, 15 opening back to s_back, 60 there.
    for tick in 0..125 {
        let s = if tick < 30 {
            tick as f64 / 30.0
        } else if tick < 50 {
            1.0
        } else if tick < 65 {
            1.0 + (s_back - 1.0) * (tick - 50) as f64 / 15.0
        } else {
            s_back
        };
        inp.reference_q = reference_at(s);
        let out = ctl.tick(&inp).expect("tick");
        for k in 0..12 {
            let step = (speed[k] * inp.dt).min(cfg.max_step_rad);
            assert!(
                (out.targets[k] - prev[k]).abs() <= step + 1e-12,
                "tick {tick} joint {k}"
            );
        }
        prev = out.targets;
        inp.q = with_commanded(&model, &inp.q, &out.targets);
        min_clearance = min_clearance.min(clearance(&inp.q));
        let gap = (0..12)
            .map(|k| (out.targets[k] - inp.reference_q[k]).abs())
            .fold(0.0, f64::max);
        if tick == 49 {
            held = gap;
        }
        gap_end = gap;
    }
    println!(
        "smallest hand clearance {min_clearance:.3} m; target − reference: held closed \
         {held:.3} rad, after opening back {gap_end:.2e} rad; offsets {:?}",
        ctl.offsets()
    );
    assert!(min_clearance >= cfg.min_hand_distance_m - 1e-9);
    assert!(held > 0.05, "the hand check held nothing back: {held}");
    assert!(gap_end < 1e-9, "held-back part left: {gap_end} rad");
    assert_eq!(ctl.offsets(), [0.0; 12]);
}

#[test]
fn hand_step_projection_keeps_the_hands_apart_and_follows_more_of_the_close() {
    // The reference closes onto joined hands. Shortening the whole step stops every
    // joint at the hand check; removing only the part that closes the hands' gap lets
    // the arms go on wrapping (shoulder j1 and elbow j4 towards the reference), the
    // upper-arm and forearm rotations taking up the hands' separation, with the hands
    // kept as far apart. Measured: j1 / j4 of the left arm end at −1.09 / −0.38 rad
    // with the whole step shortened, −1.48 / −0.80 with the projection (reference
    // −1.45 / −0.90).
    let model = model();
    let r_closed = commanded_of(&model, &both_arms(&model, JOINED_EMBRACE_LEFT));
    let wrap_left_behind = |projection: bool| {
        let cfg = RetargetConfig {
            hand_step_projection: projection,
            ..RetargetConfig::default()
        };
        let (_, inp, _, min_clearance) = close_onto_joined_hands(&model, cfg);
        assert!(
            min_clearance >= RetargetConfig::default().min_hand_distance_m - 1e-9,
            "projection {projection}: clearance {min_clearance}"
        );
        let q = commanded_of(&model, &inp.q);
        // Shoulder j1 and elbow j4 of both arms.
        [0, 3, 6, 9]
            .iter()
            .map(|&k| (q[k] - r_closed[k]).abs())
            .sum::<f64>()
    };
    let (whole, projected) = (wrap_left_behind(false), wrap_left_behind(true));
    println!(
        "j1 + j4 left behind the closed reference: whole step {whole:.3}, projected {projected:.3} rad"
    );
    assert!(projected < 0.5 * whole, "{projected} vs {whole}");
}

/// The motor-lead law with the integral off, on a held arm (measured joints fixed)
/// whose left-hand pad `s` reads `reading` while the hand is asked `reference`:
/// the lead of the left targets over the measured joints after `ticks`, and that
/// pad's row.
fn lead_law_lead(
    model: &RobotModel,
    integral_gain_per_s: f64,
    reading: f64,
    reference: f64,
    ticks: usize,
) -> (nalgebra::Vector6<f64>, nalgebra::RowVector6<f64>) {
    let q0 = model.rest_q();
    let s = model.channel_sensors(robots::Channel::ALL[0])[0];
    let cfg = RetargetConfig {
        motor_lead_law: Some(retarget::MotorLeadLaw {
            integral_gain_per_s,
            ..Default::default()
        }),
        ..RetargetConfig::default()
    };
    let mut ctl = Retargeter::new(model, cfg).expect("ctl");
    let mut inp = input(model, &q0);
    inp.reference_force[0] = reference;
    inp.measured[s] = reading;
    let out = run_held(&mut ctl, &inp, ticks);
    assert_eq!(out.mode[0], Mode::TrackForce);
    let rest = commanded_of(model, &q0);
    let lead = nalgebra::Vector6::from_fn(|j, _| out.targets[j] - rest[j]);
    (lead, pad_row(model, &q0, s).0)
}

/// In contact the motor-lead law sets the lead of the targets over the measured joints
/// along the contact's row to the one whose motor torques press the reference force:
/// row · lead = row · Kp⁻¹ rowᵀ f (up to the damping of the row-space projection).
#[test]
fn the_motor_lead_law_leads_by_the_torque_of_the_reference_force() {
    let model = model();
    let law = retarget::MotorLeadLaw::default();
    let (lead, row) = lead_law_lead(&model, 0.0, 10.0, 50.0, 30);
    let f = 50.0 * law.sensor_gain_n_per_count;
    let wanted: f64 = (0..6)
        .map(|j| row[j] * row[j] * f / law.stiffness_nm_per_rad[j])
        .sum();
    let got = (row * lead)[0];
    println!(
        "row · lead {got:.5} m, wanted {wanted:.5} m, lead {:?}",
        lead.as_slice()
    );
    assert!(wanted > 1e-3, "{wanted}");
    assert!((got - wanted).abs() < 0.05 * wanted, "{got} vs {wanted}");
}

/// The law's integral presses harder while the reading stays under the reference,
/// holds at it, and eases above it.
#[test]
fn the_motor_lead_law_integrates_the_force_error() {
    let model = model();
    let along = |reading: f64| {
        let (lead, row) = lead_law_lead(&model, 10.0, reading, 50.0, 30);
        (row * lead)[0]
    };
    let (under, at, over) = (along(20.0), along(50.0), along(80.0));
    println!("row · lead: reading 20 {under:.5}, 50 {at:.5}, 80 {over:.5} m");
    assert!(under > 1.2 * at, "{under} vs {at}");
    assert!(over < 0.8 * at, "{over} vs {at}");
    let (feedforward, row) = lead_law_lead(&model, 0.0, 50.0, 50.0, 30);
    let ff = (row * feedforward)[0];
    assert!((at - ff).abs() < 1e-9, "{at} vs {ff}");
}

/// `lead_integral` reports the law's integral: it grows on an arm pressed short of
/// its reference, stays zero on the other arm and without the law, and `reset`
/// clears it.
#[test]
fn the_motor_lead_law_reports_its_integral() {
    let model = model();
    let q0 = model.rest_q();
    let s = model.channel_sensors(robots::Channel::ALL[0])[0];
    let run = |law: Option<retarget::MotorLeadLaw>| {
        let cfg = RetargetConfig {
            motor_lead_law: law,
            ..RetargetConfig::default()
        };
        let mut ctl = Retargeter::new(&model, cfg).expect("ctl");
        let mut inp = input(&model, &q0);
        inp.reference_force[0] = 50.0;
        inp.measured[s] = 20.0;
        run_held(&mut ctl, &inp, 10);
        ctl
    };
    let norm = |v: [f64; 6]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut with_law = run(Some(retarget::MotorLeadLaw::default()));
    let [left, right] = with_law.lead_integral();
    assert!(norm(left) > 1e-3, "{left:?}");
    assert_eq!(norm(right), 0.0);
    with_law.reset();
    assert_eq!(with_law.lead_integral(), [[0.0; 6]; 2]);
    assert_eq!(run(None).lead_integral(), [[0.0; 6]; 2]);
}

/// The law tracks the channel's reading, as the admittance law does: with
/// `contact_above_common_mode` the pads' common floor decides contact only, so a
/// channel reading its reference (one pad at 50 raw, the others at 8) gets no more
/// than the feed-forward lead, as it does with the other pads at 0.
#[test]
fn the_motor_lead_law_tracks_the_reading_above_a_common_floor() {
    let model = model();
    let q0 = model.rest_q();
    let pads = model.channel_sensors(robots::Channel::ALL[0]);
    let lead_with_floor = |floor: f64| {
        let cfg = RetargetConfig {
            motor_lead_law: Some(retarget::MotorLeadLaw::default()),
            contact_above_common_mode: true,
            ..RetargetConfig::default()
        };
        let mut ctl = Retargeter::new(&model, cfg).expect("ctl");
        let mut inp = input(&model, &q0);
        inp.reference_force[0] = 50.0;
        for &s in &pads[1..] {
            inp.measured[s] = floor;
        }
        inp.measured[pads[0]] = 50.0;
        let out = run_held(&mut ctl, &inp, 30);
        assert_eq!(out.mode[0], Mode::TrackForce);
        let rest = commanded_of(&model, &q0);
        nalgebra::Vector6::from_fn(|j, _| out.targets[j] - rest[j])
    };
    let (bare, floored) = (lead_with_floor(0.0), lead_with_floor(8.0));
    println!("lead, other pads at 0: {bare:?}; at 8: {floored:?}");
    assert!(bare.norm() > 1e-3, "{bare}");
    assert!((floored - bare).norm() < 1e-9, "{floored} vs {bare}");
}

/// Under the motor-lead law only the wrapping parts (hand, distal forearm) close in
/// before contact; an upper arm asked for force and reading nothing leaves the arm
/// at its reference, where the admittance law wraps it in.
#[test]
fn under_the_motor_lead_law_the_parts_near_the_shoulder_do_not_approach() {
    let model = model();
    let q0 = model.rest_q();
    let rest = commanded_of(&model, &q0);
    let moved = |law: Option<retarget::MotorLeadLaw>| {
        let cfg = RetargetConfig {
            motor_lead_law: law,
            ..RetargetConfig::default()
        };
        let mut ctl = Retargeter::new(&model, cfg).expect("ctl");
        let mut inp = input(&model, &q0);
        inp.reference_force[3] = 40.0; // left upper arm
        let out = run_kinematic(&model, &mut ctl, &mut inp, 10);
        assert_eq!(out.mode[0], Mode::TrackForce);
        (0..6)
            .map(|j| (out.targets[j] - rest[j]).abs())
            .fold(0.0, f64::max)
    };
    let admittance = moved(None);
    let lead = moved(Some(retarget::MotorLeadLaw::default()));
    println!("largest joint change: admittance {admittance:.4} rad, lead law {lead:.4} rad");
    assert!(admittance > 0.01, "{admittance}");
    assert_eq!(lead, 0.0);
}
