//! Oracles for binned MI (Gaussian closed form), MIFS selection and OLS (hand-computed).

use bip::mi::{MifsParams, binned_mi, equal_frequency_bins, first_pc_scores, mifs_select};
use bip::ols::ols_select;
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

fn gaussian_pair(n: usize, rho: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut x = Vec::with_capacity(n);
    let mut y = Vec::with_capacity(n);
    for _ in 0..n {
        let a: f64 = StandardNormal.sample(&mut rng);
        let b: f64 = StandardNormal.sample(&mut rng);
        x.push(a);
        y.push(rho * a + (1.0 - rho * rho).sqrt() * b);
    }
    (x, y)
}

#[test]
fn gaussian_mi_approaches_closed_form() {
    for rho in [0.3f64, 0.6, 0.9] {
        let exact = -0.5 * (1.0 - rho * rho).ln();
        let (x, y) = gaussian_pair(200_000, rho, 11);
        let coarse = binned_mi(&x, &y, 10, true);
        let fine = binned_mi(&x, &y, 40, true);
        eprintln!("rho {rho}: exact {exact:.4}, 10 bins {coarse:.4}, 40 bins {fine:.4}");
        // Binning can only lose information (data processing inequality) up to sampling error,
        // and finer bins lose less.
        assert!(
            fine <= exact * 1.02 + 0.002,
            "rho {rho}: fine {fine} > exact {exact}"
        );
        assert!(
            coarse <= fine + 0.002,
            "rho {rho}: coarse {coarse}, fine {fine}"
        );
        assert!(
            (fine - exact).abs() < 0.05 * exact + 0.005,
            "rho {rho}: {fine} vs {exact}"
        );
    }
}

#[test]
fn independent_mi_is_near_zero() {
    let (x, y) = gaussian_pair(20_000, 0.0, 3);
    let mi = binned_mi(&x, &y, 20, true);
    assert!(mi < 0.003, "independent MI {mi}");
    // Small-sample regime of MIFS (E ≈ 100 demos, 5 bins): bias correction keeps it small.
    let (x, y) = gaussian_pair(108, 0.0, 4);
    let corrected = binned_mi(&x, &y, 5, true);
    let plug_in = binned_mi(&x, &y, 5, false);
    assert!(corrected < plug_in, "{corrected} vs {plug_in}");
    assert!(corrected < 0.07, "corrected small-sample MI {corrected}");
}

#[test]
fn equal_frequency_bins_are_balanced_and_ties_share_a_bin() {
    let x: Vec<f64> = (0..100).map(|i| ((i * 37) % 100) as f64).collect();
    let b = equal_frequency_bins(&x, 4);
    for k in 0..4 {
        assert_eq!(b.iter().filter(|&&v| v == k).count(), 25);
    }
    let c = equal_frequency_bins(&[1.0; 10], 4);
    assert!(c.iter().all(|&v| v == 0));
    assert_eq!(binned_mi(&[1.0; 50], &x[..50], 4, true), 0.0);
}

#[test]
fn first_pc_recovers_dominant_direction() {
    // Rows = t·(3, 4)/5 + small orthogonal noise: PC1 scores are ±t.
    let t: Vec<f64> = (0..20).map(|i| i as f64 - 9.5).collect();
    let c = DMatrix::from_fn(20, 2, |i, j| {
        let n = 0.01 * ((i * 13) as f64).sin();
        if j == 0 {
            0.6 * t[i] - 0.8 * n
        } else {
            0.8 * t[i] + 0.6 * n
        }
    });
    let s = first_pc_scores(&c);
    let sign = s[19].signum();
    for i in 0..20 {
        assert!(
            (s[i] * sign - t[i]).abs() < 0.02,
            "{i}: {} vs {}",
            s[i],
            t[i]
        );
    }
}

#[test]
fn mifs_prefers_informative_over_noise_and_skips_redundant() {
    let n = 108;
    let (out, informative) = gaussian_pair(n, 0.9, 21);
    let (noise, _) = gaussian_pair(n, 0.0, 22);
    let redundant: Vec<f64> = informative.iter().map(|v| 2.0 * v + 1.0).collect();
    let cands = vec![noise, informative, redundant];
    let sel = mifs_select(
        &cands,
        &[out],
        &MifsParams {
            bins: 5,
            bias_correction: true,
            beta: 1.0,
            threshold: 0.07,
            max_selected: 3,
        },
    );
    // The informative and its monotone copy have identical MI; ties go to the lower index.
    assert_eq!(
        sel.selected,
        vec![1],
        "selection {:?}, relevance {:?}",
        sel,
        sel.all_relevance
    );
    assert!(sel.all_relevance[1] > 0.3 && sel.all_relevance[0] < 0.07);
    assert_eq!(sel.all_relevance[1], sel.all_relevance[2]);
}

#[test]
fn ols_hand_computed_case() {
    // p0 = (1,0,0), p1 = (1,1,0), p2 = (0,0,1); y = (1,2,0), |y|² = 5.
    // Step 1: err(p0) = 1/5, err(p1) = (3²/2)/5 = 0.9, err(p2) = 0  -> p1.
    // Step 2: w0 = p0 − ½p1 = (½,−½,0), wᵀy = −½, wᵀw = ½ -> err = (¼/½)/5 = 0.1 -> p0.
    // Unexplained 0 < tolerance: stop; p2 is never chosen.
    let p = DMatrix::from_row_slice(3, 3, &[1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    let y = DMatrix::from_column_slice(3, 1, &[1.0, 2.0, 0.0]);
    let s = ols_select(&p, &y, 1e-9, 3).unwrap();
    assert_eq!(s.order, vec![1, 0]);
    assert!(
        (s.err[0] - 0.9).abs() < 1e-12 && (s.err[1] - 0.1).abs() < 1e-12,
        "{:?}",
        s.err
    );
    assert!(s.unexplained.abs() < 1e-12);

    // Multi-output: add y2 = (0,0,3), trace(YᵀY) = 14.
    // Step 1: err(p0) = 1/14, err(p1) = 4.5/14, err(p2) = 9/14 -> p2; then p1 (4.5/14); then p0 (0.5/14).
    let y2 = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 2.0, 0.0, 0.0, 3.0]);
    let s = ols_select(&p, &y2, 1e-9, 3).unwrap();
    assert_eq!(s.order, vec![2, 1, 0]);
    let want = [9.0 / 14.0, 4.5 / 14.0, 0.5 / 14.0];
    for (a, b) in s.err.iter().zip(want) {
        assert!((a - b).abs() < 1e-12, "{:?}", s.err);
    }
    // Tolerance: stop once unexplained (5/14 after one step) is below 0.4.
    let s = ols_select(&p, &y2, 0.4, 3).unwrap();
    assert_eq!(s.order, vec![2]);
    // Count cap.
    let s = ols_select(&p, &y2, 0.0, 2).unwrap();
    assert_eq!(s.order, vec![2, 1]);
    // Zero target and mismatched rows are errors.
    assert!(ols_select(&p, &DMatrix::zeros(3, 1), 0.1, 3).is_err());
    assert!(ols_select(&p, &DMatrix::zeros(2, 1), 0.1, 3).is_err());
}
