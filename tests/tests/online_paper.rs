//! The paper's long-hug observation (§V, Fig. 7) on the paper preset: "when there is
//! a long hug duration the phase velocity drops to 0 and the interaction essentially
//! halts, until the human partner withdraws their arms". Fig. 7 shows the phase
//! velocity at the *end* of each region, so the hold is judged over its last
//! `online::run::HOLD_END_WINDOW_S` (0.5 s) before the partner's release cue, against
//! the mean over the approach (walk start → squeeze).
//!
//! The paper preset is needed: the quick preset's 12-member model only slows the phase
//! in the hold (`online_quick::long_hug_holds_phase_during_the_hold_and_releases_after_the_partner`,
//! ignored with its figures). This test generates the reproduction's own dataset
//! (`hugbench generate --preset paper`, seed 2020: about 1.5–3 min on 2 cores in the
//! test profile) and runs the seen partner's six long hugs through the CLI.

use serde_json::Value;

/// Protocol indices of the seen partner's long hugs (the protocol lists the seen
/// partner first, long hugs first); checked against each trial's record below.
const SEEN_LONG_HUGS: [usize; 6] = [0, 1, 2, 3, 4, 5];

/// "Near 0": the end-of-hold velocity's magnitude as a share of the approach's, in the
/// median over the six trials (the threshold the quick test asks of the hold mean).
const HALTED_SHARE: f64 = 0.25;

fn run(args: &[&str]) {
    let mut all = vec!["hugbench"];
    all.extend_from_slice(args);
    benchmarks::cli::run_args(all).unwrap_or_else(|e| panic!("hugbench {args:?}: {e}"));
}

fn num(t: &Value, key: &str) -> f64 {
    t[key]
        .as_f64()
        .unwrap_or_else(|| panic!("trial {}: {key} missing or not a number", t["index"]))
}

#[test]
fn paper_long_hugs_halt_the_phase_by_the_end_of_the_hold_and_release_after_the_partner() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let out = dir.path().join("online");
    let (data, out) = (data.to_str().unwrap(), out.to_str().unwrap());
    run(&[
        "generate", "--preset", "paper", "--seed", "2020", "--out", data, "--quiet",
    ]);
    let mut args = vec!["online", "--data", data, "--out", out, "--quiet"];
    let indices: Vec<String> = SEEN_LONG_HUGS.iter().map(|i| i.to_string()).collect();
    for i in &indices {
        args.extend(["--trial", i.as_str()]);
    }
    run(&args);

    let json: Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("online/online.json")).unwrap())
            .unwrap();
    let trials = json["trials"].as_array().expect("trials");
    assert_eq!(trials.len(), SEEN_LONG_HUGS.len());
    let mut shares = Vec::new();
    for t in trials {
        assert_eq!(t["behaviour"], "standard_hug_long", "trial {}", t["index"]);
        assert_eq!(t["seen"], true, "trial {}", t["index"]);
        let end = num(t, "hold_end_phase_velocity_per_s");
        let hold = num(t, "hold_phase_velocity_per_s");
        let approach = num(t, "approach_phase_velocity_per_s");
        println!(
            "trial {}: phase velocity approach {approach:.4} /s, hold mean {hold:.4} /s, \
             last 0.5 s of the hold {end:.4} /s ({:.2} of the approach); released {} s after \
             the cue; success {}",
            t["index"],
            end / approach,
            t["release_delay_s"],
            t["success"]
        );
        assert!(
            approach > 0.0,
            "trial {}: the phase never advanced",
            t["index"]
        );
        shares.push((end / approach).abs());
        // Releases after the partner withdraws: it embraced, still held through the
        // partner's hold (median arm reading in the comfort band), and released within
        // the criterion's delay after the partner's release cue.
        for k in ["contact_both_arms", "comfort_band", "release"] {
            let c = &t["criteria"][k];
            assert_eq!(c["pass"], true, "trial {}: {k} {c}", t["index"]);
        }
    }
    let m = benchmarks::stats::median(&shares).unwrap();
    println!("median |end-of-hold velocity| share of the approach's: {m:.3}");
    assert!(
        m < HALTED_SHARE,
        "the phase does not halt by the end of the hold: median share {m:.3}"
    );
}
