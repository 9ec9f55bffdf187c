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

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
}

/// `--job online` with a `data_seed` axis: each point generates (once) and trains on the
/// dataset of its seed; a point's result is what `hugbench online` reports on that
/// dataset with the same settings; `pooled.json` sums a setting's replicates; a rerun
/// reuses everything; conflicting or non-online parameters are refused.
#[test]
fn online_sweep_points_equal_online_runs_on_their_datasets() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("c.toml");
    // Two trials per point (a long hug and doing nothing, seen partner) keep it short.
    std::fs::write(&cfg, "[online]\ntrials = [0, 12]\n").unwrap();
    let out = dir.path().join("sweep");
    let sweep = |extra: &[&str]| {
        let mut a: Vec<String> = [
            "hugbench",
            "-q",
            "--jobs",
            "2",
            "--config",
            &s(&cfg),
            "sweep",
            "--job",
            "online",
            "--preset",
            "quick",
            "--param",
            "data_seed=1,2",
            "--param",
            "look_ahead=0.05",
        ]
        .iter()
        .map(|x| x.to_string())
        .collect();
        a.extend(extra.iter().map(|x| x.to_string()));
        run_args(a)
    };
    sweep(&["--out", &s(&out)]).unwrap();
    let data1 = out.join("datasets").join("quick_seed1");
    let manifest = json(&data1.join("manifest.json"));
    assert_eq!(manifest["seed"], 1);
    assert_eq!(manifest["preset"], "quick");

    let single = dir.path().join("single");
    run_args([
        "hugbench",
        "-q",
        "--config",
        &s(&cfg),
        "online",
        "--data",
        &s(&data1),
        "--out",
        &s(&single),
        "--lookahead",
        "0.05",
    ])
    .unwrap();
    let online = json(&single.join("online.json"));
    let point = json(&out.join("points").join("0.json"));
    assert_eq!(point["params"]["data_seed"], 1);
    let r = &point["result"];
    let o = &online["success_rate"]["overall"];
    assert_eq!(r["overall"]["successes"], o["successes"]);
    assert_eq!(r["overall"]["trials"], 2);
    for (b, rate) in online["success_rate"]["by_behaviour"].as_object().unwrap() {
        assert_eq!(r["by_behaviour"][b]["successes"], rate["successes"], "{b}");
    }
    assert_eq!(r["demos"], online["model"]["demos"]);
    // The contact lag's median over the one long hug is that trial's own; no short hug.
    let long = online["trials"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["behaviour"] == "standard_hug_long")
        .unwrap();
    assert!(long.as_object().unwrap().contains_key("contact_lag_s"));
    assert!(r["contact_lag_median_s"].is_object(), "{r}");
    println!(
        "online sweep: long-hug contact lag {}",
        long["contact_lag_s"]
    );
    assert_eq!(r["contact_lag_median_s"]["long"], long["contact_lag_s"]);
    assert!(r["contact_lag_median_s"]["short"].is_null());
    // Likewise the long hugs' phase-velocity medians and the hold's force demand: the
    // one long hug's own values (doing nothing has no hold).
    let pv = &r["long_hug_phase_velocity_median_per_s"];
    assert_eq!(pv["hold"], long["hold_phase_velocity_per_s"]);
    assert_eq!(pv["hold_end"], long["hold_end_phase_velocity_per_s"]);
    assert_eq!(pv["approach"], long["approach_phase_velocity_per_s"]);
    assert!(long["hold_end_phase_velocity_per_s"].is_f64(), "{long}");
    let hd = &r["hold_demand"];
    assert_eq!(hd["trials"], 1);
    assert_eq!(hd["median_share"], long["hold_demand_share"]);
    let share = long["hold_demand_share"].as_f64().unwrap();
    assert_eq!(hd["early"], u64::from(share < 0.5));
    let comfort_failed = long["failed"]
        .as_array()
        .unwrap()
        .iter()
        .any(|f| f == "comfort_band");
    assert_eq!(hd["comfort_failures"], u64::from(comfort_failed));
    assert_eq!(
        hd["comfort_failures_early"],
        u64::from(comfort_failed && share < 0.5)
    );

    let pooled = json(&out.join("pooled.json"));
    let settings = pooled.as_array().unwrap();
    assert_eq!(settings.len(), 1);
    let p1 = json(&out.join("points").join("1.json"));
    let sum = r["overall"]["successes"].as_u64().unwrap()
        + p1["result"]["overall"]["successes"].as_u64().unwrap();
    assert_eq!(settings[0]["overall"]["successes"], sum);
    assert_eq!(settings[0]["overall"]["trials"], 4);
    // Plots: the headline rates only, not every per-behaviour count.
    let plots: Vec<String> = std::fs::read_dir(out.join("plots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        plots.iter().any(|f| f == "sweep_overall.rate.svg"),
        "{plots:?}"
    );
    assert!(
        !plots.iter().any(|f| f.contains("by_behaviour")),
        "{plots:?}"
    );
    println!(
        "online sweep: data_seed 1 {}/2, data_seed 2 {}/2",
        r["overall"]["successes"], p1["result"]["overall"]["successes"]
    );

    // A rerun reuses the points and the datasets' demos (the manifest is rewritten
    // with the same bytes).
    let stamp = |p: &Path| std::fs::metadata(p).unwrap().modified().unwrap();
    let demo = data1.join("demos").join("d000").join("sensors.npy");
    let before = (stamp(&out.join("points").join("0.json")), stamp(&demo));
    let manifest_bytes = std::fs::read(data1.join("manifest.json")).unwrap();
    sweep(&["--out", &s(&out)]).unwrap();
    assert_eq!(
        before,
        (stamp(&out.join("points").join("0.json")), stamp(&demo))
    );
    assert_eq!(
        manifest_bytes,
        std::fs::read(data1.join("manifest.json")).unwrap()
    );
    // The same grid under other shared settings is another sweep: refused, and the
    // points written stay as they were (they were computed with the first settings).
    std::fs::write(&cfg, "[online]\ntrials = [0]\n").unwrap();
    let err = sweep(&["--out", &s(&out)]).unwrap_err();
    assert!(
        format!("{err:#}").contains("holds a different sweep"),
        "{err:#}"
    );
    assert_eq!(before.0, stamp(&out.join("points").join("0.json")));
    std::fs::write(&cfg, "[online]\ntrials = [0, 12]\n").unwrap();

    let err = sweep(&["--out", &s(&dir.path().join("x")), "--data", &s(&data1)]).unwrap_err();
    assert!(format!("{err:#}").contains("exclude each other"), "{err:#}");
    let err = run_args([
        "hugbench",
        "sweep",
        "--job",
        "online",
        "--param",
        "sensor_noise=1",
        "--dry-run",
    ])
    .unwrap_err();
    assert!(
        format!("{err:#}").contains("not an online parameter"),
        "{err:#}"
    );
    let err = run_args(["hugbench", "sweep", "--param", "data_seed=1", "--dry-run"]).unwrap_err();
    assert!(format!("{err:#}").contains("--job online"), "{err:#}");
}
