//! Synthetic hug-like data shared by tests: 2 pose DoFs, 6 sensors, 1 joint, 2 operator forces.
//! Contact happens over phase [0.4, 0.7] with a per-demo strength a; sensors s0, s1 feel it
//! (s1 weaker), s2, s3 are pure noise, s4, s5 never see contact.

#![allow(dead_code)]

use bip::{Dataset, DofKind, DofLayout, SensorGroup};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

pub fn bump(phase: f64) -> f64 {
    if (0.4..=0.7).contains(&phase) {
        (std::f64::consts::PI * (phase - 0.4) / 0.3).sin().powi(2)
    } else {
        0.0
    }
}

pub fn hug_layout() -> DofLayout {
    let names = [
        "pose_x", "pose_y", "s0", "s1", "s2", "s3", "s4", "s5", "joint", "op_l", "op_r",
    ];
    let kinds = [
        DofKind::Pose,
        DofKind::Pose,
        DofKind::InputForce,
        DofKind::InputForce,
        DofKind::InputForce,
        DofKind::InputForce,
        DofKind::InputForce,
        DofKind::InputForce,
        DofKind::Joint,
        DofKind::OperatorForce,
        DofKind::OperatorForce,
    ];
    DofLayout::new(
        names.iter().map(|s| s.to_string()).collect(),
        kinds.to_vec(),
    )
    .unwrap()
}

pub fn hug_groups() -> Vec<SensorGroup> {
    let g = |n: &str, m: &[&str]| SensorGroup {
        name: n.into(),
        members: m.iter().map(|s| s.to_string()).collect(),
    };
    vec![
        g("g_contact", &["s0", "s1"]),
        g("g_noise", &["s2", "s3"]),
        g("g_idle", &["s4", "s5"]),
    ]
}

pub fn hug_demo(t: usize, a: f64, rng: &mut ChaCha8Rng) -> DMatrix<f64> {
    let n = Normal::new(0.0, 0.02).unwrap();
    DMatrix::from_fn(t, 11, |i, c| {
        let p = i as f64 / (t - 1) as f64;
        let f = a * bump(p);
        match c {
            0 => p + n.sample(rng),
            1 => 0.5 * (3.0 * p).sin() + n.sample(rng),
            2 => 2.0 * f + n.sample(rng),
            3 => f + n.sample(rng),
            4 | 5 => 0.3 * n.sample(rng) / 0.02 * 0.1,
            6 | 7 => 0.0,
            8 => 0.8 * p,
            _ => f + n.sample(rng),
        }
    })
}

pub fn hug_dataset(n: usize, seed: u64) -> Dataset {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let demos = (0..n)
        .map(|_| {
            let t = rng.random_range(60..=120);
            let a = rng.random_range(0.5..1.5);
            hug_demo(t, a, &mut rng)
        })
        .collect();
    Dataset::new(hug_layout(), demos).unwrap()
}
