//! Basis fit oracles: exact recovery, residual variance of least squares, R = MSE + floor,
//! gap filling.

use bip::{
    BipConfig, Dataset, DofFloor, DofKind, DofLayout, GaussianBasis, KindFloor, OnsetAlignment,
    OnsetVelocity, fill_gaps,
};
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

#[test]
fn uniform_centres_follow_intprim() {
    let b = GaussianBasis::uniform(5, 0.05, 1.01);
    let want = [0.0, 0.2525, 0.505, 0.7575, 1.01];
    for (c, w) in b.centres.iter().zip(want) {
        assert!((c - w).abs() < 1e-12);
    }
    let v = b.eval(0.3);
    assert!((v[1] - (-(0.3f64 - 0.2525).powi(2) / 0.1).exp()).abs() < 1e-15);
}

#[test]
fn exact_combination_is_recovered() {
    let b = GaussianBasis::uniform(6, 0.04, 1.01);
    let w_true = [0.5, -1.0, 2.0, 0.3, -0.7, 1.1];
    let psi = b.design(200);
    let y = &psi * DMatrix::from_column_slice(6, 1, &w_true);
    let w = b.fit(&y, 1e-10).unwrap();
    for (a, t) in w.iter().zip(w_true) {
        assert!((a - t).abs() < 1e-4, "{a} vs {t}");
    }
}

#[test]
fn residual_variance_and_r_diag() {
    // y = Ψw + ε, ε ~ N(0, σ²): least-squares residual MSE is σ²(T − B)/T in expectation.
    let (t, bcount, sigma) = (400, 8, 0.1);
    let b = GaussianBasis::uniform(bcount, 0.05, 1.01);
    let psi = b.design(t);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let noise = Normal::new(0.0, sigma).unwrap();
    let demos: Vec<DMatrix<f64>> = (0..20)
        .map(|k| {
            let w = DMatrix::from_fn(bcount, 1, |i, _| ((i + k) as f64).sin());
            let clean = &psi * w;
            DMatrix::from_fn(t, 2, |i, c| {
                if c == 0 {
                    clean[(i, 0)] + noise.sample(&mut rng)
                } else {
                    clean[(i, 0)]
                }
            })
        })
        .collect();
    let layout = DofLayout::new(
        vec!["noisy".into(), "clean".into()],
        vec![DofKind::Pose, DofKind::Joint],
    )
    .unwrap();
    let cfg = BipConfig {
        ridge: 1e-9,
        r_floor: 1e-3,
        ..Default::default()
    };
    let m = cfg
        .fit(&Dataset::new(layout, demos.clone()).unwrap())
        .unwrap();
    let rep = m.report();
    let expect = sigma * sigma * (t - bcount) as f64 / t as f64;
    assert!(
        (rep.reconstruction_mse[0] - expect).abs() < 0.05 * expect,
        "{} vs {expect}",
        rep.reconstruction_mse[0]
    );
    assert!(
        rep.reconstruction_mse[1] < 1e-10,
        "clean DoF MSE {}",
        rep.reconstruction_mse[1]
    );
    assert!((rep.r_diag[0] - rep.reconstruction_mse[0] - 1e-3).abs() < 1e-15);
    assert!((rep.r_diag[1] - 1e-3).abs() < 1e-9);

    // A per-kind floor replaces the global one for that kind only.
    let cfg = BipConfig {
        kind_r_floors: vec![KindFloor {
            kind: DofKind::Pose,
            floor: 2.0,
        }],
        ..cfg
    };
    let layout = DofLayout::new(
        vec!["noisy".into(), "clean".into()],
        vec![DofKind::Pose, DofKind::Joint],
    )
    .unwrap();
    let m2 = cfg
        .fit(&Dataset::new(layout.clone(), demos.clone()).unwrap())
        .unwrap();
    let rep2 = m2.report();
    assert!((rep2.r_diag[0] - rep2.reconstruction_mse[0] - 2.0).abs() < 1e-12);
    assert!((rep2.r_diag[1] - 1e-3).abs() < 1e-9);
    let dup = BipConfig {
        kind_r_floors: vec![
            KindFloor {
                kind: DofKind::Pose,
                floor: 1.0,
            },
            KindFloor {
                kind: DofKind::Pose,
                floor: 3.0,
            },
        ],
        ..BipConfig::default()
    };
    assert!(
        dup.validate()
            .unwrap_err()
            .to_string()
            .contains("kind_r_floors[1].kind")
    );

    // A per-name floor replaces the kind's for the DoFs it names only; the first match wins.
    let cfg = BipConfig {
        dof_r_floors: vec![
            DofFloor {
                prefix: "noi".into(),
                floor: 5.0,
            },
            DofFloor {
                prefix: "noisy".into(),
                floor: 7.0,
            },
        ],
        ..cfg
    };
    let m3 = cfg.fit(&Dataset::new(layout, demos).unwrap()).unwrap();
    let rep3 = m3.report();
    assert!((rep3.r_diag[0] - rep3.reconstruction_mse[0] - 5.0).abs() < 1e-12);
    assert!((rep3.r_diag[1] - 1e-3).abs() < 1e-9);
    for (prefix, floor, field) in [
        ("", 1.0, "dof_r_floors[0].prefix"),
        ("noisy", 0.0, "dof_r_floors[0].floor"),
    ] {
        let c = BipConfig {
            dof_r_floors: vec![DofFloor {
                prefix: prefix.into(),
                floor,
            }],
            ..BipConfig::default()
        };
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
}

#[test]
fn fill_gaps_interpolates_and_holds_ends() {
    let nan = f64::NAN;
    let mut m = DMatrix::from_column_slice(
        6,
        2,
        &[nan, 1.0, nan, nan, 4.0, nan, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
    );
    fill_gaps(&mut m).unwrap();
    assert_eq!(
        m.column(0).iter().copied().collect::<Vec<_>>(),
        vec![1.0, 1.0, 2.0, 3.0, 4.0, 4.0]
    );
    assert_eq!(
        m.column(1).iter().copied().collect::<Vec<_>>(),
        vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    );
    let mut all_nan = DMatrix::from_element(3, 1, nan);
    assert!(fill_gaps(&mut all_nan).is_err());
}

/// Three demos whose squeeze starts at the same sample (30) but which last 60, 80 and 100
/// samples, so the onset falls at phase 0.51, 0.38 and 0.30; a fourth never squeezes.
fn onset_demos() -> Dataset {
    let layout = DofLayout::new(
        vec!["approach".into(), "squeeze".into()],
        vec![DofKind::Pose, DofKind::OperatorForce],
    )
    .unwrap();
    let demo = |t: usize, onset: usize| {
        DMatrix::from_fn(t, 2, |i, c| match c {
            0 => (i.min(30) as f64) / 30.0,
            _ => 10.0 * f64::from(u8::from(i >= onset)),
        })
    };
    Dataset::new(
        layout,
        vec![demo(60, 30), demo(80, 30), demo(100, 30), demo(70, 70)],
    )
    .unwrap()
}

#[test]
fn onset_alignment_puts_every_squeeze_at_one_phase() {
    let data = onset_demos();
    let sharp = BipConfig {
        basis_count: 25,
        basis_variance: 0.002,
        ..BipConfig::default()
    };
    let aligned = BipConfig {
        onset_alignment: Some(OnsetAlignment {
            phase: 0.4,
            threshold: 5.0,
            velocity: OnsetVelocity::Approach,
        }),
        ..sharp.clone()
    };
    // The ensemble-mean squeeze just before and after phase 0.4, of the three squeezing
    // demos (the fourth is the same zero in both fits).
    let around = |cfg: &BipConfig| {
        let m = cfg.fit(&data).unwrap();
        let f = m.filter();
        let at = |p: f64| f.predict(p)[1] * 4.0 / 3.0;
        (m, at(0.32), at(0.48))
    };
    let (plain, before, after) = around(&sharp);
    assert!(before > 2.0 && after < 8.0, "unaligned: {before}, {after}");
    let (m, before, after) = around(&aligned);
    assert!(before < 1.0 && after > 9.0, "aligned: {before}, {after}");

    // Warped members start at the pace of their approach (phase 0.4 at sample 30); the
    // demo that never squeezes keeps 1 / (T − 1), as in the plain fit.
    let v = m.initial_ensemble().row(1).clone_owned();
    for (j, t) in [60usize, 80, 100].into_iter().enumerate() {
        let r = (0.4 * (t - 1) as f64).round();
        assert!(
            (v[j] - r / ((t - 1) as f64 * 30.0)).abs() < 1e-12,
            "member {j}"
        );
    }
    assert_eq!(v[3], 1.0 / 69.0);
    assert_eq!(plain.initial_ensemble()[(1, 0)], 1.0 / 59.0);
    let mean = BipConfig {
        onset_alignment: Some(OnsetAlignment {
            velocity: OnsetVelocity::Mean,
            ..aligned.onset_alignment.unwrap()
        }),
        ..sharp
    };
    assert_eq!(
        mean.fit(&data).unwrap().initial_ensemble()[(1, 0)],
        1.0 / 59.0
    );

    for (phase, threshold, field) in [
        (1.0, 5.0, "onset_alignment.phase"),
        (f64::NAN, 5.0, "onset_alignment.phase"),
        (0.4, 0.0, "onset_alignment.threshold"),
    ] {
        let c = BipConfig {
            onset_alignment: Some(OnsetAlignment {
                phase,
                threshold,
                velocity: OnsetVelocity::Approach,
            }),
            ..BipConfig::default()
        };
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
}
