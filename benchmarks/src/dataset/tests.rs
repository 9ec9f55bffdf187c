//! Dataset round trip and every bad-input case the loader must reject.

use std::fs;
use std::path::Path;

use nalgebra::DMatrix;
use proptest::prelude::*;

use super::*;
use crate::io;

fn names(prefix: &str, n: usize) -> Vec<String> {
    (0..n).map(|i| format!("{prefix}{i}")).collect()
}

fn dofs() -> DofNames {
    DofNames {
        pose: pose_dof_names(),
        sensors: names("s", SENSOR_DOFS),
        joints: names("j", JOINT_DOFS),
        operator: names("op", OPERATOR_DOFS),
    }
}

fn record(id: &str, frames: usize, seed: u64) -> DemoRecord {
    let s = seed as f64;
    let mut pose = DMatrix::from_fn(frames, POSE_DOFS, |r, c| {
        100.0 + r as f64 * 3.0 + c as f64 + s
    });
    let mut conf = DMatrix::from_element(frames, POSE_CONF_DOFS, 0.9);
    // One missed keypoint, as OpenPose reports it.
    conf[(1, 3)] = 0.0;
    pose[(1, 6)] = 0.0;
    pose[(1, 7)] = 0.0;
    DemoRecord {
        id: id.into(),
        participant: format!("train-{}", seed % 4),
        behaviour: "hug_long".into(),
        kept: !seed.is_multiple_of(3),
        reason: "test".into(),
        pose,
        pose_conf: conf,
        sensors: DMatrix::from_fn(frames, SENSOR_DOFS, |r, c| {
            ((r * 7 + c + seed as usize) % 256) as u8
        }),
        joints: DMatrix::from_fn(frames, JOINT_DOFS, |r, c| 0.01 * (r + c) as f64 - 0.3),
        operator: DMatrix::from_fn(frames, OPERATOR_DOFS, |r, c| (r * c) as f64 * 1.5),
        meta: serde_json::json!({"seed": seed, "partner": {"stature_m": 1.7}, "events": {"contact_s": 1.25}}),
    }
}

fn dataset() -> Dataset {
    Dataset::new(
        7,
        "quick",
        dofs(),
        vec![
            record("d000", 5, 1),
            record("d001", 6, 2),
            record("d002", 4, 3),
        ],
    )
}

fn write_fresh() -> (tempfile::TempDir, Dataset) {
    let dir = tempfile::tempdir().unwrap();
    let ds = dataset();
    write_dataset(dir.path(), &ds).unwrap();
    (dir, ds)
}

/// A private copy of a dataset written once by [`write_dataset`] (its fsyncs are slow),
/// with the in-memory dataset it holds.
fn written() -> (tempfile::TempDir, Dataset) {
    (copy_of_template(), dataset())
}

fn load_err(dir: &Path) -> String {
    load_dataset(dir).unwrap_err().to_string()
}

fn edit_manifest(dir: &Path, f: impl FnOnce(&mut serde_json::Value)) {
    let p = dir.join(MANIFEST_FILE);
    let mut v: serde_json::Value = io::read_json(&p).unwrap();
    f(&mut v);
    io::write_json(&p, &v).unwrap();
}

fn demo_file(dir: &Path, id: &str, file: &str) -> std::path::PathBuf {
    demo_dir(dir, id).join(file)
}

#[test]
fn round_trip_is_exact() {
    let (dir, ds) = write_fresh();
    let back = load_dataset(dir.path()).unwrap();
    assert_eq!(back, ds);
    assert_eq!(back.kept().count(), 2);
}

#[test]
fn writing_is_byte_deterministic() {
    let (a, _) = write_fresh();
    let (b, _) = write_fresh();
    for f in FILES {
        assert_eq!(
            fs::read(a.path().join(f)).unwrap(),
            fs::read(b.path().join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn temporaries_left_by_a_killed_writer_are_ignored() {
    let (dir, ds) = written();
    let d = demo_dir(dir.path(), "d001");
    fs::write(d.join(".pose.npy.tmp.4242.3.17"), b"\x93NUMPY partial").unwrap();
    fs::write(
        dir.path().join(".manifest.json.tmp.4242.9.1"),
        b"{\"version\"",
    )
    .unwrap();
    assert_eq!(load_dataset(dir.path()).unwrap(), ds);
}

#[test]
fn manifest_has_documented_fields() {
    let (dir, _) = written();
    let v: serde_json::Value = io::read_json(&dir.path().join(MANIFEST_FILE)).unwrap();
    for key in ["version", "seed", "preset", "dofs", "demos"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let d0 = &v["demos"][0];
    for key in ["id", "participant", "behaviour", "frames", "kept", "reason"] {
        assert!(d0.get(key).is_some(), "missing demos[0].{key}");
    }
    assert_eq!(v["dofs"]["pose"][1], "neck_y");
    let meta: serde_json::Value = io::read_json(&demo_file(dir.path(), "d000", META_FILE)).unwrap();
    assert_eq!(meta["behaviour"], "hug_long");
    assert_eq!(meta["events"]["contact_s"], 1.25);
}

#[test]
fn missing_manifest_means_incomplete() {
    let (dir, _) = written();
    fs::remove_file(dir.path().join(MANIFEST_FILE)).unwrap();
    let err = load_err(dir.path());
    assert!(err.contains("manifest.json: manifest: missing"), "{err}");
}

#[test]
fn unknown_version_is_rejected() {
    let (dir, _) = written();
    edit_manifest(dir.path(), |v| v["version"] = 2.into());
    let err = load_err(dir.path());
    assert!(
        err.contains("manifest.json: version: unsupported version 2"),
        "{err}"
    );
}

#[test]
fn unknown_manifest_field_is_rejected() {
    let (dir, _) = written();
    edit_manifest(dir.path(), |v| v["colour"] = "red".into());
    let err = load_err(dir.path());
    assert!(
        err.contains("manifest.json: schema") && err.contains("colour"),
        "{err}"
    );
}

#[test]
fn wrong_dof_count_in_manifest_is_rejected() {
    let (dir, _) = written();
    edit_manifest(dir.path(), |v| {
        v["dofs"]["sensors"].as_array_mut().unwrap().pop();
    });
    let err = load_err(dir.path());
    assert!(
        err.contains("dofs.sensors: expected 61 names, found 60"),
        "{err}"
    );
}

#[test]
fn duplicate_dof_names_and_ids_are_rejected() {
    let (dir, _) = written();
    edit_manifest(dir.path(), |v| v["dofs"]["joints"][3] = "j0".into());
    assert!(load_err(dir.path()).contains("dofs.joints[3]: duplicate name"));
    let (dir, _) = written();
    edit_manifest(dir.path(), |v| v["demos"][2]["id"] = "d000".into());
    assert!(load_err(dir.path()).contains("demos[2].id: duplicate id"));
}

#[test]
fn missing_array_names_the_file() {
    let (dir, _) = written();
    fs::remove_file(demo_file(dir.path(), "d001", JOINTS_FILE)).unwrap();
    let err = load_err(dir.path());
    assert!(err.contains("d001/joints.npy: cannot read"), "{err}");
}

#[test]
fn truncated_array_names_the_file() {
    let (dir, _) = written();
    let p = demo_file(dir.path(), "d002", SENSORS_FILE);
    let bytes = fs::read(&p).unwrap();
    fs::write(&p, &bytes[..bytes.len() - 10]).unwrap();
    let err = load_err(dir.path());
    assert!(err.contains("d002/sensors.npy: data: truncated"), "{err}");
}

#[test]
fn wrong_dof_count_in_array_is_rejected() {
    let (dir, _) = written();
    io::write_npy_u8(
        &demo_file(dir.path(), "d000", SENSORS_FILE),
        &DMatrix::zeros(5, 60),
    )
    .unwrap();
    let err = load_err(dir.path());
    assert!(
        err.contains("d000/sensors.npy: columns: expected 61 DoFs, found 60"),
        "{err}"
    );
}

#[test]
fn nan_in_pose_or_joints_is_rejected() {
    let (dir, ds) = written();
    let mut pose = ds.demos[0].pose.clone();
    pose[(2, 5)] = f64::NAN;
    io::write_npy_f64(&demo_file(dir.path(), "d000", POSE_FILE), &pose).unwrap();
    let err = load_err(dir.path());
    assert!(err.contains("d000/pose.npy: row 2, column 5: NaN"), "{err}");

    let (dir, ds) = written();
    let mut joints = ds.demos[1].joints.clone();
    joints[(0, 0)] = f64::INFINITY;
    io::write_npy_f64(&demo_file(dir.path(), "d001", JOINTS_FILE), &joints).unwrap();
    let err = load_err(dir.path());
    assert!(
        err.contains("d001/joints.npy: row 0, column 0: inf"),
        "{err}"
    );
}

#[test]
fn frames_mismatch_between_arrays_is_rejected() {
    let (dir, ds) = written();
    let op = ds.demos[1].operator.rows(0, 5).into_owned();
    io::write_npy_f64(&demo_file(dir.path(), "d001", OPERATOR_FILE), &op).unwrap();
    let err = load_err(dir.path());
    assert!(
        err.contains("d001/operator.npy: rows: 5 frames, but the demo has 6"),
        "{err}"
    );
}

#[test]
fn frames_mismatch_with_manifest_is_rejected() {
    let (dir, _) = written();
    edit_manifest(dir.path(), |v| v["demos"][1]["frames"] = 7.into());
    let err = load_err(dir.path());
    assert!(err.contains("demos[1].frames: 7 but"), "{err}");
}

#[test]
fn zero_and_one_frame_demos_are_rejected() {
    for frames in [0, 1] {
        let dir = tempfile::tempdir().unwrap();
        let ds = Dataset::new(1, "quick", dofs(), vec![record("d000", 3, 1)]);
        write_dataset(dir.path(), &ds).unwrap();
        let short = record("d000", 3, 1);
        let cut = |m: &DMatrix<f64>| m.rows(0, frames).into_owned();
        let d = demo_dir(dir.path(), "d000");
        io::write_npy_f64(&d.join(POSE_FILE), &cut(&short.pose)).unwrap();
        io::write_npy_f64(&d.join(POSE_CONF_FILE), &cut(&short.pose_conf)).unwrap();
        io::write_npy_u8(
            &d.join(SENSORS_FILE),
            &short.sensors.rows(0, frames).into_owned(),
        )
        .unwrap();
        io::write_npy_f64(&d.join(JOINTS_FILE), &cut(&short.joints)).unwrap();
        io::write_npy_f64(&d.join(OPERATOR_FILE), &cut(&short.operator)).unwrap();
        let err = load_err(dir.path());
        assert!(
            err.contains("d000/pose.npy: rows") && err.contains("at least 2"),
            "{err}"
        );
        edit_manifest(dir.path(), |v| v["demos"][0]["frames"] = frames.into());
        let err = load_err(dir.path());
        assert!(
            err.contains("demos[0].frames") && err.contains("at least 2"),
            "{err}"
        );
    }
}

#[test]
fn meta_disagreeing_with_manifest_is_rejected() {
    let (dir, _) = written();
    edit_manifest(dir.path(), |v| v["demos"][0]["kept"] = true.into());
    edit_manifest(dir.path(), |v| v["demos"][1]["kept"] = false.into());
    let err = load_err(dir.path());
    assert!(
        err.contains("d001/meta.json: kept: true but manifest.json demos[1] says false"),
        "{err}"
    );
}

#[test]
fn meta_missing_key_or_wrong_id_is_rejected() {
    let (dir, _) = written();
    let p = demo_file(dir.path(), "d000", META_FILE);
    let mut meta: serde_json::Value = io::read_json(&p).unwrap();
    meta.as_object_mut().unwrap().remove("reason");
    io::write_json(&p, &meta).unwrap();
    assert!(load_err(dir.path()).contains("d000/meta.json: reason: missing"));
    meta["reason"] = "x".into();
    meta["id"] = "d009".into();
    io::write_json(&p, &meta).unwrap();
    assert!(
        load_err(dir.path()).contains("d000/meta.json: id: \"d009\" but the directory is \"d000\"")
    );
}

#[test]
fn pose_confidence_rules_are_enforced() {
    let (dir, ds) = written();
    let mut conf = ds.demos[0].pose_conf.clone();
    conf[(0, 2)] = 1.5;
    io::write_npy_f64(&demo_file(dir.path(), "d000", POSE_CONF_FILE), &conf).unwrap();
    assert!(
        load_err(dir.path())
            .contains("pose_conf.npy: row 0, column 2: confidence 1.5 outside [0, 1]")
    );

    let mut bad = record("d000", 5, 1);
    bad.pose_conf[(3, 0)] = 0.0; // neck missing but pixel left non-zero
    let err = write_demo(dir.path(), &bad).unwrap_err().to_string();
    assert!(
        err.contains("pose.npy: row 3, keypoint neck: confidence 0"),
        "{err}"
    );
}

#[test]
fn invalid_records_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let mut ds = dataset();
    ds.demos[2].joints[(1, 1)] = f64::NAN;
    let err = write_dataset(dir.path(), &ds).unwrap_err().to_string();
    assert!(err.contains("d002/joints.npy: row 1, column 1"), "{err}");
    assert!(!dir.path().join(DEMOS_DIR).exists());

    let mut ds = dataset();
    ds.demos[0].meta = serde_json::json!({"kept": true});
    assert!(
        write_dataset(dir.path(), &ds)
            .unwrap_err()
            .to_string()
            .contains("kept: reserved key")
    );
    let mut ds = dataset();
    ds.demos[0].id = "../escape".into();
    assert!(
        write_dataset(dir.path(), &ds)
            .unwrap_err()
            .to_string()
            .contains("contains '/'")
    );
}

#[test]
fn interrupted_rewrite_never_leaves_a_complete_looking_dataset() {
    let (dir, _) = write_fresh();
    // A second run whose third demo cannot be written (its directory is blocked).
    let mut ds2 = dataset();
    ds2.manifest.seed = 8;
    fs::remove_dir_all(demo_dir(dir.path(), "d002")).unwrap();
    fs::write(demo_dir(dir.path(), "d002"), b"blocker").unwrap();
    assert!(write_dataset(dir.path(), &ds2).is_err());
    let err = load_err(dir.path());
    assert!(err.contains("manifest: missing"), "{err}");
    // The demos that were written are complete and reusable on resume.
    assert_eq!(load_demo(dir.path(), "d001").unwrap(), ds2.demos[1]);
    assert_eq!(
        reusable_demo(dir.path(), "d001", &ds2.demos[1].meta).as_ref(),
        Some(&ds2.demos[1])
    );
    assert!(reusable_demo(dir.path(), "d001", &serde_json::json!({"seed": 99})).is_none());
    assert!(load_demo(dir.path(), "d002").is_err());
    assert!(reusable_demo(dir.path(), "d002", &ds2.demos[2].meta).is_none());
}

/// Files of a written dataset, relative to its root.
const FILES: [&str; 7] = [
    "manifest.json",
    "demos/d000/pose.npy",
    "demos/d000/pose_conf.npy",
    "demos/d000/sensors.npy",
    "demos/d001/joints.npy",
    "demos/d001/operator.npy",
    "demos/d002/meta.json",
];

/// One written dataset shared by the property cases (fsync-heavy writes done once).
fn copy_of_template() -> tempfile::TempDir {
    static TEMPLATE: std::sync::OnceLock<tempfile::TempDir> = std::sync::OnceLock::new();
    let template = TEMPLATE.get_or_init(|| write_fresh().0);
    let dir = tempfile::tempdir().unwrap();
    copy_tree(template.path(), dir.path());
    dir
}

fn copy_tree(from: &Path, to: &Path) {
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let dst = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            fs::create_dir_all(&dst).unwrap();
            copy_tree(&e.path(), &dst);
        } else {
            fs::copy(e.path(), &dst).unwrap();
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Truncating or corrupting any file yields Ok or a clean error, never a panic; an
    /// error always names a file inside the dataset.
    #[test]
    fn mutated_datasets_never_panic(
        which in 0..FILES.len(),
        cut in proptest::option::of(0usize..4000),
        flips in proptest::collection::vec((0usize..4000, any::<u8>()), 0..6),
    ) {
        let dir = copy_of_template();
        let p = dir.path().join(FILES[which]);
        let mut bytes = fs::read(&p).unwrap();
        for (at, v) in flips {
            if !bytes.is_empty() {
                let i = at % bytes.len();
                bytes[i] = v;
            }
        }
        if let Some(c) = cut {
            bytes.truncate(c.min(bytes.len()));
        }
        fs::write(&p, &bytes).unwrap();
        if let Err(e) = load_dataset(dir.path()) {
            let msg = e.to_string();
            prop_assert!(msg.contains(&dir.path().display().to_string()), "{}", msg);
        }
    }
}
