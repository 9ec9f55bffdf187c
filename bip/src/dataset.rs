//! Training demonstrations: T × D matrices (rows are samples, columns DoFs) sharing one layout.

use nalgebra::DMatrix;

use crate::error::{Result, data_err};
use crate::layout::DofLayout;

/// A set of demonstrations with a common [`DofLayout`]. Phase of row t of a T-row demo is
/// t / (T − 1), so the first sample is phase 0 and the last phase 1.
#[derive(Debug, Clone)]
pub struct Dataset {
    layout: DofLayout,
    demos: Vec<DMatrix<f64>>,
}

impl Dataset {
    /// Validates and wraps demonstrations: at least one demo, each with ≥ 2 rows and exactly
    /// `layout.len()` columns, every value finite (fill gaps first, e.g. with [`fill_gaps`]).
    pub fn new(layout: DofLayout, demos: Vec<DMatrix<f64>>) -> Result<Self> {
        layout.validate()?;
        if demos.is_empty() {
            return Err(data_err("dataset has no demonstrations"));
        }
        for (j, d) in demos.iter().enumerate() {
            check_demo(&layout, j, d)?;
        }
        Ok(Dataset { layout, demos })
    }

    /// The DoF layout.
    pub fn layout(&self) -> &DofLayout {
        &self.layout
    }

    /// The demonstrations (T_j × D each).
    pub fn demos(&self) -> &[DMatrix<f64>] {
        &self.demos
    }

    /// Number of demonstrations.
    pub fn len(&self) -> usize {
        self.demos.len()
    }

    /// Whether there are no demonstrations (never true for a constructed dataset).
    pub fn is_empty(&self) -> bool {
        self.demos.is_empty()
    }

    /// The demonstrations at `indices` (e.g. a cross-validation training fold).
    pub fn subset(&self, indices: &[usize]) -> Result<Dataset> {
        let mut demos = Vec::with_capacity(indices.len());
        for &i in indices {
            let d = self.demos.get(i).ok_or_else(|| {
                data_err(format!(
                    "subset index {i} out of range ({} demos)",
                    self.demos.len()
                ))
            })?;
            demos.push(d.clone());
        }
        Dataset::new(self.layout.clone(), demos)
    }
}

fn check_demo(layout: &DofLayout, j: usize, d: &DMatrix<f64>) -> Result<()> {
    if d.nrows() < 2 {
        return Err(data_err(format!(
            "demo {j} has {} samples (need at least 2)",
            d.nrows()
        )));
    }
    if d.ncols() != layout.len() {
        return Err(data_err(format!(
            "demo {j} has {} columns but the layout has {} DoFs",
            d.ncols(),
            layout.len()
        )));
    }
    for c in 0..d.ncols() {
        if let Some(t) = d.column(c).iter().position(|v| !v.is_finite()) {
            return Err(data_err(format!(
                "demo {j}, DoF `{}` (column {c}), sample {t}: value {} is not finite",
                layout.names[c],
                d[(t, c)]
            )));
        }
    }
    Ok(())
}

/// Replaces non-finite values of each column by linear interpolation between the nearest
/// finite neighbours (held constant before the first / after the last finite value).
/// Errors when a column has no finite value at all.
pub fn fill_gaps(data: &mut DMatrix<f64>) -> Result<()> {
    for c in 0..data.ncols() {
        let mut col: Vec<f64> = data.column(c).iter().copied().collect();
        let known: Vec<usize> = (0..col.len()).filter(|&t| col[t].is_finite()).collect();
        let (Some(&first), Some(&last)) = (known.first(), known.last()) else {
            return Err(data_err(format!(
                "column {c} has no finite value to fill from"
            )));
        };
        for v in col.iter_mut().take(first) {
            *v = data[(first, c)];
        }
        for v in col.iter_mut().skip(last + 1) {
            *v = data[(last, c)];
        }
        for w in known.windows(2) {
            let (a, b) = (w[0], w[1]);
            for t in a + 1..b {
                let s = (t - a) as f64 / (b - a) as f64;
                col[t] = col[a] * (1.0 - s) + col[b] * s;
            }
        }
        for (t, v) in col.into_iter().enumerate() {
            data[(t, c)] = v;
        }
    }
    Ok(())
}
