//! `PartnerSpec`: everything that defines one synthetic partner — body measurements
//! and habits — as a TOML-serialisable, validated value. Lists of specs live in TOML
//! files as a `[[partner]]` array.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// Sex of the ANSUR II sub-population a body was drawn from (selects the table row
/// for percentiles; it has no other effect).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Sex {
    #[default]
    Male,
    Female,
}

/// How the partner's arms go around the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum WrapStyle {
    /// Arms below the robot's arms, around its torso, hands on its back.
    #[default]
    Under,
    /// Arms raised above the robot's arms, around its shoulders.
    Over,
}

/// Body measurements (ANSUR II definitions), metres and kilograms.
/// Defaults are the ANSUR II male means (a median adult man).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BodySpec {
    /// Sub-population (table row) the body belongs to.
    pub sex: Sex,
    /// Stature (m), 1.2–2.2.
    pub stature_m: f64,
    /// Body mass (kg), 35–200.
    pub weight_kg: f64,
    /// Biacromial breadth, acromion to acromion (m), 0.25–0.55.
    pub biacromial_breadth_m: f64,
    /// Chest depth, front to back at the nipples (m), 0.15–0.45.
    pub chest_depth_m: f64,
    /// Chest circumference (m), 0.6–1.7.
    pub chest_circumference_m: f64,
    /// Chest breadth, side to side (m), 0.2–0.6. Sampled bodies derive it from the
    /// circumference and depth with a stadium cross-section (see `population`).
    pub chest_breadth_m: f64,
    /// Upper arm length, acromion to radiale (m), 0.2–0.45.
    pub upper_arm_length_m: f64,
    /// Forearm length, radiale to stylion (m), 0.15–0.4.
    pub forearm_length_m: f64,
    /// Hand length, wrist crease to fingertip (m), 0.12–0.26.
    pub hand_length_m: f64,
}

impl Default for BodySpec {
    fn default() -> Self {
        let circumference = 1.059;
        let depth = 0.254;
        Self {
            sex: Sex::Male,
            stature_m: 1.756,
            weight_kg: 85.5,
            biacromial_breadth_m: 0.416,
            chest_depth_m: depth,
            chest_circumference_m: circumference,
            chest_breadth_m: crate::partner::population::stadium_breadth(circumference, depth),
            upper_arm_length_m: 0.335,
            forearm_length_m: 0.268,
            hand_length_m: 0.193,
        }
    }
}

/// Habits: how this partner hugs. Times in seconds, speeds in m/s, forces in N.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Habits {
    /// Walking speed of the approach and the step back (m/s), 0.2–1.5.
    pub walk_speed_m_s: f64,
    /// Time standing still before stepping forward (s), 0–5.
    pub start_delay_s: f64,
    /// Time from the first step to the start of the arm raise (s), 0–5: the arm-raise
    /// timing relative to the approach (0 = raise while stepping off).
    pub arm_raise_delay_s: f64,
    /// Duration of the arm raise (s), 0.3–3.
    pub arm_raise_duration_s: f64,
    /// Duration of the wrap, raised arms closing around the robot (s), 0.3–3.
    pub wrap_duration_s: f64,
    /// Over- or under-arm wrap.
    pub wrap: WrapStyle,
    /// Preferred squeeze, as a fraction of the maximal shoulder-adduction and elbow
    /// torques (0–1). The arm motors' torque limit during the hold.
    pub squeeze_strength: f64,
    /// Force with which the torso leans into the robot once in contact (N), 0–150.
    pub chest_press_n: f64,
    /// Hold of a short hug, from squeeze onset to release (s), 0.3–5.
    pub short_hold_s: f64,
    /// Hold of a long hug (s), 1–20, not shorter than `short_hold_s`.
    pub long_hold_s: f64,
    /// Duration of the pressure release before stepping back (s), 0.2–3.
    pub release_duration_s: f64,
    /// Distance stepped back after the hug (m), 0.2–2.5.
    pub step_back_m: f64,
    /// How strongly the partner answers the robot's squeeze (0–3): the squeeze
    /// becomes strength · (1 + gain · tanh(felt / 100 N)), felt being the robot's
    /// force on the partner's back (see `agent`).
    pub response_gain: f64,
    /// Time constant of that answer (s), 0.05–2.
    pub response_time_s: f64,
    /// Length of the pause in the delay edge cases (s), 0.5–10.
    pub edge_delay_s: f64,
    /// Trial-to-trial noise: relative standard deviation of timings, speed and
    /// strength drawn per trial (0–0.5).
    pub trial_noise: f64,
}

impl Default for Habits {
    fn default() -> Self {
        Self {
            walk_speed_m_s: 0.5,
            start_delay_s: 0.5,
            arm_raise_delay_s: 1.0,
            arm_raise_duration_s: 1.0,
            wrap_duration_s: 1.2,
            wrap: WrapStyle::Under,
            squeeze_strength: 0.25,
            chest_press_n: 25.0,
            short_hold_s: 1.5,
            long_hold_s: 4.0,
            release_duration_s: 0.6,
            step_back_m: 1.0,
            response_gain: 1.0,
            response_time_s: 0.3,
            edge_delay_s: 3.0,
            trial_noise: 0.1,
        }
    }
}

/// One partner: a name, a body and habits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PartnerSpec {
    /// Identifier, unique within a partner file (non-empty).
    pub name: String,
    /// Body measurements.
    pub body: BodySpec,
    /// Habits.
    pub habits: Habits,
}

impl Default for PartnerSpec {
    fn default() -> Self {
        Self {
            name: "median".into(),
            body: BodySpec::default(),
            habits: Habits::default(),
        }
    }
}

/// Range check rejecting NaN and infinities, naming the field (shared by sim configs).
pub fn check_range(field: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<()> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(Error::Invalid {
            field: field.into(),
            reason: format!("{v} {unit} is outside [{lo}, {hi}] {unit}"),
        })
    }
}

impl BodySpec {
    /// Checks every measurement against its documented range, and the arm length
    /// against the stature.
    pub fn validate(&self) -> Result<()> {
        check_range("body.stature_m", self.stature_m, 1.2, 2.2, "m")?;
        check_range("body.weight_kg", self.weight_kg, 35.0, 200.0, "kg")?;
        check_range(
            "body.biacromial_breadth_m",
            self.biacromial_breadth_m,
            0.25,
            0.55,
            "m",
        )?;
        check_range("body.chest_depth_m", self.chest_depth_m, 0.15, 0.45, "m")?;
        check_range(
            "body.chest_circumference_m",
            self.chest_circumference_m,
            0.6,
            1.7,
            "m",
        )?;
        check_range("body.chest_breadth_m", self.chest_breadth_m, 0.2, 0.6, "m")?;
        check_range(
            "body.upper_arm_length_m",
            self.upper_arm_length_m,
            0.2,
            0.45,
            "m",
        )?;
        check_range(
            "body.forearm_length_m",
            self.forearm_length_m,
            0.15,
            0.4,
            "m",
        )?;
        check_range("body.hand_length_m", self.hand_length_m, 0.12, 0.26, "m")?;
        let arm = self.upper_arm_length_m + self.forearm_length_m + self.hand_length_m;
        let ratio = arm / self.stature_m;
        if !(0.3..=0.55).contains(&ratio) {
            return Err(Error::Invalid {
                field: "body.upper_arm_length_m".into(),
                reason: format!(
                    "arm length (upper arm + forearm + hand) {arm:.3} m is {ratio:.2} of the \
                     stature; plausible bodies have 0.30–0.55"
                ),
            });
        }
        Ok(())
    }
}

impl Habits {
    /// Checks every habit against its documented range.
    pub fn validate(&self) -> Result<()> {
        check_range(
            "habits.walk_speed_m_s",
            self.walk_speed_m_s,
            0.2,
            1.5,
            "m/s",
        )?;
        check_range("habits.start_delay_s", self.start_delay_s, 0.0, 5.0, "s")?;
        check_range(
            "habits.arm_raise_delay_s",
            self.arm_raise_delay_s,
            0.0,
            5.0,
            "s",
        )?;
        check_range(
            "habits.arm_raise_duration_s",
            self.arm_raise_duration_s,
            0.3,
            3.0,
            "s",
        )?;
        check_range(
            "habits.wrap_duration_s",
            self.wrap_duration_s,
            0.3,
            3.0,
            "s",
        )?;
        check_range(
            "habits.squeeze_strength",
            self.squeeze_strength,
            0.0,
            1.0,
            "",
        )?;
        check_range("habits.chest_press_n", self.chest_press_n, 0.0, 150.0, "N")?;
        check_range("habits.short_hold_s", self.short_hold_s, 0.3, 5.0, "s")?;
        check_range("habits.long_hold_s", self.long_hold_s, 1.0, 20.0, "s")?;
        if self.long_hold_s < self.short_hold_s {
            return Err(Error::Invalid {
                field: "habits.long_hold_s".into(),
                reason: format!(
                    "{} s is shorter than short_hold_s = {} s",
                    self.long_hold_s, self.short_hold_s
                ),
            });
        }
        check_range(
            "habits.release_duration_s",
            self.release_duration_s,
            0.2,
            3.0,
            "s",
        )?;
        check_range("habits.step_back_m", self.step_back_m, 0.2, 2.5, "m")?;
        check_range("habits.response_gain", self.response_gain, 0.0, 3.0, "")?;
        check_range(
            "habits.response_time_s",
            self.response_time_s,
            0.05,
            2.0,
            "s",
        )?;
        check_range("habits.edge_delay_s", self.edge_delay_s, 0.5, 10.0, "s")?;
        check_range("habits.trial_noise", self.trial_noise, 0.0, 0.5, "")?;
        Ok(())
    }
}

impl PartnerSpec {
    /// Checks the name, the body and the habits; errors name the field.
    pub fn validate(&self) -> Result<()> {
        if self.name.trim().is_empty() {
            return Err(Error::Invalid {
                field: "name".into(),
                reason: "must not be empty".into(),
            });
        }
        self.body.validate()?;
        self.habits.validate()
    }

    /// Parses and validates one spec from TOML text (a single partner, no
    /// `[[partner]]` wrapper).
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let spec: PartnerSpec = toml::from_str(text).map_err(|e| Error::Invalid {
            field: "partner".into(),
            reason: e.message().to_string(),
        })?;
        spec.validate()?;
        Ok(spec)
    }

    /// This spec as TOML text (a single partner).
    pub fn to_toml_string(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| Error::Invalid {
            field: "partner".into(),
            reason: e.to_string(),
        })
    }
}

/// File layout of a partner list: `[[partner]]` tables.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PartnerFile {
    #[serde(default)]
    partner: Vec<toml::Value>,
}

/// Reads and validates a partner list (`[[partner]]` array). Errors name the file
/// and the field, e.g. `partner[2] (p002).body.stature_m`. Names must be unique.
pub fn read_partners(path: &Path) -> Result<Vec<PartnerSpec>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_partners(&text, path)
}

/// Parses a partner list from text; `path` only names the source in errors.
pub fn parse_partners(text: &str, path: &Path) -> Result<Vec<PartnerSpec>> {
    let parse_err = |field: String, reason: String| Error::Parse {
        path: path.to_path_buf(),
        field,
        reason,
    };
    let file: PartnerFile =
        toml::from_str(text).map_err(|e| parse_err("<file>".into(), e.message().to_string()))?;
    if file.partner.is_empty() {
        return Err(parse_err("partner".into(), "no [[partner]] entries".into()));
    }
    let mut specs = Vec::with_capacity(file.partner.len());
    for (i, value) in file.partner.into_iter().enumerate() {
        let spec: PartnerSpec = value.try_into().map_err(|e: toml::de::Error| {
            parse_err(format!("partner[{i}]"), e.message().to_string())
        })?;
        if let Err(e) = spec.validate() {
            let (field, reason) = match e {
                Error::Invalid { field, reason } => (field, reason),
                other => ("?".into(), other.to_string()),
            };
            return Err(parse_err(
                format!("partner[{i}] ({}).{field}", spec.name),
                reason,
            ));
        }
        if specs.iter().any(|s: &PartnerSpec| s.name == spec.name) {
            return Err(parse_err(
                format!("partner[{i}].name"),
                format!("duplicate name `{}`", spec.name),
            ));
        }
        specs.push(spec);
    }
    Ok(specs)
}

/// Serialises a partner list as `[[partner]]` TOML text.
pub fn partners_to_toml(specs: &[PartnerSpec]) -> Result<String> {
    #[derive(Serialize)]
    struct Out<'a> {
        partner: &'a [PartnerSpec],
    }
    toml::to_string(&Out { partner: specs }).map_err(|e| Error::Invalid {
        field: "partner".into(),
        reason: e.to_string(),
    })
}

/// Validates and writes a partner list atomically (temporary file in the same
/// directory, then rename).
pub fn write_partners(path: &Path, specs: &[PartnerSpec]) -> Result<()> {
    for (i, s) in specs.iter().enumerate() {
        s.validate().map_err(|e| match e {
            Error::Invalid { field, reason } => Error::Invalid {
                field: format!("partner[{i}] ({}).{field}", s.name),
                reason,
            },
            other => other,
        })?;
    }
    let text = partners_to_toml(specs)?;
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "partners.toml".into());
    let tmp = path.with_file_name(format!(".{file_name}.tmp"));
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    std::fs::write(&tmp, text).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}
