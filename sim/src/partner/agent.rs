//! `Partner`: a spawned body plus the phase machine that drives it through one
//! behaviour, reacting physically to the robot (stops at contact, arms blocked by
//! the robot's body, squeezes harder when squeezed).

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::PhysicsWorld;
use serde::{Deserialize, Serialize};

use super::behaviour::{Behaviour, GroundTruth, Phase, TrialPlan};
use super::body::{ADDUCTION, ELBOW, FLEXION, KEYPOINT_COUNT, PartnerBody, SegmentPose};
use super::observation::{CONTACT_THRESHOLD_N, Observation, Senses};
use super::segments::Side;
use super::spec::{PartnerSpec, WrapStyle, check_range};
use crate::Result;

/// Where a partner stands at the start: ground position (m) and facing direction
/// (rad about +z; π faces −x, towards a robot at the origin).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartPose {
    pub x_m: f64,
    pub y_m: f64,
    pub facing_rad: f64,
}

impl Default for StartPose {
    fn default() -> Self {
        Self::standard()
    }
}

impl StartPose {
    /// Mid-hip 2 m in front of the robot on the x axis, facing it.
    pub fn standard() -> Self {
        Self::facing_robot(2.0)
    }

    /// Mid-hip `distance_m` in front of the robot on the x axis, facing it.
    pub fn facing_robot(distance_m: f64) -> Self {
        Self {
            x_m: distance_m,
            y_m: 0.0,
            facing_rad: std::f64::consts::PI,
        }
    }

    /// Checks that every value is finite.
    pub fn validate(&self) -> Result<()> {
        check_range("start.x_m", self.x_m, -100.0, 100.0, "m")?;
        check_range("start.y_m", self.y_m, -100.0, 100.0, "m")?;
        check_range("start.facing_rad", self.facing_rad, -10.0, 10.0, "rad")
    }

    /// The ground pose (z = 0, rotation about z).
    pub fn isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(self.x_m, self.y_m, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.facing_rad),
        )
    }
}

/// One trial: which behaviour, and the seed of its trial noise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trial {
    pub behaviour: Behaviour,
    pub seed: u64,
}

/// Last motor command sent to the arms (index 0 right, 1 left): inward targets (rad)
/// and torque limits (N·m) for flexion, adduction, elbow.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArmCommand {
    pub target_rad: [[f64; 3]; 2],
    pub max_torque_nm: [[f64; 3]; 2],
}

/// Torque fractions (of the body's maximal torques) per activity. Flexion always
/// uses `FLEXION_TORQUE`, enough to hold the raised arm against gravity.
const FLEXION_TORQUE: f64 = 0.6;
const POSTURE_TORQUE: f64 = 0.25;
const WRAP_TORQUE: f64 = 0.2;
const RELEASE_TORQUE: f64 = 0.06;
/// Squeeze ramp-up time (s).
const SQUEEZE_RAMP_S: f64 = 0.3;
/// Felt robot force (N) at which the partner's answer reaches 76 % (tanh 1) of its
/// maximum: squeeze = strength · (1 + response_gain · tanh(felt / this)). Bounded, so
/// a partner and an operator who both match each other cannot run away.
pub const RESPONSE_REFERENCE_N: f64 = 100.0;
/// Arm contact force that stops the approach even without torso contact (N).
pub const ARM_STOP_FORCE_N: f64 = 10.0;
/// Chest gap at which the no-contact hug stops walking (m).
pub const NO_CONTACT_GAP_M: f64 = 0.12;
/// Chest gap below which the partner does not step on before the arms are up (m).
pub const ARMS_UP_GAP_M: f64 = 0.25;
/// Chest gap below which the approach slows down (m), and the fraction of the walking
/// speed left at arrival.
pub const SLOWDOWN_GAP_M: f64 = 0.3;
pub const ARRIVAL_SPEED_FRACTION: f64 = 0.3;
/// Longest approach (m): a partner who finds nothing stops here and hugs the air.
pub const MAX_WALK_M: f64 = 3.0;
/// Torso drive force limit while walking or standing, per kg of body mass (N/kg).
pub const WALK_FORCE_N_PER_KG: f64 = 3.0;
/// How far ahead of the contact point the torso may lean while pressing (m).
const PRESS_REACH_M: f64 = 0.15;
/// Wrap speed, relative to the free wrap, of an arm near or touching the robot.
const NEAR_WRAP_RATE: f64 = 0.25;
/// The no-contact embrace closes this many times slower than a hug's wrap.
const NO_CONTACT_WRAP_SLOWDOWN: f64 = 2.0;
/// Opening rate of the no-contact reflex while an arm touches (rad/s).
const REFLEX_RATE: f64 = 1.5;

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

fn lerp3(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
    std::array::from_fn(|i| a[i] + (b[i] - a[i]) * s)
}

/// Inward arm postures (flexion, adduction, elbow; rad).
const REST: [f64; 3] = [0.0, 0.0, 0.0];

/// Shoulder flexion of the raised arms and of the embrace. Under: arms ~30° below
/// horizontal, around the robot's torso. Over: arms lifted high, then lowered onto
/// the robot's shoulders while closing.
fn flexion_for(wrap: WrapStyle) -> (f64, f64) {
    match wrap {
        WrapStyle::Under => (1.05, 1.05),
        WrapStyle::Over => (1.9, 1.45),
    }
}

/// Arms up and wide open, ready to embrace.
fn raised(wrap: WrapStyle) -> [f64; 3] {
    [flexion_for(wrap).0, -0.7, 0.3]
}

/// A tight embrace target, well inside any robot: blocked arms press with the torque
/// limit, which is what makes the squeeze a physical force.
fn wrapped(wrap: WrapStyle) -> [f64; 3] {
    [flexion_for(wrap).1, 0.9, 2.0]
}

/// A synthetic partner acting in a physics world.
#[derive(Debug, Clone)]
pub struct Partner {
    spec: PartnerSpec,
    trial: Trial,
    plan: TrialPlan,
    body: PartnerBody,
    phase: Phase,
    phase_start_s: f64,
    truth: GroundTruth,
    last_t: Option<f64>,
    drive_target_m: f64,
    contact_walked_m: Option<f64>,
    release_walked_m: f64,
    squeeze: f64,
    arm_from: [[f64; 3]; 2],
    openness: [f64; 2],
    frozen: [Option<[f64; 3]>; 2],
    wrap_progress: [f64; 2],
    arm_from_wrap: [[f64; 3]; 2],
    paused_once: bool,
    command: ArmCommand,
}

impl Partner {
    /// Validates `spec` and `start`, builds the body in `world` and plans the trial.
    /// The world's gravity is the caller's business (rapier's default is −y; hugbench
    /// uses −z).
    pub fn spawn(
        world: &mut PhysicsWorld,
        spec: &PartnerSpec,
        start: StartPose,
        trial: &Trial,
    ) -> Result<Partner> {
        start.validate()?;
        let body = PartnerBody::spawn(world, spec, start.isometry())?;
        let plan = TrialPlan::draw(&spec.habits, trial.behaviour, trial.seed);
        let phase = if trial.behaviour == Behaviour::DoingNothing {
            Phase::Idle
        } else {
            Phase::Waiting
        };
        let mut partner = Partner {
            spec: spec.clone(),
            trial: *trial,
            squeeze: plan.squeeze_strength,
            plan,
            body,
            phase,
            phase_start_s: 0.0,
            truth: GroundTruth::default(),
            last_t: None,
            drive_target_m: 0.0,
            contact_walked_m: None,
            release_walked_m: 0.0,
            arm_from: [REST; 2],
            openness: [0.0; 2],
            frozen: [None; 2],
            wrap_progress: [0.0; 2],
            arm_from_wrap: [REST; 2],
            paused_once: false,
            command: ArmCommand::default(),
        };
        partner.command_arms(world, [REST; 2], [POSTURE_TORQUE; 2]);
        Ok(partner)
    }

    /// Removes the partner's bodies, colliders and joints from `world`.
    pub fn despawn(self, world: &mut PhysicsWorld) {
        self.body.despawn(world);
    }

    /// The spec this partner was built from.
    pub fn spec(&self) -> &PartnerSpec {
        &self.spec
    }

    /// The trial (behaviour and seed).
    pub fn trial(&self) -> &Trial {
        &self.trial
    }

    /// The concrete numbers of this trial.
    pub fn plan(&self) -> &TrialPlan {
        &self.plan
    }

    /// The body (handles, geometry, low-level motor access).
    pub fn body(&self) -> &PartnerBody {
        &self.body
    }

    /// Current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Ground-truth event times so far.
    pub fn ground_truth(&self) -> &GroundTruth {
        &self.truth
    }

    /// Last arm command.
    pub fn arm_command(&self) -> &ArmCommand {
        &self.command
    }

    /// Current squeeze level: fraction of maximal adduction/elbow torque the partner
    /// wants while holding (preferred strength plus its answer to the robot).
    pub fn squeeze_level(&self) -> f64 {
        self.squeeze
    }

    /// Senses the robot after a step: contact forces always; the chest gap while
    /// approaching and the arms' proximity while embracing, the phases that use them
    /// (otherwise those fields keep their defaults; [`Observation::measure`] gives
    /// everything).
    pub fn observe(&self, world: &PhysicsWorld) -> Observation {
        let senses = Senses {
            chest_gap: matches!(self.phase, Phase::Approaching | Phase::PausedArmsRaised),
            arm_proximity: matches!(self.phase, Phase::Wrapping | Phase::Holding),
        };
        Observation::measure_with(world, &self.body, senses)
    }

    /// Segment poses for rendering.
    pub fn segment_poses(&self, world: &PhysicsWorld) -> Vec<SegmentPose> {
        self.body.segment_poses(world)
    }

    /// BODY_25 keypoints 1–8 (neck, right shoulder/elbow/wrist, left
    /// shoulder/elbow/wrist, mid-hip) in world coordinates (m).
    pub fn keypoints_3d(&self, world: &PhysicsWorld) -> [Point3<f64>; KEYPOINT_COUNT] {
        self.body.keypoints_3d(world)
    }

    /// Centre of the chest front surface in the world.
    pub fn torso_front(&self, world: &PhysicsWorld) -> Point3<f64> {
        self.body.chest_front(world)
    }

    /// Inward angles (flexion, adduction, elbow) of both arms, right first.
    pub fn arm_angles(&self, world: &PhysicsWorld) -> [[f64; 3]; 2] {
        [
            self.body.arm_angles(world, Side::Right),
            self.body.arm_angles(world, Side::Left),
        ]
    }

    fn enter(&mut self, phase: Phase, t: f64) {
        self.phase = phase;
        self.phase_start_s = t;
        self.arm_from = self.command.target_rad;
    }

    /// Advances the phase machine to trial time `t` (s since spawn) and sets the
    /// motors. Call once per physics step (30 Hz works too, with coarser timing).
    pub fn act(&mut self, world: &mut PhysicsWorld, t: f64, obs: &Observation) {
        let dt = self.last_t.map_or(0.0, |l| (t - l).max(0.0));
        self.last_t = Some(t);
        let p = self.plan.clone();
        let wrap = self.spec.habits.wrap;
        let walked = self.body.walked_m(world);
        let walked = if walked.is_finite() {
            walked
        } else {
            self.drive_target_m
        };
        let mass = self.spec.body.weight_kg;
        let walk_force = WALK_FORCE_N_PER_KG * mass;
        let no_contact = p.behaviour == Behaviour::HuggingWithoutContact;
        let since = t - self.phase_start_s;

        // --- phase transitions ---
        match self.phase {
            Phase::Idle | Phase::Done => {}
            Phase::Waiting => {
                if t >= p.start_delay_s {
                    if p.behaviour.walks() {
                        self.truth.walk_start_s = Some(t);
                        self.drive_target_m = walked;
                        self.enter(Phase::Approaching, t);
                    } else {
                        self.truth.arm_raise_start_s = Some(t);
                        self.enter(Phase::RaisingArms, t);
                    }
                }
            }
            Phase::Approaching => {
                // Arms rise after the habitual delay, or earlier when the robot is
                // close enough that they would not be up in time.
                let gap = obs.chest_gap_m.unwrap_or(f64::INFINITY);
                let raise_gap = p.walk_speed_m_s * p.arm_raise_duration_s + ARMS_UP_GAP_M;
                if let Some(w0) = self.truth.walk_start_s
                    && self.truth.arm_raise_start_s.is_none()
                    && (t >= w0 + p.arm_raise_delay_s || gap <= raise_gap)
                {
                    self.truth.arm_raise_start_s = Some(t);
                }
                let raised_now = self
                    .truth
                    .arm_raise_start_s
                    .is_some_and(|s| t >= s + p.arm_raise_duration_s);
                if raised_now && self.truth.arm_raise_end_s.is_none() {
                    self.truth.arm_raise_end_s = Some(t);
                }
                let touching = obs.torso_in_contact() || obs.robot_force_n > ARM_STOP_FORCE_N;
                let gap_reached =
                    no_contact && obs.chest_gap_m.is_some_and(|g| g <= NO_CONTACT_GAP_M);
                if touching && !no_contact {
                    self.truth.contact_s = Some(t);
                    self.contact_walked_m = Some(walked);
                    self.start_wrap(t);
                } else if touching || gap_reached || walked >= MAX_WALK_M - 1e-3 {
                    // Stop (backing off a little if touching).
                    self.drive_target_m = self.body.stopping_point(walked, p.walk_speed_m_s)
                        - if touching { 0.05 } else { 0.0 };
                    self.start_wrap(t);
                } else if p.behaviour == Behaviour::DelayAfterRaisingArms
                    && raised_now
                    && !self.paused_once
                {
                    self.paused_once = true;
                    self.drive_target_m = self.body.stopping_point(walked, p.walk_speed_m_s);
                    self.enter(Phase::PausedArmsRaised, t);
                }
            }
            Phase::RaisingArms => {
                if since >= p.arm_raise_duration_s {
                    self.truth.arm_raise_end_s = Some(t);
                    self.start_wrap(t);
                }
            }
            Phase::PausedArmsRaised => {
                if since >= p.pause_s {
                    // Keep the raised posture as the starting point of the approach.
                    self.phase = Phase::Approaching;
                    self.phase_start_s = t;
                }
            }
            Phase::Wrapping => {
                // Squeeze once both arms have closed (blocked by the robot, or the
                // embrace complete); give up waiting after three wrap durations.
                let closed = |k: usize| {
                    self.wrap_progress[k] >= 1.0
                        || obs.arm_force_n([Side::Right, Side::Left][k]) > ARM_STOP_FORCE_N
                };
                let done = if no_contact {
                    since >= NO_CONTACT_WRAP_SLOWDOWN * p.wrap_duration_s
                } else {
                    (since >= p.wrap_duration_s && closed(0) && closed(1))
                        || since >= 3.0 * p.wrap_duration_s
                };
                if done {
                    self.truth.squeeze_start_s = Some(t);
                    self.enter(Phase::Holding, t);
                }
            }
            Phase::Holding => {
                if since >= p.hold_s {
                    self.truth.release_start_s = Some(t);
                    self.release_walked_m = walked;
                    self.drive_target_m = walked;
                    self.enter(Phase::Releasing, t);
                }
            }
            Phase::Releasing => {
                if since >= p.release_duration_s {
                    self.truth.step_back_start_s = Some(t);
                    let next = if p.behaviour.walks() {
                        Phase::SteppingBack
                    } else {
                        Phase::LoweringArms
                    };
                    self.enter(next, t);
                }
            }
            Phase::SteppingBack => {
                let back_done = self.drive_target_m <= self.release_walked_m - p.step_back_m + 1e-9;
                if back_done && since >= p.arm_raise_duration_s {
                    self.truth.done_s = Some(t);
                    self.enter(Phase::Done, t);
                }
            }
            Phase::LoweringArms => {
                if since >= p.arm_raise_duration_s {
                    self.truth.done_s = Some(t);
                    self.enter(Phase::Done, t);
                }
            }
        }

        // --- squeeze answer to the robot (first-order lag) ---
        let wanted = (p.squeeze_strength
            * (1.0 + p.response_gain * (obs.felt_squeeze_n / RESPONSE_REFERENCE_N).tanh()))
        .clamp(0.0, 1.0);
        if self.phase == Phase::Holding {
            let a = (dt / p.response_time_s).min(1.0);
            self.squeeze += (wanted - self.squeeze) * a;
        } else {
            self.squeeze = p.squeeze_strength;
        }

        // --- torso drive ---
        let since = t - self.phase_start_s;
        match self.phase {
            Phase::Approaching => {
                // Nobody walks into the robot with the arms still down: hold the
                // step until they are up.
                let arms_up = self.truth.arm_raise_end_s.is_some();
                let near = obs.chest_gap_m.is_some_and(|g| g <= ARMS_UP_GAP_M);
                // Slow down over the last steps, as people do before an embrace.
                let slow = obs.chest_gap_m.map_or(1.0, |g| {
                    (g / SLOWDOWN_GAP_M).clamp(ARRIVAL_SPEED_FRACTION, 1.0)
                });
                let v = if arms_up || !near {
                    p.walk_speed_m_s * slow
                } else {
                    0.0
                };
                self.drive_target_m = (self.drive_target_m + v * dt).min(MAX_WALK_M);
                self.body
                    .set_drive(world, self.drive_target_m, v, walk_force);
            }
            Phase::Wrapping | Phase::Holding if self.contact_walked_m.is_some() => {
                let c = self.contact_walked_m.unwrap_or(walked);
                let target = (walked + 0.25).min(c + PRESS_REACH_M);
                self.body.set_drive(world, target, 0.0, p.chest_press_n);
            }
            Phase::SteppingBack => {
                let end = self.release_walked_m - p.step_back_m;
                self.drive_target_m = (self.drive_target_m - p.walk_speed_m_s * dt).max(end);
                let v = if self.drive_target_m > end {
                    -p.walk_speed_m_s
                } else {
                    0.0
                };
                self.body
                    .set_drive(world, self.drive_target_m, v, walk_force);
            }
            _ => self
                .body
                .set_drive(world, self.drive_target_m, 0.0, walk_force),
        }

        // --- arms ---
        let measured = self.arm_angles(world);
        let mut targets = [REST; 2];
        let mut levels = [POSTURE_TORQUE; 2];
        for (k, side) in [Side::Right, Side::Left].into_iter().enumerate() {
            let (target, level) = match self.phase {
                Phase::Idle | Phase::Done => (REST, POSTURE_TORQUE),
                Phase::Waiting
                | Phase::Approaching
                | Phase::PausedArmsRaised
                | Phase::RaisingArms => {
                    let s = self
                        .truth
                        .arm_raise_start_s
                        .map_or(0.0, |s0| smoothstep((t - s0) / p.arm_raise_duration_s));
                    (lerp3(REST, raised(wrap), s), POSTURE_TORQUE)
                }
                Phase::Wrapping | Phase::Holding => {
                    if no_contact {
                        // Close slowly; freeze an arm where it is once it comes near
                        // the robot, and open it further on any touch.
                        if obs.arm_near_robot[k] && self.frozen[k].is_none() {
                            self.frozen[k] = Some(measured[k]);
                        }
                        if obs.arm_force_n(side) > CONTACT_THRESHOLD_N {
                            self.openness[k] = (self.openness[k] + REFLEX_RATE * dt).min(1.0);
                        }
                        let s_slow =
                            smoothstep(since / (NO_CONTACT_WRAP_SLOWDOWN * p.wrap_duration_s));
                        let mut w = self.frozen[k].unwrap_or_else(|| {
                            let s = if self.phase == Phase::Wrapping {
                                s_slow
                            } else {
                                1.0
                            };
                            lerp3(self.arm_from[k], wrapped(wrap), s)
                        });
                        w[ADDUCTION] -= self.openness[k];
                        w[ELBOW] = (w[ELBOW] - 0.5 * self.openness[k]).max(0.0);
                        (w, WRAP_TORQUE)
                    } else {
                        // Close gently once the robot is near: the wrap slows to a
                        // quarter so the arms meet the robot at a hug's speed.
                        let rate = if obs.arm_approaching_robot[k]
                            || obs.arm_force_n(side) > CONTACT_THRESHOLD_N
                        {
                            NEAR_WRAP_RATE
                        } else {
                            1.0
                        };
                        self.wrap_progress[k] =
                            (self.wrap_progress[k] + rate * dt / p.wrap_duration_s).min(1.0);
                        let target = lerp3(
                            self.arm_from_wrap[k],
                            wrapped(wrap),
                            smoothstep(self.wrap_progress[k]),
                        );
                        if self.phase == Phase::Holding {
                            let ramp = smoothstep(since / SQUEEZE_RAMP_S);
                            (target, WRAP_TORQUE + (self.squeeze - WRAP_TORQUE) * ramp)
                        } else {
                            (target, WRAP_TORQUE)
                        }
                    }
                }
                Phase::Releasing => {
                    let s = smoothstep(since / p.release_duration_s);
                    (lerp3(self.arm_from[k], raised(wrap), s), RELEASE_TORQUE)
                }
                Phase::SteppingBack | Phase::LoweringArms => {
                    let s = smoothstep(since / p.arm_raise_duration_s);
                    (lerp3(self.arm_from[k], REST, s), POSTURE_TORQUE)
                }
            };
            targets[k] = target;
            levels[k] = level;
        }
        self.command_arms(world, targets, levels);
    }

    fn start_wrap(&mut self, t: f64) {
        if self.truth.arm_raise_start_s.is_none() {
            self.truth.arm_raise_start_s = Some(t);
        }
        if self.truth.arm_raise_end_s.is_none() {
            self.truth.arm_raise_end_s = Some(t);
        }
        self.truth.wrap_start_s = Some(t);
        self.enter(Phase::Wrapping, t);
        self.arm_from_wrap = self.arm_from;
    }

    fn command_arms(&mut self, world: &mut PhysicsWorld, targets: [[f64; 3]; 2], levels: [f64; 2]) {
        let max = self.body.max_torque_nm();
        for (k, side) in [Side::Right, Side::Left].into_iter().enumerate() {
            let torque = [
                FLEXION_TORQUE * max[FLEXION],
                levels[k] * max[ADDUCTION],
                levels[k] * max[ELBOW],
            ];
            self.body.set_arm(world, side, targets[k], torque);
            self.command.target_rad[k] = targets[k];
            self.command.max_torque_nm[k] = torque;
        }
    }
}
