//! Property tests: the filter stays finite over 10^5 steps with missing and wild observations;
//! malformed inputs give errors, never panics.

use bip::{BipConfig, Dataset, DofKind, DofLayout};
use nalgebra::DMatrix;
use proptest::prelude::*;

fn small_model() -> bip::Model {
    let layout = DofLayout::new(
        vec!["obs".into(), "force".into(), "ctl".into()],
        vec![DofKind::Pose, DofKind::InputForce, DofKind::Joint],
    )
    .unwrap();
    let demos = [30usize, 40, 55, 35]
        .iter()
        .enumerate()
        .map(|(k, &t)| {
            DMatrix::from_fn(t, 3, |i, c| {
                let p = i as f64 / (t - 1) as f64;
                (3.0 * p + c as f64 + 0.1 * k as f64).sin() * (1.0 + 0.1 * k as f64)
            })
        })
        .collect();
    let cfg = BipConfig {
        basis_count: 3,
        process_noise: 1e-6,
        ..Default::default()
    };
    cfg.fit(&Dataset::new(layout, demos).unwrap()).unwrap()
}

fn observation() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -2.0f64..2.0,
        2 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => -1e4f64..1e4,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3, ..ProptestConfig::default() })]

    #[test]
    fn ensemble_stays_finite_over_1e5_steps(
        pattern in proptest::collection::vec((observation(), observation()), 1..64),
        seed in any::<u64>(),
    ) {
        let model = small_model();
        let mut f = model.filter_with_seed(seed);
        for k in 0..100_000 {
            let (a, b) = pattern[k % pattern.len()];
            f.update(&[a, b, f64::NAN]).unwrap();
        }
        prop_assert!(f.ensemble().iter().all(|v| v.is_finite()));
        let p = f.phase();
        prop_assert!((0.0..=1.0).contains(&p.phase) && p.velocity.is_finite());
        prop_assert!(f.predict(0.1).iter().all(|v| v.is_finite()));
    }
}

#[test]
fn overflowing_observation_is_rejected_and_ensemble_kept() {
    let model = small_model();
    let mut f = model.filter();
    f.update(&[0.1, 0.2, f64::NAN]).unwrap();
    let before = f.ensemble().clone();
    let steps = f.steps();
    assert!(f.update(&[f64::MAX, f64::MAX, f64::NAN]).is_err());
    assert_eq!(f.steps(), steps + 1);
    let mean_phase = f.ensemble().row(0).mean();
    assert!((f.phase().phase - mean_phase).abs() < 1e-15);
    // Weights untouched (the phase prediction of this step did happen).
    let w = |m: &DMatrix<f64>| m.rows(2, m.nrows() - 2).into_owned();
    assert_eq!(w(&before), w(f.ensemble()));
    f.update(&[0.1, 0.2, f64::NAN]).unwrap();
    assert!(f.ensemble().iter().all(|v| v.is_finite()));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn malformed_training_data_errors_without_panic(
        shapes in proptest::collection::vec((0usize..5, 1usize..5), 0..4),
        nan_at in proptest::option::of((0usize..4, 0usize..5, 0usize..4)),
        basis_count in 0usize..12,
        ridge in prop_oneof![Just(0.0), Just(-1.0), Just(f64::NAN), 0.0f64..1.0],
        ensemble_size in proptest::option::of(0usize..6),
    ) {
        let layout = DofLayout::new(
            vec!["a".into(), "b".into(), "c".into()],
            vec![DofKind::Pose, DofKind::InputForce, DofKind::OperatorForce],
        ).unwrap();
        let mut demos: Vec<DMatrix<f64>> = shapes
            .iter()
            .map(|&(t, w)| DMatrix::from_fn(t, w, |i, c| (i as f64 * 0.3 + c as f64).sin()))
            .collect();
        if let Some((d, t, c)) = nan_at
            && let Some(m) = demos.get_mut(d)
            && t < m.nrows() && c < m.ncols()
        {
            m[(t, c)] = f64::NAN;
        }
        let valid = !demos.is_empty()
            && demos.iter().all(|m| m.nrows() >= 2 && m.ncols() == 3 && m.iter().all(|v| v.is_finite()));
        match Dataset::new(layout, demos) {
            Ok(data) => {
                prop_assert!(valid);
                let cfg = BipConfig { basis_count, ridge, ensemble_size, ..Default::default() };
                // Any outcome but a panic is acceptable; a fitted model must filter finitely.
                if let Ok(model) = cfg.fit(&data) {
                    let mut f = model.filter();
                    f.update(&[0.1, f64::NAN, 0.0]).unwrap();
                    prop_assert!(f.predict(0.0).iter().all(|v| v.is_finite()));
                    prop_assert!(f.update(&[0.0; 2]).is_err());
                }
            }
            Err(_) => prop_assert!(!valid),
        }
    }
}
