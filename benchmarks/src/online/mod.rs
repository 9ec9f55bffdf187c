//! The online evaluation (paper §IV-C, §V): no teleoperator — a trained BIP model
//! ([`BipController`]) observes the partner's keypoints and the robot's 61 sensors at
//! 30 Hz and drives the robot through the retargeting controller, against the seen
//! and novel partners of the paper protocol (6 long hugs, 6 short hugs and 2 of each
//! of the 5 edge cases per partner = 66 trials with 3 partners) and, in population
//! mode, against partners sampled across the anthropometric range. Success is judged
//! by objective criteria computed from the simulation ([`criteria`]).
//!
//! [`run_online`] is the library entry point; `hugbench online` wraps it, writing
//! `online.json`, `online.md` and the figures ([`write_outputs`]).

pub mod config;
pub mod controller;
pub mod criteria;
pub mod faults;
mod markdown;
pub mod partners;
mod plots;
pub mod run;
mod summary;
pub mod sweep;
pub mod train;

pub use config::{
    CriteriaConfig, ONLINE_KD_PER_TORQUE, ONLINE_PROCESS_NOISE, OnlineConfig, parse_variant,
};
pub use controller::{BipController, LoopMap, Tick};
pub use criteria::{Criterion, Geometry, Signals, Verdict, judge};
pub use faults::{FaultMask, FaultOutcome, FaultReport, Faults, faults_markdown};
pub use markdown::{online_markdown, teacher_comparison_markdown};
pub use partners::{OnlinePartner, population_partners, protocol_partners};
pub use run::{ArmGap, PlannedTrial, TrialRecord, TrialRun, TrialSet, run_trial};
pub use summary::{
    ForceGap, ModelInfo, OnlineResult, PAPER, PaperRates, PartnerInfo, PopulationResult, Rate,
    SuccessRates, Timings,
};
pub use train::{Trained, train};

use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;
use robots::RobotModel;
use sim::episode::EpisodeConfig;

use crate::dataset::Dataset;
use crate::error::{Error, Result};
use crate::progress::Progress;

/// File names written by [`write_outputs`].
pub const ONLINE_JSON: &str = "online.json";
/// See [`ONLINE_JSON`].
pub const ONLINE_MD: &str = "online.md";
/// Written by [`run_faults`].
pub const FAULTS_JSON: &str = "faults.json";
/// See [`FAULTS_JSON`].
pub const FAULTS_MD: &str = "faults.md";

/// A finished run: the JSON result and every trial's traces.
#[derive(Debug, Clone)]
pub struct OnlineRun {
    /// `online.json`.
    pub result: OnlineResult,
    /// Protocol trials with traces, in trial order.
    pub protocol: Vec<TrialRun>,
    /// Population trials with traces.
    pub population: Vec<TrialRun>,
    /// The model that drove the robot.
    pub trained: Trained,
}

/// The episode settings of the online trials: the configured ones, or those the
/// dataset's preset generated its demos with (so the partner starts where it did in
/// training), with the online durations.
pub fn episode_config(cfg: &OnlineConfig, data: &Dataset) -> Result<EpisodeConfig> {
    let mut ep = match &cfg.episode {
        Some(e) => e.clone(),
        None => {
            let preset = match data.manifest.preset.as_str() {
                "quick" => Some(crate::commands::Preset::Quick),
                "paper" => Some(crate::commands::Preset::Paper),
                _ => None,
            };
            match preset {
                Some(p) => crate::generate::Protocol::preset(p, data.manifest.seed, None)?.episode,
                None => EpisodeConfig::default(),
            }
        }
    };
    ep.retarget.hand_step_projection = cfg.hand_step_projection;
    ep.sim.kd_per_torque = cfg.kd_per_torque;
    ep.max_duration_s = cfg.max_duration_s;
    ep.tail_s = cfg.tail_s;
    ep.record_frames = cfg.record;
    ep.validate()
        .map_err(|e| Error::arg("online.episode", e.to_string()))?;
    Ok(ep)
}

/// Runs the online protocol: `model` (trained on `data`'s kept demos if `None`),
/// against `partners` (the paper protocol's seen + novel partners) and `population`
/// further sampled partners. Work runs in `pool`; the result (timings aside) does not
/// depend on its size. `progress` counts trials.
#[allow(clippy::too_many_arguments)]
pub fn run_online(
    data: &Dataset,
    model: Option<Trained>,
    partners: Vec<OnlinePartner>,
    population: usize,
    cfg: &OnlineConfig,
    seed: u64,
    pool: &rayon::ThreadPool,
    progress: &dyn Progress,
) -> Result<OnlineRun> {
    let t0 = Instant::now();
    cfg.validate()?;
    let variant = parse_variant(&cfg.variant)?;
    let robot = RobotModel::builtin().map_err(|e| Error::arg("robot model", e.to_string()))?;
    let trained = match model {
        Some(m) => m,
        None => train::train(
            data,
            variant,
            &cfg.bip,
            crate::offline::derive_seed(seed, run::STREAM_TRAIN, 0),
        )?,
    };
    let train_s = t0.elapsed().as_secs_f64();
    let map = LoopMap::new(&trained, &robot)?;
    let geometry = Geometry::new(&robot)?;
    let faults = cfg.faults.resolve(&robot)?;
    let episode = episode_config(cfg, data)?;
    let pop_partners = if population > 0 {
        population_partners(
            population,
            crate::offline::derive_seed(seed, run::STREAM_POPULATION, 0),
        )?
    } else {
        Vec::new()
    };
    let proto_plan = run::protocol_trials(cfg, partners.len());
    let pop_plan = run::population_trials(proto_plan.len(), pop_partners.len());
    let ctx = run::TrialContext {
        robot: &robot,
        trained: &trained,
        map: &map,
        geometry: &geometry,
        faults: &faults,
        cfg,
        episode: &episode,
        seed,
    };
    let mut all: Vec<(&PlannedTrial, &OnlinePartner)> = proto_plan
        .iter()
        .map(|t| (t, &partners[t.partner]))
        .chain(pop_plan.iter().map(|t| (t, &pop_partners[t.partner])))
        .collect();
    if !cfg.trials.is_empty() {
        if let Some(&bad) = cfg.trials.iter().find(|&&i| i >= all.len()) {
            return Err(Error::arg(
                "online.trials",
                format!(
                    "trial {bad} does not exist: this run has trials 0..{}",
                    all.len().saturating_sub(1)
                ),
            ));
        }
        all.retain(|(t, _)| cfg.trials.contains(&t.index));
    }
    progress.started(all.len() as u64);
    let t1 = Instant::now();
    let runs: Vec<Result<TrialRun>> = pool.install(|| {
        all.par_iter()
            .map(|(t, p)| {
                let r = run_trial(&ctx, t, p);
                progress.advanced(1, &format!("{} {}", p.spec.name, t.behaviour));
                r
            })
            .collect()
    });
    progress.finished();
    let trials_s = t1.elapsed().as_secs_f64();
    let mut protocol = Vec::new();
    let mut pop = Vec::new();
    for r in runs {
        let r = r?;
        match r.record.set {
            TrialSet::Protocol => protocol.push(r),
            TrialSet::Population => pop.push(r),
        }
    }
    let simulated_s: f64 = protocol
        .iter()
        .chain(&pop)
        .map(|r| r.record.duration_s)
        .sum();
    let mut result = summary::assemble(
        cfg,
        seed,
        &trained,
        &partners,
        &pop_partners,
        &protocol,
        &pop,
        Timings {
            wall_s: t0.elapsed().as_secs_f64(),
            train_s,
            trials_s,
            simulated_s,
            threads: pool.current_num_threads(),
        },
        geometry.back_pads(),
    )?;
    result.model.robot_mismatch = crate::dataset::robot_mismatch(data, &robot);
    Ok(OnlineRun {
        result,
        protocol,
        population: pop,
        trained,
    })
}

/// Writes `online.json`, `online.md` and the figures into `out`; returns the files.
pub fn write_outputs(run: &OnlineRun, out: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, "create directory", e))?;
    let json = out.join(ONLINE_JSON);
    let md = out.join(ONLINE_MD);
    crate::io::write_json(&json, &run.result)?;
    let mut files = vec![json];
    files.extend(plots::write_online_plots(run, out)?);
    crate::io::write_markdown(&md, &online_markdown(&run.result, ""))?;
    files.push(md);
    Ok(files)
}

/// Writes one CSV per trial into `out/traces/` (`<index>_<partner>_<behaviour>.csv`):
/// time, phase and phase-velocity mean and sd, measured joints, reference joints and
/// forces, and the criteria's per-frame signals.
pub fn write_traces(run: &OnlineRun, out: &Path) -> Result<Vec<PathBuf>> {
    use std::fmt::Write as _;
    let dir = out.join("traces");
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, "create directory", e))?;
    let mut files = Vec::new();
    for r in run.protocol.iter().chain(&run.population) {
        let mut s = String::from("t_s,phase,phase_sd,velocity_per_sample,velocity_sd");
        for k in 0..12 {
            let _ = write!(s, ",q{k}");
        }
        for k in 0..12 {
            let _ = write!(s, ",ref_q{k}");
        }
        for prefix in ["ref", "real", "infeasible"] {
            for c in robots::Channel::ALL {
                let _ = write!(s, ",{prefix}_{}", c.name());
            }
        }
        s.push_str(",raise_l,raise_r,closure_l,closure_r,arm_force_l,arm_force_r,max_sensor,hand_distance_m\n");
        let g = &r.signals;
        for (i, t) in r.ticks.iter().enumerate() {
            let p = &t.phase;
            let _ = write!(
                s,
                "{},{},{},{},{}",
                t.t_s, p.phase, p.phase_std, p.velocity, p.velocity_std
            );
            for v in t.q.iter().chain(&t.reference_q).chain(&t.reference_force) {
                let _ = write!(s, ",{v}");
            }
            for c in 0..8 {
                let real = r.channel_force.get(i).map_or(f64::NAN, |f| f[c]);
                let _ = write!(s, ",{real}");
            }
            for c in 0..8 {
                let inf = r.infeasible.get(i).map_or(f64::NAN, |f| f[c]);
                let _ = write!(s, ",{inf}");
            }
            if i < g.t_s.len() {
                let _ = write!(
                    s,
                    ",{},{},{},{},{},{},{},{}",
                    g.raise[i][0],
                    g.raise[i][1],
                    g.closure[i][0],
                    g.closure[i][1],
                    g.arm_force[i][0],
                    g.arm_force[i][1],
                    g.max_sensor[i],
                    g.hand_distance[i]
                );
            }
            s.push('\n');
        }
        let f = dir.join(format!(
            "{:03}_{}_{}.csv",
            r.record.index, r.record.partner, r.record.behaviour
        ));
        crate::io::write_atomic(&f, s.as_bytes())?;
        files.push(f);
    }
    Ok(files)
}

/// Writes each recorded trial (`OnlineConfig::record`) as
/// `out/episodes/<index>_<partner>_<behaviour>.jsonl` (`sim::record` format, with the
/// model's phase estimate per frame), which `hugbench render --episode` draws.
pub fn write_recordings(run: &OnlineRun, out: &Path) -> Result<Vec<PathBuf>> {
    let dir = out.join("episodes");
    let mut files = Vec::new();
    for r in run.protocol.iter().chain(&run.population) {
        let Some(rec) = &r.recording else { continue };
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, "create directory", e))?;
        let f = dir.join(format!(
            "{:03}_{}_{}.jsonl",
            r.record.index, r.record.partner, r.record.behaviour
        ));
        rec.write(&f)
            .map_err(|e| Error::invalid(&f, "recording", e.to_string()))?;
        files.push(f);
    }
    Ok(files)
}

/// Runs the protocol once per `(name, faults)` with the same model, partners and seed,
/// writing each run into `out/faults/<name>/` and the comparison into
/// `out/faults.json` and `out/faults.md`. `model`: trained on `data` if `None` (once).
#[allow(clippy::too_many_arguments)]
pub fn run_faults(
    data: &Dataset,
    model: Option<Trained>,
    partners: Vec<OnlinePartner>,
    population: usize,
    cfg: &OnlineConfig,
    faults: &[(String, Faults)],
    seed: u64,
    pool: &rayon::ThreadPool,
    progress: &dyn Progress,
    out: &Path,
) -> Result<FaultReport> {
    cfg.validate()?;
    let mut trained = match model {
        Some(m) => m,
        None => train::train(
            data,
            parse_variant(&cfg.variant)?,
            &cfg.bip,
            crate::offline::derive_seed(seed, run::STREAM_TRAIN, 0),
        )?,
    };
    let mut outcomes = Vec::new();
    for (name, f) in faults {
        let mut c = cfg.clone();
        c.faults = f.clone();
        let run = run_online(
            data,
            Some(trained),
            partners.clone(),
            population,
            &c,
            seed,
            pool,
            progress,
        )?;
        let rel = format!("faults/{name}");
        write_outputs(&run, &out.join(&rel))?;
        outcomes.push(FaultOutcome::of(name, f, &run, &rel));
        trained = run.trained;
    }
    let report = FaultReport {
        version: 1,
        seed,
        variant: trained.variant.label().into(),
        safety_cap_raw: cfg.criteria.safety_cap_raw,
        faults: outcomes,
    };
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, "create directory", e))?;
    crate::io::write_json(&out.join(FAULTS_JSON), &report)?;
    crate::io::write_markdown(&out.join(FAULTS_MD), &faults_markdown(&report))?;
    Ok(report)
}
