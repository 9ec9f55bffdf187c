//! In-memory types of the dataset.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// `manifest.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Format version ([`super::FORMAT_VERSION`]).
    pub version: u32,
    /// Master seed the dataset was generated from.
    pub seed: u64,
    /// Generation preset name (e.g. "quick", "paper").
    pub preset: String,
    /// Column names of every array kind.
    pub dofs: DofNames,
    /// Every demo stored, kept or dropped, in generation order.
    pub demos: Vec<DemoEntry>,
}

/// Column names of the per-demo arrays.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DofNames {
    /// 16 pose columns ([`super::pose_dof_names`]).
    pub pose: Vec<String>,
    /// 61 sensor names, in the robot's sensor-manifest order.
    pub sensors: Vec<String>,
    /// 12 joint names.
    pub joints: Vec<String>,
    /// 8 operator channel names.
    pub operator: Vec<String>,
}

/// One demo's line in the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemoEntry {
    /// Directory name under `demos/`.
    pub id: String,
    /// Which synthetic participant performed it.
    pub participant: String,
    /// Behaviour name (standard hug or edge case).
    pub behaviour: String,
    /// Number of 30 Hz frames (rows of every array).
    pub frames: usize,
    /// Whether the demo passed the significant-contact criterion.
    pub kept: bool,
    /// Why it was kept or dropped.
    pub reason: String,
}

/// One demonstration with its arrays (rows = frames).
#[derive(Debug, Clone, PartialEq)]
pub struct DemoRecord {
    /// Directory name under `demos/` (letters, digits, `_`, `-`, `.`).
    pub id: String,
    /// Participant name.
    pub participant: String,
    /// Behaviour name.
    pub behaviour: String,
    /// Kept by the significant-contact criterion.
    pub kept: bool,
    /// Why it was kept or dropped.
    pub reason: String,
    /// T×16 keypoint pixels.
    pub pose: DMatrix<f64>,
    /// T×8 keypoint confidences in [0, 1].
    pub pose_conf: DMatrix<f64>,
    /// T×61 raw sensor values.
    pub sensors: DMatrix<u8>,
    /// T×12 joint commands, rad.
    pub joints: DMatrix<f64>,
    /// T×8 raw operator forces.
    pub operator: DMatrix<f64>,
    /// Free-form metadata object (partner spec, seed, event times). Must not contain the
    /// keys stored in the fields above (`id`, `participant`, `behaviour`, `kept`, `reason`).
    pub meta: serde_json::Value,
}

impl DemoRecord {
    /// Number of frames (rows of `pose`).
    pub fn frames(&self) -> usize {
        self.pose.nrows()
    }

    /// The manifest line describing this demo.
    pub fn entry(&self) -> DemoEntry {
        DemoEntry {
            id: self.id.clone(),
            participant: self.participant.clone(),
            behaviour: self.behaviour.clone(),
            frames: self.frames(),
            kept: self.kept,
            reason: self.reason.clone(),
        }
    }
}

/// A whole dataset in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// The manifest (its `demos` list matches `demos` one to one, in order).
    pub manifest: Manifest,
    /// The demos.
    pub demos: Vec<DemoRecord>,
}

impl Dataset {
    /// Builds a dataset whose manifest lists `demos` in order, at the current version.
    pub fn new(seed: u64, preset: &str, dofs: DofNames, demos: Vec<DemoRecord>) -> Self {
        let manifest = Manifest {
            version: super::FORMAT_VERSION,
            seed,
            preset: preset.to_string(),
            dofs,
            demos: demos.iter().map(DemoRecord::entry).collect(),
        };
        Dataset { manifest, demos }
    }

    /// The demos kept by the significant-contact criterion.
    pub fn kept(&self) -> impl Iterator<Item = &DemoRecord> {
        self.demos.iter().filter(|d| d.kept)
    }
}
