//! Training configuration and the Table I variants as presets.

use serde::{Deserialize, Serialize};

use crate::error::{Result, config_err};
use crate::group::SensorGroup;
use crate::layout::DofKind;

/// Which input-force (sensor) DoFs enter the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Features {
    /// Every sensor DoF as is.
    #[default]
    All,
    /// Sensors chosen by MIFS (see [`crate::mi`]); the others are dropped.
    Mifs,
    /// Sensors replaced by the max over each of [`BipConfig::groups`]; ungrouped sensors dropped.
    Group,
}

/// How the ensemble update treats the measurement noise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum EnsembleUpdate {
    /// Stochastic EnKF (intprim's form): each member is updated towards the observation plus
    /// its own draw of N(0, R), so the filter's path depends on its seed.
    #[default]
    Perturbed,
    /// Deterministic EnKF (Sakov & Oke 2008): the mean takes the Kalman update and each
    /// member's anomaly half the gain; no draws, so small ensembles take no sampling noise
    /// from R.
    Deterministic,
}

/// A global phase search guarding the ensemble's local update: the ensemble update moves
/// the phase only along the members' correlation of phase and observation, which vanishes
/// where the observations hardly change with phase (a hold), so a partner who moves on is
/// absorbed into the weights instead. Each sample, the ensemble-mean weights are evaluated
/// on the grid phases at least `min_jump` ahead of the estimate; when the best of them
/// explains the observation better than the estimate by `margin_nats` (Gaussian
/// log-likelihood with R) on `samples` consecutive samples, every member's phase moves by
/// the jump to that sample's best. Forwards only: the start and end of an interaction can
/// look alike, and the interaction never runs back.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RelocaliseConfig {
    /// Run the search (off: intprim's filter).
    pub enabled: bool,
    /// Candidate phases, evenly spaced over [0, 1].
    pub grid: usize,
    /// Log-likelihood margin (nats) a candidate must win by.
    pub margin_nats: f64,
    /// Consecutive samples the margin must hold before the members move.
    pub samples: usize,
    /// Smallest jump considered (phase).
    pub min_jump: f64,
}

impl Default for RelocaliseConfig {
    fn default() -> Self {
        RelocaliseConfig {
            enabled: false,
            grid: 101,
            margin_nats: 3.0,
            samples: 15,
            min_jump: 0.1,
        }
    }
}

/// MIFS parameters (used when `features = "mifs"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MifsConfig {
    /// Stop when the best MIFS gain is below this (nats). Paper: 0.07.
    pub threshold: f64,
    /// Redundancy weight β of Battiti's criterion I(f;C) − β Σ I(f;s).
    pub beta: f64,
    /// Equal-frequency bins per variable; `None` = ⌈E^{1/3}⌉ clamped to [2, 64].
    pub bins: Option<usize>,
    /// Apply the Miller–Madow bias correction to the plug-in MI.
    pub bias_correction: bool,
    /// Upper bound on the number of selected sensors (`None` = no bound).
    pub max_selected: Option<usize>,
}

impl Default for MifsConfig {
    fn default() -> Self {
        MifsConfig {
            threshold: 0.07,
            beta: 0.5,
            bins: None,
            bias_correction: true,
            max_selected: None,
        }
    }
}

/// OLS basis selection for force DoFs (see [`crate::ols`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OlsConfig {
    /// Number of candidate centres, evenly spaced over [0, `basis_max_centre`].
    pub candidates: usize,
    /// Variance σ² (phase²) of the candidate (and chosen) Gaussians.
    pub variance: f64,
    /// Stop when the unexplained energy fraction 1 − Σ err is below this (Chen's ρ).
    pub tolerance: f64,
    /// Upper bound on the number of chosen centres.
    pub max_count: usize,
    /// Common phase samples each demo is resampled to for the shared selection.
    pub phase_samples: usize,
}

impl Default for OlsConfig {
    fn default() -> Self {
        OlsConfig {
            candidates: 41,
            variance: 0.01,
            tolerance: 0.01,
            max_count: 6,
            phase_samples: 101,
        }
    }
}

/// A uniform basis for all DoFs of one kind, replacing the default one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KindBasis {
    /// DoF kind it applies to.
    pub kind: DofKind,
    /// Functions per DoF.
    pub count: usize,
    /// Variance σ² (phase²).
    pub variance: f64,
}

/// A measurement-noise floor for all DoFs of one kind, replacing [`BipConfig::r_floor`]
/// for them (kinds are measured in different units: pixels, raw counts).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KindFloor {
    /// DoF kind it applies to.
    pub kind: DofKind,
    /// Floor added to the DoF's training MSE (DoF units²).
    pub floor: f64,
}

/// A measurement-noise floor for the DoFs whose model-layout name starts with `prefix`
/// (say `group.left_`), replacing the kind's floor for them: DoFs of one kind can differ
/// in how much they should be trusted (the robot's own arm pads read what the robot
/// presses, the torso pads what the partner does).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DofFloor {
    /// Start of the model-layout DoF names it applies to (non-empty).
    pub prefix: String,
    /// Floor added to the DoF's training MSE (DoF units²).
    pub floor: f64,
}

/// The phase velocity a warped demo's member starts with (see [`OnsetAlignment`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum OnsetVelocity {
    /// The pace of the demo's warped approach, `phase` / onset sample: members then agree
    /// on when the squeeze comes in real time, however long they hold.
    #[default]
    Approach,
    /// 1 / (T − 1), as without the warp.
    Mean,
}

/// Time-warps every demonstration before the fit so that its force onset (the first
/// sample at which any operator-force DoF reaches `threshold`) lies at `phase`: the
/// samples before it are stretched or squeezed linearly onto [0, `phase`], the rest onto
/// [`phase`, 1]. A demo whose onset is its first or last sample, or that never reaches
/// the threshold, is left as it is. Off by default (the paper's linear phase).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OnsetAlignment {
    /// Phase of the force onset in every warped demo, in (0, 1).
    pub phase: f64,
    /// Operator-force level (raw) that marks the onset.
    pub threshold: f64,
    /// Phase velocity of the warped demos' members.
    #[serde(default)]
    pub velocity: OnsetVelocity,
}

/// Everything `fit` needs. Units: phase is dimensionless in [0, 1]; phase velocity is phase
/// per sample; R and its floor are in the DoF's own squared units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BipConfig {
    /// Uniform basis: functions per DoF.
    pub basis_count: usize,
    /// Uniform basis: variance σ² (phase²).
    pub basis_variance: f64,
    /// Centres span [0, this] (intprim: 1.01).
    pub basis_max_centre: f64,
    /// Per-kind uniform bases overriding the default (OLS, when on, still overrides force DoFs).
    /// MIFS scores sensors on the default basis.
    pub kind_bases: Vec<KindBasis>,
    /// Per-sample ridge λ/T of the weight fit (ΨᵀΨ + λI) w = Ψᵀy.
    pub ridge: f64,
    /// Sensor feature mode.
    pub features: Features,
    /// Sensor groups (names of input-force DoFs), used when `features = "group"`.
    pub groups: Vec<SensorGroup>,
    /// MIFS parameters.
    pub mifs: MifsConfig,
    /// OLS basis for force DoFs; `None` = uniform basis everywhere.
    pub ols: Option<OlsConfig>,
    /// Spectral density q of the piecewise white noise on (phase, phase velocity), per sample:
    /// Q = q·[[1/4, 1/2], [1/2, 1]].
    pub process_noise: f64,
    /// Keep every member's phase velocity ≥ 0 (after each prediction and update): the
    /// interaction may halt but never runs backwards. Off: intprim's unconstrained filter.
    pub monotone_phase: bool,
    /// Ensemble update form (perturbed observations or deterministic).
    pub update: EnsembleUpdate,
    /// Global phase search after each update (off by default).
    pub relocalise: RelocaliseConfig,
    /// Added to each DoF's training reconstruction MSE to give R (DoF units²).
    pub r_floor: f64,
    /// Per-kind floors overriding `r_floor` for the DoFs of that kind.
    pub kind_r_floors: Vec<KindFloor>,
    /// Per-name floors overriding both for the DoFs whose name matches; the first
    /// matching prefix wins.
    pub dof_r_floors: Vec<DofFloor>,
    /// Align the demos' force onsets in phase before the fit; `None` = off.
    pub onset_alignment: Option<OnsetAlignment>,
    /// Ensemble size cap; with fewer than the demos a seeded subset is used. `None` = all.
    pub ensemble_size: Option<usize>,
    /// Master seed (ensemble subset, filter perturbations).
    pub seed: u64,
}

impl Default for BipConfig {
    fn default() -> Self {
        BipConfig {
            basis_count: 8,
            basis_variance: 0.05,
            basis_max_centre: 1.01,
            kind_bases: Vec::new(),
            ridge: 1e-4,
            features: Features::All,
            groups: Vec::new(),
            mifs: MifsConfig::default(),
            ols: None,
            process_noise: 1e-8,
            monotone_phase: false,
            update: EnsembleUpdate::Perturbed,
            relocalise: RelocaliseConfig::default(),
            r_floor: 1e-4,
            kind_r_floors: Vec::new(),
            dof_r_floors: Vec::new(),
            onset_alignment: None,
            ensemble_size: None,
            seed: 0,
        }
    }
}

fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(config_err(
            field,
            format!("must be finite and > 0, got {v}"),
        ))
    }
}

fn non_negative(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(config_err(
            field,
            format!("must be finite and >= 0, got {v}"),
        ))
    }
}

impl BipConfig {
    /// The measurement-noise floor of DoFs of `kind`.
    pub fn r_floor_of(&self, kind: DofKind) -> f64 {
        self.kind_r_floors
            .iter()
            .find(|k| k.kind == kind)
            .map_or(self.r_floor, |k| k.floor)
    }

    /// The measurement-noise floor of the DoF called `name`, of `kind`.
    pub fn r_floor_for(&self, name: &str, kind: DofKind) -> f64 {
        self.dof_r_floors
            .iter()
            .find(|d| name.starts_with(d.prefix.as_str()))
            .map_or_else(|| self.r_floor_of(kind), |d| d.floor)
    }

    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<()> {
        if self.basis_count == 0 {
            return Err(config_err("basis_count", "must be at least 1"));
        }
        positive("basis_variance", self.basis_variance)?;
        positive("basis_max_centre", self.basis_max_centre)?;
        non_negative("ridge", self.ridge)?;
        for (i, kb) in self.kind_bases.iter().enumerate() {
            if kb.count == 0 {
                return Err(config_err(
                    &format!("kind_bases[{i}].count"),
                    "must be at least 1",
                ));
            }
            positive(&format!("kind_bases[{i}].variance"), kb.variance)?;
            if self.kind_bases[..i].iter().any(|o| o.kind == kb.kind) {
                return Err(config_err(
                    &format!("kind_bases[{i}].kind"),
                    format!("{:?} appears twice", kb.kind),
                ));
            }
        }
        non_negative("process_noise", self.process_noise)?;
        {
            let r = &self.relocalise;
            if r.grid < 2 {
                return Err(config_err("relocalise.grid", "must be at least 2"));
            }
            non_negative("relocalise.margin_nats", r.margin_nats)?;
            if r.samples == 0 {
                return Err(config_err("relocalise.samples", "must be at least 1"));
            }
            if !(r.min_jump.is_finite() && r.min_jump > 0.0 && r.min_jump < 1.0) {
                return Err(config_err(
                    "relocalise.min_jump",
                    format!("must be in (0, 1), got {}", r.min_jump),
                ));
            }
        }
        positive("r_floor", self.r_floor)?;
        for (i, kf) in self.kind_r_floors.iter().enumerate() {
            positive(&format!("kind_r_floors[{i}].floor"), kf.floor)?;
            if self.kind_r_floors[..i].iter().any(|o| o.kind == kf.kind) {
                return Err(config_err(
                    &format!("kind_r_floors[{i}].kind"),
                    format!("{:?} appears twice", kf.kind),
                ));
            }
        }
        for (i, df) in self.dof_r_floors.iter().enumerate() {
            if df.prefix.is_empty() {
                return Err(config_err(
                    &format!("dof_r_floors[{i}].prefix"),
                    "must not be empty",
                ));
            }
            positive(&format!("dof_r_floors[{i}].floor"), df.floor)?;
        }
        if let Some(a) = &self.onset_alignment {
            if !(a.phase.is_finite() && a.phase > 0.0 && a.phase < 1.0) {
                return Err(config_err(
                    "onset_alignment.phase",
                    format!("must be in (0, 1), got {}", a.phase),
                ));
            }
            positive("onset_alignment.threshold", a.threshold)?;
        }
        if let Some(e) = self.ensemble_size
            && e < 2
        {
            return Err(config_err("ensemble_size", "must be at least 2"));
        }
        if !self.mifs.threshold.is_finite() {
            return Err(config_err("mifs.threshold", "must be finite"));
        }
        non_negative("mifs.beta", self.mifs.beta)?;
        if let Some(b) = self.mifs.bins
            && b < 2
        {
            return Err(config_err("mifs.bins", "must be at least 2"));
        }
        if self.mifs.max_selected == Some(0) {
            return Err(config_err("mifs.max_selected", "must be at least 1"));
        }
        if let Some(o) = &self.ols {
            if o.candidates == 0 {
                return Err(config_err("ols.candidates", "must be at least 1"));
            }
            positive("ols.variance", o.variance)?;
            if !(0.0..1.0).contains(&o.tolerance) {
                return Err(config_err("ols.tolerance", "must be in [0, 1)"));
            }
            if o.max_count == 0 {
                return Err(config_err("ols.max_count", "must be at least 1"));
            }
            if o.phase_samples < 2 {
                return Err(config_err("ols.phase_samples", "must be at least 2"));
            }
        }
        if self.features == Features::Group {
            if self.groups.is_empty() {
                return Err(config_err(
                    "groups",
                    "features = group needs at least one group",
                ));
            }
            for (g, grp) in self.groups.iter().enumerate() {
                if grp.members.is_empty() {
                    return Err(config_err(
                        &format!("groups[{g}].members"),
                        format!("group `{}` has no members", grp.name),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The four model variants of the paper's Table I.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// All sensors, uniform basis.
    All,
    /// MIFS-selected sensors, uniform basis.
    Mifs,
    /// Sensor groups (max), uniform basis.
    Group,
    /// Sensor groups, OLS basis on force DoFs.
    GroupOls,
}

impl Variant {
    /// All variants in Table I order.
    pub const ALL: [Variant; 4] = [
        Variant::All,
        Variant::Mifs,
        Variant::Group,
        Variant::GroupOls,
    ];

    /// Table label ("All", "MIFS", "Group", "Group + OLS").
    pub fn label(self) -> &'static str {
        match self {
            Variant::All => "All",
            Variant::Mifs => "MIFS",
            Variant::Group => "Group",
            Variant::GroupOls => "Group + OLS",
        }
    }

    /// `base` with the variant's feature mode, groups and OLS switch set. `base.ols`, if set,
    /// supplies the OLS parameters for `GroupOls` (defaults otherwise).
    pub fn config(self, base: &BipConfig, groups: &[SensorGroup]) -> Result<BipConfig> {
        let mut c = base.clone();
        c.groups = Vec::new();
        c.ols = None;
        match self {
            Variant::All => c.features = Features::All,
            Variant::Mifs => c.features = Features::Mifs,
            Variant::Group | Variant::GroupOls => {
                c.features = Features::Group;
                c.groups = groups.to_vec();
                if self == Variant::GroupOls {
                    c.ols = Some(base.ols.clone().unwrap_or_default());
                }
            }
        }
        c.validate()?;
        Ok(c)
    }
}
