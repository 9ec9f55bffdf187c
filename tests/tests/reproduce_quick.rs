//! End to end: dataset → table1 → online → report through the CLI: on the quick
//! preset's synthetic fixture (`--synthetic`: Table I determinism and baseline, online
//! not run), and on the physics generator (dataset, Table I and the closed-loop online
//! protocol, same-seed determinism of every JSON but its timing fields).

use std::path::Path;

use benchmarks::cli::run_args;
use benchmarks::offline::Table1Result;

fn reproduce(out: &Path, seed: u64, jobs: usize) {
    let out_s = out.to_str().unwrap().to_string();
    let seed_s = seed.to_string();
    let jobs_s = jobs.to_string();
    run_args([
        "hugbench",
        "reproduce",
        "--out",
        &out_s,
        "--preset",
        "quick",
        "--synthetic",
        "--seed",
        &seed_s,
        "--jobs",
        &jobs_s,
        "--quiet",
    ])
    .unwrap();
}

/// table1.json (parsed strictly into the result type) with its timing field zeroed.
fn table(out: &Path) -> Table1Result {
    let mut t: Table1Result = benchmarks::io::read_json(&out.join("table1/table1.json")).unwrap();
    assert!(t.wall_s > 0.0);
    t.wall_s = 0.0;
    t
}

/// The file bytes with the `"wall_s": ...` line removed (byte-level determinism).
fn table_bytes(out: &Path) -> String {
    let text = std::fs::read_to_string(out.join("table1/table1.json")).unwrap();
    text.lines()
        .filter(|l| !l.trim_start().starts_with("\"wall_s\""))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn quick_reproduction_is_complete_beats_the_baseline_and_is_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        dir.path().join("a"),
        dir.path().join("b"),
        dir.path().join("c"),
    );
    reproduce(&a, 7, 2);
    reproduce(&b, 7, 2);
    reproduce(&c, 7, 1);
    let ta = table(&a);
    assert_eq!(ta, table(&b), "two runs with the same seed differ");
    assert_eq!(ta, table(&c), "--jobs 1 and --jobs 2 differ");
    assert_eq!(table_bytes(&a), table_bytes(&b));
    assert_eq!(table_bytes(&a), table_bytes(&c));

    let names: Vec<&str> = ta.variants.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["All", "MIFS", "Group", "Group + OLS"]);
    assert_eq!(ta.folds, 5);
    assert_eq!(ta.baseline.name, "training mean trajectory");
    assert_eq!(ta.look_aheads, ["0.00", "0.05", "0.10"]);
    for key in ["0.00", "0.05", "0.10"] {
        for metric in ["joints", "left", "right"] {
            let base = ta.baseline.mae[key].get(metric).unwrap();
            assert!(base.is_finite() && base > 0.0);
            for v in ta.variants.iter().chain(&ta.forecast.variants) {
                let e = v.mae[key].get(metric).unwrap();
                assert!(e.is_finite() && e > 0.0, "{} {key} {metric}: {e}", v.name);
                assert_eq!(v.per_demo[key].get(metric).len(), ta.demos);
                if key == "0.00" {
                    // The reference at t vs truth at t: inference must beat the fixed script.
                    assert!(e < base, "{} {metric}: {e} vs baseline {base}", v.name);
                }
            }
            assert!(names.contains(&ta.marks.best[key][metric].as_str()));
            assert!(ta.marks.worse_than_best[key].contains_key(metric));
            assert!(ta.forecast.marks.best[key].contains_key(metric));
        }
    }
    assert!(
        ta.variants
            .iter()
            .all(|v| v.state_dim.is_some_and(|d| d > 2))
    );

    for f in ["fig6_lookahead", "fig7_phase", "mae_lookahead"] {
        let png = std::fs::read(a.join(format!("table1/{f}.png"))).unwrap();
        assert_eq!(&png[..4], b"\x89PNG", "{f}.png");
        let svg = std::fs::read_to_string(a.join(format!("table1/{f}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("<text"),
            "{f}.svg has no text"
        );
    }
    let md = std::fs::read_to_string(a.join("table1/table1.md")).unwrap();
    assert!(
        md.contains("Group + OLS") && md.contains("(0.180)"),
        "paper numbers missing:\n{md}"
    );
    let report = std::fs::read_to_string(a.join("report.md")).unwrap();
    assert!(report.contains("hugbench reproduce --out"));
    assert!(report.contains("NOT the physics simulation"));
    assert!(report.contains("Online evaluation") && report.contains("Not run"));
    assert!(report.contains("table1/fig6_lookahead.png"));
}

#[test]
fn table1_on_a_missing_dataset_is_one_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let err = run_args(["hugbench", "table1", "--data", d, "--out", d]).unwrap_err();
    let line = benchmarks::cli::error_line("table1", &err);
    assert!(
        line.contains("manifest.json") && !line.contains('\n'),
        "{line}"
    );
}

/// `reproduce` on the physics generator (no `--synthetic`) with `extra` arguments.
fn reproduce_physics(out: &Path, seed: u64, jobs: usize, extra: &[&str]) {
    let out_s = out.to_str().unwrap().to_string();
    let seed_s = seed.to_string();
    let jobs_s = jobs.to_string();
    let mut args = vec![
        "hugbench",
        "reproduce",
        "--out",
        &out_s,
        "--preset",
        "quick",
        "--seed",
        &seed_s,
        "--jobs",
        &jobs_s,
        "--quiet",
    ];
    args.extend_from_slice(extra);
    if let Err(e) = run_args(args) {
        panic!("{}", benchmarks::cli::error_line("reproduce", &e));
    }
}

/// A JSON file with the named top-level timing fields removed.
fn masked(path: &Path, timing: &[&str]) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for k in timing {
        v.as_object_mut().unwrap().remove(*k).unwrap();
    }
    serde_json::to_string_pretty(&v).unwrap()
}

/// Checks a physics reproduction in `a` against `b` (same seed): table1.json and
/// online.json identical but for their timing fields, report.md with the online
/// section and figures.
fn check_physics(a: &Path, b: &Path) {
    let same = |what: &str, x: String, y: String| {
        if let Some((i, (l, r))) = x
            .lines()
            .zip(y.lines())
            .enumerate()
            .find(|(_, (l, r))| l != r)
        {
            panic!(
                "{what} differs between same-seed runs at line {}: `{l}` vs `{r}`",
                i + 1
            );
        }
        assert_eq!(
            x.lines().count(),
            y.lines().count(),
            "{what} lengths differ"
        );
    };
    let t1 = |o: &Path| masked(&o.join("table1/table1.json"), &["wall_s"]);
    same("table1.json", t1(a), t1(b));
    let on = |o: &Path| masked(&o.join("online/online.json"), &["timings"]);
    same("online.json", on(a), on(b));
    let r: benchmarks::online::OnlineResult =
        benchmarks::io::read_json(&a.join("online/online.json")).unwrap();
    let s = &r.success_rate;
    println!(
        "physics quick reproduction: {} kept demos; online {}/{} (seen {}/{}, novel {}/{}); failures {:?}",
        r.model.demos,
        s.overall.successes,
        s.overall.trials,
        s.seen.successes,
        s.seen.trials,
        s.novel.successes,
        s.novel.trials,
        s.failures
    );
    assert!(!r.trials.is_empty());
    assert_eq!(r.partners.iter().filter(|p| p.seen).count(), 1);
    let report = std::fs::read_to_string(a.join("report.md")).unwrap();
    assert!(!report.contains("NOT the physics simulation"));
    assert!(
        !report.contains("Not run"),
        "online stage not run:\n{report}"
    );
    assert!(report.contains("| overall |") && report.contains("82 % (54/66)"));
    for f in ["fig7_online_phase", "fig8_edge_cases", "fig9_force_gap"] {
        assert!(
            report.contains(&format!("online/{f}.png")),
            "{f} not linked"
        );
        let png = std::fs::read(a.join(format!("online/{f}.png"))).unwrap();
        assert_eq!(&png[..4], b"\x89PNG", "{f}.png");
    }
    assert!(report.contains("hugbench online --data"));
    // The teacher's reference: the scripted operator on the same protocol trials, its
    // rates in the report's comparison table, its own files deterministic too.
    let op = |o: &Path| masked(&o.join("online_operator/online.json"), &["timings"]);
    same("online_operator/online.json", op(a), op(b));
    let t: benchmarks::online::OnlineResult =
        benchmarks::io::read_json(&a.join("online_operator/online.json")).unwrap();
    assert_eq!(t.config.controller, "operator");
    let key = |x: &benchmarks::online::OnlineResult| -> Vec<(usize, String, String, u64)> {
        x.trials
            .iter()
            .map(|k| (k.index, k.partner.clone(), k.behaviour.clone(), k.seed))
            .collect()
    };
    assert_eq!(key(&t), key(&r), "the operator ran other trials");
    let (m, o) = (&r.success_rate.overall, &t.success_rate.overall);
    let row = format!(
        "| overall | {:.0} % ({}/{};",
        100.0 * m.rate.unwrap(),
        m.successes,
        m.trials
    );
    let line = report
        .lines()
        .skip_while(|l| !l.starts_with("### The scripted operator on the same trials"))
        .find(|l| l.starts_with(&row))
        .unwrap_or_else(|| panic!("no `{row}` row in the operator comparison:\n{report}"));
    assert!(
        line.contains(&format!("({}/{};", o.successes, o.trials)),
        "{line}"
    );
    let both = r
        .trials
        .iter()
        .zip(&t.trials)
        .filter(|(x, y)| x.success && y.success)
        .count();
    assert!(
        report.contains(&format!("both succeed in {both}, ")),
        "trial-by-trial line:\n{report}"
    );
    assert!(report.contains("--controller operator"));
    // Snapshot strips (paper Fig. 5): a standard hug, a long hug and an edge case, each
    // linked from the report, a real PNG, and a recording identical between the runs.
    for name in ["standard_hug", "long_hug", "edge_case_hugging_the_air"] {
        for view in ["side", "top"] {
            let rel = format!("snapshots/{name}/strip_{view}.png");
            assert!(report.contains(&rel), "{rel} not linked");
            let png = std::fs::read(a.join(&rel)).unwrap();
            assert_eq!(&png[..4], b"\x89PNG", "{rel}");
        }
        let ep = format!("snapshots/{name}/episode.jsonl");
        let rec = sim::record::Recording::read(&a.join(&ep)).unwrap();
        assert!(rec.frames.len() > 30, "{ep}: {} frames", rec.frames.len());
        assert_eq!(
            std::fs::read(a.join(&ep)).unwrap(),
            std::fs::read(b.join(&ep)).unwrap(),
            "{ep} differs"
        );
    }
}

/// Config of the physics runs: a shortened online protocol (the seen partner only, 1
/// long hug, 1 short hug, 1 of each edge case, trials cut at 15 s) so the test stays
/// short.
const SHORT_ONLINE: &str = "[online]\nlong_hugs = 1\nshort_hugs = 1\nedge_trials = 1\nnovel_partners = 0\nmax_duration_s = 15.0\n";

/// The quick preset end to end on the physics generator: `generate --preset quick`,
/// Table I (5 folds) and the (shortened) online protocol, twice with the same seed and
/// different `--jobs`.
#[test]
fn physics_quick_reproduction_is_complete_and_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("short.toml");
    std::fs::write(&cfg, SHORT_ONLINE).unwrap();
    let cfg_s = cfg.to_str().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    reproduce_physics(&a, 7, 2, &["--config", cfg_s]);
    reproduce_physics(&b, 7, 1, &["--config", cfg_s]);
    check_physics(&a, &b);
}

/// `reproduce --partners` hands the file to the generator: a damaged file is one error
/// naming it before anything is generated; it cannot be combined with `--synthetic`.
#[test]
fn reproduce_with_a_bad_partner_file_names_it_and_writes_no_data() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("partners.toml");
    std::fs::write(&bad, "[[partner]]\nname = \"x\"\nstature_m = 0.3\n").unwrap();
    let out = dir.path().join("out");
    let (out_s, bad_s) = (out.to_str().unwrap(), bad.to_str().unwrap());
    let e = run_args([
        "hugbench",
        "reproduce",
        "--out",
        out_s,
        "--preset",
        "quick",
        "--partners",
        bad_s,
        "--quiet",
    ])
    .unwrap_err();
    let line = benchmarks::cli::error_line("reproduce", &e);
    assert!(line.contains("partners.toml"), "{line}");
    assert!(!out.join("data/manifest.json").exists());
    assert!(
        run_args([
            "hugbench",
            "reproduce",
            "--out",
            out_s,
            "--synthetic",
            "--partners",
            bad_s
        ])
        .is_err(),
        "--partners with --synthetic was accepted"
    );
}
