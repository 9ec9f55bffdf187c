use super::*;
use crate::progress::Silent;

fn small_cfg(folds: usize) -> Table1Config {
    Table1Config {
        folds,
        ..Table1Config::default()
    }
}

#[test]
fn fixture_round_trips_through_the_dataset_format() {
    let ds = fixture::synthetic_dataset(3, 9, (40, 60)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    crate::dataset::write_dataset(dir.path(), &ds).unwrap();
    let back = crate::dataset::load_dataset(dir.path()).unwrap();
    assert_eq!(back, ds);
    assert_eq!(back.kept().count(), 8);
}

#[test]
fn table1_on_the_fixture_beats_the_baseline_and_is_thread_independent() {
    let ds = fixture::synthetic_dataset(11, 32, (60, 90)).unwrap();
    let t0 = std::time::Instant::now();
    let p1 = crate::jobs::pool(Some(1)).unwrap();
    let a = run_table1(&ds, &small_cfg(3), 5, &p1, &Silent).unwrap();
    eprintln!("table1 wall {:?}", t0.elapsed());
    let p2 = crate::jobs::pool(Some(2)).unwrap();
    let b = run_table1(&ds, &small_cfg(3), 5, &p2, &Silent).unwrap();
    let mut ra = a.result.clone();
    let mut rb = b.result.clone();
    ra.wall_s = 0.0;
    rb.wall_s = 0.0;
    assert_eq!(ra, rb);
    assert_eq!(a.plot, b.plot);
    eprintln!("{}", table1_markdown(&a.result));
    // At look-ahead 0 every variant must beat the mean trajectory on every metric (larger
    // look-aheads trade error for earlier responses, for the baseline's clock too).
    for v in &a.result.variants {
        let e = v.mae["0.00"];
        let base = a.result.baseline.mae["0.00"];
        assert!(
            e.joints < base.joints && e.left < base.left && e.right < base.right,
            "{}: {e:?} vs {base:?}",
            v.name
        );
        assert!(v.state_dim.is_some_and(|d| d > 2));
        assert_eq!(v.per_demo["0.10"].joints.len(), a.result.demos);
    }
    // ℓ = 0: forecast and primary errors coincide by definition.
    assert_eq!(
        a.result.forecast.variants[0].mae["0.00"],
        a.result.variants[0].mae["0.00"]
    );
    // Different seeds give different folds and filter perturbations.
    let c = run_table1(&ds, &small_cfg(3), 6, &p2, &Silent).unwrap();
    assert_ne!(c.result.demo_folds, a.result.demo_folds);
}
