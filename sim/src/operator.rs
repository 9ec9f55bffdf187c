//! The scripted teleoperator: plays the paper's human operator from what a person
//! standing behind the robot sees — the partner's distance, and the force overlay
//! (the 61 raw sensor readings, read as chest/back/channel aggregates) — and answers
//! with a reference arm posture (12 joints) and 8 reference channel forces (raw
//! counts, what the operator's suit sensors would read). Both go only through
//! `retarget::Retargeter` to the robot (see [`crate::episode`]).
//!
//! Behaviour, one decision per 30 Hz frame; every decision takes effect
//! [`OperatorConfig::reaction_delay_s`] after its cue:
//! 1. Idle, arms at rest. Cue: the partner comes closer than
//!    [`OperatorConfig::raise_distance_m`] while approaching → raise the arms to an
//!    open embrace over [`OperatorConfig::raise_duration_s`].
//! 2. Cue: contact on the chest or back (any pad above
//!    [`OperatorConfig::contact_raw`]), or the partner standing still
//!    ([`STILL_TOL_M`] over [`STILL_WINDOW_S`]) within
//!    [`OperatorConfig::close_distance_m`] → close: each arm blends from the open posture
//!    towards a tight embrace at [`OperatorConfig::close_rate_per_s`] until one of its
//!    channels reads contact, then holds the posture and squeezes.
//! 3. Squeeze: channel `c`'s reference force is
//!    `style_c · (base_force_raw + match_gain · P)`, where P is the partner's
//!    pressure (the largest back reading if the back was touched this hug, else the
//!    largest chest reading), first-order smoothed with
//!    [`OperatorConfig::force_time_constant_s`], plus slowly varying noise, capped at
//!    [`OperatorConfig::max_force_raw`].
//! 4. Cue: the partner's pressure falls below [`OperatorConfig::release_fraction`] of
//!    its peak (after [`OperatorConfig::min_hold_s`]; the peak of a steady press, see
//!    [`OperatorConfig::steady_pressure_s`]), or the partner moves away
//!    past the contact distance (its distance at the close cue; with
//!    [`OperatorConfig::retreat_from_squeeze`] at the squeeze's start if farther) by
//!    [`OperatorConfig::retreat_margin_m`] → release:
//!    forces to zero, arms open back to the open posture, then down to rest.
//!
//! With the arms open, a partner standing still after touching an arm pad has
//! arrived too (cue 2), and one that walks [`WALK_AWAY_M`] back from its closest
//! approach without a hug makes the operator lower the arms (release, cue 4).
//!
//! Style and noise are drawn from the operator's seed: the same seed gives the same
//! operator and the same noise.

use std::collections::VecDeque;

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use robots::{Channel, REST_LEFT, RobotModel, SENSOR_COUNT, mirror_arm_q};
use serde::{Deserialize, Serialize};

use crate::episode::{Command, Controller, FrameObs};
use crate::error::{Error, Result};
use crate::partner::spec::check_range;
use crate::partner::stats::{rng_stream, std_normal};

/// A partner counts as approaching when it came this much closer (m) …
pub const APPROACH_M: f64 = 0.05;
/// … within this time (s).
pub const APPROACH_WINDOW_S: f64 = 0.5;
/// A partner counts as standing still when its distance varied by less than this (m)
/// …
pub const STILL_TOL_M: f64 = 0.02;
/// … over this time (s). Judged on its own short window, not as "not approaching":
/// the approach window would keep a partner who just stopped "approaching" for up to
/// `APPROACH_WINDOW_S − APPROACH_M / speed`, delaying the close by ~0.4 s.
pub const STILL_WINDOW_S: f64 = 0.2;

/// A partner this much farther than its closest approach while the arms are open has
/// walked away: the operator lowers the arms (m).
pub const WALK_AWAY_M: f64 = 0.3;

/// RNG stream id of the operator's style and noise.
pub const STREAM_OPERATOR: u64 = 0x4f50_4552; // "OPER"

/// Left-arm open embrace, joints 1–6 (rad): upper arm raised to shoulder height and
/// swung out sideways, elbow bent forward, hands about 1 m apart — room for the
/// partner to step in between.
pub const OPEN_LEFT: [f64; 6] = [-2.1, 0.5, 0.0, -1.2, 0.0, 2.5];
/// Left-arm tight embrace, joints 1–6 (rad): forearms crossing behind a small
/// partner's back. The operator closes from [`OPEN_LEFT`] towards it until contact.
pub const TIGHT_LEFT: [f64; 6] = [-2.0, 1.5, 0.5, -1.8, 0.0, 2.2];

/// Parameters of the scripted operator. Forces in raw counts, times in s, distances
/// in m (partner distance: horizontal, robot origin to the partner's mid-hip).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OperatorConfig {
    /// Delay between a cue and the operator's reaction (s), 0–2.
    pub reaction_delay_s: f64,
    /// Relative spread of the operator's reaction delay and speeds between seeds (0–0.5).
    pub style_spread: f64,
    /// Partner distance below which an approaching partner makes the operator raise
    /// the arms (m).
    pub raise_distance_m: f64,
    /// Time to raise the arms from rest to the open embrace (s).
    pub raise_duration_s: f64,
    /// Partner distance below which a partner standing still makes the
    /// operator close even without chest/back contact (their arms already around the
    /// robot's shoulders) (m).
    pub close_distance_m: f64,
    /// Closing speed: fraction of the open → tight blend per second.
    pub close_rate_per_s: f64,
    /// A pad reading at or above this counts as contact (raw).
    pub contact_raw: f64,
    /// Squeeze force asked on every channel once squeezing, before matching (raw).
    pub base_force_raw: f64,
    /// Reference force per raw count of partner pressure.
    pub match_gain: f64,
    /// Relative weights of the 4 channels of an arm (hand, forearm distal, forearm
    /// proximal, upper arm), each in 0–2.
    pub channel_weights: [f64; 4],
    /// Largest reference force the operator ever asks (raw, ≤ 255).
    pub max_force_raw: f64,
    /// Time constant of the reference forces following their target (s).
    pub force_time_constant_s: f64,
    /// Standard deviation of the operator's force noise (raw).
    pub force_noise_raw: f64,
    /// Correlation time of that noise (s).
    pub force_noise_time_s: f64,
    /// Pressure below this fraction of its peak means the partner lets go (0–1).
    pub release_fraction: f64,
    /// Shortest squeeze before a release cue counts (s).
    pub min_hold_s: f64,
    /// A pressure drop means the partner lets go only once the partner has pressed
    /// steadily — perceived pressure at or above `contact_raw` without a break — for
    /// this long during the squeeze; the peak it is compared with is taken over those
    /// steady stretches only. A brief bump while the arms settle (a forearm knocking
    /// the chest and sliding off) is not an embrace, and its end is no release cue: the
    /// operator then waits for the partner to move away (s).
    pub steady_pressure_s: f64,
    /// Partner moving this far beyond its contact distance also means release (m).
    pub retreat_margin_m: f64,
    /// The contact distance of the retreat cue is the larger of the partner's distance
    /// at the close cue and at the squeeze's start (the first arm contact). Off (the
    /// default): the close cue's alone, from which a partner settling back into the
    /// embrace (a tall one stopped by the open arms, then pushed back by the closing
    /// ones) has already "retreated" once the squeeze began. It stays off because on
    /// the nine paper-preset datasets of seeds 2020–2028 it lifts the operator's own reference
    /// run from 342 to 346 of 594 trials, but the model trained on its demonstrations
    /// falls from 345 to 337, and a partner held in the embrace who cannot step back
    /// 8 cm is never let go (two more seed-2027 demos ran to the time limit; RESULTS.md,
    /// session 18).
    pub retreat_from_squeeze: bool,
    /// Lowers the open and tight embraces by turning joint 1 (the shoulder's raise)
    /// this far back towards rest in both (rad, 0–0.6): the close then sweeps lower
    /// than head height. 0 (default): the postures [`OPEN_LEFT`] and [`TIGHT_LEFT`] as
    /// they are. Measured at 0.2 on the nine paper-preset datasets of seeds 2020–2028
    /// (RESULTS.md, session 18): the operator's own reference run gains (342 → 387 of
    /// 594; comfort failures 112 → 61), but the model trained on its demonstrations
    /// loses on every dataset (345 → 304; `safety` failures 85 → 122).
    pub embrace_lower_rad: f64,
    /// Time to open the arms back to the open posture on release (s).
    pub open_duration_s: f64,
    /// Time to lower the arms from the open posture to rest (s).
    pub lower_duration_s: f64,
}

impl Default for OperatorConfig {
    fn default() -> Self {
        Self {
            reaction_delay_s: 0.25,
            style_spread: 0.15,
            raise_distance_m: 1.9,
            raise_duration_s: 1.0,
            close_distance_m: 0.7,
            close_rate_per_s: 0.8,
            contact_raw: 10.0,
            base_force_raw: 30.0,
            match_gain: 0.4,
            channel_weights: [1.0, 1.0, 0.85, 0.7],
            max_force_raw: 120.0,
            force_time_constant_s: 0.3,
            force_noise_raw: 3.0,
            force_noise_time_s: 0.5,
            release_fraction: 0.35,
            min_hold_s: 0.5,
            steady_pressure_s: 1.5,
            retreat_margin_m: 0.08,
            retreat_from_squeeze: false,
            embrace_lower_rad: 0.0,
            open_duration_s: 0.8,
            lower_duration_s: 1.0,
        }
    }
}

impl OperatorConfig {
    /// Checks every field; errors name it.
    pub fn validate(&self) -> Result<()> {
        check_range(
            "operator.reaction_delay_s",
            self.reaction_delay_s,
            0.0,
            2.0,
            "s",
        )?;
        check_range("operator.style_spread", self.style_spread, 0.0, 0.5, "")?;
        check_range(
            "operator.raise_distance_m",
            self.raise_distance_m,
            0.3,
            5.0,
            "m",
        )?;
        check_range(
            "operator.raise_duration_s",
            self.raise_duration_s,
            0.1,
            5.0,
            "s",
        )?;
        check_range(
            "operator.close_distance_m",
            self.close_distance_m,
            0.1,
            3.0,
            "m",
        )?;
        check_range(
            "operator.close_rate_per_s",
            self.close_rate_per_s,
            0.05,
            10.0,
            "1/s",
        )?;
        check_range("operator.contact_raw", self.contact_raw, 0.5, 100.0, "raw")?;
        check_range(
            "operator.base_force_raw",
            self.base_force_raw,
            0.0,
            255.0,
            "raw",
        )?;
        check_range("operator.match_gain", self.match_gain, 0.0, 5.0, "")?;
        for (i, w) in self.channel_weights.iter().enumerate() {
            check_range(&format!("operator.channel_weights[{i}]"), *w, 0.0, 2.0, "")?;
        }
        check_range(
            "operator.max_force_raw",
            self.max_force_raw,
            1.0,
            255.0,
            "raw",
        )?;
        check_range(
            "operator.force_time_constant_s",
            self.force_time_constant_s,
            0.0,
            5.0,
            "s",
        )?;
        check_range(
            "operator.force_noise_raw",
            self.force_noise_raw,
            0.0,
            50.0,
            "raw",
        )?;
        check_range(
            "operator.force_noise_time_s",
            self.force_noise_time_s,
            0.01,
            10.0,
            "s",
        )?;
        check_range(
            "operator.release_fraction",
            self.release_fraction,
            0.0,
            1.0,
            "",
        )?;
        check_range("operator.min_hold_s", self.min_hold_s, 0.0, 20.0, "s")?;
        check_range(
            "operator.steady_pressure_s",
            self.steady_pressure_s,
            0.0,
            20.0,
            "s",
        )?;
        check_range(
            "operator.retreat_margin_m",
            self.retreat_margin_m,
            0.0,
            2.0,
            "m",
        )?;
        check_range(
            "operator.embrace_lower_rad",
            self.embrace_lower_rad,
            0.0,
            0.6,
            "rad",
        )?;
        check_range(
            "operator.open_duration_s",
            self.open_duration_s,
            0.1,
            5.0,
            "s",
        )?;
        check_range(
            "operator.lower_duration_s",
            self.lower_duration_s,
            0.1,
            5.0,
            "s",
        )
    }
}

/// What the operator is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OperatorPhase {
    /// Arms at rest, watching.
    Idle,
    /// Raising the arms to the open embrace.
    Raising,
    /// Arms open, waiting for contact.
    Open,
    /// Closing the arms around the partner.
    Closing,
    /// Squeezing, matching the partner's pressure.
    Squeezing,
    /// Letting go: forces off, arms opening.
    Releasing,
    /// Lowering the arms to rest.
    Lowering,
    /// Back at rest after a hug.
    Done,
}

/// Times (s since the episode start) at which the operator acted, `None` if never.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct OperatorEvents {
    /// Started raising the arms.
    pub raise_s: Option<f64>,
    /// Started closing.
    pub close_s: Option<f64>,
    /// Started squeezing (first arm contact).
    pub squeeze_s: Option<f64>,
    /// Started releasing.
    pub release_s: Option<f64>,
    /// Arms back at rest.
    pub done_s: Option<f64>,
}

/// The operator's personal style, drawn once from its seed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OperatorStyle {
    /// Reaction delay of this operator (s).
    pub reaction_delay_s: f64,
    /// Speed factor on raising, closing, opening and lowering.
    pub speed: f64,
    /// Overall force factor.
    pub force_gain: f64,
    /// Per-channel force factors (`robots::Channel::ALL` order), weights included.
    pub channel_gain: [f64; 8],
}

/// Sensor index sets the operator reads.
#[derive(Debug, Clone)]
struct Aggregates {
    chest: Vec<usize>,
    back: Vec<usize>,
    channels: [Vec<usize>; 8],
}

impl Aggregates {
    fn new(model: &RobotModel) -> Result<Self> {
        let groups = model.groups();
        let of = |prefix: &str| -> Vec<usize> {
            (0..model.sensors().len())
                .filter(|&s| {
                    groups
                        .get(model.sensors()[s].group)
                        .is_some_and(|g| g.starts_with(prefix))
                })
                .collect()
        };
        let chest = of("chest");
        let back = of("back");
        let channels: [Vec<usize>; 8] =
            std::array::from_fn(|c| model.channel_sensors(Channel::ALL[c]));
        if model.sensors().len() != SENSOR_COUNT
            || chest.is_empty()
            || back.is_empty()
            || channels.iter().any(Vec::is_empty)
        {
            return Err(Error::Invalid {
                field: "model sensors".into(),
                reason: format!(
                    "the operator needs {SENSOR_COUNT} sensors with chest, back and 8 channel groups"
                ),
            });
        }
        Ok(Self {
            chest,
            back,
            channels,
        })
    }
}

fn max_of(raw: &[u8; SENSOR_COUNT], idx: &[usize]) -> f64 {
    idx.iter().map(|&i| raw[i] as f64).fold(0.0, f64::max)
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Both arms' joints 1–6 (left then right, `TickInput::reference_q` order) from a
/// left-arm posture, the right arm mirrored.
fn both_arms(left: [f64; 6]) -> [[f64; 6]; 2] {
    let mut l7 = [0.0; 7];
    l7[..6].copy_from_slice(&left);
    let r7 = mirror_arm_q(&l7);
    let mut r = [0.0; 6];
    r.copy_from_slice(&r7[..6]);
    [left, r]
}

/// A left-arm embrace with joint 1 turned `by` rad back towards rest (lower).
fn lowered(mut left: [f64; 6], by: f64) -> [f64; 6] {
    left[0] += by * (REST_LEFT[0] - left[0]).signum();
    left
}

fn lerp6(a: &[f64; 6], b: &[f64; 6], s: f64) -> [f64; 6] {
    std::array::from_fn(|i| a[i] + (b[i] - a[i]) * s)
}

/// The scripted teleoperator (see the module docs).
#[derive(Debug, Clone)]
pub struct ScriptedOperator {
    cfg: OperatorConfig,
    style: OperatorStyle,
    agg: Aggregates,
    rng: ChaCha8Rng,
    rest: [[f64; 6]; 2],
    open: [[f64; 6]; 2],
    tight: [[f64; 6]; 2],
    phase: OperatorPhase,
    phase_start_s: f64,
    /// Pending transition and when it takes effect (cue time + reaction delay).
    pending: Option<(OperatorPhase, f64)>,
    /// Posture at the start of the current phase, per arm.
    from: [[f64; 6]; 2],
    /// Current reference posture, per arm.
    posture: [[f64; 6]; 2],
    /// Per-arm closing blend 0 (open) … 1 (tight).
    close: [f64; 2],
    /// Per-arm: does the arm feel the partner this frame.
    arm_contact: [bool; 2],
    pressure: f64,
    /// Largest perceived pressure while the partner pressed steadily.
    peak_pressure: f64,
    /// How long the perceived pressure has been at or above contact without a break.
    steady_s: f64,
    back_touched: bool,
    /// An arm pad read contact since the arms went up (the partner met the open arms).
    arms_touched: bool,
    /// Closest partner distance since the arms went up (m).
    closest_open_m: f64,
    contact_distance_m: f64,
    recent: VecDeque<f64>,
    force: [f64; 8],
    noise: [f64; 8],
    events: OperatorEvents,
}

impl ScriptedOperator {
    /// An operator for `model` with style and noise drawn from `seed`.
    pub fn new(model: &RobotModel, cfg: &OperatorConfig, seed: u64) -> Result<Self> {
        cfg.validate()?;
        let agg = Aggregates::new(model)?;
        let mut rng = rng_stream(seed, STREAM_OPERATOR);
        let sp = cfg.style_spread;
        let factor = |rng: &mut ChaCha8Rng| (1.0 + sp * std_normal(rng)).clamp(0.5, 1.5);
        let reaction = cfg.reaction_delay_s * factor(&mut rng);
        let speed = factor(&mut rng);
        let force_gain = factor(&mut rng);
        let mut channel_gain = [0.0; 8];
        for (c, g) in channel_gain.iter_mut().enumerate() {
            let jitter: f64 = 1.0 + 0.5 * sp * (2.0 * rng.random::<f64>() - 1.0);
            *g = cfg.channel_weights[c % 4] * jitter;
        }
        let mut rest_left = [0.0; 6];
        rest_left.copy_from_slice(&REST_LEFT[..6]);
        let rest = both_arms(rest_left);
        Ok(Self {
            cfg: cfg.clone(),
            style: OperatorStyle {
                reaction_delay_s: reaction,
                speed,
                force_gain,
                channel_gain,
            },
            agg,
            rng,
            rest,
            open: both_arms(lowered(OPEN_LEFT, cfg.embrace_lower_rad)),
            tight: both_arms(lowered(TIGHT_LEFT, cfg.embrace_lower_rad)),
            phase: OperatorPhase::Idle,
            phase_start_s: 0.0,
            pending: None,
            from: rest,
            posture: rest,
            close: [0.0; 2],
            arm_contact: [false; 2],
            pressure: 0.0,
            peak_pressure: 0.0,
            steady_s: 0.0,
            back_touched: false,
            arms_touched: false,
            closest_open_m: f64::INFINITY,
            contact_distance_m: f64::INFINITY,
            recent: VecDeque::new(),
            force: [0.0; 8],
            noise: [0.0; 8],
            events: OperatorEvents::default(),
        })
    }

    /// The style drawn from the seed.
    pub fn style(&self) -> &OperatorStyle {
        &self.style
    }

    /// Current phase.
    pub fn phase(&self) -> OperatorPhase {
        self.phase
    }

    /// Event times so far.
    pub fn events(&self) -> &OperatorEvents {
        &self.events
    }

    /// The partner pressure the operator currently perceives (raw, smoothed).
    pub fn pressure_raw(&self) -> f64 {
        self.pressure
    }

    fn cue(&mut self, next: OperatorPhase, t: f64) {
        if self.pending.is_none() {
            self.pending = Some((next, t + self.style.reaction_delay_s));
        }
    }

    fn enter(&mut self, next: OperatorPhase, t: f64) {
        self.phase = next;
        self.phase_start_s = t;
        self.from = self.posture;
        self.pending = None;
        match next {
            OperatorPhase::Raising => self.events.raise_s = Some(t),
            OperatorPhase::Closing => self.events.close_s = Some(t),
            OperatorPhase::Squeezing => self.events.squeeze_s = Some(t),
            OperatorPhase::Releasing => self.events.release_s = Some(t),
            OperatorPhase::Done => self.events.done_s = Some(t),
            _ => {}
        }
    }

    /// One decision at frame time `obs.t_s`.
    pub fn step(&mut self, obs: &FrameObs) -> Command {
        let cfg = self.cfg.clone();
        let t = obs.t_s;
        let dt = obs.dt_s;
        let raw = &obs.sensors;
        let chest = max_of(raw, &self.agg.chest);
        let back = max_of(raw, &self.agg.back);
        let channel: [f64; 8] = std::array::from_fn(|c| max_of(raw, &self.agg.channels[c]));
        let body_contact = chest >= cfg.contact_raw || back >= cfg.contact_raw;
        if back >= cfg.contact_raw && self.phase >= OperatorPhase::Closing {
            self.back_touched = true;
        }
        let cue_pressure = if self.back_touched { back } else { chest };
        let a = if cfg.force_time_constant_s > 0.0 {
            1.0 - (-dt / cfg.force_time_constant_s).exp()
        } else {
            1.0
        };
        self.pressure += a * (cue_pressure - self.pressure);
        let distance = obs.partner_distance_m;
        // Approaching: closer by more than APPROACH_M over the last APPROACH_WINDOW_S
        // (standing partners sway by millimetres).
        let window = (APPROACH_WINDOW_S / dt).round().max(1.0) as usize;
        let still_window = (STILL_WINDOW_S / dt).round().max(1.0) as usize;
        if let Some(d) = distance {
            self.recent.push_back(d);
            while self.recent.len() > window.max(still_window) + 1 {
                self.recent.pop_front();
            }
        }
        let approaching = match (
            self.recent
                .iter()
                .rev()
                .nth(window.min(self.recent.len().saturating_sub(1))),
            distance,
        ) {
            (Some(&old), Some(d)) => old - d > APPROACH_M,
            _ => false,
        };
        // Stopped close in front: the partner has arrived. Needs a full still window
        // of distances (a partner only just seen has not been seen standing).
        let near = distance.is_some_and(|d| d < cfg.close_distance_m);
        let still = distance.is_some() && self.recent.len() > still_window && {
            let last = self.recent.iter().rev().take(still_window + 1);
            let (lo, hi) = last.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            });
            hi - lo < STILL_TOL_M
        };
        let raised = matches!(self.phase, OperatorPhase::Raising | OperatorPhase::Open);
        if raised {
            self.arms_touched |= channel.iter().any(|&f| f >= cfg.contact_raw);
            if let Some(d) = distance {
                self.closest_open_m = self.closest_open_m.min(d);
            }
        }
        // A partner stopped by the open arms (long arms meet the robot's hands before
        // its chest) has arrived too, wherever it stands.
        let arrived = body_contact || (still && (near || self.arms_touched));
        let since = t - self.phase_start_s;
        let speed = self.style.speed;

        // --- cues (take effect after the reaction delay) ---
        match self.phase {
            OperatorPhase::Idle => {
                if arrived {
                    self.cue(OperatorPhase::Closing, t);
                } else if approaching && distance.is_some_and(|d| d < cfg.raise_distance_m) {
                    self.cue(OperatorPhase::Raising, t);
                }
            }
            OperatorPhase::Raising | OperatorPhase::Open => {
                if arrived {
                    self.cue(OperatorPhase::Closing, t);
                } else if distance.is_some_and(|d| d > self.closest_open_m + WALK_AWAY_M) {
                    // The partner walks off without a hug: lower the arms.
                    self.cue(OperatorPhase::Releasing, t);
                }
            }
            OperatorPhase::Closing => {
                if self.arm_contact.iter().any(|&c| c) {
                    // Squeezing starts at once: the closing itself was the decision.
                    self.enter(OperatorPhase::Squeezing, t);
                    if cfg.retreat_from_squeeze
                        && let Some(d) = distance
                    {
                        self.contact_distance_m = self.contact_distance_m.max(d);
                    }
                } else if !arrived && since > 3.0 / (cfg.close_rate_per_s * speed) {
                    self.cue(OperatorPhase::Releasing, t);
                }
            }
            OperatorPhase::Squeezing => {
                if self.pressure >= cfg.contact_raw {
                    self.steady_s += dt;
                } else {
                    self.steady_s = 0.0;
                }
                if self.steady_s >= cfg.steady_pressure_s {
                    self.peak_pressure = self.peak_pressure.max(self.pressure);
                }
                // Without a steady press (peak 0) a drop is no cue.
                let weak = self.pressure < cfg.release_fraction * self.peak_pressure;
                let retreat =
                    distance.is_some_and(|d| d > self.contact_distance_m + cfg.retreat_margin_m);
                if since >= cfg.min_hold_s && (weak || retreat) {
                    self.cue(OperatorPhase::Releasing, t);
                }
            }
            OperatorPhase::Releasing => {
                if since >= cfg.open_duration_s / speed {
                    self.enter(OperatorPhase::Lowering, t);
                }
            }
            OperatorPhase::Lowering => {
                if since >= cfg.lower_duration_s / speed {
                    self.enter(OperatorPhase::Done, t);
                }
            }
            OperatorPhase::Done => {}
        }
        if let Some((next, at)) = self.pending
            && t >= at
        {
            self.enter(next, t);
            if next == OperatorPhase::Closing {
                self.contact_distance_m = distance.unwrap_or(f64::INFINITY);
                if self.events.raise_s.is_none() {
                    self.events.raise_s = Some(t);
                }
            }
        }
        let since = t - self.phase_start_s;

        // --- posture ---
        for arm in 0..2 {
            let arm_ch = &channel[4 * arm..4 * arm + 4];
            // Contact as felt this frame: an arm that loses it wraps on again.
            self.arm_contact[arm] = matches!(
                self.phase,
                OperatorPhase::Closing | OperatorPhase::Squeezing
            ) && arm_ch.iter().any(|&f| f >= cfg.contact_raw);
            self.posture[arm] = match self.phase {
                OperatorPhase::Idle | OperatorPhase::Done => self.rest[arm],
                OperatorPhase::Raising => {
                    let s = smoothstep(since * speed / cfg.raise_duration_s);
                    lerp6(&self.from[arm], &self.open[arm], s)
                }
                OperatorPhase::Open => self.open[arm],
                OperatorPhase::Closing | OperatorPhase::Squeezing => {
                    // Finish any raise first (closing from wherever the arm is),
                    // then close until this arm feels the partner.
                    if !self.arm_contact[arm] {
                        self.close[arm] =
                            (self.close[arm] + cfg.close_rate_per_s * speed * dt).min(1.0);
                    }
                    let target = lerp6(
                        &self.open[arm],
                        &self.tight[arm],
                        smoothstep(self.close[arm]),
                    );
                    let s = smoothstep(since * speed / (0.5 * cfg.raise_duration_s));
                    lerp6(&self.from[arm], &target, s)
                }
                OperatorPhase::Releasing => {
                    let s = smoothstep(since * speed / cfg.open_duration_s);
                    lerp6(&self.from[arm], &self.open[arm], s)
                }
                OperatorPhase::Lowering => {
                    let s = smoothstep(since * speed / cfg.lower_duration_s);
                    lerp6(&self.from[arm], &self.rest[arm], s)
                }
            };
        }
        if self.phase == OperatorPhase::Raising && since * speed >= cfg.raise_duration_s {
            self.enter(OperatorPhase::Open, t);
        }

        // --- forces ---
        let rho = (-dt / cfg.force_noise_time_s).exp();
        let innovation = cfg.force_noise_raw * (1.0 - rho * rho).sqrt();
        for n in self.noise.iter_mut() {
            *n = rho * *n + innovation * std_normal(&mut self.rng);
        }
        let squeezing = matches!(self.phase, OperatorPhase::Squeezing);
        for c in 0..8 {
            let wanted = if squeezing {
                let base = cfg.base_force_raw + cfg.match_gain * self.pressure;
                self.style.force_gain * self.style.channel_gain[c] * base
            } else {
                0.0
            };
            let tau = if squeezing {
                cfg.force_time_constant_s
            } else {
                0.5 * cfg.force_time_constant_s
            };
            let a = if tau > 0.0 {
                1.0 - (-dt / tau).exp()
            } else {
                1.0
            };
            self.force[c] += a * (wanted - self.force[c]);
        }
        let mut reference_force = [0.0; 8];
        for (c, out) in reference_force.iter_mut().enumerate() {
            let f = if squeezing {
                self.force[c] + self.noise[c]
            } else {
                self.force[c]
            };
            *out = if f < 0.5 {
                0.0
            } else {
                f.min(cfg.max_force_raw)
            };
        }
        let mut reference_q = [0.0; 12];
        reference_q[..6].copy_from_slice(&self.posture[0]);
        reference_q[6..].copy_from_slice(&self.posture[1]);
        Command {
            reference_q,
            reference_force,
        }
    }
}

impl Controller for ScriptedOperator {
    fn tick(&mut self, obs: &FrameObs) -> Result<Command> {
        Ok(self.step(obs))
    }

    fn name(&self) -> &str {
        "scripted_operator"
    }

    /// At rest: never engaged, or the hug is over.
    fn finished(&self) -> bool {
        matches!(self.phase, OperatorPhase::Idle | OperatorPhase::Done)
    }
}
