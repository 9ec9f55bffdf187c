//! One trial: the robot world, a partner performing one behaviour, the overhead
//! camera, the sensor model and a controller (the scripted operator, or any other
//! [`Controller`]) whose reference posture and forces go through
//! `retarget::Retargeter` to the robot's motors.
//!
//! Loop: physics at [`SimConfig::dt_s`] (240 Hz by default; any rate that divides the
//! 30 Hz frame into whole steps), the partner observing and acting every physics step;
//! every [`substeps`] steps (30 Hz, [`SUBSTEPS`](crate::conventions::SUBSTEPS) at 240 Hz) one frame: mean pad forces →
//! [`SensorModel`] → raw counts; partner keypoints → [`Camera`] → pixels; the
//! controller's [`Command`] → retargeter → 12 joint targets → motors. Frame k's
//! arrays hold what was observed at the end of frame k and the commands sent then.
//!
//! Random streams are derived from the episode seed by purpose (partner trial noise,
//! start jitter, camera, sensors; the operator seeds its own), so an episode is a pure
//! function of (model, spec, behaviour, config, seed).

use nalgebra::{Point3, UnitQuaternion};
use rand_chacha::ChaCha8Rng;
use rapier3d::prelude::ColliderHandle;
use retarget::{RetargetConfig, Retargeter, TickInput};
use robots::{Channel, RobotModel, SENSOR_COUNT};
use serde::{Deserialize, Serialize};

use crate::camera::{Camera, CameraConfig, Keypoint, POSE_DOFS, to_dofs};
use crate::conventions::SAMPLE_DT;
use crate::error::{Error, Result};
use crate::operator::{OperatorConfig, OperatorEvents, ScriptedOperator};
use crate::partner::spec::check_range;
use crate::partner::stats::{rng_stream, std_normal};
use crate::partner::{
    Behaviour, GroundTruth, KEYPOINT_COUNT, Partner, PartnerSpec, Phase, SegmentShape, StartPose,
    Trial,
};
use crate::robot::{RobotWorld, SimConfig};
use crate::sensor::{SensorConfig, SensorModel};

/// RNG stream ids derived from the episode seed.
pub mod stream {
    /// Seed of the partner's trial noise.
    pub const PARTNER_TRIAL: u64 = 0x4550_5452; // "EPTR"
    /// Start-pose jitter.
    pub const START: u64 = 0x4550_5354; // "EPST"
    /// Camera noise, misses and swaps.
    pub const CAMERA: u64 = 0x4550_4341; // "EPCA"
    /// Sensor noise.
    pub const SENSOR: u64 = 0x4550_5345; // "EPSE"
    /// Seed of the scripted operator.
    pub const OPERATOR: u64 = 0x4550_4f50; // "EPOP"
}

/// Physics steps per 30 Hz frame at time step `dt_s`, if the frame is a whole
/// number (1–1000) of steps.
pub fn substeps(dt_s: f64) -> Option<u32> {
    let n = (SAMPLE_DT / dt_s).round();
    ((1.0..=1000.0).contains(&n) && (n * dt_s - SAMPLE_DT).abs() < 1e-9).then_some(n as u32)
}

/// A u64 seed derived from (seed, purpose): the first draw of that named stream.
pub fn derive_seed(seed: u64, purpose: u64) -> u64 {
    use rand::Rng;
    rng_stream(seed, purpose).next_u64()
}

/// Everything an episode needs besides the robot, the partner and the seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EpisodeConfig {
    /// Robot physics.
    pub sim: SimConfig,
    /// Force-sensor model.
    pub sensor: SensorConfig,
    /// Overhead camera and pose estimator.
    pub camera: CameraConfig,
    /// Retargeting controller.
    pub retarget: RetargetConfig,
    /// Scripted operator (used by [`run_episode`]).
    pub operator: OperatorConfig,
    /// Nominal partner start.
    pub start: StartPose,
    /// Uniform jitter of the start position along x and y (± m).
    pub start_jitter_m: f64,
    /// Uniform jitter of the start facing (± rad).
    pub facing_jitter_rad: f64,
    /// Hard limit on the episode length (s).
    pub max_duration_s: f64,
    /// Time recorded after both the partner and the controller are done (s).
    pub tail_s: f64,
    /// Length of behaviours that never finish on their own (doing nothing) (s).
    pub idle_duration_s: f64,
    /// Keep a [`FrameRecord`] per frame (for rendering; costs memory).
    pub record_frames: bool,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        Self {
            sim: SimConfig::default(),
            sensor: SensorConfig::default(),
            camera: CameraConfig::default(),
            retarget: RetargetConfig::default(),
            operator: OperatorConfig::default(),
            start: StartPose::standard(),
            start_jitter_m: 0.05,
            facing_jitter_rad: 0.05,
            max_duration_s: 30.0,
            tail_s: 0.5,
            idle_duration_s: 6.0,
            record_frames: false,
        }
    }
}

impl EpisodeConfig {
    /// Checks every part; errors name the field.
    pub fn validate(&self) -> Result<()> {
        self.sim.validate()?;
        self.sensor.validate()?;
        self.camera.validate()?;
        self.retarget.validate()?;
        self.operator.validate()?;
        self.start.validate()?;
        check_range("episode.start_jitter_m", self.start_jitter_m, 0.0, 1.0, "m")?;
        check_range(
            "episode.facing_jitter_rad",
            self.facing_jitter_rad,
            0.0,
            1.0,
            "rad",
        )?;
        check_range(
            "episode.max_duration_s",
            self.max_duration_s,
            0.1,
            600.0,
            "s",
        )?;
        check_range("episode.tail_s", self.tail_s, 0.0, 60.0, "s")?;
        check_range(
            "episode.idle_duration_s",
            self.idle_duration_s,
            0.1,
            600.0,
            "s",
        )?;
        if substeps(self.sim.dt_s).is_none() {
            return Err(Error::Invalid {
                field: "sim.dt_s".into(),
                reason: format!(
                    "{} s does not divide the {SAMPLE_DT} s frame into whole steps",
                    self.sim.dt_s
                ),
            });
        }
        if (self.sensor.sample_dt_s - crate::conventions::SAMPLE_DT).abs() > 1e-12 {
            return Err(Error::Invalid {
                field: "sensor.sample_dt_s".into(),
                reason: format!("episodes sample at {} s", crate::conventions::SAMPLE_DT),
            });
        }
        Ok(())
    }
}

/// What a controller sees at one 30 Hz frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameObs {
    /// Frame index (0-based).
    pub frame: usize,
    /// Time at the end of the frame (s since the episode start).
    pub t_s: f64,
    /// Frame period (s).
    pub dt_s: f64,
    /// The camera's keypoints (BODY_25 1–8; missed ones (0, 0, confidence 0)).
    pub keypoints: [Keypoint; KEYPOINT_COUNT],
    /// The 16 pose DoFs of those keypoints (pixels).
    pub pose: [f64; POSE_DOFS],
    /// Raw readings of the 61 sensors.
    pub sensors: [u8; SENSOR_COUNT],
    /// Measured joint angles, one per model dof (rad).
    pub q: Vec<f64>,
    /// Horizontal distance from the robot's origin to the partner's mid-hip (m), as
    /// a person beside the robot sees it. Ground truth: learned controllers should
    /// use `pose` instead (the paper's model only saw the image).
    pub partner_distance_m: Option<f64>,
}

/// A controller's answer: reference posture and forces for the retargeter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Reference joints 1–6, left arm then right (rad).
    pub reference_q: [f64; 12],
    /// Reference channel forces, `robots::Channel::ALL` order (raw counts, ≥ 0).
    pub reference_force: [f64; 8],
}

/// Anything that drives the robot through the retargeter, one call per frame: the
/// scripted operator, or a learned model in closed loop.
pub trait Controller {
    /// The command for this frame.
    fn tick(&mut self, obs: &FrameObs) -> Result<Command>;
    /// Short name, for metadata.
    fn name(&self) -> &str;
    /// Whether the controller has finished its interaction (the episode may end once
    /// the partner is done too). Defaults to "always done" (the partner decides).
    fn finished(&self) -> bool {
        true
    }
}

impl Controller for Box<dyn Controller + '_> {
    fn tick(&mut self, obs: &FrameObs) -> Result<Command> {
        (**self).tick(obs)
    }
    fn name(&self) -> &str {
        (**self).name()
    }
    fn finished(&self) -> bool {
        (**self).finished()
    }
}

/// Pose of one body for rendering: position (m) and unit quaternion (w, x, y, z).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseRecord {
    pub position_m: [f64; 3],
    pub quaternion_wxyz: [f64; 4],
}

impl PoseRecord {
    fn from_iso(iso: &nalgebra::Isometry3<f64>) -> Self {
        let q: UnitQuaternion<f64> = iso.rotation;
        let t = iso.translation.vector;
        Self {
            position_m: [t.x, t.y, t.z],
            quaternion_wxyz: [q.w, q.i, q.j, q.k],
        }
    }
}

/// One partner segment for rendering.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentRecord {
    /// Segment name (`Torso`, `Head`, `RightUpperArm`, …).
    pub kind: String,
    pub pose: PoseRecord,
    /// Shape in the segment frame: `capsule` (a, b, radius), `round_box` (half
    /// extents, corner radius) or `ball` (radius); metres.
    pub shape: ShapeRecord,
}

/// Serialisable copy of [`SegmentShape`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeRecord {
    Capsule {
        a: [f64; 3],
        b: [f64; 3],
        radius: f64,
    },
    RoundBox {
        half_extents: [f64; 3],
        corner_radius: f64,
    },
    Ball {
        radius: f64,
    },
}

fn shape_record(s: &SegmentShape) -> ShapeRecord {
    let p = |p: &Point3<f64>| [p.x, p.y, p.z];
    match s {
        SegmentShape::Capsule { a, b, radius } => ShapeRecord::Capsule {
            a: p(a),
            b: p(b),
            radius: *radius,
        },
        SegmentShape::RoundBox {
            half_extents,
            corner_radius,
        } => ShapeRecord::RoundBox {
            half_extents: [half_extents.x, half_extents.y, half_extents.z],
            corner_radius: *corner_radius,
        },
        SegmentShape::Ball { radius } => ShapeRecord::Ball { radius: *radius },
    }
}

/// Everything about one frame, for rendering and debugging.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameRecord {
    pub t_s: f64,
    /// World pose of every robot model link (model link order).
    pub links: Vec<PoseRecord>,
    /// Partner segments.
    pub segments: Vec<SegmentRecord>,
    /// Partner keypoints in the world (m), BODY_25 1–8.
    pub keypoints_3d: Vec<[f64; 3]>,
    /// Camera keypoints (x px, y px, confidence).
    pub keypoints_px: Vec<[f64; 3]>,
    /// Raw sensor readings.
    pub sensors: Vec<u8>,
    /// Controller reference posture (rad) and forces (raw).
    pub reference_q: Vec<f64>,
    pub reference_force: Vec<f64>,
    /// Joint targets sent to the motors (rad).
    pub targets: Vec<f64>,
    /// Measured joint angles (rad, per dof).
    pub q: Vec<f64>,
    /// Partner phase.
    pub partner_phase: Phase,
}

/// Ground-truth event times of an episode.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EpisodeEvents {
    /// The partner's own phase events (arm raise, contact, release, …).
    pub partner: GroundTruth,
    /// The scripted operator's actions (`None` for other controllers).
    pub operator: Option<OperatorEvents>,
    /// First frame time with any pad at or above the contact threshold (s).
    pub first_contact_s: Option<f64>,
    /// Last frame time with any pad at or above it (s).
    pub last_contact_s: Option<f64>,
}

/// A pad counts as touched in a frame when its raw reading reaches this.
pub const CONTACT_RAW: u8 = 10;

/// Summary statistics of an episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSummary {
    /// Frames recorded.
    pub frames: usize,
    /// Simulated duration (s).
    pub duration_s: f64,
    /// Largest raw reading per sensor.
    pub peak_sensor_raw: Vec<u8>,
    /// Frames in which each sensor read at least [`CONTACT_RAW`].
    pub contact_frames: Vec<u32>,
    /// Time of each sensor's first contact frame (s).
    pub first_contact_s: Vec<Option<f64>>,
    /// Frames in which any channel of the left / right arm read at least [`CONTACT_RAW`].
    pub arm_contact_frames: [u32; 2],
    /// Frames in which both arms did.
    pub both_arms_contact_frames: u32,
    /// Largest measured channel reading (max over the channel's pads), per channel.
    pub peak_channel_raw: [f64; 8],
    /// Largest reference force the controller asked, per channel (raw).
    pub peak_reference_raw: [f64; 8],
    /// Distance walked by the partner at its first contact with the robot (m).
    pub walked_at_first_contact_m: Option<f64>,
    /// Largest change of any commanded joint target over the episode (rad).
    pub joint_travel_rad: f64,
    /// Whether the episode hit `max_duration_s` before everyone was done.
    pub timed_out: bool,
    /// The episode's largest reading: when, where and what pressed it (`None`
    /// while every reading is 0).
    #[serde(default)]
    pub peak: Option<PeakContact>,
    /// The same for [`EpisodeOutput::robot_pressed`]: the largest reading the robot is
    /// answerable for.
    #[serde(default)]
    pub robot_peak: Option<PeakContact>,
    /// Contact force on each link's bare foam (link colliders between or beyond pads,
    /// which no sensor reads), summed over the frames' last physics steps (N·frames),
    /// one entry per model link (the torso's is its unpadded lower body and edges).
    /// With [`EpisodeSummary::arm_pad_force_sum_n`]: the share of the arms' contact
    /// that the sensors miss (see [`EpisodeSummary::unsensed_arm_share`]).
    #[serde(default)]
    pub foam_force_sum_by_link_n: Vec<f64>,
    /// The same summed over the arm links (all but the torso), N·frames.
    #[serde(default)]
    pub arm_foam_force_sum_n: f64,
    /// Contact force on the arm pads, summed the same way (N·frames).
    #[serde(default)]
    pub arm_pad_force_sum_n: f64,
}

impl EpisodeSummary {
    /// Share of the arms' contact force that landed on bare foam, unsensed; `None`
    /// if the arms touched nothing.
    pub fn unsensed_arm_share(&self) -> Option<f64> {
        self.unsensed_share_of(self.arm_foam_force_sum_n)
    }

    /// Share of the arms' contact force on link `link`'s bare foam; `None` if the arms
    /// touched nothing or the link is not in the summary.
    pub fn unsensed_link_share(&self, link: usize) -> Option<f64> {
        self.unsensed_share_of(*self.foam_force_sum_by_link_n.get(link)?)
    }

    fn unsensed_share_of(&self, foam_n: f64) -> Option<f64> {
        let all = self.arm_foam_force_sum_n + self.arm_pad_force_sum_n;
        (all > 0.0).then(|| foam_n / all)
    }
}

/// The first frame at which the episode's largest raw reading was reached.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PeakContact {
    /// Frame time (s).
    pub t_s: f64,
    /// Sensor name.
    pub sensor: String,
    /// Raw reading.
    pub raw: u8,
    /// What pressed that pad hardest during the frame's physics steps: a partner
    /// segment (`Torso`, `Head`, `RightUpperArm`, …), `other` (a collider that is not
    /// the partner's), or `None` when nothing touched it then (a reading from the
    /// foam's lag or the robot's own deformation). Judged over every step, not only
    /// the last: an impact can bounce off within one 30 Hz frame.
    pub pressed_by: Option<String>,
    /// The partner's phase at that frame.
    pub partner_phase: Phase,
}

/// The result of one episode; per-frame arrays at 30 Hz.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeOutput {
    /// 16 pose DoFs (pixels) per frame.
    pub pose: Vec<[f64; POSE_DOFS]>,
    /// 8 keypoint confidences per frame.
    pub pose_conf: Vec<[f64; KEYPOINT_COUNT]>,
    /// 61 raw sensor readings per frame.
    pub sensors: Vec<[u8; SENSOR_COUNT]>,
    /// Per frame, the 61 readings of the contact the robot is answerable for: without
    /// what the partner's own arm segments pressed onto the robot's chest and back
    /// pads (on the arm pads every push counts), and without the self-deformation
    /// false positives, which press on nobody (same foam lag and noise draw). Not
    /// stored in datasets.
    pub robot_pressed: Vec<[u8; SENSOR_COUNT]>,
    /// 12 joint commands (the retargeter's targets, rad) per frame.
    pub joints: Vec<[f64; 12]>,
    /// 8 controller reference forces (raw) per frame.
    pub operator: Vec<[f64; 8]>,
    /// Per frame and channel, the reference force the retargeter could not realise
    /// (`retarget::TickOutput::infeasible`: reference − measured channel force while a
    /// limit stopped the press; 0 otherwise), raw counts. Not stored in datasets.
    pub infeasible: Vec<[f64; 8]>,
    /// Ground-truth events.
    pub events: EpisodeEvents,
    /// Summary statistics.
    pub summary: EpisodeSummary,
    /// The per-frame records, if `record_frames`.
    pub records: Option<Vec<FrameRecord>>,
    /// Physics steps taken (for speed accounting).
    pub physics_steps: u64,
}

impl EpisodeOutput {
    /// An episode with no frames yet (frame records kept if `record_frames`).
    pub fn empty(record_frames: bool) -> EpisodeOutput {
        EpisodeOutput {
            pose: Vec::new(),
            pose_conf: Vec::new(),
            sensors: Vec::new(),
            robot_pressed: Vec::new(),
            joints: Vec::new(),
            operator: Vec::new(),
            infeasible: Vec::new(),
            events: EpisodeEvents::default(),
            summary: EpisodeSummary {
                frames: 0,
                duration_s: 0.0,
                peak_sensor_raw: vec![0; SENSOR_COUNT],
                contact_frames: vec![0; SENSOR_COUNT],
                first_contact_s: vec![None; SENSOR_COUNT],
                arm_contact_frames: [0; 2],
                both_arms_contact_frames: 0,
                peak_channel_raw: [0.0; 8],
                peak_reference_raw: [0.0; 8],
                walked_at_first_contact_m: None,
                joint_travel_rad: 0.0,
                timed_out: false,
                peak: None,
                robot_peak: None,
                foam_force_sum_by_link_n: Vec::new(),
                arm_foam_force_sum_n: 0.0,
                arm_pad_force_sum_n: 0.0,
            },
            records: record_frames.then(Vec::new),
            physics_steps: 0,
        }
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.pose.len()
    }
}

/// Per pad, the collider that pressed it hardest during the current frame's physics
/// steps, and that force (N).
type FramePressers = [Option<(ColliderHandle, f64)>; SENSOR_COUNT];

/// Folds the last physics step's pad contacts into `pressers`: only pads that carry
/// force are looked up. Returns that step's pad forces (N).
fn note_pressers(world: &RobotWorld, pressers: &mut FramePressers) -> [f64; SENSOR_COUNT] {
    let f = world.pad_forces_n();
    for (i, slot) in pressers.iter_mut().enumerate() {
        if f[i] <= 0.0 {
            continue;
        }
        if let Some((h, n)) = world
            .pad_contacts(i)
            .into_iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            && slot.is_none_or(|(_, best)| n > best)
        {
            *slot = Some((h, n));
        }
    }
    f
}

/// What pressed sensor `i` hardest during the frame (see [`PeakContact`]).
fn pressed_by(pressers: &FramePressers, partner: &Partner, i: usize) -> Option<String> {
    let (other, _) = pressers[i]?;
    let segment = partner
        .body()
        .colliders()
        .iter()
        .find(|(h, _)| *h == other)
        .map(|(_, kind)| format!("{kind:?}"));
    Some(segment.unwrap_or_else(|| "other".to_string()))
}

/// Runs one episode with the scripted operator (seeded from `seed`).
pub fn run_episode(
    model: &RobotModel,
    spec: &PartnerSpec,
    behaviour: Behaviour,
    cfg: &EpisodeConfig,
    seed: u64,
) -> Result<EpisodeOutput> {
    let mut op = ScriptedOperator::new(model, &cfg.operator, derive_seed(seed, stream::OPERATOR))?;
    let mut out = run_with_controller(model, spec, behaviour, cfg, seed, &mut op)?;
    out.events.operator = Some(*op.events());
    Ok(out)
}

/// The partner's start pose with the configured jitter.
pub fn jittered_start(cfg: &EpisodeConfig, seed: u64) -> StartPose {
    let mut rng: ChaCha8Rng = rng_stream(seed, stream::START);
    let mut u = || (2.0 * std_normal(&mut rng).tanh()).clamp(-1.0, 1.0);
    StartPose {
        x_m: cfg.start.x_m + cfg.start_jitter_m * u(),
        y_m: cfg.start.y_m + cfg.start_jitter_m * u(),
        facing_rad: cfg.start.facing_rad + cfg.facing_jitter_rad * u(),
    }
}

/// Runs one episode with any controller.
pub fn run_with_controller<C: Controller + ?Sized>(
    model: &RobotModel,
    spec: &PartnerSpec,
    behaviour: Behaviour,
    cfg: &EpisodeConfig,
    seed: u64,
    controller: &mut C,
) -> Result<EpisodeOutput> {
    cfg.validate()?;
    spec.validate()?;
    let mut world = RobotWorld::new(model, &cfg.sim)?;
    let trial = Trial {
        behaviour,
        seed: derive_seed(seed, stream::PARTNER_TRIAL),
    };
    let start = jittered_start(cfg, seed);
    let mut partner = Partner::spawn(&mut world.physics, spec, start, &trial)?;
    world.set_attributed_colliders(
        partner
            .body()
            .colliders()
            .iter()
            .filter(|(_, kind)| kind.side().is_some())
            .map(|(h, _)| *h)
            .collect(),
    );
    let torso_pad: Vec<bool> = model
        .sensors()
        .iter()
        .map(|s| s.channel.is_none())
        .collect();
    let camera = Camera::new(&cfg.camera)?;
    let mut cam_rng = rng_stream(seed, stream::CAMERA);
    let mut sensor_rng = rng_stream(seed, stream::SENSOR);
    let mut sensors = SensorModel::new(model, &cfg.sensor)?;
    let mut retargeter = Retargeter::new(model, cfg.retarget.clone())?;
    let channels: [Vec<usize>; 8] = std::array::from_fn(|c| model.channel_sensors(Channel::ALL[c]));
    let commanded = model.commanded_dofs();

    let dt = cfg.sim.dt_s;
    let substeps = substeps(dt).unwrap_or(1);
    let frame_dt = dt * substeps as f64;
    let max_frames = (cfg.max_duration_s / frame_dt).ceil() as usize;
    let mut out = EpisodeOutput::empty(cfg.record_frames);
    let first_targets: Vec<f64> = commanded.iter().map(|&d| world.targets()[d]).collect();
    let mut done_since: Option<f64> = None;
    let mut t = 0.0;
    let mut step = 0u64;
    for frame in 0..max_frames {
        let mut pressers: FramePressers = [None; SENSOR_COUNT];
        let mut pad_n = [0.0; SENSOR_COUNT];
        for _ in 0..substeps {
            let obs = partner.observe(&world.physics);
            partner.act(&mut world.physics, t, &obs);
            world.step();
            pad_n = note_pressers(&world, &mut pressers);
            step += 1;
            t = step as f64 * dt;
        }
        let q = world.q();
        let (mean, mut by_partner_arms) = world.take_mean_pad_forces_split();
        // The partner's own arms pressing the robot's fixed chest and back are the
        // partner's doing; on the arm pads every push counts as the robot's.
        for (a, torso) in by_partner_arms.iter_mut().zip(&torso_pad) {
            if !torso {
                *a = 0.0;
            }
        }
        let (raw, robot_raw) = sensors.read_split(&mean, &by_partner_arms, &q, &mut sensor_rng)?;
        let kp3 = partner.keypoints_3d(&world.physics);
        let keypoints = camera.observe(&kp3, &mut cam_rng);
        let hip = kp3[KEYPOINT_COUNT - 1];
        let distance = (hip.x * hip.x + hip.y * hip.y).sqrt();
        let obs = FrameObs {
            frame,
            t_s: t,
            dt_s: frame_dt,
            keypoints,
            pose: to_dofs(&keypoints),
            sensors: raw,
            q: q.clone(),
            partner_distance_m: distance.is_finite().then_some(distance),
        };
        let cmd = controller.tick(&obs)?;
        let mut measured = [0.0; SENSOR_COUNT];
        for (m, r) in measured.iter_mut().zip(&raw) {
            *m = *r as f64;
        }
        let tick = retargeter.tick(&TickInput {
            dt: frame_dt,
            reference_q: cmd.reference_q,
            reference_force: cmd.reference_force,
            measured,
            q: q.clone(),
        })?;
        world.set_targets(&tick.targets)?;

        // --- record ---
        out.pose.push(obs.pose);
        out.pose_conf
            .push(std::array::from_fn(|i| keypoints[i].confidence));
        out.sensors.push(raw);
        out.robot_pressed.push(robot_raw);
        out.joints.push(tick.targets);
        out.operator.push(cmd.reference_force);
        out.infeasible.push(tick.infeasible);
        let s = &mut out.summary;
        let mut any = false;
        for (i, &r) in raw.iter().enumerate() {
            s.peak_sensor_raw[i] = s.peak_sensor_raw[i].max(r);
            if r >= CONTACT_RAW {
                any = true;
                s.contact_frames[i] += 1;
                if s.first_contact_s[i].is_none() {
                    s.first_contact_s[i] = Some(t);
                }
            }
        }
        if any {
            if out.events.first_contact_s.is_none() {
                out.events.first_contact_s = Some(t);
                s.walked_at_first_contact_m = Some(partner.body().walked_m(&world.physics));
            }
            out.events.last_contact_s = Some(t);
        }
        let mut arm = [false; 2];
        for (c, idx) in channels.iter().enumerate() {
            let m = idx.iter().map(|&i| raw[i] as f64).fold(0.0, f64::max);
            s.peak_channel_raw[c] = s.peak_channel_raw[c].max(m);
            s.peak_reference_raw[c] = s.peak_reference_raw[c].max(cmd.reference_force[c]);
            if m >= CONTACT_RAW as f64 {
                arm[c / 4] = true;
            }
        }
        for (frames, touched) in s.arm_contact_frames.iter_mut().zip(arm) {
            *frames += touched as u32;
        }
        s.both_arms_contact_frames += (arm[0] && arm[1]) as u32;
        for (k, v) in tick.targets.iter().enumerate() {
            s.joint_travel_rad = s.joint_travel_rad.max((v - first_targets[k]).abs());
        }
        // Pad forces of the frame's last step, as the foam's below.
        s.arm_pad_force_sum_n += (0..SENSOR_COUNT)
            .filter(|&i| !torso_pad[i])
            .map(|i| pad_n[i])
            .sum::<f64>();
        let foam = world.foam_force_by_link_n();
        s.foam_force_sum_by_link_n.resize(foam.len(), 0.0);
        for (l, (sum, f)) in s.foam_force_sum_by_link_n.iter_mut().zip(&foam).enumerate() {
            *sum += f;
            if l != model.root() {
                s.arm_foam_force_sum_n += f;
            }
        }
        for (readings, peak) in [(&raw, &mut s.peak), (&robot_raw, &mut s.robot_peak)] {
            let (peak_i, &peak_raw) = readings
                .iter()
                .enumerate()
                .max_by_key(|&(i, r)| (*r, std::cmp::Reverse(i)))
                .unwrap_or((0, &0));
            if peak_raw > peak.as_ref().map_or(0, |p| p.raw) {
                *peak = Some(PeakContact {
                    t_s: t,
                    sensor: model.sensors()[peak_i].name.clone(),
                    raw: peak_raw,
                    pressed_by: pressed_by(&pressers, &partner, peak_i),
                    partner_phase: partner.phase(),
                });
            }
        }
        if let Some(recs) = out.records.as_mut() {
            recs.push(FrameRecord {
                t_s: t,
                links: world
                    .link_poses()
                    .iter()
                    .map(PoseRecord::from_iso)
                    .collect(),
                segments: partner
                    .segment_poses(&world.physics)
                    .iter()
                    .map(|sp| SegmentRecord {
                        kind: format!("{:?}", sp.kind),
                        pose: PoseRecord::from_iso(&sp.pose),
                        shape: shape_record(&sp.shape),
                    })
                    .collect(),
                keypoints_3d: kp3.iter().map(|p| [p.x, p.y, p.z]).collect(),
                keypoints_px: keypoints
                    .iter()
                    .map(|k| [k.x_px, k.y_px, k.confidence])
                    .collect(),
                sensors: raw.to_vec(),
                reference_q: cmd.reference_q.to_vec(),
                reference_force: cmd.reference_force.to_vec(),
                targets: tick.targets.to_vec(),
                q,
                partner_phase: partner.phase(),
            });
        }

        // --- end ---
        let partner_done = match behaviour {
            Behaviour::DoingNothing => t >= cfg.idle_duration_s,
            _ => partner.phase() == Phase::Done,
        };
        if partner_done && controller.finished() {
            let since = *done_since.get_or_insert(t);
            if t - since >= cfg.tail_s - 1e-9 {
                break;
            }
        } else {
            done_since = None;
        }
        if frame + 1 == max_frames {
            out.summary.timed_out = true;
        }
    }
    out.events.partner = *partner.ground_truth();
    out.summary.frames = out.pose.len();
    out.summary.duration_s = t;
    out.physics_steps = step;
    Ok(out)
}
