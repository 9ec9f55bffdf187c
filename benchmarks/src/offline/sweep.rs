//! Sweep points as Table I runs: the registry's parameter names mapped onto
//! [`Table1Config`] / [`bip::BipConfig`], and the per-point result record.

use serde_json::{Map, Value as Json, json};

use super::config::Table1Config;
use super::table::Table1Result;
use crate::error::{Error, Result};
use crate::sweep::{Point, Value};

/// Sweep job name written into `grid.json`.
pub const SWEEP_JOB: &str = "table1";

/// Snake-case key of a variant in sweep results (CSV-friendly).
pub fn variant_key(v: bip::Variant) -> &'static str {
    match v {
        bip::Variant::All => "all",
        bip::Variant::Mifs => "mifs",
        bip::Variant::Group => "group",
        bip::Variant::GroupOls => "group_ols",
    }
}

fn as_usize(name: &str, v: Value) -> Result<usize> {
    v.as_i64()
        .and_then(|i| usize::try_from(i).ok())
        .ok_or_else(|| Error::arg(name, format!("{v} is not a non-negative integer")))
}

/// Applies a BIP parameter of the registry to `bip` (`ensemble_size`, `basis_count`,
/// `basis_width` → `basis_variance`, `mi_threshold` → `mifs.threshold`,
/// `ols_tolerance` → `ols.tolerance`, `process_noise`, `r_floor`); `false` if `name` is
/// not one. Shared by the Table I and the online sweep jobs.
pub fn apply_bip_param(bip: &mut bip::BipConfig, name: &str, v: Value) -> Result<bool> {
    match name {
        "ensemble_size" => bip.ensemble_size = Some(as_usize(name, v)?),
        "basis_count" => bip.basis_count = as_usize(name, v)?,
        "basis_width" => bip.basis_variance = v.as_f64(),
        "mi_threshold" => bip.mifs.threshold = v.as_f64(),
        "ols_tolerance" => {
            let mut o = bip.ols.clone().unwrap_or_default();
            o.tolerance = v.as_f64();
            bip.ols = Some(o);
        }
        "process_noise" => bip.process_noise = v.as_f64(),
        "r_floor" => bip.r_floor = v.as_f64(),
        _ => return Ok(false),
    }
    Ok(true)
}

/// `base` with the point's parameters applied, and the point's master seed (`seed`
/// parameter, or `master`):
/// `ensemble_size` → `bip.ensemble_size`; `basis_count` → `bip.basis_count`;
/// `basis_width` → `bip.basis_variance`; `mi_threshold` → `bip.mifs.threshold`;
/// `ols_tolerance` → `bip.ols.tolerance` (Group + OLS); `process_noise` →
/// `bip.process_noise`; `r_floor` → `bip.r_floor`; `look_ahead` → `look_aheads = [v]`; `sensor_noise` →
/// `sensor_noise_raw`; `pose_noise` → `pose_noise_px`. `population` needs a dataset per
/// point and is refused here.
pub fn apply_point(base: &Table1Config, master: u64, p: &Point) -> Result<(Table1Config, u64)> {
    let mut c = base.clone();
    let mut seed = master;
    for (name, v) in &p.values {
        match name.as_str() {
            n if apply_bip_param(&mut c.bip, n, *v)? => {}
            "look_ahead" => c.look_aheads = vec![v.as_f64()],
            "sensor_noise" => c.sensor_noise_raw = v.as_f64(),
            "pose_noise" => c.pose_noise_px = v.as_f64(),
            "seed" => seed = as_usize(name, *v)? as u64,
            "data_seed" => {
                return Err(Error::arg(
                    "--param data_seed",
                    "the table1 sweep evaluates the --data dataset; data_seed is a parameter of \
                     `--job online`",
                ));
            }
            "population" => {
                return Err(Error::arg(
                    "--param population",
                    "the offline sweep evaluates one dataset; sweep the partner population by \
                     generating one dataset per population size",
                ));
            }
            other => {
                return Err(Error::arg(
                    "--param",
                    format!("{other} is not a table1 parameter"),
                ));
            }
        }
    }
    c.validate()?;
    Ok((c, seed))
}

/// The deterministic part of a Table I result for a sweep point (no wall time): state
/// dimensions, mean MAE per variant and look-ahead (primary and forecast), the
/// baseline, and the best variant per row.
pub fn point_result(r: &Table1Result) -> Json {
    let mut dims = Map::new();
    let mut mae = Map::new();
    let mut fc = Map::new();
    for (k, v) in bip::Variant::ALL.iter().enumerate() {
        let key = variant_key(*v);
        dims.insert(key.into(), json!(r.variants[k].state_dim));
        mae.insert(key.into(), json!(r.variants[k].mae));
        fc.insert(key.into(), json!(r.forecast.variants[k].mae));
    }
    fc.insert("baseline".into(), json!(r.forecast.baseline.mae));
    let best: Map<String, Json> = r
        .marks
        .best
        .iter()
        .map(|(la, m)| {
            let row: Map<String, Json> = m
                .iter()
                .map(|(metric, name)| {
                    let key = bip::Variant::ALL
                        .iter()
                        .find(|v| v.label() == name)
                        .map_or(name.as_str(), |v| variant_key(*v));
                    (metric.clone(), json!(key))
                })
                .collect();
            (la.clone(), Json::Object(row))
        })
        .collect();
    json!({
        "demos": r.demos,
        "folds": r.folds,
        "state_dim": dims,
        "mae": mae,
        "baseline": r.baseline.mae,
        "forecast": fc,
        "best": best,
    })
}
