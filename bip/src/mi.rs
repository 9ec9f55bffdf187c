//! Binned mutual information and MIFS feature selection (Battiti 1994).
//!
//! **Estimator.** Each variable is discretised into `bins` *equal-frequency* bins (rank r of
//! n samples goes to bin ⌊r·bins/n⌋; tied values share the bin of their first rank, so a
//! constant variable occupies one bin). MI is the plug-in estimate from the joint histogram,
//! Σ p̂(a,b) ln(p̂(a,b) / (p̂(a) p̂(b))) in **nats**, optionally with the Miller–Madow bias
//! correction −(m_ab − m_a − m_b + 1) / (2n) (m = number of occupied cells), clamped at 0.
//! Default bin count: ⌈n^{1/3}⌉, clamped to [2, 64].
//!
//! **Coefficient vectors.** A DoF is described per demo by its basis weight vector w ∈ ℝ^B.
//! It is reduced to one scalar per demo, its score on the *first principal component* of the
//! centred weight vectors over the training demos (the dominant mode of variation; a sensor
//! that never varies scores 0 everywhere and has MI 0).
//!
//! **Selection (MIFS).** Relevance of a sensor f is I(f; C) with C the output (operator)
//! force DoFs; the joint MI with all outputs is bounded below by max_k I(f; o_k) (chain
//! rule), which is what we use, since a joint histogram over all outputs is hopeless with
//! ~100 demos. Greedy forward selection adds the sensor maximising
//! J(f) = I(f; C) − β Σ_{s ∈ S} I(f; s) and stops when the best J is below `threshold`
//! (paper: 0.07) or `max_selected` are chosen. At least one sensor is always selected.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Default bin count for n samples: ⌈n^{1/3}⌉ clamped to [2, 64].
pub fn default_bins(n: usize) -> usize {
    ((n as f64).cbrt().ceil() as usize).clamp(2, 64)
}

/// Equal-frequency bin index of each sample (see module docs).
pub fn equal_frequency_bins(x: &[f64], bins: usize) -> Vec<usize> {
    let n = x.len();
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut out = vec![0; n];
    let mut r = 0;
    while r < n {
        let bin = r * bins / n;
        let mut s = r;
        while s < n && x[idx[s]] == x[idx[r]] {
            out[idx[s]] = bin;
            s += 1;
        }
        r = s;
    }
    out
}

/// Binned MI (nats) between two equally long samples; see the module docs for the estimator.
pub fn binned_mi(x: &[f64], y: &[f64], bins: usize, bias_correction: bool) -> f64 {
    let n = x.len().min(y.len());
    if n == 0 || bins < 2 {
        return 0.0;
    }
    let bx = equal_frequency_bins(&x[..n], bins);
    let by = equal_frequency_bins(&y[..n], bins);
    let mut joint = vec![0usize; bins * bins];
    let mut px = vec![0usize; bins];
    let mut py = vec![0usize; bins];
    for t in 0..n {
        joint[bx[t] * bins + by[t]] += 1;
        px[bx[t]] += 1;
        py[by[t]] += 1;
    }
    let nf = n as f64;
    let mut mi = 0.0;
    for a in 0..bins {
        for b in 0..bins {
            let c = joint[a * bins + b];
            if c > 0 {
                let c = c as f64;
                mi += c / nf * (c * nf / (px[a] as f64 * py[b] as f64)).ln();
            }
        }
    }
    if bias_correction {
        let occ = |v: &[usize]| v.iter().filter(|&&c| c > 0).count() as f64;
        mi -= (occ(&joint) - occ(&px) - occ(&py) + 1.0) / (2.0 * nf);
    }
    mi.max(0.0)
}

/// Scores of the rows of `coeffs` (n demos × B weights) on their first principal component.
pub fn first_pc_scores(coeffs: &DMatrix<f64>) -> Vec<f64> {
    let n = coeffs.nrows();
    let mut c = coeffs.clone();
    for mut col in c.column_iter_mut() {
        let m = col.mean();
        col.add_scalar_mut(-m);
    }
    if n < 2 || c.iter().all(|v| v.abs() < 1e-300) {
        return vec![0.0; n];
    }
    let cov = c.tr_mul(&c);
    let eig = cov.symmetric_eigen();
    let k = eig.eigenvalues.imax();
    let v = eig.eigenvectors.column(k);
    (c * v).iter().copied().collect()
}

/// Parameters of [`mifs_select`].
#[derive(Debug, Clone, Copy)]
pub struct MifsParams {
    /// Bins per variable.
    pub bins: usize,
    /// Miller–Madow correction on/off.
    pub bias_correction: bool,
    /// Redundancy weight β.
    pub beta: f64,
    /// Stop when the best gain is below this (nats).
    pub threshold: f64,
    /// Upper bound on the number of selected sensors.
    pub max_selected: usize,
}

/// Result of MIFS: chosen candidates in order with their relevance and gain (nats).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MifsSelection {
    /// Indices into the candidate list, in selection order.
    pub selected: Vec<usize>,
    /// Relevance I(f; C) of each selected candidate.
    pub relevance: Vec<f64>,
    /// MIFS gain J(f) at the time it was selected.
    pub gain: Vec<f64>,
    /// Relevance of every candidate (candidate order).
    pub all_relevance: Vec<f64>,
}

/// Greedy MIFS over candidate scalar features and output scalar features (one value per demo).
pub fn mifs_select(candidates: &[Vec<f64>], outputs: &[Vec<f64>], p: &MifsParams) -> MifsSelection {
    let mi = |a: &[f64], b: &[f64]| binned_mi(a, b, p.bins, p.bias_correction);
    let relevance: Vec<f64> = candidates
        .iter()
        .map(|f| outputs.iter().map(|o| mi(f, o)).fold(0.0, f64::max))
        .collect();
    let mut redundancy = vec![0.0; candidates.len()];
    let mut sel = MifsSelection {
        selected: vec![],
        relevance: vec![],
        gain: vec![],
        all_relevance: relevance.clone(),
    };
    while sel.selected.len() < p.max_selected.min(candidates.len()) {
        let best = (0..candidates.len())
            .filter(|i| !sel.selected.contains(i))
            .map(|i| (i, relevance[i] - p.beta * redundancy[i]))
            .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)));
        let Some((i, gain)) = best else { break };
        if gain < p.threshold && !sel.selected.is_empty() {
            break;
        }
        sel.selected.push(i);
        sel.relevance.push(relevance[i]);
        sel.gain.push(gain);
        for (k, r) in redundancy.iter_mut().enumerate() {
            if !sel.selected.contains(&k) {
                *r += mi(&candidates[k], &candidates[i]);
            }
        }
    }
    sel
}
