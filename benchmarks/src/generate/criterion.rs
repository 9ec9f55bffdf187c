//! Which demonstrations are kept: the significant-contact criterion.
//!
//! A demo is kept when, in the robot's own sensor data,
//! 1. some operator channel's pads (the max over a channel's pads) reached at least
//!    [`KeepCriterion::min_peak_channel_raw`] raw counts, and
//! 2. both arms were in contact (any channel of the arm at or above
//!    `sim::episode::CONTACT_RAW`) in the same frame for at least
//!    [`KeepCriterion::min_both_arms_s`] seconds.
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
}

impl Default for KeepCriterion {
    fn default() -> Self {
        Self {
            min_peak_channel_raw: 25.0,
            min_both_arms_s: 0.5,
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
        (
            true,
            format!("peak channel force {peak:.0} raw, both arms in contact {both_s:.2} s"),
        )
    }
}
