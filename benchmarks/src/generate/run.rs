//! Running the protocol: each demo simulated (in parallel, order-independent seeds),
//! judged, and written as soon as it is done; demos of an interrupted run in the same
//! directory are reused when their metadata matches.

use std::path::Path;
use std::time::Instant;

use nalgebra::DMatrix;
use rayon::prelude::*;
use robots::{Channel, RobotModel, Side, fingerprint};
use serde::Serialize;
use serde_json::{Value, json};
use sim::episode::{EpisodeOutput, EpisodeSummary, run_episode};

use super::criterion::KeepCriterion;
use super::protocol::{DemoPlan, Protocol};
use crate::dataset::{self, DemoRecord, DofNames, Manifest};
use crate::error::{Error, Result};
use crate::progress::Progress;

/// Version tag of the generator, stored in every demo's metadata; a resumed run only
/// reuses demos with the same tag.
pub const GENERATOR_VERSION: &str = "hugbench-generate-1";
/// File listing the participants, next to the manifest.
pub const PARTICIPANTS_FILE: &str = "partners.toml";

/// What a generation run did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GenerateReport {
    pub demos: usize,
    pub kept: usize,
    pub dropped: usize,
    /// Demos taken over from an earlier, interrupted run.
    pub reused: usize,
    /// Mean length of all demos (s).
    pub mean_length_s: f64,
    /// Simulated seconds generated in this run (reused demos excluded).
    pub simulated_s: f64,
    /// Wall time of this run (s).
    pub wall_s: f64,
    /// Fraction of kept demos in which each sensor read contact at least once.
    pub sensor_contact_fraction: Vec<(String, f64)>,
    /// Fraction of all frames of kept demos in which each sensor read contact (how
    /// sparse the data is, per sensor).
    pub sensor_contact_frame_fraction: Vec<(String, f64)>,
    /// Threads of the pool that ran the demos.
    pub threads: usize,
}

impl GenerateReport {
    /// Simulated seconds per wall second per thread (timing, not a result).
    pub fn real_time_factor_per_thread(&self) -> f64 {
        self.simulated_s / self.wall_s.max(1e-9) / self.threads.max(1) as f64
    }
}

/// The dataset's column names for `model`.
pub fn dof_names(model: &RobotModel) -> DofNames {
    let joints = Side::ALL
        .iter()
        .flat_map(|s| (1..=6).map(move |k| format!("{}_joint{k}", s.name())))
        .collect();
    DofNames {
        pose: dataset::pose_dof_names(),
        sensors: model.sensors().iter().map(|s| s.name.clone()).collect(),
        joints,
        operator: Channel::ALL.iter().map(|c| c.name()).collect(),
    }
}

fn config_fingerprint(p: &Protocol) -> Result<String> {
    let text =
        serde_json::to_string(&p.episode).map_err(|e| Error::arg("episode", e.to_string()))?;
    Ok(fingerprint(&format!("{GENERATOR_VERSION}|{text}")))
}

fn spec_fingerprint(spec: &sim::partner::PartnerSpec) -> Result<String> {
    let text = serde_json::to_string(spec).map_err(|e| Error::arg("partner", e.to_string()))?;
    Ok(fingerprint(&text))
}

fn matrix<const N: usize, T: Copy + nalgebra::Scalar>(rows: &[[T; N]]) -> DMatrix<T> {
    DMatrix::from_fn(rows.len(), N, |r, c| rows[r][c])
}

/// The record of a simulated demo on `model`.
pub fn demo_record(
    model: &RobotModel,
    p: &Protocol,
    plan: &DemoPlan,
    out: &EpisodeOutput,
    criterion: &KeepCriterion,
) -> Result<DemoRecord> {
    let part = &p.participants[plan.participant];
    let (kept, reason) = criterion.judge(&out.summary);
    let meta = json!({
        "generator": GENERATOR_VERSION,
        "seed": plan.seed,
        "config_fingerprint": config_fingerprint(p)?,
        "partner_fingerprint": spec_fingerprint(&part.spec)?,
        "robot_fingerprint": model.fingerprint(),
        "partner": serde_json::to_value(&part.spec).map_err(|e| Error::arg("partner", e.to_string()))?,
        "seen": part.seen,
        "events": serde_json::to_value(out.events).map_err(|e| Error::arg("events", e.to_string()))?,
        "summary": serde_json::to_value(&out.summary).map_err(|e| Error::arg("summary", e.to_string()))?,
    });
    Ok(DemoRecord {
        id: plan.id.clone(),
        participant: part.spec.name.clone(),
        behaviour: plan.behaviour.as_str().to_string(),
        kept,
        reason,
        pose: matrix(&out.pose),
        pose_conf: matrix(&out.pose_conf),
        sensors: matrix(&out.sensors),
        joints: matrix(&out.joints),
        operator: matrix(&out.operator),
        meta,
    })
}

/// Whether a demo found on disk is exactly what this run would generate. A demo
/// without a `robot_fingerprint` (written before it was recorded) is simulated again:
/// which robot description made it is not known.
fn reusable(model: &RobotModel, p: &Protocol, plan: &DemoPlan, rec: &DemoRecord) -> Result<bool> {
    let part = &p.participants[plan.participant];
    let m = &rec.meta;
    Ok(rec.participant == part.spec.name
        && rec.behaviour == plan.behaviour.as_str()
        && m.get("seed").and_then(Value::as_u64) == Some(plan.seed)
        && m.get("generator").and_then(Value::as_str) == Some(GENERATOR_VERSION)
        && m.get("config_fingerprint").and_then(Value::as_str)
            == Some(config_fingerprint(p)?.as_str())
        && m.get("partner_fingerprint").and_then(Value::as_str)
            == Some(spec_fingerprint(&part.spec)?.as_str())
        && m.get("robot_fingerprint").and_then(Value::as_str) == Some(model.fingerprint()))
}

/// The episode summary stored in a demo's metadata; `None` if it is missing or does
/// not parse (the demo is then simulated again).
fn stored_summary(rec: &DemoRecord) -> Option<EpisodeSummary> {
    serde_json::from_value(rec.meta.get("summary")?.clone()).ok()
}

/// Run options that do not change the dataset's arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GenerateOptions {
    /// Also write each demo's episode recording (`demos/<id>/episode.jsonl`,
    /// `dataset::RECORDING_FILE`), for `hugbench render`.
    pub record: bool,
}

/// Simulates (or reuses) one demo and writes it.
fn one_demo(
    dir: &Path,
    model: &RobotModel,
    p: &Protocol,
    plan: &DemoPlan,
    criterion: &KeepCriterion,
    opts: GenerateOptions,
) -> Result<(DemoRecord, bool, f64)> {
    let recording = dataset::demo_dir(dir, &plan.id).join(dataset::RECORDING_FILE);
    // A demo is reused only with its recording when one is asked for.
    if let Ok(mut rec) = dataset::load_demo(dir, &plan.id)
        && reusable(model, p, plan, &rec)?
        && (!opts.record || sim::record::Recording::read(&recording).is_ok())
        && let Some(summary) = stored_summary(&rec)
    {
        // The keep criterion is not in the fingerprint (it changes no array): judge
        // the stored summary again, so a changed `[keep]` applies to reused demos.
        let (kept, reason) = criterion.judge(&summary);
        if kept != rec.kept || reason != rec.reason {
            rec.kept = kept;
            rec.reason = reason;
            dataset::write_demo(dir, &rec)?;
        }
        return Ok((rec, true, 0.0));
    }
    let part = &p.participants[plan.participant];
    let what = || format!("demo {} ({})", plan.id, part.spec.name);
    // Recording frames costs memory only; the arrays are the same either way (the
    // fingerprint keeps `record_frames` as configured).
    let mut episode = p.episode.clone();
    episode.record_frames |= opts.record;
    let out = run_episode(model, &part.spec, plan.behaviour, &episode, plan.seed)
        .map_err(|e| Error::arg(what(), e.to_string()))?;
    let rec = demo_record(model, p, plan, &out, criterion)?;
    dataset::write_demo(dir, &rec)?;
    if opts.record
        && let Some(frames) = &out.records
    {
        let description = format!(
            "hugbench generate: demo {}, participant {}, behaviour {}, seed {}",
            plan.id,
            part.spec.name,
            plan.behaviour.as_str(),
            plan.seed
        );
        sim::record::Recording::from_episode(model, &episode, frames, description)
            .and_then(|r| r.write(&recording))
            .map_err(|e| Error::arg(what(), format!("recording: {e}")))?;
    }
    Ok((rec, false, out.summary.duration_s))
}

/// Generates the protocol's dataset into `dir` inside `pool`. The manifest is removed
/// first and written last; `partners.toml` lists every participant.
pub fn generate(
    dir: &Path,
    model: &RobotModel,
    p: &Protocol,
    criterion: &KeepCriterion,
    pool: &rayon::ThreadPool,
    progress: &dyn Progress,
) -> Result<GenerateReport> {
    generate_with(
        dir,
        model,
        p,
        criterion,
        GenerateOptions::default(),
        pool,
        progress,
    )
}

/// [`generate`] with options (e.g. episode recordings).
pub fn generate_with(
    dir: &Path,
    model: &RobotModel,
    p: &Protocol,
    criterion: &KeepCriterion,
    opts: GenerateOptions,
    pool: &rayon::ThreadPool,
    progress: &dyn Progress,
) -> Result<GenerateReport> {
    let t0 = Instant::now();
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create", e))?;
    dataset::mark_incomplete(dir)?;
    crate::io::write_toml(&dir.join(PARTICIPANTS_FILE), &p.participants_file())?;
    let plans = p.demos();
    progress.started(plans.len() as u64);
    let results: Vec<Result<(DemoRecord, bool, f64)>> = pool.install(|| {
        plans
            .par_iter()
            .map(|plan| {
                let r = one_demo(dir, model, p, plan, criterion, opts);
                progress.advanced(1, &plan.id);
                r
            })
            .collect()
    });
    progress.finished();
    let mut demos = Vec::with_capacity(results.len());
    let (mut reused, mut simulated) = (0, 0.0);
    for r in results {
        let (rec, was_reused, sim_s) = r?;
        reused += was_reused as usize;
        simulated += sim_s;
        demos.push(rec);
    }
    let manifest = Manifest {
        version: dataset::FORMAT_VERSION,
        seed: p.seed,
        preset: p.preset.clone(),
        dofs: dof_names(model),
        demos: demos.iter().map(DemoRecord::entry).collect(),
    };
    dataset::write_manifest(dir, &manifest)?;
    let mut r = report(model, &demos, reused, simulated, t0.elapsed().as_secs_f64());
    r.threads = pool.current_num_threads();
    Ok(r)
}

fn report(
    model: &RobotModel,
    demos: &[DemoRecord],
    reused: usize,
    simulated_s: f64,
    wall_s: f64,
) -> GenerateReport {
    let kept: Vec<&DemoRecord> = demos.iter().filter(|d| d.kept).collect();
    let n = kept.len().max(1) as f64;
    let sensor_contact_fraction = model
        .sensors()
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let touched = kept
                .iter()
                .filter(|d| {
                    d.sensors
                        .column(i)
                        .iter()
                        .any(|&v| v >= sim::episode::CONTACT_RAW)
                })
                .count();
            (s.name.clone(), touched as f64 / n)
        })
        .collect();
    let kept_frames: usize = kept.iter().map(|d| d.frames()).sum();
    let sensor_contact_frame_fraction = model
        .sensors()
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let on: usize = kept
                .iter()
                .map(|d| {
                    d.sensors
                        .column(i)
                        .iter()
                        .filter(|&&v| v >= sim::episode::CONTACT_RAW)
                        .count()
                })
                .sum();
            (s.name.clone(), on as f64 / kept_frames.max(1) as f64)
        })
        .collect();
    let frames: usize = demos.iter().map(|d| d.frames()).sum();
    GenerateReport {
        demos: demos.len(),
        kept: kept.len(),
        dropped: demos.len() - kept.len(),
        reused,
        mean_length_s: frames as f64
            / demos.len().max(1) as f64
            / sim::conventions::SAMPLE_HZ as f64,
        simulated_s,
        wall_s,
        sensor_contact_fraction,
        sensor_contact_frame_fraction,
        threads: 1,
    }
}
