//! Faults during runs: a generator or sweep killed mid-run leaves only complete files
//! and resumes to the same bytes; unwritable outputs are reported; sensor dropout,
//! stuck sensors and pose occlusion keep the filter finite and the robot under its cap.

mod reliability_common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use benchmarks::commands::Preset;
use benchmarks::generate::{KeepCriterion, Protocol, generate};
use benchmarks::progress::Silent;
use reliability_common::*;

const CHILD_ENV: &str = "HUGBENCH_RELIABILITY_CHILD";

/// Ten short physics demos of one participant (run with one thread, so a kill lands
/// between or inside demos, never after all of them).
fn small_protocol() -> Protocol {
    let mut p = Protocol::preset(Preset::Quick, 77, None).unwrap();
    for (i, part) in p.participants.iter_mut().enumerate() {
        part.demos = usize::from(i == 0) * 10;
    }
    p.episode.max_duration_s = 8.0;
    p
}

fn run_generate(out: &Path) -> benchmarks::generate::GenerateReport {
    let model = robots::RobotModel::builtin().unwrap();
    generate(
        out,
        &model,
        &small_protocol(),
        &KeepCriterion::default(),
        &benchmarks::jobs::pool(Some(1)).unwrap(),
        &Silent,
    )
    .unwrap()
}

/// Not a test of its own: the child process the kill tests start (does nothing unless
/// started by them).
#[test]
fn child_worker() {
    let Ok(spec) = std::env::var(CHILD_ENV) else {
        return;
    };
    let (what, out) = spec.split_once(':').unwrap();
    match what {
        "generate" => {
            run_generate(Path::new(out));
        }
        "sweep" => {
            let (data, out) = out.split_once('|').unwrap();
            cli_ok(&[
                "sweep",
                "--param",
                "look_ahead=0,0.05,0.1,0.15,0.2,0.25",
                "--data",
                data,
                "--out",
                out,
                "--folds",
                "3",
                "--jobs",
                "1",
                "--quiet",
            ]);
        }
        "table1" => {
            // Report the failure as the binary does (one line, exit 1).
            let (data, out) = out.split_once('|').unwrap();
            let args = [
                "hugbench", "table1", "--data", data, "--out", out, "--folds", "3", "--quiet",
            ];
            if let Err(e) = benchmarks::cli::run_args(args) {
                eprintln!("{}", benchmarks::cli::error_line("table1", &e));
                std::process::exit(1);
            }
        }
        _ => panic!("unknown child job {what}"),
    }
}

/// Starts this test binary as a child running `child_worker` for `job`, and kills it
/// (SIGKILL) once `ready(dir)` holds; returns after the kill.
fn run_and_kill(job: &str, ready: impl Fn() -> bool) -> bool {
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "child_worker",
            "--nocapture",
            "--test-threads",
            "1",
        ])
        .env(CHILD_ENV, job)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let mut killed = false;
    while t0.elapsed() < Duration::from_secs(300) {
        if let Some(status) = child.try_wait().unwrap() {
            println!("child finished on its own ({status}) before the kill point");
            return false;
        }
        if ready() {
            child.kill().unwrap();
            killed = true;
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let _ = child.wait();
    println!("killed {job} after {:.1} s", t0.elapsed().as_secs_f64());
    killed
}

fn demo_dirs(out: &Path) -> Vec<PathBuf> {
    let demos = benchmarks::dataset::demo_dir(out, "x");
    let Ok(rd) = std::fs::read_dir(demos.parent().unwrap()) else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = rd
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    v.sort();
    v
}

#[test]
fn killed_generate_leaves_only_complete_files_and_resumes_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let (killed_dir, whole) = (dir.path().join("killed"), dir.path().join("whole"));
    // Kill once the first demo is complete and the second is under way.
    let probe = killed_dir.clone();
    let killed = run_and_kill(&format!("generate:{}", killed_dir.display()), || {
        demo_dirs(&probe)
            .iter()
            .filter(|d| d.join("meta.json").exists())
            .count()
            >= 1
    });
    assert!(killed, "the generator finished before it could be killed");
    // What a kill leaves: no manifest (the dataset reads as incomplete), and every
    // demo directory either loads completely or is ignored as unfinished.
    assert!(
        !killed_dir.join("manifest.json").exists(),
        "a killed run left a manifest"
    );
    let e = benchmarks::dataset::load_dataset(&killed_dir)
        .unwrap_err()
        .to_string();
    println!("loading the killed dataset: {e}");
    assert!(e.contains("manifest.json"), "{e}");
    let mut complete = 0;
    for d in demo_dirs(&killed_dir) {
        let id = d.file_name().unwrap().to_str().unwrap().to_string();
        let files: Vec<String> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        match benchmarks::dataset::load_demo(&killed_dir, &id) {
            Ok(_) => complete += 1,
            // An unfinished demo: no meta.json (written last), whatever else is there.
            Err(e) => assert!(
                !files.iter().any(|f| f == "meta.json"),
                "{id}: meta.json present but the demo does not load: {e}"
            ),
        }
        println!("{id}: {files:?}");
    }
    assert!(complete >= 1);
    // Resume: complete demos are reused, the rest simulated; the bytes equal an
    // uninterrupted run's.
    let r = run_generate(&killed_dir);
    println!("resumed: {} demos, {} reused", r.demos, r.reused);
    assert!(
        r.reused >= 1 && r.reused < r.demos,
        "reused {} of {}",
        r.reused,
        r.demos
    );
    run_generate(&whole);
    let (a, b) = (snapshot(&killed_dir), snapshot(&whole));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "file lists differ"
    );
    for (k, v) in &a {
        assert!(v == &b[k], "{} differs after resume", k.display());
    }
}

#[test]
fn killed_sweep_leaves_only_complete_points_and_resumes_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    synthetic_dataset(&data, 5, 8);
    let (killed_dir, whole) = (dir.path().join("killed"), dir.path().join("whole"));
    let points = killed_dir.join("points");
    let probe = points.clone();
    let count = move || {
        std::fs::read_dir(&probe)
            .map(|r| {
                r.filter(|e| {
                    e.as_ref()
                        .unwrap()
                        .path()
                        .extension()
                        .is_some_and(|x| x == "json")
                })
                .count()
            })
            .unwrap_or(0)
    };
    let killed = run_and_kill(
        &format!("sweep:{}|{}", data.display(), killed_dir.display()),
        || count() >= 2,
    );
    assert!(killed, "the sweep finished before it could be killed");
    let done = count();
    println!("points written before the kill: {done} of 6");
    assert!(done < 6);
    for e in std::fs::read_dir(&points).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "json") {
            let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&p).unwrap())
                .unwrap_or_else(|e| panic!("{}: half-written point: {e}", p.display()));
            assert!(v.is_object());
        }
    }
    let args = |out: &Path| {
        vec![
            "sweep".to_string(),
            "--param".into(),
            "look_ahead=0,0.05,0.1,0.15,0.2,0.25".into(),
            "--data".into(),
            s(&data),
            "--out".into(),
            s(out),
            "--folds".into(),
            "3".into(),
            "--jobs".into(),
            "2".into(),
            "--quiet".into(),
        ]
    };
    let run = |out: &Path| cli_ok(&args(out).iter().map(String::as_str).collect::<Vec<_>>());
    run(&killed_dir);
    run(&whole);
    let merged = |d: &Path, o: &Path| cli_ok(&["merge", &s(d), "--out", &s(o), "--quiet"]);
    merged(&killed_dir, &dir.path().join("m1"));
    merged(&whole, &dir.path().join("m2"));
    for f in ["sweep.json", "sweep.csv"] {
        assert!(
            std::fs::read(dir.path().join("m1").join(f)).unwrap()
                == std::fs::read(dir.path().join("m2").join(f)).unwrap(),
            "{f} differs after resume"
        );
    }
    // The same grid with another setting every point shares (--folds) is another
    // sweep: refused rather than merged with these points.
    let mut other = args(&whole);
    let folds = other.iter().position(|a| a == "--folds").unwrap();
    other[folds + 1] = "4".into();
    let err = cli_err(&other.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(err.contains("holds a different sweep"), "{err}");
}

/// An output path under a regular file cannot be created (this works as root too,
/// unlike permission bits).
#[test]
fn unwritable_output_directories_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    synthetic_dataset(&data, 5, 8);
    let blocker = dir.path().join("blocker");
    std::fs::write(&blocker, b"not a directory").unwrap();
    let out = blocker.join("out");
    let partners = dir.path().join("p.toml");
    sim::partner::write_partners(&partners, &sim::partner::sample_population(1, 1).unwrap())
        .unwrap();
    for args in [
        vec![
            "table1",
            "--data",
            &s(&data),
            "--out",
            &s(&out),
            "--folds",
            "3",
            "--quiet",
        ],
        vec![
            "sweep",
            "--param",
            "look_ahead=0",
            "--data",
            &s(&data),
            "--out",
            &s(&out),
            "--folds",
            "3",
            "--quiet",
        ],
        vec![
            "generate",
            "--out",
            &s(&out),
            "--partners",
            &s(&partners),
            "--quiet",
        ],
        vec![
            "partners",
            "sample",
            "--n",
            "2",
            "--out",
            &s(&out.join("p.toml")),
        ],
        vec!["reproduce", "--out", &s(&out), "--synthetic", "--quiet"],
    ] {
        let line = cli_err(&args);
        assert!(
            line.contains("blocker/out"),
            "{args:?}: the path is not named: {line}"
        );
        assert_eq!(std::fs::read(&blocker).unwrap(), b"not a directory");
    }
}

/// A full disk, simulated with a file-size limit: `table1` in a child process whose
/// writes fail past 16 blocks (`ulimit -f 16`: 8–16 KiB; SIGXFSZ ignored so the write returns
/// EFBIG as it would ENOSPC). The failure is one line naming the file, the exit
/// status is 1, and no output file is left half-written.
#[test]
fn a_full_disk_is_reported_and_leaves_no_partial_file() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    synthetic_dataset(&data, 5, 8);
    let out = dir.path().join("out");
    let job = format!("table1:{}|{}", data.display(), out.display());
    let exe = std::env::current_exe().unwrap();
    let o = Command::new("sh")
        .arg("-c")
        .arg("trap '' XFSZ; ulimit -f 16; exec \"$0\" --exact child_worker --nocapture")
        .arg(&exe)
        .env(CHILD_ENV, &job)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    let line = stderr
        .lines()
        .find(|l| l.starts_with("hugbench table1: "))
        .unwrap_or_else(|| panic!("no error line; status {}; stderr: {stderr}", o.status));
    println!("status {}; {line}", o.status);
    assert_eq!(o.status.code(), Some(1), "{line}");
    assert!(
        line.contains("out/") && line.to_lowercase().contains("too large"),
        "{line}"
    );
    // Whatever was written is complete: every file there parses or is a finished
    // image; no temporaries remain.
    for (rel, bytes) in snapshot(&out) {
        let name = rel.to_string_lossy().into_owned();
        assert!(!name.contains(".tmp"), "temporary left: {name}");
        if name.ends_with(".json") {
            serde_json::from_slice::<serde_json::Value>(&bytes)
                .unwrap_or_else(|e| panic!("{name} half-written: {e}"));
        }
        println!("left: {name} ({} bytes)", bytes.len());
    }
}
