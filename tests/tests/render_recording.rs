//! Episode recording files (sim::record): exact round trip, and clear errors (no
//! panic) for damaged files.

use std::path::Path;

use benchmarks::render::synthetic::synthetic_hug;
use robots::RobotModel;
use sim::record::{Recorder, Recording};

fn recording(seconds: f64) -> Recording {
    synthetic_hug(&RobotModel::builtin().unwrap(), seconds).unwrap()
}

#[test]
fn a_recording_round_trips_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let rec = recording(2.0);
    assert_eq!(rec.frames.len(), 61);
    let p = dir.path().join("a.jsonl");
    rec.write(&p).unwrap();
    let back = Recording::read(&p).unwrap();
    assert_eq!(back, rec);
    let q = dir.path().join("b.jsonl");
    back.write(&q).unwrap();
    assert_eq!(std::fs::read(&p).unwrap(), std::fs::read(&q).unwrap());
    // No temporary file is left beside the output.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

/// Deterministic stream of finite f32 bit patterns of every magnitude (xorshift64).
fn finite_f32s(n: usize) -> Vec<f32> {
    let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        let v = f32::from_bits((s >> 32) as u32);
        if v.is_finite() {
            out.push(v);
        }
    }
    out.extend([
        0.0,
        -0.0,
        f32::MIN_POSITIVE,
        f32::MAX,
        f32::MIN,
        1e-45,
        0.1,
        1.0 / 3.0,
    ]);
    out
}

#[test]
fn every_finite_f32_survives_the_file_bit_for_bit() {
    let base = recording(0.2);
    let vals = finite_f32s(40_000);
    let mut rec = Recorder::new(base.header.clone()).unwrap();
    let mut t = 0.0f32;
    for (k, chunk) in vals.chunks(36).enumerate() {
        let mut f = base.frames[k % base.frames.len()].clone();
        let take = |i: usize| chunk.get(i).copied().unwrap_or(0.5);
        for (i, v) in f.joint_positions_rad.iter_mut().enumerate() {
            *v = take(i);
        }
        for (i, v) in f.joint_commands_rad.iter_mut().enumerate() {
            *v = take(14 + i);
        }
        for (i, v) in f.force_commands_raw.iter_mut().enumerate() {
            *v = take(26 + i);
        }
        f.phase_estimate = Some(take(34));
        f.keypoints[0][0] = take(35);
        t += 1.0 / 30.0;
        f.t_s = t;
        rec.push(f).unwrap();
    }
    let rec = rec.finish();
    let text = rec.to_jsonl().unwrap();
    let back = Recording::from_jsonl(&text, Path::new("mem")).unwrap();
    for (a, b) in rec.frames.iter().zip(&back.frames) {
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.joint_positions_rad), bits(&b.joint_positions_rad));
        assert_eq!(bits(&a.joint_commands_rad), bits(&b.joint_commands_rad));
        assert_eq!(bits(&a.force_commands_raw), bits(&b.force_commands_raw));
        assert_eq!(
            a.phase_estimate.map(f32::to_bits),
            b.phase_estimate.map(f32::to_bits)
        );
        assert_eq!(a.keypoints[0][0].to_bits(), b.keypoints[0][0].to_bits());
    }
}

fn read_err(dir: &Path, name: &str, bytes: &[u8]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    let e = Recording::read(&p).unwrap_err().to_string();
    assert!(e.contains(name), "error does not name the file: {e}");
    e
}

#[test]
fn damaged_files_give_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let rec = recording(0.5);
    let text = rec.to_jsonl().unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let d = dir.path();

    let e = read_err(d, "half.jsonl", &text.as_bytes()[..text.len() / 2]);
    assert!(
        e.contains("line") && (e.contains("truncated") || e.contains("EOF")),
        "{e}"
    );
    let cut = lines[..lines.len() - 1].join("\n") + "\n";
    let e = read_err(d, "cut.jsonl", cut.as_bytes());
    assert!(e.contains("truncated"), "{e}");
    let e = read_err(d, "empty.jsonl", b"");
    assert!(e.contains("empty"), "{e}");
    let e = read_err(d, "binary.jsonl", &[0xff, 0xfe, 0x00, 0x81]);
    assert!(e.contains("UTF-8"), "{e}");
    let e = read_err(d, "other.jsonl", b"{\"hello\": 1}\n");
    assert!(e.contains("not a hugbench-episode file"), "{e}");
    let v2 = text.replacen("\"version\":1", "\"version\":2", 1);
    let e = read_err(d, "v2.jsonl", v2.as_bytes());
    assert!(
        e.contains("version") && e.contains("reads version 1"),
        "{e}"
    );
    // One pad reading missing in frame 3 (line 5); to_jsonl does not validate.
    let mut bad = rec.clone();
    bad.frames[3].sensors_raw.pop();
    let e = read_err(d, "short.jsonl", bad.to_jsonl().unwrap().as_bytes());
    assert!(
        e.contains("line 5") && e.contains("sensors_raw") && e.contains("60"),
        "{e}"
    );
    // A frame whose quaternion is not unit.
    let mut bad = rec.clone();
    bad.frames[0].links[2][6] = 3.0;
    let e = read_err(d, "quat.jsonl", bad.to_jsonl().unwrap().as_bytes());
    assert!(
        e.contains("line 2") && e.contains("links[2]") && e.contains("quaternion"),
        "{e}"
    );
    // A reading out of the 8-bit range.
    let key = "\"sensors_raw\":[";
    let at = lines[1].find(key).unwrap() + key.len();
    let end = at + lines[1][at..].find(',').unwrap();
    let mut bad: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    bad[1] = format!("{}300{}", &lines[1][..at], &lines[1][end..]);
    let e = read_err(d, "range.jsonl", (bad.join("\n") + "\n").as_bytes());
    assert!(e.contains("line 2") && e.contains("300"), "{e}");
    // Frame count disagreeing with the trailer.
    let mut bad: Vec<&str> = lines.clone();
    bad.remove(3);
    let e = read_err(d, "count.jsonl", (bad.join("\n") + "\n").as_bytes());
    assert!(e.contains("trailer.frames"), "{e}");
    // A missing file.
    let e = Recording::read(&d.join("absent.jsonl"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("absent.jsonl"), "{e}");
}

#[test]
fn the_render_command_reports_a_damaged_file_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let text = recording(0.3).to_jsonl().unwrap();
    let p = dir.path().join("broken.jsonl");
    std::fs::write(&p, &text.as_bytes()[..text.len() - 30]).unwrap();
    let out = dir.path().join("out");
    let e = benchmarks::cli::run_args([
        "hugbench",
        "render",
        "--episode",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .unwrap_err();
    let line = benchmarks::cli::error_line("render", &e);
    assert!(
        line.starts_with("hugbench render: ")
            && line.contains("broken.jsonl")
            && !line.contains('\n'),
        "{line}"
    );
    assert!(!out.exists());
}
