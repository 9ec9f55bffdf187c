//! Which demonstrations are kept: the significant-contact criterion.
//!
//! A demo is kept when, in the robot's own sensor data,
//! 1. some operator channel's pads (the max over a channel's pads) reached at least
//!    [`KeepCriterion::min_peak_channel_raw`] raw counts, and
//! 2. both arms were in contact (any channel of the arm at or above
//!    `sim::episode::CONTACT_RAW`) in the same frame for at least
//!    [`KeepCriterion::min_both_arms_s`] seconds, and
//! 3. the interaction ended before the episode's time limit (with
//!    [`KeepCriterion::drop_timed_out`]).
//!
//! Otherwise it is dropped (still written, `kept: false`) with the failed condition
//! as its reason. This mirrors the paper dropping demonstrations "without significant
//! contact"; the thresholds are ours.

use serde::{Deserialize, Serialize};
use sim::conventions::SAMPLE_HZ;
use sim::episode::EpisodeSummary;

/// Thresholds of the significant-contact criterion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KeepCriterion {
    /// Peak channel reading required (raw counts).
    pub min_peak_channel_raw: f64,
    /// Time with both arms in contact required (s).
    pub min_both_arms_s: f64,
    /// Drop a demo that ran to the episode's time limit: the operator never let go,
    /// so the demo has no end and its time normalisation stretches a stuck embrace
    /// over most of the phase. Seed 2027's paper dataset kept two such demos of its
    /// seen partner (30 s, arms still closed at the end; RESULTS.md, session 18).
    pub drop_timed_out: bool,
}

impl Default for KeepCriterion {
    fn default() -> Self {
        Self {
            min_peak_channel_raw: 25.0,
            min_both_arms_s: 0.5,
            drop_timed_out: true,
        }
    }
}

impl KeepCriterion {
    /// (kept, reason).
    pub fn judge(&self, s: &EpisodeSummary) -> (bool, String) {
        let peak = s.peak_channel_raw.iter().cloned().fold(0.0, f64::max);
        let both_s = s.both_arms_contact_frames as f64 / SAMPLE_HZ as f64;
        if peak < self.min_peak_channel_raw {
            return (
                false,
                format!(
                    "peak channel force {peak:.0} raw < {:.0} raw",
                    self.min_peak_channel_raw
                ),
            );
        }
        if both_s < self.min_both_arms_s {
            return (
                false,
                format!(
                    "both arms in contact {both_s:.2} s < {:.2} s",
                    self.min_both_arms_s
                ),
            );
        }
        if self.drop_timed_out && s.timed_out {
            return (
                false,
                format!(
                    "ran to the time limit ({:.1} s) without the interaction ending",
                    s.duration_s
                ),
            );
        }
        (
            true,
            format!("peak channel force {peak:.0} raw, both arms in contact {both_s:.2} s"),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(peak: f64, both_frames: u32, timed_out: bool) -> EpisodeSummary {
        EpisodeSummary {
            frames: 900,
            duration_s: 30.0,
            peak_sensor_raw: Vec::new(),
            contact_frames: Vec::new(),
            first_contact_s: Vec::new(),
            arm_contact_frames: [both_frames; 2],
            both_arms_contact_frames: both_frames,
            peak_channel_raw: [peak; 8],
            peak_reference_raw: [0.0; 8],
            walked_at_first_contact_m: None,
            joint_travel_rad: 0.0,
            timed_out,
            peak: None,
            robot_peak: None,
            foam_force_sum_by_link_n: Vec::new(),
            arm_foam_force_sum_n: 0.0,
            arm_pad_force_sum_n: 0.0,
        }
    }

    #[test]
    fn a_demo_that_ran_to_the_time_limit_is_dropped_unless_allowed() {
        let keep = KeepCriterion::default();
        let (kept, reason) = keep.judge(&summary(99.0, 600, true));
        assert!(!kept);
        assert!(reason.contains("time limit (30.0 s)"), "{reason}");
        assert!(keep.judge(&summary(99.0, 600, false)).0);
        let allow = KeepCriterion {
            drop_timed_out: false,
            ..KeepCriterion::default()
        };
        assert!(allow.judge(&summary(99.0, 600, true)).0);
        // The contact conditions still come first.
        let (kept, reason) = keep.judge(&summary(10.0, 600, true));
        assert!(
            !kept && reason.contains("peak channel force 10 raw"),
            "{reason}"
        );
    }
}
