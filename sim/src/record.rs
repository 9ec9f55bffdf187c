//! Episode recordings: what a renderer or an analysis script needs to replay one
//! trial at the sample rate (30 Hz), in a small, versioned, line-oriented JSON file.
//!
//! # File format `hugbench-episode`, version 1 (JSON Lines, UTF-8)
//!
//! - Line 1, the [`Header`]: `{"format":"hugbench-episode","version":1,...}` with the
//!   sample rate, the sensor gain (N per raw count), the robot geometry (per link: its
//!   collision shapes, foam included, in the link frame; per pad: carrying link, pose in
//!   that link frame, half extents, operator channel), the partner geometry (per
//!   segment: its shape in the segment frame) and the overhead camera.
//! - Lines 2 … N+1, one [`Frame`] per sample, in time order: time, joint positions,
//!   the world pose of every robot link and partner segment (header order), the raw
//!   8-bit pad readings, the 8 pose keypoints as the estimator reported them, the
//!   optional phase estimate and partner phase, and the 12 joint commands and 8
//!   operator force commands.
//! - Last line, the [`Trailer`]: `{"frames":N}`; a file cut at a line boundary is
//!   therefore still detected as truncated.
//!
//! Conventions: metres, radians, seconds, pixels; world frame of `conventions` (z up).
//! A pose is `[x, y, z, qx, qy, qz, qw]`: position, then the unit quaternion with the
//! scalar last. Shapes: `{"type":"capsule","origin":pose,"a":[..],"b":[..],"radius":r}`
//! (sphere centres `a`, `b` in the shape's origin frame), `"box"` (`half_extents`),
//! `"round_box"` (`half_extents` including `corner_radius`), `"ball"` (`radius`).
//! Every real number is an IEEE f32 written in its shortest round-trip form, so
//! reading a file back gives the written values bit for bit. In Python:
//! `lines = open(f).read().splitlines(); header = json.loads(lines[0]);
//! frames = [json.loads(l) for l in lines[1:-1]]`.
//!
//! Producers build a [`Header`] once ([`Header::new`]), then feed a [`Recorder`] one
//! [`Frame`] per sample ([`Frame::from_state`]) and write the [`Recording`]; an
//! episode run with `EpisodeConfig::record_frames` converts in one call
//! ([`Recording::from_episode`]).

use std::io::Write;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion};
use robots::{RobotModel, Shape};
use serde::{Deserialize, Serialize};

use crate::camera::{CameraConfig, Keypoint};
use crate::partner::{KEYPOINT_COUNT, Phase, SegmentKind, SegmentPose, SegmentShape};
use crate::{Error, Result};

/// Value of [`Header::format`].
pub const FORMAT: &str = "hugbench-episode";
/// The version this build writes and reads.
pub const VERSION: u32 = 1;
/// Joint commands per frame (joints 1–6 of both arms).
pub const JOINT_COMMANDS: usize = 12;
/// Operator force commands per frame (the 8 channels).
pub const FORCE_COMMANDS: usize = 8;
/// Largest accepted |‖q‖ − 1| of a stored quaternion.
const QUAT_NORM_TOLERANCE: f32 = 1e-3;

/// A pose: position (m), then unit quaternion `qx, qy, qz, qw`.
pub type PoseF32 = [f32; 7];

/// The identity pose.
pub const IDENTITY_POSE: PoseF32 = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];

/// f64 isometry → stored pose.
pub fn pose_to_f32(iso: &Isometry3<f64>) -> PoseF32 {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion().coords; // (i, j, k, w)
    [t.x, t.y, t.z, q.x, q.y, q.z, q.w].map(|v| v as f32)
}

/// Stored pose → f64 isometry (the quaternion is renormalised).
pub fn pose_from_f32(p: &PoseF32) -> Isometry3<f64> {
    let v = p.map(|x| x as f64);
    Isometry3::from_parts(
        Translation3::new(v[0], v[1], v[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(v[6], v[3], v[4], v[5])),
    )
}

fn p3(p: &Point3<f64>) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

/// A primitive shape in a body (link or segment) frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum BodyShape {
    /// Capsule with sphere centres `a`, `b` in `origin`'s frame.
    Capsule {
        origin: PoseF32,
        a: [f32; 3],
        b: [f32; 3],
        radius: f32,
    },
    /// Box of half sizes (m) centred at `origin`.
    Box {
        origin: PoseF32,
        half_extents: [f32; 3],
    },
    /// Box with rounded edges; half extents include the corner radius.
    RoundBox {
        origin: PoseF32,
        half_extents: [f32; 3],
        corner_radius: f32,
    },
    /// Sphere centred at `origin`.
    Ball { origin: PoseF32, radius: f32 },
}

impl BodyShape {
    fn origin(&self) -> &PoseF32 {
        match self {
            BodyShape::Capsule { origin, .. }
            | BodyShape::Box { origin, .. }
            | BodyShape::RoundBox { origin, .. }
            | BodyShape::Ball { origin, .. } => origin,
        }
    }

    fn check(&self, field: &str) -> std::result::Result<(), (String, String)> {
        check_pose(self.origin(), &format!("{field}.origin"))?;
        let (vals, positive): (Vec<f32>, Vec<f32>) = match self {
            BodyShape::Capsule { a, b, radius, .. } => {
                ([a.as_slice(), b.as_slice()].concat(), vec![*radius])
            }
            BodyShape::Box { half_extents, .. } => (half_extents.to_vec(), vec![]),
            BodyShape::RoundBox {
                half_extents,
                corner_radius,
                ..
            } => (half_extents.to_vec(), vec![*corner_radius]),
            BodyShape::Ball { radius, .. } => (vec![], vec![*radius]),
        };
        if vals.iter().any(|v| !v.is_finite()) {
            return Err((field.into(), "has a non-finite coordinate".into()));
        }
        if let BodyShape::Box { half_extents, .. } | BodyShape::RoundBox { half_extents, .. } = self
            && half_extents.iter().any(|v| *v < 0.0)
        {
            return Err((format!("{field}.half_extents"), "must be ≥ 0".into()));
        }
        if positive.iter().any(|r| !(r.is_finite() && *r > 0.0)) {
            return Err((field.into(), "radius must be finite and > 0".into()));
        }
        Ok(())
    }
}

/// One robot link: name and collision shapes (foam included) in the link frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkGeometry {
    pub name: String,
    pub shapes: Vec<BodyShape>,
}

/// One force-sensing pad.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PadGeometry {
    pub name: String,
    /// Index into [`RobotGeometry::links`].
    pub link: u32,
    /// Pad centre in the link frame; local +z is the outward normal.
    pub pose: PoseF32,
    /// Pad box half sizes (m); z is half the thickness.
    pub half_extents: [f32; 3],
    /// Operator channel name (e.g. `left_hand`); `None` on chest and back.
    pub channel: Option<String>,
}

impl PadGeometry {
    /// Which arm the pad is on: `Some(true)` left, `Some(false)` right, `None` torso.
    pub fn is_left_arm(&self) -> Option<bool> {
        let c = self.channel.as_deref()?;
        if c.starts_with("left") {
            Some(true)
        } else if c.starts_with("right") {
            Some(false)
        } else {
            None
        }
    }
}

/// Robot geometry: links (frame order) and pads (sensor order).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotGeometry {
    pub links: Vec<LinkGeometry>,
    pub sensors: Vec<PadGeometry>,
}

impl RobotGeometry {
    /// Geometry of `model`.
    pub fn from_model(model: &RobotModel) -> Self {
        let links = model
            .links()
            .iter()
            .map(|l| LinkGeometry {
                name: l.name.clone(),
                shapes: l
                    .collisions
                    .iter()
                    .map(|c| {
                        let origin = pose_to_f32(&c.origin);
                        match c.shape {
                            Shape::Capsule {
                                radius,
                                half_length,
                            } => BodyShape::Capsule {
                                origin,
                                a: [0.0, 0.0, -half_length as f32],
                                b: [0.0, 0.0, half_length as f32],
                                radius: radius as f32,
                            },
                            Shape::Box { half_extents } => BodyShape::Box {
                                origin,
                                half_extents: [half_extents.x, half_extents.y, half_extents.z]
                                    .map(|v| v as f32),
                            },
                        }
                    })
                    .collect(),
            })
            .collect();
        let sensors = model
            .sensors()
            .iter()
            .map(|s| PadGeometry {
                name: s.name.clone(),
                link: s.link as u32,
                pose: pose_to_f32(&s.pose),
                half_extents: [s.half_extents.x, s.half_extents.y, s.half_extents.z]
                    .map(|v| v as f32),
                channel: s.channel.map(|c| c.name()),
            })
            .collect();
        RobotGeometry { links, sensors }
    }
}

/// One partner segment: name and shape in the segment frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentGeometry {
    pub name: String,
    pub shape: BodyShape,
}

/// Partner geometry (segment order of the frames' `segments`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartnerGeometry {
    pub segments: Vec<SegmentGeometry>,
}

/// snake_case name of a segment kind.
pub fn segment_name(kind: SegmentKind) -> &'static str {
    match kind {
        SegmentKind::Torso => "torso",
        SegmentKind::Head => "head",
        SegmentKind::RightUpperArm => "right_upper_arm",
        SegmentKind::RightForearm => "right_forearm",
        SegmentKind::RightHand => "right_hand",
        SegmentKind::LeftUpperArm => "left_upper_arm",
        SegmentKind::LeftForearm => "left_forearm",
        SegmentKind::LeftHand => "left_hand",
    }
}

impl PartnerGeometry {
    /// Shapes of the segments as `segment_poses` reports them (poses ignored).
    pub fn from_segments(segments: &[SegmentPose]) -> Self {
        let segments = segments
            .iter()
            .map(|s| {
                let origin = IDENTITY_POSE;
                let shape = match s.shape {
                    SegmentShape::Capsule { a, b, radius } => BodyShape::Capsule {
                        origin,
                        a: p3(&a),
                        b: p3(&b),
                        radius: radius as f32,
                    },
                    SegmentShape::RoundBox {
                        half_extents,
                        corner_radius,
                    } => BodyShape::RoundBox {
                        origin,
                        half_extents: [half_extents.x, half_extents.y, half_extents.z]
                            .map(|v| v as f32),
                        corner_radius: corner_radius as f32,
                    },
                    SegmentShape::Ball { radius } => BodyShape::Ball {
                        origin,
                        radius: radius as f32,
                    },
                };
                SegmentGeometry {
                    name: segment_name(s.kind).into(),
                    shape,
                }
            })
            .collect();
        PartnerGeometry { segments }
    }
}

/// The overhead camera's intrinsics and placement (noise settings are not recorded).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraGeometry {
    pub width_px: u32,
    pub height_px: u32,
    pub fx_px: f32,
    pub fy_px: f32,
    pub cx_px: f32,
    pub cy_px: f32,
    pub position_m: [f32; 3],
    pub look_at_m: [f32; 3],
}

impl CameraGeometry {
    /// From a camera configuration.
    pub fn from_config(c: &CameraConfig) -> Self {
        CameraGeometry {
            width_px: c.width_px,
            height_px: c.height_px,
            fx_px: c.fx_px as f32,
            fy_px: c.fy_px as f32,
            cx_px: c.cx_px as f32,
            cy_px: c.cy_px as f32,
            position_m: c.position_m.map(|v| v as f32),
            look_at_m: c.look_at_m.map(|v| v as f32),
        }
    }

    /// A camera configuration with these intrinsics and placement (default noise).
    pub fn to_config(&self) -> CameraConfig {
        CameraConfig {
            width_px: self.width_px,
            height_px: self.height_px,
            fx_px: self.fx_px as f64,
            fy_px: self.fy_px as f64,
            cx_px: self.cx_px as f64,
            cy_px: self.cy_px as f64,
            position_m: self.position_m.map(|v| v as f64),
            look_at_m: self.look_at_m.map(|v| v as f64),
            ..CameraConfig::default()
        }
    }
}

/// First line of a recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Header {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`] for files this build writes.
    pub version: u32,
    /// Frames per second (Hz).
    pub sample_hz: f32,
    /// Newtons per raw sensor count.
    pub gain_n_per_count: f32,
    /// Free text: behaviour, partner, seed, ...
    pub description: String,
    pub robot: RobotGeometry,
    pub partner: PartnerGeometry,
    pub camera: CameraGeometry,
}

impl Header {
    /// Header for a trial of `model` with a partner whose segments are `segments`
    /// (any time's poses: only the shapes are kept).
    pub fn new(
        model: &RobotModel,
        segments: &[SegmentPose],
        camera: &CameraConfig,
        gain_n_per_count: f64,
        description: impl Into<String>,
    ) -> Header {
        Header {
            format: FORMAT.into(),
            version: VERSION,
            sample_hz: crate::conventions::SAMPLE_HZ as f32,
            gain_n_per_count: gain_n_per_count as f32,
            description: description.into(),
            robot: RobotGeometry::from_model(model),
            partner: PartnerGeometry::from_segments(segments),
            camera: CameraGeometry::from_config(camera),
        }
    }

    /// Checks the header's consistency; `Err((field, reason))`.
    fn check(&self) -> std::result::Result<(), (String, String)> {
        if self.format != FORMAT {
            return Err((
                "format".into(),
                format!("is {:?}, expected {FORMAT:?}", self.format),
            ));
        }
        if self.version != VERSION {
            return Err((
                "version".into(),
                format!("is {}, this build reads version {VERSION}", self.version),
            ));
        }
        if !(self.sample_hz.is_finite() && self.sample_hz > 0.0) {
            return Err(("sample_hz".into(), "must be finite and > 0".into()));
        }
        if !(self.gain_n_per_count.is_finite() && self.gain_n_per_count > 0.0) {
            return Err(("gain_n_per_count".into(), "must be finite and > 0".into()));
        }
        for (i, l) in self.robot.links.iter().enumerate() {
            for (j, s) in l.shapes.iter().enumerate() {
                s.check(&format!("robot.links[{i}].shapes[{j}]"))?;
            }
        }
        let n_links = self.robot.links.len();
        for (i, s) in self.robot.sensors.iter().enumerate() {
            let f = format!("robot.sensors[{i}]");
            if s.link as usize >= n_links {
                return Err((
                    format!("{f}.link"),
                    format!("is {}, the robot has {n_links} links", s.link),
                ));
            }
            check_pose(&s.pose, &format!("{f}.pose"))?;
            if s.half_extents.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err((format!("{f}.half_extents"), "must be finite and ≥ 0".into()));
            }
        }
        for (i, s) in self.partner.segments.iter().enumerate() {
            s.shape.check(&format!("partner.segments[{i}].shape"))?;
        }
        self.camera
            .to_config()
            .validate()
            .map_err(|e| ("camera".to_string(), e.to_string()))
    }
}

/// One sample of an episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Frame {
    /// Time since the episode start (s).
    pub t_s: f32,
    /// Robot joint positions (rad, model dof order).
    pub joint_positions_rad: Vec<f32>,
    /// World pose of every robot link ([`RobotGeometry::links`] order).
    pub links: Vec<PoseF32>,
    /// World pose of every partner segment ([`PartnerGeometry::segments`] order).
    pub segments: Vec<PoseF32>,
    /// Raw 8-bit pad readings ([`RobotGeometry::sensors`] order).
    pub sensors_raw: Vec<u8>,
    /// The 8 keypoints as reported: `[x_px, y_px, confidence]`, (0, 0, 0) when missed.
    pub keypoints: Vec<[f32; 3]>,
    /// The model's phase estimate in [0, 1], if a model was running.
    pub phase_estimate: Option<f32>,
    /// The partner's (ground-truth) phase, if known.
    pub partner_phase: Option<Phase>,
    /// The 12 joint commands (rad).
    pub joint_commands_rad: Vec<f32>,
    /// The 8 operator force commands (raw counts, channel order).
    pub force_commands_raw: Vec<f32>,
}

/// Borrowed simulation state from which a [`Frame`] is made.
#[derive(Debug, Clone, Copy)]
pub struct FrameState<'a> {
    pub t_s: f64,
    pub q: &'a [f64],
    pub link_poses: &'a [Isometry3<f64>],
    pub segments: &'a [SegmentPose],
    pub sensors_raw: &'a [u8],
    pub keypoints: &'a [Keypoint; KEYPOINT_COUNT],
    pub phase_estimate: Option<f64>,
    pub partner_phase: Option<Phase>,
    pub joint_commands_rad: &'a [f64; JOINT_COMMANDS],
    pub force_commands_raw: &'a [f64; FORCE_COMMANDS],
}

impl Frame {
    /// Converts simulation state (f64) to a stored frame (f32).
    pub fn from_state(s: &FrameState<'_>) -> Frame {
        let f = |v: &[f64]| v.iter().map(|x| *x as f32).collect::<Vec<f32>>();
        Frame {
            t_s: s.t_s as f32,
            joint_positions_rad: f(s.q),
            links: s.link_poses.iter().map(pose_to_f32).collect(),
            segments: s.segments.iter().map(|p| pose_to_f32(&p.pose)).collect(),
            sensors_raw: s.sensors_raw.to_vec(),
            keypoints: s
                .keypoints
                .iter()
                .map(|k| [k.x_px as f32, k.y_px as f32, k.confidence as f32])
                .collect(),
            phase_estimate: s.phase_estimate.map(|p| p as f32),
            partner_phase: s.partner_phase,
            joint_commands_rad: f(s.joint_commands_rad),
            force_commands_raw: f(s.force_commands_raw),
        }
    }

    /// Checks sizes against `h` and that every number is finite; `Err((field, reason))`.
    fn check(&self, h: &Header) -> std::result::Result<(), (String, String)> {
        fn len(field: &str, got: usize, want: usize) -> std::result::Result<(), (String, String)> {
            if got == want {
                Ok(())
            } else {
                Err((field.into(), format!("has {got} entries, expected {want}")))
            }
        }
        fn finite(field: &str, v: &[f32]) -> std::result::Result<(), (String, String)> {
            match v.iter().position(|x| !x.is_finite()) {
                None => Ok(()),
                Some(i) => Err((format!("{field}[{i}]"), "is not finite".into())),
            }
        }
        if !(self.t_s.is_finite() && self.t_s >= 0.0) {
            return Err(("t_s".into(), "must be finite and ≥ 0".into()));
        }
        finite("joint_positions_rad", &self.joint_positions_rad)?;
        len("links", self.links.len(), h.robot.links.len())?;
        for (i, p) in self.links.iter().enumerate() {
            check_pose(p, &format!("links[{i}]"))?;
        }
        len("segments", self.segments.len(), h.partner.segments.len())?;
        for (i, p) in self.segments.iter().enumerate() {
            check_pose(p, &format!("segments[{i}]"))?;
        }
        len("sensors_raw", self.sensors_raw.len(), h.robot.sensors.len())?;
        len("keypoints", self.keypoints.len(), KEYPOINT_COUNT)?;
        for (i, k) in self.keypoints.iter().enumerate() {
            finite(&format!("keypoints[{i}]"), k)?;
            if !(0.0..=1.0).contains(&k[2]) {
                return Err((
                    format!("keypoints[{i}][2]"),
                    "confidence must be in [0, 1]".into(),
                ));
            }
        }
        if let Some(p) = self.phase_estimate
            && !p.is_finite()
        {
            return Err(("phase_estimate".into(), "is not finite".into()));
        }
        len(
            "joint_commands_rad",
            self.joint_commands_rad.len(),
            JOINT_COMMANDS,
        )?;
        finite("joint_commands_rad", &self.joint_commands_rad)?;
        len(
            "force_commands_raw",
            self.force_commands_raw.len(),
            FORCE_COMMANDS,
        )?;
        finite("force_commands_raw", &self.force_commands_raw)
    }
}

fn check_pose(p: &PoseF32, field: &str) -> std::result::Result<(), (String, String)> {
    if let Some(i) = p.iter().position(|x| !x.is_finite()) {
        return Err((format!("{field}[{i}]"), "is not finite".into()));
    }
    let n2: f32 = p[3..].iter().map(|x| x * x).sum();
    if (n2.sqrt() - 1.0).abs() > QUAT_NORM_TOLERANCE {
        return Err((
            field.into(),
            format!("quaternion norm is {}, expected 1", n2.sqrt()),
        ));
    }
    Ok(())
}

/// Last line of a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trailer {
    /// Number of frame lines.
    pub frames: u64,
}

/// A whole episode in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    pub header: Header,
    pub frames: Vec<Frame>,
}

impl Recording {
    /// Checks the header, every frame and the time order; errors name the field.
    pub fn validate(&self) -> Result<()> {
        self.header
            .check()
            .map_err(|(field, reason)| Error::Invalid {
                field: format!("header.{field}"),
                reason,
            })?;
        for (i, f) in self.frames.iter().enumerate() {
            f.check(&self.header)
                .map_err(|(field, reason)| Error::Invalid {
                    field: format!("frames[{i}].{field}"),
                    reason,
                })?;
            if i > 0 && f.t_s < self.frames[i - 1].t_s {
                return Err(Error::Invalid {
                    field: format!("frames[{i}].t_s"),
                    reason: "goes back in time".into(),
                });
            }
        }
        Ok(())
    }

    /// Time of the first and last frame (s); (0, 0) when empty.
    pub fn time_span_s(&self) -> (f64, f64) {
        match (self.frames.first(), self.frames.last()) {
            (Some(a), Some(b)) => (a.t_s as f64, b.t_s as f64),
            _ => (0.0, 0.0),
        }
    }

    /// Index of the frame nearest to `t_s` (the earlier one on a tie); `None` when empty.
    pub fn frame_at(&self, t_s: f64) -> Option<usize> {
        let i = self.frames.partition_point(|f| (f.t_s as f64) < t_s);
        match (i.checked_sub(1), self.frames.get(i)) {
            (None, Some(_)) => Some(0),
            (Some(p), None) => Some(p),
            (Some(p), Some(n)) => {
                let dp = t_s - self.frames[p].t_s as f64;
                let dn = n.t_s as f64 - t_s;
                Some(if dp <= dn { p } else { i })
            }
            (None, None) => None,
        }
    }

    /// The file text (header, frames, trailer; one JSON value per line).
    pub fn to_jsonl(&self) -> Result<String> {
        let mut out = json_line(&self.header)?;
        out.push('\n');
        for f in &self.frames {
            out.push_str(&json_line(f)?);
            out.push('\n');
        }
        out.push_str(&json_line(&Trailer {
            frames: self.frames.len() as u64,
        })?);
        out.push('\n');
        Ok(out)
    }

    /// Parses file text; `path` only names the source in errors.
    pub fn from_jsonl(text: &str, path: &Path) -> Result<Recording> {
        let perr = |line: usize, field: &str, reason: String| Error::Parse {
            path: path.to_path_buf(),
            field: format!("line {line}: {field}"),
            reason,
        };
        let lines: Vec<&str> = text.lines().collect();
        let Some(first) = lines.first() else {
            return Err(perr(1, "header", "the file is empty".into()));
        };
        // Check the format tag before the full header, so a foreign file or a newer
        // version gets a clear message instead of a field-by-field complaint.
        let tag: serde_json::Value =
            serde_json::from_str(first).map_err(|e| perr(1, "header", e.to_string()))?;
        if tag.get("format").and_then(|v| v.as_str()) != Some(FORMAT) {
            return Err(perr(1, "format", format!("not a {FORMAT} file")));
        }
        match tag.get("version").and_then(|v| v.as_u64()) {
            Some(v) if v == VERSION as u64 => {}
            v => {
                return Err(perr(
                    1,
                    "version",
                    format!("is {v:?}, this build reads version {VERSION}"),
                ));
            }
        }
        let header: Header =
            serde_json::from_value(tag).map_err(|e| perr(1, "header", e.to_string()))?;
        header.check().map_err(|(f, r)| perr(1, &f, r))?;
        if lines.len() < 2 {
            return Err(perr(2, "trailer", "missing: the file is truncated".into()));
        }
        let last = lines.len();
        let trailer: Trailer = serde_json::from_str(lines[last - 1]).map_err(|e| {
            perr(
                last,
                "trailer",
                format!("missing or damaged ({e}): the file is truncated or corrupt"),
            )
        })?;
        let body = &lines[1..last - 1];
        if trailer.frames != body.len() as u64 {
            return Err(perr(
                last,
                "trailer.frames",
                format!(
                    "says {} frames, the file has {}",
                    trailer.frames,
                    body.len()
                ),
            ));
        }
        let mut frames: Vec<Frame> = Vec::with_capacity(body.len());
        for (k, l) in body.iter().enumerate() {
            let line = k + 2;
            let f: Frame = serde_json::from_str(l)
                .map_err(|e| perr(line, &format!("frame {k}"), e.to_string()))?;
            f.check(&header)
                .map_err(|(field, r)| perr(line, &format!("frame {k}.{field}"), r))?;
            if let Some(prev) = frames.last()
                && f.t_s < prev.t_s
            {
                return Err(perr(
                    line,
                    &format!("frame {k}.t_s"),
                    "goes back in time".into(),
                ));
            }
            frames.push(f);
        }
        Ok(Recording { header, frames })
    }

    /// Writes the file atomically (temporary file in the same directory, then rename).
    pub fn write(&self, path: &Path) -> Result<()> {
        self.validate()?;
        write_atomic(path, self.to_jsonl()?.as_bytes())
    }

    /// Reads and validates a file; errors name the file, line and field.
    pub fn read(path: &Path) -> Result<Recording> {
        let bytes = std::fs::read(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let text = std::str::from_utf8(&bytes).map_err(|e| Error::Parse {
            path: path.to_path_buf(),
            field: "file".into(),
            reason: format!("not UTF-8 text ({e})"),
        })?;
        Recording::from_jsonl(text, path)
    }
}

fn json_line<T: Serialize>(v: &T) -> Result<String> {
    serde_json::to_string(v).map_err(|e| Error::Invalid {
        field: "recording".into(),
        reason: e.to_string(),
    })
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |p: &Path| {
        let p: PathBuf = p.to_path_buf();
        move |source| Error::Io { path: p, source }
    };
    let name = path.file_name().ok_or_else(|| Error::Invalid {
        field: "recording path".into(),
        reason: format!("{} is not a file path", path.display()),
    })?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let tmp = dir.join(format!(
        ".{}.tmp.{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let res = (|| {
        let mut f = std::fs::File::create(&tmp).map_err(io(path))?;
        f.write_all(bytes).map_err(io(path))?;
        f.sync_all().map_err(io(path))?;
        drop(f);
        std::fs::rename(&tmp, path).map_err(io(path))
    })();
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res
}

fn episode_pose(p: &crate::episode::PoseRecord) -> PoseF32 {
    let (t, q) = (p.position_m, p.quaternion_wxyz);
    [t[0], t[1], t[2], q[1], q[2], q[3], q[0]].map(|v| v as f32)
}

fn episode_shape(s: &crate::episode::ShapeRecord) -> BodyShape {
    use crate::episode::ShapeRecord;
    let v = |a: &[f64; 3]| a.map(|x| x as f32);
    let origin = IDENTITY_POSE;
    match s {
        ShapeRecord::Capsule { a, b, radius } => BodyShape::Capsule {
            origin,
            a: v(a),
            b: v(b),
            radius: *radius as f32,
        },
        ShapeRecord::RoundBox {
            half_extents,
            corner_radius,
        } => BodyShape::RoundBox {
            origin,
            half_extents: v(half_extents),
            corner_radius: *corner_radius as f32,
        },
        ShapeRecord::Ball { radius } => BodyShape::Ball {
            origin,
            radius: *radius as f32,
        },
    }
}

impl Recording {
    /// A recording of an episode run with `EpisodeConfig::record_frames`: robot
    /// geometry from `model`, camera and sensor gain from `cfg`, partner shapes from
    /// the first record. Joint commands are the retargeter's targets, force commands
    /// the controller's reference forces; `phase_estimate` is left empty for the
    /// caller to fill (a learned controller knows it, the episode runner does not).
    pub fn from_episode(
        model: &RobotModel,
        cfg: &crate::episode::EpisodeConfig,
        records: &[crate::episode::FrameRecord],
        description: impl Into<String>,
    ) -> Result<Recording> {
        let mut header = Header::new(
            model,
            &[],
            &cfg.camera,
            cfg.sensor.gain_n_per_count,
            description,
        );
        if let Some(first) = records.first() {
            header.partner.segments = first
                .segments
                .iter()
                .map(|s| SegmentGeometry {
                    name: s.kind.clone(),
                    shape: episode_shape(&s.shape),
                })
                .collect();
        }
        let mut rec = Recorder::new(header)?;
        let f = |v: &[f64]| v.iter().map(|x| *x as f32).collect::<Vec<f32>>();
        for r in records {
            rec.push(Frame {
                t_s: r.t_s as f32,
                joint_positions_rad: f(&r.q),
                links: r.links.iter().map(episode_pose).collect(),
                segments: r.segments.iter().map(|s| episode_pose(&s.pose)).collect(),
                sensors_raw: r.sensors.clone(),
                keypoints: r.keypoints_px.iter().map(|k| k.map(|x| x as f32)).collect(),
                phase_estimate: None,
                partner_phase: Some(r.partner_phase),
                joint_commands_rad: f(&r.targets),
                force_commands_raw: f(&r.reference_force),
            })?;
        }
        Ok(rec.finish())
    }
}

/// Collects frames of one episode: `new(header)`, `push(frame)` per sample, `finish()`.
#[derive(Debug, Clone)]
pub struct Recorder {
    rec: Recording,
}

impl Recorder {
    /// Starts a recording; the header is validated.
    pub fn new(header: Header) -> Result<Recorder> {
        header.check().map_err(|(field, reason)| Error::Invalid {
            field: format!("header.{field}"),
            reason,
        })?;
        Ok(Recorder {
            rec: Recording {
                header,
                frames: Vec::new(),
            },
        })
    }

    /// The header.
    pub fn header(&self) -> &Header {
        &self.rec.header
    }

    /// Appends a frame; it must match the header's sizes, hold finite numbers and not
    /// go back in time.
    pub fn push(&mut self, frame: Frame) -> Result<()> {
        let i = self.rec.frames.len();
        frame
            .check(&self.rec.header)
            .map_err(|(field, reason)| Error::Invalid {
                field: format!("frames[{i}].{field}"),
                reason,
            })?;
        if let Some(prev) = self.rec.frames.last()
            && frame.t_s < prev.t_s
        {
            return Err(Error::Invalid {
                field: format!("frames[{i}].t_s"),
                reason: "goes back in time".into(),
            });
        }
        self.rec.frames.push(frame);
        Ok(())
    }

    /// Number of frames so far.
    pub fn len(&self) -> usize {
        self.rec.frames.len()
    }

    /// Whether no frame was pushed.
    pub fn is_empty(&self) -> bool {
        self.rec.frames.is_empty()
    }

    /// The finished recording.
    pub fn finish(self) -> Recording {
        self.rec
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny() -> Recording {
        let model = RobotModel::builtin().unwrap();
        let header = Header::new(&model, &[], &CameraConfig::default(), 0.3, "unit test");
        let q = model.rest_q();
        let poses = model.link_poses(&q).unwrap();
        let mut rec = Recorder::new(header).unwrap();
        for k in 0..3 {
            let raw: Vec<u8> = (0..robots::SENSOR_COUNT)
                .map(|i| ((i * 7 + k) % 256) as u8)
                .collect();
            rec.push(Frame::from_state(&FrameState {
                t_s: k as f64 / 30.0,
                q: &q,
                link_poses: &poses,
                segments: &[],
                sensors_raw: &raw,
                keypoints: &[Keypoint {
                    x_px: 1.5,
                    y_px: 2.25,
                    confidence: 0.7,
                }; KEYPOINT_COUNT],
                phase_estimate: if k == 0 { None } else { Some(0.1 * k as f64) },
                partner_phase: Some(Phase::Approaching),
                joint_commands_rad: &[0.1; 12],
                force_commands_raw: &[3.0; 8],
            }))
            .unwrap();
        }
        rec.finish()
    }

    #[test]
    fn text_round_trips_exactly() {
        let rec = tiny();
        let text = rec.to_jsonl().unwrap();
        let back = Recording::from_jsonl(&text, Path::new("x")).unwrap();
        assert_eq!(back, rec);
        assert_eq!(back.to_jsonl().unwrap(), text);
    }

    #[test]
    fn pose_conversion_round_trips() {
        let iso = Isometry3::new(
            nalgebra::Vector3::new(0.1, -0.2, 1.3),
            nalgebra::Vector3::new(0.4, -0.5, 0.6),
        );
        let back = pose_from_f32(&pose_to_f32(&iso));
        assert!((back.translation.vector - iso.translation.vector).norm() < 1e-6);
        assert!(back.rotation.angle_to(&iso.rotation) < 1e-6);
    }

    #[test]
    fn frame_at_picks_nearest() {
        let rec = tiny();
        assert_eq!(rec.frame_at(-1.0), Some(0));
        assert_eq!(rec.frame_at(0.02), Some(1));
        assert_eq!(rec.frame_at(0.01), Some(0));
        assert_eq!(rec.frame_at(9.0), Some(2));
    }

    #[test]
    fn pushing_a_bad_frame_names_the_field() {
        let rec = tiny();
        let mut r = Recorder::new(rec.header.clone()).unwrap();
        let mut f = rec.frames[0].clone();
        f.links[3][6] = f32::NAN;
        let e = r.push(f).unwrap_err().to_string();
        assert!(e.contains("frames[0].links[3][6]"), "{e}");
        let mut f = rec.frames[0].clone();
        f.sensors_raw.pop();
        let e = r.push(f).unwrap_err().to_string();
        assert!(e.contains("sensors_raw") && e.contains("60"), "{e}");
        r.push(rec.frames[1].clone()).unwrap();
        let e = r.push(rec.frames[0].clone()).unwrap_err().to_string();
        assert!(e.contains("back in time"), "{e}");
    }
}
