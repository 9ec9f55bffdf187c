//! The ensemble Kalman update with perturbed observations, in ensemble space.
//!
//! With anomalies A = X − x̄1ᵀ (n × E), observation anomalies HA = HX − h̄1ᵀ (m × E) and
//! innovations D = y1ᵀ + ε − HX (ε_j ~ N(0, R), centred over the members), the update is
//! X ← X + A · HAᵀ S⁻¹ D / (E − 1),  S = HA HAᵀ / (E − 1) + R.
//! The state covariance is never formed. S⁻¹D is solved as an m × m Cholesky system when
//! m ≤ E, otherwise through Woodbury in E × E form, S⁻¹ = R⁻¹ − R⁻¹HA((E−1)I + HAᵀR⁻¹HA)⁻¹HAᵀR⁻¹.
//! The final product costs O(n·E·min(E, 2m)): A (HAᵀ Z) when 2m ≥ E, else (A HAᵀ) Z.
//! Stable for n ≫ E (the update stays in the span of the anomalies).

use nalgebra::{DMatrix, DVector};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::error::{Error, Result, data_err};

/// Row means of a matrix.
pub(crate) fn row_mean(m: &DMatrix<f64>) -> DVector<f64> {
    let mut v = DVector::zeros(m.nrows());
    for c in m.column_iter() {
        v += c;
    }
    v / m.ncols().max(1) as f64
}

fn subtract_mean(m: &DMatrix<f64>) -> DMatrix<f64> {
    let mean = row_mean(m);
    let mut a = m.clone();
    for mut c in a.column_iter_mut() {
        c -= &mean;
    }
    a
}

/// S⁻¹D for S = HA HAᵀ/(E−1) + diag(r).
fn solve_innovation(ha: &DMatrix<f64>, r: &[f64], d: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let (m, e) = ha.shape();
    let scale = 1.0 / (e as f64 - 1.0);
    let fail = || Error::Numerical("innovation covariance is not positive definite".into());
    if m <= e {
        let mut s = ha * ha.transpose() * scale;
        for (i, ri) in r.iter().enumerate() {
            s[(i, i)] += ri;
        }
        let chol = s.cholesky().ok_or_else(fail)?;
        Ok(chol.solve(d))
    } else {
        let mut rinv_ha = ha.clone();
        let mut rinv_d = d.clone();
        for (i, ri) in r.iter().enumerate() {
            rinv_ha.row_mut(i).scale_mut(1.0 / ri);
            rinv_d.row_mut(i).scale_mut(1.0 / ri);
        }
        let mut mm = ha.tr_mul(&rinv_ha);
        for i in 0..e {
            mm[(i, i)] += e as f64 - 1.0;
        }
        let chol = mm.cholesky().ok_or_else(fail)?;
        let inner = chol.solve(&ha.tr_mul(&rinv_d));
        Ok(rinv_d - rinv_ha * inner)
    }
}

/// Updates the ensemble `x` (n × E, one member per column) in place given the members'
/// predicted observations `hx` (m × E), the observation `y` (m) and the diagonal of R (m).
/// Perturbations are drawn from `rng`.
pub fn ensemble_update<R: Rng + ?Sized>(
    x: &mut DMatrix<f64>,
    hx: &DMatrix<f64>,
    y: &[f64],
    r: &[f64],
    rng: &mut R,
) -> Result<()> {
    let (m, e) = hx.shape();
    if e < 2 || x.ncols() != e {
        return Err(data_err(format!(
            "ensemble update needs ≥ 2 members and matching widths (state {}, observations {e})",
            x.ncols()
        )));
    }
    if y.len() != m || r.len() != m {
        return Err(data_err(format!(
            "ensemble update: {m} predicted observations but y has {} and R {} entries",
            y.len(),
            r.len()
        )));
    }
    if m == 0 {
        return Ok(());
    }
    if let Some(i) = r.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(data_err(format!("R[{i}] = {} must be finite and > 0", r[i])));
    }
    let ha = subtract_mean(hx);
    let mut d = DMatrix::zeros(m, e);
    for i in 0..m {
        let sd = r[i].sqrt();
        let mut row_sum = 0.0;
        for j in 0..e {
            let v: f64 = StandardNormal.sample(rng);
            d[(i, j)] = sd * v;
            row_sum += d[(i, j)];
        }
        let mean = row_sum / e as f64;
        for j in 0..e {
            d[(i, j)] += y[i] - mean - hx[(i, j)];
        }
    }
    let z = solve_innovation(&ha, r, &d)?;
    let a = subtract_mean(x);
    let scale = 1.0 / (e as f64 - 1.0);
    if 2 * m < e {
        let k = &a * ha.transpose();
        x.gemm(scale, &k, &z, 1.0);
    } else {
        let w = ha.tr_mul(&z);
        x.gemm(scale, &a, &w, 1.0);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both branches of `solve_innovation` equal a dense solve of S z = d.
    #[test]
    fn innovation_solve_branches_match_dense() {
        for (m, e) in [(3, 6), (9, 4)] {
            let ha = DMatrix::from_fn(m, e, |i, j| ((i * 7 + j * 3) as f64 * 0.37).sin());
            let ha = subtract_mean(&ha);
            let d = DMatrix::from_fn(m, e, |i, j| ((i + 2 * j) as f64 * 0.11).cos());
            let r: Vec<f64> = (0..m).map(|i| 0.1 + 0.05 * i as f64).collect();
            let mut s = &ha * ha.transpose() / (e as f64 - 1.0);
            for i in 0..m {
                s[(i, i)] += r[i];
            }
            let dense = s.lu().solve(&d).unwrap();
            let z = solve_innovation(&ha, &r, &d).unwrap();
            assert!((z - dense).norm() < 1e-9, "m = {m}, E = {e}");
        }
    }
}
