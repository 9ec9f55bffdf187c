//! Sweep grid, sharding, resume and merge, with a synthetic job f(x, y) = x·y.

use std::fs;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use proptest::prelude::*;

use super::*;
use crate::jobs;
use crate::progress::{Event, Recorder, Silent};

fn registry() -> Registry {
    Registry::new(vec![
        ParamSpec {
            name: "x",
            description: "x",
            kind: Kind::Float,
            min: -10.0,
            max: 10.0,
        },
        ParamSpec {
            name: "y",
            description: "y",
            kind: Kind::Int,
            min: 0.0,
            max: 100.0,
        },
    ])
}

fn grid() -> Grid {
    Grid::parse(
        "product",
        5,
        &["x=0.5,-1,2.25".into(), "y=3,4,5,6".into()],
        &registry(),
    )
    .unwrap()
}

fn product(p: &Point) -> anyhow::Result<serde_json::Value> {
    let x = p.get("x").unwrap().as_f64();
    let y = p.get("y").unwrap().as_f64();
    Ok(serde_json::json!({"xy": x * y, "detail": {"sum": x + y, "tag": "a,b"}}))
}

fn run(out: &Path, shard: Shard, jobs: usize) -> RunSummary {
    let pool = jobs::pool(Some(jobs)).unwrap();
    run_sweep(out, &grid(), shard, &pool, &Silent, product).unwrap()
}

fn read(p: &Path) -> Vec<u8> {
    fs::read(p).unwrap()
}

#[test]
fn expansion_is_row_major_last_axis_fastest() {
    let g = grid();
    assert_eq!(g.len(), 12);
    let labels: Vec<String> = g.points().map(|p| p.label()).collect();
    assert_eq!(labels[0], "x=0.5,y=3");
    assert_eq!(labels[1], "x=0.5,y=4");
    assert_eq!(labels[4], "x=-1,y=3");
    assert_eq!(labels[11], "x=2.25,y=6");
    assert_eq!(g.point(12), None);
}

#[test]
fn shards_partition_the_grid() {
    let g = grid();
    let mut seen: Vec<usize> = (0..5)
        .flat_map(|k| {
            g.shard_points(Shard { index: k, count: 5 })
                .map(|p| p.index)
                .collect::<Vec<_>>()
        })
        .collect();
    seen.sort();
    assert_eq!(seen, (0..12).collect::<Vec<_>>());
    let s1: Vec<usize> = g
        .shard_points("1/5".parse().unwrap())
        .map(|p| p.index)
        .collect();
    assert_eq!(s1, vec![1, 6, 11]);
}

#[test]
fn shard_syntax_errors() {
    assert_eq!(
        "2/3".parse::<Shard>().unwrap(),
        Shard { index: 2, count: 3 }
    );
    for bad in ["3/3", "1/0", "a/2", "1", "-1/2"] {
        let e = bad.parse::<Shard>().unwrap_err().to_string();
        assert!(e.starts_with(&format!("--shard {bad}")), "{e}");
    }
}

#[test]
fn parameter_errors_are_clear() {
    let r = Registry::standard();
    let err = |a: &str| r.parse_axis(a).unwrap_err().to_string();
    let e = err("ensemble=10");
    assert!(
        e.contains("unknown parameter \"ensemble\"") && e.contains("ensemble_size"),
        "{e}"
    );
    assert!(err("ensemble_size=1.5").contains("not an integer"));
    assert!(err("ensemble_size=1").contains("outside [2, 10000]"));
    assert!(err("look_ahead=0.1,abc").contains("\"abc\" is not a number"));
    assert!(err("look_ahead=nan").contains("not finite"));
    assert!(err("look_ahead=0.1,0.1").contains("duplicate value 0.1"));
    assert!(err("look_ahead=0.1,,0.2").contains("empty value"));
    assert!(err("look_ahead").contains("expected NAME=v1,v2"));
    let e = Grid::parse(
        "t",
        0,
        &["look_ahead=0".into(), "look_ahead=0.1".into()],
        &r,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("given more than once"), "{e}");
    assert!(Grid::parse("t", 0, &[], &r).is_err());
    // Integer text is fine for a real parameter.
    assert_eq!(
        r.parse_axis("pose_noise=2").unwrap().values,
        vec![Value::Float(2.0)]
    );
}

#[test]
fn every_standard_parameter_of_issue_8_is_registered() {
    let r = Registry::standard();
    for name in [
        "ensemble_size",
        "basis_count",
        "basis_width",
        "mi_threshold",
        "ols_tolerance",
        "process_noise",
        "r_floor",
        "look_ahead",
        "sensor_noise",
        "pose_noise",
        "population",
    ] {
        assert!(r.get(name).is_some(), "{name}");
    }
}

#[test]
fn sharded_and_merged_equals_unsharded() {
    let whole = tempfile::tempdir().unwrap();
    let s = run(whole.path(), Shard::ALL, 2);
    assert_eq!(
        (s.shard_points, s.computed, s.reused, s.merged),
        (12, 12, 0, true)
    );

    // Separate shard directories, merged elsewhere.
    let parts: Vec<_> = (0..3).map(|_| tempfile::tempdir().unwrap()).collect();
    for (k, d) in parts.iter().enumerate() {
        let s = run(d.path(), Shard { index: k, count: 3 }, 1);
        assert!(!s.merged);
        assert_eq!(s.computed, 4);
    }
    let merged = tempfile::tempdir().unwrap();
    let dirs: Vec<_> = parts.iter().rev().map(|d| d.path().to_path_buf()).collect();
    assert_eq!(merge(&dirs, merged.path()).unwrap().points, 12);
    for f in [
        SWEEP_JSON,
        SWEEP_CSV,
        "plots/sweep_xy.svg",
        "plots/sweep_xy.png",
        "plots/sweep_detail.sum.svg",
    ] {
        assert_eq!(
            read(&whole.path().join(f)),
            read(&merged.path().join(f)),
            "{f}"
        );
    }
    let plots: Vec<_> = fs::read_dir(whole.path().join(PLOTS_DIR))
        .unwrap()
        .collect();
    assert_eq!(
        plots.len(),
        4,
        "SVG + PNG per numeric field (the string field has none)"
    );
    let svg = String::from_utf8(read(&whole.path().join("plots/sweep_xy.svg"))).unwrap();
    assert!(
        svg.contains("xy vs x") && svg.contains("y=6"),
        "title and legend rendered"
    );

    // Shards sharing one directory, merged in place.
    let shared = tempfile::tempdir().unwrap();
    for k in [1, 0] {
        run(shared.path(), Shard { index: k, count: 2 }, 2);
    }
    merge(&[shared.path().to_path_buf()], shared.path()).unwrap();
    assert_eq!(
        read(&whole.path().join(SWEEP_JSON)),
        read(&shared.path().join(SWEEP_JSON))
    );

    let json: serde_json::Value = crate::io::read_json(&whole.path().join(SWEEP_JSON)).unwrap();
    assert_eq!(json["points"][5]["index"], 5);
    assert_eq!(json["points"][5]["result"]["xy"], -4.0);
    let csv = String::from_utf8(read(&whole.path().join(SWEEP_CSV))).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "index,x,y,detail.sum,detail.tag,xy");
    assert_eq!(lines[6], "5,-1,4,3.0,\"a,b\",-4.0");
    assert_eq!(lines.len(), 13);
}

#[test]
fn thread_count_does_not_change_output() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    run(a.path(), Shard::ALL, 1);
    run(b.path(), Shard::ALL, 2);
    assert_eq!(
        read(&a.path().join(SWEEP_JSON)),
        read(&b.path().join(SWEEP_JSON))
    );
}

#[test]
fn resume_skips_points_already_written() {
    let dir = tempfile::tempdir().unwrap();
    run(dir.path(), Shard { index: 0, count: 2 }, 2);
    // A point file damaged by something outside the suite is recomputed, not trusted.
    fs::write(point_path(dir.path(), 2), b"{\"index\": 2,").unwrap();
    let calls = AtomicUsize::new(0);
    let pool = jobs::pool(Some(2)).unwrap();
    let s = run_sweep(dir.path(), &grid(), Shard::ALL, &pool, &Silent, |p| {
        calls.fetch_add(1, Ordering::Relaxed);
        product(p)
    })
    .unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 7);
    assert_eq!((s.computed, s.reused), (7, 5));
    let fresh = tempfile::tempdir().unwrap();
    run(fresh.path(), Shard::ALL, 1);
    assert_eq!(
        read(&dir.path().join(SWEEP_JSON)),
        read(&fresh.path().join(SWEEP_JSON))
    );
}

#[test]
fn leftovers_of_a_killed_run_are_ignored_and_recomputed() {
    let dir = tempfile::tempdir().unwrap();
    run(dir.path(), Shard { index: 0, count: 2 }, 1);
    // A run killed mid-write leaves only a temporary beside the final name.
    let points = dir.path().join(POINTS_DIR);
    fs::write(points.join(".7.json.tmp.999.0.0"), b"{\"index\": 7, \"par").unwrap();
    fs::write(points.join("007.json"), b"not canonical").unwrap();
    let err = merge(&[dir.path().to_path_buf()], dir.path())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("6 of 12 points missing (e.g. 1, 3, 5, 7, 9, 11)"),
        "{err}"
    );
    let s = run(dir.path(), Shard::ALL, 2);
    assert_eq!((s.computed, s.reused), (6, 6));
    let fresh = tempfile::tempdir().unwrap();
    run(fresh.path(), Shard::ALL, 1);
    assert_eq!(
        read(&dir.path().join(SWEEP_JSON)),
        read(&fresh.path().join(SWEEP_JSON))
    );
}

#[test]
fn failing_job_names_the_point_and_keeps_finished_ones() {
    let dir = tempfile::tempdir().unwrap();
    let pool = jobs::pool(Some(1)).unwrap();
    let err = run_sweep(dir.path(), &grid(), Shard::ALL, &pool, &Silent, |p| {
        if p.index == 7 {
            anyhow::bail!("diverged")
        } else {
            product(p)
        }
    })
    .unwrap_err()
    .to_string();
    assert_eq!(err, "sweep point 7 (x=-1,y=6): diverged");
    assert!(!dir.path().join(SWEEP_JSON).exists());
    let s = run(dir.path(), Shard::ALL, 1);
    assert!(
        s.computed >= 1 && s.reused >= 1 && s.computed + s.reused == 12,
        "{s:?}"
    );
}

#[test]
fn a_different_sweep_in_the_same_directory_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    run(dir.path(), Shard::ALL, 1);
    let other = Grid::parse("product", 5, &["x=1".into()], &registry()).unwrap();
    let pool = jobs::pool(Some(1)).unwrap();
    let err = run_sweep(dir.path(), &other, Shard::ALL, &pool, &Silent, product)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("grid.json: grid: this directory holds a different sweep"),
        "{err}"
    );
}

#[test]
fn merge_reports_missing_points_and_foreign_shards() {
    let d = tempfile::tempdir().unwrap();
    run(d.path(), Shard { index: 1, count: 4 }, 1);
    let err = merge(&[d.path().to_path_buf()], d.path())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("9 of 12 points missing (e.g. 0, 2, 3, 4, 6, 7, 8, 10)"),
        "{err}"
    );

    let other = tempfile::tempdir().unwrap();
    let g = Grid::parse(
        "product",
        6,
        &["x=0.5,-1,2.25".into(), "y=3,4,5,6".into()],
        &registry(),
    )
    .unwrap();
    run_sweep(
        other.path(),
        &g,
        Shard { index: 0, count: 4 },
        &jobs::pool(Some(1)).unwrap(),
        &Silent,
        product,
    )
    .unwrap();
    let err = merge(
        &[d.path().to_path_buf(), other.path().to_path_buf()],
        d.path(),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("not shards of one sweep"), "{err}");

    let empty = tempfile::tempdir().unwrap();
    let err = merge(&[empty.path().to_path_buf()], empty.path())
        .unwrap_err()
        .to_string();
    assert!(err.contains("grid.json: grid: missing"), "{err}");
}

#[test]
fn merge_rejects_tampered_points() {
    let d = tempfile::tempdir().unwrap();
    run(d.path(), Shard::ALL, 1);
    let p = point_path(d.path(), 3);
    let text = String::from_utf8(read(&p))
        .unwrap()
        .replace("\"y\": 6", "\"y\": 7");
    fs::write(&p, text).unwrap();
    let err = merge(&[d.path().to_path_buf()], d.path())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("points/3.json: params: do not match grid point 3"),
        "{err}"
    );
}

#[test]
fn progress_sees_every_point() {
    let dir = tempfile::tempdir().unwrap();
    let rec = Recorder::default();
    let pool = jobs::pool(Some(2)).unwrap();
    run_sweep(
        dir.path(),
        &grid(),
        Shard { index: 0, count: 3 },
        &pool,
        &rec,
        product,
    )
    .unwrap();
    let ev = rec.events();
    assert_eq!(ev.first(), Some(&Event::Started(4)));
    assert_eq!(ev.last(), Some(&Event::Finished));
    assert_eq!(
        ev.iter()
            .filter(|e| matches!(e, Event::Advanced(1, _)))
            .count(),
        4
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Arbitrary argument text never panics the parser.
    #[test]
    fn parsing_arbitrary_text_never_panics(s in ".{0,40}") {
        let _ = Registry::standard().parse_axis(&s);
        let _ = s.parse::<Shard>();
    }

    /// Valid value lists survive formatting and parsing unchanged, in order.
    #[test]
    fn valid_lists_round_trip(
        xs in proptest::collection::btree_set(-1000i64..1000, 1..6),
        ys in proptest::collection::btree_set(0u32..100, 1..5),
    ) {
        let reg = registry();
        let xs: Vec<f64> = xs.into_iter().map(|i| i as f64 / 137.0).collect();
        let text = format!("x={}", xs.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(","));
        let axis = reg.parse_axis(&text).unwrap();
        prop_assert_eq!(axis.values, xs.iter().map(|&x| Value::Float(x)).collect::<Vec<_>>());
        let ys: Vec<u32> = ys.into_iter().collect();
        let text = format!("y={}", ys.iter().map(|y| y.to_string()).collect::<Vec<_>>().join(", "));
        let g = Grid::parse("t", 0, &["x=1".into(), text], &reg).unwrap();
        prop_assert_eq!(g.len(), ys.len());
    }
}
