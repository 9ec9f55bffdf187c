//! The demonstration dataset: a versioned directory of `.npy` arrays and JSON metadata.
//!
//! # On-disk layout (format version 1)
//!
//! ```text
//! DIR/
//!   manifest.json            written LAST: a directory without it is incomplete
//!   demos/<id>/pose.npy      T×16 float64  keypoint pixels, columns in `dofs.pose` order
//!   demos/<id>/pose_conf.npy T×8  float64  keypoint confidence in [0, 1]
//!   demos/<id>/sensors.npy   T×61 uint8    raw robot force-sensor values (0–255)
//!   demos/<id>/joints.npy    T×12 float64  joint commands, rad
//!   demos/<id>/operator.npy  T×8  float64  raw operator channel forces
//!   demos/<id>/meta.json     JSON object (see below)
//!   demos/<id>/episode.jsonl optional, `generate --record` only: the episode recording
//! ```
//!
//! `episode.jsonl` is a `sim::record` file (format `hugbench-episode`, JSON Lines:
//! header with robot, partner and camera geometry; one line per 30 Hz frame with
//! joint angles, link and segment poses, the 61 raw sensors, the 8 camera keypoints,
//! the partner phase, the 12 joint and 8 force commands; a trailer with the frame
//! count). It holds the same frames as the arrays and is what `hugbench render
//! --episode` draws. Loading a dataset ignores it.
//!
//! Every array is 2-D, C order, row `t` = frame `t` sampled at 30 Hz; all arrays of a
//! demo have the same number of rows T ≥ 2. Pose keypoints are OpenPose BODY_25 indices
//! 1–8 (neck, right shoulder/elbow/wrist, left shoulder/elbow/wrist, mid-hip) as
//! (x, y) pixel pairs: columns `neck_x, neck_y, r_shoulder_x, …, mid_hip_y`; a missed
//! keypoint is (0, 0) with confidence 0, never NaN. No float array holds NaN or ±inf.
//!
//! `manifest.json`:
//! ```json
//! {"version": 1, "seed": 7, "preset": "quick",
//!  "dofs": {"pose": [16 names], "sensors": [61 names], "joints": [12 names],
//!           "operator": [8 names]},
//!  "demos": [{"id": "d000", "participant": "train-0", "behaviour": "hug_long",
//!             "frames": 240, "kept": true, "reason": "contact on both arms"}]}
//! ```
//! Dropped demonstrations (`kept: false`, `reason` says why) are listed and stored too.
//! Only demos listed in the manifest belong to the dataset; other directories under
//! `demos/` and dot-files (temporaries of an interrupted writer) are ignored.
//! `meta.json` holds `id`, `participant`, `behaviour`, `kept`, `reason` (equal to the
//! manifest entry) plus free-form fields: the partner spec, the demo's seed, any
//! ground-truth event times, and the fingerprints `hugbench generate` compares before
//! reusing a demo (`config_fingerprint` of the episode settings, `partner_fingerprint`,
//! `robot_fingerprint` of the URDF and sensor manifest, `robots::RobotModel::fingerprint`).
//!
//! From Python:
//! ```python
//! import json, numpy as np
//! m = json.load(open(f"{DIR}/manifest.json"))
//! for d in m["demos"]:
//!     pose = np.load(f"{DIR}/demos/{d['id']}/pose.npy")      # (frames, 16) float64
//!     sensors = np.load(f"{DIR}/demos/{d['id']}/sensors.npy") # (frames, 61) uint8
//! ```
//!
//! # Writing and resuming
//! [`write_dataset`] removes any old manifest, writes every demo (each file atomically),
//! then the manifest. A generator that resumes calls [`mark_incomplete`], reuses demos
//! for which [`reusable_demo`] returns one (all files valid, same `meta`),
//! writes the others with [`write_demo`], and finishes with [`write_manifest`].

mod load;
mod types;
mod validate;
mod write;

pub use load::{load_dataset, load_demo, load_manifest, reusable_demo};
pub use types::{Dataset, DemoEntry, DemoRecord, DofNames, Manifest};
pub use validate::{validate_demo_id, validate_manifest, validate_record};
pub use write::{mark_incomplete, write_dataset, write_demo, write_manifest};

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Dataset format version written by this build (and the only one it reads).
pub const FORMAT_VERSION: u32 = 1;
/// Pose DoFs: 8 keypoints × (x, y) pixels.
pub const POSE_DOFS: usize = 16;
/// Pose confidences: one per keypoint.
pub const POSE_CONF_DOFS: usize = 8;
/// Robot force sensors.
pub const SENSOR_DOFS: usize = 61;
/// Robot joint commands.
pub const JOINT_DOFS: usize = 12;
/// Operator force channels (4 per arm).
pub const OPERATOR_DOFS: usize = 8;
/// Fewest frames a demo may have (phase velocity needs two).
pub const MIN_FRAMES: usize = 2;

/// The keypoints recorded, with their OpenPose BODY_25 indices, in column order.
pub const KEYPOINTS: [(&str, usize); 8] = [
    ("neck", 1),
    ("r_shoulder", 2),
    ("r_elbow", 3),
    ("r_wrist", 4),
    ("l_shoulder", 5),
    ("l_elbow", 6),
    ("l_wrist", 7),
    ("mid_hip", 8),
];

/// File names inside the dataset directory.
pub const MANIFEST_FILE: &str = "manifest.json";
/// Directory holding one sub-directory per demo.
pub const DEMOS_DIR: &str = "demos";
/// Per-demo pose array.
pub const POSE_FILE: &str = "pose.npy";
/// Per-demo pose-confidence array.
pub const POSE_CONF_FILE: &str = "pose_conf.npy";
/// Per-demo sensor array.
pub const SENSORS_FILE: &str = "sensors.npy";
/// Per-demo joint-command array.
pub const JOINTS_FILE: &str = "joints.npy";
/// Per-demo operator-force array.
pub const OPERATOR_FILE: &str = "operator.npy";
/// Per-demo metadata.
pub const META_FILE: &str = "meta.json";
/// Optional per-demo episode recording (`hugbench generate --record`), not part of
/// the dataset proper: loading neither needs nor reads it.
pub const RECORDING_FILE: &str = "episode.jsonl";

/// The 16 pose column names (`neck_x`, `neck_y`, …, `mid_hip_y`).
pub fn pose_dof_names() -> Vec<String> {
    KEYPOINTS
        .iter()
        .flat_map(|(k, _)| [format!("{k}_x"), format!("{k}_y")])
        .collect()
}

/// `DIR/demos/<id>`.
pub fn demo_dir(dir: &Path, id: &str) -> PathBuf {
    dir.join(DEMOS_DIR).join(id)
}

/// Fingerprint of `data`: its manifest and every demo's `meta.json`, which carries the
/// demo's seed and the fingerprints of the settings, partner and robot that made it.
pub fn fingerprint(data: &Dataset) -> Result<String> {
    let mut text = serde_json::to_string(&data.manifest)
        .map_err(|e| Error::arg("dataset manifest", e.to_string()))?;
    for d in &data.demos {
        text.push('\u{0}');
        text.push_str(&d.meta.to_string());
    }
    Ok(robots::fingerprint(&text))
}

/// A warning when some of `data`'s demos record a `robot_fingerprint` other than
/// `robot`'s: they were simulated with another URDF or sensor manifest, so a model
/// trained on them reads pads that may sit elsewhere on this robot. Demos that record
/// none (written before the field existed) are not counted.
pub fn robot_mismatch(data: &Dataset, robot: &robots::RobotModel) -> Option<String> {
    let other: Vec<&str> = data
        .demos
        .iter()
        .filter_map(|d| d.meta.get("robot_fingerprint")?.as_str())
        .filter(|f| *f != robot.fingerprint())
        .collect();
    let first = other.first()?;
    Some(format!(
        "{} of the dataset's {} demos were simulated with another robot description \
         (robot_fingerprint {first}; this build's robot: {}): the URDF or sensor manifest \
         changed since they were generated",
        other.len(),
        data.demos.len(),
        robot.fingerprint()
    ))
}

#[cfg(test)]
mod tests;
