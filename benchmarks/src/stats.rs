//! Statistics for reports: Mann-Whitney U, mean absolute errors, success-rate intervals.

use nalgebra::{DMatrix, DVector};
use statrs::function::erf::{erf_inv, erfc};

use crate::error::{Error, Result};

/// How a Mann-Whitney p-value was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MwuMethod {
    /// Exact null distribution of U (no ties, smaller sample ≤ 8, larger ≤ 10 000).
    Exact,
    /// Normal approximation with tie correction and continuity correction.
    Normal,
}

/// Result of a two-sided Mann-Whitney U test.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MannWhitney {
    /// U statistic of the first sample (`scipy.stats.mannwhitneyu(x, y).statistic`).
    pub u: f64,
    /// Normal-approximation z of `u` (tie- and continuity-corrected; positive when the
    /// first sample tends to be larger). Reported for both methods.
    pub z: f64,
    /// Two-sided p-value.
    pub p: f64,
    /// Which computation produced `p`.
    pub method: MwuMethod,
}

/// Largest sample allowed alongside a ≤ 8 sample for the exact method (keeps the
/// integer counts of the null distribution well inside `i128`).
const EXACT_MAX_LARGE: usize = 10_000;
/// Largest smaller sample for the exact method (SciPy's `method="auto"` threshold).
const EXACT_MAX_SMALL: usize = 8;

/// Two-sided Mann-Whitney U test of `x` against `y`, matching
/// `scipy.stats.mannwhitneyu(x, y, alternative="two-sided")` with `method="auto"`:
/// exact when there are no ties and the smaller sample has at most 8 values (and the
/// larger at most 10 000), otherwise the normal approximation with tie correction and
/// continuity correction. Errors on empty samples or non-finite values.
pub fn mann_whitney_u(x: &[f64], y: &[f64]) -> Result<MannWhitney> {
    let (n1, n2) = (x.len(), y.len());
    if n1 == 0 || n2 == 0 {
        return Err(Error::arg(
            "mann_whitney_u",
            "both samples must be non-empty",
        ));
    }
    if x.iter().chain(y).any(|v| !v.is_finite()) {
        return Err(Error::arg("mann_whitney_u", "samples must be finite"));
    }
    let (rank_sum_x, tie_term) = rank_sum_first(x, y);
    let u = rank_sum_x - (n1 * (n1 + 1)) as f64 / 2.0;
    let (n1f, n2f) = (n1 as f64, n2 as f64);
    let n = n1f + n2f;
    let mu = n1f * n2f / 2.0;
    let var = n1f * n2f / 12.0 * ((n + 1.0) - tie_term / (n * (n - 1.0)));
    let d = u - mu;
    let z = if var > 0.0 {
        d.signum() * (d.abs() - 0.5).max(0.0) / var.sqrt()
    } else {
        0.0
    };
    let exact = tie_term == 0.0 && n1.min(n2) <= EXACT_MAX_SMALL && n1.max(n2) <= EXACT_MAX_LARGE;
    if exact {
        let u_max = u.max(n1f * n2f - u).round() as usize;
        let p = (2.0 * exact_upper_tail(n1, n2, u_max)).min(1.0);
        Ok(MannWhitney {
            u,
            z,
            p,
            method: MwuMethod::Exact,
        })
    } else {
        let p = if var > 0.0 {
            erfc(z.abs() / std::f64::consts::SQRT_2).min(1.0)
        } else {
            1.0
        };
        Ok(MannWhitney {
            u,
            z,
            p,
            method: MwuMethod::Normal,
        })
    }
}

/// Sum of the (average, tie-aware) ranks of `x` in the pooled sample, and Σ(t³ − t)
/// over tie groups.
fn rank_sum_first(x: &[f64], y: &[f64]) -> (f64, f64) {
    let mut pooled: Vec<(f64, bool)> = x
        .iter()
        .map(|&v| (v, true))
        .chain(y.iter().map(|&v| (v, false)))
        .collect();
    pooled.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut rank_sum, mut tie_term) = (0.0, 0.0);
    let mut i = 0;
    while i < pooled.len() {
        let mut j = i;
        while j + 1 < pooled.len() && pooled[j + 1].0 == pooled[i].0 {
            j += 1;
        }
        let t = (j - i + 1) as f64;
        let avg_rank = (i + j) as f64 / 2.0 + 1.0;
        rank_sum += avg_rank * pooled[i..=j].iter().filter(|p| p.1).count() as f64;
        tie_term += t * t * t - t;
        i = j + 1;
    }
    (rank_sum, tie_term)
}

/// P(U ≥ u) under H0 without ties: the counts of U are the coefficients of the Gaussian
/// binomial [n1 + n2 choose n1]_q, built as Π (1 − q^(m+i)) / (1 − q^i).
fn exact_upper_tail(n1: usize, n2: usize, u: usize) -> f64 {
    let (small, large) = (n1.min(n2), n1.max(n2));
    let deg = small * large;
    let mut c = vec![0i128; deg + large + small + 1];
    c[0] = 1;
    for i in 1..=small {
        let a = large + i;
        for k in (a..c.len()).rev() {
            c[k] -= c[k - a];
        }
        for k in i..c.len() {
            c[k] += c[k - i];
        }
    }
    let total: i128 = c[..=deg].iter().sum();
    let tail: i128 = c[u.min(deg + 1)..=deg].iter().sum();
    tail as f64 / total as f64
}

/// Mean of `v`; errors when empty.
pub fn mean(v: &[f64]) -> Result<f64> {
    if v.is_empty() {
        return Err(Error::arg("mean", "empty sample"));
    }
    Ok(v.iter().sum::<f64>() / v.len() as f64)
}

/// Median of `v` (mean of the two middle values for even lengths); errors when empty or
/// non-finite.
pub fn median(v: &[f64]) -> Result<f64> {
    if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
        return Err(Error::arg("median", "sample must be non-empty and finite"));
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    Ok(if s.len() % 2 == 1 {
        s[m]
    } else {
        (s[m - 1] + s[m]) / 2.0
    })
}

/// Mean absolute error between equal-length slices.
pub fn mean_absolute_error(pred: &[f64], truth: &[f64]) -> Result<f64> {
    if pred.len() != truth.len() {
        return Err(Error::arg(
            "mean_absolute_error",
            format!(
                "length mismatch: {} predictions, {} truths",
                pred.len(),
                truth.len()
            ),
        ));
    }
    let abs: Vec<f64> = pred.iter().zip(truth).map(|(p, t)| (p - t).abs()).collect();
    mean(&abs)
}

/// Mean absolute error over all entries of equal-shape matrices.
pub fn mae_matrix(pred: &DMatrix<f64>, truth: &DMatrix<f64>) -> Result<f64> {
    check_same_shape(pred, truth)?;
    mean_absolute_error(pred.as_slice(), truth.as_slice())
}

/// Mean absolute error of each column (DoF) over the rows (frames).
pub fn mae_per_column(pred: &DMatrix<f64>, truth: &DMatrix<f64>) -> Result<DVector<f64>> {
    check_same_shape(pred, truth)?;
    if pred.nrows() == 0 {
        return Err(Error::arg("mae_per_column", "no rows"));
    }
    Ok(DVector::from_fn(pred.ncols(), |c, _| {
        (pred.column(c) - truth.column(c)).abs().sum() / pred.nrows() as f64
    }))
}

fn check_same_shape(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<()> {
    if a.shape() != b.shape() {
        return Err(Error::arg(
            "mae",
            format!("shape mismatch: {:?} vs {:?}", a.shape(), b.shape()),
        ));
    }
    Ok(())
}

/// A confidence interval `[lo, hi]`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Interval {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

/// Wilson score interval for a success rate `successes / trials` at `confidence`
/// (e.g. 0.95). Well behaved at 0 and `trials` successes, unlike the Wald interval.
pub fn wilson_interval(successes: u64, trials: u64, confidence: f64) -> Result<Interval> {
    if trials == 0 || successes > trials {
        return Err(Error::arg(
            "wilson_interval",
            format!("need 0 ≤ successes ≤ trials and trials > 0 (got {successes}/{trials})"),
        ));
    }
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(Error::arg(
            "wilson_interval",
            format!("confidence {confidence} not in (0, 1)"),
        ));
    }
    let z = std::f64::consts::SQRT_2 * erf_inv(confidence);
    let n = trials as f64;
    let p = successes as f64 / n;
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    // At 0 or `trials` successes the bound is exactly 0 or 1; avoid rounding residue.
    let lo = if successes == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if successes == trials {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    Ok(Interval { lo, hi })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn scipy_documentation_example_exact_and_normal() {
        // scipy.stats.mannwhitneyu docs: males vs females → U = 17, p = 0.1111… (exact),
        // p = 0.11134688653314041 (asymptotic).
        let x = [19.0, 22.0, 16.0, 29.0, 24.0];
        let y = [20.0, 11.0, 17.0, 12.0];
        let r = mann_whitney_u(&x, &y).unwrap();
        assert_eq!(r.method, MwuMethod::Exact);
        assert_eq!(r.u, 17.0);
        assert_relative_eq!(r.p, 1.0 / 9.0, epsilon = 1e-15);
        // scipy's asymptotic p on the same data, from our z (statrs erfc agrees with
        // Python's math.erfc to ~4e-12 here).
        assert_relative_eq!(
            erfc(r.z.abs() / std::f64::consts::SQRT_2),
            0.11134688653314041,
            epsilon = 1e-10
        );
    }

    /// Brute force over all C(n1+n2, n1) labelings (independent of the q-binomial code).
    fn brute_upper_tail(n1: usize, n2: usize, u: usize) -> f64 {
        let n = n1 + n2;
        let (mut hits, mut total) = (0u64, 0u64);
        for mask in 0u32..(1 << n) {
            if mask.count_ones() as usize != n1 {
                continue;
            }
            // U of the first sample = number of (x, y) pairs with x ranked above y.
            let mut ys_below = 0;
            let mut uu = 0;
            for bit in 0..n {
                if mask & (1 << bit) != 0 {
                    uu += ys_below;
                } else {
                    ys_below += 1;
                }
            }
            total += 1;
            if uu >= u {
                hits += 1;
            }
        }
        hits as f64 / total as f64
    }

    #[test]
    fn exact_distribution_matches_brute_force() {
        for (n1, n2) in [(1, 1), (2, 5), (3, 4), (5, 7), (8, 8), (4, 10)] {
            for u in 0..=n1 * n2 + 1 {
                assert_relative_eq!(
                    exact_upper_tail(n1, n2, u),
                    brute_upper_tail(n1, n2, u),
                    epsilon = 1e-12
                );
            }
        }
    }

    #[test]
    fn tied_samples_use_tie_corrected_normal() {
        // Hand computation: pooled 1,2,2,3,3,3,4 → ranks 1, 2.5, 2.5, 5, 5, 5, 7.
        // x = {1, 2, 3}: R1 = 1 + 2.5 + 5 = 8.5, U1 = 8.5 − 6 = 2.5; μ = 6;
        // Σ(t³−t) = 6 + 24 = 30; σ² = 12/12 · (8 − 30/42) = 7.285714…;
        // z = −(3.5 − 0.5)/√σ² = −1.111454…; p = erfc(|z|/√2) = 0.266382…
        let r = mann_whitney_u(&[1.0, 2.0, 3.0], &[2.0, 3.0, 3.0, 4.0]).unwrap();
        assert_eq!(r.method, MwuMethod::Normal);
        assert_relative_eq!(r.u, 2.5);
        let sigma = (8.0f64 - 30.0 / 42.0).sqrt();
        assert_relative_eq!(r.z, -3.0 / sigma, epsilon = 1e-12);
        assert_relative_eq!(
            r.p,
            erfc(3.0 / sigma / std::f64::consts::SQRT_2),
            epsilon = 1e-12
        );
        assert_relative_eq!(r.p, 0.266_382, epsilon = 1e-5);
    }

    #[test]
    fn large_samples_use_normal_and_are_symmetric() {
        let x: Vec<f64> = (0..40).map(|i| ((i * 37) % 101) as f64 / 10.0).collect();
        let y: Vec<f64> = (0..50)
            .map(|j| ((j * 53) % 97) as f64 / 10.0 + 0.9)
            .collect();
        let a = mann_whitney_u(&x, &y).unwrap();
        let b = mann_whitney_u(&y, &x).unwrap();
        assert_eq!(a.method, MwuMethod::Normal);
        assert_relative_eq!(a.u + b.u, 40.0 * 50.0);
        assert_relative_eq!(a.p, b.p, epsilon = 1e-14);
        assert_relative_eq!(a.z, -b.z, epsilon = 1e-14);
        assert!(a.z < 0.0, "y was shifted up");
    }

    #[test]
    fn identical_samples_give_p_one() {
        let r = mann_whitney_u(&[1.0, 1.0, 1.0], &[1.0, 1.0]).unwrap();
        assert_eq!((r.z, r.p), (0.0, 1.0));
        assert!(mann_whitney_u(&[], &[1.0]).is_err());
        assert!(mann_whitney_u(&[f64::NAN], &[1.0]).is_err());
    }

    #[test]
    fn mae_helpers() {
        assert_relative_eq!(
            mean_absolute_error(&[1.0, 2.0, 4.0], &[1.5, 2.0, 1.0]).unwrap(),
            3.5 / 3.0
        );
        assert!(mean_absolute_error(&[1.0], &[1.0, 2.0]).is_err());
        let p = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]);
        let t = DMatrix::from_row_slice(2, 2, &[0.0, 2.0, 3.0, 8.0]);
        assert_relative_eq!(mae_matrix(&p, &t).unwrap(), 5.0 / 4.0);
        assert_eq!(
            mae_per_column(&p, &t).unwrap(),
            DVector::from_vec(vec![0.5, 2.0])
        );
        assert!(mae_matrix(&p, &DMatrix::zeros(3, 2)).is_err());
        assert_eq!(median(&[3.0, 1.0, 2.0, 10.0]).unwrap(), 2.5);
    }

    #[test]
    fn wilson_known_values() {
        // 8/10 at 95 %: (0.4902, 0.9433); 0/10: upper z²/(n+z²) = 0.2775.
        let i = wilson_interval(8, 10, 0.95).unwrap();
        assert_relative_eq!(i.lo, 0.4902, epsilon = 1e-4);
        assert_relative_eq!(i.hi, 0.9433, epsilon = 1e-4);
        let z2 = 1.959_963_984_540_054f64.powi(2);
        let i = wilson_interval(0, 10, 0.95).unwrap();
        assert_eq!(i.lo, 0.0);
        assert_relative_eq!(i.hi, z2 / (10.0 + z2), epsilon = 1e-12);
        let i = wilson_interval(10, 10, 0.95).unwrap();
        assert_relative_eq!(i.lo, 10.0 / (10.0 + z2), epsilon = 1e-12);
        assert!(wilson_interval(3, 2, 0.95).is_err());
        assert!(wilson_interval(1, 2, 1.0).is_err());
    }
}
