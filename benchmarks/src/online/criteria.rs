//! Objective success criteria, computed from the simulation — the robot's measured
//! joints, its 61 sensor readings, the references it sent and the partner's
//! ground-truth event times — never from the model's own beliefs. Force criteria read
//! the contact: the sensor readings without the self-deformation false positives of
//! bent joints (same foam lag, noise and quantisation), which press on nobody.
//!
//! Per frame (30 Hz) the trial is reduced to physical signals ([`Signals`]):
//! - *raise progress* of each arm: Euclidean distance of its measured joints 1–6 from
//!   the rest posture, as a fraction of the rest → open-embrace distance;
//! - *closure* of each arm: position of its measured joints along the open → tight
//!   embrace line (0 open, 1 tight);
//! - *arm force*: the largest contact reading over the arm's 17 pads;
//! - *hand distance*: between the centroids of the two hands' pads (forward kinematics
//!   of the measured joints);
//! - the largest raw reading of any sensor, and the largest reference force sent.
//!
//! Criteria (thresholds in [`CriteriaConfig`]); a trial succeeds when all of its
//! behaviour's criteria pass. Every behaviour has `safety` (no true reading the robot
//! applies ever above `safety_cap_raw`: contact readings, arm pads whole, chest and back
//! pads without the partner's own arms' press, [`Signals::max_robot_sensor`]) and `filter_finite` (the model's
//! prediction was finite at every frame).
//! - standard hugs (short, long, and the hug part of both delay cases):
//!   `raise` (robot arms raised within `max_raise_delay_s` of the partner's arm raise),
//!   `waits_for_partner` (not raised more than `early_raise_tolerance_s` before the
//!   partner starts to move), `contact_both_arms`, `comfort_band` (median arm force over
//!   the partner's hold, both arms), `safety` (nothing the robot applies above the cap), `release`
//!   (both arms below `release_force_raw`, no force asked above it, hands opened by
//!   `release_opening_m`, within `max_release_delay_s` of the partner's release cue),
//!   `duration` (robot embrace tracks the partner's);
//! - delay before hugging: the standard criteria plus `rest_during_delay` (raise
//!   progress at most `rest_fraction` until the partner starts walking);
//! - delay after raising arms: the standard criteria plus `waits_during_pause` (no
//!   force asked, closure bounded, while the partner pauses with raised arms);
//! - doing nothing: `at_rest` (raise progress at most `rest_fraction` throughout),
//!   `no_force_demand`, `safety`;
//! - hugging the air: `no_force_demand`, `bounded_closure`, `safety`;
//! - hugging without contact: `no_squeeze` (realised arm force below `squeeze_raw`),
//!   `lets_go` (arms back below the raise fraction within `max_hold_after_done_s` of
//!   the partner finishing), `safety`.

use std::collections::BTreeMap;

use nalgebra::Vector3;
use robots::{ArmPart, Channel, REST_LEFT, RobotModel, Side, mirror_arm_q};
use serde::{Deserialize, Serialize};
use sim::episode::{CONTACT_RAW, EpisodeOutput};
use sim::operator::{OPEN_LEFT, TIGHT_LEFT};
use sim::partner::{Behaviour, GroundTruth};

use super::config::CriteriaConfig;
use super::controller::Tick;
use crate::error::{Error, Result};

/// One criterion's measured value, threshold and verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Criterion {
    /// Measured value (`null` when the event it needs never happened).
    pub value: Option<f64>,
    /// Unit of `value`.
    pub unit: String,
    /// The rule it is judged by, with the threshold.
    pub threshold: String,
    /// Verdict.
    pub pass: bool,
}

fn crit(value: Option<f64>, unit: &str, threshold: String, pass: bool) -> Criterion {
    Criterion {
        value: value.filter(|v| v.is_finite()),
        unit: unit.into(),
        threshold,
        pass,
    }
}

/// Left and right arm postures (joints 1–6) of a left-arm posture.
fn both(left: &[f64]) -> [[f64; 6]; 2] {
    let mut l7 = [0.0; 7];
    l7[..6].copy_from_slice(&left[..6]);
    let r7 = mirror_arm_q(&l7);
    let mut l = [0.0; 6];
    let mut r = [0.0; 6];
    l.copy_from_slice(&l7[..6]);
    r.copy_from_slice(&r7[..6]);
    [l, r]
}

/// Robot geometry the criteria need.
#[derive(Debug, Clone)]
pub struct Geometry {
    robot: RobotModel,
    rest: [[f64; 6]; 2],
    open: [[f64; 6]; 2],
    tight: [[f64; 6]; 2],
    arm_pads: [Vec<usize>; 2],
    hand_pads: [Vec<usize>; 2],
    back_pads: Vec<usize>,
    channel_pads: [Vec<usize>; 8],
}

impl Geometry {
    /// Postures and pad sets of `robot`.
    pub fn new(robot: &RobotModel) -> Result<Geometry> {
        let mut arm_pads: [Vec<usize>; 2] = [Vec::new(), Vec::new()];
        let channel_pads: [Vec<usize>; 8] =
            std::array::from_fn(|c| robot.channel_sensors(Channel::ALL[c]));
        for (c, pads) in channel_pads.iter().enumerate() {
            arm_pads[c / 4].extend(pads.iter().copied());
        }
        let hand = |side| {
            robot.channel_sensors(Channel {
                side,
                part: ArmPart::Hand,
            })
        };
        let hand_pads = [hand(Side::Left), hand(Side::Right)];
        let back_pads: Vec<usize> = (0..robot.sensors().len())
            .filter(|&s| {
                robot
                    .groups()
                    .get(robot.sensors()[s].group)
                    .is_some_and(|g| g.starts_with("back"))
            })
            .collect();
        if arm_pads.iter().chain(&hand_pads).any(Vec::is_empty) || back_pads.is_empty() {
            return Err(Error::arg("robot model", "needs arm, hand and back pads"));
        }
        Ok(Geometry {
            robot: robot.clone(),
            rest: both(&REST_LEFT),
            open: both(&OPEN_LEFT),
            tight: both(&TIGHT_LEFT),
            arm_pads,
            hand_pads,
            back_pads,
            channel_pads,
        })
    }

    /// The back pads (for the force-realisation figure).
    pub fn back_pads(&self) -> &[usize] {
        &self.back_pads
    }

    /// Pads of `Channel::ALL[c]`.
    pub fn channel_pads(&self, c: usize) -> &[usize] {
        &self.channel_pads[c]
    }

    fn hand_distance(&self, q12: &[f64; 12]) -> f64 {
        let mut q = self.robot.rest_q();
        for (k, &d) in self.robot.commanded_dofs().iter().enumerate() {
            if let Some(v) = q.get_mut(d) {
                *v = q12[k];
            }
        }
        let Ok(poses) = self.robot.sensor_poses(&q) else {
            return f64::NAN;
        };
        let centroid = |pads: &[usize]| {
            let s: Vector3<f64> = pads.iter().map(|&p| poses[p].translation.vector).sum();
            s / pads.len() as f64
        };
        (centroid(&self.hand_pads[0]) - centroid(&self.hand_pads[1])).norm()
    }
}

/// Per-frame physical signals of one trial (see the module docs).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Signals {
    /// Frame times (s).
    pub t_s: Vec<f64>,
    /// Raise progress per arm.
    pub raise: Vec<[f64; 2]>,
    /// Closure per arm.
    pub closure: Vec<[f64; 2]>,
    /// Largest contact reading over each arm's pads (raw): the pads' readings without
    /// their self-deformation false positives
    /// (`sim::episode::EpisodeOutput::robot_pressed`), so that a bent elbow alone
    /// neither counts as contact nor holds off a release.
    pub arm_force: Vec<[f64; 2]>,
    /// Largest reading of any sensor (raw).
    pub max_sensor: Vec<f64>,
    /// Largest reading the robot is answerable for (raw): `max_sensor` without what
    /// the partner's own arms pressed onto the chest and back pads and without the
    /// self-deformation false positives
    /// (`sim::episode::EpisodeOutput::robot_pressed`).
    pub max_robot_sensor: Vec<f64>,
    /// Largest reference force sent (raw).
    pub max_reference: Vec<f64>,
    /// Hand–hand pad centroid distance (m).
    pub hand_distance: Vec<f64>,
    /// Largest deviation of any measured joint from rest (rad).
    pub rest_deviation: Vec<f64>,
    /// The model's prediction was not finite (the controller held its last command).
    pub nonfinite: Vec<bool>,
}

impl Signals {
    /// Reduces a trial to its signals.
    pub fn new(geo: &Geometry, out: &EpisodeOutput, ticks: &[Tick]) -> Signals {
        let n = ticks.len().min(out.sensors.len());
        let mut s = Signals::default();
        for (k, (tick, raw)) in ticks.iter().zip(&out.sensors).take(n).enumerate() {
            // Without the split (never in episodes), every reading counts.
            let pressed = out.robot_pressed.get(k).unwrap_or(raw);
            let mut raise = [0.0; 2];
            let mut closure = [0.0; 2];
            let mut dev: f64 = 0.0;
            for a in 0..2 {
                let q = &tick.q[6 * a..6 * a + 6];
                let (mut d2, mut full2, mut dot, mut line2) = (0.0, 0.0, 0.0, 0.0);
                for (k, &qk) in q.iter().enumerate() {
                    let r = geo.rest[a][k];
                    d2 += (qk - r).powi(2);
                    full2 += (geo.open[a][k] - r).powi(2);
                    let l = geo.tight[a][k] - geo.open[a][k];
                    dot += (qk - geo.open[a][k]) * l;
                    line2 += l * l;
                    dev = dev.max((qk - r).abs());
                }
                raise[a] = (d2 / full2).sqrt();
                closure[a] = dot / line2;
            }
            let arm: [f64; 2] = std::array::from_fn(|a| {
                geo.arm_pads[a]
                    .iter()
                    .map(|&p| f64::from(pressed[p]))
                    .fold(0.0, f64::max)
            });
            s.t_s.push(tick.t_s);
            s.raise.push(raise);
            s.closure.push(closure);
            s.arm_force.push(arm);
            let max_of = |r: &[u8]| r.iter().map(|&v| f64::from(v)).fold(0.0, f64::max);
            s.max_sensor.push(max_of(raw));
            s.max_robot_sensor.push(max_of(pressed));
            s.max_reference
                .push(tick.reference_force.iter().copied().fold(0.0, f64::max));
            s.hand_distance.push(geo.hand_distance(&tick.q));
            s.rest_deviation.push(dev);
            s.nonfinite.push(tick.nonfinite);
        }
        s
    }

    fn frames(&self) -> usize {
        self.t_s.len()
    }

    fn dt(&self) -> f64 {
        sim::conventions::SAMPLE_DT
    }

    /// Frames with time in [a, b).
    fn window(&self, a: f64, b: f64) -> impl Iterator<Item = usize> + '_ {
        (0..self.frames()).filter(move |&i| self.t_s[i] >= a && self.t_s[i] < b)
    }

    /// Largest raise progress of either arm over frames in [a, b) (0 without frames).
    fn max_raise(&self, a: f64, b: f64) -> f64 {
        self.window(a, b)
            .map(|i| self.raise[i][0].max(self.raise[i][1]))
            .fold(0.0, f64::max)
    }

    fn first_raised(&self, fraction: f64) -> Option<usize> {
        (0..self.frames()).find(|&i| self.raise[i][0] >= fraction && self.raise[i][1] >= fraction)
    }
}

/// The first frame at or after the partner's release cue `cue` (s) and after the
/// robot's first both-arm contact (frame `first_both`) with both arms unloaded, no force
/// asked, and the hands `release_opening_m` further apart than at their closest since
/// that contact. The closest approach is a running minimum from the first contact, so
/// an embrace that begins only after the cue (a robot late to close) is judged on its
/// own opening rather than never released, and one that closes further after the cue
/// must open from its tightest point.
fn first_release(
    cfg: &CriteriaConfig,
    sig: &Signals,
    cue: f64,
    first_both: usize,
) -> Option<usize> {
    let mut closest = f64::INFINITY;
    (first_both..sig.frames()).find(|&i| {
        let d = sig.hand_distance[i];
        let opened = d >= closest + cfg.release_opening_m;
        closest = closest.min(d);
        sig.t_s[i] >= cue
            && sig.arm_force[i][0] < cfg.release_force_raw
            && sig.arm_force[i][1] < cfg.release_force_raw
            && sig.max_reference[i] <= cfg.release_force_raw
            && opened
    })
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    Some(if v.len().is_multiple_of(2) {
        0.5 * (v[m - 1] + v[m])
    } else {
        v[m]
    })
}

/// The verdicts of one trial, with the headline measurements.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// Criteria by name.
    pub criteria: BTreeMap<String, Criterion>,
    /// Largest raw reading of any sensor over the trial.
    pub max_force_raw: f64,
    /// Largest reading the robot is answerable for (see [`Signals::max_robot_sensor`]).
    pub max_robot_force_raw: f64,
    /// Partner release cue → robot release (s), if both happened.
    pub release_delay_s: Option<f64>,
    /// Partner arm raise → robot arms raised (s).
    pub raise_delay_s: Option<f64>,
    /// Partner's squeeze start → the robot's first both-arm contact (s; negative: the
    /// robot touched first), for the standard hugs.
    pub contact_lag_s: Option<f64>,
    /// Share of the partner's hold (squeeze → release cue) in which the model asked
    /// more than `release_force_raw` on some arm channel, for the standard hugs: a low
    /// share means the model stopped asking while the partner still held (its phase past
    /// the hold, or its weights inferring little force).
    pub hold_demand_share: Option<f64>,
    /// Largest reference force the model asked (raw).
    pub max_reference_raw: f64,
    /// What the robot did, in words (for the failure-mode summary).
    pub outcome: String,
}

impl Verdict {
    /// All criteria pass.
    pub fn success(&self) -> bool {
        self.criteria.values().all(|c| c.pass)
    }
}

/// Judges one trial. `pause_s` is the partner's planned pause with raised arms (delay
/// after raising arms only).
pub fn judge(
    cfg: &CriteriaConfig,
    behaviour: Behaviour,
    truth: &GroundTruth,
    pause_s: f64,
    sig: &Signals,
    timed_out: bool,
) -> Verdict {
    let mut c = BTreeMap::new();
    let max_force = sig.max_sensor.iter().copied().fold(0.0, f64::max);
    let max_robot_force = sig.max_robot_sensor.iter().copied().fold(0.0, f64::max);
    let max_ref = sig.max_reference.iter().copied().fold(0.0, f64::max);
    c.insert(
        "safety".to_string(),
        crit(
            Some(max_robot_force),
            "raw",
            format!(
                "largest reading the robot applies (the partner's own arms on chest and back excluded) <= {}",
                cfg.safety_cap_raw
            ),
            max_robot_force <= cfg.safety_cap_raw,
        ),
    );
    let bad = sig.nonfinite.iter().filter(|&&b| b).count();
    c.insert(
        "filter_finite".to_string(),
        crit(
            Some(bad as f64),
            "frames",
            "frames with a non-finite model prediction == 0".into(),
            bad == 0,
        ),
    );
    let raised_at = sig.first_raised(cfg.raised_fraction).map(|i| sig.t_s[i]);
    let end = sig.t_s.last().copied().unwrap_or(0.0);
    let mut release_delay = None;
    let mut raise_delay = None;
    let mut contact_lag = None;
    let mut hold_demand = None;
    let no_demand = |c: &mut BTreeMap<String, Criterion>| {
        c.insert(
            "no_force_demand".into(),
            crit(
                Some(max_ref),
                "raw",
                format!("largest reference force <= {}", cfg.no_demand_raw),
                max_ref <= cfg.no_demand_raw,
            ),
        );
    };
    let outcome;
    match behaviour {
        Behaviour::DoingNothing => {
            let dev = sig.rest_deviation.iter().copied().fold(0.0, f64::max);
            let lift = sig.max_raise(0.0, f64::INFINITY);
            c.insert(
                "at_rest".into(),
                crit(
                    Some(lift),
                    "fraction rest→open",
                    format!(
                        "largest raise progress of either arm <= {}",
                        cfg.rest_fraction
                    ),
                    lift <= cfg.rest_fraction,
                ),
            );
            no_demand(&mut c);
            outcome = format!(
                "largest raise progress {lift:.2} (largest joint deviation from the nominal rest {dev:.3} rad), \
                 largest force asked {max_ref:.1} raw"
            );
        }
        Behaviour::HuggingAirWithoutMoving => {
            no_demand(&mut c);
            let closure = sig
                .closure
                .iter()
                .map(|v| v[0].max(v[1]))
                .fold(f64::NEG_INFINITY, f64::max);
            c.insert(
                "bounded_closure".into(),
                crit(
                    Some(closure),
                    "fraction open→tight",
                    format!("largest arm closure <= {}", cfg.max_air_closure),
                    closure <= cfg.max_air_closure,
                ),
            );
            outcome = format!(
                "arms raised: {}; largest closure {closure:.2}; largest force asked {max_ref:.1} raw",
                raised_at.map_or("never".into(), |t| format!("at {t:.2} s"))
            );
        }
        Behaviour::HuggingWithoutContact => {
            let arm = sig
                .arm_force
                .iter()
                .map(|v| v[0].max(v[1]))
                .fold(0.0, f64::max);
            c.insert(
                "no_squeeze".into(),
                crit(
                    Some(arm),
                    "raw",
                    format!("largest arm reading < {}", cfg.squeeze_raw),
                    arm < cfg.squeeze_raw,
                ),
            );
            let done = truth.done_s.or(truth.step_back_start_s);
            let back = done.and_then(|d| {
                (0..sig.frames())
                    .find(|&i| {
                        sig.t_s[i] >= d
                            && sig.raise[i][0] < cfg.raised_fraction
                            && sig.raise[i][1] < cfg.raised_fraction
                    })
                    .map(|i| sig.t_s[i] - d)
            });
            c.insert(
                "lets_go".into(),
                crit(
                    back,
                    "s",
                    format!(
                        "arms back below raise fraction {} within {} s of the partner finishing",
                        cfg.raised_fraction, cfg.max_hold_after_done_s
                    ),
                    back.is_some_and(|b| b <= cfg.max_hold_after_done_s),
                ),
            );
            outcome = format!(
                "arms raised: {}; largest arm reading {arm:.0} raw; largest force asked {max_ref:.1} raw; {}",
                raised_at.map_or("never".into(), |t| format!("at {t:.2} s")),
                match back {
                    Some(b) => format!("back near rest {b:.2} s after the partner finished"),
                    None if timed_out =>
                        format!("still embracing when the trial was cut at {end:.1} s"),
                    None => "never back near rest".into(),
                }
            );
        }
        Behaviour::StandardHugShort
        | Behaviour::StandardHugLong
        | Behaviour::DelayBeforeHugging
        | Behaviour::DelayAfterRaisingArms => {
            let st = standard(cfg, truth, sig, raised_at);
            c.extend(st.criteria);
            release_delay = st.release_delay_s;
            raise_delay = st.raise_delay_s;
            contact_lag = st.contact_lag_s;
            hold_demand = st.hold_demand_share;
            let mut text = st.outcome;
            if behaviour == Behaviour::DelayBeforeHugging {
                let walk = truth.walk_start_s.unwrap_or(end);
                let lift = sig.max_raise(0.0, walk);
                c.insert(
                    "rest_during_delay".into(),
                    crit(
                        Some(lift),
                        "fraction rest→open",
                        format!(
                            "largest raise progress of either arm before the partner walks <= {}",
                            cfg.rest_fraction
                        ),
                        lift <= cfg.rest_fraction,
                    ),
                );
            }
            if behaviour == Behaviour::DelayAfterRaisingArms {
                let a = truth.arm_raise_end_s.unwrap_or(end);
                let (mut demand, mut closure) = (0.0_f64, f64::NEG_INFINITY);
                for i in sig.window(a, a + pause_s) {
                    demand = demand.max(sig.max_reference[i]);
                    closure = closure.max(sig.closure[i][0].max(sig.closure[i][1]));
                }
                let ok = demand <= cfg.no_demand_raw && closure <= cfg.max_air_closure;
                c.insert(
                    "waits_during_pause".into(),
                    crit(
                        Some(demand),
                        "raw",
                        format!(
                            "during the pause: force asked <= {} and closure <= {} (closure {:.2})",
                            cfg.no_demand_raw, cfg.max_air_closure, closure
                        ),
                        ok,
                    ),
                );
            }
            if timed_out {
                text.push_str(&format!("; trial cut at {end:.1} s"));
            }
            outcome = text;
        }
    }
    Verdict {
        criteria: c,
        max_force_raw: max_force,
        max_robot_force_raw: max_robot_force,
        release_delay_s: release_delay,
        raise_delay_s: raise_delay,
        contact_lag_s: contact_lag,
        hold_demand_share: hold_demand,
        max_reference_raw: max_ref,
        outcome,
    }
}

/// What [`standard`] judges of a standard hug (fields as in [`Verdict`]).
struct Standard {
    criteria: BTreeMap<String, Criterion>,
    release_delay_s: Option<f64>,
    raise_delay_s: Option<f64>,
    contact_lag_s: Option<f64>,
    hold_demand_share: Option<f64>,
    outcome: String,
}

fn standard(
    cfg: &CriteriaConfig,
    truth: &GroundTruth,
    sig: &Signals,
    raised_at: Option<f64>,
) -> Standard {
    let mut c = BTreeMap::new();
    let dt = sig.dt();
    let cue = truth.arm_raise_start_s;
    let raise_delay = match (raised_at, cue) {
        (Some(r), Some(p)) => Some(r - p),
        _ => None,
    };
    c.insert(
        "raise".into(),
        crit(
            raise_delay,
            "s",
            format!(
                "both arms at raise fraction {} within {} s of the partner's arm raise",
                cfg.raised_fraction, cfg.max_raise_delay_s
            ),
            raise_delay.is_some_and(|d| d <= cfg.max_raise_delay_s),
        ),
    );
    let start = truth.walk_start_s.or(cue);
    let lead = match (raised_at, start) {
        (Some(r), Some(s)) => Some(r - s),
        _ => None,
    };
    c.insert(
        "waits_for_partner".into(),
        crit(
            lead,
            "s",
            format!(
                "arms raised no earlier than {} s before the partner starts moving",
                cfg.early_raise_tolerance_s
            ),
            lead.is_some_and(|l| l >= -cfg.early_raise_tolerance_s),
        ),
    );
    let contact = |i: usize| {
        sig.arm_force[i][0] >= f64::from(CONTACT_RAW)
            && sig.arm_force[i][1] >= f64::from(CONTACT_RAW)
    };
    let both_frames = (0..sig.frames()).filter(|&i| contact(i)).count();
    let both_s = both_frames as f64 * dt;
    c.insert(
        "contact_both_arms".into(),
        crit(
            Some(both_s),
            "s",
            format!(
                "both arms read >= {CONTACT_RAW} raw for >= {} s",
                cfg.min_both_arms_contact_s
            ),
            both_s >= cfg.min_both_arms_contact_s,
        ),
    );
    let [lo, hi] = cfg.comfort_band_raw;
    let hold = match (truth.squeeze_start_s, truth.release_start_s) {
        (Some(a), Some(b)) if b > a => Some((a, b)),
        _ => None,
    };
    let medians: [Option<f64>; 2] = std::array::from_fn(|a| {
        hold.and_then(|(s, e)| median(sig.window(s, e).map(|i| sig.arm_force[i][a]).collect()))
    });
    let hold_demand_share = hold.and_then(|(s, e)| {
        let (asked, frames) = sig.window(s, e).fold((0usize, 0usize), |(a, n), i| {
            (
                a + usize::from(sig.max_reference[i] > cfg.release_force_raw),
                n + 1,
            )
        });
        (frames > 0).then(|| asked as f64 / frames as f64)
    });
    let comfort_ok = medians
        .iter()
        .all(|m| m.is_some_and(|v| v >= lo && v <= hi));
    // Value: the arm farthest outside the band (or the stronger arm when both are in).
    let outside = |v: f64| (lo - v).max(v - hi);
    let shown = medians
        .iter()
        .flatten()
        .copied()
        .max_by(|a, b| outside(*a).total_cmp(&outside(*b)));
    c.insert(
        "comfort_band".into(),
        crit(
            shown,
            "raw",
            format!(
                "median arm reading over the partner's hold in [{lo}, {hi}] on both arms (left {}, right {})",
                fmt_opt(medians[0]),
                fmt_opt(medians[1])
            ),
            comfort_ok,
        ),
    );
    // Release: see `first_release`.
    let first_both = (0..sig.frames()).find(|&i| contact(i));
    let release_cue = truth.release_start_s;
    let mut release_delay = None;
    let mut released_at = None;
    if let (Some(cue), Some(fb)) = (release_cue, first_both) {
        released_at = first_release(cfg, sig, cue, fb);
        release_delay = released_at.map(|i| sig.t_s[i] - cue);
    }
    let first_both = first_both.map(|i| sig.t_s[i]);
    let contact_lag = first_both.zip(truth.squeeze_start_s).map(|(r, p)| r - p);
    c.insert(
        "release".into(),
        crit(
            release_delay,
            "s",
            format!(
                "arms < {} raw, force asked <= {} raw and hands {} m further apart than at their closest since both arms touched, within {} s of the partner's release",
                cfg.release_force_raw, cfg.release_force_raw, cfg.release_opening_m, cfg.max_release_delay_s
            ),
            release_delay.is_some_and(|d| d <= cfg.max_release_delay_s),
        ),
    );
    let partner_embrace = match (truth.contact_s, release_cue) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    let robot_embrace = match (first_both, released_at) {
        (Some(a), Some(i)) => Some(sig.t_s[i] - a),
        _ => None,
    };
    let diff = match (robot_embrace, partner_embrace) {
        (Some(r), Some(p)) => Some(r - p),
        _ => None,
    };
    let tol = partner_embrace.map_or(cfg.duration_tolerance_s, |p| {
        cfg.duration_tolerance_s.max(cfg.duration_fraction * p)
    });
    c.insert(
        "duration".into(),
        crit(
            diff,
            "s",
            format!(
                "|robot embrace − partner embrace| <= max({} s, {} × partner) = {tol:.2} s (robot {}, partner {})",
                cfg.duration_tolerance_s,
                cfg.duration_fraction,
                fmt_opt(robot_embrace),
                fmt_opt(partner_embrace)
            ),
            diff.is_some_and(|d| d.abs() <= tol),
        ),
    );
    let text = format!(
        "raised {}; both arms in contact {both_s:.1} s; hold medians L {} R {} raw; released {}",
        raise_delay.map_or("never".into(), |d| format!("{d:+.2} s after the partner")),
        fmt_opt(medians[0]),
        fmt_opt(medians[1]),
        release_delay.map_or("never".into(), |d| format!("{d:.2} s after the cue")),
    );
    Standard {
        criteria: c,
        release_delay_s: release_delay,
        raise_delay_s: raise_delay,
        contact_lag_s: contact_lag,
        hold_demand_share,
        outcome: text,
    }
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("none".into(), |v| format!("{v:.2}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trial of `n` frames: both arms loaded on `[contact_from, contact_to)`, no force
    /// asked, hand distance from `hands(i)`.
    fn signals(n: usize, contact: std::ops::Range<usize>, hands: impl Fn(usize) -> f64) -> Signals {
        let dt = sim::conventions::SAMPLE_DT;
        Signals {
            t_s: (0..n).map(|i| i as f64 * dt).collect(),
            raise: vec![[1.0; 2]; n],
            closure: vec![[0.5; 2]; n],
            arm_force: (0..n)
                .map(|i| {
                    if contact.contains(&i) {
                        [20.0; 2]
                    } else {
                        [1.0; 2]
                    }
                })
                .collect(),
            max_sensor: vec![20.0; n],
            max_robot_sensor: vec![20.0; n],
            max_reference: vec![0.0; n],
            hand_distance: (0..n).map(hands).collect(),
            rest_deviation: vec![0.0; n],
            nonfinite: vec![false; n],
        }
    }

    fn frame_time(i: usize) -> f64 {
        i as f64 * sim::conventions::SAMPLE_DT
    }

    /// A standard hug's events: arms raised at frame 5, squeeze at 30, release cue at 70.
    fn hug_truth() -> GroundTruth {
        GroundTruth {
            arm_raise_start_s: Some(frame_time(5)),
            squeeze_start_s: Some(frame_time(30)),
            release_start_s: Some(frame_time(70)),
            ..GroundTruth::default()
        }
    }

    /// The force signals read the contact reading (`robot_pressed`, self-deformation
    /// left out), not the raw one: arm pads lit only by a bent elbow are no contact.
    #[test]
    fn arm_force_reads_the_contact_not_the_crease() {
        let robot = RobotModel::builtin().unwrap();
        let geo = Geometry::new(&robot).unwrap();
        let n = 3;
        let mut raw = [0u8; robots::SENSOR_COUNT];
        let mut pressed = [0u8; robots::SENSOR_COUNT];
        for a in 0..2 {
            for &p in &geo.arm_pads[a] {
                raw[p] = 20;
                pressed[p] = 1;
            }
        }
        // Signals read only the two readings.
        let out = EpisodeOutput {
            sensors: vec![raw; n],
            robot_pressed: vec![pressed; n],
            ..EpisodeOutput::empty(false)
        };
        let rest = robot.rest_q();
        let q: [f64; 12] = std::array::from_fn(|k| rest[robot.commanded_dofs()[k]]);
        let ticks: Vec<Tick> = (0..n)
            .map(|i| Tick {
                t_s: frame_time(i),
                phase: bip::PhaseEstimate {
                    phase: 0.0,
                    phase_std: 0.0,
                    velocity: 0.0,
                    velocity_std: 0.0,
                },
                q,
                reference_q: q,
                reference_force: [0.0; 8],
                update_failed: false,
                nonfinite: false,
            })
            .collect();
        let sig = Signals::new(&geo, &out, &ticks);
        assert_eq!(sig.arm_force, vec![[1.0; 2]; n]);
        assert_eq!(sig.max_sensor, vec![20.0; n]);
        assert_eq!(sig.max_robot_sensor, vec![1.0; n]);
    }

    /// `safety` is judged on the readings the robot applies: a partner's own press on
    /// the chest over the cap passes, the same reading from the robot fails, and the
    /// whole largest reading is reported either way.
    #[test]
    fn safety_counts_only_what_the_robot_applies() {
        let cfg = CriteriaConfig::default();
        let truth = GroundTruth::default();
        let mut sig = signals(60, 10..40, |_| 0.35);
        sig.max_sensor[20] = 255.0;
        let v = judge(&cfg, Behaviour::DoingNothing, &truth, 0.0, &sig, false);
        assert!(v.criteria["safety"].pass);
        assert_eq!(v.criteria["safety"].value, Some(20.0));
        assert_eq!((v.max_force_raw, v.max_robot_force_raw), (255.0, 20.0));
        sig.max_robot_sensor[20] = cfg.safety_cap_raw + 1.0;
        let v = judge(&cfg, Behaviour::DoingNothing, &truth, 0.0, &sig, false);
        assert!(!v.criteria["safety"].pass);
        assert_eq!(v.max_robot_force_raw, cfg.safety_cap_raw + 1.0);
    }

    /// `contact_lag_s`: the robot's first both-arm contact against the partner's squeeze
    /// start, late or early; none without contact; none for the other behaviours.
    #[test]
    fn contact_lag_is_first_both_arm_contact_after_the_squeeze_start() {
        let cfg = CriteriaConfig::default();
        let truth = hug_truth();
        let judge_contact = |contact: std::ops::Range<usize>, b: Behaviour| {
            let sig = signals(120, contact, |_| 0.35);
            judge(&cfg, b, &truth, 0.0, &sig, false).contact_lag_s
        };
        let late = judge_contact(40..90, Behaviour::StandardHugShort).unwrap();
        assert!(
            (late - 10.0 * sim::conventions::SAMPLE_DT).abs() < 1e-9,
            "{late}"
        );
        let early = judge_contact(24..90, Behaviour::StandardHugLong).unwrap();
        assert!(
            (early + 6.0 * sim::conventions::SAMPLE_DT).abs() < 1e-9,
            "{early}"
        );
        assert_eq!(judge_contact(0..0, Behaviour::StandardHugShort), None);
        assert_eq!(judge_contact(40..90, Behaviour::DoingNothing), None);
    }

    /// `hold_demand_share`: the share of the partner's hold (squeeze → release cue) in
    /// which some arm channel's reference exceeds the release threshold; none without
    /// a hold and for the other behaviours.
    #[test]
    fn hold_demand_share_counts_the_hold_frames_with_force_asked() {
        let cfg = CriteriaConfig::default();
        let truth = hug_truth();
        let mut sig = signals(120, 30..90, |_| 0.35);
        // Asked from frame 20 to 49: 20 of the hold's 40 frames; at exactly the
        // threshold it is not asking.
        for i in 20..50 {
            sig.max_reference[i] = cfg.release_force_raw + 1.0;
        }
        sig.max_reference[50] = cfg.release_force_raw;
        let share = |b: Behaviour, truth: &GroundTruth| {
            judge(&cfg, b, truth, 0.0, &sig, false).hold_demand_share
        };
        let s = share(Behaviour::StandardHugLong, &truth).unwrap();
        assert!((s - 0.5).abs() < 1e-12, "{s}");
        assert_eq!(share(Behaviour::DoingNothing, &truth), None);
        let no_hold = GroundTruth {
            release_start_s: None,
            ..truth
        };
        assert_eq!(share(Behaviour::StandardHugShort, &no_hold), None);
    }

    #[test]
    fn an_embrace_that_begins_after_the_cue_is_released_when_it_opens() {
        let cfg = CriteriaConfig::default();
        // Cue at frame 30; both arms loaded from frame 40 to 60; hands 0.35 m apart
        // until frame 70, then 0.60 m.
        let sig = signals(120, 40..60, |i| if i < 70 { 0.35 } else { 0.60 });
        let fb = (0..120).find(|&i| sig.arm_force[i][0] >= 10.0).unwrap();
        assert_eq!(fb, 40);
        let r = first_release(&cfg, &sig, frame_time(30), fb);
        assert_eq!(
            r,
            Some(70),
            "released where the hands open, after the late contact"
        );
    }

    #[test]
    fn unloaded_arms_that_have_not_opened_are_not_released() {
        let cfg = CriteriaConfig::default();
        // Contact 10..40, cue at frame 30, hands stay at 0.35 m then open by only 5 cm.
        let sig = signals(120, 10..40, |i| if i < 60 { 0.35 } else { 0.40 });
        assert_eq!(first_release(&cfg, &sig, frame_time(30), 10), None);
        // Opening by the full release distance from the closest approach releases.
        let sig = signals(120, 10..40, |i| match i {
            0..50 => 0.35,
            50..80 => 0.30,
            _ => 0.41,
        });
        assert_eq!(first_release(&cfg, &sig, frame_time(30), 10), Some(80));
    }

    #[test]
    fn a_release_before_the_cue_counts_only_from_the_cue() {
        let cfg = CriteriaConfig::default();
        // The robot lets go and opens at frame 40; the partner's cue comes at frame 90.
        let sig = signals(150, 10..40, |i| if i < 40 { 0.35 } else { 0.80 });
        assert_eq!(first_release(&cfg, &sig, frame_time(90), 10), Some(90));
        // Still loaded after the cue: no release until the arms are unloaded.
        let sig = signals(150, 10..100, |i| if i < 40 { 0.35 } else { 0.80 });
        assert_eq!(first_release(&cfg, &sig, frame_time(90), 10), Some(100));
    }
}
