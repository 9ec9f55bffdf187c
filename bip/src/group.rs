//! Sensor grouping (max over a group's sensors per sample) and the raw → model column map.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::error::{Result, data_err};

/// A named group of sensor DoFs (names from the raw layout), reduced to one DoF by max.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorGroup {
    /// Name of the group DoF in the model layout.
    pub name: String,
    /// Names of the member sensor DoFs.
    pub members: Vec<String>,
}

/// Max over a slice ignoring non-finite values; NaN when none is finite.
fn nan_max(values: impl Iterator<Item = f64>) -> f64 {
    values
        .filter(|v| v.is_finite())
        .fold(f64::NAN, |m, v| if m.is_nan() || v > m { v } else { m })
}

/// Maps sensor columns of `data` (T × D) to group columns (T × groups.len()): column g is,
/// per sample, the max over the columns in `groups[g]` (non-finite values ignored; NaN when
/// all members are missing).
pub fn group_max(data: &DMatrix<f64>, groups: &[Vec<usize>]) -> Result<DMatrix<f64>> {
    for (g, members) in groups.iter().enumerate() {
        if members.is_empty() {
            return Err(data_err(format!("group {g} has no members")));
        }
        if let Some(&c) = members.iter().find(|&&c| c >= data.ncols()) {
            return Err(data_err(format!(
                "group {g} refers to column {c}, data has {} columns",
                data.ncols()
            )));
        }
    }
    let mut out = DMatrix::zeros(data.nrows(), groups.len());
    for t in 0..data.nrows() {
        for (g, members) in groups.iter().enumerate() {
            out[(t, g)] = nan_max(members.iter().map(|&c| data[(t, c)]));
        }
    }
    Ok(out)
}

/// How one model DoF is computed from a raw sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Column {
    /// The raw column with this index.
    Copy(usize),
    /// The max over these raw columns (a sensor group).
    Max(Vec<usize>),
}

impl Column {
    fn apply(&self, row: impl Fn(usize) -> f64) -> f64 {
        match self {
            Column::Copy(c) => row(*c),
            Column::Max(cs) => nan_max(cs.iter().map(|&c| row(c))),
        }
    }
}

/// Raw layout → model layout, one [`Column`] per model DoF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FeatureMap {
    /// Number of raw columns expected.
    pub raw_width: usize,
    /// One entry per model DoF.
    pub columns: Vec<Column>,
}

impl FeatureMap {
    /// Transforms a T × raw_width matrix into T × columns.len().
    pub fn apply(&self, data: &DMatrix<f64>) -> Result<DMatrix<f64>> {
        if data.ncols() != self.raw_width {
            return Err(data_err(format!(
                "series has {} columns, the model's raw layout has {}",
                data.ncols(),
                self.raw_width
            )));
        }
        let mut out = DMatrix::zeros(data.nrows(), self.columns.len());
        for t in 0..data.nrows() {
            for (k, col) in self.columns.iter().enumerate() {
                out[(t, k)] = col.apply(|c| data[(t, c)]);
            }
        }
        Ok(out)
    }

    /// Transforms one raw sample into `out` (length columns.len()).
    pub(crate) fn apply_row(&self, raw: &[f64], out: &mut [f64]) {
        for (o, col) in out.iter_mut().zip(&self.columns) {
            *o = col.apply(|c| raw[c]);
        }
    }
}
