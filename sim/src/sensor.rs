//! Force-sensor model: pad normal force (N) → raw 8-bit counts, as the dataset stores.
//!
//! Per sample (every [`SensorConfig::sample_dt_s`], default 1/30 s), for each pad:
//! 1. foam lag: first-order low-pass of the mean solver force, time constant
//!    [`SensorConfig::lag_time_constant_s`] (default 60 ms), exact exponential update;
//! 2. self-deformation false positives: bending a joint beyond a threshold squeezes
//!    the foam next to it; pads of the listed arm part read `n_per_rad · (|q − neutral| −
//!    threshold)` extra newtons (see [`SelfDeformation`]; defaults below);
//! 3. Gaussian noise, standard deviation [`SensorConfig::noise_sd_n`] (default 0.15 N);
//! 4. A/D: `raw = round(F / gain)` clamped to 0–255, gain [`SensorConfig::gain_n_per_count`]
//!    (default 0.3 N per count: 255 counts = 76.5 N; a firm hug of 30–40 N on a loaded
//!    pad reads 100–130, mid-range; only an unsafe squeeze saturates).
//!
//! Units: raw counts (u8); newtons = counts × gain.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use robots::{ArmPart, RobotModel, SENSOR_COUNT, Side, mirror_arm_q};
use serde::{Deserialize, Serialize};

use crate::conventions;
use crate::error::{Error, Result};

/// Full-scale raw count.
pub const RAW_MAX: u8 = 255;

/// Foam squeezed by the robot's own joint flexion, read by the pads of one arm part.
///
/// The flexion is measured on the left arm's convention; right-arm angles are first
/// mirrored ([`robots::mirror_arm_q`]), so one entry covers both arms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SelfDeformation {
    /// Arm part whose pads read the deformation.
    pub part: ArmPart,
    /// Panda joint number 1..=7.
    pub joint: usize,
    /// Joint angle at which that foam is relaxed (rad).
    pub neutral_rad: f64,
    /// Flexion |q − neutral| below which nothing registers (rad).
    pub threshold_rad: f64,
    /// Reading per radian of flexion beyond the threshold (N/rad).
    pub n_per_rad: f64,
}

/// Sensor model settings. Defaults: see the module docs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorConfig {
    /// Newtons per raw count.
    pub gain_n_per_count: f64,
    /// Foam first-order lag time constant (s).
    pub lag_time_constant_s: f64,
    /// Gaussian noise standard deviation (N), added before quantisation.
    pub noise_sd_n: f64,
    /// Time between readings (s).
    pub sample_dt_s: f64,
    /// Self-deformation false positives.
    pub self_deformation: Vec<SelfDeformation>,
}

impl Default for SensorConfig {
    fn default() -> Self {
        let sd = |part, joint, neutral_rad, threshold_rad, n_per_rad| SelfDeformation {
            part,
            joint,
            neutral_rad,
            threshold_rad,
            n_per_rad,
        };
        SensorConfig {
            gain_n_per_count: 0.3,
            lag_time_constant_s: 0.06,
            noise_sd_n: 0.15,
            sample_dt_s: conventions::SAMPLE_DT,
            self_deformation: vec![
                // Elbow crease: forearm (proximal) and upper-arm foam squeezed as j4 bends.
                sd(ArmPart::ForearmProximal, 4, 0.0, 1.2, 4.0),
                sd(ArmPart::UpperArm, 4, 0.0, 1.2, 3.0),
                // Shoulder: upper-arm foam squeezed when j1 swings far from rest.
                sd(ArmPart::UpperArm, 1, robots::REST_LEFT[0], 1.0, 2.0),
                // Wrist: hand foam squeezed when j6 bends away from straight (π).
                sd(ArmPart::Hand, 6, std::f64::consts::PI, 0.8, 3.0),
            ],
        }
    }
}

impl SensorConfig {
    /// Check every field; errors name the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: String, reason: &str| {
            Err(Error::Invalid {
                field,
                reason: reason.into(),
            })
        };
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !pos(self.gain_n_per_count) {
            return bad("gain_n_per_count".into(), "must be finite and > 0");
        }
        if !(self.lag_time_constant_s.is_finite() && self.lag_time_constant_s >= 0.0) {
            return bad("lag_time_constant_s".into(), "must be finite and ≥ 0");
        }
        if !(self.noise_sd_n.is_finite() && self.noise_sd_n >= 0.0) {
            return bad("noise_sd_n".into(), "must be finite and ≥ 0");
        }
        if !pos(self.sample_dt_s) {
            return bad("sample_dt_s".into(), "must be finite and > 0");
        }
        for (i, s) in self.self_deformation.iter().enumerate() {
            if !(1..=7).contains(&s.joint) {
                return bad(format!("self_deformation[{i}].joint"), "must be 1..=7");
            }
            if ![s.neutral_rad, s.threshold_rad, s.n_per_rad]
                .iter()
                .all(|v| v.is_finite())
                || s.threshold_rad < 0.0
                || s.n_per_rad < 0.0
            {
                return bad(
                    format!("self_deformation[{i}]"),
                    "angles finite, threshold and n_per_rad ≥ 0",
                );
            }
        }
        Ok(())
    }
}

/// A solver force as the foam takes it: non-finite values read as no force, pulls as 0.
fn pressing_force(f: f64) -> f64 {
    if f.is_finite() { f.max(0.0) } else { 0.0 }
}

/// Stateful sensor model for the 61 pads (the lag filter remembers).
#[derive(Debug, Clone)]
pub struct SensorModel {
    cfg: SensorConfig,
    /// Per sensor: (side, part) for arm pads.
    arm: Vec<Option<(Side, ArmPart)>>,
    left_dofs: [usize; 7],
    right_dofs: [usize; 7],
    dof: usize,
    filtered: [f64; SENSOR_COUNT],
    /// The lagged part of `filtered` read apart by [`SensorModel::read_split`].
    filtered_apart: [f64; SENSOR_COUNT],
}

impl SensorModel {
    pub fn new(model: &RobotModel, cfg: &SensorConfig) -> Result<Self> {
        cfg.validate()?;
        if model.sensors().len() != SENSOR_COUNT {
            return Err(Error::Invalid {
                field: "model sensors".into(),
                reason: format!("need {SENSOR_COUNT}"),
            });
        }
        Ok(SensorModel {
            cfg: cfg.clone(),
            arm: model
                .sensors()
                .iter()
                .map(|s| s.channel.map(|c| (c.side, c.part)))
                .collect(),
            left_dofs: model.arm_dofs(Side::Left),
            right_dofs: model.arm_dofs(Side::Right),
            dof: model.dof(),
            filtered: [0.0; SENSOR_COUNT],
            filtered_apart: [0.0; SENSOR_COUNT],
        })
    }

    pub fn config(&self) -> &SensorConfig {
        &self.cfg
    }

    /// Forget the foam state (all pads relaxed).
    pub fn reset(&mut self) {
        self.filtered = [0.0; SENSOR_COUNT];
        self.filtered_apart = [0.0; SENSOR_COUNT];
    }

    /// Self-deformation reading (N) of every pad at joint angles `q` (rad, per dof).
    pub fn self_deformation_n(&self, q: &[f64]) -> Result<[f64; SENSOR_COUNT]> {
        if q.len() != self.dof {
            return Err(Error::Invalid {
                field: "q".into(),
                reason: format!("{} values for {} dof", q.len(), self.dof),
            });
        }
        let arm_q = |dofs: &[usize; 7]| {
            let mut a = [0.0; 7];
            for (v, d) in a.iter_mut().zip(dofs) {
                *v = q[*d];
            }
            a
        };
        let left = arm_q(&self.left_dofs);
        let right = mirror_arm_q(&arm_q(&self.right_dofs));
        let mut out = [0.0; SENSOR_COUNT];
        for (o, a) in out.iter_mut().zip(&self.arm) {
            let Some((side, part)) = a else { continue };
            let angles = if *side == Side::Left { &left } else { &right };
            for s in self.cfg.self_deformation.iter().filter(|s| s.part == *part) {
                let flex = (angles[s.joint - 1] - s.neutral_rad).abs() - s.threshold_rad;
                if flex > 0.0 {
                    *o += s.n_per_rad * flex;
                }
            }
        }
        Ok(out)
    }

    /// Per-sample weight of the foam's first-order lag.
    fn alpha(&self) -> f64 {
        let tau = self.cfg.lag_time_constant_s;
        if tau > 0.0 {
            1.0 - (-self.cfg.sample_dt_s / tau).exp()
        } else {
            1.0
        }
    }

    /// Advance the foam by one sample with the mean pad forces (N) of that sample and
    /// return the noiseless continuous reading (N): lagged force + self-deformation.
    pub fn update(
        &mut self,
        forces_n: &[f64; SENSOR_COUNT],
        q: &[f64],
    ) -> Result<[f64; SENSOR_COUNT]> {
        Ok(self.advance(forces_n, q)?.0)
    }

    /// [`SensorModel::update`], also returning the self-deformation part (N).
    fn advance(
        &mut self,
        forces_n: &[f64; SENSOR_COUNT],
        q: &[f64],
    ) -> Result<([f64; SENSOR_COUNT], [f64; SENSOR_COUNT])> {
        let extra = self.self_deformation_n(q)?;
        let alpha = self.alpha();
        let mut out = [0.0; SENSOR_COUNT];
        for i in 0..SENSOR_COUNT {
            let f = pressing_force(forces_n[i]);
            self.filtered[i] += alpha * (f - self.filtered[i]);
            out[i] = self.filtered[i] + extra[i];
        }
        Ok((out, extra))
    }

    /// Noise and 8-bit A/D of continuous readings (N) → raw counts.
    pub fn quantise<R: Rng + ?Sized>(
        &self,
        reading_n: &[f64; SENSOR_COUNT],
        rng: &mut R,
    ) -> [u8; SENSOR_COUNT] {
        let mut out = [0u8; SENSOR_COUNT];
        for (o, f) in out.iter_mut().zip(reading_n) {
            let z: f64 = StandardNormal.sample(rng);
            *o = self.counts(*f, z);
        }
        out
    }

    fn counts(&self, reading_n: f64, z: f64) -> u8 {
        let counts = ((reading_n + self.cfg.noise_sd_n * z) / self.cfg.gain_n_per_count).round();
        counts.clamp(0.0, RAW_MAX as f64) as u8
    }

    /// One sample read twice with the same lag and noise draws: the readings of
    /// `forces_n` (exactly [`SensorModel::read`]: same values, same random draws), and
    /// the readings of the contact alone without the part `apart_n` of those forces
    /// (clamped to 0 ≤ apart ≤ force per pad): no self-deformation term, since the
    /// robot's own foam creasing presses on nobody. The foam lag is linear, so the
    /// second is the first minus that part's own lagged force and the self-deformation.
    pub fn read_split<R: Rng + ?Sized>(
        &mut self,
        forces_n: &[f64; SENSOR_COUNT],
        apart_n: &[f64; SENSOR_COUNT],
        q: &[f64],
        rng: &mut R,
    ) -> Result<([u8; SENSOR_COUNT], [u8; SENSOR_COUNT])> {
        let (reading, extra) = self.advance(forces_n, q)?;
        let alpha = self.alpha();
        let mut whole = [0u8; SENSOR_COUNT];
        let mut rest = [0u8; SENSOR_COUNT];
        for i in 0..SENSOR_COUNT {
            let a = pressing_force(apart_n[i]).min(pressing_force(forces_n[i]));
            self.filtered_apart[i] += alpha * (a - self.filtered_apart[i]);
            let z: f64 = StandardNormal.sample(rng);
            whole[i] = self.counts(reading[i], z);
            rest[i] = self.counts(reading[i] - self.filtered_apart[i] - extra[i], z);
        }
        Ok((whole, rest))
    }

    /// One sample: [`SensorModel::update`] then [`SensorModel::quantise`].
    pub fn read<R: Rng + ?Sized>(
        &mut self,
        forces_n: &[f64; SENSOR_COUNT],
        q: &[f64],
        rng: &mut R,
    ) -> Result<[u8; SENSOR_COUNT]> {
        let r = self.update(forces_n, q)?;
        Ok(self.quantise(&r, rng))
    }

    /// Raw counts → newtons.
    pub fn counts_to_n(&self, raw: u8) -> f64 {
        raw as f64 * self.cfg.gain_n_per_count
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// The split read keeps `read`'s values and draws; the part read apart goes
    /// through the same lag, so removing all of a pad's force removes its reading.
    #[test]
    fn split_read_matches_read_and_removes_the_part_apart() {
        let model = RobotModel::builtin().unwrap();
        let q = model.rest_q();
        let mut a = SensorModel::new(&model, &SensorConfig::default()).unwrap();
        let mut b = a.clone();
        let (mut ra, mut rb) = (ChaCha8Rng::seed_from_u64(5), ChaCha8Rng::seed_from_u64(5));
        // Chest and back pads: no self-deformation term.
        let p: Vec<usize> = (0..SENSOR_COUNT)
            .filter(|&i| model.sensors()[i].channel.is_none())
            .take(5)
            .collect();
        let mut forces = [0.0; SENSOR_COUNT];
        forces[p[0]] = 30.0;
        forces[p[1]] = 30.0;
        forces[p[2]] = 30.0;
        let mut apart = [0.0; SENSOR_COUNT];
        apart[p[0]] = 30.0; // all of it
        apart[p[1]] = 15.0; // half
        apart[p[2]] = 1e6; // more than there is: clamped to the whole
        apart[p[3]] = f64::NAN; // nothing there: ignored
        for _ in 0..60 {
            let (whole, rest) = a.read_split(&forces, &apart, &q, &mut ra).unwrap();
            assert_eq!(whole, b.read(&forces, &q, &mut rb).unwrap());
            for i in 0..SENSOR_COUNT {
                assert!(rest[i] <= whole[i]);
            }
        }
        let (whole, rest) = a.read_split(&forces, &apart, &q, &mut ra).unwrap();
        assert!((i32::from(whole[p[0]]) - 100).abs() <= 2, "{}", whole[p[0]]);
        assert!(
            rest[p[0]] <= 2 && rest[p[2]] <= 2,
            "{} {}",
            rest[p[0]],
            rest[p[2]]
        );
        assert!((i32::from(rest[p[1]]) - 50).abs() <= 2, "{}", rest[p[1]]);
        assert_eq!(rest[p[3]], whole[p[3]]);
        assert_eq!(rest[p[4]], whole[p[4]]);
        a.reset();
        assert_eq!(a.filtered_apart, [0.0; SENSOR_COUNT]);
    }

    /// A bent elbow creases the arm foam: the whole reading shows it, the contact
    /// reading does not, and a press on the same pad still shows in both.
    #[test]
    fn split_read_leaves_out_self_deformation() {
        let model = RobotModel::builtin().unwrap();
        let cfg = SensorConfig {
            noise_sd_n: 0.0,
            lag_time_constant_s: 0.0,
            ..SensorConfig::default()
        };
        let mut sm = SensorModel::new(&model, &cfg).unwrap();
        let mut q = model.rest_q();
        // Left elbow (joint 4) flexed 1.0 rad beyond the crease threshold.
        q[model.arm_dofs(Side::Left)[3]] = -2.2;
        let extra = sm.self_deformation_n(&q).unwrap();
        let creased: Vec<usize> = (0..SENSOR_COUNT).filter(|&i| extra[i] > 1.0).collect();
        assert!(!creased.is_empty());
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let none = [0.0; SENSOR_COUNT];
        let (whole, rest) = sm.read_split(&none, &none, &q, &mut rng).unwrap();
        let mut forces = [0.0; SENSOR_COUNT];
        forces[creased[0]] = 15.0;
        let (pressed_whole, pressed_rest) = sm.read_split(&forces, &none, &q, &mut rng).unwrap();
        for &i in &creased {
            assert!(whole[i] >= 3, "{}: {}", model.sensors()[i].name, whole[i]);
            assert_eq!(rest[i], 0, "{}", model.sensors()[i].name);
        }
        assert_eq!(pressed_rest[creased[0]], 50);
        assert!(pressed_whole[creased[0]] > 50);
    }
}
