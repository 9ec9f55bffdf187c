//! `online.json`: trials, success rates with Wilson intervals, the force-realisation
//! gap, the population block, and the paper's figures for comparison.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use sim::partner::Behaviour;

use super::config::OnlineConfig;
use super::partners::OnlinePartner;
use super::run::{ArmGap, TrialRecord, TrialRun};
use super::train::Trained;
use crate::error::Result;
use crate::stats::{Interval, wilson_interval};

/// The paper's online results (§V): successes / trials.
pub const PAPER: PaperRates = PaperRates {
    overall: (54, 66),
    novel: (35, 44),
    seen: (19, 22),
};

/// Successes and trials, as the paper reports them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PaperRates {
    /// All 66 hugs.
    pub overall: (u64, u64),
    /// The 2 novel participants.
    pub novel: (u64, u64),
    /// The participant seen in training.
    pub seen: (u64, u64),
}

/// A success rate with its 95 % Wilson interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rate {
    pub successes: u64,
    pub trials: u64,
    /// successes / trials (`null` without trials).
    pub rate: Option<f64>,
    /// 95 % Wilson score interval (`null` without trials).
    pub wilson95: Option<Interval>,
}

impl Rate {
    /// The rate of `successes` out of `trials`.
    pub fn new(successes: u64, trials: u64) -> Result<Rate> {
        if trials == 0 {
            return Ok(Rate {
                successes,
                trials,
                rate: None,
                wilson95: None,
            });
        }
        Ok(Rate {
            successes,
            trials,
            rate: Some(successes as f64 / trials as f64),
            wilson95: Some(wilson_interval(successes, trials, 0.95)?),
        })
    }

    fn of<'a>(trials: impl Iterator<Item = &'a TrialRecord>) -> Result<Rate> {
        let (mut s, mut n) = (0, 0);
        for t in trials {
            n += 1;
            s += u64::from(t.success);
        }
        Rate::new(s, n)
    }
}

/// Success rates of the protocol trials.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuccessRates {
    pub overall: Rate,
    pub seen: Rate,
    pub novel: Rate,
    /// Standard hugs (long + short) only.
    pub standard: Rate,
    /// Edge cases only.
    pub edge_cases: Rate,
    pub by_behaviour: BTreeMap<String, Rate>,
    pub by_partner: BTreeMap<String, Rate>,
    /// How often each criterion failed, per behaviour.
    pub failures: BTreeMap<String, BTreeMap<String, u64>>,
}

/// The gap between the force the model inferred and the force the robot realised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceGap {
    /// Definition of the numbers.
    pub definition: String,
    /// Frame-weighted over the hug trials (standard and both delays), left and right.
    pub arms: [ArmGap; 2],
    /// The trial of the Fig. 9 analogue: the hug trial with the largest left-arm gap
    /// among those with back contact (any hug trial if none had).
    pub figure_trial: Option<usize>,
    /// Its left-arm gap.
    pub figure_gap: Option<ArmGap>,
    /// Pearson correlation, over that trial, between the inferred left-arm force and the
    /// largest back reading (how strongly the back drives the inferred arm force).
    pub figure_back_correlation: Option<f64>,
}

/// Population mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PopulationResult {
    pub partners: usize,
    pub rate: Rate,
    /// Rates by stature percentile bin (`<5`, `5-50`, `50-95`, `>95`).
    pub by_stature: BTreeMap<String, Rate>,
    pub failures: BTreeMap<String, u64>,
}

/// A partner of the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartnerInfo {
    pub name: String,
    pub seen: bool,
    pub source: String,
    pub sex: String,
    pub stature_m: f64,
    pub weight_kg: f64,
    pub stature_percentile: f64,
}

/// Wall-clock figures: the only fields that differ between runs with the same seed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timings {
    /// Whole run (s).
    pub wall_s: f64,
    /// Training (s).
    pub train_s: f64,
    /// All trials (s).
    pub trials_s: f64,
    /// Simulated time over all trials (s).
    pub simulated_s: f64,
    /// Worker threads.
    pub threads: usize,
}

/// The model that drove the robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelInfo {
    pub variant: String,
    pub demos: usize,
    pub state_dim: usize,
    pub ensemble: usize,
    pub trained_on: Vec<String>,
    /// Set when the dataset's demos were simulated with another robot description
    /// than the one this run drove ([`crate::dataset::robot_mismatch`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot_mismatch: Option<String>,
}

/// `online.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OnlineResult {
    pub version: u32,
    pub seed: u64,
    pub lookahead: f64,
    pub model: ModelInfo,
    pub partners: Vec<PartnerInfo>,
    /// Protocol trials, then population trials.
    pub trials: Vec<TrialRecord>,
    pub success_rate: SuccessRates,
    pub paper: PaperRates,
    pub force_realisation_gap: ForceGap,
    pub population: Option<PopulationResult>,
    /// The run's settings; `bip` is the model's own configuration (the variant's features,
    /// groups and OLS on the online base; a loaded model's as it was saved).
    pub config: OnlineConfig,
    /// Wall-clock figures (vary between runs; everything else is a function of the seed).
    pub timings: Timings,
}

/// The behaviours whose trials include a hug.
pub fn is_hug(b: &str) -> bool {
    [
        Behaviour::StandardHugLong,
        Behaviour::StandardHugShort,
        Behaviour::DelayBeforeHugging,
        Behaviour::DelayAfterRaisingArms,
    ]
    .iter()
    .any(|x| x.as_str() == b)
}

fn info(p: &OnlinePartner) -> PartnerInfo {
    PartnerInfo {
        name: p.spec.name.clone(),
        seen: p.seen,
        source: p.source.clone(),
        sex: format!("{:?}", p.spec.body.sex).to_lowercase(),
        stature_m: p.spec.body.stature_m,
        weight_kg: p.spec.body.weight_kg,
        stature_percentile: p.spec.body.stature_percentile(),
    }
}

/// Pearson correlation of the common prefix (`None` below 3 points or without spread).
pub fn pearson(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len().min(y.len());
    if n < 3 {
        return None;
    }
    let mx = x[..n].iter().sum::<f64>() / n as f64;
    let my = y[..n].iter().sum::<f64>() / n as f64;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for i in 0..n {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx).powi(2);
        syy += (y[i] - my).powi(2);
    }
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

/// Index (into `runs`) of the Fig. 9 trial: the hug trial with the largest left-arm gap
/// among those in which a back pad (`back`) read contact (the paper's figure shows an
/// arm force driven by a back sensor); without such a trial, among all hug trials.
pub fn figure9_trial(runs: &[TrialRun], back: &[usize]) -> Option<usize> {
    let best = |need_back: bool| {
        runs.iter()
            .enumerate()
            .filter(|(_, r)| is_hug(&r.record.behaviour) && r.record.force_gap[0].frames > 0)
            .filter(|(_, r)| {
                !need_back
                    || back_max(r, back)
                        .iter()
                        .any(|&v| v >= f64::from(sim::episode::CONTACT_RAW))
            })
            .max_by(|a, b| {
                a.1.record.force_gap[0]
                    .gap_raw
                    .total_cmp(&b.1.record.force_gap[0].gap_raw)
            })
            .map(|(i, _)| i)
    };
    best(true).or_else(|| best(false))
}

/// The largest back reading per frame of a trial.
pub fn back_max(run: &TrialRun, back: &[usize]) -> Vec<f64> {
    run.sensors
        .iter()
        .map(|s| back.iter().map(|&p| f64::from(s[p])).fold(0.0, f64::max))
        .collect()
}

/// Mean inferred left-arm force per frame.
pub fn left_inferred(run: &TrialRun) -> Vec<f64> {
    run.ticks
        .iter()
        .map(|t| t.reference_force[..4].iter().sum::<f64>() / 4.0)
        .collect()
}

fn force_gap(protocol: &[TrialRun], back: &[usize]) -> ForceGap {
    let mut arms = [ArmGap::default(); 2];
    for r in protocol.iter().filter(|r| is_hug(&r.record.behaviour)) {
        for (a, g) in arms.iter_mut().enumerate() {
            let t = r.record.force_gap[a];
            let n = t.frames as f64;
            g.frames += t.frames;
            g.inferred_raw += t.inferred_raw * n;
            g.realised_raw += t.realised_raw * n;
            g.gap_raw += t.gap_raw * n;
            g.abs_gap_raw += t.abs_gap_raw * n;
            g.infeasible_raw += t.infeasible_raw * n;
            g.infeasible_frames += t.infeasible_frames;
        }
    }
    for g in arms.iter_mut() {
        if g.frames > 0 {
            let n = g.frames as f64;
            g.inferred_raw /= n;
            g.realised_raw /= n;
            g.gap_raw /= n;
            g.abs_gap_raw /= n;
            g.infeasible_raw /= n;
        }
    }
    let fig = figure9_trial(protocol, back);
    ForceGap {
        definition: "per arm, over frames where the mean reference force of the arm's 4 channels exceeds the \
                     retargeter's dead band: inferred = that mean reference, realised = mean over the 4 channels \
                     of the largest pad reading of each channel (raw counts); gap = inferred − realised; \
                     infeasible = the mean force the retargeter reported it could not realise (after the joint, \
                     speed and torque limits, the hand clearance and the task priorities the pad pressed at less \
                     than half the commanded speed, or the force cap or torso hold stopped it), and the frames in \
                     which it reported any"
            .into(),
        arms,
        figure_trial: fig.map(|i| protocol[i].record.index),
        figure_gap: fig.map(|i| protocol[i].record.force_gap[0]),
        figure_back_correlation: fig
            .and_then(|i| pearson(&left_inferred(&protocol[i]), &back_max(&protocol[i], back))),
    }
}

pub(crate) fn stature_bin(p: f64) -> &'static str {
    if p < 0.05 {
        "a: <5th"
    } else if p < 0.5 {
        "b: 5th-50th"
    } else if p <= 0.95 {
        "c: 50th-95th"
    } else {
        "d: >95th"
    }
}

/// Builds `online.json` from the finished trials.
#[allow(clippy::too_many_arguments)]
pub(crate) fn assemble(
    cfg: &OnlineConfig,
    seed: u64,
    trained: &Trained,
    partners: &[OnlinePartner],
    pop_partners: &[OnlinePartner],
    protocol: &[TrialRun],
    population: &[TrialRun],
    timings: Timings,
    back: &[usize],
) -> Result<OnlineResult> {
    let recs: Vec<&TrialRecord> = protocol.iter().map(|r| &r.record).collect();
    let mut by_behaviour = BTreeMap::new();
    let mut failures: BTreeMap<String, BTreeMap<String, u64>> = BTreeMap::new();
    for b in sim::partner::Behaviour::ALL {
        let name = b.as_str().to_string();
        let these: Vec<&TrialRecord> = recs
            .iter()
            .copied()
            .filter(|t| t.behaviour == name)
            .collect();
        if these.is_empty() {
            continue;
        }
        by_behaviour.insert(name.clone(), Rate::of(these.iter().copied())?);
        let mut f = BTreeMap::new();
        for t in &these {
            for c in &t.failed {
                *f.entry(c.clone()).or_insert(0) += 1;
            }
        }
        failures.insert(name, f);
    }
    let mut by_partner = BTreeMap::new();
    for p in partners {
        by_partner.insert(
            p.spec.name.clone(),
            Rate::of(recs.iter().copied().filter(|t| t.partner == p.spec.name))?,
        );
    }
    let success_rate = SuccessRates {
        overall: Rate::of(recs.iter().copied())?,
        seen: Rate::of(recs.iter().copied().filter(|t| t.seen))?,
        novel: Rate::of(recs.iter().copied().filter(|t| !t.seen))?,
        standard: Rate::of(recs.iter().copied().filter(|t| {
            t.behaviour == Behaviour::StandardHugLong.as_str()
                || t.behaviour == Behaviour::StandardHugShort.as_str()
        }))?,
        edge_cases: Rate::of(recs.iter().copied().filter(|t| {
            t.behaviour != Behaviour::StandardHugLong.as_str()
                && t.behaviour != Behaviour::StandardHugShort.as_str()
        }))?,
        by_behaviour,
        by_partner,
        failures,
    };
    let population_block = if population.is_empty() {
        None
    } else {
        let mut by_stature = BTreeMap::new();
        for bin in ["a: <5th", "b: 5th-50th", "c: 50th-95th", "d: >95th"] {
            let these = population
                .iter()
                .map(|r| &r.record)
                .filter(|t| stature_bin(t.stature_percentile) == bin);
            by_stature.insert(bin.to_string(), Rate::of(these)?);
        }
        let mut f = BTreeMap::new();
        for r in population {
            for c in &r.record.failed {
                *f.entry(c.clone()).or_insert(0) += 1;
            }
        }
        Some(PopulationResult {
            partners: pop_partners.len(),
            rate: Rate::of(population.iter().map(|r| &r.record))?,
            by_stature,
            failures: f,
        })
    };
    Ok(OnlineResult {
        version: 1,
        seed,
        lookahead: cfg.lookahead,
        model: ModelInfo {
            variant: trained.variant.label().into(),
            demos: trained.demos,
            state_dim: trained.model.state_dim(),
            ensemble: trained.model.ensemble_size(),
            trained_on: trained.participants.clone(),
            robot_mismatch: None,
        },
        partners: partners.iter().chain(pop_partners).map(info).collect(),
        trials: protocol
            .iter()
            .chain(population)
            .map(|r| r.record.clone())
            .collect(),
        success_rate,
        paper: PAPER,
        force_realisation_gap: force_gap(protocol, back),
        population: population_block,
        // The filter runs with the model's own settings: a loaded model keeps those it was
        // saved with, whatever the online configuration says.
        config: OnlineConfig {
            bip: trained.model.config().clone(),
            ..cfg.clone()
        },
        timings,
    })
}
