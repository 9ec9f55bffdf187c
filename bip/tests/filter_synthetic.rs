//! Synthetic two-agent interaction: the partner (observed) moves a·sin(2πφ), the robot
//! (controlled) answers a·sin(2πφ + 1); demos differ in length (speed) and amplitude a.

use bip::{BipConfig, Dataset, DofKind, DofLayout, EnsembleUpdate, RelocaliseConfig};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::f64::consts::TAU;

const NOISE: f64 = 0.02;

fn partner(phase: f64, a: f64) -> f64 {
    a * (TAU * phase).sin()
}
fn robot(phase: f64, a: f64) -> f64 {
    a * (TAU * phase + 1.0).sin()
}

fn layout() -> DofLayout {
    DofLayout::new(
        vec!["partner".into(), "robot".into()],
        vec![DofKind::Pose, DofKind::Joint],
    )
    .unwrap()
}

fn training(seed: u64) -> Dataset {
    training_of(seed, partner, robot)
}

/// Demos of `observed(φ, a)` (partner) and `controlled(φ, a)` (robot).
fn training_of(
    seed: u64,
    observed: fn(f64, f64) -> f64,
    controlled: fn(f64, f64) -> f64,
) -> Dataset {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, NOISE).unwrap();
    let demos = (0..24)
        .map(|_| {
            let t: usize = rng.random_range(60..=140);
            let a: f64 = rng.random_range(0.8..1.2);
            let mut d = DMatrix::zeros(t, 2);
            for i in 0..t {
                let p = i as f64 / (t - 1) as f64;
                d[(i, 0)] = observed(p, a) + noise.sample(&mut rng);
                d[(i, 1)] = controlled(p, a) + noise.sample(&mut rng);
            }
            d
        })
        .collect();
    Dataset::new(layout(), demos).unwrap()
}

/// Runs the filter over a test interaction of `t` samples, amplitude `a`; returns the mean
/// |phase error| and the mean |robot prediction error| over the last 80 % of samples.
fn run(t: usize, a: f64) -> (f64, f64) {
    let model = BipConfig::default().fit(&training(1)).unwrap();
    let mut f = model.filter();
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let noise = Normal::new(0.0, NOISE).unwrap();
    let (mut pe, mut ye, mut n) = (0.0, 0.0, 0.0);
    for i in 0..t {
        let p = i as f64 / (t - 1) as f64;
        f.update(&[partner(p, a) + noise.sample(&mut rng), f64::NAN])
            .unwrap();
        if i >= t / 5 {
            pe += (f.phase().phase - p).abs();
            ye += (f.predict_controlled(0.0)[0] - robot(p, a)).abs();
            n += 1.0;
        }
    }
    (pe / n, ye / n)
}

#[test]
fn recovers_phase_and_predicts_robot_at_several_speeds() {
    for (t, a) in [(65, 1.1), (100, 0.9), (135, 1.0)] {
        let (pe, ye) = run(t, a);
        eprintln!("T = {t}, a = {a}: phase error {pe:.4}, robot error {ye:.4}");
        assert!(pe < 0.015, "T = {t}: mean phase error {pe}");
        // Controlled amplitude ≈ 1: a 0.1 error is a 10 % of amplitude.
        assert!(ye < 0.06, "T = {t}: mean robot prediction error {ye}");
    }
}

#[test]
fn lookahead_predicts_the_future() {
    let model = BipConfig::default().fit(&training(1)).unwrap();
    let mut f = model.filter();
    let t = 100;
    let (mut e0, mut e1, mut n) = (0.0, 0.0, 0.0);
    for i in 0..70 {
        let p = i as f64 / (t - 1) as f64;
        f.update(&[partner(p, 1.0), f64::NAN]).unwrap();
        if i >= 20 {
            let fut = p + 0.1;
            e0 += (f.predict_controlled(0.0)[0] - robot(fut, 1.0)).abs();
            e1 += (f.predict_controlled(0.1)[0] - robot(fut, 1.0)).abs();
            n += 1.0;
        }
    }
    eprintln!("forecast error {} vs {} without look-ahead", e1 / n, e0 / n);
    assert!(
        e1 / n < 0.1 && e1 < 0.5 * e0,
        "forecast error {} vs {} without look-ahead",
        e1 / n,
        e0 / n
    );
}

#[test]
fn stalled_partner_drives_phase_velocity_to_zero() {
    let model = BipConfig::default().fit(&training(1)).unwrap();
    let mut f = model.filter();
    let t = 100;
    let nominal = 1.0 / (t - 1) as f64;
    for i in 0..=40 {
        let p = i as f64 / (t - 1) as f64;
        f.update(&[partner(p, 1.0), f64::NAN]).unwrap();
    }
    let before = f.phase();
    assert!(
        (before.velocity - nominal).abs() < 0.3 * nominal,
        "{before:?}"
    );
    let hold = partner(40.0 / 99.0, 1.0);
    for _ in 0..150 {
        f.update(&[hold, f64::NAN]).unwrap();
    }
    let after = f.phase();
    eprintln!("before stall {before:?}, after {after:?}, nominal {nominal}");
    assert!(
        after.velocity.abs() < 0.2 * nominal,
        "stalled velocity {after:?} (nominal {nominal})"
    );
    assert!(
        (after.phase - 40.0 / 99.0).abs() < 0.06,
        "phase drifted: {after:?}"
    );
}

#[test]
fn missing_observations_coast_at_phase_velocity() {
    let model = BipConfig::default().fit(&training(1)).unwrap();
    let mut f = model.filter();
    let t = 100;
    for i in 0..30 {
        let p = i as f64 / (t - 1) as f64;
        f.update(&[partner(p, 1.0), f64::NAN]).unwrap();
    }
    let a = f.phase();
    let w_before = f.ensemble().rows(2, f.ensemble().nrows() - 2).into_owned();
    for _ in 0..10 {
        f.update(&[f64::NAN, f64::NAN]).unwrap();
    }
    let b = f.phase();
    // No update: weights untouched, phase advanced by 10 mean velocities (zero-mean noise).
    assert_eq!(
        w_before,
        f.ensemble().rows(2, f.ensemble().nrows() - 2).into_owned()
    );
    assert!(
        (b.phase - (a.phase + 10.0 * a.velocity)).abs() < 1e-3,
        "{a:?} -> {b:?}"
    );
}

/// A partner who plays the interaction backwards from φ = 0.5: the unconstrained filter
/// follows with a negative phase velocity; with `monotone_phase` no member's velocity is
/// ever negative, so the phase halts near the turning point (an update may still correct
/// it back a little: the constraint is on the dynamics, not on the evidence).
#[test]
fn monotone_phase_never_runs_backwards() {
    let run = |monotone: bool| {
        let cfg = BipConfig {
            process_noise: 1e-6,
            monotone_phase: monotone,
            ..BipConfig::default()
        };
        let model = cfg.fit(&training(1)).unwrap();
        let mut f = model.filter();
        let t = 100;
        let (mut min_v, mut max_drop, mut last) = (f64::INFINITY, 0.0f64, 0.0);
        // 0 → 0.5 → 0: forwards, then the same poses in reverse.
        for i in (0..=50).chain((0..50).rev()) {
            let p = i as f64 / (t - 1) as f64;
            f.update(&[partner(p, 1.0), f64::NAN]).unwrap();
            let v = f.ensemble().row(1).min();
            min_v = min_v.min(v);
            let ph = f.phase().phase;
            max_drop = max_drop.max(last - ph);
            last = ph;
        }
        (min_v, max_drop, f.phase())
    };
    let (v_free, drop_free, end_free) = run(false);
    let (v_mono, drop_mono, end_mono) = run(true);
    eprintln!(
        "unconstrained: min member velocity {v_free:.5}, largest phase drop {drop_free:.4}, end {end_free:?}"
    );
    eprintln!(
        "monotone: min member velocity {v_mono:.5}, largest phase drop {drop_mono:.4}, end {end_mono:?}"
    );
    assert!(
        v_free < 0.0,
        "the reversal should pull the free filter backwards"
    );
    assert!(drop_free > 0.0);
    assert!(v_mono >= 0.0, "a member ran backwards: {v_mono}");
    assert!(
        end_free.phase < 0.3,
        "the free filter should have followed back: {end_free:?}"
    );
    // Halted near the turning point (φ = 0.5), neither followed back nor jumped ahead.
    assert!(end_mono.phase > 0.4 && end_mono.phase < 0.7, "{end_mono:?}");
    assert!(end_mono.velocity >= 0.0);
}

/// `update = "deterministic"` reaches the filter: without process noise it draws nothing,
/// so two filter seeds give the same ensemble, where the perturbed update's do not; and it
/// still tracks the interaction.
#[test]
fn deterministic_update_makes_the_filter_independent_of_its_seed() {
    let ensemble_after = |update: EnsembleUpdate, seed: u64| {
        let cfg = BipConfig {
            process_noise: 0.0,
            update,
            ..BipConfig::default()
        };
        let model = cfg.fit(&training(1)).unwrap();
        let mut f = model.filter_with_seed(seed);
        for i in 0..80 {
            let p = i as f64 / 99.0;
            f.update(&[partner(p, 1.0), f64::NAN]).unwrap();
        }
        (f.ensemble().clone(), f.phase().phase)
    };
    let (det_a, phase_det) = ensemble_after(EnsembleUpdate::Deterministic, 1);
    let (det_b, _) = ensemble_after(EnsembleUpdate::Deterministic, 2);
    let (per_a, _) = ensemble_after(EnsembleUpdate::Perturbed, 1);
    let (per_b, _) = ensemble_after(EnsembleUpdate::Perturbed, 2);
    assert_eq!(det_a, det_b);
    assert_ne!(per_a, per_b);
    // 80 of 100 samples seen: the phase estimate is near 0.8.
    assert!(
        (phase_det - 0.8).abs() < 0.1,
        "deterministic phase {phase_det}"
    );
}

/// A hug-like partner: reaches in over φ ∈ [0, 0.3], holds still until 0.7, withdraws.
fn holding_partner(phase: f64) -> f64 {
    (phase / 0.3).min(1.0).min((1.0 - phase) / 0.3)
}

/// Observed DoFs of the hold scenario (keypoint-like: several coordinates, one motion).
const HOLD_DOFS: usize = 6;

/// The hold scenario's sample at `phase`, amplitude `a`: HOLD_DOFS observed coordinates
/// (`noise` added to each) and the robot's answer (NaN when not given).
fn hold_sample(phase: f64, a: f64, robot_dof: f64, noise: &mut dyn FnMut() -> f64) -> Vec<f64> {
    let mut v: Vec<f64> = (0..HOLD_DOFS)
        .map(|k| a * (1.0 + 0.2 * k as f64) * holding_partner(phase) + noise())
        .collect();
    v.push(robot_dof);
    v
}

fn hold_training(seed: u64) -> Dataset {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0, NOISE).unwrap();
    let mut names: Vec<String> = (0..HOLD_DOFS).map(|k| format!("partner{k}")).collect();
    names.push("robot".into());
    let mut kinds = vec![DofKind::Pose; HOLD_DOFS];
    kinds.push(DofKind::Joint);
    let layout = DofLayout::new(names, kinds).unwrap();
    let demos = (0..24)
        .map(|_| {
            let t: usize = rng.random_range(60..=140);
            let a: f64 = rng.random_range(0.8..1.2);
            let mut d = DMatrix::zeros(t, HOLD_DOFS + 1);
            for i in 0..t {
                let p = i as f64 / (t - 1) as f64;
                let r = robot(p, a) + normal.sample(&mut rng);
                let row = hold_sample(p, a, r, &mut || normal.sample(&mut rng));
                d.row_mut(i).copy_from_slice(&row);
            }
            d
        })
        .collect();
    Dataset::new(layout, demos).unwrap()
}

/// The partner holds at φ = 0.5 for 150 samples, then is seen withdrawing (its pose at
/// φ = 0.85). The hold collapses the members' phase spread, so the ensemble update finds
/// no phase–observation correlation and does not carry the phase on; the global phase
/// search does, forwards only (the same pose at φ = 0.15, on the way in, is never chosen).
/// On an undisturbed interaction the search never moves the members. The observations
/// are weakly informative (R floor 0.3 on unit amplitudes), as the hug model's keypoints.
/// The update is the deterministic one, so the plain filter's stall does not hinge on its
/// draws (measured over R floors 0.1–0.7: plain 0.46–0.63, with the search 0.86–0.87; the
/// perturbed update's plain filter, by its draws, stalls, runs back to 0.14 or gets there).
#[test]
fn relocalisation_carries_the_phase_past_a_hold() {
    let data = hold_training(3);
    let run = |enabled: bool, jump: bool| {
        let cfg = BipConfig {
            process_noise: 1e-6,
            update: EnsembleUpdate::Deterministic,
            r_floor: 0.3,
            relocalise: RelocaliseConfig {
                enabled,
                ..RelocaliseConfig::default()
            },
            ..BipConfig::default()
        };
        let mut f = cfg.fit(&data).unwrap().filter();
        let phases = (0..=50)
            .map(|i| i as f64 / 99.0)
            .chain(std::iter::repeat_n(50.0 / 99.0, 150))
            .chain(std::iter::repeat_n(
                if jump { 0.85 } else { 50.0 / 99.0 },
                60,
            ));
        let mut trace = Vec::new();
        for p in phases {
            f.update(&hold_sample(p, 1.0, f64::NAN, &mut || 0.0))
                .unwrap();
            trace.push(f.phase().phase);
        }
        trace
    };
    let plain = run(false, true);
    let searched = run(true, true);
    let (end_plain, end_searched) = (plain[plain.len() - 1], searched[searched.len() - 1]);
    eprintln!(
        "after the jump to 0.85: plain filter {end_plain:.3}, with the search {end_searched:.3}"
    );
    assert!(
        (end_searched - 0.85).abs() < 0.08,
        "with the search: {end_searched}"
    );
    assert!(
        (end_plain - 0.85).abs() > 0.15,
        "the plain filter got there too: {end_plain}"
    );
    // Undisturbed, the search changes nothing.
    assert_eq!(run(false, false), run(true, false));
}
