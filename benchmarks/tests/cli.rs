//! The `hugbench` binary: help, exit codes, one-line errors, sweep dry-run and merge.

use std::path::Path;
use std::process::{Command, Output};

use benchmarks::progress::Silent;
use benchmarks::sweep::{Grid, Registry, Shard, run_sweep};

fn hugbench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hugbench"))
        .args(args)
        .output()
        .expect("run hugbench")
}

fn stderr_line(o: &Output) -> String {
    let s = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(s.lines().count(), 1, "expected one stderr line, got {s:?}");
    s.trim_end().to_string()
}

const COMMANDS: [&str; 10] = [
    "sensors",
    "partners",
    "generate",
    "table1",
    "online",
    "sweep",
    "merge",
    "reproduce",
    "perf",
    "render",
];

#[test]
fn help_covers_every_command() {
    let o = hugbench(&["--help"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for c in COMMANDS {
        assert!(text.contains(c), "--help lacks {c}");
        assert!(hugbench(&[c, "--help"]).status.success(), "{c} --help");
    }
    assert!(hugbench(&["partners", "sample", "--help"]).status.success());
    let o = hugbench(&["render", "--help"]);
    let text = String::from_utf8_lossy(&o.stdout);
    for flag in [
        "--episode",
        "--out",
        "--view",
        "--gif",
        "--seed",
        "--jobs",
        "--quiet",
        "--config",
    ] {
        assert!(text.contains(flag), "render --help lacks {flag}");
    }
}

/// Commands given an input file that does not exist fail with one line: exit 2 saying
/// "not built yet" while they are placeholders, exit 1 naming the problem once built.
#[test]
fn commands_with_missing_input_fail_cleanly() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("missing");
    let missing = missing.to_str().unwrap();
    let out = tmp.path().join("o");
    let out = out.to_str().unwrap();
    let cases: [&[&str]; 4] = [
        &[
            "generate",
            "--out",
            out,
            "--preset",
            "paper",
            "--partners",
            missing,
        ],
        &["table1", "--data", missing, "--out", out, "--folds", "10"],
        &[
            "online",
            "--data",
            missing,
            "--out",
            out,
            "--population",
            "5",
        ],
        &[
            "render",
            "--episode",
            missing,
            "--out",
            out,
            "--view",
            "side",
            "--gif",
        ],
    ];
    for args in cases {
        let o = hugbench(args);
        let line = stderr_line(&o);
        let prefix = format!("hugbench {}: ", args[0]);
        assert!(line.starts_with(&prefix), "{line}");
        match o.status.code() {
            Some(2) => assert!(line.contains("not built yet"), "{line}"),
            Some(1) => assert!(
                line.contains("missing") && !line.contains("not built yet"),
                "{line}"
            ),
            other => panic!("{args:?}: exit {other:?}: {line}"),
        }
    }
}

#[test]
fn usage_errors_are_one_line_and_nonzero() {
    for args in [
        &["generate"][..],
        &["generate", "--out", "o", "--preset", "huge"],
        &["perf", "--out", "o", "--jobs", "0"],
        &[
            "sweep",
            "--param",
            "look_ahead=0",
            "--shard",
            "4/4",
            "--dry-run",
        ],
        &["table1", "--data", "d", "--out", "o", "--folds", "1"],
        &["frobnicate"],
    ] {
        let o = hugbench(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let line = stderr_line(&o);
        assert!(
            line.starts_with("hugbench: ") && line.ends_with("(see --help)"),
            "{line}"
        );
    }
}

#[test]
fn bad_sweep_parameters_and_config_are_reported() {
    let o = hugbench(&["sweep", "--param", "ensemble_size=1,50", "--dry-run"]);
    assert_eq!(o.status.code(), Some(1));
    let line = stderr_line(&o);
    assert!(
        line.contains("--param ensemble_size=1,50: ensemble_size: value 1 outside [2, 10000]"),
        "{line}"
    );

    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("bad.toml");
    std::fs::write(&cfg, "[generate\nx = 1").unwrap();
    let o = hugbench(&["--config", cfg.to_str().unwrap(), "perf", "--out", "o"]);
    assert_eq!(o.status.code(), Some(1));
    let line = stderr_line(&o);
    assert!(
        line.starts_with("hugbench perf: ") && line.contains("bad.toml: toml"),
        "{line}"
    );
}

#[test]
fn unwritable_output_is_reported() {
    let whole = tempfile::tempdir().unwrap();
    shard_run(whole.path(), Shard::ALL);
    let blocker = whole.path().join("blocker");
    std::fs::write(&blocker, b"x").unwrap();
    let out = blocker.join("out");
    let o = hugbench(&[
        "merge",
        whole.path().to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let line = stderr_line(&o);
    assert!(
        line.starts_with("hugbench merge: ")
            && line.contains("blocker/out: cannot create directory"),
        "{line}"
    );
}

#[test]
fn sweep_dry_run_lists_the_shard() {
    let o = hugbench(&[
        "sweep",
        "--param",
        "look_ahead=0,0.05,0.1",
        "--param",
        "ensemble_size=10,50",
        "--shard",
        "1/4",
        "--dry-run",
    ]);
    assert!(o.status.success());
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        "1\tlook_ahead=0,ensemble_size=50\n5\tlook_ahead=0.1,ensemble_size=50\n"
    );
    let o = hugbench(&["sweep", "--list-params"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("ols_tolerance"));
}

fn shard_run(out: &Path, shard: Shard) {
    let grid = Grid::parse(
        "synthetic",
        1,
        &["sensor_noise=0,1.5,3".into(), "basis_count=5,9".into()],
        &Registry::standard(),
    )
    .unwrap();
    let pool = benchmarks::jobs::pool(Some(2)).unwrap();
    run_sweep(out, &grid, shard, &pool, &Silent, |p| {
        let a = p.get("sensor_noise").unwrap().as_f64();
        let b = p.get("basis_count").unwrap().as_f64();
        Ok(serde_json::json!({ "product": a * b }))
    })
    .unwrap();
}

#[test]
fn merge_command_matches_an_unsharded_run() {
    let whole = tempfile::tempdir().unwrap();
    shard_run(whole.path(), Shard::ALL);
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let out = tempfile::tempdir().unwrap();
    shard_run(a.path(), Shard { index: 0, count: 2 });
    let o = hugbench(&[
        "merge",
        a.path().to_str().unwrap(),
        "--out",
        out.path().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr_line(&o).contains("3 of 6 points missing (e.g. 1, 3, 5)"));
    shard_run(b.path(), Shard { index: 1, count: 2 });
    let o = hugbench(&[
        "merge",
        a.path().to_str().unwrap(),
        b.path().to_str().unwrap(),
        "--out",
        out.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("merged 6 points"));
    for f in ["sweep.json", "sweep.csv"] {
        assert_eq!(
            std::fs::read(whole.path().join(f)).unwrap(),
            std::fs::read(out.path().join(f)).unwrap(),
            "{f}"
        );
    }
}
