//! The offline evaluation (paper Table I): k-fold cross-validation of the four BIP
//! variants over the kept demonstrations, scored against ground truth, with the
//! training-mean-trajectory baseline and Mann-Whitney marks.
//!
//! Protocol ([`run_table1`]):
//! 1. kept demos → raw series (16 pose with confidence-0 keypoints as NaN, 61 sensors,
//!    12 joints, 8 operator channels); optional extra noise (sweeps);
//! 2. seeded fold assignment ([`assign_folds`]);
//! 3. per fold × variant (in parallel, results independent of the thread count): train on
//!    the other folds (gaps interpolated), then run a fresh filter causally over each
//!    held-out demo, feeding every sample (controlled DoFs are masked by the model), and
//!    read the controlled prediction at φ̂ + ℓ after each sample;
//! 4. per demo: MAE of the 12 joints (rad), of the left arm's and the right arm's operator
//!    channels (raw; mean absolute error over the arm's channels and the samples).
//!    Primary: the prediction made at t (the reference sent at t) against the truth at t.
//!    Forecast: the same prediction against the truth at t + round(ℓ·(T − 1));
//! 5. table entries: mean over held-out demos of the per-demo MAE; best variant per row;
//!    Mann-Whitney U (two-sided) of each other method's per-demo errors against the best's.

mod config;
mod data;
mod evaluate;
pub mod fixture;
mod folds;
mod markdown;
mod sweep;
mod table;

pub use config::{HUG_R_FLOOR, Table1Config, hug_bip_config, look_ahead_key};
pub use data::{
    Mapping, Noise, RAW_DOFS, column_means as column_means_of, raw_series, training_series,
};
pub use evaluate::{
    CONTROLLED, Errors, METRICS, MeanTrajectory, Trace, controlled, forecast_shift, run_filter,
    score,
};
pub use folds::assign_folds;
pub use markdown::{PAPER, table1_markdown};
pub use sweep::{SWEEP_JOB, apply_bip_param, apply_point, point_result, variant_key};
pub use table::{
    ALPHA, BASELINE_NAME, DatasetInfo, Forecast, Marks, PerDemo, Scores, Table1Result, TestInfo,
    mark,
};

use std::collections::BTreeMap;
use std::time::Instant;

use bip::Variant;
use nalgebra::DMatrix;
use rayon::prelude::*;

use crate::dataset::Dataset;
use crate::error::{Error, Result};
use crate::progress::Progress;

/// Random-stream purposes derived from the master seed.
pub(crate) const STREAM_FOLDS: u64 = 1;
pub(crate) const STREAM_TRAIN: u64 = 2;
pub(crate) const STREAM_FILTER: u64 = 3;
pub(crate) const STREAM_NOISE: u64 = 4;

/// A seed for (`master`, `purpose`, `index`): SplitMix64 finaliser over the three, so
/// streams for different purposes and items never coincide in practice.
pub fn derive_seed(master: u64, purpose: u64, index: u64) -> u64 {
    let mut z = master
        .wrapping_add(purpose.wrapping_mul(0x9E37_79B9_7F4A_7C15))
        .wrapping_add(index.wrapping_mul(0xD1B5_4A32_D192_ED03));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Traces of one held-out demo for the figures (Group + OLS, the paper's method).
#[derive(Debug, Clone, PartialEq)]
pub struct PlotTrace {
    /// Demo id.
    pub demo_id: String,
    /// Variant whose filter produced it.
    pub variant: String,
    /// Look-aheads of `trace.predictions`.
    pub look_aheads: Vec<f64>,
    /// Ground-truth controlled block (T × 20: joints, operator).
    pub truth: DMatrix<f64>,
    /// Joint names (dataset order) and operator channel indices per arm.
    pub mapping: Mapping,
    /// The filter's output.
    pub trace: Trace,
}

/// What [`run_table1`] returns: the JSON result and the traces for the figures.
#[derive(Debug, Clone, PartialEq)]
pub struct Table1Run {
    /// `table1.json`.
    pub result: Table1Result,
    /// Figure traces (the configured plot demo).
    pub plot: PlotTrace,
}

struct TaskOut {
    fold: usize,
    variant: Option<Variant>,
    state_dim: usize,
    /// (kept index, primary per look-ahead, forecast per look-ahead)
    demos: Vec<(usize, Vec<Errors>, Vec<Errors>)>,
    trace: Option<Trace>,
}

/// Runs the Table I protocol on the kept demos of `data` (see the module docs). Work runs
/// in `pool`; the result does not depend on its size. `progress` counts fold × method tasks.
pub fn run_table1(
    data: &Dataset,
    cfg: &Table1Config,
    seed: u64,
    pool: &rayon::ThreadPool,
    progress: &dyn Progress,
) -> Result<Table1Run> {
    let start = Instant::now();
    cfg.validate()?;
    let map = Mapping::new(&data.manifest.dofs)?;
    let kept: Vec<_> = data.kept().collect();
    let n = kept.len();
    if cfg.plot_demo >= n {
        return Err(Error::arg(
            "table1.plot_demo",
            format!("{} but the dataset keeps {n} demos", cfg.plot_demo),
        ));
    }
    let noise = (cfg.sensor_noise_raw > 0.0 || cfg.pose_noise_px > 0.0).then_some(Noise {
        sensor_raw: cfg.sensor_noise_raw,
        pose_px: cfg.pose_noise_px,
        seed,
    });
    let series: Vec<DMatrix<f64>> = pool.install(|| {
        kept.par_iter()
            .enumerate()
            .map(|(i, d)| raw_series(d, i, noise))
            .collect()
    });
    let truths: Vec<DMatrix<f64>> = series.iter().map(controlled).collect();
    let fold = assign_folds(n, cfg.folds, seed)?;
    let methods: Vec<Option<Variant>> = Variant::ALL
        .iter()
        .copied()
        .map(Some)
        .chain([None])
        .collect();
    let tasks: Vec<(usize, Option<Variant>)> = (0..cfg.folds)
        .flat_map(|f| methods.iter().map(move |&v| (f, v)))
        .collect();
    progress.started(tasks.len() as u64);
    let ctx = Ctx {
        cfg,
        seed,
        map: &map,
        series: &series,
        truths: &truths,
        fold: &fold,
    };
    let outs: Vec<Result<TaskOut>> = pool.install(|| {
        tasks
            .par_iter()
            .map(|&(f, v)| {
                let r = ctx.task(f, v);
                let name = v.map_or(BASELINE_NAME, Variant::label);
                progress.advanced(1, &format!("fold {f} {name}"));
                r
            })
            .collect()
    });
    progress.finished();
    let outs: Vec<TaskOut> = outs.into_iter().collect::<Result<_>>()?;
    assemble(data, cfg, seed, &map, &kept, &fold, &truths, outs, start)
}

struct Ctx<'a> {
    cfg: &'a Table1Config,
    seed: u64,
    map: &'a Mapping,
    series: &'a [DMatrix<f64>],
    truths: &'a [DMatrix<f64>],
    fold: &'a [usize],
}

fn method_index(v: Option<Variant>) -> u64 {
    v.map_or(Variant::ALL.len(), |v| {
        Variant::ALL.iter().position(|&w| w == v).unwrap_or(0)
    }) as u64
}

impl Ctx<'_> {
    fn task(&self, f: usize, v: Option<Variant>) -> Result<TaskOut> {
        let train: Vec<usize> = (0..self.series.len())
            .filter(|&i| self.fold[i] != f)
            .collect();
        let test: Vec<usize> = (0..self.series.len())
            .filter(|&i| self.fold[i] == f)
            .collect();
        let las = &self.cfg.look_aheads;
        let mut demos = Vec::with_capacity(test.len());
        let Some(variant) = v else {
            let ctrl: Vec<DMatrix<f64>> = train.iter().map(|&i| self.truths[i].clone()).collect();
            let base = MeanTrajectory::fit(&ctrl)?;
            for &i in &test {
                let t = self.truths[i].nrows();
                let preds: Vec<DMatrix<f64>> = las.iter().map(|&l| base.predict(t, l)).collect();
                let (p, fc) = self.scores(&preds, i)?;
                demos.push((i, p, fc));
            }
            return Ok(TaskOut {
                fold: f,
                variant: None,
                state_dim: 0,
                demos,
                trace: None,
            });
        };
        let refs: Vec<&DMatrix<f64>> = train.iter().map(|&i| &self.series[i]).collect();
        let fallback = data::column_means(&refs);
        let train_series: Vec<DMatrix<f64>> = refs
            .iter()
            .map(|m| training_series(m, &fallback))
            .collect::<Result<_>>()?;
        let bip_data = bip::Dataset::new(self.map.layout.clone(), train_series)
            .map_err(|e| Error::arg("training data", format!("fold {f}: {e}")))?;
        let mut base = self.cfg.bip.clone();
        base.seed = derive_seed(self.seed, STREAM_TRAIN, f as u64 * 8 + method_index(v));
        let vcfg = variant
            .config(&base, &self.map.groups)
            .map_err(|e| Error::arg("table1.bip", e.to_string()))?;
        let model = vcfg
            .fit(&bip_data)
            .map_err(|e| Error::arg("training", format!("fold {f}, {}: {e}", variant.label())))?;
        let mut trace = None;
        for &i in &test {
            let fseed = derive_seed(self.seed, STREAM_FILTER, i as u64 * 8 + method_index(v));
            let tr = run_filter(&model, &self.series[i], las, fseed).map_err(|e| {
                Error::arg(
                    "filter",
                    format!("fold {f}, {}, demo {i}: {e}", variant.label()),
                )
            })?;
            let (p, fc) = self.scores(&tr.predictions, i)?;
            demos.push((i, p, fc));
            if i == self.cfg.plot_demo && variant == Variant::GroupOls {
                trace = Some(tr);
            }
        }
        Ok(TaskOut {
            fold: f,
            variant: v,
            state_dim: model.state_dim(),
            demos,
            trace,
        })
    }

    fn scores(&self, preds: &[DMatrix<f64>], i: usize) -> Result<(Vec<Errors>, Vec<Errors>)> {
        let truth = &self.truths[i];
        let mut p = Vec::new();
        let mut fc = Vec::new();
        for (k, &l) in self.cfg.look_aheads.iter().enumerate() {
            p.push(score(&preds[k], truth, 0, self.map));
            fc.push(score(
                &preds[k],
                truth,
                forecast_shift(l, truth.nrows()),
                self.map,
            ));
        }
        if p.iter()
            .chain(&fc)
            .any(|e| !(e.joints.is_finite() && e.left.is_finite() && e.right.is_finite()))
        {
            return Err(Error::arg(
                "evaluation",
                format!("non-finite error on held-out demo {i}"),
            ));
        }
        Ok((p, fc))
    }
}

#[allow(clippy::too_many_arguments)]
fn assemble(
    data: &Dataset,
    cfg: &Table1Config,
    seed: u64,
    map: &Mapping,
    kept: &[&crate::dataset::DemoRecord],
    fold: &[usize],
    truths: &[DMatrix<f64>],
    outs: Vec<TaskOut>,
    start: Instant,
) -> Result<Table1Run> {
    let n = kept.len();
    let keys: Vec<String> = cfg.look_aheads.iter().map(|&l| look_ahead_key(l)).collect();
    let mut trace = None;
    let build = |v: Option<Variant>, forecast: bool, outs: &[TaskOut]| -> Result<Scores> {
        // Per-demo errors in kept-demo order, whatever order the folds produced them in.
        let mut slots: Vec<Option<&Vec<Errors>>> = vec![None; n];
        let mut dims = vec![0; cfg.folds];
        for o in outs.iter().filter(|o| o.variant == v) {
            dims[o.fold] = o.state_dim;
            for (i, p, f) in &o.demos {
                slots[*i] = Some(if forecast { f } else { p });
            }
        }
        let mut mae = BTreeMap::new();
        let mut per_demo = BTreeMap::new();
        for (k, key) in keys.iter().enumerate() {
            let mut pd = PerDemo::default();
            for (i, s) in slots.iter().enumerate() {
                let e = s.ok_or_else(|| {
                    Error::arg("evaluation", format!("demo {i} was never held out"))
                })?;
                pd.push(e[k]);
            }
            mae.insert(key.clone(), pd.mean()?);
            per_demo.insert(key.clone(), pd);
        }
        let state_dim =
            v.map(|_| (dims.iter().sum::<usize>() as f64 / dims.len() as f64).round() as usize);
        Ok(Scores {
            name: v.map_or(BASELINE_NAME, Variant::label).to_string(),
            state_dim,
            state_dim_per_fold: if v.is_some() { dims } else { Vec::new() },
            mae,
            per_demo,
        })
    };
    let variants: Vec<Scores> = Variant::ALL
        .iter()
        .map(|&v| build(Some(v), false, &outs))
        .collect::<Result<_>>()?;
    let baseline = build(None, false, &outs)?;
    let f_variants: Vec<Scores> = Variant::ALL
        .iter()
        .map(|&v| build(Some(v), true, &outs))
        .collect::<Result<_>>()?;
    let f_baseline = build(None, true, &outs)?;
    let mut used = Vec::new();
    let marks = mark(&variants, &baseline, &keys, &mut used)?;
    let f_marks = mark(&f_variants, &f_baseline, &keys, &mut used)?;
    used.sort_by_key(|m| format!("{m:?}"));
    for o in outs {
        if o.trace.is_some() {
            trace = o.trace;
        }
    }
    let trace = trace.ok_or_else(|| Error::arg("evaluation", "plot demo trace missing"))?;
    let result = Table1Result {
        folds: cfg.folds,
        demos: n,
        seed,
        dataset: DatasetInfo {
            preset: data.manifest.preset.clone(),
            seed: data.manifest.seed,
            stored: data.demos.len(),
            kept: n,
        },
        look_aheads: keys,
        demo_ids: kept.iter().map(|d| d.id.clone()).collect(),
        demo_folds: fold.to_vec(),
        variants,
        baseline,
        marks,
        test: TestInfo {
            name: "two-sided Mann-Whitney U over per-demo errors".into(),
            alpha: ALPHA,
            methods_used: used,
            rule: "exact null distribution when there are no ties and the smaller sample has at most 8 \
                   values; otherwise the normal approximation with tie and continuity correction \
                   (scipy.stats.mannwhitneyu method=\"auto\")"
                .into(),
        },
        forecast: Forecast {
            definition: "prediction made at t for phase φ̂+ℓ against the ground truth at t + round(ℓ·(T−1)) \
                         (samples whose target lies past the end are not scored)"
                .into(),
            variants: f_variants,
            baseline: f_baseline,
            marks: f_marks,
        },
        config: cfg.clone(),
        wall_s: start.elapsed().as_secs_f64(),
    };
    let d = cfg.plot_demo;
    Ok(Table1Run {
        result,
        plot: PlotTrace {
            demo_id: kept[d].id.clone(),
            variant: Variant::GroupOls.label().into(),
            look_aheads: cfg.look_aheads.clone(),
            truth: truths[d].clone(),
            mapping: map.clone(),
            trace,
        },
    })
}

#[cfg(test)]
mod tests;
