//! Sensor calibration: press a probe onto every pad with a ladder of known forces and
//! record the raw response (what `hugbench sensors` writes).
//!
//! For each pad, in a fresh [`RobotWorld`] at the rest pose (motors at full Panda
//! torque by default so the arm barely yields): a small dynamic box probe (PROP group,
//! gravity off, rotations locked, footprint a quarter of the pad's) is placed 0.5 mm above the
//! pad and pushed along the pad's inward normal by a constant external force from the
//! ladder. After [`CalibrationConfig::settle_s`] the raw counts of all 61 pads are
//! averaged over [`CalibrationConfig::measure_s`]. A sensor is dead if its response at
//! the top force is at most [`CalibrationConfig::dead_max_raw`]; crosstalk of a press
//! is the largest mean reading on pads of other groups over the pressed pad's reading,
//! at the top force.

use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rapier3d::prelude::*;
use robots::RobotModel;
use serde::{Deserialize, Serialize};

use crate::conventions::{self, prop_groups};
use crate::convert::{iso_to_rapier, vec_to_rapier};
use crate::error::{Error, Result};
use crate::robot::{RobotWorld, SimConfig};
use crate::sensor::{SensorConfig, SensorModel};

/// RNG stream id of the calibration noise (one stream per pad after this offset).
pub const STREAM_CALIBRATION: u64 = 0x0ca1_0000;

/// Calibration settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CalibrationConfig {
    /// Force ladder (N), strictly increasing, starting at 0 for the baseline.
    pub forces_n: Vec<f64>,
    /// Settling time at each rung (s).
    pub settle_s: f64,
    /// Averaging window at each rung (s).
    pub measure_s: f64,
    /// Probe mass (kg).
    pub probe_mass_kg: f64,
    /// Probe half thickness (m).
    pub probe_half_thickness_m: f64,
    /// Probe footprint as a fraction of the pad's (0, 1].
    pub probe_footprint: f64,
    /// A sensor whose mean raw at the top force is at most this is dead.
    pub dead_max_raw: f64,
    /// Master seed of the sensor noise.
    pub seed: u64,
    /// Physics settings during calibration.
    pub sim: SimConfig,
    /// Sensor model under calibration.
    pub sensor: SensorConfig,
}

impl Default for CalibrationConfig {
    fn default() -> Self {
        CalibrationConfig {
            forces_n: vec![0.0, 5.0, 10.0, 20.0, 40.0],
            settle_s: 0.25,
            measure_s: 0.1,
            probe_mass_kg: 0.1,
            probe_half_thickness_m: 0.01,
            // Half the pad's read the long hand pads 6 % low at 40 N (125 vs 133 raw),
            // a quarter reads them right: the flat probe cannot turn with the hand
            // (2.8° at 40 N), and a wide one then bears on its edge.
            probe_footprint: 0.25,
            dead_max_raw: 2.0,
            seed: 2020,
            sim: SimConfig {
                torque_scale: 1.0,
                ..SimConfig::default()
            },
            sensor: SensorConfig::default(),
        }
    }
}

impl CalibrationConfig {
    /// Check every field; errors name the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, reason: &str| {
            Err(Error::Invalid {
                field: field.into(),
                reason: reason.into(),
            })
        };
        if self.forces_n.is_empty()
            || self.forces_n.iter().any(|f| !(f.is_finite() && *f >= 0.0))
            || self.forces_n.windows(2).any(|w| w[1] <= w[0])
        {
            return bad(
                "forces_n",
                "must be non-empty, finite, ≥ 0 and strictly increasing",
            );
        }
        for (field, v) in [
            ("settle_s", self.settle_s),
            ("measure_s", self.measure_s),
            ("probe_mass_kg", self.probe_mass_kg),
            ("probe_half_thickness_m", self.probe_half_thickness_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, "must be finite and > 0");
            }
        }
        if !(self.probe_footprint > 0.0 && self.probe_footprint <= 1.0) {
            return bad("probe_footprint", "must be in (0, 1]");
        }
        if !(self.dead_max_raw.is_finite() && self.dead_max_raw >= 0.0) {
            return bad("dead_max_raw", "must be finite and ≥ 0");
        }
        self.sim.validate()?;
        self.sensor.validate()
    }
}

/// Mean raw reading of the pressed pad at one ladder force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResponsePoint {
    /// Probe force (N).
    pub force_n: f64,
    /// Mean raw count over the measuring window (0–255).
    pub raw: f64,
    /// How far the pad turned under this press (deg): the angle between the normal the
    /// probe force was applied along and the pad's normal at the end of the window.
    /// The pad reads the normal share of the force, `force_n · cos(tilt)`; the pad
    /// turns as the arm's position motors yield.
    #[serde(default)]
    pub tilt_deg: f64,
}

/// Calibration of one sensor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorCalibration {
    pub name: String,
    /// Link name.
    pub link: String,
    /// Group name.
    pub group: String,
    /// Operator channel name, `None` on chest and back.
    pub channel: Option<String>,
    pub response: Vec<ResponsePoint>,
    /// Response strictly increasing along the ladder.
    pub monotonic: bool,
    /// Largest other-group reading over this pad's, at the top force.
    pub crosstalk: f64,
}

/// Result of [`calibrate`] (written as `sensors.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationReport {
    pub count: usize,
    pub groups: usize,
    pub sensors: Vec<SensorCalibration>,
    /// Names of sensors that did not respond.
    pub dead: Vec<String>,
    /// Largest crosstalk over all presses.
    pub crosstalk_max: f64,
    /// Sensor gain used (N per count).
    pub gain_n_per_count: f64,
}

/// Calibrate every sensor of `model`.
pub fn calibrate(model: &RobotModel, cfg: &CalibrationConfig) -> Result<CalibrationReport> {
    let all: Vec<usize> = (0..model.sensors().len()).collect();
    calibrate_sensors(model, cfg, &all)
}

/// Calibrate the listed sensors only (indices into the model's sensors).
pub fn calibrate_sensors(
    model: &RobotModel,
    cfg: &CalibrationConfig,
    which: &[usize],
) -> Result<CalibrationReport> {
    cfg.validate()?;
    let sensors = which
        .iter()
        .map(|&i| calibrate_one(model, cfg, i))
        .collect::<Result<Vec<_>>>()?;
    Ok(report(model, cfg, sensors))
}

/// Press one sensor (index into the model's sensors) through the ladder. Each press
/// runs in its own world with its own noise stream, so presses can run in parallel
/// and be assembled with [`report`] in any grouping with identical results.
pub fn calibrate_one(
    model: &RobotModel,
    cfg: &CalibrationConfig,
    i: usize,
) -> Result<SensorCalibration> {
    if i >= model.sensors().len() {
        return Err(Error::Invalid {
            field: "sensor index".into(),
            reason: format!("{i} out of range"),
        });
    }
    cfg.validate()?;
    press_one(model, cfg, i)
}

/// The report of finished presses (in the given order): dead sensors and the largest
/// crosstalk.
pub fn report(
    model: &RobotModel,
    cfg: &CalibrationConfig,
    sensors: Vec<SensorCalibration>,
) -> CalibrationReport {
    let dead = sensors
        .iter()
        .filter(|s| s.response.last().is_none_or(|r| r.raw <= cfg.dead_max_raw))
        .map(|s| s.name.clone())
        .collect();
    let crosstalk_max = sensors.iter().map(|s| s.crosstalk).fold(0.0, f64::max);
    CalibrationReport {
        count: model.sensors().len(),
        groups: model.groups().len(),
        sensors,
        dead,
        crosstalk_max,
        gain_n_per_count: cfg.sensor.gain_n_per_count,
    }
}

fn press_one(model: &RobotModel, cfg: &CalibrationConfig, i: usize) -> Result<SensorCalibration> {
    let spec = &model.sensors()[i];
    let mut world = RobotWorld::new(model, &cfg.sim)?;
    let mut sensors = SensorModel::new(model, &cfg.sensor)?;
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    rng.set_stream(STREAM_CALIBRATION + i as u64);

    let pad_pose = |w: &RobotWorld| w.link_poses()[spec.link] * spec.pose;
    let pose = pad_pose(&world);
    let h = &spec.half_extents;
    let t = cfg.probe_half_thickness_m;
    let mut probe_pose = pose;
    probe_pose.translation.vector = (pose * Point3::new(0.0, 0.0, h.z + t + 5e-4)).coords;
    let body = world.physics.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(iso_to_rapier(&probe_pose))
            .gravity_scale(0.0)
            .lock_rotations()
            .can_sleep(false)
            .build(),
    );
    let f = cfg.probe_footprint;
    let col = ColliderBuilder::cuboid((h.x * f) as f32, (h.y * f) as f32, t as f32)
        .mass(cfg.probe_mass_kg as f32)
        .friction(1.0)
        .collision_groups(prop_groups())
        .build();
    world
        .physics
        .colliders
        .insert_with_parent(col, body, &mut world.physics.bodies);

    let substeps = conventions::SUBSTEPS as usize;
    let samples = |s: f64| ((s / cfg.sensor.sample_dt_s).round() as usize).max(1);
    let n = model.sensors().len();
    let mut response = Vec::with_capacity(cfg.forces_n.len());
    let mut top_means = vec![0.0; n];
    for &force in &cfg.forces_n {
        let normal = pad_pose(&world).rotation * Vector3::z();
        if let Some(rb) = world.physics.bodies.get_mut(body) {
            rb.reset_forces(true);
            rb.add_force(vec_to_rapier(&(-normal * force)), true);
        }
        let mut sum = vec![0.0; n];
        let (settle, measure) = (samples(cfg.settle_s), samples(cfg.measure_s));
        for k in 0..settle + measure {
            for _ in 0..substeps {
                world.step();
            }
            let mean = world.take_mean_pad_forces();
            let raw = sensors.read(&mean, &world.q(), &mut rng)?;
            if k >= settle {
                for (s, r) in sum.iter_mut().zip(raw) {
                    *s += r as f64 / measure as f64;
                }
            }
        }
        let now = pad_pose(&world).rotation * Vector3::z();
        response.push(ResponsePoint {
            force_n: force,
            raw: sum[i],
            tilt_deg: now.dot(&normal).clamp(-1.0, 1.0).acos().to_degrees(),
        });
        top_means = sum;
    }
    let monotonic = response.windows(2).all(|w| w[1].raw > w[0].raw);
    let own = top_means[i];
    let other = (0..n)
        .filter(|j| model.sensors()[*j].group != spec.group)
        .map(|j| top_means[j])
        .fold(0.0, f64::max);
    let crosstalk = if own > 0.0 {
        other / own
    } else {
        f64::INFINITY.min(1.0e9)
    };
    Ok(SensorCalibration {
        name: spec.name.clone(),
        link: spec.link_name.clone(),
        group: model.groups()[spec.group].clone(),
        channel: spec.channel.map(|c| c.name()),
        response,
        monotonic,
        crosstalk,
    })
}

impl CalibrationReport {
    /// Pretty JSON (the `sensors.json` content).
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(self).map_err(|e| Error::Invalid {
            field: "report".into(),
            reason: e.to_string(),
        })
    }

    /// A short markdown summary and one table row per sensor.
    pub fn to_markdown(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(s, "# Sensor calibration\n");
        let _ = writeln!(
            s,
            "{} sensors, {} groups, gain {} N/count. Dead: {}. Non-monotonic: {}. Max crosstalk: {:.4}.\n",
            self.count,
            self.groups,
            self.gain_n_per_count,
            if self.dead.is_empty() {
                "none".to_string()
            } else {
                self.dead.join(", ")
            },
            {
                let nm: Vec<&str> = self
                    .sensors
                    .iter()
                    .filter(|x| !x.monotonic)
                    .map(|x| x.name.as_str())
                    .collect();
                if nm.is_empty() {
                    "none".to_string()
                } else {
                    nm.join(", ")
                }
            },
            self.crosstalk_max
        );
        let forces: Vec<f64> = self
            .sensors
            .first()
            .map(|x| x.response.iter().map(|r| r.force_n).collect())
            .unwrap_or_default();
        let _ = write!(s, "| sensor | group | channel |");
        for f in &forces {
            let _ = write!(s, " raw @ {f} N |");
        }
        let _ = writeln!(s, " monotonic | crosstalk |");
        let _ = write!(s, "|---|---|---|");
        for _ in &forces {
            let _ = write!(s, "---|");
        }
        let _ = writeln!(s, "---|---|");
        for x in &self.sensors {
            let _ = write!(
                s,
                "| {} | {} | {} |",
                x.name,
                x.group,
                x.channel.as_deref().unwrap_or("—")
            );
            for r in &x.response {
                let _ = write!(s, " {:.1} |", r.raw);
            }
            let _ = writeln!(
                s,
                " {} | {:.4} |",
                if x.monotonic { "yes" } else { "NO" },
                x.crosstalk
            );
        }
        s
    }
}
