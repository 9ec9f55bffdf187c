//! The `hugbench` CLI driven in-process: sweep shards merged by `hugbench merge` equal an
//! unsharded run byte for byte; incomplete merges and unbuilt commands fail cleanly.

use std::path::Path;

use benchmarks::cli::{exit_code, run_args};
use benchmarks::progress::Silent;
use benchmarks::sweep::{Grid, Registry, Shard, run_sweep};

fn run(out: &Path, shard: Shard) {
    let grid = Grid::parse(
        "synthetic",
        42,
        &["look_ahead=0,0.05,0.1".into(), "ensemble_size=10,20".into()],
        &Registry::standard(),
    )
    .unwrap();
    let pool = benchmarks::jobs::pool(Some(2)).unwrap();
    run_sweep(out, &grid, shard, &pool, &Silent, |p| {
        let l = p.get("look_ahead").unwrap().as_f64();
        let e = p.get("ensemble_size").unwrap().as_f64();
        Ok((l * e).into())
    })
    .unwrap();
}

fn s(p: &Path) -> String {
    p.to_str().unwrap().to_string()
}

#[test]
fn merged_shards_equal_unsharded_sweep() {
    let whole = tempfile::tempdir().unwrap();
    run(whole.path(), Shard::ALL);
    let shards: Vec<_> = (0..3).map(|_| tempfile::tempdir().unwrap()).collect();
    for (k, d) in shards.iter().enumerate() {
        run(d.path(), Shard { index: k, count: 3 });
    }
    let out = tempfile::tempdir().unwrap();

    // Two of three shards: merge refuses, naming the missing points.
    let err = run_args([
        "hugbench",
        "-q",
        "merge",
        &s(shards[0].path()),
        &s(shards[2].path()),
        "--out",
        &s(out.path()),
    ])
    .unwrap_err();
    assert_eq!(exit_code(&err), 1);
    assert!(
        format!("{err:#}").contains("2 of 6 points missing (e.g. 1, 4)"),
        "{err:#}"
    );
    assert!(!out.path().join("sweep.json").exists());

    let mut args = vec!["hugbench".to_string(), "-q".into(), "merge".into()];
    args.extend(shards.iter().map(|d| s(d.path())));
    args.extend(["--out".into(), s(out.path())]);
    run_args(args).unwrap();
    for f in ["sweep.json", "sweep.csv"] {
        assert_eq!(
            std::fs::read(whole.path().join(f)).unwrap(),
            std::fs::read(out.path().join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn placeholders_exit_2_and_bad_parameters_exit_1() {
    let err = benchmarks::commands::not_built("not here");
    assert_eq!(exit_code(&err), 2);
    let err = run_args([
        "hugbench",
        "sweep",
        "--param",
        "basis_count=1000",
        "--dry-run",
    ])
    .unwrap_err();
    assert_eq!(exit_code(&err), 1);
    assert!(err.to_string().contains("outside [2, 100]"), "{err}");
}
