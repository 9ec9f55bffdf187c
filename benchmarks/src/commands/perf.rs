//! `hugbench perf --out OUT`: measured speed figures in `OUT/perf.json`.
//!
//! - `filter_step_us`: median wall time of one `Filter::update` on one thread at paper
//!   scale (108 ensemble members = training demos of a 121-demo, 10-fold protocol), for
//!   the largest variant (All); every variant is listed under `filter_step`.
//! - `train_ms`: median wall time of fitting that model on the 108 demos; every variant
//!   under `train`.
//! - `sim_realtime_factor`, `generate_demos_per_s`: simulated episodes (scripted
//!   operator, partner, sensors, camera, retargeting; see [`measure_sim`]); `null` with
//!   the reason under `not_measured` if an episode fails.
//!
//! The BIP figures use the synthetic fixture's series: the cost depends on the sizes
//! (members, state, observed DoFs), not on the values. Build profile is recorded: only
//! release-build figures are meaningful.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use serde::Serialize;

use crate::cli::Common;
use crate::offline::{self, Mapping, fixture, raw_series, training_series};

/// Arguments of `hugbench perf`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output directory (perf.json)
    #[arg(long, value_name = "OUT")]
    pub out: PathBuf,
    /// Filter steps timed per variant
    #[arg(long, default_value_t = 400,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(10..=1_000_000))]
    pub steps: usize,
}

/// Timing of one variant's filter.
#[derive(Debug, Clone, Serialize)]
pub struct FilterTiming {
    /// Ensemble members.
    pub ensemble: usize,
    /// State dimension.
    pub state_dim: usize,
    /// Model DoFs observed by the filter.
    pub observed_dofs: usize,
    /// Steps timed.
    pub steps: usize,
    /// Median update time, µs.
    pub median_us: f64,
    /// 90th percentile, µs.
    pub p90_us: f64,
    /// Median time of one prediction (all DoFs, one look-ahead), µs.
    pub predict_median_us: f64,
}

/// Timing of one variant's training.
#[derive(Debug, Clone, Serialize)]
pub struct TrainTiming {
    /// Demos trained on.
    pub demos: usize,
    /// Repetitions timed.
    pub repetitions: usize,
    /// Median fit time, ms.
    pub median_ms: f64,
}

/// `perf.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Perf {
    /// Median filter update, µs, variant All, one thread.
    pub filter_step_us: f64,
    /// Median fit, ms, variant All, 108 demos.
    pub train_ms: f64,
    /// Simulated seconds per wall second of one episode (one thread); `null` if not measured.
    pub sim_realtime_factor: Option<f64>,
    /// Episodes simulated per wall second on `--jobs` threads; `null` if not measured.
    pub generate_demos_per_s: Option<f64>,
    /// Why a figure is `null`.
    pub not_measured: BTreeMap<String, String>,
    /// Per variant.
    pub filter_step: BTreeMap<String, FilterTiming>,
    /// Per variant.
    pub train: BTreeMap<String, TrainTiming>,
    /// Details of the simulation measurement.
    pub sim: Option<serde_json::Value>,
    /// "release" or "debug" (debug figures are not meaningful).
    pub build: String,
    /// Where the BIP timing data came from.
    pub data: String,
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// Paper-scale BIP timings (training and filter) for every variant.
pub fn measure_bip(
    seed: u64,
    steps: usize,
) -> anyhow::Result<(
    BTreeMap<String, FilterTiming>,
    BTreeMap<String, TrainTiming>,
)> {
    const TRAIN: usize = 108;
    // 121 kept demos need 139 stored (every 8th is a dropped edge case).
    let ds = fixture::synthetic_dataset(seed, 139, (150, 300))?;
    let map = Mapping::new(&ds.manifest.dofs)?;
    let kept: Vec<_> = ds.kept().collect();
    let series: Vec<_> = kept
        .iter()
        .enumerate()
        .map(|(i, d)| raw_series(d, i, None))
        .collect();
    let refs: Vec<_> = series[..TRAIN].iter().collect();
    let fallback = offline::column_means_of(&refs);
    let train: Vec<_> = refs
        .iter()
        .map(|m| training_series(m, &fallback))
        .collect::<crate::Result<_>>()?;
    let data = bip::Dataset::new(map.layout.clone(), train)?;
    // A long test stream: held-out demos one after another, each through a fresh filter.
    let test: Vec<&nalgebra::DMatrix<f64>> = series[TRAIN..].iter().collect();
    let mut filters = BTreeMap::new();
    let mut trains = BTreeMap::new();
    for v in bip::Variant::ALL {
        let cfg = v.config(
            &bip::BipConfig {
                seed,
                ..bip::BipConfig::default()
            },
            &map.groups,
        )?;
        let mut fit_ms = Vec::new();
        let t_all = Instant::now();
        let mut model = None;
        while fit_ms.len() < 3 && (fit_ms.is_empty() || t_all.elapsed().as_secs_f64() < 20.0) {
            let t = Instant::now();
            model = Some(cfg.fit(&data)?);
            fit_ms.push(t.elapsed().as_secs_f64() * 1e3);
        }
        let Some(model) = model else {
            anyhow::bail!("no model was fitted")
        };
        trains.insert(
            v.label().to_string(),
            TrainTiming {
                demos: TRAIN,
                repetitions: fit_ms.len(),
                median_ms: median(&mut fit_ms),
            },
        );
        let mut upd = Vec::with_capacity(steps);
        let mut pred = Vec::with_capacity(steps);
        let mut row = vec![0.0; offline::RAW_DOFS];
        'outer: loop {
            for s in &test {
                let mut f = model.filter_with_seed(seed);
                for i in 0..s.nrows() {
                    for (c, x) in row.iter_mut().enumerate() {
                        *x = s[(i, c)];
                    }
                    let t = Instant::now();
                    f.update(&row)?;
                    upd.push(t.elapsed().as_secs_f64() * 1e6);
                    let t = Instant::now();
                    std::hint::black_box(f.predict(0.05));
                    pred.push(t.elapsed().as_secs_f64() * 1e6);
                    if upd.len() >= steps {
                        break 'outer;
                    }
                }
            }
        }
        let observed = model.layout().indices_with_role(bip::Role::Observed).len();
        filters.insert(
            v.label().to_string(),
            FilterTiming {
                ensemble: model.ensemble_size(),
                state_dim: model.state_dim(),
                observed_dofs: observed,
                steps: upd.len(),
                median_us: median(&mut upd),
                p90_us: quantile(&mut upd, 0.9),
                predict_median_us: median(&mut pred),
            },
        );
    }
    Ok((filters, trains))
}

/// The simulation figures: (realtime factor, demos/s, details) or the reason they are
/// not measured. One standard short hug (median partner, scripted operator, default
/// episode config) on one thread gives the realtime factor; `--jobs` such episodes with
/// different seeds in parallel give the demo rate (simulation only, excluding the
/// dataset's file writing).
pub fn measure_sim(common: &Common) -> std::result::Result<(f64, f64, serde_json::Value), String> {
    use rayon::prelude::*;
    use sim::episode::{EpisodeConfig, run_episode};
    use sim::partner::{Behaviour, PartnerSpec};
    let model = robots::RobotModel::builtin().map_err(|e| e.to_string())?;
    let spec = PartnerSpec::default();
    let cfg = EpisodeConfig::default();
    let seed = common.seed();
    let t = Instant::now();
    let one = run_episode(&model, &spec, Behaviour::StandardHugShort, &cfg, seed)
        .map_err(|e| e.to_string())?;
    let wall = t.elapsed().as_secs_f64();
    let rtf = one.summary.duration_s / wall;
    let pool = common.pool().map_err(|e| e.to_string())?;
    let jobs = pool.current_num_threads();
    let t = Instant::now();
    let outs: Vec<std::result::Result<f64, String>> = pool.install(|| {
        (0..jobs)
            .into_par_iter()
            .map(|k| {
                run_episode(
                    &model,
                    &spec,
                    Behaviour::StandardHugShort,
                    &cfg,
                    seed + 1 + k as u64,
                )
                .map(|o| o.summary.duration_s)
                .map_err(|e| e.to_string())
            })
            .collect()
    });
    let par_wall = t.elapsed().as_secs_f64();
    let simulated: Vec<f64> = outs.into_iter().collect::<std::result::Result<_, _>>()?;
    let details = serde_json::json!({
        "behaviour": Behaviour::StandardHugShort.as_str(),
        "partner": spec.name,
        "physics_hz": 1.0 / cfg.sim.dt_s,
        "episode_simulated_s": one.summary.duration_s,
        "episode_wall_s": wall,
        "physics_steps": one.physics_steps,
        "parallel_episodes": jobs,
        "parallel_simulated_s": simulated,
        "parallel_wall_s": par_wall,
        "note": "generate_demos_per_s counts simulated episodes per wall second on --jobs threads; \
                 dataset file writing is not included",
    });
    Ok((rtf, jobs as f64 / par_wall, details))
}

/// Runs the command.
pub fn run(args: &Args, common: &Common) -> anyhow::Result<()> {
    let (filters, trains) = measure_bip(common.seed(), args.steps)?;
    let headline = bip::Variant::All.label();
    let mut not_measured = BTreeMap::new();
    let (rtf, dps, sim) = match measure_sim(common) {
        Ok((r, d, s)) => (Some(r), Some(d), Some(s)),
        Err(reason) => {
            not_measured.insert("sim_realtime_factor".into(), reason.clone());
            not_measured.insert("generate_demos_per_s".into(), reason);
            (None, None, None)
        }
    };
    let perf = Perf {
        filter_step_us: filters[headline].median_us,
        train_ms: trains[headline].median_ms,
        sim_realtime_factor: rtf,
        generate_demos_per_s: dps,
        not_measured,
        filter_step: filters,
        train: trains,
        sim,
        build: if cfg!(debug_assertions) { "debug" } else { "release" }.into(),
        data: "synthetic fixture series in the real layout (97 raw DoFs), 108 training demos of 150–300 frames".into(),
    };
    std::fs::create_dir_all(&args.out)
        .map_err(|e| crate::Error::io(&args.out, "create directory", e))?;
    let path = args.out.join("perf.json");
    crate::io::write_json(&path, &perf)?;
    common.say(&format!(
        "perf: filter step {:.1} µs (All, E=108, state {}), train {:.0} ms; wrote {}",
        perf.filter_step_us,
        perf.filter_step[headline].state_dim,
        perf.train_ms,
        path.display()
    ));
    Ok(())
}
