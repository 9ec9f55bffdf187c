//! Bad URDFs and manifests give errors naming the file and the element, never panics.

use proptest::prelude::*;
use robots::model::{BUILTIN_MANIFEST, BUILTIN_URDF};
use robots::{Error, RobotModel};

fn load(urdf: &str, manifest: &str) -> Result<RobotModel, Error> {
    RobotModel::from_strs(urdf, "bad.urdf", manifest, "bad.toml")
}

fn invalid(r: Result<RobotModel, Error>) -> (String, String, String) {
    match r {
        Err(Error::Invalid {
            file,
            element,
            reason,
        }) => (file, element, reason),
        Err(e) => panic!("unexpected error kind {e}"),
        Ok(_) => panic!("bad input accepted"),
    }
}

#[test]
fn missing_joint_parent() {
    let urdf = BUILTIN_URDF.replacen("<parent link=\"left_link2\"/>", "", 1);
    let (file, element, reason) = invalid(load(&urdf, BUILTIN_MANIFEST));
    assert_eq!(file, "bad.urdf");
    assert!(
        reason.contains("parent") || element.contains("parent"),
        "{element}: {reason}"
    );
}

#[test]
fn joint_parent_naming_unknown_link() {
    let urdf = BUILTIN_URDF.replacen(
        "<parent link=\"left_link2\"/>",
        "<parent link=\"left_link9\"/>",
        1,
    );
    let (file, element, reason) = invalid(load(&urdf, BUILTIN_MANIFEST));
    assert_eq!(file, "bad.urdf");
    assert_eq!(element, "joint `left_joint3` parent");
    assert!(reason.contains("left_link9"), "{reason}");
}

#[test]
fn manifest_with_60_sensors() {
    let cut = BUILTIN_MANIFEST.rfind("[[sensor]]").unwrap();
    let manifest = &BUILTIN_MANIFEST[..cut];
    let (file, element, reason) = invalid(load(BUILTIN_URDF, manifest));
    assert_eq!(file, "bad.toml");
    assert_eq!(element, "sensor");
    assert!(reason.contains("60"), "{reason}");
    // Declaring 60 as well is still wrong: the robot has 61.
    let manifest = manifest.replacen("count = 61", "count = 60", 1);
    let (_, element, _) = invalid(load(BUILTIN_URDF, &manifest));
    assert_eq!(element, "count");
}

#[test]
fn sensor_on_unknown_link() {
    let manifest = BUILTIN_MANIFEST.replacen("link = \"left_link5\"", "link = \"left_link42\"", 1);
    let (file, element, reason) = invalid(load(BUILTIN_URDF, &manifest));
    assert_eq!(file, "bad.toml");
    assert_eq!(element, "sensor `left_forearm_distal_0` (#4) link");
    assert!(reason.contains("left_link42"));
}

#[test]
fn duplicate_sensor_name_and_empty_group() {
    let manifest = BUILTIN_MANIFEST.replacen("name = \"left_hand_1\"", "name = \"left_hand_0\"", 1);
    let (_, element, reason) = invalid(load(BUILTIN_URDF, &manifest));
    assert!(
        element.starts_with("sensor `left_hand_0`") && reason.contains("duplicate"),
        "{element}: {reason}"
    );
    let manifest = BUILTIN_MANIFEST.replace("group = \"back_right\"", "group = \"back_centre\"");
    let (_, element, _) = invalid(load(BUILTIN_URDF, &manifest));
    assert_eq!(element, "group `back_right`");
}

#[test]
fn nan_in_origins() {
    let urdf = BUILTIN_URDF.replacen(
        "xyz=\"0.000000000 -0.316000000 0.000000000\"",
        "xyz=\"0 NaN 0\"",
        1,
    );
    assert_ne!(urdf, BUILTIN_URDF);
    let (file, element, reason) = invalid(load(&urdf, BUILTIN_MANIFEST));
    assert_eq!(file, "bad.urdf");
    assert_eq!(element, "joint `left_joint3` origin");
    assert!(reason.contains("not finite"));

    let at = BUILTIN_MANIFEST.find("xyz = [").unwrap() + "xyz = [".len();
    let manifest = format!(
        "{}nan, {}",
        &BUILTIN_MANIFEST[..at],
        &BUILTIN_MANIFEST[at..]
    );
    let manifest = manifest.replacen("nan, 0.", "nan, ", 1);
    let r = load(BUILTIN_URDF, &manifest);
    assert!(r.is_err());
    let manifest = BUILTIN_MANIFEST
        .replacen("rpy = [", "rpy = [inf, ", 1)
        .replacen("[inf, 1.570796327, ", "[inf, ", 1);
    let (_, element, _) = invalid(load(BUILTIN_URDF, &manifest));
    assert!(
        element.starts_with("sensor `left_hand_0`") && element.ends_with("rpy"),
        "{element}"
    );
}

#[test]
fn truncated_files() {
    let (file, _, _) = invalid(load(
        &BUILTIN_URDF[..BUILTIN_URDF.len() / 2],
        BUILTIN_MANIFEST,
    ));
    assert_eq!(file, "bad.urdf");
    let (file, _, _) = invalid(load(
        BUILTIN_URDF,
        &BUILTIN_MANIFEST[..BUILTIN_MANIFEST.len() / 2],
    ));
    assert_eq!(file, "bad.toml");
    let (file, _, _) = invalid(load("", BUILTIN_MANIFEST));
    assert_eq!(file, "bad.urdf");
}

#[test]
fn missing_file_is_io_error_naming_path() {
    let r = RobotModel::load(
        std::path::Path::new("/nonexistent/hugbot.urdf"),
        std::path::Path::new("x.toml"),
    );
    match r {
        Err(e @ Error::Io { .. }) => assert!(e.to_string().contains("/nonexistent/hugbot.urdf")),
        other => panic!("{other:?}"),
    }
}

fn mutate(text: &str, ops: &[(usize, usize, u8)]) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for &(pos, len, b) in ops {
        if bytes.is_empty() {
            break;
        }
        let p = pos % bytes.len();
        match b % 3 {
            0 => {
                let end = (p + len % 64).min(bytes.len());
                bytes.drain(p..end);
            }
            1 => bytes[p] = b"0123456789-.e <>/=\"naNxyz"[(b as usize / 3) % 25],
            _ => bytes.truncate(p),
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn mutated_urdf_never_panics(ops in proptest::collection::vec((any::<usize>(), any::<usize>(), any::<u8>()), 1..4)) {
        let _ = load(&mutate(BUILTIN_URDF, &ops), BUILTIN_MANIFEST);
    }

    #[test]
    fn mutated_manifest_never_panics(ops in proptest::collection::vec((any::<usize>(), any::<usize>(), any::<u8>()), 1..4)) {
        let _ = load(BUILTIN_URDF, &mutate(BUILTIN_MANIFEST, &ops));
    }
}
