//! Oracle: with a large ensemble on a linear-Gaussian problem the ensemble update equals the
//! Kalman filter update (mean exactly, covariance within sampling error).

use bip::EnsembleUpdate;
use bip::enkf::ensemble_update;
use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

fn sample_cov(x: &DMatrix<f64>) -> (DVector<f64>, DMatrix<f64>) {
    let e = x.ncols() as f64;
    let mean = x.column_sum() / e;
    let mut a = x.clone();
    for mut c in a.column_iter_mut() {
        c -= &mean;
    }
    let cov = &a * a.transpose() / (e - 1.0);
    (mean, cov)
}

fn kalman(
    mu: &DVector<f64>,
    p: &DMatrix<f64>,
    h: &DMatrix<f64>,
    r: &DMatrix<f64>,
    y: &DVector<f64>,
) -> (DVector<f64>, DMatrix<f64>) {
    let s = h * p * h.transpose() + r;
    let k = p * h.transpose() * s.try_inverse().unwrap();
    let mu1 = mu + &k * (y - h * mu);
    let n = mu.len();
    let p1 = (DMatrix::identity(n, n) - &k * h) * p;
    (mu1, p1)
}

struct Problem {
    mu: DVector<f64>,
    p_true: DMatrix<f64>,
    x: DMatrix<f64>,
    h: DMatrix<f64>,
    r_diag: [f64; 3],
    y: DVector<f64>,
}

/// A 4-d Gaussian prior sampled into `e` members, observed through a 3 × 4 H.
fn problem(e: usize, rng: &mut ChaCha8Rng) -> Problem {
    let mu = DVector::from_vec(vec![1.0, -0.5, 0.3, 2.0]);
    let l = DMatrix::from_row_slice(
        4,
        4,
        &[
            1.0, 0.0, 0.0, 0.0, 0.5, 0.8, 0.0, 0.0, -0.3, 0.2, 0.6, 0.0, 0.1, -0.4, 0.3, 0.9,
        ],
    );
    let p_true = &l * l.transpose();
    let mut x = DMatrix::zeros(4, e);
    for j in 0..e {
        let z = DVector::from_fn(4, |_, _| StandardNormal.sample(rng));
        x.set_column(j, &(&mu + &l * z));
    }
    let h = DMatrix::from_row_slice(
        3,
        4,
        &[1.0, 0.0, 0.5, 0.0, 0.0, 1.0, 0.0, -1.0, 0.3, 0.3, 0.3, 0.3],
    );
    Problem {
        mu,
        p_true,
        x,
        h,
        r_diag: [0.2, 0.5, 0.1],
        y: DVector::from_vec(vec![1.5, -1.0, 1.2]),
    }
}

fn run(e: usize, seed: u64) -> (f64, f64, f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let Problem {
        mu,
        p_true,
        mut x,
        h,
        r_diag,
        y,
    } = problem(e, &mut rng);
    let r = DMatrix::from_diagonal(&DVector::from_row_slice(&r_diag));

    let (m0, p0) = sample_cov(&x);
    let (kf_mu_s, kf_p_s) = kalman(&m0, &p0, &h, &r, &y);
    let (kf_mu_t, kf_p_t) = kalman(&mu, &p_true, &h, &r, &y);
    let hx = &h * &x;
    ensemble_update(
        &mut x,
        &hx,
        y.as_slice(),
        &r_diag,
        EnsembleUpdate::Perturbed,
        &mut rng,
    )
    .unwrap();
    let (m1, p1) = sample_cov(&x);
    (
        (&m1 - &kf_mu_s).norm(),
        (&p1 - &kf_p_s).norm() / kf_p_s.norm(),
        (&m1 - &kf_mu_t).norm(),
        (&p1 - &kf_p_t).norm() / kf_p_t.norm(),
    )
}

/// The deterministic update (DEnKF) draws nothing, whatever the ensemble size: the mean
/// takes the Kalman update of the sample prior and the anomalies are (I − KH/2)A, so the
/// covariance is (I − KH/2) P (I − KH/2)ᵀ — exactly, not within sampling error.
#[test]
fn deterministic_update_is_the_kalman_mean_with_half_gain_anomalies() {
    for e in [3, 12, 150] {
        let prob = problem(e, &mut ChaCha8Rng::seed_from_u64(e as u64));
        let r = DMatrix::from_diagonal(&DVector::from_row_slice(&prob.r_diag));
        let (m0, p0) = sample_cov(&prob.x);
        let (kf_mu, _) = kalman(&m0, &p0, &prob.h, &r, &prob.y);
        let s = &prob.h * &p0 * prob.h.transpose() + &r;
        let k = &p0 * prob.h.transpose() * s.try_inverse().unwrap();
        let half = DMatrix::identity(4, 4) - &k * &prob.h * 0.5;
        let p_expected = &half * &p0 * half.transpose();
        let hx = &prob.h * &prob.x;
        let mut outs = Vec::new();
        for seed in [1, 2] {
            let mut x = prob.x.clone();
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            ensemble_update(
                &mut x,
                &hx,
                prob.y.as_slice(),
                &prob.r_diag,
                EnsembleUpdate::Deterministic,
                &mut rng,
            )
            .unwrap();
            outs.push(x);
        }
        assert_eq!(outs[0], outs[1], "E = {e}: the rng changed the result");
        let (m1, p1) = sample_cov(&outs[0]);
        assert!(
            (&m1 - &kf_mu).norm() < 1e-9,
            "E = {e}: mean {m1} vs {kf_mu}"
        );
        assert!(
            (&p1 - &p_expected).norm() < 1e-9 * p_expected.norm(),
            "E = {e}: covariance {p1} vs {p_expected}"
        );
    }
}

#[test]
fn large_ensemble_matches_kalman_filter() {
    let (dm_s, dp_s, dm_t, dp_t) = run(40_000, 7);
    // Same prior as the ensemble: the mean is exact (centred perturbations).
    assert!(dm_s < 1e-9, "mean vs KF on the sample prior: {dm_s}");
    // Covariance differs only by perturbation sampling error, O(1/sqrt(E)).
    assert!(
        dp_s < 0.03,
        "relative covariance error vs KF on the sample prior: {dp_s}"
    );
    // Against the true prior both errors are sampling errors too.
    assert!(dm_t < 0.03, "mean vs KF on the true prior: {dm_t}");
    assert!(
        dp_t < 0.05,
        "relative covariance error vs KF on the true prior: {dp_t}"
    );
}

#[test]
fn covariance_error_shrinks_with_ensemble_size() {
    let small: f64 = (0..4).map(|s| run(500, s).1).sum::<f64>() / 4.0;
    let large: f64 = (0..4).map(|s| run(20_000, s).1).sum::<f64>() / 4.0;
    // Sampling error scales like 1/sqrt(E): a 40x larger ensemble is several times closer.
    assert!(large < small / 3.0, "small {small}, large {large}");
}
