//! A synthetic hug recording without physics: the robot's arms follow a scripted
//! rest → embrace → rest motion (forward kinematics of the built-in model), a
//! capsule partner walks in, raises its arms and steps back, and each pad reads a
//! force that grows as the partner's surface comes within 6 cm of it. For
//! rendering demos, benchmarks and tests; not a simulation.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use robots::{Channel, EMBRACE_LEFT, REST_LEFT, RobotModel, Side, mirror_arm_q};
use sim::camera::{Camera, CameraConfig, Keypoint};
use sim::partner::{KEYPOINT_COUNT, Phase, SegmentKind, SegmentPose, SegmentShape};
use sim::record::{Frame, FrameState, Header, Recorder, Recording};

use crate::error::{Error, Result};

fn smooth(t: f64, a: f64, b: f64) -> f64 {
    let x = ((t - a) / (b - a)).clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Script over normalised time u ∈ [0, 1]: (partner hip x (m), partner arm raise
/// (0–1), robot embrace (0–1), partner phase).
fn script(u: f64) -> (f64, f64, f64, Phase) {
    let walk = smooth(u, 0.08, 0.35) - smooth(u, 0.78, 0.95);
    let raise = smooth(u, 0.2, 0.4) - smooth(u, 0.72, 0.88);
    let embrace = smooth(u, 0.3, 0.5) - smooth(u, 0.66, 0.82);
    let phase = match u {
        u if u < 0.08 => Phase::Waiting,
        u if u < 0.35 => Phase::Approaching,
        u if u < 0.45 => Phase::Wrapping,
        u if u < 0.66 => Phase::Holding,
        u if u < 0.78 => Phase::Releasing,
        u if u < 0.95 => Phase::SteppingBack,
        _ => Phase::Done,
    };
    (2.0 - 1.42 * walk, raise, embrace, phase)
}

fn at(p: Vector3<f64>, r: UnitQuaternion<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(p), r)
}

/// Partner segments (facing −x, mid-hip at `hip_x`) and its 8 keypoints.
fn partner(hip_x: f64, raise: f64) -> (Vec<SegmentPose>, [Point3<f64>; KEYPOINT_COUNT]) {
    let id = UnitQuaternion::identity();
    let mut segs = vec![
        SegmentPose {
            kind: SegmentKind::Torso,
            pose: at(Vector3::new(hip_x, 0.0, 1.18), id),
            shape: SegmentShape::RoundBox {
                half_extents: Vector3::new(0.12, 0.17, 0.26),
                corner_radius: 0.05,
            },
        },
        SegmentPose {
            kind: SegmentKind::Head,
            pose: at(Vector3::new(hip_x, 0.0, 1.64), id),
            shape: SegmentShape::Ball { radius: 0.1 },
        },
    ];
    let capsule = |len: f64, r: f64| SegmentShape::Capsule {
        a: Point3::new(0.0, 0.0, -r),
        b: Point3::new(0.0, 0.0, -len + r),
        radius: r,
    };
    let mut kp = [Point3::origin(); KEYPOINT_COUNT];
    kp[0] = Point3::new(hip_x, 0.0, 1.48);
    kp[7] = Point3::new(hip_x, 0.0, 0.92);
    for (k, side) in [(0usize, -1.0f64), (1, 1.0)] {
        let kinds = if side < 0.0 {
            [
                SegmentKind::RightUpperArm,
                SegmentKind::RightForearm,
                SegmentKind::RightHand,
            ]
        } else {
            [
                SegmentKind::LeftUpperArm,
                SegmentKind::LeftForearm,
                SegmentKind::LeftHand,
            ]
        };
        // The partner's right is world +y (it faces −x). Raise the upper arm forward
        // (towards −x), bend the forearm inwards around the robot.
        let y = -side * 0.2;
        let shoulder = Vector3::new(hip_x, y, 1.42);
        let up = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 1.4 * raise);
        let upper = at(shoulder, up);
        let elbow = upper * Point3::new(0.0, 0.0, -0.3);
        let inward = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), side * 0.9 * raise);
        let fore = at(elbow.coords, up * inward);
        let wrist = fore * Point3::new(0.0, 0.0, -0.26);
        let hand = at(wrist.coords, up * inward);
        segs.push(SegmentPose {
            kind: kinds[0],
            pose: upper,
            shape: capsule(0.3, 0.05),
        });
        segs.push(SegmentPose {
            kind: kinds[1],
            pose: fore,
            shape: capsule(0.26, 0.04),
        });
        segs.push(SegmentPose {
            kind: kinds[2],
            pose: hand,
            shape: capsule(0.18, 0.035),
        });
        let base = 1 + 3 * k;
        kp[base] = Point3::from(shoulder);
        kp[base + 1] = elbow;
        kp[base + 2] = wrist;
    }
    (segs, kp)
}

/// Distance from `p` to the partner's surface (m; negative inside), capsules and
/// the torso box (its rounding ignored) only.
fn partner_distance(p: &Point3<f64>, segs: &[SegmentPose]) -> f64 {
    segs.iter()
        .map(|s| {
            let l = s.pose.inverse() * p;
            match s.shape {
                SegmentShape::Capsule { a, b, radius } => {
                    let ab = b - a;
                    let t = ((l - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
                    (l - (a + ab * t)).norm() - radius
                }
                SegmentShape::RoundBox { half_extents, .. } => {
                    let q = l.coords.abs() - half_extents;
                    q.map(|v| v.max(0.0)).norm() + q.max().min(0.0)
                }
                SegmentShape::Ball { radius } => l.coords.norm() - radius,
            }
        })
        .fold(f64::INFINITY, f64::min)
}

/// A `duration_s` synthetic hug at 30 Hz for `model` (see the module docs).
pub fn synthetic_hug(model: &RobotModel, duration_s: f64) -> Result<Recording> {
    if !(duration_s.is_finite() && (0.1..=600.0).contains(&duration_s)) {
        return Err(Error::arg(
            "duration_s",
            format!("is {duration_s}, must be 0.1–600 s"),
        ));
    }
    let cam_cfg = CameraConfig::default();
    let camera = Camera::new(&cam_cfg).map_err(|e| Error::arg("camera", e.to_string()))?;
    let gain = 0.3;
    let (segs0, _) = partner(2.0, 0.0);
    let header = Header::new(
        model,
        &segs0,
        &cam_cfg,
        gain,
        "synthetic hug (scripted, no physics)",
    );
    let sim_err = |e: sim::Error| Error::arg("synthetic recording", e.to_string());
    let mut rec = Recorder::new(header).map_err(sim_err)?;
    let rest = model.rest_q();
    let (l_dofs, r_dofs) = (model.arm_dofs(Side::Left), model.arm_dofs(Side::Right));
    let embrace_r = mirror_arm_q(&EMBRACE_LEFT);
    let rest_r = mirror_arm_q(&REST_LEFT);
    let channels: Vec<Vec<usize>> = Channel::ALL
        .iter()
        .map(|c| model.channel_sensors(*c))
        .collect();
    let n = (duration_s * sim::conventions::SAMPLE_HZ as f64).round() as usize + 1;
    for k in 0..n {
        let t = k as f64 / sim::conventions::SAMPLE_HZ as f64;
        let u = t / duration_s;
        let (hip_x, raise, embrace, phase) = script(u);
        let mut q = rest.clone();
        for i in 0..7 {
            q[l_dofs[i]] = REST_LEFT[i] + embrace * (EMBRACE_LEFT[i] - REST_LEFT[i]);
            q[r_dofs[i]] = rest_r[i] + embrace * (embrace_r[i] - rest_r[i]);
        }
        let links = model
            .link_poses(&q)
            .map_err(|e| Error::arg("synthetic q", e.to_string()))?;
        let pads = model
            .sensor_poses(&q)
            .map_err(|e| Error::arg("synthetic q", e.to_string()))?;
        let (segs, kp3) = partner(hip_x, raise);
        let raw: Vec<u8> = pads
            .iter()
            .zip(model.sensors())
            .map(|(p, s)| {
                let c = p * Point3::new(0.0, 0.0, s.half_extents.z);
                let d = partner_distance(&c, &segs);
                if d < 0.04 {
                    (160.0 * (1.0 - d / 0.04).min(1.6))
                        .round()
                        .clamp(0.0, 255.0) as u8
                } else {
                    0
                }
            })
            .collect();
        let keypoints: [Keypoint; KEYPOINT_COUNT] =
            std::array::from_fn(|i| match camera.project(&kp3[i]) {
                Some((x, y)) => Keypoint {
                    x_px: x,
                    y_px: y,
                    confidence: 0.9,
                },
                None => Keypoint::MISSING,
            });
        let cmd_q: [f64; 12] = std::array::from_fn(|i| q[model.commanded_dofs()[i]]);
        let forces: [f64; 8] = std::array::from_fn(|c| {
            let idx = &channels[c];
            idx.iter().map(|&i| raw[i] as f64).sum::<f64>() / idx.len().max(1) as f64
        });
        let in_hug = (0.3..=0.82).contains(&u);
        rec.push(Frame::from_state(&FrameState {
            t_s: t,
            q: &q,
            link_poses: &links,
            segments: &segs,
            sensors_raw: &raw,
            keypoints: &keypoints,
            phase_estimate: in_hug.then(|| (u - 0.3) / 0.52),
            partner_phase: Some(phase),
            joint_commands_rad: &cmd_q,
            force_commands_raw: &forces,
        }))
        .map_err(sim_err)?;
    }
    Ok(rec.finish())
}
