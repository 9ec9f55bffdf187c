//! Running the trials: the paper protocol's list, the population list, one closed-loop
//! episode per trial (in parallel, each a pure function of its seed), and the
//! per-trial record.

use bip::PhaseEstimate;
use robots::RobotModel;
use serde::{Deserialize, Serialize};
use sim::episode::{Controller, EpisodeConfig, run_with_controller, stream};
use sim::partner::{Behaviour, TrialPlan};

use super::config::OnlineConfig;
use super::controller::{BipController, LoopMap, Tick, Traced};
use super::criteria::{Criterion, Geometry, Signals, judge};
use super::partners::OnlinePartner;
use super::train::Trained;
use crate::error::{Error, Result};
use crate::offline::derive_seed;

/// Random-stream purposes (from the master seed).
pub(crate) const STREAM_TRAIN: u64 = 0x4f4e_5452; // "ONTR"
pub(crate) const STREAM_TRIAL: u64 = 0x4f4e_5449; // "ONTI"
pub(crate) const STREAM_FILTER: u64 = 0x4f4e_4649; // "ONFI"
pub(crate) const STREAM_POPULATION: u64 = 0x4f4e_504f; // "ONPO"

/// Which list a trial belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrialSet {
    /// The paper's 3-partner protocol.
    Protocol,
    /// Population mode.
    Population,
}

/// One planned trial.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedTrial {
    /// Position in the run (seeds derive from it).
    pub index: usize,
    /// Protocol or population.
    pub set: TrialSet,
    /// Index into the partner list of its set.
    pub partner: usize,
    /// What the partner does.
    pub behaviour: Behaviour,
}

/// The paper protocol per partner: long hugs, short hugs, then each edge case; the
/// whole list `cfg.repeats` times (repeat-major, so the first repeat keeps the indices,
/// and hence the seeds, of a single run).
pub fn protocol_trials(cfg: &OnlineConfig, partners: usize) -> Vec<PlannedTrial> {
    let mut out = Vec::new();
    for p in (0..cfg.repeats.max(1)).flat_map(|_| 0..partners) {
        let mut add = |b: Behaviour, n: usize| {
            for _ in 0..n {
                out.push(PlannedTrial {
                    index: 0,
                    set: TrialSet::Protocol,
                    partner: p,
                    behaviour: b,
                });
            }
        };
        add(Behaviour::StandardHugLong, cfg.long_hugs);
        add(Behaviour::StandardHugShort, cfg.short_hugs);
        for b in Behaviour::EDGE_CASES {
            add(b, cfg.edge_trials);
        }
    }
    for (i, t) in out.iter_mut().enumerate() {
        t.index = i;
    }
    out
}

/// Population mode: one standard hug per partner, long and short alternating.
pub fn population_trials(first_index: usize, partners: usize) -> Vec<PlannedTrial> {
    (0..partners)
        .map(|p| PlannedTrial {
            index: first_index + p,
            set: TrialSet::Population,
            partner: p,
            behaviour: if p % 2 == 0 {
                Behaviour::StandardHugShort
            } else {
                Behaviour::StandardHugLong
            },
        })
        .collect()
}

/// Inferred (reference) against realised (measured) force of one arm, over the frames
/// in which the model asked that arm for force (mean reference over its 4 channels
/// above the retargeter's dead band). Realised channel force = the largest reading of
/// the channel's pads (what the retargeter matches); arm value = mean over channels.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmGap {
    /// Frames with a force demand.
    pub frames: usize,
    /// Mean inferred force (raw).
    pub inferred_raw: f64,
    /// Mean realised force (raw).
    pub realised_raw: f64,
    /// Mean of inferred − realised (raw).
    pub gap_raw: f64,
    /// Mean |inferred − realised| (raw).
    pub abs_gap_raw: f64,
    /// Mean over the same frames of the force the retargeter itself reported it could
    /// not realise (mean over the arm's 4 channels of `retarget::TickOutput::infeasible`,
    /// raw): the part of the gap a limit, the cap or the torso hold stopped.
    #[serde(default)]
    pub infeasible_raw: f64,
    /// Frames among `frames` in which any of the arm's channels was reported infeasible.
    #[serde(default)]
    pub infeasible_frames: usize,
}

/// The per-trial record written to `online.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialRecord {
    /// Position in the run.
    pub index: usize,
    /// Protocol or population.
    pub set: TrialSet,
    /// Partner name.
    pub partner: String,
    /// Partner seen in training.
    pub seen: bool,
    /// Behaviour (snake_case).
    pub behaviour: String,
    /// Episode seed.
    pub seed: u64,
    /// All criteria pass.
    pub success: bool,
    /// Names of the failed criteria.
    pub failed: Vec<String>,
    /// Every criterion: measured value, threshold, verdict.
    pub criteria: std::collections::BTreeMap<String, Criterion>,
    /// Largest raw reading of any sensor.
    pub max_force_raw: f64,
    /// The sensor that read `max_force_raw` first (manifest name).
    pub max_force_sensor: String,
    /// Time of that reading (s).
    pub max_force_t_s: f64,
    /// What pressed that sensor then: a partner segment (`Torso`, `LeftHand`, …),
    /// `other`, or `None` (nothing touched it: foam lag or the robot's own
    /// deformation); see `sim::episode::PeakContact`.
    pub max_force_pressed_by: Option<String>,
    /// The partner's phase then (snake_case).
    pub max_force_partner_phase: Option<String>,
    /// Largest reading the robot is answerable for: `max_force_raw` without what the
    /// partner's own arms pressed onto the chest and back pads (the `safety`
    /// criterion's value). Absent in files written before it existed.
    #[serde(default)]
    pub max_robot_force_raw: Option<f64>,
    /// The sensor that read it first, and what pressed that sensor then.
    #[serde(default)]
    pub max_robot_force_sensor: Option<String>,
    #[serde(default)]
    pub max_robot_force_pressed_by: Option<String>,
    /// Largest reference force the model asked (raw).
    pub max_reference_raw: f64,
    /// Share of the arms' contact force that landed on bare foam, which no sensor
    /// reads (`sim::episode::EpisodeSummary::unsensed_arm_share`); `None` if the arms
    /// touched nothing. Absent in files written before it existed.
    #[serde(default)]
    pub unsensed_arm_contact_share: Option<f64>,
    /// That share split by arm link (link name → share of the arms' contact force on
    /// that link's bare foam); links whose foam touched nothing are left out.
    #[serde(default)]
    pub unsensed_arm_contact_by_link: std::collections::BTreeMap<String, f64>,
    /// Partner release cue → robot release (s).
    pub release_delay_s: Option<f64>,
    /// Partner arm raise → robot arms raised (s).
    pub raise_delay_s: Option<f64>,
    /// Partner's squeeze start → the robot's first both-arm contact (s; negative: the
    /// robot touched first); standard hugs only. Absent in files written before it existed.
    #[serde(default)]
    pub contact_lag_s: Option<f64>,
    /// Share of the partner's hold (squeeze → release cue) in which the model asked
    /// more than the release threshold on some arm channel; standard hugs only (not a
    /// criterion: it tells a model that stopped asking while the partner still held from an
    /// embrace the robot could not realise). Absent in files written before it existed.
    #[serde(default)]
    pub hold_demand_share: Option<f64>,
    /// Simulated duration (s).
    pub duration_s: f64,
    /// Cut at the configured maximum length.
    pub timed_out: bool,
    /// Both arms below the raise fraction at the last frame (the robot lowered its arms
    /// again; not a success criterion, reported beside them).
    pub back_at_rest_at_end: bool,
    /// Mean phase velocity (phase / s) of the model from 1 s after the partner's squeeze
    /// to its release cue (paper §V: the phase holds during a long hug), and over the
    /// approach (walk start → squeeze) for scale. `None` without those events.
    pub hold_phase_velocity_per_s: Option<f64>,
    /// See `hold_phase_velocity_per_s`.
    pub approach_phase_velocity_per_s: Option<f64>,
    /// Mean phase velocity (phase / s) over the last [`HOLD_END_WINDOW_S`] before the
    /// partner's release cue (within the hold): paper Fig. 7 shows the velocity at the
    /// end of the hold, where it has dropped to 0. Absent in files written before it
    /// existed.
    #[serde(default)]
    pub hold_end_phase_velocity_per_s: Option<f64>,
    /// Phase estimate at the end.
    pub final_phase: f64,
    /// Frames whose filter update failed numerically.
    pub filter_failures: usize,
    /// Inferred vs realised force, left and right arm.
    pub force_gap: [ArmGap; 2],
    /// Partner stature (m) and its percentile within the partner's sex.
    pub stature_m: f64,
    /// See `stature_m`.
    pub stature_percentile: f64,
    /// What the robot did, in words.
    pub outcome: String,
}

/// Per arm link that touched anything, the share of the arms' contact force that
/// landed on its bare foam.
fn unsensed_by_link(
    s: &sim::episode::EpisodeSummary,
    robot: &robots::RobotModel,
) -> std::collections::BTreeMap<String, f64> {
    (0..s.foam_force_sum_by_link_n.len())
        .filter(|&l| l != robot.root() && s.foam_force_sum_by_link_n[l] > 0.0)
        .filter_map(|l| {
            Some((
                robot.links().get(l)?.name.clone(),
                s.unsensed_link_share(l)?,
            ))
        })
        .collect()
}

/// A trial with its traces (for the figures).
#[derive(Debug, Clone)]
pub struct TrialRun {
    /// The record.
    pub record: TrialRecord,
    /// Controller ticks.
    pub ticks: Vec<Tick>,
    /// Physical signals.
    pub signals: Signals,
    /// Raw sensor readings per frame.
    pub sensors: Vec<[u8; robots::SENSOR_COUNT]>,
    /// Measured channel forces per frame (largest reading of each channel's pads, raw).
    pub channel_force: Vec<[f64; 8]>,
    /// Reference force the retargeter reported it could not realise, per frame and
    /// channel (raw; see [`sim::episode::EpisodeOutput::infeasible`]).
    pub infeasible: Vec<[f64; 8]>,
    /// Partner's right-shoulder image y (pixels, NaN when missed) per frame: the
    /// distance cue of the paper's Fig. 7.
    pub shoulder_px: Vec<f64>,
    /// Partner ground truth.
    pub truth: sim::partner::GroundTruth,
    /// The episode recording (`sim::record`, with the model's phase estimate per
    /// frame), when the episode settings record frames (`hugbench online --record`).
    pub recording: Option<sim::record::Recording>,
}

/// Everything a trial needs that is shared by all trials.
pub struct TrialContext<'a> {
    pub robot: &'a RobotModel,
    pub trained: &'a Trained,
    pub map: &'a LoopMap,
    pub geometry: &'a Geometry,
    pub faults: &'a super::faults::FaultMask,
    pub cfg: &'a OnlineConfig,
    pub episode: &'a EpisodeConfig,
    pub seed: u64,
}

/// Largest raw reading of channel `c`'s pads (what the retargeter matches).
fn channel_reading(geo: &Geometry, raw: &[u8; robots::SENSOR_COUNT], c: usize) -> f64 {
    geo.channel_pads(c)
        .iter()
        .map(|&p| f64::from(raw[p]))
        .fold(0.0, f64::max)
}

fn arm_gaps(
    ticks: &[Tick],
    channel_force: &[[f64; 8]],
    infeasible: &[[f64; 8]],
    dead_band: f64,
) -> [ArmGap; 2] {
    std::array::from_fn(|a| {
        let mut g = ArmGap::default();
        for ((tick, real), inf) in ticks.iter().zip(channel_force).zip(infeasible) {
            let inferred: f64 = (0..4).map(|k| tick.reference_force[4 * a + k]).sum::<f64>() / 4.0;
            if inferred <= dead_band {
                continue;
            }
            let realised: f64 = real[4 * a..4 * a + 4].iter().sum::<f64>() / 4.0;
            g.frames += 1;
            g.inferred_raw += inferred;
            g.realised_raw += realised;
            g.gap_raw += inferred - realised;
            g.abs_gap_raw += (inferred - realised).abs();
            let arm_inf = &inf[4 * a..4 * a + 4];
            g.infeasible_raw += arm_inf.iter().sum::<f64>() / 4.0;
            g.infeasible_frames += usize::from(arm_inf.iter().any(|&v| v > 0.0));
        }
        if g.frames > 0 {
            let n = g.frames as f64;
            g.inferred_raw /= n;
            g.realised_raw /= n;
            g.gap_raw /= n;
            g.abs_gap_raw /= n;
            g.infeasible_raw /= n;
        }
        g
    })
}

/// Window (s) before the release cue over which `hold_end_phase_velocity_per_s` is
/// averaged: half a second, so one noisy frame does not decide it.
pub const HOLD_END_WINDOW_S: f64 = 0.5;

/// Mean phase velocity (phase / s) over ticks in [a, b); `None` when empty.
fn mean_velocity(ticks: &[Tick], a: f64, b: f64) -> Option<f64> {
    let v: Vec<f64> = ticks
        .iter()
        .filter(|t| t.t_s >= a && t.t_s < b)
        .map(|t| t.phase.velocity / sim::conventions::SAMPLE_DT)
        .collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// `contact_lag_s` of the protocol trials of `behaviour` that had both-arm contact
/// (trial order), for the medians online.md and the online sweep report.
pub fn protocol_contact_lags(trials: &[TrialRecord], behaviour: &str) -> Vec<f64> {
    trials
        .iter()
        .filter(|t| t.set == TrialSet::Protocol && t.behaviour == behaviour)
        .filter_map(|t| t.contact_lag_s)
        .collect()
}

/// Medians (phase / s) over the protocol's long hugs of `hold_phase_velocity_per_s`,
/// `hold_end_phase_velocity_per_s` and `approach_phase_velocity_per_s`, each over the
/// trials that have it; for online.md and the online sweep report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseVelocityMedians {
    /// Protocol long hugs.
    pub trials: usize,
    pub hold: Option<f64>,
    pub hold_end: Option<f64>,
    pub approach: Option<f64>,
}

/// See [`PhaseVelocityMedians`].
pub fn long_hug_phase_medians(trials: &[TrialRecord]) -> PhaseVelocityMedians {
    let long: Vec<&TrialRecord> = trials
        .iter()
        .filter(|t| t.set == TrialSet::Protocol && t.behaviour == "standard_hug_long")
        .collect();
    let med = |f: fn(&TrialRecord) -> Option<f64>| {
        crate::stats::median(&long.iter().filter_map(|t| f(t)).collect::<Vec<_>>()).ok()
    };
    PhaseVelocityMedians {
        trials: long.len(),
        hold: med(|t| t.hold_phase_velocity_per_s),
        hold_end: med(|t| t.hold_end_phase_velocity_per_s),
        approach: med(|t| t.approach_phase_velocity_per_s),
    }
}

/// A `hold_demand_share` below this counts as the model having stopped asking early.
pub const EARLY_DEMAND_SHARE: f64 = 0.5;

/// The force demand over the partner's hold, over the given trials that have a
/// `hold_demand_share` (the hugs with a hold); for online.md and the sweep report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldDemandSummary {
    pub trials: usize,
    /// Median `hold_demand_share` (`None` without trials).
    pub median_share: Option<f64>,
    /// Trials whose share is below [`EARLY_DEMAND_SHARE`].
    pub early: usize,
    /// Trials failing `comfort_band`, and those of them that stopped asking early.
    pub comfort_failures: usize,
    pub comfort_failures_early: usize,
}

/// See [`HoldDemandSummary`].
pub fn hold_demand_summary<'a>(
    trials: impl IntoIterator<Item = &'a TrialRecord>,
) -> HoldDemandSummary {
    let held: Vec<(f64, &TrialRecord)> = trials
        .into_iter()
        .filter_map(|t| t.hold_demand_share.map(|d| (d, t)))
        .collect();
    let comfort = |(_, t): &&(f64, &TrialRecord)| t.failed.iter().any(|f| f == "comfort_band");
    let early = |(d, _): &&(f64, &TrialRecord)| *d < EARLY_DEMAND_SHARE;
    HoldDemandSummary {
        trials: held.len(),
        median_share: crate::stats::median(&held.iter().map(|(d, _)| *d).collect::<Vec<_>>()).ok(),
        early: held.iter().filter(early).count(),
        comfort_failures: held.iter().filter(comfort).count(),
        comfort_failures_early: held.iter().filter(comfort).filter(early).count(),
    }
}

/// Runs one trial in closed loop and judges it.
pub fn run_trial(
    ctx: &TrialContext<'_>,
    plan: &PlannedTrial,
    partner: &OnlinePartner,
) -> Result<TrialRun> {
    let seed = derive_seed(ctx.seed, STREAM_TRIAL, plan.index as u64);
    let fseed = derive_seed(ctx.seed, STREAM_FILTER, plan.index as u64);
    let spec = &partner.spec;
    let context = |e: sim::Error| {
        Error::arg(
            format!("trial {} ({}, {})", plan.index, spec.name, plan.behaviour),
            e.to_string(),
        )
    };
    let run = |ctrl: &mut dyn Controller| {
        run_with_controller(ctx.robot, spec, plan.behaviour, ctx.episode, seed, ctrl)
            .map_err(context)
    };
    let (out, ticks) = if ctx.cfg.controller == "operator" {
        // The scripted teleoperator, seeded exactly as `sim::episode::run_episode` does.
        let op = sim::operator::ScriptedOperator::new(
            ctx.robot,
            &ctx.episode.operator,
            sim::episode::derive_seed(seed, stream::OPERATOR),
        )
        .map_err(context)?;
        let mut ctrl = Traced::new(op, ctx.robot);
        (run(&mut ctrl)?, ctrl.into_trace())
    } else {
        let mut ctrl = BipController::new(
            &ctx.trained.model,
            ctx.map.clone(),
            ctx.cfg.lookahead,
            ctx.cfg.finish_phase,
            fseed,
        )
        .with_faults(ctx.faults.clone());
        (run(&mut ctrl)?, ctrl.into_trace())
    };
    let signals = Signals::new(ctx.geometry, &out, &ticks);
    let plan_drawn = TrialPlan::draw(
        &spec.habits,
        plan.behaviour,
        sim::episode::derive_seed(seed, stream::PARTNER_TRIAL),
    );
    let truth = out.events.partner;
    let v = judge(
        &ctx.cfg.criteria,
        plan.behaviour,
        &truth,
        plan_drawn.pause_s,
        &signals,
        out.summary.timed_out,
    );
    let failed: Vec<String> = v
        .criteria
        .iter()
        .filter(|(_, c)| !c.pass)
        .map(|(k, _)| k.clone())
        .collect();
    let last: PhaseEstimate = ticks.last().map_or(
        PhaseEstimate {
            phase: 0.0,
            phase_std: 0.0,
            velocity: 0.0,
            velocity_std: 0.0,
        },
        |t| t.phase,
    );
    let channel_force: Vec<[f64; 8]> = out
        .sensors
        .iter()
        .map(|raw| std::array::from_fn(|c| channel_reading(ctx.geometry, raw, c)))
        .collect();
    let force_gap = arm_gaps(
        &ticks,
        &channel_force,
        &out.infeasible,
        ctx.episode.retarget.dead_band_raw,
    );
    // The episode's peak (first frame of the largest true reading); with every reading
    // 0, the first sensor at the first frame.
    let peak = out.summary.peak.as_ref();
    let (max_force_sensor, max_force_t_s) = match peak {
        Some(p) => (p.sensor.clone(), p.t_s),
        None if !out.sensors.is_empty() => (
            ctx.robot.sensors()[0].name.clone(),
            signals.t_s.first().copied().unwrap_or(0.0),
        ),
        None => (String::new(), 0.0),
    };
    let record = TrialRecord {
        index: plan.index,
        set: plan.set,
        partner: spec.name.clone(),
        seen: partner.seen,
        behaviour: plan.behaviour.as_str().into(),
        seed,
        success: v.success(),
        failed,
        criteria: v.criteria.clone(),
        max_force_raw: v.max_force_raw,
        max_force_sensor,
        max_force_t_s,
        max_force_pressed_by: peak.and_then(|p| p.pressed_by.clone()),
        max_force_partner_phase: peak.map(|p| p.partner_phase.as_str().to_string()),
        max_robot_force_raw: Some(v.max_robot_force_raw),
        max_robot_force_sensor: out.summary.robot_peak.as_ref().map(|p| p.sensor.clone()),
        max_robot_force_pressed_by: out
            .summary
            .robot_peak
            .as_ref()
            .and_then(|p| p.pressed_by.clone()),
        max_reference_raw: v.max_reference_raw,
        unsensed_arm_contact_share: out.summary.unsensed_arm_share(),
        unsensed_arm_contact_by_link: unsensed_by_link(&out.summary, ctx.robot),
        release_delay_s: v.release_delay_s,
        raise_delay_s: v.raise_delay_s,
        contact_lag_s: v.contact_lag_s,
        hold_demand_share: v.hold_demand_share,
        duration_s: out.summary.duration_s,
        timed_out: out.summary.timed_out,
        hold_phase_velocity_per_s: match (truth.squeeze_start_s, truth.release_start_s) {
            (Some(a), Some(b)) => mean_velocity(&ticks, a + 1.0, b),
            _ => None,
        },
        approach_phase_velocity_per_s: match (truth.walk_start_s, truth.squeeze_start_s) {
            (Some(a), Some(b)) => mean_velocity(&ticks, a, b),
            _ => None,
        },
        hold_end_phase_velocity_per_s: match (truth.squeeze_start_s, truth.release_start_s) {
            (Some(a), Some(b)) => mean_velocity(&ticks, a.max(b - HOLD_END_WINDOW_S), b),
            _ => None,
        },
        back_at_rest_at_end: signals.raise.last().is_some_and(|r| {
            r[0] < ctx.cfg.criteria.raised_fraction && r[1] < ctx.cfg.criteria.raised_fraction
        }),
        final_phase: last.phase,
        filter_failures: ticks.iter().filter(|t| t.update_failed).count(),
        force_gap,
        stature_m: spec.body.stature_m,
        stature_percentile: spec.body.stature_percentile(),
        outcome: v.outcome.clone(),
    };
    let shoulder_px = (0..out.pose.len())
        .map(|i| {
            if out.pose_conf[i][1] > 0.0 {
                out.pose[i][3]
            } else {
                f64::NAN
            }
        })
        .collect();
    let recording = match &out.records {
        Some(records) => {
            let description = format!(
                "online trial {} ({}): {} by {}, seed {seed}",
                plan.index, ctx.cfg.controller, plan.behaviour, spec.name
            );
            let mut rec =
                sim::record::Recording::from_episode(ctx.robot, ctx.episode, records, description)
                    .map_err(context)?;
            for (f, t) in rec.frames.iter_mut().zip(&ticks) {
                f.phase_estimate = Some(t.phase.phase as f32);
            }
            Some(rec)
        }
        None => None,
    };
    Ok(TrialRun {
        record,
        ticks,
        signals,
        channel_force,
        infeasible: out.infeasible,
        sensors: out.sensors,
        shoulder_px,
        truth,
        recording,
    })
}
