//! Controller parameters: gains, dead band, rate limits and safety limits.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Full scale of the robot's 8-bit force sensors (raw counts).
pub const RAW_FULL_SCALE: f64 = 255.0;

/// Parameters of the retargeting controller. Forces are raw sensor counts (0–255),
/// everything else SI (m, s, rad).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RetargetConfig {
    /// Admittance gain: commanded pad speed along its outward normal (towards the
    /// contact) per raw count of force error, (m/s) per count. Mapped to joint space
    /// through the pad Jacobian.
    pub admittance_gain_m_per_s_per_count: f64,
    /// Dead band (raw counts): force errors inside ±dead band command no motion; a
    /// channel reads "in contact" above it and a reference at or below it means "no
    /// force wanted".
    pub dead_band_raw: f64,
    /// Cap on the commanded pad speed along its normal from the force law (m/s).
    pub max_pad_speed_m_per_s: f64,
    /// Press speed of a channel that wants force but reads none yet (at or below the
    /// dead band): it closes the gap at this speed (m/s).
    pub approach_speed_m_per_s: f64,
    /// Reference force (raw) from which a channel approaches at the full
    /// `approach_speed_m_per_s`; below it the approach slows in proportion, so a faint
    /// demand (a model hedging in an edge case) closes slowly. 0: always the full speed
    /// (default). Measured online in RESULTS.md, session 11.
    pub approach_full_force_raw: f64,
    /// Joint velocity cap as a fraction of each joint's Panda velocity limit (0, 1].
    pub velocity_fraction: f64,
    /// Largest change of any joint target in one tick (rad).
    pub max_step_rad: f64,
    /// Targets stay this far inside the joint position limits (rad).
    pub position_margin_rad: f64,
    /// Damping λ of the damped least-squares pad-to-joint mapping (m/rad: pad
    /// Jacobian rows are metres per radian). Pads whose normal-motion Jacobian row is
    /// shorter than λ are treated as unable to move along their normal.
    pub dls_damping_m: f64,
    /// Hard cap on any single sensor (raw counts). Above it the arm backs off (moves
    /// its loaded pads against their outward normals, away from the contact) whatever
    /// the reference says. Saturation is 255.
    pub force_cap_raw: f64,
    /// Outward pad speed while a sensor is over the cap (m/s).
    pub cap_backoff_speed_m_per_s: f64,
    /// Press-speed taper below the cap (raw counts): a channel presses at most at
    /// `max_pad_speed_m_per_s` × (cap − the arm's largest channel reading) / this, so
    /// the last counts to the cap are approached slowly. 0: off.
    pub cap_taper_raw: f64,
    /// While an arm is over the cap its joint targets stay within this of the
    /// measured angles (rad): the motors' push, which grows with the lead (see
    /// `max_motor_lead_rad`), drops at once instead of after the back-off has
    /// unwound the whole lead. Negative: off (the lead unwinds at the back-off speed
    /// only, as before this option).
    pub cap_motor_lead_rad: f64,
    /// A chest or back pad over the cap makes both arms back off like an arm pad
    /// does. Off: the arms hold instead (no channel presses harder; one above its
    /// reference still loosens) — a torso pad is mostly loaded by the partner's own
    /// embrace, which backing off does not relieve but turns into a let-go.
    pub torso_cap_backoff: bool,
    /// A chest or back pad over the cap backs off (or holds) only an arm that touches
    /// the partner: one with a channel reading at least this (raw; above the 6–20 raw
    /// the robot's own bending reads on a closed arm). An arm that touches nothing
    /// cannot be what loads the torso pad, and freezing it stopped the close of
    /// partners who press the chest before the arms arrive (RESULTS.md, session 12).
    /// 0: every arm, touching or not (before session 12). 0–255.
    pub torso_cap_arm_contact_raw: f64,
    /// An arm tracking force with a channel reading more than this above its
    /// reference (raw) holds its targets within `max_motor_lead_rad` of the measured
    /// joints, folded into the force offset. The anti-windup bound only stops the
    /// offset from growing; a reference posture that runs ahead of an arm blocked by
    /// the partner kept the motors pushing however far the pads were over their force
    /// (a hand at 255 raw against 32 asked, RESULTS.md session 13). 20: above the 6–20
    /// raw of the robot's own bending. 0: off (before session 13). 0–255.
    pub over_reference_lead_raw: f64,
    /// On release (no reference force on an arm) the force offset of each joint
    /// returns towards the reference motion at this speed (rad/s).
    pub release_speed_rad_per_s: f64,
    /// Minimum clearance between the two hands' padded surfaces (m): distance between
    /// the hand links' collision capsules (segment distance minus radii), checked by
    /// forward kinematics on the commanded targets. A step that would bring the hands
    /// closer than this, and closer than they already are, is shortened or dropped.
    pub min_hand_distance_m: f64,
    /// Torque-limit proxy, joints 1–6 (rad): the sim's position motors saturate
    /// when the target leads the measured angle by more than max torque / stiffness,
    /// so the force offset never pushes a target further than this from the
    /// measured joint angle (beyond it more offset would buy no more torque).
    /// Default 0.1 rad = 1 / `sim::robot::SimConfig::kp_per_torque` (10 /rad).
    pub max_motor_lead_rad: [f64; 6],
    /// Before contact, move a channel's pads horizontally towards the embrace axis
    /// instead of along their own outward normals. Off by default (see the notes in
    /// tests/tests/retarget_cylinder.rs: it lets the hands reach a cylinder, but
    /// changes the recorded demonstrations).
    pub approach_towards_axis: bool,
    /// Build the hand-separation row on the commanded hands (previous targets), the
    /// pose the hand check judges, instead of the measured ones. Off by default (same
    /// notes).
    pub hand_row_on_targets: bool,
    /// When the hand check shortens an arm's step, keep the held-back part of the
    /// reference motion in a separate hand-hold component (unwound once the hands
    /// have room), so a reference that keeps closing the hands cannot freeze the
    /// targets (see retarget/NOTES.md). On by default since the cap changes above
    /// (`cap_taper_raw`, `cap_motor_lead_rad`): without it, online, the arms of a
    /// closed embrace stayed frozen after the partner had left. Off: the old
    /// behaviour.
    pub hand_hold_in_offsets: bool,
    /// When a step would bring the hands closer than the minimum, first remove only
    /// the part of it that closes their gap (the step minus its component along the
    /// gradient of the hand distance in joint space, linearised at the previous
    /// targets) and keep the rest, so the elbows and wrists can still wrap a slim
    /// partner whose back the hands already meet behind; the shortening below applies
    /// only if that still violates. Off by default: the whole step is shortened.
    pub hand_step_projection: bool,
    /// While the motor-lead bound holds an arm (over the cap: `cap_motor_lead_rad`;
    /// a channel over `over_reference_lead_raw`: `max_motor_lead_rad`), its targets
    /// are brought within that lead of the measured joints even when this is more
    /// than one rate-limited step from the previous targets. A target moved towards
    /// the measured angle commands no motion: it stops the motors resisting a
    /// partner who back-drives the arm faster than the rate limit lets the targets
    /// follow (the lead then grows past the bound and the pad is pinched at full
    /// torque). Position limits still apply; the step is taken back if it brings
    /// the hands closer than the minimum. Off by default: every target step is rate
    /// limited. Measured online (`[online.episode.retarget]`, motor damping 1.0, nine
    /// paper datasets, RESULTS.md session 16): 313 → 322 of 594 (mean +1.0 per 66,
    /// standard error 0.9), trials failing `safety` 88 → 84: the motors' damping
    /// still resists the back-driven joints, which the online robot's lower damping
    /// (`benchmarks::online::ONLINE_KD_PER_TORQUE`) relieves instead; so it is not the
    /// default.
    pub yield_beyond_rate_limit: bool,
    /// A channel is in contact only when its most loaded pad reads more than
    /// `dead_band_raw` above its least loaded one, and in contact its pads steer by
    /// their reading above that least one. A channel's pads tile one link all round,
    /// so a body pressing from one side loads some more than others, while the foam
    /// the robot's own joint flexion squeezes (`sim::sensor::SelfDeformation`: the
    /// hand's at a bent wrist, the elbow crease's, the shoulder's) loads all of them
    /// alike. Off by default: contact is any reading above `dead_band_raw`, so such a
    /// uniform reading counts as contact, and the pads' normals, pointing all round,
    /// cancel in the channel's row (in the cylinder rig's closing reference the four
    /// hand pads read 3–5 raw from the wrist alone and the hand never approaches).
    /// Online it costs (`[online.episode.retarget]`, demos unchanged, seeds 2020 /
    /// 2021 / 2022: 39 / 38 / 35 of 66 against 38 / 54 / 43): the arm parts whose
    /// foam the embrace squeezes (upper arms, proximal forearms) then approach the
    /// partner at the approach speed instead of standing still, and on seed 2021 the
    /// trials it loses fail release (7), comfort (6) and safety (6; up to 255 raw on
    /// a distal forearm). So it stays off (retarget/NOTES.md, session 19). Left out
    /// of the serialised config while off, so datasets generated before it existed
    /// keep their config fingerprint and are reused.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub contact_above_common_mode: bool,
    /// Vertical embrace axis (x, y in the torso/world frame, m): where the partner's
    /// torso is expected. Before contact, each channel presses with its pads that
    /// face this axis (pads tile each link all around, so "inward" needs a target).
    pub embrace_axis_m: [f64; 2],
    /// Opt-in force law for channels in contact (see [`MotorLeadLaw`]); `None`: the
    /// admittance law. Left out of the serialised config while off, so datasets
    /// generated before it existed keep their config fingerprint.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motor_lead_law: Option<MotorLeadLaw>,
}

/// The motor-lead force law: in contact, the joint targets lead the measured joints,
/// along the contact rows' joint-space directions, by the lead whose motor torques
/// press the reference forces, Kp⁻¹ Σ Jᵀ f_ref, plus an integral of the force error
/// (the contact point and normal are only estimated from the pads that read).
/// Position motors in contact push with their lead, so this sets the force directly
/// where the admittance law integrates a pad speed through the contact's stiffness
/// (a loop whose gain changes with every contact's stiffness and lever). The lead's
/// other components follow the reference motion and the approach rows, solved in
/// the contact rows' null space. The force it tracks is the channel's reading (with
/// `contact_above_common_mode` the pads' common floor decides contact only).
/// Measured on the cylinder rig: retarget/NOTES.md, sessions 21–22.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MotorLeadLaw {
    /// Position-motor stiffness of joints 1–6 (N·m/rad): the sim's is torque limit ×
    /// `sim::robot::SimConfig::kp_per_torque`, i.e. the Panda's efforts (87 N·m on
    /// joints 1–4, 12 N·m on 5–7) × `torque_scale` 0.25 × 10 /rad.
    pub stiffness_nm_per_rad: [f64; 6],
    /// Force per raw count of the pads (N), `sim::sensor::SensorConfig::gain_n_per_count`.
    pub sensor_gain_n_per_count: f64,
    /// Time constant with which the lead along the contact rows is brought to the
    /// wanted one (s).
    pub lead_time_constant_s: f64,
    /// Integral gain on the channel force error (1/s): a force error e grows the
    /// pressed force at the rate gain × e.
    pub integral_gain_per_s: f64,
}

impl Default for MotorLeadLaw {
    fn default() -> Self {
        Self {
            stiffness_nm_per_rad: [217.5, 217.5, 217.5, 217.5, 30.0, 30.0],
            sensor_gain_n_per_count: 0.3,
            lead_time_constant_s: 0.036,
            integral_gain_per_s: 10.0,
        }
    }
}

impl MotorLeadLaw {
    fn validate(&self) -> Result<()> {
        for &k in &self.stiffness_nm_per_rad {
            positive(k, "motor_lead_law.stiffness_nm_per_rad")?;
        }
        positive(
            self.sensor_gain_n_per_count,
            "motor_lead_law.sensor_gain_n_per_count",
        )?;
        positive(
            self.lead_time_constant_s,
            "motor_lead_law.lead_time_constant_s",
        )?;
        check(
            self.integral_gain_per_s.is_finite() && self.integral_gain_per_s >= 0.0,
            "motor_lead_law.integral_gain_per_s",
            format!("must be finite and >= 0, got {}", self.integral_gain_per_s),
        )
    }
}

impl Default for RetargetConfig {
    fn default() -> Self {
        Self {
            admittance_gain_m_per_s_per_count: 0.002,
            dead_band_raw: 1.0,
            max_pad_speed_m_per_s: 0.15,
            approach_speed_m_per_s: 0.08,
            approach_full_force_raw: 0.0,
            velocity_fraction: 0.5,
            max_step_rad: 0.05,
            position_margin_rad: 0.02,
            dls_damping_m: 0.05,
            force_cap_raw: 160.0,
            cap_backoff_speed_m_per_s: 0.05,
            cap_taper_raw: 40.0,
            cap_motor_lead_rad: 0.02,
            torso_cap_backoff: true,
            torso_cap_arm_contact_raw: 20.0,
            over_reference_lead_raw: 20.0,
            release_speed_rad_per_s: 1.0,
            min_hand_distance_m: 0.02,
            max_motor_lead_rad: [0.1; 6],
            embrace_axis_m: [0.4, 0.0],
            approach_towards_axis: false,
            hand_row_on_targets: false,
            hand_hold_in_offsets: true,
            hand_step_projection: false,
            yield_beyond_rate_limit: false,
            contact_above_common_mode: false,
            motor_lead_law: None,
        }
    }
}

fn check(ok: bool, field: &'static str, reason: impl Into<String>) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(Error::Config {
            field,
            reason: reason.into(),
        })
    }
}

fn positive(value: f64, field: &'static str) -> Result<()> {
    check(
        value.is_finite() && value > 0.0,
        field,
        format!("must be finite and > 0, got {value}"),
    )
}

/// A force in raw counts, 0 (off) up to full scale.
fn raw_count(value: f64, field: &'static str) -> Result<()> {
    check(
        (0.0..=RAW_FULL_SCALE).contains(&value),
        field,
        format!("must be in [0, {RAW_FULL_SCALE}] raw (0: off), got {value}"),
    )
}

impl RetargetConfig {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<()> {
        positive(
            self.admittance_gain_m_per_s_per_count,
            "admittance_gain_m_per_s_per_count",
        )?;
        check(
            self.dead_band_raw.is_finite() && self.dead_band_raw >= 0.0,
            "dead_band_raw",
            format!("must be finite and >= 0, got {}", self.dead_band_raw),
        )?;
        positive(self.max_pad_speed_m_per_s, "max_pad_speed_m_per_s")?;
        positive(self.approach_speed_m_per_s, "approach_speed_m_per_s")?;
        raw_count(self.approach_full_force_raw, "approach_full_force_raw")?;
        check(
            self.velocity_fraction.is_finite()
                && self.velocity_fraction > 0.0
                && self.velocity_fraction <= 1.0,
            "velocity_fraction",
            format!("must be in (0, 1], got {}", self.velocity_fraction),
        )?;
        positive(self.max_step_rad, "max_step_rad")?;
        check(
            self.position_margin_rad.is_finite()
                && self.position_margin_rad >= 0.0
                && self.position_margin_rad < 0.5,
            "position_margin_rad",
            format!("must be in [0, 0.5), got {}", self.position_margin_rad),
        )?;
        positive(self.dls_damping_m, "dls_damping_m")?;
        check(
            self.force_cap_raw.is_finite()
                && self.force_cap_raw > self.dead_band_raw
                && self.force_cap_raw <= RAW_FULL_SCALE,
            "force_cap_raw",
            format!(
                "must be above dead_band_raw ({}) and <= {RAW_FULL_SCALE}, got {}",
                self.dead_band_raw, self.force_cap_raw
            ),
        )?;
        positive(self.cap_backoff_speed_m_per_s, "cap_backoff_speed_m_per_s")?;
        check(
            self.cap_taper_raw.is_finite() && self.cap_taper_raw >= 0.0,
            "cap_taper_raw",
            format!("must be finite and >= 0, got {}", self.cap_taper_raw),
        )?;
        check(
            self.cap_motor_lead_rad.is_finite(),
            "cap_motor_lead_rad",
            format!("must be finite, got {}", self.cap_motor_lead_rad),
        )?;
        raw_count(self.torso_cap_arm_contact_raw, "torso_cap_arm_contact_raw")?;
        raw_count(self.over_reference_lead_raw, "over_reference_lead_raw")?;
        positive(self.release_speed_rad_per_s, "release_speed_rad_per_s")?;
        check(
            self.min_hand_distance_m.is_finite() && self.min_hand_distance_m >= 0.0,
            "min_hand_distance_m",
            format!("must be finite and >= 0, got {}", self.min_hand_distance_m),
        )?;
        for &lead in &self.max_motor_lead_rad {
            positive(lead, "max_motor_lead_rad")?;
        }
        check(
            self.embrace_axis_m.iter().all(|v| v.is_finite()),
            "embrace_axis_m",
            format!("must be finite, got {:?}", self.embrace_axis_m),
        )?;
        if let Some(law) = &self.motor_lead_law {
            law.validate()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field_of(cfg: &RetargetConfig) -> Option<&'static str> {
        match cfg.validate() {
            Err(Error::Config { field, .. }) => Some(field),
            _ => None,
        }
    }

    /// Off, `contact_above_common_mode` is left out of the serialised config (the
    /// datasets' fingerprint), and a config without it reads back as off.
    #[test]
    fn the_common_mode_option_is_serialised_only_when_on() {
        let off = RetargetConfig::default();
        let text = serde_json::to_string(&off).unwrap();
        assert!(!text.contains("contact_above_common_mode"), "{text}");
        assert_eq!(serde_json::from_str::<RetargetConfig>(&text).unwrap(), off);
        let on = RetargetConfig {
            contact_above_common_mode: true,
            ..RetargetConfig::default()
        };
        let text = serde_json::to_string(&on).unwrap();
        assert!(
            text.contains("\"contact_above_common_mode\":true"),
            "{text}"
        );
        assert_eq!(serde_json::from_str::<RetargetConfig>(&text).unwrap(), on);
    }

    /// Off, `motor_lead_law` is left out of the serialised config; an empty table
    /// switches it on with its defaults; its bad fields are named.
    #[test]
    fn the_motor_lead_law_is_serialised_only_when_on() {
        let off = RetargetConfig::default();
        let text = serde_json::to_string(&off).unwrap();
        assert!(!text.contains("motor_lead_law"), "{text}");
        let on: RetargetConfig = serde_json::from_str(r#"{"motor_lead_law": {}}"#).unwrap();
        assert_eq!(on.motor_lead_law, Some(MotorLeadLaw::default()));
        let text = serde_json::to_string(&on).unwrap();
        assert_eq!(serde_json::from_str::<RetargetConfig>(&text).unwrap(), on);
        let bad = |law: MotorLeadLaw| {
            field_of(&RetargetConfig {
                motor_lead_law: Some(law),
                ..RetargetConfig::default()
            })
        };
        let d = MotorLeadLaw::default();
        let mut stiffness = d.stiffness_nm_per_rad;
        stiffness[4] = 0.0;
        assert_eq!(
            bad(MotorLeadLaw {
                stiffness_nm_per_rad: stiffness,
                ..d.clone()
            }),
            Some("motor_lead_law.stiffness_nm_per_rad")
        );
        assert_eq!(
            bad(MotorLeadLaw {
                sensor_gain_n_per_count: f64::NAN,
                ..d.clone()
            }),
            Some("motor_lead_law.sensor_gain_n_per_count")
        );
        assert_eq!(
            bad(MotorLeadLaw {
                lead_time_constant_s: 0.0,
                ..d.clone()
            }),
            Some("motor_lead_law.lead_time_constant_s")
        );
        assert_eq!(
            bad(MotorLeadLaw {
                integral_gain_per_s: -1.0,
                ..d
            }),
            Some("motor_lead_law.integral_gain_per_s")
        );
    }

    #[test]
    fn default_is_valid() {
        assert!(RetargetConfig::default().validate().is_ok());
    }

    #[test]
    fn each_bad_field_is_named() {
        let d = RetargetConfig::default();
        let cases: Vec<(RetargetConfig, &str)> = vec![
            (
                RetargetConfig {
                    admittance_gain_m_per_s_per_count: 0.0,
                    ..d.clone()
                },
                "admittance_gain_m_per_s_per_count",
            ),
            (
                RetargetConfig {
                    dead_band_raw: f64::NAN,
                    ..d.clone()
                },
                "dead_band_raw",
            ),
            (
                RetargetConfig {
                    max_pad_speed_m_per_s: -1.0,
                    ..d.clone()
                },
                "max_pad_speed_m_per_s",
            ),
            (
                RetargetConfig {
                    approach_speed_m_per_s: 0.0,
                    ..d.clone()
                },
                "approach_speed_m_per_s",
            ),
            (
                RetargetConfig {
                    approach_full_force_raw: f64::NAN,
                    ..d.clone()
                },
                "approach_full_force_raw",
            ),
            (
                RetargetConfig {
                    approach_full_force_raw: -1.0,
                    ..d.clone()
                },
                "approach_full_force_raw",
            ),
            (
                RetargetConfig {
                    velocity_fraction: 1.5,
                    ..d.clone()
                },
                "velocity_fraction",
            ),
            (
                RetargetConfig {
                    max_step_rad: 0.0,
                    ..d.clone()
                },
                "max_step_rad",
            ),
            (
                RetargetConfig {
                    position_margin_rad: -0.1,
                    ..d.clone()
                },
                "position_margin_rad",
            ),
            (
                RetargetConfig {
                    dls_damping_m: f64::INFINITY,
                    ..d.clone()
                },
                "dls_damping_m",
            ),
            (
                RetargetConfig {
                    force_cap_raw: 300.0,
                    ..d.clone()
                },
                "force_cap_raw",
            ),
            (
                RetargetConfig {
                    force_cap_raw: 0.5,
                    ..d.clone()
                },
                "force_cap_raw",
            ),
            (
                RetargetConfig {
                    cap_backoff_speed_m_per_s: 0.0,
                    ..d.clone()
                },
                "cap_backoff_speed_m_per_s",
            ),
            (
                RetargetConfig {
                    cap_taper_raw: -1.0,
                    ..d.clone()
                },
                "cap_taper_raw",
            ),
            (
                RetargetConfig {
                    cap_motor_lead_rad: f64::NAN,
                    ..d.clone()
                },
                "cap_motor_lead_rad",
            ),
            (
                RetargetConfig {
                    torso_cap_arm_contact_raw: 300.0,
                    ..d.clone()
                },
                "torso_cap_arm_contact_raw",
            ),
            (
                RetargetConfig {
                    torso_cap_arm_contact_raw: f64::NAN,
                    ..d.clone()
                },
                "torso_cap_arm_contact_raw",
            ),
            (
                RetargetConfig {
                    over_reference_lead_raw: -1.0,
                    ..d.clone()
                },
                "over_reference_lead_raw",
            ),
            (
                RetargetConfig {
                    release_speed_rad_per_s: -0.5,
                    ..d.clone()
                },
                "release_speed_rad_per_s",
            ),
            (
                RetargetConfig {
                    min_hand_distance_m: f64::NAN,
                    ..d.clone()
                },
                "min_hand_distance_m",
            ),
            (
                RetargetConfig {
                    max_motor_lead_rad: [0.3, 0.3, 0.0, 0.3, 0.3, 0.3],
                    ..d.clone()
                },
                "max_motor_lead_rad",
            ),
            (
                RetargetConfig {
                    embrace_axis_m: [f64::NAN, 0.0],
                    ..d.clone()
                },
                "embrace_axis_m",
            ),
        ];
        for (cfg, field) in cases {
            assert_eq!(field_of(&cfg), Some(field), "{cfg:?}");
        }
    }

    #[test]
    fn serde_round_trip_and_unknown_fields() {
        let d = RetargetConfig::default();
        let text = serde_json::to_string(&d).unwrap();
        let back: RetargetConfig = serde_json::from_str(&text).unwrap();
        assert_eq!(back, d);
        // Missing fields take defaults; unknown fields are rejected.
        let partial: RetargetConfig = serde_json::from_str(r#"{"dead_band_raw": 2.0}"#).unwrap();
        assert_eq!(partial.dead_band_raw, 2.0);
        assert_eq!(partial.force_cap_raw, d.force_cap_raw);
        assert!(serde_json::from_str::<RetargetConfig>(r#"{"gain": 1.0}"#).is_err());
    }
}
