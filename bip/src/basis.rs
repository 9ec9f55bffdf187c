//! Gaussian radial basis functions over phase and their regularised least-squares fit.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Gaussian RBFs ψ_b(φ) = exp(−(φ − c_b)² / (2σ²)) over phase φ ∈ [0, 1].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaussianBasis {
    /// Centres c_b (phase units).
    pub centres: Vec<f64>,
    /// Variance σ² (phase² units), shared by all functions.
    pub variance: f64,
}

impl GaussianBasis {
    /// `count` centres evenly spaced over [0, `max_centre`] (intprim uses 1.01).
    pub fn uniform(count: usize, variance: f64, max_centre: f64) -> Self {
        let centres = if count == 1 {
            vec![0.5 * max_centre]
        } else {
            (0..count)
                .map(|i| max_centre * i as f64 / (count - 1) as f64)
                .collect()
        };
        GaussianBasis { centres, variance }
    }

    /// Number of functions B.
    pub fn len(&self) -> usize {
        self.centres.len()
    }

    /// Whether there are no functions.
    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }

    /// Writes ψ_b(φ) for all b into `out` (length B).
    pub fn eval_into(&self, phase: f64, out: &mut [f64]) {
        let k = -0.5 / self.variance;
        for (o, c) in out.iter_mut().zip(&self.centres) {
            let d = phase - c;
            *o = (k * d * d).exp();
        }
    }

    /// The row vector ψ(φ) as a Vec.
    pub fn eval(&self, phase: f64) -> Vec<f64> {
        let mut v = vec![0.0; self.len()];
        self.eval_into(phase, &mut v);
        v
    }

    /// Design matrix (T × B) at phases t / (T − 1), t = 0..T.
    pub fn design(&self, samples: usize) -> DMatrix<f64> {
        let denom = samples.saturating_sub(1).max(1) as f64;
        let mut m = DMatrix::zeros(samples, self.len());
        let mut row = vec![0.0; self.len()];
        for t in 0..samples {
            self.eval_into(t as f64 / denom, &mut row);
            for (b, v) in row.iter().enumerate() {
                m[(t, b)] = *v;
            }
        }
        m
    }

    /// Ridge least squares W = (ΨᵀΨ + λI)⁻¹ΨᵀY with λ = `ridge`·T (a per-sample ridge, so
    /// demos of different length are regularised alike). `y` is T × K; returns B × K.
    pub fn fit(&self, y: &DMatrix<f64>, ridge: f64) -> Result<DMatrix<f64>> {
        let psi = self.design(y.nrows());
        let mut g = psi.transpose() * &psi;
        let lambda = ridge * y.nrows() as f64;
        for b in 0..self.len() {
            g[(b, b)] += lambda;
        }
        let chol = g.cholesky().ok_or_else(|| {
            Error::Numerical(format!(
                "basis Gram matrix not positive definite (B = {}, ridge = {ridge}); increase the ridge",
                self.len()
            ))
        })?;
        Ok(chol.solve(&(psi.transpose() * y)))
    }

    /// Value Σ_b ψ_b(φ) w_b.
    pub fn value(&self, phase: f64, weights: &DVector<f64>) -> f64 {
        self.eval(phase)
            .iter()
            .zip(weights.iter())
            .map(|(a, b)| a * b)
            .sum()
    }
}
