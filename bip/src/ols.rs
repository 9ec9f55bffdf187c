//! Orthogonal least squares (Chen, Cowan & Grant 1991) for choosing basis centres.
//!
//! Forward selection over candidate regressors p_i (columns of P, N × M) for a multi-output
//! target Y (N × K). At each step every remaining candidate is orthogonalised against the
//! chosen ones by classical Gram–Schmidt, w_i = p_i − Σ_j (q_jᵀp_i / q_jᵀq_j) q_j, and its
//! error-reduction ratio is  err_i = Σ_k (w_iᵀy_k)² / (w_iᵀw_i · trace(YᵀY)),  the fraction
//! of the target energy it explains. The candidate with the largest err is taken. Selection
//! stops when the unexplained fraction 1 − Σ err drops below `tolerance` (Chen's ρ), when
//! `max_count` regressors are chosen, or when no candidate adds energy.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::basis::GaussianBasis;
use crate::error::{Result, data_err};

/// Outcome of an OLS selection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OlsSelection {
    /// Chosen candidate column indices, in selection order.
    pub order: Vec<usize>,
    /// Error-reduction ratio of each chosen candidate (same order).
    pub err: Vec<f64>,
    /// Target energy fraction left unexplained, 1 − Σ err.
    pub unexplained: f64,
}

/// Candidates whose orthogonal residual keeps less than this fraction of their energy are
/// numerically dependent on the chosen ones and skipped.
const DEPENDENT: f64 = 1e-10;

/// Runs OLS forward selection (see the module docs).
pub fn ols_select(
    p: &DMatrix<f64>,
    y: &DMatrix<f64>,
    tolerance: f64,
    max_count: usize,
) -> Result<OlsSelection> {
    if p.nrows() != y.nrows() {
        return Err(data_err(format!(
            "OLS: candidates have {} rows, targets {}",
            p.nrows(),
            y.nrows()
        )));
    }
    let energy: f64 = y.iter().map(|v| v * v).sum();
    if !energy.is_finite() || energy <= 0.0 {
        return Err(data_err(
            "OLS: the target (force DoFs over all demos) is identically zero or not finite",
        ));
    }
    let mut chosen: Vec<usize> = Vec::new();
    let mut q: Vec<DVector<f64>> = Vec::new();
    let mut err = Vec::new();
    let mut explained = 0.0;
    while chosen.len() < max_count.min(p.ncols()) && 1.0 - explained >= tolerance {
        let mut best: Option<(usize, f64, DVector<f64>)> = None;
        for i in (0..p.ncols()).filter(|i| !chosen.contains(i)) {
            let pi = p.column(i).into_owned();
            let mut w = pi.clone();
            for qj in &q {
                w -= qj * (qj.dot(&pi) / qj.dot(qj));
            }
            let ww = w.dot(&w);
            if ww <= DEPENDENT * pi.dot(&pi) || ww == 0.0 {
                continue;
            }
            let wy = y.tr_mul(&w);
            let e = wy.dot(&wy) / (ww * energy);
            if best.as_ref().is_none_or(|b| e > b.1) {
                best = Some((i, e, w));
            }
        }
        let Some((i, e, w)) = best else { break };
        if e <= 0.0 {
            break;
        }
        chosen.push(i);
        err.push(e);
        q.push(w);
        explained += e;
    }
    Ok(OlsSelection {
        order: chosen,
        err,
        unexplained: 1.0 - explained,
    })
}

/// Resamples each column of a T-row series onto `n` evenly spaced phases by linear
/// interpolation (row t sits at phase t / (T − 1)).
pub(crate) fn resample(data: &DMatrix<f64>, cols: &[usize], n: usize) -> DMatrix<f64> {
    let t_max = (data.nrows() - 1) as f64;
    let mut out = DMatrix::zeros(n, cols.len());
    for g in 0..n {
        let x = t_max * g as f64 / (n - 1).max(1) as f64;
        let lo = (x.floor() as usize).min(data.nrows() - 1);
        let hi = (lo + 1).min(data.nrows() - 1);
        let s = x - lo as f64;
        for (k, &c) in cols.iter().enumerate() {
            out[(g, k)] = data[(lo, c)] * (1.0 - s) + data[(hi, c)] * s;
        }
    }
    out
}

/// Chooses basis centres shared by the `cols` DoFs of all `demos`: each demo is resampled
/// to `phase_samples` common phases, the (demo, DoF) series are the multi-output target, and
/// the candidates are `candidates` evaluated on the common phases. Returns the basis of the
/// chosen centres (in selection order) and the selection.
pub(crate) fn select_centres(
    demos: &[DMatrix<f64>],
    cols: &[usize],
    candidates: &GaussianBasis,
    phase_samples: usize,
    tolerance: f64,
    max_count: usize,
) -> Result<(GaussianBasis, OlsSelection)> {
    let k = cols.len();
    let mut y = DMatrix::zeros(phase_samples, demos.len() * k);
    for (j, d) in demos.iter().enumerate() {
        let r = resample(d, cols, phase_samples);
        y.columns_mut(j * k, k).copy_from(&r);
    }
    let p = candidates.design(phase_samples);
    let sel = ols_select(&p, &y, tolerance, max_count)?;
    if sel.order.is_empty() {
        return Err(data_err("OLS chose no basis centre for the force DoFs"));
    }
    let basis = GaussianBasis {
        centres: sel.order.iter().map(|&i| candidates.centres[i]).collect(),
        variance: candidates.variance,
    };
    Ok((basis, sel))
}
