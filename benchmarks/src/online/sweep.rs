//! Sweep points as online runs (`hugbench sweep --job online`): the registry's
//! parameter names mapped onto [`OnlineConfig`], the per-point result record, and the
//! success pooled over datasets and trial seeds for each setting.
//!
//! The spread between datasets generated with different seeds is larger than most
//! settings' effect on the online protocol (e.g. 24, 22 and 28 of 66 on the paper
//! datasets of seeds 2020, 2021 and 2022 with the same settings), so the `data_seed` axis runs each setting on several
//! datasets and [`pooled`] sums their trials.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use serde_json::{Value as Json, json};

use super::config::OnlineConfig;
use super::run::TrialSet;
use super::summary::{OnlineResult, Rate};
use crate::error::{Error, Result};
use crate::sweep::{Point, PointRecord, Value};

/// Sweep job name written into `grid.json`.
pub const ONLINE_SWEEP_JOB: &str = "online";

/// Written next to `sweep.json` by the merge of an online sweep.
pub const POOLED_JSON: &str = "pooled.json";
/// See [`POOLED_JSON`].
pub const POOLED_MD: &str = "pooled.md";

/// Axes that replicate a setting rather than change it: pooled over by [`pooled`].
pub const REPLICATE_AXES: [&str; 2] = ["data_seed", "seed"];

/// One point's online settings.
#[derive(Debug, Clone, PartialEq)]
pub struct OnlinePoint {
    /// The configuration with the point's parameters applied.
    pub config: OnlineConfig,
    /// Master seed of the run (trial seeds, training subset).
    pub seed: u64,
    /// Population partners besides the protocol's.
    pub population: usize,
    /// Seed of the generated dataset the point runs on; `None`: the `--data` dataset.
    pub data_seed: Option<u64>,
}

fn as_u64(name: &str, v: Value) -> Result<u64> {
    v.as_i64()
        .and_then(|i| u64::try_from(i).ok())
        .ok_or_else(|| Error::arg(name, format!("{v} is not a non-negative integer")))
}

/// `base` with the point's parameters applied: `look_ahead` → `lookahead`;
/// `process_noise`, `r_floor`, `ensemble_size`, `basis_count`, `basis_width`
/// (`basis_variance`), `mi_threshold`, `ols_tolerance` → the online model's `bip`
/// settings (training and filter); `population` → population partners; `seed` → the
/// run's master seed (default `master`); `data_seed` → the dataset generated with that
/// seed. `sensor_noise` and `pose_noise` (Table I's evaluation noise) are refused: the
/// online trials see the simulated sensors and camera of `[online.episode]`.
pub fn apply_point(base: &OnlineConfig, master: u64, p: &Point) -> Result<OnlinePoint> {
    let mut c = base.clone();
    let (mut seed, mut population, mut data_seed) = (master, 0, None);
    for (name, v) in &p.values {
        match name.as_str() {
            "look_ahead" => c.lookahead = v.as_f64(),
            n if crate::offline::apply_bip_param(&mut c.bip, n, *v)? => {}
            "population" => population = as_u64(name, *v)? as usize,
            "seed" => seed = as_u64(name, *v)?,
            "data_seed" => data_seed = Some(as_u64(name, *v)?),
            "sensor_noise" | "pose_noise" => {
                return Err(Error::arg(
                    format!("--param {name}"),
                    "not an online parameter: the online trials see the simulated sensors and \
                     camera of [online.episode] (set their noise there)",
                ));
            }
            other => {
                return Err(Error::arg(
                    "--param",
                    format!("{other} is not an online parameter"),
                ));
            }
        }
    }
    c.validate()?;
    Ok(OnlinePoint {
        config: c,
        seed,
        population,
        data_seed,
    })
}

fn rate_json(r: &Rate) -> Json {
    json!({
        "successes": r.successes,
        "trials": r.trials,
        "rate": r.rate,
        "ci_lo": r.wilson95.map(|w| w.lo),
        "ci_hi": r.wilson95.map(|w| w.hi),
    })
}

/// The deterministic part of an online result for a sweep point (no wall time):
/// protocol success overall / seen / novel / standard / edge / per behaviour, the
/// population's, failures per criterion, the protocol's release delay median and contact
/// lag medians (short and long hugs), the long hugs' phase-velocity medians, the force
/// demand over the hold, force gap per arm.
pub fn point_result(r: &OnlineResult) -> Json {
    let s = &r.success_rate;
    let by_behaviour: serde_json::Map<String, Json> = s
        .by_behaviour
        .iter()
        .map(|(k, v)| (k.clone(), rate_json(v)))
        .collect();
    let mut failures: BTreeMap<String, u64> = BTreeMap::new();
    for per in s.failures.values() {
        for (criterion, n) in per {
            *failures.entry(criterion.clone()).or_default() += n;
        }
    }
    let delays: Vec<f64> = r
        .trials
        .iter()
        .filter(|t| t.set == TrialSet::Protocol)
        .filter_map(|t| t.release_delay_s)
        .collect();
    let median = crate::stats::median(&delays).ok();
    let lag_median = |behaviour: &str| {
        crate::stats::median(&super::run::protocol_contact_lags(&r.trials, behaviour)).ok()
    };
    let pv = super::run::long_hug_phase_medians(&r.trials);
    let hd =
        super::run::hold_demand_summary(r.trials.iter().filter(|t| t.set == TrialSet::Protocol));
    let gap: Vec<Json> = r
        .force_realisation_gap
        .arms
        .iter()
        .map(|g| {
            json!({
                "inferred_raw": g.inferred_raw,
                "realised_raw": g.realised_raw,
                "infeasible_raw": g.infeasible_raw,
            })
        })
        .collect();
    json!({
        "demos": r.model.demos,
        "overall": rate_json(&s.overall),
        "seen": rate_json(&s.seen),
        "novel": rate_json(&s.novel),
        "standard": rate_json(&s.standard),
        "edge_cases": rate_json(&s.edge_cases),
        "by_behaviour": by_behaviour,
        "failures": failures,
        "release_delay_median_s": median,
        "contact_lag_median_s": {
            "short": lag_median("standard_hug_short"),
            "long": lag_median("standard_hug_long"),
        },
        "long_hug_phase_velocity_median_per_s": {
            "hold": pv.hold,
            "hold_end": pv.hold_end,
            "approach": pv.approach,
        },
        "hold_demand": {
            "trials": hd.trials,
            "median_share": hd.median_share,
            "early": hd.early,
            "comfort_failures": hd.comfort_failures,
            "comfort_failures_early": hd.comfort_failures_early,
        },
        "force_gap": {"left": gap[0], "right": gap[1]},
        "population": r.population.as_ref().map(|p| rate_json(&p.rate)),
    })
}

/// One setting's success pooled over its replicates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PooledSetting {
    /// The setting's non-replicate parameters (name-sorted; empty when only
    /// replicates are swept).
    pub params: BTreeMap<String, Value>,
    /// Protocol trials summed over the replicates (`data_seed`, `seed`).
    pub overall: Rate,
    /// Successes / trials of each replicate, in grid order, with its replicate values.
    pub replicates: Vec<(BTreeMap<String, Value>, u64, u64)>,
    /// Population-mode trials summed over the replicates (settings with `population`).
    #[serde(default)]
    pub population: Option<Rate>,
}

/// (successes, trials) of a result's `section` (`overall`, `population`); `None` when
/// the section is absent or null, an error when it lacks a count.
fn counts(result: &Json, section: &str) -> Result<Option<(u64, u64)>> {
    match result.get(section) {
        None | Some(Json::Null) => Ok(None),
        Some(r) => {
            let get = |key: &str| {
                r.get(key).and_then(Json::as_u64).ok_or_else(|| {
                    Error::arg("sweep point", format!("result has no {section}.{key}"))
                })
            };
            Ok(Some((get("successes")?, get("trials")?)))
        }
    }
}

/// Sums each setting's protocol trials over the replicate axes ([`REPLICATE_AXES`]),
/// settings in grid order of their first point.
pub fn pooled(points: &[PointRecord]) -> Result<Vec<PooledSetting>> {
    // Per setting: the record, protocol (successes, trials), population's if any.
    type Sums = (PooledSetting, u64, u64, Option<(u64, u64)>);
    let mut out: Vec<Sums> = Vec::new();
    for p in points {
        let (setting, replicate): (BTreeMap<_, _>, BTreeMap<_, _>) = p
            .params
            .iter()
            .map(|(k, v)| (k.clone(), *v))
            .partition(|(k, _)| !REPLICATE_AXES.contains(&k.as_str()));
        let (s, n) = counts(&p.result, "overall")?
            .ok_or_else(|| Error::arg("sweep point", "result has no overall.successes"))?;
        let pop = counts(&p.result, "population")?;
        let i = match out.iter().position(|(x, ..)| x.params == setting) {
            Some(i) => i,
            None => {
                out.push((
                    PooledSetting {
                        params: setting,
                        overall: Rate::new(0, 0)?,
                        replicates: Vec::new(),
                        population: None,
                    },
                    0,
                    0,
                    None,
                ));
                out.len() - 1
            }
        };
        let e = &mut out[i];
        e.0.replicates.push((replicate, s, n));
        e.1 += s;
        e.2 += n;
        if let Some((ps, pn)) = pop {
            let (a, b) = e.3.unwrap_or((0, 0));
            e.3 = Some((a + ps, b + pn));
        }
    }
    out.into_iter()
        .map(|(mut p, s, n, pop)| {
            p.overall = Rate::new(s, n)?;
            p.population = pop.map(|(s, n)| Rate::new(s, n)).transpose()?;
            Ok(p)
        })
        .collect()
}

/// `pooled.md`: one row per setting with its pooled rate and interval and the
/// replicates' counts.
pub fn pooled_markdown(settings: &[PooledSetting]) -> String {
    use std::fmt::Write as _;
    let mut o = String::from(
        "# Online sweep: success pooled over replicates\n\n\
         Each row sums a setting's protocol trials over the replicate axes (`data_seed`: \
         datasets generated with those seeds; `seed`: trial seeds). Datasets differ more \
         than most settings do, so compare settings on the pooled rate and its Wilson 95 % \
         interval, not on one dataset.\n\n\
         | setting | success | 95 % CI | replicates (successes/trials) | population (95 % CI) |\n\
         |---|---|---|---|---|\n",
    );
    for s in settings {
        let name = if s.params.is_empty() {
            "(replicates only)".to_string()
        } else {
            s.params
                .iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let reps = s
            .replicates
            .iter()
            .map(|(r, k, n)| {
                let label = r
                    .iter()
                    .map(|(a, v)| format!("{a}={v}"))
                    .collect::<Vec<_>>()
                    .join(" ");
                format!("{label}: {k}/{n}")
            })
            .collect::<Vec<_>>()
            .join("; ");
        let (rate, ci) = match (s.overall.rate, s.overall.wilson95) {
            (Some(r), Some(w)) => (
                format!(
                    "{}/{} ({:.0} %)",
                    s.overall.successes,
                    s.overall.trials,
                    100.0 * r
                ),
                format!("{:.0}–{:.0} %", 100.0 * w.lo, 100.0 * w.hi),
            ),
            _ => ("0/0".into(), "–".into()),
        };
        let pop = match s
            .population
            .as_ref()
            .and_then(|p| p.wilson95.map(|w| (p, w)))
        {
            Some((p, w)) => format!(
                "{}/{} ({:.0}–{:.0} %)",
                p.successes,
                p.trials,
                100.0 * w.lo,
                100.0 * w.hi
            ),
            None => "—".into(),
        };
        let _ = writeln!(o, "| {name} | {rate} | {ci} | {reps} | {pop} |");
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(index: usize, look_ahead: f64, data_seed: i64, successes: u64) -> PointRecord {
        PointRecord {
            index,
            params: [
                ("data_seed".to_string(), Value::Int(data_seed)),
                ("look_ahead".to_string(), Value::Float(look_ahead)),
            ]
            .into_iter()
            .collect(),
            result: json!({"overall": {"successes": successes, "trials": 66}}),
        }
    }

    #[test]
    fn pooling_sums_each_setting_over_its_replicates() {
        let points = [
            record(0, 0.02, 2020, 27),
            record(1, 0.05, 2020, 30),
            record(2, 0.02, 2021, 17),
            record(3, 0.05, 2021, 17),
        ];
        let p = pooled(&points).unwrap();
        assert_eq!(p.len(), 2);
        assert_eq!(p[0].params["look_ahead"], Value::Float(0.02));
        assert_eq!((p[0].overall.successes, p[0].overall.trials), (44, 132));
        assert_eq!((p[1].overall.successes, p[1].overall.trials), (47, 132));
        assert_eq!(p[1].replicates.len(), 2);
        assert_eq!(p[1].replicates[1].0["data_seed"], Value::Int(2021));
        let md = pooled_markdown(&p);
        assert!(md.contains("| look_ahead=0.05 | 47/132 (36 %)"), "{md}");
        // A result without the counts is an error, not a zero.
        let bad = PointRecord {
            result: json!({}),
            ..record(0, 0.02, 2020, 0)
        };
        assert!(pooled(&[bad]).is_err());
        assert_eq!(p[0].population, None);
        assert!(md.contains("| — |"), "{md}");
        // Population trials pool over the replicates like the protocol's.
        let mut a = record(0, 0.05, 2020, 28);
        let mut b = record(1, 0.05, 2021, 29);
        a.result["population"] = json!({"successes": 10, "trials": 30});
        b.result["population"] = json!({"successes": 17, "trials": 30});
        let p = pooled(&[a.clone(), b]).unwrap();
        let pop = p[0].population.as_ref().expect("pooled population");
        assert_eq!((pop.successes, pop.trials), (27, 60));
        assert!(
            pooled_markdown(&p).contains("| 27/60 ("),
            "{}",
            pooled_markdown(&p)
        );
        a.result["population"] = json!({"successes": 10});
        assert!(pooled(&[a]).is_err());
    }
}
