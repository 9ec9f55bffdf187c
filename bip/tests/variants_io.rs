//! Variants (state dimensions, MIFS and OLS choices), save/load, and error paths.

mod common;

use bip::{
    BipConfig, Dataset, DofKind, DofLayout, Error, Model, RelocaliseConfig, Variant, group_max,
};
use common::*;
use nalgebra::DMatrix;

fn fit(v: Variant) -> Model {
    let cfg = v.config(&BipConfig::default(), &hug_groups()).unwrap();
    cfg.fit(&hug_dataset(30, 5)).unwrap()
}

#[test]
fn variant_state_dimensions() {
    // 2 phase states + 8 weights per DoF.
    assert_eq!(fit(Variant::All).state_dim(), 2 + 11 * 8);
    let g = fit(Variant::Group);
    assert_eq!(g.state_dim(), 2 + (2 + 3 + 1 + 2) * 8);
    assert_eq!(
        g.layout().names,
        [
            "pose_x",
            "pose_y",
            "g_contact",
            "g_noise",
            "g_idle",
            "joint",
            "op_l",
            "op_r"
        ]
    );
    let go = fit(Variant::GroupOls);
    let ols = go.report().ols.clone().unwrap();
    let k = ols.centres.len();
    assert!((1..=6).contains(&k));
    assert_eq!(go.state_dim(), 2 + 3 * 8 + 5 * k);
    assert_eq!(ols.dofs, ["g_contact", "g_noise", "g_idle", "op_l", "op_r"]);
    // All force energy lies in phase [0.4, 0.7]: the chosen centres are there.
    for c in &ols.centres {
        assert!(
            (0.3..=0.8).contains(c),
            "OLS centre {c} outside the contact region: {ols:?}"
        );
    }
    assert!(
        ols.err.iter().all(|e| *e > 0.0) && ols.unexplained >= -1e-12,
        "{ols:?}"
    );
}

#[test]
fn per_kind_basis_overrides_default() {
    let cfg = BipConfig {
        kind_bases: vec![bip::KindBasis {
            kind: DofKind::Pose,
            count: 4,
            variance: 0.1,
        }],
        ..Default::default()
    };
    let m = cfg.fit(&hug_dataset(10, 5)).unwrap();
    assert_eq!(m.state_dim(), 2 + 2 * 4 + 9 * 8);
    assert_eq!(m.basis_of(0).unwrap().len(), 4);
    assert_eq!(m.basis_of(8).unwrap().len(), 8);
    let mut bad = cfg.clone();
    bad.kind_bases.push(bad.kind_bases[0].clone());
    match bad.validate() {
        Err(Error::Config { field, .. }) => assert_eq!(field, "kind_bases[1].kind"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn mifs_selects_contact_sensors() {
    let m = fit(Variant::Mifs);
    let r = m.report().mifs.clone().unwrap();
    assert_eq!(r.selected[0], "s0", "{r:?}");
    for s in &r.selected {
        assert!(
            s == "s0" || s == "s1",
            "selected a non-contact sensor: {r:?}"
        );
    }
    let rel = |n: &str| r.candidates.iter().find(|c| c.0 == n).unwrap().1;
    assert!(
        rel("s0") > 0.3 && rel("s4") == 0.0 && rel("s2") < 0.07,
        "{r:?}"
    );
    assert_eq!(m.state_dim(), 2 + (5 + r.selected.len()) * 8);
}

#[test]
fn grouping_is_max_per_sample() {
    let d = DMatrix::from_row_slice(2, 3, &[1.0, 5.0, -2.0, f64::NAN, 0.5, f64::NAN]);
    let g = group_max(&d, &[vec![0, 1], vec![2], vec![0, 2]]).unwrap();
    assert_eq!(g[(0, 0)], 5.0);
    assert_eq!(g[(0, 1)], -2.0);
    assert_eq!(g[(0, 2)], 1.0);
    assert_eq!(g[(1, 0)], 0.5);
    assert!(g[(1, 1)].is_nan() && g[(1, 2)].is_nan());
    assert!(group_max(&d, &[vec![3]]).is_err());
    assert!(group_max(&d, &[vec![]]).is_err());
}

#[test]
fn save_load_round_trip_and_rejections() {
    let m = fit(Variant::GroupOls);
    let dir = std::env::temp_dir().join(format!("bip-io-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("model.json");
    m.save(&path).unwrap();
    let back = Model::load(&path, &hug_layout()).unwrap();
    assert_eq!(back, m);
    // Same seed, same inputs: identical filter output.
    let (mut a, mut b) = (m.filter(), back.filter());
    let row = vec![0.3; 11];
    a.update(&row).unwrap();
    b.update(&row).unwrap();
    assert_eq!(a.predict(0.0), b.predict(0.0));

    let json = m.to_json().unwrap();
    let wrong_version = json.replacen("\"format_version\":1", "\"format_version\":99", 1);
    match Model::from_json(&wrong_version, &hug_layout()) {
        Err(Error::ModelFile { reason, .. }) => {
            assert!(reason.contains("format_version 99"), "{reason}")
        }
        other => panic!("expected version error, got {other:?}"),
    }
    let mut other = hug_layout();
    other.names[3] = "renamed".into();
    match Model::load(&path, &other) {
        Err(Error::ModelFile { reason, .. }) => {
            assert!(
                reason.contains("renamed") && reason.contains("DoF 3"),
                "{reason}"
            )
        }
        other => panic!("expected layout error, got {other:?}"),
    }
    assert!(Model::from_json("{", &hug_layout()).is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_data_is_reported_by_demo_and_dof() {
    let l = hug_layout();
    let ok = hug_dataset(3, 1).demos().to_vec();
    assert!(Dataset::new(l.clone(), vec![]).is_err());
    let e = Dataset::new(l.clone(), vec![ok[0].clone(), DMatrix::zeros(1, 11)]).unwrap_err();
    assert!(e.to_string().contains("demo 1"), "{e}");
    let e = Dataset::new(l.clone(), vec![DMatrix::zeros(5, 10)]).unwrap_err();
    assert!(e.to_string().contains("10 columns"), "{e}");
    let mut nan = ok[1].clone();
    nan[(4, 3)] = f64::NAN;
    let e = Dataset::new(l.clone(), vec![ok[0].clone(), nan]).unwrap_err();
    let s = e.to_string();
    assert!(
        s.contains("demo 1") && s.contains("`s1`") && s.contains("sample 4"),
        "{s}"
    );
    assert!(DofLayout::new(vec!["a".into(), "a".into()], vec![DofKind::Pose; 2]).is_err());
    assert!(DofLayout::new(vec!["a".into()], vec![DofKind::Pose; 2]).is_err());
    assert!(hug_dataset(3, 1).subset(&[0, 7]).is_err());

    let m = fit(Variant::All);
    let mut f = m.filter();
    assert!(f.update(&[0.0; 5]).is_err());
    assert!(m.transform(&DMatrix::zeros(4, 3)).is_err());
}

#[test]
fn config_validation_names_fields() {
    let field = |c: BipConfig| match c.validate() {
        Err(Error::Config { field, .. }) => field,
        other => panic!("expected config error, got {other:?}"),
    };
    let d = BipConfig::default();
    assert!(d.validate().is_ok());
    assert_eq!(
        field(BipConfig {
            basis_count: 0,
            ..d.clone()
        }),
        "basis_count"
    );
    assert_eq!(
        field(BipConfig {
            r_floor: 0.0,
            ..d.clone()
        }),
        "r_floor"
    );
    assert_eq!(
        field(BipConfig {
            ensemble_size: Some(1),
            ..d.clone()
        }),
        "ensemble_size"
    );
    assert_eq!(
        field(BipConfig {
            basis_variance: f64::NAN,
            ..d.clone()
        }),
        "basis_variance"
    );
    let mut o = d.clone();
    o.ols = Some(bip::OlsConfig {
        tolerance: 1.5,
        ..Default::default()
    });
    assert_eq!(field(o), "ols.tolerance");
    for (r, name) in [
        (
            bip::RelocaliseConfig {
                grid: 1,
                ..Default::default()
            },
            "relocalise.grid",
        ),
        (
            bip::RelocaliseConfig {
                margin_nats: f64::NAN,
                ..Default::default()
            },
            "relocalise.margin_nats",
        ),
        (
            bip::RelocaliseConfig {
                samples: 0,
                ..Default::default()
            },
            "relocalise.samples",
        ),
        (
            bip::RelocaliseConfig {
                min_jump: 1.0,
                ..Default::default()
            },
            "relocalise.min_jump",
        ),
    ] {
        let c = BipConfig {
            relocalise: r,
            ..d.clone()
        };
        assert_eq!(field(c), name);
    }
    // The update form and the search come from TOML/JSON by name (missing keys take the
    // defaults); old model files without them load as perturbed, no search.
    let c: BipConfig =
        serde_json::from_str(r#"{"update": "deterministic", "relocalise": {"enabled": true}}"#)
            .unwrap();
    assert_eq!(c.update, bip::EnsembleUpdate::Deterministic);
    assert!(c.relocalise.enabled);
    assert_eq!(c.relocalise.samples, RelocaliseConfig::default().samples);
    assert!(serde_json::from_str::<BipConfig>(r#"{"update": "kalman"}"#).is_err());
    assert!(Variant::Group.config(&d, &[]).is_err());
    // Unknown fields are rejected; missing ones take defaults.
    assert!(serde_json::from_str::<BipConfig>(r#"{"basis_cont": 3}"#).is_err());
    let c: BipConfig =
        serde_json::from_str(r#"{"basis_count": 5, "ols": {"max_count": 3}}"#).unwrap();
    assert_eq!(
        (c.basis_count, c.ols.unwrap().max_count, c.ridge),
        (5, 3, d.ridge)
    );
    // A group naming a non-sensor DoF is an error naming the group.
    let mut g = hug_groups();
    g[0].members.push("joint".into());
    let e = Variant::Group
        .config(&d, &g)
        .unwrap()
        .fit(&hug_dataset(3, 1))
        .unwrap_err();
    assert!(
        e.to_string().contains("g_contact") && e.to_string().contains("joint"),
        "{e}"
    );
}

#[test]
fn ensemble_size_cap_uses_seeded_subset() {
    let data = hug_dataset(12, 2);
    let cfg = BipConfig {
        ensemble_size: Some(5),
        seed: 3,
        ..Default::default()
    };
    let a = cfg.fit(&data).unwrap();
    let b = cfg.fit(&data).unwrap();
    assert_eq!(a.ensemble_size(), 5);
    assert_eq!(a.report().ensemble_members, b.report().ensemble_members);
    let c = BipConfig { seed: 4, ..cfg }.fit(&data).unwrap();
    assert_ne!(a.report().ensemble_members, c.report().ensemble_members);
    // The initial phase velocity of member k is 1/(T − 1) of its demo.
    for (k, &j) in a.report().ensemble_members.iter().enumerate() {
        let t = data.demos()[j].nrows() as f64;
        assert!((a.initial_ensemble()[(1, k)] - 1.0 / (t - 1.0)).abs() < 1e-15);
    }
}

#[test]
fn same_seed_same_results_different_seed_different() {
    let m = fit(Variant::Group);
    let m2 = fit(Variant::Group);
    assert_eq!(m, m2, "training is deterministic");
    let demo = hug_dataset(1, 77).demos()[0].clone();
    let run = |seed: u64| {
        let mut f = m.filter_with_seed(seed);
        let mut out = Vec::new();
        for t in 0..demo.nrows() {
            let row: Vec<f64> = demo.row(t).iter().copied().collect();
            f.update(&row).unwrap();
            out.extend(f.predict_controlled(0.05).iter().copied());
        }
        out
    };
    let a = run(1);
    assert_eq!(a, run(1));
    assert_ne!(a, run(2));
    assert!(a.iter().all(|v| v.is_finite()));
}

#[test]
fn every_variant_predicts_operator_force_from_contact() {
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(123);
    let (t, a) = (90, 1.2);
    let demo = hug_demo(t, a, &mut rng);
    let truth = DMatrix::from_fn(t, 1, |i, _| a * bump(i as f64 / (t - 1) as f64));
    let mut maes = Vec::new();
    for v in Variant::ALL {
        let m = fit(v);
        let op = m.layout().index_of("op_l").unwrap();
        // Floor: how well the model's basis for this DoF can represent the truth at all.
        let basis = m.basis_of(op).unwrap();
        let w = basis.fit(&truth, m.config().ridge).unwrap();
        let recon = basis.design(t) * w;
        let floor = (recon - &truth).abs().mean();
        let mut f = m.filter();
        let mut err = 0.0;
        for i in 0..t {
            let row: Vec<f64> = demo.row(i).iter().copied().collect();
            f.update(&row).unwrap();
            err += (f.predict(0.0)[op] - truth[(i, 0)]).abs();
        }
        let mae = err / t as f64;
        eprintln!(
            "{}: operator force MAE {mae:.4}, basis floor {floor:.4} (peak {a})",
            v.label()
        );
        // The filter adds little to the basis' own representation error (peak 1.2).
        assert!(
            mae < floor + 0.04,
            "{}: MAE {mae}, floor {floor}",
            v.label()
        );
        maes.push(mae);
    }
    // Temporally sparse force: OLS centres on the contact beat the uniform basis.
    assert!(
        maes[3] < 0.5 * maes[2],
        "Group + OLS {} vs Group {}",
        maes[3],
        maes[2]
    );
}

#[test]
fn more_observations_than_members_uses_woodbury_and_tracks_phase() {
    // 8 observed DoFs, 4 members: the E × E (Woodbury) form of the gain.
    let m = BipConfig::default().fit(&hug_dataset(4, 9)).unwrap();
    assert_eq!(m.ensemble_size(), 4);
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(8);
    let t = 90;
    let demo = hug_demo(t, 1.0, &mut rng);
    let mut f = m.filter();
    let mut err = 0.0;
    for i in 0..t {
        let row: Vec<f64> = demo.row(i).iter().copied().collect();
        f.update(&row).unwrap();
        err += (f.phase().phase - i as f64 / (t - 1) as f64).abs();
    }
    assert!(f.ensemble().iter().all(|v| v.is_finite()));
    // pose_x observes the phase directly (noise 0.02): the mean phase error stays small.
    assert!(
        err / (t as f64) < 0.03,
        "mean phase error {}",
        err / t as f64
    );
}
