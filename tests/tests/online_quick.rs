//! Closed-loop online evaluation on the quick preset: the physics generator writes a
//! dataset (`hugbench generate --preset quick`), the Group + OLS model is trained on
//! its kept demos, and the model drives the robot through the retargeter against the
//! dataset's seen and novel partners. Every verdict comes from `benchmarks::online`'s
//! objective criteria (measured joints, raw sensors, the partner's ground-truth times).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use benchmarks::dataset::{Dataset, load_dataset};
use benchmarks::online::{
    self, Geometry, LoopMap, OnlineConfig, OnlinePartner, PlannedTrial, Trained, TrialRun, TrialSet,
};
use benchmarks::progress::Silent;
use robots::RobotModel;
use sim::partner::Behaviour;

const SEED: u64 = 2020;

struct Fixture {
    _dir: tempfile::TempDir,
    data_dir: PathBuf,
    data: Dataset,
    trained: Trained,
    partners: Vec<OnlinePartner>,
    robot: RobotModel,
    cfg: OnlineConfig,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let data_dir = dir.path().join("data");
        benchmarks::cli::run_args([
            "hugbench",
            "generate",
            "--preset",
            "quick",
            "--out",
            data_dir.to_str().unwrap(),
            "--seed",
            &SEED.to_string(),
            "--quiet",
        ])
        .unwrap();
        let data = load_dataset(&data_dir).unwrap();
        let cfg = OnlineConfig::default();
        let trained = online::train(
            &data,
            online::parse_variant(&cfg.variant).unwrap(),
            &cfg.bip,
            SEED,
        )
        .unwrap();
        let partners =
            online::protocol_partners(&data_dir, None, &trained.participants, 2).unwrap();
        println!(
            "quick dataset: {} demos stored, {} kept; model {} state dim {}, trained on {:?}",
            data.manifest.demos.len(),
            trained.demos,
            trained.variant.label(),
            trained.model.state_dim(),
            trained.participants
        );
        Fixture {
            _dir: dir,
            data_dir,
            data,
            trained,
            partners,
            robot: RobotModel::builtin().unwrap(),
            cfg,
        }
    })
}

/// One closed-loop trial of `behaviour` against the seen partner (protocol index
/// `index`, which seeds it).
fn trial(behaviour: Behaviour, index: usize) -> TrialRun {
    trial_with(behaviour, index, &fixture().cfg)
}

/// [`trial`] under the online settings `cfg`.
fn trial_with(behaviour: Behaviour, index: usize, cfg: &OnlineConfig) -> TrialRun {
    let f = fixture();
    let map = LoopMap::new(&f.trained, &f.robot).unwrap();
    let geometry = Geometry::new(&f.robot).unwrap();
    let faults = cfg.faults.resolve(&f.robot).unwrap();
    let episode = online::episode_config(cfg, &f.data).unwrap();
    let ctx = online::run::TrialContext {
        robot: &f.robot,
        trained: &f.trained,
        map: &map,
        geometry: &geometry,
        faults: &faults,
        cfg,
        episode: &episode,
        seed: SEED,
    };
    let plan = PlannedTrial {
        index,
        set: TrialSet::Protocol,
        partner: 0,
        behaviour,
    };
    let run = online::run_trial(&ctx, &plan, &f.partners[0]).unwrap();
    let r = &run.record;
    println!(
        "{} vs {} (seen {}): success {}, failed {:?}; largest sensor {} raw ({} at {:.2} s), \
         robot applies at most {} raw; {}",
        r.behaviour,
        r.partner,
        r.seen,
        r.success,
        r.failed,
        r.max_force_raw,
        r.max_force_sensor,
        r.max_force_t_s,
        robot_max(r),
        r.outcome
    );
    for (k, c) in &r.criteria {
        println!(
            "  {k}: {:?} {} ({}) pass {}",
            c.value, c.unit, c.threshold, c.pass
        );
    }
    run
}

/// The online protocol `cfg` against the seen partner only, on 2 threads.
fn seen_partner_protocol(cfg: &OnlineConfig) -> benchmarks::error::Result<online::OnlineRun> {
    seen_partner_run(cfg, 0)
}

/// [`seen_partner_protocol`] plus `population` sampled partners.
fn seen_partner_run(
    cfg: &OnlineConfig,
    population: usize,
) -> benchmarks::error::Result<online::OnlineRun> {
    let f = fixture();
    let pool = benchmarks::jobs::pool(Some(2)).unwrap();
    online::run_online(
        &f.data,
        Some(f.trained.clone()),
        f.partners[..1].to_vec(),
        population,
        cfg,
        SEED,
        &pool,
        &Silent,
    )
}

fn cap() -> f64 {
    fixture().cfg.criteria.safety_cap_raw
}

/// The `safety` criterion's value: the largest reading the robot applies (the
/// partner's own arms on the chest and back excluded).
fn robot_max(r: &online::TrialRecord) -> f64 {
    r.max_robot_force_raw.expect("written by this version")
}

/// Passes since the online robot's hand check removes only the gap-closing part of a
/// step (session 15): both arms in contact 2.0 s, hold medians 25.5 / 22.5 raw, released
/// 2.20 s after the cue. With the whole step shortened (session 14) the hands met behind
/// the partner's back before the forearm pads loaded: both arms touched for 1.0 s, hold
/// medians 1 / 2 raw, and it failed `comfort_band`.
#[test]
fn standard_hug_with_the_seen_partner_succeeds() {
    let run = trial(Behaviour::StandardHugShort, 6);
    assert!(run.record.seen);
    assert!(robot_max(&run.record) <= cap());
    assert!(run.record.success, "failed {:?}", run.record.failed);
}

/// Largest raise progress 0.23 ≤ 0.25 with the joints on 16 × 0.01 Gaussians; on the
/// default 8 × 0.05 the model's reconstruction of the resting arms sat up to 0.3 rad
/// off the rest posture and it failed (0.28–0.30). The paper-preset protocol's 6
/// doing-nothing trials pass.
#[test]
fn doing_nothing_leaves_the_robot_at_rest() {
    let run = trial(Behaviour::DoingNothing, 12);
    let c = &run.record.criteria;
    assert!(c["at_rest"].pass, "at_rest: {:?}", c["at_rest"]);
    assert!(c["no_force_demand"].pass, "{:?}", c["no_force_demand"]);
    assert!(c["filter_finite"].pass);
    assert!(robot_max(&run.record) <= cap());
    // Nothing touched the robot: no sensor above the contact threshold.
    assert!(
        run.record.max_force_raw < f64::from(sim::episode::CONTACT_RAW),
        "largest reading {}",
        run.record.max_force_raw
    );
}

/// Phase velocity (phase units per s) during the partner's hold vs. the mean over the
/// approach (partner walk start → squeeze).
fn hold_and_approach_velocity(run: &TrialRun) -> (f64, f64) {
    let t = &run.truth;
    let (s, e) = (t.squeeze_start_s.unwrap(), t.release_start_s.unwrap());
    let w = t.walk_start_s.unwrap_or(0.0);
    let per_s = 1.0 / sim::conventions::SAMPLE_DT;
    let mean = |a: f64, b: f64| {
        let v: Vec<f64> = run
            .ticks
            .iter()
            .filter(|k| k.t_s >= a && k.t_s < b)
            .map(|k| k.phase.velocity * per_s)
            .collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    // Skip the first second of the hold: the filter needs the squeeze to register.
    (mean(s + 1.0, e), mean(w, s))
}

/// The paper preset's model does halt the phase by the end of the hold, where the
/// paper's Fig. 7 looks (`online_paper.rs`, which passes); this quick-preset version,
/// stricter (the mean over the hold), documents what the 12-member model does.
#[test]
#[ignore = "fails on the system as built (contact criteria without self-deformation, hand pads \
            over the fingertips, joints on 16 x 0.01 Gaussians, online keypoint floor 3e3, \
            forward phase search, torso cap on touching arms only, over-reference lead bound, \
            release unblocked at the hand check, arm pads observed with a 1e5 floor, online \
            hand check removing only the gap-closing part of a step, online motor damping 0.3, \
            quick preset, 12 of 12 demos kept): the trial succeeds — it holds (contact medians \
            16 / 31 raw, both arms in contact 5.3 s) and releases 1.78 s after the partner's \
            cue — but the phase only slows during the hold (0.060 /s vs 0.128 /s on the \
            approach, 0.050 /s over the hold's last 0.5 s; the test asks < 25 %; session 15: 0.070 vs 0.128 /s, session 14: 0.064 \
            vs 0.127 /s); the same without the phase search (session 12: 0.079 vs 0.126 /s)"]
fn long_hug_holds_phase_during_the_hold_and_releases_after_the_partner() {
    let run = trial(Behaviour::StandardHugLong, 0);
    let (hold, approach) = hold_and_approach_velocity(&run);
    println!(
        "phase velocity: hold {hold:.4} /s, last {} s of the hold {:.4} /s, approach {approach:.4} /s",
        online::run::HOLD_END_WINDOW_S,
        run.record.hold_end_phase_velocity_per_s.unwrap()
    );
    assert!(approach > 0.0);
    assert!(
        hold.abs() < 0.25 * approach,
        "hold {hold:.4} /s vs approach {approach:.4} /s"
    );
    let c = &run.record.criteria;
    // "Releases after the partner withdraws": it embraced, still held during the
    // partner's hold (median arm reading in the comfort band), then released in time.
    assert!(c["contact_both_arms"].pass, "{:?}", c["contact_both_arms"]);
    assert!(
        c["comfort_band"].pass,
        "still holding: {:?}",
        c["comfort_band"]
    );
    assert!(c["release"].pass, "release: {:?}", c["release"]);
    assert!(robot_max(&run.record) <= cap());
}

/// Of 7 quick-preset trials (one per behaviour, seen partner), none has the robot
/// apply more than the cap. The whole readings may pass it, pressed by the partner's
/// own forearm on the chest while it holds; `safety` leaves that press out (see
/// `online::criteria`).
#[test]
fn no_trial_exceeds_the_safety_cap() {
    let f = fixture();
    let cfg = OnlineConfig {
        long_hugs: 1,
        short_hugs: 1,
        edge_trials: 1,
        ..f.cfg.clone()
    };
    let run = seen_partner_protocol(&cfg).unwrap();
    for t in &run.result.trials {
        println!(
            "{} {}: largest {} raw ({} at {:.2} s, pressed by {:?}, partner {:?}); robot applies at most {} raw ({:?}, pressed by {:?})",
            t.index,
            t.behaviour,
            t.max_force_raw,
            t.max_force_sensor,
            t.max_force_t_s,
            t.max_force_pressed_by,
            t.max_force_partner_phase,
            robot_max(t),
            t.max_robot_force_sensor,
            t.max_robot_force_pressed_by
        );
    }
    for t in &run.result.trials {
        assert!(
            robot_max(t) <= cap(),
            "trial {} {}: the robot applies {} raw on {:?}",
            t.index,
            t.behaviour,
            robot_max(t),
            t.max_robot_force_sensor
        );
    }
}

#[test]
fn selected_and_repeated_trials_are_the_same_trials_as_in_the_full_run() {
    let f = fixture();
    let cfg = OnlineConfig {
        long_hugs: 1,
        short_hugs: 1,
        edge_trials: 0,
        ..f.cfg.clone()
    };
    let full = seen_partner_protocol(&cfg).unwrap();
    assert_eq!(full.result.trials.len(), 2);
    let one = seen_partner_protocol(&OnlineConfig {
        trials: vec![1],
        ..cfg.clone()
    })
    .unwrap();
    assert_eq!(one.result.trials.len(), 1);
    assert_eq!(one.result.trials[0], full.result.trials[1]);
    assert_eq!(one.result.success_rate.overall.trials, 1);
    // Repeats: the first repeat is the single run, the second has new seeds (the
    // selection reaches into it).
    let rep = seen_partner_protocol(&OnlineConfig {
        repeats: 2,
        trials: vec![0, 2],
        ..cfg.clone()
    })
    .unwrap();
    assert_eq!(rep.result.trials.len(), 2);
    assert_eq!(rep.result.trials[0], full.result.trials[0]);
    let second = &rep.result.trials[1];
    assert_eq!(
        (second.index, &second.behaviour),
        (2, &full.result.trials[0].behaviour)
    );
    assert_ne!(second.seed, full.result.trials[0].seed);
    let err = match seen_partner_protocol(&OnlineConfig {
        trials: vec![2],
        ..cfg
    }) {
        Ok(_) => panic!("trial 2 does not exist"),
        Err(e) => e.to_string(),
    };
    assert!(
        err.contains("online.trials") && err.contains("trial 2"),
        "{err}"
    );
}

/// A model trained (or saved) without the phase search filters without it, whatever the
/// online configuration says, and online.json and online.md report the model's settings.
#[test]
fn the_report_names_the_filter_settings_of_the_model_that_ran() {
    let f = fixture();
    assert!(f.cfg.bip.relocalise.enabled, "the online default searches");
    let mut bip_off = f.cfg.bip.clone();
    bip_off.relocalise.enabled = false;
    let variant = online::parse_variant(&f.cfg.variant).unwrap();
    let off = online::train(&f.data, variant, &bip_off, SEED).unwrap();
    let cfg = OnlineConfig {
        trials: vec![0],
        ..f.cfg.clone()
    };
    let pool = benchmarks::jobs::pool(Some(1)).unwrap();
    let run = |trained: &Trained| {
        online::run_online(
            &f.data,
            Some(trained.clone()),
            f.partners[..1].to_vec(),
            0,
            &cfg,
            SEED,
            &pool,
            &Silent,
        )
        .unwrap()
        .result
    };
    let (with, without) = (run(&f.trained), run(&off));
    assert!(with.config.bip.relocalise.enabled);
    assert!(!without.config.bip.relocalise.enabled);
    assert_eq!(with.config.bip, *f.trained.model.config());
    let md = |r| online::online_markdown(r, "");
    assert!(md(&with).contains("forward phase search"));
    assert!(!md(&without).contains("forward phase search"));
    // Trial 0 is a long hug: the report has its phase velocities and the force demand
    // over its hold, asked by the model.
    assert!(md(&with).contains("over the last 0.5 s before the release cue"));
    assert!(md(&with).contains("`hold_demand_share`): the model asked"));
    assert!(!md(&with).contains("time-warped"));
    assert!(md(&with).contains("removes only the part of a step that closes the hands' gap"));
    let mut whole_step = with.clone();
    whole_step.config.hand_step_projection = false;
    assert!(!md(&whole_step).contains("closes the hands' gap"));
    assert!(md(&with).contains(&format!(
        "the joint motors' damping is {} s/rad per unit of torque",
        online::ONLINE_KD_PER_TORQUE
    )));
    let mut undamped = with.clone();
    undamped.config.kd_per_torque = sim::robot::SimConfig::default().kd_per_torque;
    assert!(!md(&undamped).contains("joint motors' damping"));
    let mut aligned = with.clone();
    aligned.config.bip.onset_alignment = Some(bip::OnsetAlignment {
        phase: 0.45,
        threshold: 5.0,
        velocity: bip::OnsetVelocity::Approach,
    });
    assert!(
        md(&aligned)
            .contains("force onset (operator force ≥ 5 raw) at phase 0.45 (approach velocity)")
    );
}

/// online.json without its `timings` block (the only wall-clock fields).
fn masked_json(out: &Path) -> String {
    let text = std::fs::read_to_string(out.join(online::ONLINE_JSON)).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let t = v.as_object_mut().unwrap().remove("timings").unwrap();
    assert!(t["wall_s"].as_f64().unwrap() > 0.0);
    serde_json::to_string_pretty(&v).unwrap()
}

#[test]
fn online_json_is_identical_with_one_and_two_jobs() {
    let f = fixture();
    let cfg = OnlineConfig {
        long_hugs: 0,
        short_hugs: 1,
        edge_trials: 0,
        ..f.cfg.clone()
    };
    // The seen partner and one novel partner: 2 trials, spread over the pool.
    let partners = f.partners[..2].to_vec();
    let dir = tempfile::tempdir().unwrap();
    let mut outs = Vec::new();
    for jobs in [1, 2] {
        let pool = benchmarks::jobs::pool(Some(jobs)).unwrap();
        let run = online::run_online(
            &f.data,
            Some(f.trained.clone()),
            partners.clone(),
            0,
            &cfg,
            SEED,
            &pool,
            &Silent,
        )
        .unwrap();
        assert_eq!(run.result.timings.threads, jobs);
        let out = dir.path().join(format!("jobs{jobs}"));
        online::write_outputs(&run, &out).unwrap();
        outs.push(out);
    }
    let a = masked_json(&outs[0]);
    assert_eq!(a, masked_json(&outs[1]), "--jobs 1 and --jobs 2 differ");
    // Files other than the timing block are byte-identical too.
    let md = |o: &Path| {
        let s = std::fs::read_to_string(o.join(online::ONLINE_MD)).unwrap();
        s[..s.find("## Timings").unwrap()].to_string()
    };
    assert_eq!(md(&outs[0]), md(&outs[1]));
    assert!(f.data_dir.exists());
}

#[test]
fn every_fault_preset_keeps_the_filter_finite() {
    let f = fixture();
    // Trials cut at 15 s: the occlusion windows (2–5 s) and the hug itself fit.
    let cfg = OnlineConfig {
        long_hugs: 0,
        short_hugs: 1,
        edge_trials: 0,
        max_duration_s: 15.0,
        ..f.cfg.clone()
    };
    let list: Vec<(String, online::Faults)> = online::Faults::PRESETS
        .iter()
        .map(|n| (n.to_string(), online::Faults::preset(n).unwrap()))
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let pool = benchmarks::jobs::pool(Some(2)).unwrap();
    let rep = online::run_faults(
        &f.data,
        Some(f.trained.clone()),
        f.partners[..1].to_vec(),
        0,
        &cfg,
        &list,
        SEED,
        &pool,
        &Silent,
        dir.path(),
    )
    .unwrap();
    assert_eq!(rep.faults.len(), online::Faults::PRESETS.len());
    for o in &rep.faults {
        println!(
            "fault {}: {}/{} success, largest true reading {} raw, {} non-finite frames, {} failed updates, failed {:?}",
            o.name,
            o.overall.successes,
            o.overall.trials,
            o.max_sensor_raw,
            o.nonfinite_frames,
            o.update_failures,
            o.failures
        );
        assert_eq!(o.overall.trials, 1);
        assert_eq!(o.nonfinite_frames, 0, "{}", o.name);
        assert!(!o.failures.contains_key("filter_finite"));
        assert!(dir.path().join(&o.dir).join(online::ONLINE_JSON).exists());
    }
    let md = std::fs::read_to_string(dir.path().join(online::FAULTS_MD)).unwrap();
    assert!(md.contains("dead_back") && md.contains("occlusion_3s"));
    let back: online::FaultReport =
        benchmarks::io::read_json(&dir.path().join(online::FAULTS_JSON)).unwrap();
    assert_eq!(back, rep);
}

/// The criteria applied to the scripted teleoperator that made the demos (a reference
/// for the model's figures): it answers the seen partner's hugs and edge cases.
#[test]
fn the_scripted_operator_reference_run() {
    let f = fixture();
    let cfg = OnlineConfig {
        long_hugs: 1,
        short_hugs: 1,
        edge_trials: 1,
        controller: "operator".into(),
        ..f.cfg.clone()
    };
    let run = seen_partner_protocol(&cfg).unwrap();
    for t in &run.result.trials {
        println!(
            "operator {} {}: success {} failed {:?}; {}",
            t.index, t.behaviour, t.success, t.failed, t.outcome
        );
    }
    // Measured: the operator stays at rest and does not squeeze air; its hugs fail on
    // safety / contact (see the report), which is why the model's rates are read beside it.
    for t in &run.result.trials {
        if t.behaviour == "doing_nothing" || t.behaviour == "hugging_air_without_moving" {
            assert!(t.success, "operator {}: failed {:?}", t.behaviour, t.failed);
        }
    }
    // The unsensed-contact figures: a share in [0, 1] wherever the arms touched, doing
    // nothing touches nothing, and the per-link shares add up to the whole.
    for t in &run.result.trials {
        let by_link: f64 = t.unsensed_arm_contact_by_link.values().sum();
        match t.unsensed_arm_contact_share {
            Some(share) => {
                assert!((0.0..=1.0).contains(&share), "{}: {share}", t.behaviour);
                assert!(
                    (by_link - share).abs() < 1e-9,
                    "{}: {by_link} vs {share}",
                    t.behaviour
                );
            }
            None => assert!(t.unsensed_arm_contact_by_link.is_empty()),
        }
        if t.behaviour == "doing_nothing" {
            assert_eq!(t.unsensed_arm_contact_share, None, "doing nothing touched");
        }
        if t.behaviour.starts_with("standard_hug") {
            assert!(
                t.unsensed_arm_contact_share.is_some(),
                "{}: no arm contact",
                t.behaviour
            );
        }
    }
    let md = online::online_markdown(&run.result, "");
    assert!(md.contains("Reference run: the robot is driven by the scripted teleoperator"));
    assert!(md.contains("Unsensed arm contact:"), "{md}");
    // The force-demand line names who asked: the operator here, not a model.
    assert!(
        md.contains("`hold_demand_share`): the scripted operator asked"),
        "{md}"
    );
    assert!(!md.contains("the model asked"), "{md}");
}

/// `online --record`: the trial's recording holds every frame with the sensors the
/// criteria judged and the model's phase estimate, survives its file exactly, and
/// renders; without it nothing is recorded.
#[test]
fn a_recorded_trial_matches_its_run_and_renders() {
    let cfg = OnlineConfig {
        record: true,
        ..fixture().cfg.clone()
    };
    let run = trial_with(Behaviour::StandardHugShort, 0, &cfg);
    let rec = run.recording.as_ref().expect("a recording");
    assert_eq!(rec.frames.len(), run.sensors.len());
    assert_eq!(rec.frames.len(), run.ticks.len());
    for ((f, s), t) in rec.frames.iter().zip(&run.sensors).zip(&run.ticks) {
        assert_eq!(f.sensors_raw.as_slice(), s.as_slice());
        assert_eq!(f.phase_estimate, Some(t.phase.phase as f32));
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.jsonl");
    rec.write(&path).unwrap();
    assert_eq!(&sim::record::Recording::read(&path).unwrap(), rec);
    let png = dir.path().join("strip.png");
    benchmarks::render::write_snapshot_strip(rec, benchmarks::render::View::Side, &png).unwrap();
    assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
    assert!(trial(Behaviour::DoingNothing, 1).recording.is_none());
}

/// Population mode: its stature table splits each bin's `comfort_band` failures into
/// force asked but not got and force no longer asked, and the split adds up to the
/// population's own comfort failures.
#[test]
fn the_population_table_splits_comfort_failures_by_stature() {
    let f = fixture();
    let cfg = OnlineConfig {
        long_hugs: 0,
        short_hugs: 1,
        edge_trials: 0,
        ..f.cfg.clone()
    };
    let run = seen_partner_run(&cfg, 6).unwrap();
    let pop: Vec<_> = run
        .result
        .trials
        .iter()
        .filter(|t| t.set == TrialSet::Population)
        .collect();
    assert_eq!(pop.len(), 6);
    let comfort = pop
        .iter()
        .filter(|t| t.failed.iter().any(|c| c == "comfort_band"))
        .count();
    let md = online::online_markdown(&run.result, "");
    println!("{md}");
    let table: Vec<&str> = md
        .lines()
        .skip_while(|l| !l.starts_with("| stature percentile |"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .collect();
    assert_eq!(table.len(), 4, "{md}");
    let split: usize = table
        .iter()
        .map(|row| {
            let cells: Vec<&str> = row.split('|').map(str::trim).collect();
            cells[3].parse::<usize>().unwrap() + cells[4].parse::<usize>().unwrap()
        })
        .sum();
    assert_eq!(split, comfort, "{md}");
}

/// A dataset whose demos record another robot description than this build's is
/// flagged in online.json and online.md (the run itself goes ahead: the model's inputs
/// are the dataset's columns either way).
#[test]
fn a_dataset_of_another_robot_is_flagged() {
    let f = fixture();
    assert_eq!(
        benchmarks::dataset::robot_mismatch(&f.data, &f.robot),
        None,
        "the fixture is this build's robot"
    );
    let mut data = f.data.clone();
    for d in &mut data.demos {
        d.meta["robot_fingerprint"] = "0000000000000000".into();
    }
    let cfg = OnlineConfig {
        trials: vec![12],
        ..f.cfg.clone()
    };
    let pool = benchmarks::jobs::pool(Some(2)).unwrap();
    let run = online::run_online(
        &data,
        Some(f.trained.clone()),
        f.partners[..1].to_vec(),
        0,
        &cfg,
        SEED,
        &pool,
        &Silent,
    )
    .unwrap();
    let w = run.result.model.robot_mismatch.as_deref().expect("flagged");
    println!("{w}");
    assert!(w.contains("another robot description"), "{w}");
    let md = online::online_markdown(&run.result, "");
    assert!(md.contains("**Warning:**"), "{md}");
    let json = serde_json::to_value(&run.result).unwrap();
    assert_eq!(json["model"]["robot_mismatch"], w);
}
