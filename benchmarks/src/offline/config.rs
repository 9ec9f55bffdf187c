//! Configuration of the offline (Table I) protocol.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Measurement-noise floor of the hug models (px² for keypoints, raw counts² for
/// sensors), added to each observed DoF's training residual to give R.
///
/// The residual of a basis fit alone is tiny for smooth keypoint tracks and all-zero
/// sensors, and the filter treats the strongly autocorrelated 30 Hz frames as
/// independent, so with it alone (bip's generic default 1e-4) the ensemble collapses
/// and the phase runs backwards. The value was selected by
/// `hugbench sweep --param r_floor=100,1000,3000,10000,100000 --folds 5` on a paper
/// preset dataset generated with seed 2021 — not the default seed 2020 the reported
/// Table I uses — where 1e4 gave the lowest joint and force MAE for All and
/// Group + OLS at look-ahead 0 (Group + OLS: 0.202 rad / 20.4 raw at 100, 0.135 /
/// 10.8 at 1e4, 0.135 / 11.9 at 1e5; training mean trajectory 0.154 / 15.5).
pub const HUG_R_FLOOR: f64 = 1.0e4;

/// Basis of the joint DoFs in the hug models: 16 Gaussians of variance 0.01 per joint,
/// instead of the default 8 of variance 0.05 that pose and sensor DoFs keep.
///
/// The robot's arms rest for the first ~10 % of a demonstration and then rise; 8 wide
/// functions cannot hold that plateau (the prior mean of left joint 1 read −0.11 rad at
/// φ = 0 and −0.65 at φ = 0.1 against −0.35 and −0.47 in the quick-preset demos; with
/// 16 × 0.01: −0.35 and −0.50), so a model watching a partner who stands still
/// commands a partial raise. Joints are controlled DoFs, masked from the update: the
/// phase, the forces and every other DoF's estimate are unchanged by it. Chosen on
/// Table I of a paper-preset dataset generated with seed 2021 (Group + OLS joint MAE
/// at ℓ = 0 / 0.05 / 0.1: 0.1153 / 0.1491 / 0.2069 rad with 8 × 0.05, 0.1066 / 0.1477 /
/// 0.2112 with 12 × 0.02, 0.1016 / 0.1446 / 0.2102 with 16 × 0.01); state dimension
/// +96 (Group + OLS 358 → 454).
pub const HUG_JOINT_BASIS: (usize, f64) = (16, 0.01);

/// The BIP configuration hug experiments start from: bip's defaults with
/// [`HUG_R_FLOOR`] and [`HUG_JOINT_BASIS`] for the joints.
pub fn hug_bip_config() -> bip::BipConfig {
    bip::BipConfig {
        r_floor: HUG_R_FLOOR,
        kind_bases: vec![bip::KindBasis {
            kind: bip::DofKind::Joint,
            count: HUG_JOINT_BASIS.0,
            variance: HUG_JOINT_BASIS.1,
        }],
        ..bip::BipConfig::default()
    }
}

/// Everything `table1` needs besides the dataset and the master seed. TOML section
/// `[table1]` of `--config` (with `[table1.bip]` mirroring [`bip::BipConfig`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Table1Config {
    /// Cross-validation folds (paper: 10).
    pub folds: usize,
    /// Phase look-aheads ℓ (phase units, ≥ 0); the table's row blocks. Paper: 0, 0.05, 0.1.
    pub look_aheads: Vec<f64>,
    /// Base BIP configuration; each variant sets its feature mode / groups / OLS on top.
    pub bip: bip::BipConfig,
    /// Extra Gaussian noise on the recorded sensor values (raw units, standard deviation),
    /// re-quantised to 0–255; 0 = the data as recorded. For sensitivity sweeps.
    pub sensor_noise_raw: f64,
    /// Extra Gaussian noise on visible keypoints (pixels, standard deviation); 0 = as recorded.
    pub pose_noise_px: f64,
    /// The held-out demo whose traces feed Figs. 6–7: index into the kept demos.
    pub plot_demo: usize,
}

impl Default for Table1Config {
    fn default() -> Self {
        Table1Config {
            folds: 10,
            look_aheads: vec![0.0, 0.05, 0.10],
            bip: hug_bip_config(),
            sensor_noise_raw: 0.0,
            pose_noise_px: 0.0,
            plot_demo: 0,
        }
    }
}

impl Table1Config {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, reason: String| Err(Error::arg(format!("table1.{field}"), reason));
        if self.folds < 2 {
            return bad("folds", format!("must be at least 2, got {}", self.folds));
        }
        if self.look_aheads.is_empty() {
            return bad("look_aheads", "must list at least one look-ahead".into());
        }
        for (i, &l) in self.look_aheads.iter().enumerate() {
            if !(l.is_finite() && (0.0..=1.0).contains(&l)) {
                return bad(
                    &format!("look_aheads[{i}]"),
                    format!("must be in [0, 1], got {l}"),
                );
            }
        }
        let mut keys: Vec<String> = self
            .look_aheads
            .iter()
            .map(|&l| look_ahead_key(l))
            .collect();
        keys.sort();
        if let Some(w) = keys.windows(2).find(|w| w[0] == w[1]) {
            return bad("look_aheads", format!("look-ahead {} appears twice", w[0]));
        }
        for (field, v) in [
            ("sensor_noise_raw", self.sensor_noise_raw),
            ("pose_noise_px", self.pose_noise_px),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, format!("must be finite and >= 0, got {v}"));
            }
        }
        self.bip
            .validate()
            .map_err(|e| Error::arg("table1.bip", e.to_string()))?;
        Ok(())
    }
}

/// The JSON key of a look-ahead: two decimals, e.g. `"0.05"`.
pub fn look_ahead_key(l: f64) -> String {
    format!("{l:.2}")
}
