//! The Table I result structure (`table1.json`) and the best / significantly-worse marks.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::config::Table1Config;
use super::evaluate::{Errors, METRICS};
use crate::error::Result;
use crate::stats::{self, MwuMethod};

/// Significance level of the Mann-Whitney marks.
pub const ALPHA: f64 = 0.05;
/// Name of the baseline row.
pub const BASELINE_NAME: &str = "training mean trajectory";

/// Per-demo errors of one method at one look-ahead (demo order = `demo_ids`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PerDemo {
    /// Joint MAE per demo, rad.
    pub joints: Vec<f64>,
    /// Left-arm force MAE per demo, raw.
    pub left: Vec<f64>,
    /// Right-arm force MAE per demo, raw.
    pub right: Vec<f64>,
}

impl PerDemo {
    /// The series of metric `name`.
    pub fn get(&self, name: &str) -> &[f64] {
        match name {
            "joints" => &self.joints,
            "left" => &self.left,
            _ => &self.right,
        }
    }

    /// Appends one demo's errors.
    pub fn push(&mut self, e: Errors) {
        self.joints.push(e.joints);
        self.left.push(e.left);
        self.right.push(e.right);
    }

    /// Mean over demos of each metric.
    pub fn mean(&self) -> Result<Errors> {
        Ok(Errors {
            joints: stats::mean(&self.joints)?,
            left: stats::mean(&self.left)?,
            right: stats::mean(&self.right)?,
        })
    }
}

/// One method's scores: mean over held-out demos, and per demo, keyed by look-ahead.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scores {
    /// Method name ("All", "MIFS", "Group", "Group + OLS", or the baseline's).
    pub name: String,
    /// BIP state dimension (mean over folds, rounded); `null` for the baseline.
    pub state_dim: Option<usize>,
    /// State dimension of each fold's model (MIFS and OLS selections may differ by fold).
    pub state_dim_per_fold: Vec<usize>,
    /// Mean over held-out demos of the per-demo MAE, keyed "0.00", "0.05", ...
    pub mae: BTreeMap<String, Errors>,
    /// Per-demo MAE, keyed like `mae`.
    pub per_demo: BTreeMap<String, PerDemo>,
}

/// Best method per row and the methods significantly worse than it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Marks {
    /// look-ahead → metric → name of the variant with the lowest mean MAE (the four
    /// BIP variants compete; the baseline is tested against the best but never best).
    pub best: BTreeMap<String, BTreeMap<String, String>>,
    /// look-ahead → metric → names (variants and baseline) whose per-demo errors differ
    /// from the best's with two-sided Mann-Whitney p < 0.05 (all have higher mean MAE).
    pub worse_than_best: BTreeMap<String, BTreeMap<String, Vec<String>>>,
    /// look-ahead → metric → name → p-value against the best.
    pub p_values: BTreeMap<String, BTreeMap<String, BTreeMap<String, f64>>>,
}

/// The forecast figure: predictions at φ̂ + ℓ against the ground truth at t + ℓ·T.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Forecast {
    /// What is compared.
    pub definition: String,
    /// Per variant, like the top-level `variants` (state_dim repeated for convenience).
    pub variants: Vec<Scores>,
    /// The baseline's forecast scores.
    pub baseline: Scores,
    /// Marks on the forecast errors.
    #[serde(flatten)]
    pub marks: Marks,
}

/// How significance was tested.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestInfo {
    /// Test name.
    pub name: String,
    /// Significance level.
    pub alpha: f64,
    /// p-value computations that occurred ("exact" / "normal"), with the rule.
    pub methods_used: Vec<MwuMethod>,
    /// The rule choosing between them.
    pub rule: String,
}

/// The dataset the table was computed on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatasetInfo {
    /// Generation preset from the manifest.
    pub preset: String,
    /// Generation seed from the manifest.
    pub seed: u64,
    /// Demos stored (kept and dropped).
    pub stored: usize,
    /// Demos kept by the significant-contact criterion (the ones cross-validated).
    pub kept: usize,
}

/// `table1.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table1Result {
    /// Cross-validation folds.
    pub folds: usize,
    /// Demos cross-validated (kept demos).
    pub demos: usize,
    /// Master seed (folds, training, filter perturbations, extra noise).
    pub seed: u64,
    /// Dataset summary.
    pub dataset: DatasetInfo,
    /// Look-ahead keys, in row order.
    pub look_aheads: Vec<String>,
    /// Held-out demo ids, in the order of every `per_demo` list.
    pub demo_ids: Vec<String>,
    /// Fold of each held-out demo (same order).
    pub demo_folds: Vec<usize>,
    /// The four variants, Table I column order (primary error: reference at t vs truth at t).
    pub variants: Vec<Scores>,
    /// Baseline row: the training mean trajectory.
    pub baseline: Scores,
    /// Marks on the primary errors.
    #[serde(flatten)]
    pub marks: Marks,
    /// Significance test used.
    pub test: TestInfo,
    /// Forecast error figure.
    pub forecast: Forecast,
    /// The configuration used.
    pub config: Table1Config,
    /// Wall time of the whole run, s. Timing only: the one field that differs between
    /// two runs with the same seed.
    pub wall_s: f64,
}

/// Computes best / worse-than-best / p-values over `variants` (+ `baseline` tested too).
pub fn mark(
    variants: &[Scores],
    baseline: &Scores,
    keys: &[String],
    used: &mut Vec<MwuMethod>,
) -> Result<Marks> {
    let mut m = Marks::default();
    for key in keys {
        for metric in METRICS {
            let mean = |s: &Scores| {
                s.mae
                    .get(key)
                    .and_then(|e| e.get(metric))
                    .unwrap_or(f64::INFINITY)
            };
            // Lowest mean wins; ties keep Table I order.
            let Some(best) = variants.iter().fold(None::<&Scores>, |b, s| match b {
                Some(b) if mean(b) <= mean(s) => Some(b),
                _ => Some(s),
            }) else {
                continue;
            };
            let best_errs = best.per_demo.get(key).map(|p| p.get(metric)).unwrap_or(&[]);
            let mut worse = Vec::new();
            let mut ps = BTreeMap::new();
            for s in variants.iter().chain(std::iter::once(baseline)) {
                if s.name == best.name {
                    continue;
                }
                let errs = s.per_demo.get(key).map(|p| p.get(metric)).unwrap_or(&[]);
                let t = stats::mann_whitney_u(errs, best_errs)?;
                if !used.contains(&t.method) {
                    used.push(t.method);
                }
                ps.insert(s.name.clone(), t.p);
                if t.p < ALPHA && mean(s) > mean(best) {
                    worse.push(s.name.clone());
                }
            }
            m.best
                .entry(key.clone())
                .or_default()
                .insert(metric.to_string(), best.name.clone());
            m.worse_than_best
                .entry(key.clone())
                .or_default()
                .insert(metric.to_string(), worse);
            m.p_values
                .entry(key.clone())
                .or_default()
                .insert(metric.to_string(), ps);
        }
    }
    Ok(m)
}
