//! The retargeting controller: reference motion + reference channel forces +
//! measured pad readings → 12 joint position targets.
//!
//! Directions: a pad presses harder on what touches it by moving along its own
//! outward normal (pad +z, pointing from the robot into the world, towards the
//! contact) and backs off by moving against it. "Press speed" below is the pad
//! centre's speed along its outward normal.
//!
//! Per arm and tick:
//! 1. Each channel with a reference force above the dead band, or a measured force
//!    above it, gets one task row: the mean press speed of its pads as a
//!    function of the arm's joints 1–6 (pad Jacobians; pads weighted by their reading
//!    when the channel is in contact; before contact by how squarely they face the
//!    vertical embrace axis `embrace_axis_m`, where the partner is expected). In
//!    contact its commanded speed is the admittance law b = k · dead_band(ref −
//!    measured), capped at `max_pad_speed_m_per_s`: press while below the reference,
//!    back off above it, hold inside the dead band. Before contact (reading within the
//!    dead band, reference above it) it closes in at `approach_speed_m_per_s`, scaled
//!    by reference / `approach_full_force_raw` below that force when it is set.
//! 2. The rows are solved by damped least squares in three priority levels (see
//!    [`dls::solve_prioritised`]): channels in contact and the hand-separation row;
//!    then the approach of hand and distal forearm; then the approach of proximal
//!    forearm and upper arm. A lower level only gets joint motion that leaves the
//!    higher ones alone, so a channel at its force is not pushed on by neighbours still
//!    reaching for the partner. Integrated, the joint speeds form the arm's force
//!    offset, which is added to the reference motion.
//! 3. With no reference force on the arm (release) its offsets return straight to 0
//!    (the reference motion) at `release_speed_rad_per_s` per joint, with any part of
//!    that motion which would close the commanded hands' gap projected out; an arm
//!    whose whole step the hand check dropped moves by that return alone, made to
//!    open the gap (an opening reference could otherwise freeze the release).
//!    While tracking, near the other hand (clearance below `min_hand_distance_m` +
//!    3 cm) a fifth row holds the arm's share of the hand separation speed at 0, or
//!    pushes the hands apart below the minimum.
//! 4. Hard cap: if any pad of the arm, or any chest/back pad while the arm touches
//!    (a channel at `torso_cap_arm_contact_raw` or more), reads above
//!    `force_cap_raw`, every channel of the arm in contact backs off at
//!    `cap_backoff_speed_m_per_s` and none presses, whatever the reference; the
//!    arm's targets come to within `cap_motor_lead_rad` of the measured joints (the
//!    motors' push drops at once) and its hand-hold component does not unwind.
//! 5. Limits: offset steps are rate limited; the offset stops growing where the
//!    target would leave the position limits or lead the measured joint angle by more
//!    than `max_motor_lead_rad` (torque proxy; also the anti-windup); while a
//!    channel reads more than `over_reference_lead_raw` above its reference, the
//!    whole target (reference included) is held within that lead of the measured
//!    joints; the targets are
//!    clamped to the position limits and to one rate-limited step from the previous
//!    target; if the commanded hands' padded capsules come closer than
//!    `min_hand_distance_m` (and closer than before), the step of the arm(s) whose own
//!    step does that is shortened (halved, quartered, or dropped). With
//!    `hand_hold_in_offsets` the part of the reference motion held back goes into a
//!    per-joint hand-hold component next to the force offset (targets = reference +
//!    force offset + hand hold); it decays towards 0 at `release_speed_rad_per_s`
//!    (within the step and motor-lead limits) in ticks where the step with its decay
//!    leaves the commanded hands beyond `min_hand_distance_m` + 3 cm. On release it
//!    joins the force offset. With `yield_beyond_rate_limit` the joints held by a
//!    motor-lead bound are then brought within that lead of the measured angles even
//!    past the rate limit, unless that brings the hands under the minimum.
//! 6. Infeasible force: a channel still below its reference (by more than the dead
//!    band) whose pads pressed at less than half the commanded speed after all
//!    limits (or whose arm was capped) reports its shortfall ref − measured.
//! 7. With the opt-in `motor_lead_law` ([`crate::MotorLeadLaw`]) a tracking arm's
//!    channels in contact leave the task rows: each tick the targets' lead over the
//!    measured joints, along those channels' rows, is brought towards
//!    Kp⁻¹ (Σ rowᵀ f_ref + ∫ rowᵀ k_i (f_ref − f)) (the step joins the offset and goes
//!    through the same limits), the whole target is held within
//!    `max_motor_lead_rad` of the measured joints while the arm touches, the approach
//!    rows are solved one by one and summed ([`dls::solve_summed`], the hand row
//!    keeping its priority), and only the hand and distal forearm approach (the
//!    others' force is reported infeasible until they touch). A channel the law
//!    presses is infeasible when short and its wanted lead step was cut by half.

use nalgebra::{Point3, RowVector6, Vector3, Vector6};
use robots::{Channel, RobotModel, Side};
use serde::{Deserialize, Serialize};

use crate::config::RetargetConfig;
use crate::dls::{self, TaskMatrix, TaskVector};
use crate::error::{Error, Result};
use crate::hands::{self, HandShape};
use crate::limits::CommandLimits;
use crate::pads::{ChannelPads, LinkJacobian, arm_of, channel_pads};

/// Number of force sensors read by the controller.
pub const SENSOR_COUNT: usize = 61;
/// Number of commanded joints (joints 1–6 of each arm; joint 7 is held).
pub const COMMANDED: usize = 12;
/// Number of operator force channels.
pub const CHANNELS: usize = 8;

/// The hand-separation row is active below `min_hand_distance_m` + this (m).
const HAND_GUARD_M: f64 = 0.03;
/// Below the minimum, the hands are pushed apart at this rate times the deficit (1/s).
const HAND_RECOVERY_PER_S: f64 = 4.0;
/// Task row of the hand separation (rows 0–3: the arm's channels).
const HAND_ROW: usize = 4;
/// Least-squares weight of the hand-separation row relative to the pad rows.
const HAND_ROW_WEIGHT: f64 = 3.0;
/// A releasing arm near the other hand opens the hands' gap by at least this per
/// tick (m; 3 cm/s at 30 Hz): above the second-order closing of a full-speed step.
const RELEASE_OPENING_M: f64 = 1e-3;

/// What an arm is doing this tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// No reference force, no contact, no force offset: targets follow the reference.
    FollowMotion,
    /// Some channel of the arm has a reference force: wrapping towards it / tracking it.
    TrackForce,
    /// No reference force but contact or force offset left: opening.
    Release,
}

/// One control tick's inputs.
#[derive(Debug, Clone)]
pub struct TickInput {
    /// Tick period (s), > 0.
    pub dt: f64,
    /// Reference joint positions (rad): left joints 1–6, then right joints 1–6.
    pub reference_q: [f64; COMMANDED],
    /// Reference forces (raw counts, ≥ 0) in `robots::Channel::ALL` order.
    pub reference_force: [f64; CHANNELS],
    /// Raw readings of the 61 robot sensors (counts), in manifest order.
    pub measured: [f64; SENSOR_COUNT],
    /// Current joint state, one angle per model dof (rad).
    pub q: Vec<f64>,
}

/// One control tick's outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct TickOutput {
    /// Joint position targets (rad), same order as `TickInput::reference_q`.
    pub targets: [f64; COMMANDED],
    /// Reference force that could not be realised this tick because a limit was
    /// reached while the channel's force was below its reference (raw counts).
    pub infeasible: [f64; CHANNELS],
    /// Mode of the left and right arm.
    pub mode: [Mode; 2],
    /// True if any sensor read above the force cap this tick.
    pub capped: bool,
    /// Measured channel readings (max over each channel's pads, raw counts).
    pub channel_force: [f64; CHANNELS],
}

/// The retargeting and force-matching controller. Holds its integral state (force
/// offsets and previous targets) between ticks.
#[derive(Debug, Clone)]
pub struct Retargeter {
    model: RobotModel,
    config: RetargetConfig,
    commanded: [usize; COMMANDED],
    limits: CommandLimits,
    pads: [ChannelPads; CHANNELS],
    /// Sensors on neither arm (chest, back).
    body_sensors: Vec<usize>,
    /// Padded capsule of each hand, for the hand–hand clearance.
    hand_shapes: [HandShape; 2],
    /// Force offsets (rad), integrated from the force law.
    offset: [f64; COMMANDED],
    /// Hand-hold component (rad): the part of the reference motion the hand check
    /// held back (`hand_hold_in_offsets`); decays to 0 once the hands have room.
    hand_hold: [f64; COMMANDED],
    prev_target: Option<[f64; COMMANDED]>,
    prev_hand_distance: f64,
    /// Per arm: the hand check dropped its whole step in the last tick while it was
    /// releasing.
    release_blocked: [bool; 2],
    /// Per arm, joints 1–6: integral of the force error of the motor-lead law
    /// (N·m), see [`crate::MotorLeadLaw`].
    lead_integral: [Vector6<f64>; 2],
}

fn input_error(field: &'static str, reason: String) -> Error {
    Error::Input { field, reason }
}

fn finite_all(values: &[f64], field: &'static str) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(input_error(
            field,
            format!("element {i} is not finite ({})", values[i]),
        )),
        None => Ok(()),
    }
}

/// Mean of a channel's pad centres on the link carrying most of them.
fn hand_point(pads: &ChannelPads) -> Result<(usize, Point3<f64>)> {
    let mut best: Option<(usize, usize)> = None;
    for &l in &pads.links {
        let n = pads.links.iter().filter(|&&m| m == l).count();
        if best.is_none_or(|(_, bn)| n > bn) {
            best = Some((l, n));
        }
    }
    let (link, n) = best.ok_or_else(|| Error::Model {
        element: "hand channel".into(),
        reason: "no pads".into(),
    })?;
    let mut sum = Vector3::zeros();
    for (j, &l) in pads.links.iter().enumerate() {
        if l == link {
            sum += pads.poses[j].translation.vector;
        }
    }
    Ok((link, Point3::from(sum / n as f64)))
}

/// Weights of a channel's pads in its task row. In contact: each pad's reading above
/// `floor`, so only the loaded pads steer. Before contact: cos² of the angle between the pad's
/// outward normal and the horizontal direction to the embrace axis (pads facing away
/// get 0); if none faces it, the pad closest to facing it alone.
fn pad_weights(
    pads: &ChannelPads,
    pad_poses: &[nalgebra::Isometry3<f64>],
    measured: &[f64],
    floor: f64,
    contact: bool,
    axis: &[f64; 2],
) -> Vec<f64> {
    if contact {
        return pads
            .sensors
            .iter()
            .map(|&s| (measured[s] - floor).max(0.0))
            .collect();
    }
    let cosines: Vec<f64> = pad_poses
        .iter()
        .map(|pose| {
            let p = pose.translation.vector;
            let to_axis = Vector3::new(axis[0] - p.x, axis[1] - p.y, 0.0);
            let n = to_axis.norm();
            if n > 1e-9 {
                (pose.rotation * Vector3::z()).dot(&to_axis) / n
            } else {
                0.0
            }
        })
        .collect();
    let mut w: Vec<f64> = cosines.iter().map(|&c| c.max(0.0).powi(2)).collect();
    if w.iter().all(|&x| x <= 0.0) {
        let mut best = 0;
        for (j, &c) in cosines.iter().enumerate() {
            if c > cosines[best] {
                best = j;
            }
        }
        if let Some(x) = w.get_mut(best) {
            *x = 1.0;
        }
    }
    w
}

/// Dead band: zero inside ±db, shifted by db outside (continuous).
fn dead_band(e: f64, db: f64) -> f64 {
    if e > db {
        e - db
    } else if e < -db {
        e + db
    } else {
        0.0
    }
}

impl Retargeter {
    /// Builds the controller for `model`; validates `config` and checks that the
    /// model has 61 sensors, 8 non-empty channels and limits on every commanded joint.
    pub fn new(model: &RobotModel, config: RetargetConfig) -> Result<Self> {
        config.validate()?;
        let n_sensors = model.sensors().len();
        if n_sensors != SENSOR_COUNT {
            return Err(Error::Model {
                element: "sensors".into(),
                reason: format!("expected {SENSOR_COUNT} sensors, model has {n_sensors}"),
            });
        }
        let commanded = model.commanded_dofs();
        let limits = CommandLimits::new(model, &commanded, &config)?;
        let pads = channel_pads(model)?;
        let body_sensors = (0..n_sensors)
            .filter(|&s| model.sensors()[s].channel.is_none())
            .collect();
        let hand_points = [hand_point(&pads[0])?, hand_point(&pads[4])?];
        let hand_shapes = [
            HandShape::of_link(model, hand_points[0].0, hand_points[0].1),
            HandShape::of_link(model, hand_points[1].0, hand_points[1].1),
        ];
        Ok(Self {
            model: model.clone(),
            config,
            commanded,
            limits,
            pads,
            body_sensors,
            hand_shapes,
            offset: [0.0; COMMANDED],
            hand_hold: [0.0; COMMANDED],
            prev_target: None,
            prev_hand_distance: f64::INFINITY,
            release_blocked: [false; 2],
            lead_integral: [Vector6::zeros(); 2],
        })
    }

    /// The configuration in use.
    pub fn config(&self) -> &RetargetConfig {
        &self.config
    }

    /// Current offsets added to the reference motion (rad), target order: force
    /// offset plus hand-hold component.
    pub fn offsets(&self) -> [f64; COMMANDED] {
        std::array::from_fn(|k| self.offset[k] + self.hand_hold[k])
    }

    /// Current force offsets (rad), target order: the integrated force law alone.
    pub fn force_offsets(&self) -> [f64; COMMANDED] {
        self.offset
    }

    /// Current hand-hold component (rad), target order: the part of the reference
    /// motion the hand check holds back (see `hand_hold_in_offsets`).
    pub fn hand_hold(&self) -> [f64; COMMANDED] {
        self.hand_hold
    }

    /// Motor-lead law's integral of the force error per arm, joints 1–6 (N·m; zero
    /// while the law is off or the arm not tracking).
    pub fn lead_integral(&self) -> [[f64; 6]; 2] {
        self.lead_integral.map(|v| std::array::from_fn(|j| v[j]))
    }

    /// Forgets the force offsets and the previous targets (next tick starts from the
    /// measured joint state).
    pub fn reset(&mut self) {
        self.offset = [0.0; COMMANDED];
        self.hand_hold = [0.0; COMMANDED];
        self.prev_target = None;
        self.prev_hand_distance = f64::INFINITY;
        self.release_blocked = [false; 2];
        self.lead_integral = [Vector6::zeros(); 2];
    }

    fn validate_input(&self, input: &TickInput) -> Result<()> {
        if !(input.dt.is_finite() && input.dt > 0.0) {
            return Err(input_error(
                "dt",
                format!("must be finite and > 0, got {}", input.dt),
            ));
        }
        finite_all(&input.reference_q, "reference_q")?;
        finite_all(&input.reference_force, "reference_force")?;
        if let Some(i) = input.reference_force.iter().position(|&f| f < 0.0) {
            return Err(input_error(
                "reference_force",
                format!("element {i} is negative ({})", input.reference_force[i]),
            ));
        }
        finite_all(&input.measured, "measured")?;
        if input.q.len() != self.model.dof() {
            return Err(input_error(
                "q",
                format!(
                    "length {} but the model has {} dofs",
                    input.q.len(),
                    self.model.dof()
                ),
            ));
        }
        finite_all(&input.q, "q")
    }

    /// Clearance between the two hands' padded capsules at joint state `q` (m).
    fn hand_distance(&self, q: &[f64]) -> Result<f64> {
        let poses = self.model.link_poses(q)?;
        Ok(hands::clearance(
            &self.hand_shapes[0],
            &self.hand_shapes[1],
            &poses,
        ))
    }

    /// `targets` with the part of their step from `prev` that closes the hands' gap
    /// removed: the step minus its component along the gap's joint-space gradient
    /// (finite differences at `prev`), within the joint limits.
    fn project_hand_step(
        &self,
        q: &[f64],
        prev: &[f64; COMMANDED],
        targets: &[f64; COMMANDED],
        dt: f64,
    ) -> Result<[f64; COMMANDED]> {
        const EPS: f64 = 1e-5;
        let d0 = self.hand_distance(&self.with_targets(q, prev))?;
        let mut g = [0.0; COMMANDED];
        for (k, gk) in g.iter_mut().enumerate() {
            let mut t = *prev;
            t[k] += EPS;
            *gk = (self.hand_distance(&self.with_targets(q, &t))? - d0) / EPS;
        }
        let step: [f64; COMMANDED] = std::array::from_fn(|k| targets[k] - prev[k]);
        let closing: f64 = g.iter().zip(&step).map(|(a, b)| a * b).sum();
        let g2: f64 = g.iter().map(|a| a * a).sum();
        if closing >= 0.0 || g2 < 1e-12 {
            return Ok(*targets);
        }
        Ok(std::array::from_fn(|k| {
            let v = prev[k] + step[k] - closing / g2 * g[k];
            self.limits.clamp(k, v, prev[k], dt)
        }))
    }

    /// `q` with the commanded dofs replaced by `targets`.
    fn with_targets(&self, q: &[f64], targets: &[f64; COMMANDED]) -> Vec<f64> {
        let mut full = q.to_vec();
        for (k, &dof) in self.commanded.iter().enumerate() {
            full[dof] = targets[k];
        }
        full
    }

    /// Release (no reference force on the arm): the arm's offsets return straight to
    /// 0, i.e. to the reference motion (the operator's or the model's open posture),
    /// at `release_speed_rad_per_s` per joint. Not the force law's back-off: its
    /// minimum-norm joint motion about the contact swings the hand sideways, towards
    /// the other hand. The motor-lead bound is not applied (opening needs no more
    /// torque towards the contact). Near the other hand the part of the motion that
    /// would close the commanded hands' gap is projected out (gap and Jacobian at the
    /// previous targets, the configuration the hand check judges), so the two arms
    /// cannot lock each other's release. An arm whose whole step the hand check dropped
    /// in the last tick (an opening reference that passes the hands closer first froze
    /// the release there for good) leaves the reference's motion to its offsets and
    /// moves only by their return, made to open the gap by [`RELEASE_OPENING_M`].
    fn release_step(
        &self,
        arm: usize,
        cols: &[usize; 6],
        input: &TickInput,
        prev: &[f64; COMMANDED],
        dt: f64,
        offset: &[f64; COMMANDED],
    ) -> Result<[f64; 6]> {
        let cfg = &self.config;
        let base = 6 * arm;
        let mut v = Vector6::zeros();
        for j in 0..6 {
            let o = offset[base + j];
            let s = self.limits.step(base + j, dt);
            v[j] = -o.signum() * (cfg.release_speed_rad_per_s * dt).min(s).min(o.abs());
        }
        if v.iter().all(|x| *x == 0.0) {
            let mut o = [0.0; 6];
            o.copy_from_slice(&offset[base..base + 6]);
            return Ok(o);
        }
        let q_cmd = self.with_targets(&input.q, prev);
        let poses = self.model.link_poses(&q_cmd)?;
        if let Some(gap) = hands::closest(&self.hand_shapes[0], &self.hand_shapes[1], &poses)
            && gap.clearance < cfg.min_hand_distance_m + HAND_GUARD_M
        {
            let (mine, other) = if arm == 0 {
                (gap.on_first, gap.on_second)
            } else {
                (gap.on_second, gap.on_first)
            };
            let away = mine - other;
            if away.norm() > 1e-9 {
                let link = self.hand_shapes[arm].link;
                let origin = poses[link].translation.vector.into();
                let jac = LinkJacobian::new(&self.model, &q_cmd, link, origin, cols)?;
                let row = jac.normal_row(&mine, &away.normalize());
                let n2 = row.norm_squared();
                if n2 > 1e-12 && self.release_blocked[arm] {
                    // The hand check dropped this arm's whole step last tick: the
                    // offsets take up the reference's motion for now, and the target
                    // moves by their return alone, made to open the gap.
                    let opening = (row * v)[0];
                    if opening < RELEASE_OPENING_M {
                        v += row.transpose() * ((RELEASE_OPENING_M - opening) / n2);
                    }
                    let drift = Vector6::from_fn(|j, _| {
                        input.reference_q[base + j] + offset[base + j] - prev[base + j]
                    });
                    let mut out = [0.0; 6];
                    for j in 0..6 {
                        let s = self.limits.step(base + j, dt);
                        out[j] = offset[base + j] + v[j].clamp(-s, s) - drift[j];
                    }
                    return Ok(out);
                }
                let rate = (row * v)[0];
                if rate < 0.0 && n2 > 1e-12 {
                    v -= row.transpose() * (rate / n2);
                }
            }
        }
        let mut out = [0.0; 6];
        for j in 0..6 {
            let s = self.limits.step(base + j, dt);
            out[j] = offset[base + j] + v[j].clamp(-s, s);
        }
        Ok(out)
    }

    /// One tick of the motor-lead law on `arm`: the joint step (rad) that brings
    /// the targets' lead over the measured joints, along the rows of the channels in
    /// contact (`contact`: channel of the arm, reference, reading), a share
    /// 1 − exp(−dt / τ) of the way to Kp⁻¹ (Σ rowᵀ f_ref + integral); and the press
    /// speed each row wants from it (m/s), for the infeasibility report; and the
    /// updated integral.
    #[allow(clippy::too_many_arguments)]
    fn lead_step(
        &self,
        arm: usize,
        law: &crate::MotorLeadLaw,
        rows: &TaskMatrix,
        contact: &[(usize, f64, f64)],
        input: &TickInput,
        prev: &[f64; COMMANDED],
        dt: f64,
    ) -> (Vector6<f64>, Vec<(usize, f64)>, Vector6<f64>) {
        let cfg = &self.config;
        let base = 6 * arm;
        let gain = law.sensor_gain_n_per_count;
        let mut tau = Vector6::zeros();
        let mut integral = self.lead_integral[arm];
        for &(i, r, m) in contact {
            let row = rows.row(i).transpose();
            tau += row * (r * gain);
            integral +=
                row * (law.integral_gain_per_s * dead_band(r - m, cfg.dead_band_raw) * gain * dt);
        }
        // Anti-windup: no more integral than the motors' torque at the lead bound.
        for j in 0..6 {
            let max = law.stiffness_nm_per_rad[j] * cfg.max_motor_lead_rad[j];
            integral[j] = integral[j].clamp(-max, max);
        }
        let lead_error = Vector6::from_fn(|j, _| {
            let k = base + j;
            let wanted = (tau[j] + integral[j]) / law.stiffness_nm_per_rad[j];
            wanted - (prev[k] - input.q[self.commanded[k]])
        });
        // Projected onto the contact rows' span (damped, as the solver's rows).
        let mut jc = TaskMatrix::zeros();
        for &(i, _, _) in contact {
            jc.set_row(i, &rows.row(i));
        }
        let step = dls::solve(&jc, &(jc * lead_error), cfg.dls_damping_m)
            * (1.0 - (-dt / law.lead_time_constant_s).exp());
        let want = contact
            .iter()
            .map(|&(i, _, _)| (i, (rows.row(i) * step)[0] / dt))
            .collect();
        (step, want, integral)
    }

    /// One control tick. Errors on malformed input; never panics.
    pub fn tick(&mut self, input: &TickInput) -> Result<TickOutput> {
        self.validate_input(input)?;
        let cfg = &self.config;
        let dt = input.dt;
        let db = cfg.dead_band_raw;
        let measured = &input.measured;

        let prev = match self.prev_target {
            Some(p) => p,
            None => {
                let mut p = [0.0; COMMANDED];
                for (k, &dof) in self.commanded.iter().enumerate() {
                    p[k] = self.limits.clamp_position(k, input.q[dof]);
                }
                self.prev_hand_distance = self.hand_distance(&self.with_targets(&input.q, &p))?;
                p
            }
        };

        let mut channel_force = [0.0; CHANNELS];
        for (c, f) in channel_force.iter_mut().enumerate() {
            *f = self.pads[c].reading(measured);
        }
        let over_cap = |sensors: &[usize]| sensors.iter().any(|&s| measured[s] > cfg.force_cap_raw);
        let body_capped = over_cap(&self.body_sensors);
        // A torso pad over the cap: with `torso_cap_backoff` the arms that touch the
        // partner back off; otherwise they hold (no channel presses harder, the force
        // law may loosen). An arm that touches nothing cannot be loading the pad.
        let touches = |arm: usize| {
            channel_force[4 * arm..4 * arm + 4]
                .iter()
                .any(|&f| f >= cfg.torso_cap_arm_contact_raw)
        };
        let torso_capped: [bool; 2] = std::array::from_fn(|arm| body_capped && touches(arm));
        let torso_hold = torso_capped.map(|c| c && !cfg.torso_cap_backoff);
        let mut arm_capped = torso_capped.map(|c| c && cfg.torso_cap_backoff);
        for (c, ch) in Channel::ALL.iter().enumerate() {
            if over_cap(&self.pads[c].sensors) {
                arm_capped[arm_of(*ch)] = true;
            }
        }
        let capped = body_capped || arm_capped[0] || arm_capped[1];

        let poses = self.model.link_poses(&input.q)?;
        let axis = cfg.embrace_axis_m;
        // With `hand_row_on_targets` the hand row works on the commanded hands
        // (previous targets), the pose the hand check below judges: in contact the
        // targets lead the measured joints, so the commanded hands can be at the
        // minimum (and every step dropped) while the real ones are still apart.
        let q_cmd = if cfg.hand_row_on_targets {
            self.with_targets(&input.q, &prev)
        } else {
            input.q.clone()
        };
        let poses_cmd = self.model.link_poses(&q_cmd)?;
        let hand_gap = hands::closest(&self.hand_shapes[0], &self.hand_shapes[1], &poses_cmd);
        // On release the hand-hold component joins the force offset (both return to
        // the reference together); while tracking they are kept apart, so what the
        // hand check held back can unwind without the force law's integral.
        let total = self.offsets();
        let mut base_offset = self.offset;
        let mut base_hold = self.hand_hold;
        let mut decayed = self.hand_hold;
        let mut new_offset = self.offset;
        let mut rows = [TaskMatrix::zeros(), TaskMatrix::zeros()];
        let mut wanted = [[0.0f64; 4]; 2];
        // Channels whose press the motor-lead law sets (their `wanted` may be < 0
        // while short of the force: a lead past the wanted one unwinding).
        let mut by_lead = [[false; 4]; 2];
        // Channels asked for force that the motor-lead law does not move towards it.
        let mut unpursued = [[false; 4]; 2];
        let mut mode = [Mode::FollowMotion; 2];
        // Per commanded joint: the motor-lead bound that holds it this tick, if any.
        let mut lead_bound: [Option<f64>; COMMANDED] = [None; COMMANDED];

        for (arm, side) in [Side::Left, Side::Right].into_iter().enumerate() {
            let dofs = self.model.arm_dofs(side);
            let cols = [dofs[0], dofs[1], dofs[2], dofs[3], dofs[4], dofs[5]];
            let base = 6 * arm;
            let mut b = TaskVector::zeros();
            // Priority levels: rows of channels in contact (and the hand row) first;
            // then the approach of the parts that wrap (hand, distal forearm); then the
            // approach of the parts near the shoulder. A lower level only gets joint
            // motion that leaves the levels above alone, so a channel at its force is
            // not pushed on by neighbours still reaching, and an upper arm that cannot
            // reach the partner does not steer the hand.
            let mut level = [0u8; dls::ROWS];
            let mut any_wants = false;
            let mut any_contact = false;
            let mut jacobians: Vec<(usize, LinkJacobian)> = Vec::new();
            // Motor-lead law: (channel of the arm, reference, reading above the floor)
            // of each channel in contact.
            let lead_law = cfg.motor_lead_law.as_ref().filter(|_| !arm_capped[arm]);
            let mut lead_rows: Vec<(usize, f64, f64)> = Vec::new();
            // Press speed limit of this arm's channels in contact. Holding on a torso
            // over-cap: the force law may loosen, not press. Within `cap_taper_raw`
            // below the cap the press slows with the margin left on the arm's most
            // loaded channel (the foam's lag lets a full-speed press overshoot the cap).
            let press_max = if torso_hold[arm] {
                0.0
            } else if cfg.cap_taper_raw > 0.0 {
                let peak = channel_force[4 * arm..4 * arm + 4]
                    .iter()
                    .copied()
                    .fold(0.0, f64::max);
                cfg.max_pad_speed_m_per_s
                    * ((cfg.force_cap_raw - peak) / cfg.cap_taper_raw).clamp(0.0, 1.0)
            } else {
                cfg.max_pad_speed_m_per_s
            };
            for i in 0..4 {
                let c = 4 * arm + i;
                let r = input.reference_force[c];
                let m = channel_force[c];
                let wants = r > db;
                // `contact_above_common_mode`: what all the channel's pads read alike
                // is the robot's own foam, not a body.
                let floor = if cfg.contact_above_common_mode {
                    self.pads[c].floor(measured)
                } else {
                    0.0
                };
                let contact = m - floor > db;
                any_wants |= wants;
                any_contact |= contact;
                let speed = if arm_capped[arm] {
                    if !contact {
                        continue;
                    }
                    -cfg.cap_backoff_speed_m_per_s
                } else if contact && lead_law.is_some() && !torso_hold[arm] {
                    // Set through the motors' lead below; the row only keeps the
                    // approach rows off this channel. The force tracked is the
                    // channel's reading, as the admittance law's (the reference's
                    // channels are readings too); the floor only decides contact.
                    lead_rows.push((i, r, m));
                    0.0
                } else if contact {
                    (cfg.admittance_gain_m_per_s_per_count * dead_band(r - m, db))
                        .clamp(-cfg.max_pad_speed_m_per_s, press_max)
                } else if wants && !torso_hold[arm] && i >= 2 && lead_law.is_some() {
                    // Under the motor-lead law only the wrapping parts (hand, distal
                    // forearm) close in: the parts near the shoulder steered the whole
                    // arm towards a partner they could not reach (retarget/NOTES.md,
                    // session 21). Their force is reported unrealised.
                    unpursued[arm][i] = true;
                    continue;
                } else if wants && !torso_hold[arm] {
                    // Not touching yet: close the gap at the approach speed (the
                    // admittance gain is sized for the stiff loaded contact and would
                    // crawl through free space).
                    let full = cfg.approach_full_force_raw;
                    if full > 0.0 {
                        cfg.approach_speed_m_per_s * (r / full).min(1.0)
                    } else {
                        cfg.approach_speed_m_per_s
                    }
                } else {
                    continue;
                };
                let pads = &self.pads[c];
                let pad_poses: Vec<_> = (0..pads.sensors.len())
                    .map(|j| poses[pads.links[j]] * pads.poses[j])
                    .collect();
                let weights = pad_weights(pads, &pad_poses, measured, floor, contact, &axis);
                let mut row = RowVector6::zeros();
                let mut weight_sum = 0.0;
                for (j, &w) in weights.iter().enumerate() {
                    if w <= 0.0 {
                        continue;
                    }
                    let link = pads.links[j];
                    if !jacobians.iter().any(|(l, _)| *l == link) {
                        let origin = poses[link].translation.vector.into();
                        jacobians.push((
                            link,
                            LinkJacobian::new(&self.model, &input.q, link, origin, &cols)?,
                        ));
                    }
                    let jac = jacobians
                        .iter()
                        .find(|(l, _)| *l == link)
                        .map(|(_, jac)| jac)
                        .ok_or_else(|| Error::Model {
                            element: format!("link {link}"),
                            reason: "missing Jacobian".into(),
                        })?;
                    let pose = pad_poses[j];
                    let normal: Vector3<f64> = pose.rotation * Vector3::z();
                    // In contact a pad presses along its normal. Before contact, with
                    // `approach_towards_axis`, it heads horizontally for the embrace
                    // axis: along its own normal a hand reaching past the partner's
                    // side sweeps past it.
                    let press = if contact || arm_capped[arm] || !cfg.approach_towards_axis {
                        normal
                    } else {
                        let p = pose.translation.vector;
                        let to_axis = Vector3::new(axis[0] - p.x, axis[1] - p.y, 0.0);
                        let n = to_axis.norm();
                        if n > 1e-9 { to_axis / n } else { normal }
                    };
                    row += jac.normal_row(&pose.translation.vector.into(), &press) * w;
                    weight_sum += w;
                }
                if weight_sum > 0.0 {
                    level[i] = if contact || arm_capped[arm] {
                        0
                    } else if i < 2 {
                        1
                    } else {
                        2
                    };
                    rows[arm].set_row(i, &(row / weight_sum));
                    b[i] = speed;
                    wanted[arm][i] = speed;
                }
            }
            // Hands near each other: a fifth row keeps this arm's share of the hand
            // separation speed at ≥ 0 (pushing apart below the minimum), weighted so
            // the pad rows work around it instead of through it.
            if let Some(gap) = hand_gap
                && (any_wants || any_contact)
                && gap.clearance < cfg.min_hand_distance_m + HAND_GUARD_M
            {
                let (mine, other) = if arm == 0 {
                    (gap.on_first, gap.on_second)
                } else {
                    (gap.on_second, gap.on_first)
                };
                let away = mine - other;
                if away.norm() > 1e-9 {
                    let away = away.normalize();
                    let link = self.hand_shapes[arm].link;
                    let origin = poses_cmd[link].translation.vector.into();
                    let jac = LinkJacobian::new(&self.model, &q_cmd, link, origin, &cols)?;
                    let deficit = (cfg.min_hand_distance_m - gap.clearance).max(0.0);
                    let speed =
                        (0.5 * HAND_RECOVERY_PER_S * deficit).min(cfg.max_pad_speed_m_per_s);
                    rows[arm].set_row(HAND_ROW, &(jac.normal_row(&mine, &away) * HAND_ROW_WEIGHT));
                    b[HAND_ROW] = speed * HAND_ROW_WEIGHT;
                }
            }
            mode[arm] = if any_wants && !arm_capped[arm] {
                Mode::TrackForce
            } else if any_contact || total[base..base + 6].iter().any(|o| *o != 0.0) {
                Mode::Release
            } else {
                Mode::FollowMotion
            };
            if mode[arm] != Mode::TrackForce {
                self.lead_integral[arm] = Vector6::zeros();
            }
            // A capped arm backs off through the force law below, whatever the mode.
            if mode[arm] == Mode::Release && !arm_capped[arm] {
                // Both offsets return together, as one (keeping the hand-hold part
                // while the arm still touched measured slower releases).
                base_offset[base..base + 6].copy_from_slice(&total[base..base + 6]);
                base_hold[base..base + 6].fill(0.0);
                decayed[base..base + 6].fill(0.0);
                new_offset[base..base + 6]
                    .copy_from_slice(&self.release_step(arm, &cols, input, &prev, dt, &total)?);
                continue;
            }
            // Hand-hold decay: towards 0 at the release speed (within one step), but
            // not so that the target leads the measured angle by more than the motor
            // lead (or leaves the position limits) where it did not already. Whether
            // the decay is taken depends on the hand check below.
            for j in 0..6 {
                let k = base + j;
                let h = self.hand_hold[k];
                // The cap overrides the reference: held-back reference motion does not
                // unwind into a pad over the cap.
                if h == 0.0 || arm_capped[arm] || torso_hold[arm] {
                    continue;
                }
                let r = input.reference_q[k];
                let qm = input.q[self.commanded[k]];
                let lead = cfg.max_motor_lead_rad[j];
                let d = (cfg.release_speed_rad_per_s * dt)
                    .min(self.limits.step(k, dt))
                    .min(h.abs());
                let o = self.offset[k];
                decayed[k] = if h > 0.0 {
                    let floor = self.limits.lower[k].max(qm - lead) - r - o;
                    (h - d).max(floor.min(h))
                } else {
                    let ceil = self.limits.upper[k].min(qm + lead) - r - o;
                    (h + d).min(ceil.max(h))
                };
            }
            // Offset bounds per joint (anti-windup): the offset stops growing where the
            // target would leave the position limits or lead the measured angle past
            // the motor-saturation proxy.
            let mut lo = [0.0; 6];
            let mut hi = [0.0; 6];
            for j in 0..6 {
                let k = base + j;
                let r = input.reference_q[k];
                let qm = input.q[self.commanded[k]];
                let lead = cfg.max_motor_lead_rad[j];
                // Room left by the hand-hold component, decayed or not (the hand
                // check below picks one).
                let (h, hd) = (self.hand_hold[k], decayed[k]);
                hi[j] = self.limits.upper[k].min(qm + lead) - r - h.max(hd);
                lo[j] = self.limits.lower[k].max(qm - lead) - r - h.min(hd);
            }
            // A channel far over its reference: see `over_reference_lead_raw`.
            // Under the motor-lead law the lead is the force: a reference posture
            // that runs into the partner must not add its own, so a tracking arm's
            // whole target stays within the lead bound of the measured joints.
            let over_reference = (lead_law.is_some()
                && mode[arm] == Mode::TrackForce
                && !lead_rows.is_empty())
                || cfg.over_reference_lead_raw > 0.0
                    && any_wants
                    && (0..4).any(|i| {
                        let c = 4 * arm + i;
                        channel_force[c] > input.reference_force[c] + cfg.over_reference_lead_raw
                    });
            // Joints pinned at a bound are taken out of the task and it is solved again,
            // so the free joints do the work instead of half a motion that no longer
            // points anywhere useful.
            let mut task = rows[arm];
            // The motor-lead law sets the contact rows' lead itself, each tick: the
            // approach rows are solved without them (a hand closing in through the
            // elbow loads the forearm, which the law then relieves).
            for &(i, _, _) in &lead_rows {
                task.row_mut(i).fill(0.0);
            }
            let solve = |task: &TaskMatrix| {
                if lead_law.is_some() {
                    dls::solve_summed(task, &b, HAND_ROW, cfg.dls_damping_m)
                } else {
                    dls::solve_prioritised(task, &b, &level, cfg.dls_damping_m)
                }
            };
            let mut dq: Vector6<f64> = solve(&task);
            for _ in 0..3 {
                let mut pinned = false;
                for j in 0..6 {
                    let o = self.offset[base + j];
                    let want = dq[j] * dt;
                    let room = if want > 0.0 { hi[j] - o } else { lo[j] - o };
                    if want != 0.0
                        && room * want.signum() < 0.5 * want.abs()
                        && task.column(j).iter().any(|v| *v != 0.0)
                    {
                        task.column_mut(j).fill(0.0);
                        pinned = true;
                    }
                }
                if !pinned {
                    break;
                }
                dq = solve(&task);
            }
            match lead_law {
                Some(law) if mode[arm] == Mode::TrackForce && !lead_rows.is_empty() => {
                    let (step, want, integral) =
                        self.lead_step(arm, law, &rows[arm], &lead_rows, input, &prev, dt);
                    self.lead_integral[arm] = integral;
                    dq += step / dt;
                    for (i, w) in want {
                        wanted[arm][i] = w;
                        by_lead[arm][i] = true;
                    }
                }
                _ => self.lead_integral[arm] = Vector6::zeros(),
            }
            for j in 0..6 {
                let k = base + j;
                let o = self.offset[k];
                let s = self.limits.step(k, dt);
                let step = (dq[j] * dt).clamp(-s, s);
                let mut next = o + step;
                if step > 0.0 && next > hi[j] {
                    next = o.max(hi[j]);
                } else if step < 0.0 && next < lo[j] {
                    next = o.min(lo[j]);
                }
                // Over the cap the motors stop pushing at once: the target comes to
                // within the cap lead of the measured angle (the hold does not decay
                // on a capped arm, so `decayed` is the one in the target). Pressing
                // harder than asked, they push no harder than the torque proxy
                // allows, whatever the reference posture asks (judged with the
                // decayed hold: should the hand check keep the old one, the lead
                // exceeds the bound by that tick's decay).
                let lead = if arm_capped[arm] {
                    (cfg.cap_motor_lead_rad >= 0.0).then_some(cfg.cap_motor_lead_rad)
                } else {
                    over_reference.then_some(cfg.max_motor_lead_rad[j])
                };
                if let Some(lead) = lead {
                    lead_bound[k] = Some(lead);
                    let qm = input.q[self.commanded[k]];
                    let t = input.reference_q[k] + next + decayed[k];
                    next += t.clamp(qm - lead, qm + lead) - t;
                }
                new_offset[k] = next;
            }
        }

        let targets_with = |hold: &[f64; COMMANDED]| -> [f64; COMMANDED] {
            std::array::from_fn(|k| {
                self.limits.clamp(
                    k,
                    input.reference_q[k] + new_offset[k] + hold[k],
                    prev[k],
                    dt,
                )
            })
        };
        let violates = |d: f64| d < cfg.min_hand_distance_m && d < self.prev_hand_distance;

        // Hand–hand distance, from forward kinematics of the commanded targets. A step
        // that brings the hands closer than the minimum, and closer than before, is
        // shortened — only for the arm(s) whose own step does that, so an arm that opens
        // or backs off is never held up by the other (holding both deadlocked the
        // release when the commanded hands were near the minimum).
        //
        // The hand-hold component decays only in a step that, decay included (both
        // arms', else one arm's), leaves the hands beyond min distance + the hand
        // row's guard: so it unwinds once the hands have room and stays while the
        // reference keeps closing them. (Decaying whenever the check passes also
        // unwound the hold at the minimum distance, where the force offsets took it
        // over and the released arm's return closed the hands' gap: 0.25 m
        // operator-blend release 1.07 s; retarget/NOTES.md.)
        let decay_ok = |d: f64| d >= cfg.min_hand_distance_m + HAND_GUARD_M;
        let mut hold = decayed;
        let mut targets = targets_with(&hold);
        let mut distance = self.hand_distance(&self.with_targets(&input.q, &targets))?;
        if decayed != base_hold && !decay_ok(distance) {
            let arm_decays =
                |arm: usize| decayed[6 * arm..6 * arm + 6] != base_hold[6 * arm..6 * arm + 6];
            // One arm's decay alone, when both decay (with only one decaying, that was
            // the step just tried); then no decay.
            let mut candidates = Vec::with_capacity(3);
            if arm_decays(0) && arm_decays(1) {
                for arm in 0..2 {
                    let mut h = base_hold;
                    h[6 * arm..6 * arm + 6].copy_from_slice(&decayed[6 * arm..6 * arm + 6]);
                    candidates.push(h);
                }
            }
            candidates.push(base_hold);
            for h in candidates {
                hold = h;
                targets = targets_with(&hold);
                distance = self.hand_distance(&self.with_targets(&input.q, &targets))?;
                if hold == base_hold || decay_ok(distance) {
                    break;
                }
            }
        }
        let mut dropped = [false; 2];
        if cfg.hand_step_projection && violates(distance) {
            let projected = self.project_hand_step(&input.q, &prev, &targets, dt)?;
            let d = self.hand_distance(&self.with_targets(&input.q, &projected))?;
            if !violates(d) {
                for k in 0..COMMANDED {
                    targets[k] = projected[k];
                    if cfg.hand_hold_in_offsets {
                        hold[k] = targets[k] - input.reference_q[k] - new_offset[k];
                    }
                }
                distance = d;
            }
        }
        if violates(distance) {
            let mut approaching = [false; 2];
            for (arm, a) in approaching.iter_mut().enumerate() {
                let mut t = prev;
                t[6 * arm..6 * arm + 6].copy_from_slice(&targets[6 * arm..6 * arm + 6]);
                *a = violates(self.hand_distance(&self.with_targets(&input.q, &t))?);
            }
            if !approaching[0] && !approaching[1] {
                // Only the two steps together close the gap: shorten both.
                approaching = [true; 2];
            }
            let mut alpha = [1.0; 2];
            for trial in [0.5, 0.25, 0.0] {
                for (arm, a) in alpha.iter_mut().enumerate() {
                    if approaching[arm] {
                        *a = trial;
                    }
                }
                let mut t = prev;
                for k in 0..COMMANDED {
                    t[k] = prev[k] + alpha[k / 6] * (targets[k] - prev[k]);
                }
                distance = self.hand_distance(&self.with_targets(&input.q, &t))?;
                if !violates(distance) {
                    break;
                }
            }
            if violates(distance) {
                alpha = [0.0; 2];
                distance = self.prev_hand_distance;
            }
            dropped = alpha.map(|a| a == 0.0);
            for k in 0..COMMANDED {
                let a = alpha[k / 6];
                targets[k] = prev[k] + a * (targets[k] - prev[k]);
                new_offset[k] = base_offset[k] + a * (new_offset[k] - base_offset[k]);
                if cfg.hand_hold_in_offsets && a < 1.0 {
                    // The hand-hold component records where the held target is
                    // relative to reference + force offset, so a reference that keeps
                    // bringing the hands together is held back, not chased: otherwise
                    // target and reference + offsets part ways and every later step
                    // (also the hand row's push apart) is the same violating one,
                    // frozen.
                    hold[k] = targets[k] - input.reference_q[k] - new_offset[k];
                }
            }
        }

        // Yield: the bound arms' targets come to within their lead of the measured
        // joints, past the rate limit if need be (only towards the measured angle),
        // unless that brings the hands closer than allowed.
        if cfg.yield_beyond_rate_limit && lead_bound.iter().any(Option::is_some) {
            let mut yielded = targets;
            for (k, bound) in lead_bound.iter().enumerate() {
                if let Some(lead) = *bound {
                    let qm = input.q[self.commanded[k]];
                    let t = targets[k].max(qm - lead).min(qm + lead);
                    yielded[k] = self.limits.clamp_position(k, t);
                }
            }
            if yielded != targets {
                let d = self.hand_distance(&self.with_targets(&input.q, &yielded))?;
                if !violates(d) {
                    for k in 0..COMMANDED {
                        new_offset[k] += yielded[k] - targets[k];
                    }
                    targets = yielded;
                    distance = d;
                }
            }
        }

        // Infeasibility: still below the reference, but the pads could not press
        // at (half) the commanded speed after the limits, or the arm was capped.
        let mut infeasible = [0.0; CHANNELS];
        for arm in 0..2 {
            let base = 6 * arm;
            let mut moved = Vector6::zeros();
            for j in 0..6 {
                let k = base + j;
                moved[j] = (new_offset[k] + hold[k] - base_offset[k] - base_hold[k]) / dt;
            }
            let achieved = rows[arm] * moved;
            for i in 0..4 {
                let c = 4 * arm + i;
                let shortfall = input.reference_force[c] - channel_force[c];
                if shortfall <= db {
                    continue;
                }
                let w = wanted[arm][i];
                let short_of_wanted = if by_lead[arm][i] {
                    w > 0.0 && achieved[i] < 0.5 * w
                } else {
                    achieved[i] < 0.5 * w
                };
                let blocked =
                    arm_capped[arm] || torso_hold[arm] || unpursued[arm][i] || short_of_wanted;
                if blocked {
                    infeasible[c] = shortfall;
                }
            }
        }

        self.offset = new_offset;
        self.hand_hold = hold;
        self.prev_target = Some(targets);
        self.prev_hand_distance = distance;
        self.release_blocked = std::array::from_fn(|a| dropped[a] && mode[a] == Mode::Release);
        Ok(TickOutput {
            targets,
            infeasible,
            mode,
            capped,
            channel_force,
        })
    }
}
