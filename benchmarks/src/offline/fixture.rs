//! A synthetic hug-like dataset in the real on-disk layout (16 pose, 61 sensors,
//! 12 joints, 8 operator channels; sensor and channel names from the builtin robot).
//!
//! It is NOT the simulator's output: it exists so the offline protocol, plots and report
//! can be exercised (tests, `reproduce --synthetic`) without running physics. Each demo
//! is a seeded draw of duration, pressure, left/right balance, partner size and a
//! monotone time warp; observed and controlled DoFs share these latent factors, so a
//! model that infers them from the observations beats the mean trajectory.

use std::f64::consts::PI;

use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde_json::json;

use crate::dataset::{Dataset, DemoRecord, DofNames, KEYPOINTS, pose_dof_names};
use crate::error::{Error, Result};

/// Preset name written into a fixture's manifest.
pub const FIXTURE_PRESET: &str = "synthetic";

/// The manifest column names the fixture (and the real generator) uses.
pub fn dof_names() -> DofNames {
    let robot = robots::RobotModel::builtin().ok();
    let sensors = match &robot {
        Some(r) => r.sensors().iter().map(|s| s.name.clone()).collect(),
        None => (0..crate::dataset::SENSOR_DOFS)
            .map(|i| format!("sensor_{i}"))
            .collect(),
    };
    let joints = match &robot {
        Some(r) => r
            .commanded_dofs()
            .iter()
            .filter_map(|&d| r.dof_joint(d).map(|j| r.joints()[j].name.clone()))
            .collect(),
        None => Vec::new(),
    };
    DofNames {
        pose: pose_dof_names(),
        sensors,
        joints,
        operator: robots::Channel::ALL.iter().map(|c| c.name()).collect(),
    }
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Arm-raise envelope over phase: up by 0.3, down after 0.8.
fn raise(p: f64) -> f64 {
    smoothstep((p - 0.08) / 0.22) - smoothstep((p - 0.78) / 0.17)
}

/// Contact envelope over phase: between about 0.3 and 0.75.
fn contact(p: f64) -> f64 {
    smoothstep((p - 0.28) / 0.12) - smoothstep((p - 0.68) / 0.12)
}

fn gauss(r: &mut ChaCha8Rng) -> f64 {
    <StandardNormal as Distribution<f64>>::sample(&StandardNormal, r)
}

/// `n` synthetic demos from `seed`; every 8th is a no-contact edge case (`kept: false`).
pub fn synthetic_dataset(seed: u64, n: usize, frames: (usize, usize)) -> Result<Dataset> {
    if n == 0 || frames.0 < 2 || frames.1 < frames.0 {
        return Err(Error::arg(
            "fixture",
            format!("bad size: {n} demos, frames {frames:?}"),
        ));
    }
    let robot =
        robots::RobotModel::builtin().map_err(|e| Error::arg("robot model", e.to_string()))?;
    let names = dof_names();
    let rest_l = robots::REST_LEFT;
    let emb_l = robots::EMBRACE_LEFT;
    let (rest_r, emb_r) = (robots::mirror_arm_q(&rest_l), robots::mirror_arm_q(&emb_l));
    // Per-sensor contact gain (fixed for the dataset): some pads never touch the partner.
    let mut grng = ChaCha8Rng::seed_from_u64(seed ^ 0x5e45_0a11);
    let gains: Vec<f64> = robot
        .sensors()
        .iter()
        .map(|s| {
            let touch: f64 = grng.random();
            let base = if s.channel.is_some() { 1.0 } else { 0.6 };
            if touch < 0.25 {
                0.0
            } else {
                base * (0.5 + touch)
            }
        })
        .collect();
    let part_gain = [1.2, 1.0, 0.8, 0.6];
    let mut demos = Vec::with_capacity(n);
    for j in 0..n {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        r.set_stream(j as u64 + 1);
        let t = r.random_range(frames.0..=frames.1);
        let no_contact = j % 8 == 7;
        let pressure = if no_contact {
            0.0
        } else {
            r.random_range(0.6..1.4)
        };
        let balance = r.random_range(-0.35..0.35);
        let size = r.random_range(0.85..1.15);
        let warp = r.random_range(-0.12..0.12);
        let lean = r.random_range(-20.0..20.0);
        let mut pose = DMatrix::zeros(t, 16);
        let mut conf = DMatrix::zeros(t, 8);
        let mut sensors = DMatrix::<u8>::zeros(t, 61);
        let mut joints = DMatrix::zeros(t, 12);
        let mut operator = DMatrix::zeros(t, 8);
        for i in 0..t {
            let u = i as f64 / (t - 1) as f64;
            let p = (u + warp * (PI * u).sin() / PI).clamp(0.0, 1.0);
            let (up, touch) = (raise(p), contact(p) * pressure);
            // Partner distance (m): 2 → 0.45 while approaching, back out at the end.
            let dist = 2.0 - 1.55 * (smoothstep(p / 0.3) - smoothstep((p - 0.8) / 0.2));
            let scale = 260.0 / dist;
            let cx = 320.0 + lean;
            let cy = 120.0 + 90.0 * (2.0 - dist);
            let sh = 0.2 * size * scale;
            let wrist_up = 0.35 * up * scale;
            let kp: [(f64, f64); 8] = [
                (cx, cy),
                (cx - sh, cy + 0.05 * scale),
                (cx - 1.2 * sh, cy + 0.3 * scale - 0.5 * wrist_up),
                (cx - 1.1 * sh, cy + 0.55 * scale - wrist_up),
                (cx + sh, cy + 0.05 * scale),
                (cx + 1.2 * sh, cy + 0.3 * scale - 0.5 * wrist_up),
                (cx + 1.1 * sh, cy + 0.55 * scale - wrist_up),
                (cx, cy + 0.5 * scale * size),
            ];
            for (k, &(x, y)) in kp.iter().enumerate() {
                // Wrists are often occluded during contact; everything else rarely missed.
                let miss_p = if KEYPOINTS[k].0.ends_with("wrist") {
                    0.04 + 0.3 * touch.min(1.0)
                } else {
                    0.02
                };
                if r.random::<f64>() < miss_p {
                    continue;
                }
                conf[(i, k)] = r.random_range(0.5..1.0);
                pose[(i, 2 * k)] = x + 2.0 * gauss(&mut r);
                pose[(i, 2 * k + 1)] = y + 2.0 * gauss(&mut r);
            }
            for (s, spec) in robot.sensors().iter().enumerate() {
                let side = match spec.channel.map(|c| c.side) {
                    Some(robots::Side::Left) => 1.0 + balance,
                    Some(robots::Side::Right) => 1.0 - balance,
                    None => 1.0,
                };
                let v = 70.0 * gains[s] * side * touch + 1.5 * gauss(&mut r) + 1.0;
                sensors[(i, s)] = v.round().clamp(0.0, 255.0) as u8;
            }
            for (c, ch) in robots::Channel::ALL.iter().enumerate() {
                let side = if ch.side == robots::Side::Left {
                    1.0 + balance
                } else {
                    1.0 - balance
                };
                // The operator answers the partner's pressure slightly ahead of the pads.
                let lead = contact((p + 0.02).min(1.0)) * pressure;
                operator[(i, c)] =
                    (45.0 * part_gain[ch.part_index()] * side * lead + gauss(&mut r)).max(0.0);
            }
            let close = up * (1.0 + 0.25 * (1.0 - size) + 0.1 * touch);
            for a in 0..6 {
                joints[(i, a)] = rest_l[a] + close * (emb_l[a] - rest_l[a]) + 0.004 * gauss(&mut r);
                joints[(i, 6 + a)] =
                    rest_r[a] + close * (emb_r[a] - rest_r[a]) + 0.004 * gauss(&mut r);
            }
        }
        demos.push(DemoRecord {
            id: format!("s{j:03}"),
            participant: format!("synthetic-{}", j % 4),
            behaviour: if no_contact {
                "no_contact".into()
            } else {
                "hug".into()
            },
            kept: !no_contact,
            reason: if no_contact {
                "no significant contact".into()
            } else {
                "contact on both arms".into()
            },
            pose,
            pose_conf: conf,
            sensors,
            joints,
            operator,
            meta: json!({"synthetic": true, "seed": seed, "pressure": pressure, "balance": balance,
                         "size": size, "time_warp": warp}),
        });
    }
    Ok(Dataset::new(seed, FIXTURE_PRESET, names, demos))
}

/// Position of a channel's arm part in [`robots::ArmPart::ALL`].
trait PartIndex {
    fn part_index(&self) -> usize;
}

impl PartIndex for robots::Channel {
    fn part_index(&self) -> usize {
        self.index() % 4
    }
}
