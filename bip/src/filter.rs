//! The ensemble BIP filter: constant-phase-velocity prediction and ensemble update.

use nalgebra::{DMatrix, DVector};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::basis::GaussianBasis;
use crate::config::{EnsembleUpdate, RelocaliseConfig};
use crate::enkf::{Workspace, ensemble_update_in, row_mean};
use crate::error::{Result, data_err};
use crate::group::FeatureMap;
use crate::layout::{DofLayout, Role};

/// Ensemble mean and spread (sample standard deviation) of phase and phase velocity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhaseEstimate {
    /// Mean phase φ̂ ∈ [0, 1].
    pub phase: f64,
    /// Standard deviation of the phase over the ensemble.
    pub phase_std: f64,
    /// Mean phase velocity (phase per sample).
    pub velocity: f64,
    /// Standard deviation of the phase velocity.
    pub velocity_std: f64,
}

/// A running filter over one interaction. Feed every sample with [`Filter::update`], read
/// references with [`Filter::predict`]. Owns its data (no borrow of the model).
#[derive(Debug, Clone)]
pub struct Filter {
    x: DMatrix<f64>,
    features: FeatureMap,
    layout: DofLayout,
    bases: Vec<GaussianBasis>,
    dof_basis: Vec<usize>,
    offsets: Vec<usize>,
    r_diag: Vec<f64>,
    observed: Vec<usize>,
    process_noise: f64,
    monotone_phase: bool,
    update: EnsembleUpdate,
    relocalise: RelocaliseConfig,
    /// Consecutive samples a phase ahead has won by the relocalisation margin.
    ahead_streak: usize,
    rng: ChaCha8Rng,
    steps: usize,
    obs: Vec<f64>,
    mean: DVector<f64>,
    ws: Workspace,
}

impl Filter {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        x: DMatrix<f64>,
        features: FeatureMap,
        layout: DofLayout,
        bases: Vec<GaussianBasis>,
        dof_basis: Vec<usize>,
        offsets: Vec<usize>,
        r_diag: Vec<f64>,
        process_noise: f64,
        monotone_phase: bool,
        update: EnsembleUpdate,
        relocalise: RelocaliseConfig,
        rng: ChaCha8Rng,
    ) -> Self {
        let observed = layout.indices_with_role(Role::Observed);
        let mean = row_mean(&x);
        let obs = vec![0.0; layout.len()];
        Filter {
            x,
            features,
            layout,
            bases,
            dof_basis,
            offsets,
            r_diag,
            observed,
            process_noise,
            monotone_phase,
            update,
            relocalise,
            ahead_streak: 0,
            rng,
            steps: 0,
            obs,
            mean,
            ws: Workspace::default(),
        }
    }

    /// Number of samples processed.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The current ensemble (state_dim × E).
    pub fn ensemble(&self) -> &DMatrix<f64> {
        &self.x
    }

    /// Processes one raw sample (length = the model's raw layout). Controlled entries are
    /// ignored; a non-finite observed entry (missing sensor, keypoint with confidence 0 —
    /// pass NaN) is skipped for this step. Before every sample but the first the ensemble is
    /// advanced by one sample: φ ← φ + φ̇ + ε/2, φ̇ ← φ̇ + ε, ε ~ N(0, q); φ is clipped to [0, 1]
    /// (and φ̇ to ≥ 0 with `monotone_phase`).
    /// On a numerical error (e.g. an observation so large the update overflows) the ensemble
    /// keeps its predicted state and the error is returned; the filter stays usable.
    pub fn update(&mut self, raw: &[f64]) -> Result<()> {
        if raw.len() != self.features.raw_width {
            return Err(data_err(format!(
                "observation has {} values, the model's raw layout has {}",
                raw.len(),
                self.features.raw_width
            )));
        }
        if self.steps > 0 {
            self.advance();
        }
        self.features.apply_row(raw, &mut self.obs);
        let valid: Vec<usize> = self
            .observed
            .iter()
            .copied()
            .filter(|&d| self.obs[d].is_finite())
            .collect();
        let mut result = Ok(());
        if !valid.is_empty() {
            let hx = self.observe(&valid);
            let y: Vec<f64> = valid.iter().map(|&d| self.obs[d]).collect();
            let r: Vec<f64> = valid.iter().map(|&d| self.r_diag[d]).collect();
            result = ensemble_update_in(
                &mut self.ws,
                &mut self.x,
                &hx,
                &y,
                &r,
                self.update,
                &mut self.rng,
            );
            for j in 0..self.x.ncols() {
                self.x[(0, j)] = self.x[(0, j)].clamp(0.0, 1.0);
                if self.monotone_phase {
                    self.x[(1, j)] = self.x[(1, j)].max(0.0);
                }
            }
        }
        // The sample counts (and the mean follows the prediction) even if the update failed.
        self.mean = row_mean(&self.x);
        if result.is_ok() && !valid.is_empty() {
            self.relocalise_phase(&valid);
        }
        self.steps += 1;
        result
    }

    /// The ensemble-mean prediction of DoF `d`, given every basis evaluated at one phase.
    fn mean_dof(&self, psi: &[Vec<f64>], d: usize) -> f64 {
        let w = &self.mean.as_slice()[2 + self.offsets[d]..];
        psi[self.dof_basis[d]]
            .iter()
            .zip(w)
            .map(|(a, b)| a * b)
            .sum()
    }

    /// Gaussian log-likelihood (up to a constant) of this sample's `valid` observations
    /// under the ensemble-mean weights at `phase`; `psi` is scratch space for the bases.
    fn mean_log_likelihood(&self, valid: &[usize], phase: f64, psi: &mut [Vec<f64>]) -> f64 {
        for (b, basis) in self.bases.iter().enumerate() {
            basis.eval_into(phase, &mut psi[b]);
        }
        let sq: f64 = valid
            .iter()
            .map(|&d| (self.obs[d] - self.mean_dof(psi, d)).powi(2) / self.r_diag[d])
            .sum();
        -0.5 * sq
    }

    /// The global phase search of [`RelocaliseConfig`].
    fn relocalise_phase(&mut self, valid: &[usize]) {
        let cfg = self.relocalise;
        if !cfg.enabled {
            return;
        }
        let mut psi: Vec<Vec<f64>> = self.bases.iter().map(|b| vec![0.0; b.len()]).collect();
        let now = self.mean[0];
        let here = self.mean_log_likelihood(valid, now, &mut psi);
        let mut best = (f64::NEG_INFINITY, now);
        for g in 0..cfg.grid {
            let phase = g as f64 / (cfg.grid - 1) as f64;
            if phase >= now + cfg.min_jump {
                let v = self.mean_log_likelihood(valid, phase, &mut psi);
                if v > best.0 {
                    best = (v, phase);
                }
            }
        }
        if best.0 - here > cfg.margin_nats {
            self.ahead_streak += 1;
        } else {
            self.ahead_streak = 0;
        }
        if self.ahead_streak >= cfg.samples {
            let jump = best.1 - now;
            for j in 0..self.x.ncols() {
                self.x[(0, j)] = (self.x[(0, j)] + jump).clamp(0.0, 1.0);
            }
            self.mean = row_mean(&self.x);
            self.ahead_streak = 0;
        }
    }

    fn advance(&mut self) {
        let sd = self.process_noise.sqrt();
        for j in 0..self.x.ncols() {
            let e: f64 =
                sd * <StandardNormal as Distribution<f64>>::sample(&StandardNormal, &mut self.rng);
            let v = self.x[(1, j)];
            self.x[(0, j)] = (self.x[(0, j)] + v + 0.5 * e).clamp(0.0, 1.0);
            self.x[(1, j)] = if self.monotone_phase {
                (v + e).max(0.0)
            } else {
                v + e
            };
        }
    }

    /// Members' predicted observations of the `dofs` (m × E).
    fn observe(&self, dofs: &[usize]) -> DMatrix<f64> {
        let e = self.x.ncols();
        let mut hx = DMatrix::zeros(dofs.len(), e);
        let mut psi: Vec<Vec<f64>> = self.bases.iter().map(|b| vec![0.0; b.len()]).collect();
        for j in 0..e {
            let col = self.x.column(j);
            let col = col.as_slice();
            for (b, basis) in self.bases.iter().enumerate() {
                basis.eval_into(col[0], &mut psi[b]);
            }
            for (i, &d) in dofs.iter().enumerate() {
                let p = &psi[self.dof_basis[d]];
                let w = &col[2 + self.offsets[d]..2 + self.offsets[d] + p.len()];
                hx[(i, j)] = p.iter().zip(w).map(|(a, b)| a * b).sum();
            }
        }
        hx
    }

    /// ŷ = h(mean state) at phase clamp(φ̂ + `lookahead`, 0, 1), all model DoFs (model layout).
    pub fn predict(&self, lookahead: f64) -> DVector<f64> {
        let phase = (self.mean[0] + lookahead).clamp(0.0, 1.0);
        let mut out = DVector::zeros(self.layout.len());
        let psi: Vec<Vec<f64>> = self.bases.iter().map(|b| b.eval(phase)).collect();
        for d in 0..self.layout.len() {
            out[d] = self.mean_dof(&psi, d);
        }
        out
    }

    /// [`Filter::predict`] restricted to the controlled DoFs (model layout order).
    pub fn predict_controlled(&self, lookahead: f64) -> DVector<f64> {
        let all = self.predict(lookahead);
        let idx = self.layout.indices_with_role(Role::Controlled);
        DVector::from_iterator(idx.len(), idx.iter().map(|&i| all[i]))
    }

    /// Mean and spread of phase and phase velocity.
    pub fn phase(&self) -> PhaseEstimate {
        let e = self.x.ncols() as f64;
        let sd = |row: usize| {
            let m = self.mean[row];
            let ss: f64 = self.x.row(row).iter().map(|v| (v - m) * (v - m)).sum();
            (ss / (e - 1.0)).sqrt()
        };
        PhaseEstimate {
            phase: self.mean[0],
            phase_std: sd(0),
            velocity: self.mean[1],
            velocity_std: sd(1),
        }
    }
}
