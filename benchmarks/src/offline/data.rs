//! From the on-disk dataset to the filter's raw DoF layout: column naming, sensor groups
//! from the robot description, arm channel indices, missing keypoints and optional
//! extra noise.

use bip::{DofKind, DofLayout, SensorGroup};
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::dataset::{
    self, DemoRecord, DofNames, JOINT_DOFS, OPERATOR_DOFS, POSE_DOFS, SENSOR_DOFS,
};
use crate::error::{Error, Result};

/// Raw columns: 16 pose, 61 sensors, 12 joints, 8 operator channels, in this order.
pub const RAW_DOFS: usize = POSE_DOFS + SENSOR_DOFS + JOINT_DOFS + OPERATOR_DOFS;
/// First sensor column.
pub const SENSOR_COL: usize = POSE_DOFS;
/// First joint column (controlled block starts here).
pub const JOINT_COL: usize = POSE_DOFS + SENSOR_DOFS;
/// First operator column.
pub const OPERATOR_COL: usize = JOINT_COL + JOINT_DOFS;

/// How the dataset maps onto the filter: raw layout, groups and the arm split.
#[derive(Debug, Clone, PartialEq)]
pub struct Mapping {
    /// The raw DoF layout (names `pose.*`, `sensor.*`, `joint.*`, `operator.*`).
    pub layout: DofLayout,
    /// The robot's 14 sensor groups in raw DoF names.
    pub groups: Vec<SensorGroup>,
    /// Operator channel indices (0..8) of the left arm.
    pub left: Vec<usize>,
    /// Operator channel indices of the right arm.
    pub right: Vec<usize>,
    /// Joint names as stored in the dataset.
    pub joint_names: Vec<String>,
    /// Operator channel names as stored in the dataset.
    pub operator_names: Vec<String>,
}

impl Mapping {
    /// Builds the mapping from the manifest's column names and the builtin robot
    /// (groups by sensor name; arm by operator channel name, e.g. `left_hand`).
    pub fn new(names: &DofNames) -> Result<Mapping> {
        let robot =
            robots::RobotModel::builtin().map_err(|e| Error::arg("robot model", e.to_string()))?;
        let mut cols = Vec::with_capacity(RAW_DOFS);
        let mut kinds = Vec::with_capacity(RAW_DOFS);
        let blocks = [
            ("pose", &names.pose, DofKind::Pose),
            ("sensor", &names.sensors, DofKind::InputForce),
            ("joint", &names.joints, DofKind::Joint),
            ("operator", &names.operator, DofKind::OperatorForce),
        ];
        for (prefix, list, kind) in blocks {
            for n in list.iter() {
                cols.push(format!("{prefix}.{n}"));
                kinds.push(kind);
            }
        }
        let layout = DofLayout::new(cols, kinds)
            .map_err(|e| Error::arg("manifest.json dofs", e.to_string()))?;
        let mut groups = Vec::with_capacity(robot.groups().len());
        for (g, gname) in robot.groups().iter().enumerate() {
            let mut members = Vec::new();
            for s in robot.group_sensors(g) {
                let sname = &robot.sensors()[s].name;
                if !names.sensors.iter().any(|n| n == sname) {
                    return Err(Error::arg(
                        "manifest.json dofs.sensors",
                        format!("sensor `{sname}` of group `{gname}` is not in the dataset"),
                    ));
                }
                members.push(format!("sensor.{sname}"));
            }
            groups.push(SensorGroup {
                name: format!("group.{gname}"),
                members,
            });
        }
        let (mut left, mut right) = (Vec::new(), Vec::new());
        for (i, n) in names.operator.iter().enumerate() {
            match robots::Channel::from_name(n).map(|c| c.side) {
                Some(robots::Side::Left) => left.push(i),
                Some(robots::Side::Right) => right.push(i),
                None => {
                    return Err(Error::arg(
                        "manifest.json dofs.operator",
                        format!("`{n}` is not an operator channel name (e.g. left_hand)"),
                    ));
                }
            }
        }
        if left.is_empty() || right.is_empty() {
            return Err(Error::arg(
                "manifest.json dofs.operator",
                "needs channels of both arms",
            ));
        }
        Ok(Mapping {
            layout,
            groups,
            left,
            right,
            joint_names: names.joints.clone(),
            operator_names: names.operator.clone(),
        })
    }
}

/// Extra observation noise (see [`super::Table1Config`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// Sensor noise, raw units.
    pub sensor_raw: f64,
    /// Keypoint noise, pixels.
    pub pose_px: f64,
    /// Seed of the noise streams (one per demo).
    pub seed: u64,
}

/// One demo as a T × [`RAW_DOFS`] matrix: pose (NaN where the keypoint's confidence is 0),
/// sensors as reals, joints, operator forces. `noise` is added to the observed blocks with
/// a stream keyed by `demo_index` (identical whichever fold or thread asks).
pub fn raw_series(rec: &DemoRecord, demo_index: usize, noise: Option<Noise>) -> DMatrix<f64> {
    let t = rec.frames();
    let mut m = DMatrix::zeros(t, RAW_DOFS);
    let mut rng = noise.map(|n| {
        let mut r = ChaCha8Rng::seed_from_u64(super::derive_seed(
            n.seed,
            super::STREAM_NOISE,
            demo_index as u64,
        ));
        r.set_stream(demo_index as u64);
        (n, r)
    });
    for i in 0..t {
        for k in 0..dataset::POSE_CONF_DOFS {
            let visible = rec.pose_conf[(i, k)] > 0.0;
            for c in [2 * k, 2 * k + 1] {
                let mut v = if visible { rec.pose[(i, c)] } else { f64::NAN };
                if let Some((n, r)) = rng.as_mut()
                    && visible
                    && n.pose_px > 0.0
                {
                    v += n.pose_px * gauss(r);
                }
                m[(i, c)] = v;
            }
        }
        for s in 0..SENSOR_DOFS {
            let mut v = f64::from(rec.sensors[(i, s)]);
            if let Some((n, r)) = rng.as_mut()
                && n.sensor_raw > 0.0
            {
                v = (v + n.sensor_raw * gauss(r)).round().clamp(0.0, 255.0);
            }
            m[(i, SENSOR_COL + s)] = v;
        }
        for j in 0..JOINT_DOFS {
            m[(i, JOINT_COL + j)] = rec.joints[(i, j)];
        }
        for o in 0..OPERATOR_DOFS {
            m[(i, OPERATOR_COL + o)] = rec.operator[(i, o)];
        }
    }
    m
}

fn gauss(r: &mut ChaCha8Rng) -> f64 {
    <StandardNormal as Distribution<f64>>::sample(&StandardNormal, r)
}

/// A training copy of `series`: gaps (missing keypoints) interpolated; a column missing
/// for the whole demo takes `fallback[c]` (the column's mean over the other demos).
pub fn training_series(series: &DMatrix<f64>, fallback: &[f64]) -> Result<DMatrix<f64>> {
    let mut m = series.clone();
    for c in 0..m.ncols() {
        if m.column(c).iter().all(|v| !v.is_finite()) {
            let f = fallback
                .get(c)
                .copied()
                .filter(|v| v.is_finite())
                .unwrap_or(0.0);
            m.column_mut(c).fill(f);
        }
    }
    bip::fill_gaps(&mut m).map_err(|e| Error::arg("training data", e.to_string()))?;
    Ok(m)
}

/// Per-column mean over the finite values of `series` (NaN for a column never seen).
pub fn column_means(series: &[&DMatrix<f64>]) -> Vec<f64> {
    let width = series.first().map_or(0, |m| m.ncols());
    (0..width)
        .map(|c| {
            let (mut s, mut n) = (0.0, 0usize);
            for m in series {
                for v in m.column(c).iter().filter(|v| v.is_finite()) {
                    s += v;
                    n += 1;
                }
            }
            if n == 0 { f64::NAN } else { s / n as f64 }
        })
        .collect()
}
