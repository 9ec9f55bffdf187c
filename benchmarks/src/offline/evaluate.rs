//! Running the filter causally over one held-out demo and scoring its predictions;
//! the training-mean-trajectory baseline.

use bip::{Model, PhaseEstimate};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::data::{JOINT_COL, Mapping, RAW_DOFS};
use crate::dataset::{JOINT_DOFS, OPERATOR_DOFS};
use crate::error::{Error, Result};

/// Controlled columns: 12 joints then 8 operator channels.
pub const CONTROLLED: usize = JOINT_DOFS + OPERATOR_DOFS;

/// Mean absolute errors of one demo (or their mean over demos).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Errors {
    /// Joints, rad: mean over samples and the 12 joints.
    pub joints: f64,
    /// Left-arm operator force, raw: mean over samples and the arm's channels.
    pub left: f64,
    /// Right-arm operator force, raw.
    pub right: f64,
}

impl Errors {
    /// The metric called `name` ("joints", "left", "right").
    pub fn get(&self, name: &str) -> Option<f64> {
        match name {
            "joints" => Some(self.joints),
            "left" => Some(self.left),
            "right" => Some(self.right),
            _ => None,
        }
    }
}

/// The three reported metrics, in table order.
pub const METRICS: [&str; 3] = ["joints", "left", "right"];

/// What the filter produced over one demo.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Per look-ahead: T × 20 controlled predictions made at each sample (joints, operator).
    pub predictions: Vec<DMatrix<f64>>,
    /// Phase estimate after each sample.
    pub phase: Vec<PhaseEstimate>,
}

/// Runs a fresh filter of `model` (perturbations from `seed`) over `series`
/// (T × raw DoFs; controlled columns are ignored by the filter, NaN = missing).
pub fn run_filter(
    model: &Model,
    series: &DMatrix<f64>,
    look_aheads: &[f64],
    seed: u64,
) -> Result<Trace> {
    let names = &model.raw_layout().names;
    let model_idx: Vec<usize> = (JOINT_COL..RAW_DOFS)
        .map(|c| {
            model.layout().index_of(&names[c]).ok_or_else(|| {
                Error::arg(
                    "model",
                    format!(
                        "controlled DoF `{}` missing from the model layout",
                        names[c]
                    ),
                )
            })
        })
        .collect::<Result<_>>()?;
    let t = series.nrows();
    let mut predictions = vec![DMatrix::zeros(t, CONTROLLED); look_aheads.len()];
    let mut phase = Vec::with_capacity(t);
    let mut filter = model.filter_with_seed(seed);
    let mut row = vec![0.0; series.ncols()];
    for i in 0..t {
        for (c, v) in row.iter_mut().enumerate() {
            *v = series[(i, c)];
        }
        filter
            .update(&row)
            .map_err(|e| Error::arg("filter", format!("sample {i}: {e}")))?;
        for (k, &l) in look_aheads.iter().enumerate() {
            let y = filter.predict(l);
            for (j, &m) in model_idx.iter().enumerate() {
                predictions[k][(i, j)] = y[m];
            }
        }
        phase.push(filter.phase());
    }
    Ok(Trace { predictions, phase })
}

/// MAE of `pred` rows `p0..` against `truth` rows shifted by `shift` samples (primary
/// error: shift 0; forecast error at look-ahead ℓ: shift = round(ℓ·(T − 1))). Rows whose
/// target lies past the end are not scored; with no row left the error is NaN.
pub fn score(
    pred: &DMatrix<f64>,
    truth_controlled: &DMatrix<f64>,
    shift: usize,
    map: &Mapping,
) -> Errors {
    let t = truth_controlled.nrows();
    let n = t.saturating_sub(shift);
    let (mut j, mut l, mut r) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let k = i + shift;
        for c in 0..JOINT_DOFS {
            j += (pred[(i, c)] - truth_controlled[(k, c)]).abs();
        }
        for &c in &map.left {
            l += (pred[(i, JOINT_DOFS + c)] - truth_controlled[(k, JOINT_DOFS + c)]).abs();
        }
        for &c in &map.right {
            r += (pred[(i, JOINT_DOFS + c)] - truth_controlled[(k, JOINT_DOFS + c)]).abs();
        }
    }
    let nf = n as f64;
    Errors {
        joints: j / (nf * JOINT_DOFS as f64),
        left: l / (nf * map.left.len() as f64),
        right: r / (nf * map.right.len() as f64),
    }
}

/// Forecast shift in samples for look-ahead `l` on a demo of `t` samples.
pub fn forecast_shift(l: f64, t: usize) -> usize {
    (l * (t.saturating_sub(1)) as f64).round() as usize
}

/// The controlled block (T × 20) of a raw series.
pub fn controlled(series: &DMatrix<f64>) -> DMatrix<f64> {
    series.columns(JOINT_COL, CONTROLLED).into_owned()
}

/// The trivial baseline: the mean over the training demos of their time-normalised
/// controlled trajectories, replayed at the training demos' mean duration (it never sees
/// the test demo). Look-ahead ℓ shifts its phase clock by ℓ like the filter's.
#[derive(Debug, Clone, PartialEq)]
pub struct MeanTrajectory {
    /// Controlled values at phases k / (P − 1), P × 20.
    grid: DMatrix<f64>,
    /// Mean training duration in samples.
    mean_frames: f64,
}

/// Phase samples of the baseline's grid.
const BASELINE_PHASES: usize = 201;

impl MeanTrajectory {
    /// Fits the baseline on the training demos' controlled blocks (T_j × 20 each, finite).
    pub fn fit(train: &[DMatrix<f64>]) -> Result<MeanTrajectory> {
        if train.is_empty() {
            return Err(Error::arg("baseline", "no training demos"));
        }
        let mut grid = DMatrix::zeros(BASELINE_PHASES, CONTROLLED);
        for d in train {
            for p in 0..BASELINE_PHASES {
                let row = interp_row(d, p as f64 / (BASELINE_PHASES - 1) as f64);
                for c in 0..CONTROLLED {
                    grid[(p, c)] += row[c];
                }
            }
        }
        grid /= train.len() as f64;
        let mean_frames = train.iter().map(|d| d.nrows() as f64).sum::<f64>() / train.len() as f64;
        Ok(MeanTrajectory { grid, mean_frames })
    }

    /// Its predictions for a demo of `t` samples at look-ahead `l` (T × 20).
    pub fn predict(&self, t: usize, l: f64) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(t, CONTROLLED);
        for i in 0..t {
            let phase = (i as f64 / (self.mean_frames - 1.0).max(1.0) + l).clamp(0.0, 1.0);
            let row = interp_row(&self.grid, phase);
            for c in 0..CONTROLLED {
                out[(i, c)] = row[c];
            }
        }
        out
    }
}

/// Linear interpolation of the rows of `m` at normalised position `phase` ∈ [0, 1].
fn interp_row(m: &DMatrix<f64>, phase: f64) -> Vec<f64> {
    let last = m.nrows() - 1;
    let x = phase.clamp(0.0, 1.0) * last as f64;
    let i = (x.floor() as usize).min(last);
    let j = (i + 1).min(last);
    let s = x - i as f64;
    (0..m.ncols())
        .map(|c| m[(i, c)] * (1.0 - s) + m[(j, c)] * s)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn baseline_reproduces_a_common_trajectory_and_interpolates() {
        // Two demos of the same shape in phase (linear ramps) at different durations:
        // the mean trajectory is that ramp.
        let ramp = |t: usize| {
            DMatrix::from_fn(t, CONTROLLED, |i, c| {
                (c + 1) as f64 * i as f64 / (t - 1) as f64
            })
        };
        let b = MeanTrajectory::fit(&[ramp(11), ramp(31)]).unwrap();
        let p = b.predict(21, 0.0);
        for i in 0..21 {
            let expect_phase = (i as f64 / 20.0).min(1.0);
            for c in 0..CONTROLLED {
                approx::assert_abs_diff_eq!(
                    p[(i, c)],
                    (c + 1) as f64 * expect_phase,
                    epsilon = 1e-12
                );
            }
        }
        // Look-ahead 0.5 from the start reads the value at phase 0.5.
        approx::assert_abs_diff_eq!(b.predict(21, 0.5)[(0, 0)], 0.5, epsilon = 1e-12);
    }

    #[test]
    fn score_is_the_mean_absolute_error_with_shift() {
        let map = Mapping::new(&crate::offline::fixture::dof_names()).unwrap();
        let truth = DMatrix::from_fn(5, CONTROLLED, |i, _| i as f64);
        let pred = DMatrix::from_fn(5, CONTROLLED, |i, _| i as f64 + 1.0);
        let e = score(&pred, &truth, 0, &map);
        assert_eq!((e.joints, e.left, e.right), (1.0, 1.0, 1.0));
        // Shifted by one: pred row i (= i + 1) against truth row i + 1 → exact.
        let e = score(&pred, &truth, 1, &map);
        assert_eq!((e.joints, e.left, e.right), (0.0, 0.0, 0.0));
        assert_eq!(forecast_shift(0.1, 101), 10);
    }
}
