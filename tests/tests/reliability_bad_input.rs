//! Bad input through the public loaders and the CLI: every case gives one error naming
//! the file and the field, never a panic, and nothing is (half-)written. The library
//! level of most cases is tested next to the loaders (robots/tests/bad_input.rs,
//! sim/tests/partner_spec.rs, benchmarks/src/dataset/tests.rs, bip/tests/variants_io.rs,
//! benchmarks/src/sweep/tests.rs); these tests check what a user of `hugbench` sees.

mod reliability_common;

use std::path::Path;

use proptest::prelude::*;
use reliability_common::*;
use robots::RobotModel;
use robots::model::{BUILTIN_MANIFEST, BUILTIN_URDF};

// ---------------------------------------------------------------- robot files

#[test]
fn truncated_urdf_and_manifest_files_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let (urdf, manifest) = (
        dir.path().join("hugbot.urdf"),
        dir.path().join("sensors.toml"),
    );
    std::fs::write(&manifest, BUILTIN_MANIFEST).unwrap();
    // Truncated anywhere (including mid-tag and empty): an error naming the URDF.
    for cut in (0..BUILTIN_URDF.len()).step_by(BUILTIN_URDF.len() / 37) {
        std::fs::write(&urdf, &BUILTIN_URDF.as_bytes()[..cut]).unwrap();
        let e = RobotModel::load(&urdf, &manifest)
            .expect_err("truncated URDF accepted")
            .to_string();
        assert!(e.contains("hugbot.urdf"), "cut {cut}: {e}");
    }
    std::fs::write(&urdf, BUILTIN_URDF).unwrap();
    for cut in (0..BUILTIN_MANIFEST.len()).step_by(BUILTIN_MANIFEST.len() / 37) {
        std::fs::write(&manifest, &BUILTIN_MANIFEST.as_bytes()[..cut]).unwrap();
        let e = RobotModel::load(&urdf, &manifest)
            .expect_err("truncated manifest accepted")
            .to_string();
        assert!(e.contains("sensors.toml"), "cut {cut}: {e}");
    }
    // Not UTF-8 at all.
    std::fs::write(&urdf, [0xff, 0xfe, 0x00, 0x3c]).unwrap();
    std::fs::write(&manifest, BUILTIN_MANIFEST).unwrap();
    let e = RobotModel::load(&urdf, &manifest)
        .expect_err("binary URDF")
        .to_string();
    assert!(e.contains("hugbot.urdf"), "{e}");
}

#[test]
fn manifest_errors_name_the_field() {
    let load = |m: &str| {
        RobotModel::from_strs(BUILTIN_URDF, "r.urdf", m, "m.toml")
            .expect_err("bad manifest")
            .to_string()
    };
    // Wrong declared count.
    let e = load(&BUILTIN_MANIFEST.replacen("count = 61", "count = 62", 1));
    assert!(e.contains("m.toml") && e.contains("count"), "{e}");
    // Unknown key in a sensor entry.
    let e = load(&BUILTIN_MANIFEST.replacen(
        "link = \"left_link5\"",
        "link = \"left_link5\"\ncolour = 3",
        1,
    ));
    assert!(e.contains("m.toml") && e.contains("colour"), "{e}");
    // A sensor with an empty link name.
    let e = load(&BUILTIN_MANIFEST.replacen("link = \"left_link5\"", "link = \"\"", 1));
    assert!(e.contains("m.toml") && e.contains("link"), "{e}");
    println!("{e}");
}

// ---------------------------------------------------------------- partner files

fn partner_file(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> std::path::PathBuf {
    let specs = sim::partner::sample_population(3, 5).unwrap();
    let text = edit(sim::partner::spec::partners_to_toml(&specs).unwrap());
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Replaces the value of `key` in the first `[[partner]]` entry.
fn set_first(text: String, key: &str, value: &str) -> String {
    let at = text
        .find(&format!("\n{key} = "))
        .unwrap_or_else(|| panic!("{key} not in partner file"))
        + 1;
    let end = at + text[at..].find('\n').unwrap();
    format!("{}{key} = {value}{}", &text[..at], &text[end..])
}

/// An edit of a partner file's text.
type Edit = Box<dyn Fn(String) -> String>;

#[test]
fn generate_with_a_bad_partner_file_names_file_and_field_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("data");
    let cases: [(&str, Edit, &str); 7] = [
        (
            "nan.toml",
            Box::new(|t| set_first(t, "stature_m", "nan")),
            "body.stature_m",
        ),
        (
            "tiny.toml",
            Box::new(|t| set_first(t, "stature_m", "0.3")),
            "body.stature_m",
        ),
        (
            "giant.toml",
            Box::new(|t| set_first(t, "stature_m", "3.0")),
            "body.stature_m",
        ),
        (
            "negative.toml",
            Box::new(|t| set_first(t, "weight_kg", "-70.0")),
            "body.weight_kg",
        ),
        (
            "inf.toml",
            Box::new(|t| set_first(t, "walk_speed_m_s", "inf")),
            "habits.walk_speed_m_s",
        ),
        (
            "typo.toml",
            Box::new(|t| t.replacen("chest_press_n", "chest_pres_n", 1)),
            "chest_pres_n",
        ),
        (
            "string.toml",
            Box::new(|t| set_first(t, "stature_m", "\"tall\"")),
            "partner[0]",
        ),
    ];
    for (name, edit, field) in cases {
        let p = partner_file(dir.path(), name, edit);
        let line = cli_err(&[
            "generate",
            "--out",
            &s(&out),
            "--partners",
            &s(&p),
            "--quiet",
        ]);
        assert!(line.starts_with("hugbench generate: "), "{line}");
        assert!(
            line.contains(name) && line.contains(field),
            "{name}: {line}"
        );
        assert!(
            line.contains("partner[0]"),
            "{name}: the entry is not named: {line}"
        );
        assert_nothing_written(&out);
    }
    // Empty file, and a file that is not TOML.
    for (name, text) in [("empty.toml", ""), ("garbage.toml", "[[partner]\nname=")] {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        let line = cli_err(&["generate", "--out", &s(&out), "--partners", &s(&p)]);
        assert!(line.contains(name), "{line}");
        assert_nothing_written(&out);
    }
}

// ---------------------------------------------------------------- datasets

/// A valid synthetic dataset of `n` demos, written once per call.
fn dataset(dir: &Path, n: usize) -> std::path::PathBuf {
    let d = dir.join("data");
    synthetic_dataset(&d, 3, n);
    d
}

fn first_demo(data: &Path) -> std::path::PathBuf {
    let m = benchmarks::dataset::load_manifest(data).unwrap();
    benchmarks::dataset::demo_dir(data, &m.demos[0].id)
}

/// `table1` and `online` on a broken dataset: one line naming `want` (file and field),
/// and neither output directory is created.
fn both_commands_refuse(data: &Path, want: &[&str]) {
    let out = data.with_file_name("out");
    for cmd in ["table1", "online"] {
        let line = cli_err(
            &[
                cmd,
                "--data",
                &s(data),
                "--out",
                &s(&out),
                "--folds",
                "3",
                "--quiet",
            ][..if cmd == "table1" { 8 } else { 5 }],
        );
        assert!(line.starts_with(&format!("hugbench {cmd}: ")), "{line}");
        for w in want {
            assert!(line.contains(w), "{cmd}: `{w}` missing from: {line}");
        }
        assert_nothing_written(&out);
    }
}

#[test]
fn dataset_with_a_missing_array() {
    let dir = tempfile::tempdir().unwrap();
    let data = dataset(dir.path(), 6);
    let demo = first_demo(&data);
    std::fs::remove_file(demo.join("sensors.npy")).unwrap();
    both_commands_refuse(&data, &["sensors.npy", "cannot read"]);
}

#[test]
fn dataset_with_a_truncated_array() {
    let dir = tempfile::tempdir().unwrap();
    let data = dataset(dir.path(), 6);
    let p = first_demo(&data).join("joints.npy");
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
    both_commands_refuse(&data, &["joints.npy", "truncated"]);
}

#[test]
fn dataset_with_the_wrong_dof_count() {
    let dir = tempfile::tempdir().unwrap();
    let data = dataset(dir.path(), 6);
    let p = first_demo(&data).join("pose.npy");
    let m = benchmarks::io::read_npy_f64(&p).unwrap();
    benchmarks::io::write_npy_f64(&p, &m.columns(0, m.ncols() - 1).into_owned()).unwrap();
    both_commands_refuse(
        &data,
        &["pose.npy", "columns", "expected 16 DoFs, found 15"],
    );
}

#[test]
fn dataset_with_nan_values() {
    let dir = tempfile::tempdir().unwrap();
    let data = dataset(dir.path(), 6);
    let p = first_demo(&data).join("operator.npy");
    let mut m = benchmarks::io::read_npy_f64(&p).unwrap();
    m[(3, 2)] = f64::NAN;
    benchmarks::io::write_npy_f64(&p, &m).unwrap();
    both_commands_refuse(&data, &["operator.npy", "row 3, column 2", "NaN"]);
}

#[test]
fn dataset_with_a_one_frame_demo() {
    let dir = tempfile::tempdir().unwrap();
    let data = dataset(dir.path(), 6);
    let demo = first_demo(&data);
    for f in ["pose.npy", "pose_conf.npy", "joints.npy", "operator.npy"] {
        let m = benchmarks::io::read_npy_f64(&demo.join(f)).unwrap();
        benchmarks::io::write_npy_f64(&demo.join(f), &m.rows(0, 1).into_owned()).unwrap();
    }
    let m = benchmarks::io::read_npy_u8(&demo.join("sensors.npy")).unwrap();
    benchmarks::io::write_npy_u8(&demo.join("sensors.npy"), &m.rows(0, 1).into_owned()).unwrap();
    both_commands_refuse(&data, &["pose.npy", "rows", "at least 2"]);
}

#[test]
fn dataset_with_a_broken_manifest() {
    let dir = tempfile::tempdir().unwrap();
    let data = dataset(dir.path(), 6);
    let p = data.join("manifest.json");
    let text = std::fs::read_to_string(&p).unwrap();
    std::fs::write(&p, &text[..text.len() / 3]).unwrap();
    both_commands_refuse(&data, &["manifest.json"]);
    std::fs::write(&p, text.replacen("\"version\": 1", "\"version\": 7", 1)).unwrap();
    both_commands_refuse(&data, &["manifest.json", "version"]);
}

#[test]
fn fewer_demos_than_folds_is_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let data = dataset(dir.path(), 4);
    let out = dir.path().join("out");
    let line = cli_err(&[
        "table1",
        "--data",
        &s(&data),
        "--out",
        &s(&out),
        "--folds",
        "10",
    ]);
    assert!(
        line.contains("--folds") && line.contains("10 folds"),
        "{line}"
    );
    assert_nothing_written(&out);
    let line = cli_err(&[
        "sweep",
        "--param",
        "look_ahead=0,0.1",
        "--data",
        &s(&data),
        "--out",
        &s(&out),
        "--folds",
        "10",
    ]);
    assert!(line.contains("--folds"), "{line}");
}

// ---------------------------------------------------------------- model files

#[test]
fn model_file_of_another_version_or_dof_layout_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let data = dataset(dir.path(), 6);
    let ds = benchmarks::dataset::load_dataset(&data).unwrap();
    let trained =
        benchmarks::online::train(&ds, bip::Variant::GroupOls, &bip::BipConfig::default(), 1)
            .unwrap();
    let good = trained.model.to_json().unwrap();
    let out = dir.path().join("out");
    let partners = dir.path().join("partners.toml");
    sim::partner::write_partners(&partners, &sim::partner::sample_population(2, 1).unwrap())
        .unwrap();
    let model_err = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        let line = cli_err(&[
            "online",
            "--data",
            &s(&data),
            "--out",
            &s(&out),
            "--model",
            &s(&p),
            "--partners",
            &s(&partners),
            "--quiet",
        ]);
        assert!(line.contains(name) && line.contains("model"), "{line}");
        assert_nothing_written(&out);
        line
    };
    let line = model_err(
        "v99.json",
        &good.replacen("\"format_version\":1", "\"format_version\":99", 1),
    );
    assert!(line.contains("format_version 99"), "{line}");
    // A model of another robot / dataset layout: one raw DoF renamed.
    let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
    let name = &mut v["raw_layout"]["names"][20];
    *name = format!("other_{}", name.as_str().unwrap()).into();
    let line = model_err("layout.json", &v.to_string());
    assert!(line.contains("DoF 20") && line.contains("other_"), "{line}");
    // A model with fewer DoFs (trained on a 3-DoF toy layout).
    let layout = bip::DofLayout::new(
        vec!["a".into(), "b".into(), "c".into()],
        vec![
            bip::DofKind::Pose,
            bip::DofKind::InputForce,
            bip::DofKind::Joint,
        ],
    )
    .unwrap();
    let demos = (0..3)
        .map(|k| {
            nalgebra::DMatrix::from_fn(20 + k, 3, |i, c| {
                (i as f64 * 0.2 + c as f64 + k as f64).sin()
            })
        })
        .collect();
    let toy = bip::BipConfig {
        basis_count: 3,
        ..Default::default()
    }
    .fit(&bip::Dataset::new(layout, demos).unwrap())
    .unwrap();
    let line = model_err("toy.json", &toy.to_json().unwrap());
    assert!(line.to_lowercase().contains("dof"), "{line}");
    let line = model_err("cut.json", &good[..good.len() / 2]);
    println!("{line}");
    model_err("empty.json", "");
}

// ---------------------------------------------------------------- sweep and config

#[test]
fn sweep_parameters_that_do_not_exist_or_have_invalid_values() {
    let dir = tempfile::tempdir().unwrap();
    let data = dataset(dir.path(), 6);
    let out = dir.path().join("sweep");
    for (param, want) in [
        ("ensemble=10", "unknown parameter \"ensemble\""),
        ("look_ahead=nan", "not finite"),
        ("look_ahead=0.1,abc", "\"abc\" is not a number"),
        ("basis_count=1000", "outside [2, 100]"),
        ("look_ahead=", "empty value"),
        ("look_ahead", "expected NAME=v1,v2"),
    ] {
        let line = cli_err(&[
            "sweep",
            "--param",
            param,
            "--data",
            &s(&data),
            "--out",
            &s(&out),
            "--folds",
            "3",
        ]);
        assert!(
            line.starts_with("hugbench sweep: ") && line.contains(want),
            "{param}: {line}"
        );
        assert!(line.contains("--param"), "the flag is not named: {line}");
        assert_nothing_written(&out);
    }
}

#[test]
fn config_files_with_unknown_keys_or_invalid_values() {
    let dir = tempfile::tempdir().unwrap();
    let data = dataset(dir.path(), 6);
    let out = dir.path().join("out");
    for (name, text, want) in [
        ("unknown.toml", "[table1]\nfold = 3\n", "fold"),
        (
            "nan.toml",
            "[table1]\nfolds = 3\nsensor_noise_raw = nan\n",
            "sensor_noise_raw",
        ),
        (
            "lookahead.toml",
            "[table1]\nfolds = 3\nlook_aheads = [0.0, -0.5]\n",
            "look_aheads",
        ),
        (
            "bip.toml",
            "[table1]\nfolds = 3\n[table1.bip]\nbasis_count = 0\n",
            "basis_count",
        ),
        ("type.toml", "[table1]\nfolds = \"three\"\n", "folds"),
    ] {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        let line = cli_err(&[
            "--config",
            &s(&p),
            "table1",
            "--data",
            &s(&data),
            "--out",
            &s(&out),
        ]);
        assert!(line.contains(want), "{name}: {line}");
        assert!(
            line.contains(name) && line.contains("table1"),
            "{name}: file or section not named: {line}"
        );
        assert_nothing_written(&out);
    }
    for (name, text, want) in [
        (
            "online_unknown.toml",
            "[online]\nvariantt = \"all\"\n",
            "variantt",
        ),
        (
            "online_lookahead.toml",
            "[online]\nlookahead = 2.0\n",
            "lookahead",
        ),
        (
            "online_variant.toml",
            "[online]\nvariant = \"best\"\n",
            "best",
        ),
        (
            "online_cap.toml",
            "[online.criteria]\nsafety_cap_raw = nan\n",
            "safety_cap_raw",
        ),
        ("online_repeats.toml", "[online]\nrepeats = 0\n", "repeats"),
        (
            "online_damping.toml",
            "[online]\nkd_per_torque = -1.0\n",
            "kd_per_torque",
        ),
    ] {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        let line = cli_err(&[
            "--config",
            &s(&p),
            "online",
            "--data",
            &s(&data),
            "--out",
            &s(&out),
        ]);
        assert!(line.contains(want), "{name}: {line}");
        assert!(line.contains(name), "{name}: file not named: {line}");
        assert_nothing_written(&out);
    }
}

// ---------------------------------------------------------------- properties

fn mutate(text: &str, ops: &[(usize, u8, u8)]) -> Vec<u8> {
    let mut b = text.as_bytes().to_vec();
    for &(pos, byte, op) in ops {
        if b.is_empty() {
            break;
        }
        let p = pos % b.len();
        match op % 4 {
            0 => b.truncate(p),
            1 => b[p] = byte,
            2 => b.insert(p, byte),
            _ => {
                b.remove(p);
            }
        }
    }
    b
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Damaged partner files never panic; an error names the file.
    #[test]
    fn damaged_partner_files_never_panic(ops in proptest::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..5)) {
        let specs = sim::partner::sample_population(2, 9).unwrap();
        let text = sim::partner::spec::partners_to_toml(&specs).unwrap();
        let bytes = mutate(&text, &ops);
        let text = String::from_utf8_lossy(&bytes);
        if let Err(e) = sim::partner::spec::parse_partners(&text, Path::new("p.toml")) {
            prop_assert!(e.to_string().contains("p.toml"), "{}", e);
        }
    }

    /// Valid partner lists round-trip exactly through the file format.
    #[test]
    fn sampled_partner_lists_round_trip(n in 1usize..6, seed in any::<u64>()) {
        let specs = sim::partner::sample_population(n, seed).unwrap();
        let text = sim::partner::spec::partners_to_toml(&specs).unwrap();
        let back = sim::partner::spec::parse_partners(&text, Path::new("p.toml")).unwrap();
        prop_assert_eq!(back, specs);
    }

    /// Damaged config sections never panic: they parse-and-validate or give an error.
    #[test]
    fn damaged_config_sections_never_panic(ops in proptest::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..5)) {
        let table1 = toml::to_string(&benchmarks::offline::Table1Config::default()).unwrap();
        let online = toml::to_string(&benchmarks::online::OnlineConfig::default()).unwrap();
        let t = String::from_utf8_lossy(&mutate(&table1, &ops)).into_owned();
        if let Ok(c) = toml::from_str::<benchmarks::offline::Table1Config>(&t) {
            let _ = c.validate();
        }
        let t = String::from_utf8_lossy(&mutate(&online, &ops)).into_owned();
        if let Ok(c) = toml::from_str::<benchmarks::online::OnlineConfig>(&t) {
            let _ = c.validate();
        }
    }

    /// Valid configs round-trip through TOML exactly.
    #[test]
    fn valid_configs_round_trip(folds in 2usize..20, noise in 0.0f64..5.0, la in proptest::collection::btree_set(0u32..50, 1..4), basis in 3usize..30) {
        let look_aheads = la.iter().map(|&k| f64::from(k) / 100.0).collect();
        let mut c = benchmarks::offline::Table1Config { folds, sensor_noise_raw: noise, look_aheads, ..Default::default() };
        c.bip.basis_count = basis;
        c.validate().unwrap();
        let back: benchmarks::offline::Table1Config = toml::from_str(&toml::to_string(&c).unwrap()).unwrap();
        prop_assert_eq!(back, c);
        let o = benchmarks::online::OnlineConfig::default();
        let back: benchmarks::online::OnlineConfig = toml::from_str(&toml::to_string(&o).unwrap()).unwrap();
        prop_assert_eq!(back, o);
    }

    /// Damaged model files never panic.
    #[test]
    fn damaged_model_files_never_panic(ops in proptest::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..4)) {
        let layout = bip::DofLayout::new(vec!["a".into(), "b".into()], vec![bip::DofKind::Pose, bip::DofKind::Joint]).unwrap();
        let demos = (0..3).map(|k| nalgebra::DMatrix::from_fn(15 + k, 2, |i, c| (i as f64 * 0.3 + c as f64).cos())).collect();
        let m = bip::BipConfig { basis_count: 3, ..Default::default() }.fit(&bip::Dataset::new(layout.clone(), demos).unwrap()).unwrap();
        let json = m.to_json().unwrap();
        let t = String::from_utf8_lossy(&mutate(&json, &ops)).into_owned();
        if let Ok(back) = bip::Model::from_json(&t, &layout) {
            let mut f = back.filter();
            let _ = f.update(&[0.1, f64::NAN]);
        }
    }
}
