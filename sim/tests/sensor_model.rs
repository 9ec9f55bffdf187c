//! Sensor model oracles: lag closed form, gain and saturation, noise spread, self-deformation.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robots::{ArmPart, RobotModel, SENSOR_COUNT, Side};
use sim::error::Error;
use sim::sensor::{SensorConfig, SensorModel};

fn model() -> RobotModel {
    RobotModel::builtin().unwrap()
}

#[test]
fn lag_is_first_order_with_the_documented_time_constant() {
    let m = model();
    let cfg = SensorConfig::default();
    let mut s = SensorModel::new(&m, &cfg).unwrap();
    let f = [10.0; SENSOR_COUNT];
    let q = m.rest_q();
    // After k samples of a step input: 10·(1 − exp(−k·dt/τ)).
    for k in 1..=10 {
        let r = s.update(&f, &q).unwrap();
        let want = 10.0 * (1.0 - (-(k as f64) * cfg.sample_dt_s / cfg.lag_time_constant_s).exp());
        assert!((r[0] - want).abs() < 1e-9, "sample {k}: {} vs {want}", r[0]);
    }
}

#[test]
fn quantisation_gain_and_saturation() {
    let m = model();
    let cfg = SensorConfig {
        noise_sd_n: 0.0,
        ..SensorConfig::default()
    };
    let s = SensorModel::new(&m, &cfg).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut f = [0.0; SENSOR_COUNT];
    f[0] = 30.0;
    f[1] = 500.0;
    f[2] = 0.14; // rounds to 0
    let raw = s.quantise(&f, &mut rng);
    assert_eq!(raw[0], 100);
    assert_eq!(raw[1], 255);
    assert_eq!(raw[2], 0);
    assert_eq!(s.counts_to_n(100), 30.0);
}

#[test]
fn noise_has_the_documented_spread_and_is_seeded() {
    let m = model();
    let cfg = SensorConfig {
        gain_n_per_count: 0.01,
        ..SensorConfig::default()
    };
    let s = SensorModel::new(&m, &cfg).unwrap();
    let f = [1.0; SENSOR_COUNT];
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut sum = 0.0;
    let mut sq = 0.0;
    let mut n = 0.0;
    for _ in 0..200 {
        for r in s.quantise(&f, &mut rng) {
            let v = s.counts_to_n(r) - 1.0;
            sum += v;
            sq += v * v;
            n += 1.0;
        }
    }
    let mean = sum / n;
    let sd = (sq / n - mean * mean).sqrt();
    assert!(
        mean.abs() < 0.01 && (sd - 0.15).abs() < 0.01,
        "mean {mean} sd {sd}"
    );
    let a = s.quantise(&f, &mut ChaCha8Rng::seed_from_u64(3));
    let b = s.quantise(&f, &mut ChaCha8Rng::seed_from_u64(3));
    assert_eq!(a, b);
}

#[test]
fn self_deformation_only_beyond_threshold_and_mirrored() {
    let m = model();
    let s = SensorModel::new(&m, &SensorConfig::default()).unwrap();
    let mut q = m.rest_q();
    assert!(s.self_deformation_n(&q).unwrap().iter().all(|v| *v == 0.0));
    // Bend both elbows to −2.0 rad: 0.8 rad beyond the 1.2 rad threshold.
    q[m.arm_dofs(Side::Left)[3]] = -2.0;
    q[m.arm_dofs(Side::Right)[3]] = -2.0;
    let e = s.self_deformation_n(&q).unwrap();
    for (i, sp) in m.sensors().iter().enumerate() {
        let want = match sp.channel.map(|c| c.part) {
            Some(ArmPart::ForearmProximal) => 4.0 * 0.8,
            Some(ArmPart::UpperArm) => 3.0 * 0.8,
            _ => 0.0,
        };
        assert!(
            (e[i] - want).abs() < 1e-9,
            "{}: {} vs {want}",
            sp.name,
            e[i]
        );
    }
}

#[test]
fn bad_config_names_the_field() {
    let m = model();
    let cfg = SensorConfig {
        gain_n_per_count: 0.0,
        ..SensorConfig::default()
    };
    match SensorModel::new(&m, &cfg) {
        Err(Error::Invalid { field, .. }) => assert_eq!(field, "gain_n_per_count"),
        other => panic!("{other:?}"),
    }
    let mut cfg = SensorConfig::default();
    cfg.self_deformation[1].joint = 9;
    match cfg.validate() {
        Err(Error::Invalid { field, .. }) => assert_eq!(field, "self_deformation[1].joint"),
        other => panic!("{other:?}"),
    }
    let s = SensorModel::new(&m, &SensorConfig::default()).unwrap();
    assert!(s.self_deformation_n(&[0.0; 3]).is_err());
}
