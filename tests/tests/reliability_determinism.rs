//! Golden determinism: the same seed gives bit-identical outputs whatever the thread
//! count; another seed gives other outputs. Files are compared byte for byte; only
//! clearly labelled timing fields (`wall_s`, `timings`) are masked.

mod reliability_common;

use std::path::Path;

use benchmarks::commands::Preset;
use benchmarks::generate::{KeepCriterion, Protocol, generate};
use benchmarks::progress::Silent;
use reliability_common::*;

fn pool(n: usize) -> rayon::ThreadPool {
    benchmarks::jobs::pool(Some(n)).unwrap()
}

/// A two-demo physics protocol (one training participant, short episodes).
fn tiny_protocol(seed: u64) -> Protocol {
    let mut p = Protocol::preset(Preset::Quick, seed, None).unwrap();
    for (i, part) in p.participants.iter_mut().enumerate() {
        part.demos = usize::from(i == 0) * 2;
    }
    p.episode.max_duration_s = 6.0;
    p
}

#[test]
fn generated_dataset_bytes_depend_only_on_the_seed() {
    let model = robots::RobotModel::builtin().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, seed: u64, jobs: usize| {
        let out = dir.path().join(name);
        let t = std::time::Instant::now();
        let r = generate(
            &out,
            &model,
            &tiny_protocol(seed),
            &KeepCriterion::default(),
            &pool(jobs),
            &Silent,
        )
        .unwrap();
        println!(
            "generate {name}: {} demos, {:.1} s simulated in {:.1} s",
            r.demos,
            r.simulated_s,
            t.elapsed().as_secs_f64()
        );
        snapshot(&out)
    };
    let a = run("a", 41, 1);
    let b = run("b", 41, 2);
    assert!(
        a.keys().any(|k| k.ends_with("sensors.npy")),
        "{:?}",
        a.keys().collect::<Vec<_>>()
    );
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (k, v) in &a {
        assert!(
            v == &b[k],
            "{} differs between --jobs 1 and --jobs 2",
            k.display()
        );
    }
    let c = run("c", 42, 2);
    for f in [
        "d000/sensors.npy",
        "d000/pose.npy",
        "d001/joints.npy",
        "partners.toml",
    ] {
        let k = a
            .keys()
            .find(|k| k.ends_with(f))
            .unwrap_or_else(|| panic!("no {f}"));
        assert_ne!(a.get(k), c.get(k), "{f} unchanged by another seed");
    }
}

#[test]
fn synthetic_dataset_bytes_depend_only_on_the_seed() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        dir.path().join("a"),
        dir.path().join("b"),
        dir.path().join("c"),
    );
    synthetic_dataset(&a, 5, 8);
    synthetic_dataset(&b, 5, 8);
    synthetic_dataset(&c, 6, 8);
    let (a, b, c) = (snapshot(&a), snapshot(&b), snapshot(&c));
    assert_eq!(a, b);
    assert_eq!(a.keys().collect::<Vec<_>>(), c.keys().collect::<Vec<_>>());
    assert_ne!(a, c);
}

#[test]
fn trained_model_bytes_depend_only_on_the_seed() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    synthetic_dataset(&data, 5, 8);
    let ds = benchmarks::dataset::load_dataset(&data).unwrap();
    let cfg = bip::BipConfig::default();
    let save = |name: &str, seed: u64, variant: bip::Variant| {
        let t = benchmarks::online::train(&ds, variant, &cfg, seed).unwrap();
        let p = dir.path().join(name);
        t.model.save(&p).unwrap();
        std::fs::read(&p).unwrap()
    };
    for v in [
        bip::Variant::All,
        bip::Variant::Mifs,
        bip::Variant::Group,
        bip::Variant::GroupOls,
    ] {
        let a = save("a.json", 3, v);
        // Trained from inside a 2-thread pool as well: no thread-dependent reduction.
        let b = pool(2).install(|| save("b.json", 3, v));
        assert!(a == b, "{v:?}: model bytes differ for the same seed");
        let c = save("c.json", 4, v);
        assert!(a != c, "{v:?}: another seed gives the same model");
        // Loaded and saved again: the same bytes (the file is a fixed point).
        let layout = benchmarks::offline::Mapping::new(&ds.manifest.dofs)
            .unwrap()
            .layout;
        let back = bip::Model::load(&dir.path().join("a.json"), &layout).unwrap();
        assert_eq!(back.to_json().unwrap().as_bytes(), &a[..]);
        println!("{v:?}: {} bytes", a.len());
    }
}

/// table1.json without its labelled timing field (`wall_s`), and table1.md without
/// its labelled "Wall time … s." sentence.
fn table1_outputs(out: &Path) -> (String, String) {
    let text = std::fs::read_to_string(out.join("table1.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(
        v["wall_s"].as_f64().is_some_and(|w| w > 0.0),
        "timing field missing"
    );
    let lines: Vec<&str> = text.lines().collect();
    let masked: Vec<&str> = lines
        .iter()
        .copied()
        .filter(|l| !l.trim_start().starts_with("\"wall_s\""))
        .collect();
    assert_eq!(masked.len() + 1, lines.len(), "exactly one line masked");
    let md = std::fs::read_to_string(out.join("table1.md")).unwrap();
    let at = md
        .find("Wall time ")
        .expect("labelled wall time in table1.md");
    let end = at + md[at..].find(" s.").expect("end of the wall time");
    let md = format!("{}Wall time <masked>{}", &md[..at], &md[end..]);
    (masked.join("\n"), md)
}

#[test]
fn table1_json_depends_only_on_the_seed() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    synthetic_dataset(&data, 5, 9);
    let run = |name: &str, seed: u64, jobs: usize| {
        let out = dir.path().join(name);
        let t = std::time::Instant::now();
        cli_ok(&[
            "table1",
            "--data",
            &s(&data),
            "--out",
            &s(&out),
            "--folds",
            "3",
            "--seed",
            &seed.to_string(),
            "--jobs",
            &jobs.to_string(),
            "--quiet",
        ]);
        println!("table1 {name}: {:.1} s", t.elapsed().as_secs_f64());
        table1_outputs(&out)
    };
    let a = run("a", 7, 1);
    let b = run("b", 7, 2);
    assert!(
        a.0 == b.0,
        "table1.json differs between --jobs 1 and --jobs 2"
    );
    assert!(
        a.1 == b.1,
        "table1.md differs between --jobs 1 and --jobs 2"
    );
    let c = run("c", 8, 2);
    assert!(a.0 != c.0, "another seed gives the same table1.json");
}
