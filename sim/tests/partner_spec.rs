//! PartnerSpec validation and TOML I/O.

use std::path::PathBuf;

use sim::partner::spec::{parse_partners, partners_to_toml};
use sim::partner::*;

fn tmp_path(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hugbench-partner-spec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or(());
    dir.join(name)
}

fn field_of(e: &sim::Error) -> String {
    match e {
        sim::Error::Invalid { field, .. } | sim::Error::Parse { field, .. } => field.clone(),
        other => format!("{other}"),
    }
}

#[test]
fn default_is_a_valid_median_man() {
    let s = PartnerSpec::default();
    s.validate().expect("default validates");
    assert!((s.body.stature_m - 1.756).abs() < 1e-12);
    assert!((s.body.weight_kg - 85.5).abs() < 1e-12);
}

#[test]
fn stature_out_of_range_and_nan_are_rejected_by_field() {
    for bad in [0.3, 3.0, f64::NAN, f64::INFINITY] {
        let mut s = PartnerSpec::default();
        s.body.stature_m = bad;
        let e = s.validate().expect_err("must fail");
        assert_eq!(field_of(&e), "body.stature_m", "{e}");
    }
    let mut s = PartnerSpec::default();
    s.body.weight_kg = f64::NAN;
    assert_eq!(
        field_of(&s.validate().expect_err("NaN weight")),
        "body.weight_kg"
    );
    let mut s = PartnerSpec::default();
    s.body.chest_depth_m = -0.2;
    assert_eq!(
        field_of(&s.validate().expect_err("negative depth")),
        "body.chest_depth_m"
    );
    let mut s = PartnerSpec::default();
    s.habits.squeeze_strength = 1.5;
    assert_eq!(
        field_of(&s.validate().expect_err("strength")),
        "habits.squeeze_strength"
    );
    let mut s = PartnerSpec::default();
    s.habits.long_hold_s = 1.0;
    s.habits.short_hold_s = 2.0;
    assert_eq!(
        field_of(&s.validate().expect_err("hold order")),
        "habits.long_hold_s"
    );
    // Individually plausible lengths that make an implausible arm.
    let mut s = PartnerSpec::default();
    s.body.stature_m = 2.2;
    s.body.upper_arm_length_m = 0.2;
    s.body.forearm_length_m = 0.15;
    s.body.hand_length_m = 0.12;
    assert_eq!(
        field_of(&s.validate().expect_err("short arm")),
        "body.upper_arm_length_m"
    );
}

#[test]
fn single_spec_toml_round_trips_and_rejects_unknown_keys() {
    let s = PartnerSpec::default();
    let text = s.to_toml_string().expect("serialise");
    assert_eq!(PartnerSpec::from_toml_str(&text).expect("parse"), s);
    let bad = text.replace("stature_m", "statue_m");
    let e = PartnerSpec::from_toml_str(&bad).expect_err("unknown key");
    assert!(e.to_string().contains("statue_m"), "{e}");
    // Missing fields take defaults.
    let partial = "name = \"tiny\"\n[body]\nstature_m = 1.5\n";
    let p = PartnerSpec::from_toml_str(partial).expect("partial");
    assert_eq!(p.body.stature_m, 1.5);
    assert_eq!(p.habits, Habits::default());
    // Enums are snake_case.
    assert!(PartnerSpec::from_toml_str("[habits]\nwrap = \"over\"\n").is_ok());
    assert!(PartnerSpec::from_toml_str("[habits]\nwrap = \"sideways\"\n").is_err());
}

#[test]
fn partner_files_round_trip_and_errors_name_file_and_field() {
    let specs = sample_population(5, 11).expect("sample");
    let path = tmp_path("round_trip.toml");
    write_partners(&path, &specs).expect("write");
    let back = read_partners(&path).expect("read");
    assert_eq!(back, specs);
    let text = std::fs::read_to_string(&path).expect("text");
    assert_eq!(text.matches("[[partner]]").count(), 5);
    assert!(
        !path.with_file_name(".round_trip.toml.tmp").exists(),
        "temporary file left behind"
    );

    // A bad stature in the second entry.
    let mut bad = specs.clone();
    bad[1].body.stature_m = 3.0;
    let text = partners_to_toml(&bad).expect("to toml");
    let bad_path = tmp_path("bad_stature.toml");
    std::fs::write(&bad_path, text).expect("write bad");
    let e = read_partners(&bad_path).expect_err("bad stature");
    let msg = e.to_string();
    assert!(msg.contains("bad_stature.toml"), "{msg}");
    assert!(
        msg.contains("partner[1]") && msg.contains("body.stature_m"),
        "{msg}"
    );

    // An unknown key.
    let text =
        partners_to_toml(&specs)
            .expect("to toml")
            .replacen("walk_speed_m_s", "walk_sped", 1);
    let e = parse_partners(&text, &PathBuf::from("typo.toml")).expect_err("unknown key");
    let msg = e.to_string();
    assert!(
        msg.contains("typo.toml") && msg.contains("partner[0]") && msg.contains("walk_sped"),
        "{msg}"
    );

    // Duplicate names.
    let mut dup = specs.clone();
    dup[2].name = dup[0].name.clone();
    let e = parse_partners(
        &partners_to_toml(&dup).expect("toml"),
        &PathBuf::from("dup.toml"),
    )
    .expect_err("duplicate");
    assert!(e.to_string().contains("duplicate"), "{e}");

    // Missing file names the file.
    let e = read_partners(&tmp_path("missing.toml")).expect_err("missing");
    assert!(e.to_string().contains("missing.toml"));

    // Writing an invalid list is refused and names the entry.
    let e = write_partners(&tmp_path("refused.toml"), &bad).expect_err("invalid write");
    assert!(e.to_string().contains("partner[1]"), "{e}");
    assert!(!tmp_path("refused.toml").exists());
}
