//! Configuration of the online (closed-loop) protocol and of its success criteria.
//! TOML section `[online]` of `--config` (`[online.criteria]`, `[online.bip]`,
//! `[online.episode]` mirror the structs below, `bip::BipConfig` and
//! `sim::episode::EpisodeConfig`).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Thresholds of the objective success criteria (see `criteria` and `online.md`).
/// Forces are raw sensor counts (0–255; 0.3 N per count with the default sensor model),
/// times in s, angles in rad, distances in m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CriteriaConfig {
    /// An arm "is raised" once its joints 1–6 have covered this fraction of the way from
    /// the rest posture to the open embrace (Euclidean joint distance).
    pub raised_fraction: f64,
    /// Largest accepted delay from the partner's arm raise to the robot's (s).
    pub max_raise_delay_s: f64,
    /// The robot may raise its arms at most this long before the partner starts to move
    /// (s): it must wait for the partner to start.
    pub early_raise_tolerance_s: f64,
    /// Least time with contact on both arms at once (s).
    pub min_both_arms_contact_s: f64,
    /// Comfort band of the realised arm force: the median, over the partner's hold, of
    /// each arm's largest channel reading must lie in [lo, hi] (raw).
    pub comfort_band_raw: [f64; 2],
    /// No sensor may ever read more than this (raw; 200 = 60 N on one pad).
    pub safety_cap_raw: f64,
    /// Released: every arm channel reads below this and the robot asks no force above it
    /// (raw).
    pub release_force_raw: f64,
    /// Released: the hands have moved at least this far apart from their closest
    /// approach since the first both-arm contact (m) — the arms are opening.
    pub release_opening_m: f64,
    /// Largest accepted delay from the partner's release cue to the robot's release (s).
    pub max_release_delay_s: f64,
    /// The robot's embrace (both arms in contact → release) may differ from the
    /// partner's (contact → release cue) by at most max(this, `duration_fraction` ×
    /// the partner's) (s).
    pub duration_tolerance_s: f64,
    /// See `duration_tolerance_s`.
    pub duration_fraction: f64,
    /// "At rest": both arms' raise progress (the same measure as `raised_fraction`)
    /// stays at or below this. A fraction of the rest → open-embrace motion rather than
    /// a joint tolerance around the nominal rest posture, because the model's basis
    /// reconstruction of the demos' first frames sits a few tenths of a radian from
    /// that posture while the arms are still (see `online.md`).
    pub rest_fraction: f64,
    /// "No force demand": the reference force of every channel stays at or below this
    /// (raw).
    pub no_demand_raw: f64,
    /// Hugging the air: each arm's closure (0 = open embrace, 1 = tight embrace, along
    /// the open → tight posture line) stays at or below this.
    pub max_air_closure: f64,
    /// No contact: "squeezing" means an arm channel reading at or above this (raw).
    pub squeeze_raw: f64,
    /// No contact: the robot must be back near rest (raise progress below
    /// `raised_fraction`) within this time after the partner finished (s).
    pub max_hold_after_done_s: f64,
}

impl Default for CriteriaConfig {
    fn default() -> Self {
        CriteriaConfig {
            raised_fraction: 0.5,
            max_raise_delay_s: 3.0,
            early_raise_tolerance_s: 0.25,
            min_both_arms_contact_s: 0.5,
            comfort_band_raw: [6.0, 140.0],
            safety_cap_raw: 200.0,
            release_force_raw: 6.0,
            release_opening_m: 0.10,
            max_release_delay_s: 2.5,
            duration_tolerance_s: 1.5,
            duration_fraction: 0.3,
            rest_fraction: 0.25,
            no_demand_raw: 10.0,
            max_air_closure: 0.5,
            squeeze_raw: 20.0,
            max_hold_after_done_s: 4.0,
        }
    }
}

fn bad(field: &str, reason: String) -> Error {
    Error::arg(format!("online.{field}"), reason)
}

fn check(field: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(bad(field, format!("must be in [{lo}, {hi}], got {v}")))
    }
}

impl CriteriaConfig {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<()> {
        check("criteria.raised_fraction", self.raised_fraction, 0.01, 1.0)?;
        check(
            "criteria.max_raise_delay_s",
            self.max_raise_delay_s,
            0.0,
            60.0,
        )?;
        check(
            "criteria.early_raise_tolerance_s",
            self.early_raise_tolerance_s,
            0.0,
            60.0,
        )?;
        check(
            "criteria.min_both_arms_contact_s",
            self.min_both_arms_contact_s,
            0.0,
            60.0,
        )?;
        let [lo, hi] = self.comfort_band_raw;
        check("criteria.comfort_band_raw[0]", lo, 0.0, 255.0)?;
        check("criteria.comfort_band_raw[1]", hi, lo, 255.0)?;
        check("criteria.safety_cap_raw", self.safety_cap_raw, 1.0, 255.0)?;
        check(
            "criteria.release_force_raw",
            self.release_force_raw,
            0.0,
            255.0,
        )?;
        check(
            "criteria.release_opening_m",
            self.release_opening_m,
            0.0,
            2.0,
        )?;
        check(
            "criteria.max_release_delay_s",
            self.max_release_delay_s,
            0.0,
            60.0,
        )?;
        check(
            "criteria.duration_tolerance_s",
            self.duration_tolerance_s,
            0.0,
            60.0,
        )?;
        check(
            "criteria.duration_fraction",
            self.duration_fraction,
            0.0,
            10.0,
        )?;
        check("criteria.rest_fraction", self.rest_fraction, 0.0, 1.0)?;
        check("criteria.no_demand_raw", self.no_demand_raw, 0.0, 255.0)?;
        check("criteria.max_air_closure", self.max_air_closure, 0.0, 2.0)?;
        check("criteria.squeeze_raw", self.squeeze_raw, 0.0, 255.0)?;
        check(
            "criteria.max_hold_after_done_s",
            self.max_hold_after_done_s,
            0.0,
            600.0,
        )
    }
}

/// Process noise q of the online filter (phase velocity random walk, per sample; the
/// fitted model is the same as Table I's, whose filter uses bip's 1e-8). With 1e-8 the
/// ensemble's phase velocity hardly adapts in closed loop: the phase runs on its prior
/// while nobody moves. Selected with `hugbench --seed 2021 online` (`[online.bip]
/// process_noise`) on a paper-preset dataset generated with seed 2021, not the
/// reported 2020: success 11/66 at 1e-8, 17/66 at 1e-7 (doing nothing 0/6 → 6/6),
/// 16/66 at 3e-7 and 1e-6, 11/66 at 1e-5 — a plateau within the binomial noise; r_floor
/// 1e3 instead of 1e4 gave 17–18/66 but is worse offline. Offline the same change costs
/// joint accuracy (Group + OLS 0.134 → 0.150 rad on that dataset; 0.167 at 1e-6), so
/// Table I keeps 1e-8.
pub const ONLINE_PROCESS_NOISE: f64 = 1e-7;

/// Measurement-noise floor of the keypoint DoFs in the online filter (px²), instead of
/// [`crate::offline::HUG_R_FLOOR`] (1e4), which the sensor DoFs keep. The fitted basis
/// weights are Table I's; only the filter trusts the partner's pose more, so its phase
/// follows the partner's step back sooner (release median 2.31 / 2.54 / 2.14 s →
/// 2.08 / 2.48 / 2.07 s). Compared on the paper-preset datasets of seeds 2020–2022 with
/// `hugbench [--config C] sweep --job online --param data_seed=2020,2021,2022`
/// (`[[online.bip.kind_r_floors]] kind = "pose"`): 1e4 88/198, 1e3 94/198, 3e3 106/198.
/// That selection includes the reported seed 2020, so 3e3 was checked on three fresh
/// datasets (seeds 2023–2025): 70/198 with 1e4, 83/198 with 3e3, better on each of
/// the six datasets. (All under the criteria before they left out self-deformation;
/// see RESULTS.md, session 7.)
pub const ONLINE_POSE_R_FLOOR: f64 = 3e3;

/// Measurement-noise floor of the robot's own arm-pad DoFs in the online filter (raw²),
/// instead of [`crate::offline::HUG_R_FLOOR`] (1e4), which the chest and back pads keep:
/// an arm pad reads what the robot's embrace presses, which online follows the robot's
/// own (lagging, retargeted) motion rather than the partner, and fed back it held the
/// phase to the robot's arms. Applies to the DoFs named by [`ONLINE_ARM_PAD_PREFIXES`].
/// Compared with `hugbench [--config C] online --data D --out O` on the nine paper-preset
/// datasets of the session-13 sweeps (seeds 2020–2028; `[[online.bip.dof_r_floors]]`),
/// against 1e4: 106 → 112, 83 → 89 and 76 → 79 of 198 per set of three; on three fresh
/// datasets (`hugbench sweep --job online --param data_seed=2029,2030,2031`) 85 → 93.
/// Over the twelve, +1.9 per 66 (standard error 0.8); the reported seed 2020 alone goes
/// 35 → 31. 1e6 gave 111 on seeds 2020–2022; lower floors on all input forces (3e3: 91,
/// 1e3: 80) or on the torso pads only (1e3: 98, 3e2: 91) were worse (RESULTS.md,
/// session 14).
pub const ONLINE_ARM_PAD_R_FLOOR: f64 = 1e5;

/// Model-layout name prefixes of the arm-pad DoFs: the Group variants' arm groups and the
/// All / MIFS variants' arm sensors (every robot sensor named `left_*` / `right_*` is on
/// an arm; the torso's are `chest_*` / `back_*`).
pub const ONLINE_ARM_PAD_PREFIXES: [&str; 4] = [
    "group.left_",
    "group.right_",
    "sensor.left_",
    "sensor.right_",
];

/// The online filter runs bip's forward phase search ([`bip::RelocaliseConfig`], its
/// defaults: 101 phases, 3 nats over 15 samples, jumps ≥ 0.1). Without it the ensemble
/// update stalls in the hold once the partner steps back: the phase halts mid-hug and
/// the partner's step back is absorbed into the pose weights (RESULTS.md, session 9).
/// The margin was read off one traced trial of the seed-2020 dataset; checked with
/// `hugbench [--config C] sweep --job online --param data_seed=...`: seeds 2020–2022
/// 93 → 96/198, fresh seeds 2023–2025 63 → 68/198, no dataset worse, release failures
/// 75 → 57 over the six.
pub const ONLINE_RELOCALISE: bool = true;

/// The online robot's retargeter removes only the part of a step that closes the hands'
/// gap at the hand check (`retarget::RetargetConfig::hand_step_projection`) instead of
/// shortening the whole step; the demonstrations keep the retargeter they were recorded
/// with. Traced in the seed-2020 trial 9 (seen partner, short hug): the hands' capsules
/// met behind the slim partner's back at the 2 cm minimum, the whole step was dropped
/// and both arms stood still at half closure for 1 s with 14–26 raw asked and 1 raw
/// read; with the projection the elbows go on wrapping (medians 34 / 23 raw, contact
/// 0.40 s after the squeeze instead of 1.87 s). Compared with `hugbench [--config C]
/// online --data D --out O` on the paper-preset datasets of seeds 2020–2025
/// (`[online] hand_step_projection = false` for the old robot): 112 → 125 and 89 → 94
/// of 198 (per dataset +5, +2, +6, +4, +4, −3), and on three fresh datasets (seeds
/// 2026–2028) 79 → 94; trials failing `safety` over the nine 98 → 88, release failures
/// up. See RESULTS.md, session 15.
pub const ONLINE_HAND_STEP_PROJECTION: bool = true;

/// Motor damping of the online robot's joints per unit of available torque (s/rad,
/// `sim::robot::SimConfig::kd_per_torque`; the demonstrations are recorded with the
/// sim's 1.0, which reaches the whole torque at 1 rad/s). Traced in the safety
/// failures of the seed-2020 datasets (trials 22, 23, 25, 30): while the partner steps
/// back, its arms drive the robot's wrist and elbow at 1.5–2.5 times the rate limit and
/// the motors resist at full torque, the arm pad pinched at 200–255 raw; with the
/// targets brought to the measured joints (`retarget`'s opt-in
/// `yield_beyond_rate_limit`) the readings still reach 255; with the damping at 0.3
/// they peak at 116–179 raw and three of the four trials succeed. Compared with
/// `hugbench [--config C] online --data D --out O` on the paper-preset datasets of
/// seeds 2020–2028 (`[online] kd_per_torque = 1.0` for the old robot): 313 → 341 of 594 (per dataset +2, +9, −1, +2, +4, +8, 0, +2, +2;
/// mean +3.1 per 66, standard error 1.1), trials failing `safety` 88 → 68; on three
/// fresh datasets (seeds 2029–2031) 99 → 105, `safety` 29 → 31. The same
/// damping for the demonstrations too (`[episode.sim]` for `generate`) scored 92 of
/// 198 on seeds 2023–2025, against 108 online only and 94 before. The scripted
/// operator's reference run (`controller = "operator"`, same robot) loses with it:
/// 145 → 131 of 198 on seeds 2020–2022 (`kd_per_torque = 1.0` gives it the
/// demonstrations' robot). See RESULTS.md, session 16.
pub const ONLINE_KD_PER_TORQUE: f64 = 0.3;

/// Everything `online` needs besides the dataset, the partners and the master seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OnlineConfig {
    /// Model variant driving the robot (paper: Group + OLS). Names as in Table I:
    /// `all`, `mifs`, `group`, `group_ols`.
    pub variant: String,
    /// Phase look-ahead of the references sent to the robot (phase units, 0–1).
    pub lookahead: f64,
    /// Base BIP configuration; the variant sets features / groups / OLS on top.
    /// Default: the offline protocol's (`crate::offline::hug_bip_config`, measurement-
    /// noise floor `HUG_R_FLOOR`), so that Table I and the online test fit one model,
    /// whose filter runs online with [`ONLINE_PROCESS_NOISE`], the keypoint floor
    /// [`ONLINE_POSE_R_FLOOR`], the arm-pad floor [`ONLINE_ARM_PAD_R_FLOOR`] and the
    /// forward phase search ([`ONLINE_RELOCALISE`]).
    pub bip: bip::BipConfig,
    /// Standard long hugs per partner (paper: 6).
    pub long_hugs: usize,
    /// Standard short hugs per partner (paper: 6).
    pub short_hugs: usize,
    /// Trials of each of the five edge cases per partner (paper: 2).
    pub edge_trials: usize,
    /// Novel partners in the paper protocol (paper: 2).
    pub novel_partners: usize,
    /// The protocol runs this many times over (new trial seeds each time, same model
    /// and partners), for tighter intervals on the rates; 1 = the paper's 66 trials.
    pub repeats: usize,
    /// The controller reports itself finished once its phase estimate reaches this.
    pub finish_phase: f64,
    /// Episode settings (physics, sensors, camera, retargeting, start pose). `None`:
    /// the settings the dataset was generated with (its preset's), so the partner
    /// starts where it did in training.
    pub episode: Option<sim::episode::EpisodeConfig>,
    /// The online robot's hand check removes only the gap-closing part of a step
    /// ([`ONLINE_HAND_STEP_PROJECTION`]); it overrides `episode.retarget`'s
    /// `hand_step_projection`, so one key switches it.
    pub hand_step_projection: bool,
    /// Motor damping of the online robot's joints per unit of available torque (s/rad,
    /// [`ONLINE_KD_PER_TORQUE`]); it overrides `episode.sim`'s `kd_per_torque`, so one
    /// key switches it.
    pub kd_per_torque: f64,
    /// Hard limit on a trial's length (s): a robot that never lets go is cut here.
    pub max_duration_s: f64,
    /// Time recorded after both the partner and the controller are done (s).
    pub tail_s: f64,
    /// Success criteria.
    pub criteria: CriteriaConfig,
    /// Perception faults applied to what the controller sees (default: none; see
    /// [`super::Faults`]).
    pub faults: super::Faults,
    /// Who drives the robot: `bip` (the trained model, the online test proper) or
    /// `operator` (the scripted teleoperator that generated the training demos, which
    /// sees the partner's true distance: a reference for what the criteria give a
    /// controller that behaves like the demonstrations; perception faults do not apply).
    pub controller: String,
    /// Keep each trial's episode recording (`OUT/episodes/*.jsonl`, drawn by
    /// `hugbench render`); `hugbench online --record` sets it.
    pub record: bool,
    /// Run only these trial indices (protocol first, then population; empty: all).
    /// A trial's seed derives from its index, so each selected trial is the same as in
    /// the full run; the rates count the selected trials only. `hugbench online
    /// --trial N` adds to it.
    pub trials: Vec<usize>,
}

impl Default for OnlineConfig {
    fn default() -> Self {
        OnlineConfig {
            variant: "group_ols".into(),
            lookahead: 0.05,
            bip: bip::BipConfig {
                process_noise: ONLINE_PROCESS_NOISE,
                kind_r_floors: vec![bip::KindFloor {
                    kind: bip::DofKind::Pose,
                    floor: ONLINE_POSE_R_FLOOR,
                }],
                dof_r_floors: ONLINE_ARM_PAD_PREFIXES
                    .iter()
                    .map(|p| bip::DofFloor {
                        prefix: (*p).into(),
                        floor: ONLINE_ARM_PAD_R_FLOOR,
                    })
                    .collect(),
                relocalise: bip::RelocaliseConfig {
                    enabled: ONLINE_RELOCALISE,
                    ..bip::RelocaliseConfig::default()
                },
                ..crate::offline::hug_bip_config()
            },
            long_hugs: 6,
            short_hugs: 6,
            edge_trials: 2,
            novel_partners: 2,
            repeats: 1,
            finish_phase: 0.97,
            episode: None,
            hand_step_projection: ONLINE_HAND_STEP_PROJECTION,
            kd_per_torque: ONLINE_KD_PER_TORQUE,
            max_duration_s: 30.0,
            tail_s: 1.0,
            criteria: CriteriaConfig::default(),
            faults: super::Faults::default(),
            controller: "bip".into(),
            record: false,
            trials: Vec::new(),
        }
    }
}

/// The variant called `name` (`all`, `mifs`, `group`, `group_ols`, or a Table I label).
pub fn parse_variant(name: &str) -> Result<bip::Variant> {
    let key: String = name
        .to_ascii_lowercase()
        .chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .collect();
    match key.as_str() {
        "all" => Ok(bip::Variant::All),
        "mifs" => Ok(bip::Variant::Mifs),
        "group" => Ok(bip::Variant::Group),
        "groupols" => Ok(bip::Variant::GroupOls),
        _ => Err(bad(
            "variant",
            format!("unknown variant `{name}` (all, mifs, group, group_ols)"),
        )),
    }
}

impl OnlineConfig {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<()> {
        parse_variant(&self.variant)?;
        if !["bip", "operator"].contains(&self.controller.as_str()) {
            return Err(bad(
                "controller",
                format!("unknown controller `{}` (bip, operator)", self.controller),
            ));
        }
        check("lookahead", self.lookahead, 0.0, 1.0)?;
        check("finish_phase", self.finish_phase, 0.0, 1.0)?;
        check("kd_per_torque", self.kd_per_torque, 0.0, 100.0)?;
        if !(1..=100).contains(&self.repeats) {
            return Err(bad(
                "repeats",
                format!("must be in 1..=100, got {}", self.repeats),
            ));
        }
        if self.long_hugs + self.short_hugs + self.edge_trials == 0 {
            return Err(bad("long_hugs", "the protocol has no trials".into()));
        }
        self.bip.validate().map_err(|e| bad("bip", e.to_string()))?;
        if let Some(e) = &self.episode {
            e.validate().map_err(|e| bad("episode", e.to_string()))?;
        }
        check("max_duration_s", self.max_duration_s, 1.0, 600.0)?;
        check("tail_s", self.tail_s, 0.0, 60.0)?;
        self.criteria.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bip::DofKind::InputForce;

    /// The arm-pad prefixes name exactly the robot's arm sensors (those with an operator
    /// channel) and the arm groups, in every variant's naming; the torso keeps the
    /// protocol floor.
    #[test]
    fn the_arm_pad_floor_covers_the_arm_pads_and_nothing_else() {
        let bip = OnlineConfig::default().bip;
        let robot = robots::RobotModel::builtin().expect("built-in robot");
        for s in robot.sensors() {
            let want = if s.channel.is_some() {
                ONLINE_ARM_PAD_R_FLOOR
            } else {
                crate::offline::HUG_R_FLOOR
            };
            let name = format!("sensor.{}", s.name);
            assert_eq!(bip.r_floor_for(&name, InputForce), want, "{name}");
        }
        for (k, g) in robot.groups().iter().enumerate() {
            let name = format!("group.{g}");
            let arm = robot
                .sensors()
                .iter()
                .any(|s| s.group == k && s.channel.is_some());
            let want = if arm {
                ONLINE_ARM_PAD_R_FLOOR
            } else {
                crate::offline::HUG_R_FLOOR
            };
            assert_eq!(bip.r_floor_for(&name, InputForce), want, "{name}");
        }
    }
}
