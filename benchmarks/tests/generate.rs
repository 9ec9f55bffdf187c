//! `generate` through the library on a tiny protocol (3 short demos of one quick-preset
//! participant): same seed → identical bytes with 1 and 2 threads, recordings
//! included; another seed → other data; recordings match the arrays.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use benchmarks::commands::Preset;
use benchmarks::dataset::{self, RECORDING_FILE};
use benchmarks::generate::{GenerateOptions, KeepCriterion, Protocol, generate_with};
use benchmarks::progress::Silent;

fn tiny(seed: u64) -> Protocol {
    let mut p = Protocol::preset(Preset::Quick, seed, None).expect("preset");
    for (i, part) in p.participants.iter_mut().enumerate() {
        part.demos = usize::from(i == 0) * 3;
    }
    // Long enough to walk in and touch (quick preset starts 1.4 m away), short
    // enough for a debug test.
    p.episode.max_duration_s = 5.0;
    p
}

fn run(dir: &Path, seed: u64, jobs: usize, record: bool) -> benchmarks::generate::GenerateReport {
    let model = robots::RobotModel::builtin().expect("model");
    run_on(&model, dir, seed, jobs, record, &KeepCriterion::default())
}

fn run_on(
    model: &robots::RobotModel,
    dir: &Path,
    seed: u64,
    jobs: usize,
    record: bool,
    keep: &KeepCriterion,
) -> benchmarks::generate::GenerateReport {
    let pool = benchmarks::jobs::pool(Some(jobs)).expect("pool");
    let r = generate_with(
        dir,
        model,
        &tiny(seed),
        keep,
        GenerateOptions { record },
        &pool,
        &Silent,
    )
    .expect("generate");
    println!(
        "seed {seed}, {jobs} jobs: {} demos, {} kept, {:.1} s simulated in {:.1} s ({:.2}x real time per thread)",
        r.demos,
        r.kept,
        r.simulated_s,
        r.wall_s,
        r.real_time_factor_per_thread()
    );
    r
}

/// Every file under `dir` (relative path → bytes).
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, d: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        for e in std::fs::read_dir(d).expect("read dir") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.insert(
                    p.strip_prefix(root).expect("prefix").to_path_buf(),
                    std::fs::read(&p).expect("read"),
                );
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

#[test]
fn same_seed_same_bytes_any_thread_count_other_seed_other_data() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let (a, b, c) = (
        tmp.path().join("a"),
        tmp.path().join("b"),
        tmp.path().join("c"),
    );
    run(&a, 21, 1, true);
    run(&b, 21, 2, true);
    run(&c, 22, 2, false);
    let (sa, sb, sc) = (snapshot(&a), snapshot(&b), snapshot(&c));
    assert_eq!(
        sa.keys().collect::<Vec<_>>(),
        sb.keys().collect::<Vec<_>>(),
        "file lists differ"
    );
    for (k, v) in &sa {
        assert!(
            v == &sb[k],
            "{} differs between --jobs 1 and --jobs 2",
            k.display()
        );
    }
    let recordings = sa.keys().filter(|k| k.ends_with(RECORDING_FILE)).count();
    println!("{} files, {recordings} recordings", sa.len());
    assert_eq!(recordings, 3);
    assert!(
        !sc.keys().any(|k| k.ends_with(RECORDING_FILE)),
        "recording written without --record"
    );
    // Another seed: other participants and other arrays, in every demo.
    let (da, dc) = (
        dataset::load_dataset(&a).expect("load a"),
        dataset::load_dataset(&c).expect("load c"),
    );
    for (x, y) in da.demos.iter().zip(&dc.demos) {
        assert_ne!(x.pose, y.pose, "{}: same pose", x.id);
        assert_ne!(x.sensors, y.sensors, "{}: same sensors", x.id);
    }
    // The data is not trivial: the partner reached the robot in some demo.
    let touched = da
        .demos
        .iter()
        .filter(|d| d.sensors.iter().any(|&v| v >= sim::episode::CONTACT_RAW))
        .count();
    assert!(touched >= 1, "no demo touched the robot");
}

#[test]
fn recordings_hold_the_demo_frames_and_are_reused_on_resume() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path().join("d");
    run(&dir, 5, 2, true);
    let ds = dataset::load_dataset(&dir).expect("load");
    for d in &ds.demos {
        let rec =
            sim::record::Recording::read(&dataset::demo_dir(&dir, &d.id).join(RECORDING_FILE))
                .expect("recording");
        assert_eq!(rec.frames.len(), d.frames(), "{}: frame count", d.id);
        for (k, f) in rec.frames.iter().enumerate() {
            let row: Vec<u8> = d.sensors.row(k).iter().copied().collect();
            assert_eq!(f.sensors_raw, row, "{} frame {k}: sensors", d.id);
            let forces: Vec<f32> = d.operator.row(k).iter().map(|&x| x as f32).collect();
            assert_eq!(f.force_commands_raw, forces, "{} frame {k}: forces", d.id);
        }
    }
    // Resuming with --record reuses every demo (recordings present); deleting one
    // recording makes only that demo run again.
    let r = run(&dir, 5, 2, true);
    assert_eq!(r.reused, 3);
    std::fs::remove_file(dataset::demo_dir(&dir, &ds.demos[1].id).join(RECORDING_FILE))
        .expect("remove");
    let before = snapshot(&dir);
    let r = run(&dir, 5, 2, true);
    assert_eq!(r.reused, 2);
    let after = snapshot(&dir);
    assert_eq!(after.len(), before.len() + 1);
    for (k, v) in &before {
        assert!(v == &after[k], "{} changed on resume", k.display());
    }
}

#[test]
fn a_changed_keep_criterion_applies_to_reused_demos() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path().join("d");
    // The tiny protocol's 5 s limit cuts every demo short.
    let allow = KeepCriterion {
        drop_timed_out: false,
        min_peak_channel_raw: 0.0,
        min_both_arms_s: 0.0,
    };
    let builtin = robots::RobotModel::builtin().expect("model");
    let r = run_on(&builtin, &dir, 5, 2, false, &allow);
    assert_eq!(r.kept, 3, "the permissive criterion keeps every demo");
    let timed_out = |ds: &dataset::Dataset| -> Vec<bool> {
        ds.demos
            .iter()
            .map(|d| d.meta["summary"]["timed_out"].as_bool().expect("timed_out"))
            .collect()
    };
    let first = dataset::load_dataset(&dir).expect("load");
    assert!(
        timed_out(&first).iter().all(|&t| t),
        "every demo hits the 5 s limit"
    );
    // The same demos are reused, judged again by the default criterion (which drops
    // demos that ran to the limit), and meta.json agrees with the manifest
    // (`load_dataset` checks both).
    let r = run(&dir, 5, 2, false);
    assert_eq!((r.reused, r.kept), (3, 0));
    let second = dataset::load_dataset(&dir).expect("load after the re-judging");
    for (a, b) in first.demos.iter().zip(&second.demos) {
        assert!(!b.kept, "{}: {}", b.id, b.reason);
        assert!(
            b.reason.contains("time limit") || b.reason.contains("raw"),
            "{}",
            b.reason
        );
        assert_eq!(a.sensors, b.sensors, "{}: arrays unchanged", b.id);
        assert_eq!(a.joints, b.joints, "{}: arrays unchanged", b.id);
    }
}

/// Demos simulated with another robot description are not reused: editing a pad in
/// the sensor manifest (README, "the sensor layout") regenerates the dataset, and an
/// online run on the old data would say so.
#[test]
fn demos_of_another_robot_description_are_simulated_again() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path().join("d");
    let builtin = robots::RobotModel::builtin().expect("model");
    let moved = robots::model::BUILTIN_MANIFEST.replacen(
        "xyz = [0.078000000, 0.000000000, 0.205000000]",
        "xyz = [0.078000000, 0.000000000, 0.205100000]",
        1,
    );
    let edited = robots::RobotModel::from_strs(robots::model::BUILTIN_URDF, "u", &moved, "m")
        .expect("edited");
    let keep = KeepCriterion::default();
    let r = run_on(&builtin, &dir, 6, 2, false, &keep);
    assert_eq!((r.reused, r.demos), (0, 3));
    let recorded = |ds: &dataset::Dataset, robot: &robots::RobotModel| {
        for d in &ds.demos {
            assert_eq!(d.meta["robot_fingerprint"], robot.fingerprint(), "{}", d.id);
        }
    };
    let first = dataset::load_dataset(&dir).expect("load");
    recorded(&first, &builtin);
    assert_eq!(dataset::robot_mismatch(&first, &builtin), None);
    let w = dataset::robot_mismatch(&first, &edited).expect("the edited robot differs");
    assert!(w.starts_with("3 of the dataset's 3 demos"), "{w}");
    // Same seed and settings, edited robot: nothing reused.
    let r = run_on(&edited, &dir, 6, 2, false, &keep);
    assert_eq!(r.reused, 0);
    recorded(&dataset::load_dataset(&dir).expect("load"), &edited);
    // And with it again, all reused.
    assert_eq!(run_on(&edited, &dir, 6, 2, false, &keep).reused, 3);
}
