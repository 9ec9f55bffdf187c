//! Sensor and pose faults for the online protocol (robustness, issue 5 item 3).
//!
//! A [`Faults`] value describes what goes wrong with the robot's perception; it is
//! applied to **what the controller sees** each 30 Hz frame (the BIP filter's inputs),
//! never to the physics, the partner or the success criteria:
//! - `dead`: these sensors read 0 throughout;
//! - `stuck`: these sensors read 255 (saturated) throughout;
//! - `occlusions`: time windows `[start_s, end_s)` (s since the episode start) in
//!   which the camera reports every keypoint as missed (confidence 0, as OpenPose does
//!   when it loses the person); the filter then skips the pose DoFs.
//!
//! Sensors are named as in the robot manifest (`left_hand_0`, `back_centre_2`, …) or
//! by group (`left_hand`, `back_centre`, …: every sensor of the group).
//!
//! The retargeting controller's force loop inside the episode runner still reads the
//! true sensor values: a fault here models a broken link between the sensors and the
//! learned model, not a broken pad. The `safety` criterion is always judged on the
//! true readings.
//!
//! Use it from the library by setting [`OnlineConfig::faults`](super::OnlineConfig)
//! (TOML `[online.faults]`), or from the command line with `hugbench online --fault
//! NAME` (one of [`Faults::PRESETS`], repeatable), which runs the whole protocol once
//! per fault and reports the success rate of each ([`super::FaultReport`]).

use robots::{RobotModel, SENSOR_COUNT};
use serde::{Deserialize, Serialize};
use sim::camera::Keypoint;

use crate::error::{Error, Result};

/// Perception faults of an online run (see the module docs). The default is no fault.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Faults {
    /// Sensors (or groups) that read 0 throughout.
    pub dead: Vec<String>,
    /// Sensors (or groups) stuck at 255 throughout.
    pub stuck: Vec<String>,
    /// Windows `[start_s, end_s)` during which every keypoint is missed.
    pub occlusions: Vec<[f64; 2]>,
}

impl Faults {
    /// Names accepted by [`Faults::preset`], in a fixed order.
    pub const PRESETS: [&'static str; 7] = [
        "none",
        "dead_left_hand",
        "dead_back",
        "stuck_chest",
        "stuck_left_upper_arm",
        "occlusion_1s",
        "occlusion_3s",
    ];

    /// A named fault scenario:
    /// - `none`: no fault (the baseline);
    /// - `dead_left_hand`: the 4 left-hand pads read 0;
    /// - `dead_back`: all 15 back pads read 0;
    /// - `stuck_chest`: one chest pad (`chest_centre_0`) reads 255;
    /// - `stuck_left_upper_arm`: one upper-arm pad (`left_upper_arm_0`) reads 255;
    /// - `occlusion_1s`: the partner is lost by the camera for 1 s, 2–3 s into the
    ///   trial (the approach and arm raise of a standard hug);
    /// - `occlusion_3s`: lost for 3 s, 2–5 s into the trial (approach, raise, contact).
    pub fn preset(name: &str) -> Result<Faults> {
        let s = |v: &[&str]| v.iter().map(|x| (*x).to_string()).collect::<Vec<_>>();
        let f = match name {
            "none" => Faults::default(),
            "dead_left_hand" => Faults {
                dead: s(&["left_hand"]),
                ..Faults::default()
            },
            "dead_back" => Faults {
                dead: s(&["back_left", "back_centre", "back_right"]),
                ..Faults::default()
            },
            "stuck_chest" => Faults {
                stuck: s(&["chest_centre_0"]),
                ..Faults::default()
            },
            "stuck_left_upper_arm" => Faults {
                stuck: s(&["left_upper_arm_0"]),
                ..Faults::default()
            },
            "occlusion_1s" => Faults {
                occlusions: vec![[2.0, 3.0]],
                ..Faults::default()
            },
            "occlusion_3s" => Faults {
                occlusions: vec![[2.0, 5.0]],
                ..Faults::default()
            },
            _ => {
                return Err(Error::arg(
                    "--fault",
                    format!("unknown fault `{name}` ({})", Faults::PRESETS.join(", ")),
                ));
            }
        };
        Ok(f)
    }

    /// No fault at all.
    pub fn is_empty(&self) -> bool {
        self.dead.is_empty() && self.stuck.is_empty() && self.occlusions.is_empty()
    }

    /// Checks the windows and resolves the names against `robot`; the error names the
    /// offending entry.
    pub fn resolve(&self, robot: &RobotModel) -> Result<FaultMask> {
        let mut mask = FaultMask {
            sensor: [None; SENSOR_COUNT],
            occlusions: Vec::new(),
        };
        let groups = robot.groups();
        for (field, names, value) in [("dead", &self.dead, 0u8), ("stuck", &self.stuck, 255u8)] {
            for (k, name) in names.iter().enumerate() {
                let hits: Vec<usize> = robot
                    .sensors()
                    .iter()
                    .enumerate()
                    .filter(|(_, s)| {
                        s.name == *name || groups.get(s.group).is_some_and(|g| g == name)
                    })
                    .map(|(i, _)| i)
                    .collect();
                if hits.is_empty() {
                    return Err(Error::arg(
                        format!("online.faults.{field}[{k}]"),
                        format!("`{name}` is neither a sensor nor a group of the robot"),
                    ));
                }
                for i in hits {
                    if mask.sensor[i].is_some_and(|v| v != value) {
                        return Err(Error::arg(
                            format!("online.faults.{field}[{k}]"),
                            format!(
                                "sensor `{}` is both dead and stuck",
                                robot.sensors()[i].name
                            ),
                        ));
                    }
                    mask.sensor[i] = Some(value);
                }
            }
        }
        for (k, &[a, b]) in self.occlusions.iter().enumerate() {
            if !(a.is_finite() && b.is_finite() && a >= 0.0 && b > a) {
                return Err(Error::arg(
                    format!("online.faults.occlusions[{k}]"),
                    format!("needs 0 <= start < end (finite, s), got [{a}, {b}]"),
                ));
            }
            mask.occlusions.push([a, b]);
        }
        Ok(mask)
    }
}

/// [`Faults`] resolved against a robot: per sensor an override, and the windows.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultMask {
    /// `Some(v)`: sensor `i` reads `v` whatever it measures.
    sensor: [Option<u8>; SENSOR_COUNT],
    occlusions: Vec<[f64; 2]>,
}

impl FaultMask {
    /// No fault.
    pub fn none() -> FaultMask {
        FaultMask {
            sensor: [None; SENSOR_COUNT],
            occlusions: Vec::new(),
        }
    }

    /// Overrides the faulty sensors' readings.
    pub fn apply_sensors(&self, raw: &mut [u8; SENSOR_COUNT]) {
        for (r, m) in raw.iter_mut().zip(&self.sensor) {
            if let Some(v) = m {
                *r = *v;
            }
        }
    }

    /// Whether the camera is occluded at `t_s`.
    pub fn occluded(&self, t_s: f64) -> bool {
        self.occlusions.iter().any(|&[a, b]| t_s >= a && t_s < b)
    }

    /// Marks every keypoint missed (0, 0, confidence 0) when occluded at `t_s`.
    pub fn apply_keypoints(&self, t_s: f64, keypoints: &mut [Keypoint]) {
        if self.occluded(t_s) {
            for k in keypoints {
                *k = Keypoint::MISSING;
            }
        }
    }
}

/// The protocol's outcome under one fault (an entry of `faults.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultOutcome {
    /// Preset name (or `config` for the `[online.faults]` section).
    pub name: String,
    /// The fault itself.
    pub faults: Faults,
    /// Protocol success rates under the fault.
    pub overall: super::Rate,
    pub seen: super::Rate,
    pub novel: super::Rate,
    pub standard: super::Rate,
    pub edge_cases: super::Rate,
    /// Population-mode rate (when `--population` was given).
    pub population: Option<super::Rate>,
    /// How often each criterion failed (all trials).
    pub failures: std::collections::BTreeMap<String, u64>,
    /// Largest true reading of any sensor over all trials (raw).
    pub max_sensor_raw: f64,
    /// Largest true reading the robot is answerable for (the `safety` criterion's
    /// value; the partner's own arms on chest and back excluded), raw.
    #[serde(default)]
    pub max_robot_raw: f64,
    /// Trials failing `safety`: a true reading the robot applies above the cap.
    pub safety_violations: usize,
    /// Trials with any true reading above the cap (the partner's own press included).
    #[serde(default)]
    pub over_cap_any: usize,
    /// Frames, over all trials, with a non-finite model prediction.
    pub nonfinite_frames: usize,
    /// Frames, over all trials, whose filter update failed numerically.
    pub update_failures: usize,
    /// Output directory of this fault's full run, relative to the report.
    pub dir: String,
}

/// `faults.json`: the protocol under each fault, the same model and seed throughout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultReport {
    pub version: u32,
    pub seed: u64,
    pub variant: String,
    pub safety_cap_raw: f64,
    pub faults: Vec<FaultOutcome>,
}

impl FaultOutcome {
    /// Summarises a finished run under `faults`.
    pub fn of(name: &str, faults: &Faults, run: &super::OnlineRun, dir: &str) -> FaultOutcome {
        let r = &run.result;
        let s = &r.success_rate;
        let cap = r.config.criteria.safety_cap_raw;
        let mut failures = std::collections::BTreeMap::new();
        for t in &r.trials {
            for c in &t.failed {
                *failures.entry(c.clone()).or_insert(0) += 1;
            }
        }
        let ticks = run
            .protocol
            .iter()
            .chain(&run.population)
            .flat_map(|t| &t.ticks);
        let (mut nonfinite, mut update) = (0, 0);
        for t in ticks {
            nonfinite += usize::from(t.nonfinite);
            update += usize::from(t.update_failed);
        }
        FaultOutcome {
            name: name.into(),
            faults: faults.clone(),
            overall: s.overall,
            seen: s.seen,
            novel: s.novel,
            standard: s.standard,
            edge_cases: s.edge_cases,
            population: r.population.as_ref().map(|p| p.rate),
            failures,
            max_sensor_raw: r.trials.iter().map(|t| t.max_force_raw).fold(0.0, f64::max),
            max_robot_raw: r.trials.iter().map(robot_raw).fold(0.0, f64::max),
            safety_violations: r.trials.iter().filter(|t| robot_raw(t) > cap).count(),
            over_cap_any: r.trials.iter().filter(|t| t.max_force_raw > cap).count(),
            nonfinite_frames: nonfinite,
            update_failures: update,
            dir: dir.into(),
        }
    }
}

/// A trial's `safety` value; files from before the split count every reading.
fn robot_raw(t: &super::TrialRecord) -> f64 {
    t.max_robot_force_raw.unwrap_or(t.max_force_raw)
}

/// `faults.md`: one row per fault.
pub fn faults_markdown(r: &FaultReport) -> String {
    use std::fmt::Write as _;
    let rate = |x: &super::Rate| match x.rate {
        Some(p) => format!("{:.0} % ({}/{})", 100.0 * p, x.successes, x.trials),
        None => "—".into(),
    };
    let mut o = String::new();
    let _ = writeln!(o, "# Online protocol under perception faults\n");
    let _ = writeln!(
        o,
        "Model {} (trained once), master seed {}: every fault runs the same trials with the same seeds; only \
         what the model sees differs. Faults act on the model's inputs, not on the physics, the retargeter's \
         force loop or the criteria (`safety` is judged on the true readings the robot applies, cap {} raw; \
         \"any over cap\" also counts the partner's own arms pressing the chest and back).\n",
        r.variant, r.seed, r.safety_cap_raw
    );
    let _ = writeln!(
        o,
        "| fault | overall | seen | novel | standard hugs | edge cases | population | largest true reading (raw) | largest the robot applies (raw) | trials over cap (robot) | any over cap | non-finite frames | failed updates | failed criteria |"
    );
    let _ = writeln!(
        o,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for f in &r.faults {
        let fails = if f.failures.is_empty() {
            "none".to_string()
        } else {
            f.failures
                .iter()
                .map(|(k, v)| format!("{k}: {v}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(
            o,
            "| [{}]({}/online.md) | {} | {} | {} | {} | {} | {} | {:.0} | {:.0} | {} | {} | {} | {} | {} |",
            f.name,
            f.dir,
            rate(&f.overall),
            rate(&f.seen),
            rate(&f.novel),
            rate(&f.standard),
            rate(&f.edge_cases),
            f.population.as_ref().map_or("—".into(), rate),
            f.max_sensor_raw,
            f.max_robot_raw,
            f.safety_violations,
            f.over_cap_any,
            f.nonfinite_frames,
            f.update_failures,
            fails
        );
    }
    let _ = writeln!(o, "\nFault definitions:\n");
    for f in &r.faults {
        let _ = writeln!(
            o,
            "- `{}`: dead {:?}, stuck at 255 {:?}, occlusion windows (s) {:?}",
            f.name, f.faults.dead, f.faults.stuck, f.faults.occlusions
        );
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot() -> RobotModel {
        RobotModel::builtin().unwrap()
    }

    #[test]
    fn presets_resolve_and_unknown_names_are_errors() {
        let r = robot();
        for name in Faults::PRESETS {
            let f = Faults::preset(name).unwrap();
            assert_eq!(f.is_empty(), name == "none", "{name}");
            f.resolve(&r).unwrap();
        }
        let e = Faults::preset("dead_everything").unwrap_err().to_string();
        assert!(e.contains("--fault") && e.contains("dead_back"), "{e}");
        let bad = Faults {
            dead: vec!["left_hand_9".into()],
            ..Faults::default()
        };
        let e = bad.resolve(&r).unwrap_err().to_string();
        assert!(
            e.contains("online.faults.dead[0]") && e.contains("left_hand_9"),
            "{e}"
        );
        let both = Faults {
            dead: vec!["left_hand".into()],
            stuck: vec!["left_hand_2".into()],
            ..Faults::default()
        };
        assert!(
            both.resolve(&r)
                .unwrap_err()
                .to_string()
                .contains("both dead and stuck")
        );
        for w in [[1.0, 1.0], [-1.0, 2.0], [0.0, f64::NAN]] {
            let f = Faults {
                occlusions: vec![[0.0, 1.0], w],
                ..Faults::default()
            };
            let e = f.resolve(&r).unwrap_err().to_string();
            assert!(e.contains("online.faults.occlusions[1]"), "{e}");
        }
    }

    #[test]
    fn masks_override_exactly_the_named_sensors_and_windows() {
        let r = robot();
        let f = Faults {
            dead: vec!["back_centre".into()],
            stuck: vec!["chest_left_0".into()],
            occlusions: vec![[2.0, 3.0]],
        };
        let m = f.resolve(&r).unwrap();
        let mut raw = [7u8; SENSOR_COUNT];
        m.apply_sensors(&mut raw);
        for (i, s) in r.sensors().iter().enumerate() {
            let want = if s.name.starts_with("back_centre_") {
                0
            } else if s.name == "chest_left_0" {
                255
            } else {
                7
            };
            assert_eq!(raw[i], want, "{}", s.name);
        }
        assert_eq!(raw.iter().filter(|&&v| v == 0).count(), 5);
        let seen = Keypoint {
            x_px: 10.0,
            y_px: 20.0,
            confidence: 0.9,
        };
        for (t, occluded) in [(1.99, false), (2.0, true), (2.99, true), (3.0, false)] {
            let mut kp = [seen; 3];
            m.apply_keypoints(t, &mut kp);
            assert_eq!(m.occluded(t), occluded);
            let want = if occluded { Keypoint::MISSING } else { seen };
            assert!(kp.iter().all(|k| *k == want), "t = {t}");
        }
        let mut raw = [7u8; SENSOR_COUNT];
        FaultMask::none().apply_sensors(&mut raw);
        assert!(raw.iter().all(|&v| v == 7));
    }
}
