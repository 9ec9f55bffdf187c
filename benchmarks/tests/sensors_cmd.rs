//! `hugbench sensors`: the calibration run through the binary — every pad responds,
//! the report does not depend on the job count, a bad config is one clear line.

use std::path::Path;
use std::process::{Command, Output};

use sim::calibration::CalibrationReport;

fn hugbench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hugbench"))
        .args(args)
        .output()
        .expect("run hugbench")
}

fn calibrate(out: &Path, jobs: &str) -> Vec<u8> {
    let o = hugbench(&[
        "sensors",
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        jobs,
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read(out.join("sensors.json")).unwrap()
}

#[test]
fn calibration_covers_every_pad_and_is_independent_of_jobs() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let two = calibrate(&a, "2");
    let one = calibrate(&b, "1");
    assert_eq!(
        two, one,
        "--jobs 2 and --jobs 1 wrote different sensors.json"
    );

    let report: CalibrationReport = serde_json::from_slice(&two).unwrap();
    assert_eq!(
        (report.count, report.groups, report.sensors.len()),
        (61, 14, 61)
    );
    assert!(report.dead.is_empty(), "dead: {:?}", report.dead);
    let non_monotonic: Vec<_> = report
        .sensors
        .iter()
        .filter(|s| !s.monotonic)
        .map(|s| &s.name)
        .collect();
    assert!(non_monotonic.is_empty(), "not monotonic: {non_monotonic:?}");
    assert!(
        report.crosstalk_max < 0.05,
        "crosstalk {}",
        report.crosstalk_max
    );
    // Arm pads carry their operator channel, chest and back pads none.
    for s in &report.sensors {
        let torso = s.name.starts_with("chest") || s.name.starts_with("back");
        assert_eq!(
            s.channel.is_none(),
            torso,
            "{}: channel {:?}",
            s.name,
            s.channel
        );
        let ladder: Vec<f64> = s.response.iter().map(|r| r.force_n).collect();
        assert_eq!(ladder, [0.0, 5.0, 10.0, 20.0, 40.0], "{}", s.name);
    }
    let md = std::fs::read_to_string(a.join("sensors.md")).unwrap();
    assert!(md.contains("61 sensors, 14 groups"), "{md}");
    println!("crosstalk_max {:.5}", report.crosstalk_max);
}

#[test]
fn a_bad_ladder_in_the_config_is_one_line_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("c.toml");
    std::fs::write(&cfg, "[sensors]\nforces_n = [0.0, 10.0, 5.0]\n").unwrap();
    let out = dir.path().join("out");
    let o = hugbench(&[
        "--config",
        cfg.to_str().unwrap(),
        "sensors",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("hugbench sensors: ") && err.contains("forces_n"),
        "{err}"
    );
    assert!(
        !out.join("sensors.json").exists(),
        "a failed run wrote output"
    );
}
