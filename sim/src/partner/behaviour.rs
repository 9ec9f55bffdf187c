//! Behaviours (what a partner does in one trial), their phases, the per-trial plan
//! drawn from the habits with trial noise, and the ground-truth event times.

use serde::{Deserialize, Serialize};

use super::spec::Habits;
use super::stats::{purpose, rng_stream, std_normal};

/// What the partner does in a trial: the paper's standard hugs and its five online
/// edge cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Behaviour {
    /// Stand ~2 m away, step forward, raise arms, wrap, squeeze, hold briefly,
    /// release pressure, step back.
    StandardHugShort,
    /// The same with a long hold.
    StandardHugLong,
    /// Stand still for the whole trial.
    DoingNothing,
    /// A short hug after an extra pause (`edge_delay_s`) before stepping forward.
    DelayBeforeHugging,
    /// A short hug that pauses (`edge_delay_s`) once the arms are up, before
    /// walking on into the hug.
    DelayAfterRaisingArms,
    /// Raise the arms, wrap and squeeze the air on the spot, release, lower.
    HuggingAirWithoutMoving,
    /// Walk up to a small gap in front of the robot and embrace it without touching:
    /// the arms close on a wide circle and back off from any contact.
    HuggingWithoutContact,
}

impl Behaviour {
    /// Every behaviour, standard hugs first.
    pub const ALL: [Behaviour; 7] = [
        Behaviour::StandardHugShort,
        Behaviour::StandardHugLong,
        Behaviour::DoingNothing,
        Behaviour::DelayBeforeHugging,
        Behaviour::DelayAfterRaisingArms,
        Behaviour::HuggingAirWithoutMoving,
        Behaviour::HuggingWithoutContact,
    ];

    /// The five edge cases of the paper's online tests.
    pub const EDGE_CASES: [Behaviour; 5] = [
        Behaviour::DoingNothing,
        Behaviour::DelayBeforeHugging,
        Behaviour::DelayAfterRaisingArms,
        Behaviour::HuggingAirWithoutMoving,
        Behaviour::HuggingWithoutContact,
    ];

    /// snake_case name, as in files.
    pub fn as_str(self) -> &'static str {
        match self {
            Behaviour::StandardHugShort => "standard_hug_short",
            Behaviour::StandardHugLong => "standard_hug_long",
            Behaviour::DoingNothing => "doing_nothing",
            Behaviour::DelayBeforeHugging => "delay_before_hugging",
            Behaviour::DelayAfterRaisingArms => "delay_after_raising_arms",
            Behaviour::HuggingAirWithoutMoving => "hugging_air_without_moving",
            Behaviour::HuggingWithoutContact => "hugging_without_contact",
        }
    }

    /// Whether this is one of the five edge cases.
    pub fn is_edge_case(self) -> bool {
        !matches!(
            self,
            Behaviour::StandardHugShort | Behaviour::StandardHugLong
        )
    }

    /// Whether the partner walks at all.
    pub fn walks(self) -> bool {
        !matches!(
            self,
            Behaviour::DoingNothing | Behaviour::HuggingAirWithoutMoving
        )
    }

    /// Whether the partner's hold is the long one.
    pub fn long_hold(self) -> bool {
        matches!(self, Behaviour::StandardHugLong)
    }
}

impl std::fmt::Display for Behaviour {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Phase of the partner's phase machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Doing nothing (the whole trial).
    Idle,
    /// Standing before the first step.
    Waiting,
    /// Walking towards the robot (the arms rise during this phase).
    Approaching,
    /// Raising the arms on the spot (hugging the air without moving).
    RaisingArms,
    /// Arms up, standing still (delay after raising arms).
    PausedArmsRaised,
    /// Arms closing around the robot (or the air).
    Wrapping,
    /// Squeezing and holding.
    Holding,
    /// Releasing the pressure, arms opening.
    Releasing,
    /// Stepping back, arms lowering.
    SteppingBack,
    /// Lowering the arms on the spot (hugging the air without moving).
    LoweringArms,
    /// Finished; standing still.
    Done,
}

impl Phase {
    /// snake_case name, as in files.
    pub fn as_str(self) -> &'static str {
        match self {
            Phase::Idle => "idle",
            Phase::Waiting => "waiting",
            Phase::Approaching => "approaching",
            Phase::RaisingArms => "raising_arms",
            Phase::PausedArmsRaised => "paused_arms_raised",
            Phase::Wrapping => "wrapping",
            Phase::Holding => "holding",
            Phase::Releasing => "releasing",
            Phase::SteppingBack => "stepping_back",
            Phase::LoweringArms => "lowering_arms",
            Phase::Done => "done",
        }
    }
}

/// Ground-truth event times of a trial (s since the trial start), `None` until the
/// event happens (or if it never does).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct GroundTruth {
    /// First step forward.
    pub walk_start_s: Option<f64>,
    /// Arms start rising.
    pub arm_raise_start_s: Option<f64>,
    /// Arms fully raised.
    pub arm_raise_end_s: Option<f64>,
    /// First contact with the robot that stopped the approach (torso contact, or an
    /// arm pressing with more than `ARM_STOP_FORCE_N`). Never set by
    /// `hugging_without_contact`, which backs off from any touch: judge accidental
    /// touches from the contact forces.
    pub contact_s: Option<f64>,
    /// Arms start closing.
    pub wrap_start_s: Option<f64>,
    /// Squeeze (hold) begins.
    pub squeeze_start_s: Option<f64>,
    /// Pressure release begins: the partner's cue that the hug is over.
    pub release_start_s: Option<f64>,
    /// Stepping back (or lowering the arms) begins.
    pub step_back_start_s: Option<f64>,
    /// Behaviour finished.
    pub done_s: Option<f64>,
}

/// The concrete numbers of one trial: habits with trial noise applied.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialPlan {
    pub behaviour: Behaviour,
    pub walk_speed_m_s: f64,
    /// Standing time before the first step, including the edge-case delay.
    pub start_delay_s: f64,
    pub arm_raise_delay_s: f64,
    pub arm_raise_duration_s: f64,
    pub wrap_duration_s: f64,
    /// Pause with raised arms (delay after raising arms only, else 0).
    pub pause_s: f64,
    /// Squeeze as a fraction of maximal torque.
    pub squeeze_strength: f64,
    pub chest_press_n: f64,
    /// Hold (short or long per behaviour).
    pub hold_s: f64,
    pub release_duration_s: f64,
    pub step_back_m: f64,
    pub response_gain: f64,
    pub response_time_s: f64,
}

impl TrialPlan {
    /// Draws the plan of one trial. Each timing, the speed, the squeeze and the press
    /// are scaled by an independent factor 1 + `trial_noise`·z (z standard normal,
    /// factor clamped to [0.5, 1.5]) and clamped back into the habit ranges.
    pub fn draw(habits: &Habits, behaviour: Behaviour, seed: u64) -> TrialPlan {
        let mut rng = rng_stream(seed, purpose::TRIAL);
        let sigma = habits.trial_noise;
        let mut f = || (1.0 + sigma * std_normal(&mut rng)).clamp(0.5, 1.5);
        let walk = (habits.walk_speed_m_s * f()).clamp(0.2, 1.5);
        let start = habits.start_delay_s * f();
        let raise_delay = habits.arm_raise_delay_s * f();
        let raise_dur = (habits.arm_raise_duration_s * f()).clamp(0.3, 3.0);
        let wrap_dur = (habits.wrap_duration_s * f()).clamp(0.3, 3.0);
        let strength = (habits.squeeze_strength * f()).clamp(0.0, 1.0);
        let press = habits.chest_press_n * f();
        let short = habits.short_hold_s * f();
        let long = habits.long_hold_s * f();
        let edge = habits.edge_delay_s * f();
        let release = (habits.release_duration_s * f()).clamp(0.2, 3.0);
        let step_back = habits.step_back_m * f();
        TrialPlan {
            behaviour,
            walk_speed_m_s: walk,
            start_delay_s: start
                + if behaviour == Behaviour::DelayBeforeHugging {
                    edge
                } else {
                    0.0
                },
            arm_raise_delay_s: raise_delay,
            arm_raise_duration_s: raise_dur,
            wrap_duration_s: wrap_dur,
            pause_s: if behaviour == Behaviour::DelayAfterRaisingArms {
                edge
            } else {
                0.0
            },
            squeeze_strength: strength,
            chest_press_n: press,
            hold_s: if behaviour.long_hold() {
                long.max(short)
            } else {
                short
            },
            release_duration_s: release,
            step_back_m: step_back,
            response_gain: habits.response_gain,
            response_time_s: habits.response_time_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn behaviour_names_match_serde() {
        for b in Behaviour::ALL {
            let json = serde_json::to_string(&b).unwrap_or_default();
            assert_eq!(json, format!("\"{}\"", b.as_str()));
        }
        let p = serde_json::to_string(&Phase::PausedArmsRaised).unwrap_or_default();
        assert_eq!(p, "\"paused_arms_raised\"");
    }

    #[test]
    fn plan_is_seeded_and_noise_free_plan_is_the_habits() {
        let h = Habits::default();
        let a = TrialPlan::draw(&h, Behaviour::StandardHugLong, 3);
        assert_eq!(a, TrialPlan::draw(&h, Behaviour::StandardHugLong, 3));
        assert_ne!(a, TrialPlan::draw(&h, Behaviour::StandardHugLong, 4));
        let quiet = Habits {
            trial_noise: 0.0,
            ..h.clone()
        };
        let p = TrialPlan::draw(&quiet, Behaviour::DelayBeforeHugging, 9);
        assert_eq!(p.start_delay_s, h.start_delay_s + h.edge_delay_s);
        assert_eq!(p.hold_s, h.short_hold_s);
        assert_eq!(p.squeeze_strength, h.squeeze_strength);
    }
}
