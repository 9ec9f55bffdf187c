//! Long runs: the hug-scale filter over 10^5 frames of random valid and missing
//! observations, and a hug with a partner who never lets go (60 s always; the full
//! 10 simulated minutes behind `--ignored`).

mod reliability_common;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use reliability_common::hug::{Squeeze, endless_hug};
use reliability_common::synthetic_dataset;
use sim::partner::Phase;

/// The paper's model (Group + OLS) trained on the synthetic hug dataset, driven for
/// 10^5 frames (~55 min at 30 Hz) with the online controller's observation layout:
/// 16 pose columns (each keypoint missing 20 % of frames, whole-body occlusions of up
/// to 3 s, outliers anywhere in the image), 61 raw sensors (random in 0–255, dead
/// ones and a stuck-at-255 one), controlled columns missing. The ensemble stays
/// finite, the phase in [0, 1], and the predicted joints within the robot's joint
/// limits.
#[test]
fn hug_scale_filter_runs_1e5_frames_with_missing_and_faulty_observations() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    synthetic_dataset(&data, 5, 10);
    let ds = benchmarks::dataset::load_dataset(&data).unwrap();
    let trained =
        benchmarks::online::train(&ds, bip::Variant::GroupOls, &bip::BipConfig::default(), 9)
            .unwrap();
    let model = &trained.model;
    let width = model.raw_layout().len();
    let (pose, sensors) = (16usize, 61usize);
    // Per-column training range of the predicted (full-layout) DoFs.
    let layout = model.layout();
    let joints: Vec<usize> = (0..layout.len())
        .filter(|&i| layout.names[i].starts_with("joint."))
        .collect();
    assert_eq!(joints.len(), 12);
    // The robot's position limits of the 12 commanded joints (left j1–6, right j1–6,
    // the dataset's joint order): a prediction outside them is no posture at all.
    let robot = robots::RobotModel::builtin().unwrap();
    let commanded = robot.commanded_dofs();
    let lo: Vec<f64> = commanded.iter().map(|&d| robot.limits(d).lower).collect();
    let hi: Vec<f64> = commanded.iter().map(|&d| robot.limits(d).upper).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut f = model.filter_with_seed(3);
    let mut row = vec![f64::NAN; width];
    let (mut occluded_for, mut failed, mut worst_excess) = (0u32, 0usize, f64::NEG_INFINITY);
    let mut max_abs = 0.0f64;
    let steps = 100_000;
    let t = std::time::Instant::now();
    for k in 0..steps {
        if occluded_for == 0 && rng.random_bool(0.002) {
            occluded_for = rng.random_range(1..=90);
        }
        let demo = &ds.demos[k % ds.demos.len()];
        let frame = rng.random_range(0..demo.frames());
        for (c, slot) in row.iter_mut().enumerate().take(pose) {
            *slot = if occluded_for > 0 || rng.random_bool(0.2) {
                f64::NAN
            } else if rng.random_bool(0.01) {
                rng.random_range(0.0..1920.0)
            } else {
                demo.pose[(frame, c)] + rng.random_range(-20.0..20.0)
            };
        }
        occluded_for = occluded_for.saturating_sub(1);
        for c in 0..sensors {
            row[pose + c] = match c {
                0..=4 => 0.0,
                5 => 255.0,
                _ if rng.random_bool(0.5) => f64::from(demo.sensors[(frame, c)]),
                _ => f64::from(rng.random_range(0u8..=255)),
            };
        }
        failed += usize::from(f.update(&row).is_err());
        if k % 97 == 0 || k == steps - 1 {
            let p = f.phase();
            assert!(
                (0.0..=1.0).contains(&p.phase) && p.velocity.is_finite(),
                "step {k}: {p:?}"
            );
            assert!(
                f.ensemble().iter().all(|v| v.is_finite()),
                "step {k}: non-finite ensemble"
            );
            max_abs = f.ensemble().iter().fold(max_abs, |m, v| m.max(v.abs()));
            let y = f.predict(0.05);
            for (i, &d) in joints.iter().enumerate() {
                let excess = (lo[i] - y[d]).max(y[d] - hi[i]);
                worst_excess = worst_excess.max(excess);
                assert!(
                    excess <= 0.0,
                    "step {k}: joint {i} predicted {} outside its limits [{}, {}]",
                    y[d],
                    lo[i],
                    hi[i]
                );
            }
        }
    }
    println!(
        "10^5 frames in {:.1} s: {failed} updates rejected, max |ensemble| {max_abs:.3e}, worst joint excess over its limit {worst_excess:.3} rad (≤ 0 means inside)",
        t.elapsed().as_secs_f64()
    );
    assert!(failed < steps / 100, "{failed} rejected updates");
}

/// Within limits and range; with `embrace`, the robot also still holds at the end
/// (over 10 minutes the scripted operator may read the partner's slowly fading
/// pressure as a release cue and let go: that is its behaviour, not a fault).
fn check(stats: &reliability_common::hug::HugStats, embrace: bool) {
    assert!(stats.all_finite, "a non-finite value");
    assert!(
        stats.hold_start_s.is_some(),
        "the partner never started holding"
    );
    assert_eq!(stats.final_phase, Phase::Holding, "the partner let go");
    if embrace {
        assert!(stats.both_arms_at_end, "the embrace came apart");
    }
    // Rapier enforces limits with a small positional slop; a real violation is larger.
    assert!(
        stats.min_limit_margin_rad > -0.01,
        "joint outside its limit by {} rad",
        -stats.min_limit_margin_rad
    );
    // Velocity: the partner walking into the arms can push a joint past its velocity
    // limit for a moment (a position motor is not a brake); the settled hold must not.
    let v = stats.max_velocity_ratio_from(stats.hold_start_s.unwrap_or(0.0) + 5.0);
    assert!(v < 1.0, "joint velocity {v}× its limit during the hold");
    assert_eq!(stats.saturated_frames, 0, "sensors saturated at 255");
}

#[test]
fn one_minute_hug_with_a_partner_who_never_lets_go() {
    let s = endless_hug(60.0, Squeeze::Operator, 5);
    s.print("60 s endless hug");
    check(&s, true);
}

/// Measured in debug: see the report (run with `--ignored --nocapture`).
#[test]
#[ignore = "10 simulated minutes; slow in debug (run in release)"]
fn ten_minute_hug_with_a_partner_who_never_lets_go() {
    let s = endless_hug(600.0, Squeeze::Operator, 5);
    s.print("600 s endless hug");
    s.print_timeline(20.0);
    check(&s, false);
}
