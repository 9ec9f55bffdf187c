//! The ensemble Kalman update, in ensemble space.
//!
//! With anomalies A = X − x̄1ᵀ (n × E), observation anomalies HA = HX − h̄1ᵀ (m × E) and
//! innovations D, the update is
//! X ← X + A · HAᵀ S⁻¹ D / (E − 1),  S = HA HAᵀ / (E − 1) + R.
//! Perturbed observations: D = y1ᵀ + ε − HX (ε_j ~ N(0, R), centred over the members).
//! Deterministic (DEnKF, Sakov & Oke 2008): D = y1ᵀ − (HX + h̄1ᵀ)/2, i.e. the mean moves by
//! the Kalman gain K = A HAᵀ S⁻¹ / (E − 1) times y − h̄ and every anomaly by −K·HA/2.
//! The state covariance is never formed. With L the Cholesky factor of the small SPD system
//! (S itself, m × m, when m ≤ E; otherwise Woodbury's E × E matrix
//! M = (E−1)I + HAᵀR⁻¹HA, using HAᵀS⁻¹D = (E−1)M⁻¹HAᵀR⁻¹D), L⁻¹ is formed once and every
//! further step is a matrix product. The final product costs O(n·E·min(E, 2m)):
//! A (HAᵀS⁻¹D) when 2m ≥ E, else (A HAᵀ)(S⁻¹D).
//! Stable for n ≫ E (the update stays in the span of the anomalies).

use nalgebra::{DMatrix, DVector};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::config::EnsembleUpdate;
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

/// Inverse of a lower-triangular matrix by forward substitution (m³/6 multiply-adds);
/// with it the solves below become matrix products, which run far faster than
/// column-by-column triangular solves.
fn lower_inverse(l: &DMatrix<f64>) -> DMatrix<f64> {
    let n = l.nrows();
    let mut x = DMatrix::zeros(n, n);
    let mut rhs = vec![0.0; n];
    for j in 0..n {
        // Solve L x = e_j in axpy form so the inner loop walks a contiguous column of L.
        rhs.iter_mut().for_each(|v| *v = 0.0);
        rhs[j] = 1.0;
        for k in j..n {
            let xk = rhs[k] / l[(k, k)];
            x[(k, j)] = xk;
            let col = &l.as_slice()[k * n + k + 1..(k + 1) * n];
            for (r, lk) in rhs[k + 1..].iter_mut().zip(col) {
                *r -= lk * xk;
            }
        }
    }
    x
}

/// Cholesky factor L⁻¹ of an SPD matrix (so the matrix inverse is L⁻ᵀL⁻¹).
fn chol_inverse_factor(s: DMatrix<f64>) -> Result<DMatrix<f64>> {
    let chol = s
        .cholesky()
        .ok_or_else(|| Error::Numerical("innovation covariance is not positive definite".into()))?;
    Ok(lower_inverse(&chol.l()))
}

/// The two ways to apply the gain: V = HAᵀ S⁻¹ D (E × E) or Z = S⁻¹ D (m × E).
pub(crate) enum Gain {
    /// X += A V / (E − 1).
    Ensemble(DMatrix<f64>),
    /// X += (A HAᵀ) Z / (E − 1).
    Observation(DMatrix<f64>),
}

/// Computes the gain product for S = HA HAᵀ/(E−1) + diag(r), choosing the cheaper form.
pub(crate) fn gain(ha: &DMatrix<f64>, r: &[f64], d: &DMatrix<f64>) -> Result<Gain> {
    let (m, e) = ha.shape();
    let scale = 1.0 / (e as f64 - 1.0);
    if m <= e {
        let mut s = ha * ha.transpose() * scale;
        for (i, ri) in r.iter().enumerate() {
            s[(i, i)] += ri;
        }
        let li = chol_inverse_factor(s)?;
        let g2 = &li * d;
        if 2 * m < e {
            Ok(Gain::Observation(li.transpose() * g2))
        } else {
            let g1 = &li * ha;
            Ok(Gain::Ensemble(g1.transpose() * g2))
        }
    } else {
        // Woodbury: HAᵀS⁻¹D = (E−1) M⁻¹ HAᵀR⁻¹D with M = (E−1)I + HAᵀR⁻¹HA.
        let mut rinv_ha = ha.clone();
        let mut rinv_d = d.clone();
        for (i, ri) in r.iter().enumerate() {
            rinv_ha.row_mut(i).scale_mut(1.0 / ri);
            rinv_d.row_mut(i).scale_mut(1.0 / ri);
        }
        let hat = ha.transpose();
        let mut mm = &hat * &rinv_ha;
        for i in 0..e {
            mm[(i, i)] += e as f64 - 1.0;
        }
        let li = chol_inverse_factor(mm)?;
        let q = &li * (&hat * &rinv_d);
        Ok(Gain::Ensemble(li.transpose() * q * (e as f64 - 1.0)))
    }
}

/// Updates the ensemble `x` (n × E, one member per column) in place given the members'
/// predicted observations `hx` (m × E), the observation `y` (m) and the diagonal of R (m).
/// Perturbations (for [`EnsembleUpdate::Perturbed`]) are drawn from `rng`.
pub fn ensemble_update<R: Rng + ?Sized>(
    x: &mut DMatrix<f64>,
    hx: &DMatrix<f64>,
    y: &[f64],
    r: &[f64],
    mode: EnsembleUpdate,
    rng: &mut R,
) -> Result<()> {
    ensemble_update_in(&mut Workspace::default(), x, hx, y, r, mode, rng)
}

/// Buffers reused across updates (the large products would otherwise allocate, and fault
/// in fresh pages, every step).
#[derive(Debug, Clone, Default)]
pub(crate) struct Workspace {
    product: DMatrix<f64>,
    gain: DMatrix<f64>,
}

fn shaped(buf: &mut DMatrix<f64>, rows: usize, cols: usize) {
    if buf.shape() != (rows, cols) {
        *buf = DMatrix::zeros(rows, cols);
    }
}

/// [`ensemble_update`] with reusable buffers.
pub(crate) fn ensemble_update_in<R: Rng + ?Sized>(
    ws: &mut Workspace,
    x: &mut DMatrix<f64>,
    hx: &DMatrix<f64>,
    y: &[f64],
    r: &[f64],
    mode: EnsembleUpdate,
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
        return Err(data_err(format!(
            "R[{i}] = {} must be finite and > 0",
            r[i]
        )));
    }
    let ha = subtract_mean(hx);
    let mut d = DMatrix::zeros(m, e);
    match mode {
        EnsembleUpdate::Perturbed => {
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
        }
        EnsembleUpdate::Deterministic => {
            // h̄ = HX − HA, so y − (HX + h̄)/2 = y − HX + HA/2.
            for i in 0..m {
                for j in 0..e {
                    d[(i, j)] = y[i] - hx[(i, j)] + 0.5 * ha[(i, j)];
                }
            }
        }
    }
    let g = gain(&ha, r, &d)?;
    // HA is centred over the members (HA·1 = 0), so A·HAᵀ = X·HAᵀ and A·V = X·V for
    // V = HAᵀ S⁻¹ D: the anomalies of X never need to be formed.
    let (n, scale) = (x.nrows(), 1.0 / (e as f64 - 1.0));
    shaped(&mut ws.product, n, e);
    match g {
        Gain::Observation(z) => {
            shaped(&mut ws.gain, n, m);
            ws.gain.gemm(1.0, x, &ha.transpose(), 0.0);
            ws.product.copy_from(x);
            ws.product.gemm(scale, &ws.gain, &z, 1.0);
        }
        Gain::Ensemble(mut v) => {
            // X ← X (I + V/(E−1)), one product into the spare buffer.
            v *= scale;
            for j in 0..e {
                v[(j, j)] += 1.0;
            }
            ws.product.gemm(1.0, x, &v, 0.0);
        }
    }
    // Commit only a finite result, so an overflowing observation cannot poison the ensemble.
    if ws.product.iter().any(|v| !v.is_finite()) {
        return Err(Error::Numerical(
            "ensemble update produced non-finite values; update skipped".into(),
        ));
    }
    std::mem::swap(x, &mut ws.product);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every branch of `gain` equals the dense HAᵀ S⁻¹ D (or S⁻¹ D).
    #[test]
    fn gain_branches_match_dense() {
        for (m, e) in [(2, 6), (3, 6), (9, 4)] {
            let ha = DMatrix::from_fn(m, e, |i, j| ((i * 7 + j * 3) as f64 * 0.37).sin());
            let ha = subtract_mean(&ha);
            let d = DMatrix::from_fn(m, e, |i, j| ((i + 2 * j) as f64 * 0.11).cos());
            let r: Vec<f64> = (0..m).map(|i| 0.1 + 0.05 * i as f64).collect();
            let mut s = &ha * ha.transpose() / (e as f64 - 1.0);
            for i in 0..m {
                s[(i, i)] += r[i];
            }
            let z = s.lu().solve(&d).unwrap();
            match gain(&ha, &r, &d).unwrap() {
                Gain::Observation(g) => {
                    assert!(2 * m < e);
                    assert!((g - z).norm() < 1e-9, "m = {m}, E = {e}");
                }
                Gain::Ensemble(v) => {
                    assert!(2 * m >= e);
                    assert!((v - ha.transpose() * z).norm() < 1e-9, "m = {m}, E = {e}");
                }
            }
        }
    }

    #[test]
    fn lower_inverse_is_inverse() {
        let l = DMatrix::from_fn(5, 5, |i, j| {
            if j > i {
                0.0
            } else {
                1.0 + (i * 3 + j) as f64 * 0.1
            }
        });
        let x = lower_inverse(&l);
        assert!((&l * x - DMatrix::identity(5, 5)).norm() < 1e-12);
    }
}
