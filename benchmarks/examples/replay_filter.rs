//! Replays a recorded online trial's observations (the partner's keypoints and the 61
//! sensor readings) through a fresh filter of the Group + OLS model trained on a dataset,
//! printing every `--every-s` seconds (default 1) the phase estimate, its spread, the
//! phase velocity, the neck keypoint's observed vs predicted image row and the left-hand
//! force the model asks at the online look-ahead. Optionally every sensor reads 1 raw from
//! a time on, or none is observed, which tells whether the robot's own readings or the
//! partner's pose hold the phase (RESULTS.md, sessions 9 and 10).
//!
//! ```text
//! hugbench online --data D --out O --trial N --record
//! cargo run --release -p benchmarks --example replay_filter -- D O/episodes/<trial>.jsonl \
//!     [--filter-seed S] [--flat-sensors-after T] [--no-sensors] [--deterministic] \
//!     [--no-relocalise] [--monotone] [--every-s S]
//! ```
//! The filter is open-loop: the robot's recorded motion does not follow its estimate.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use benchmarks::dataset::load_dataset;
use benchmarks::online::{self, OnlineConfig};
use clap::Parser;
use robots::RobotModel;

#[derive(Parser)]
struct Args {
    /// Dataset the model is trained on (`hugbench generate`).
    data: PathBuf,
    /// Episode recording of an online trial (`hugbench online --record`).
    episode: PathBuf,
    /// Seed of the filter's random draws.
    #[arg(long, default_value_t = 1)]
    filter_seed: u64,
    /// From this time (s) on, every sensor reads 1 raw (no contact).
    #[arg(long)]
    flat_sensors_after: Option<f64>,
    /// Use the deterministic ensemble update instead of perturbed observations.
    #[arg(long)]
    deterministic: bool,
    /// Turn off the forward phase search the online filter runs.
    #[arg(long)]
    no_relocalise: bool,
    /// Keep every member's phase velocity ≥ 0 (`monotone_phase`).
    #[arg(long)]
    monotone: bool,
    /// Print every this many seconds.
    #[arg(long, default_value_t = 1.0)]
    every_s: f64,
    /// Leave the sensors unobserved (NaN) throughout: the filter sees the pose alone.
    #[arg(long)]
    no_sensors: bool,
}

fn main() -> Result<()> {
    let args = Args::parse();
    if !(args.every_s.is_finite() && args.every_s > 0.0) {
        bail!("--every-s must be > 0, got {}", args.every_s);
    }
    let data = load_dataset(&args.data)?;
    let mut cfg = OnlineConfig::default();
    cfg.bip.monotone_phase |= args.monotone;
    if args.no_relocalise {
        cfg.bip.relocalise.enabled = false;
    }
    if args.deterministic {
        cfg.bip.update = bip::EnsembleUpdate::Deterministic;
    }
    let trained = online::train(&data, online::parse_variant(&cfg.variant)?, &cfg.bip, 2020)?;
    let robot = RobotModel::builtin()?;
    let rec = sim::record::Recording::read(&args.episode)?;
    let layout = trained.model.layout();
    let neck = layout
        .index_of("pose.neck_y")
        .context("the model has no pose.neck_y DoF")?;
    // Dataset sensor column j ← the robot sensor of the same name.
    let sensor_of: Vec<usize> = trained
        .dofs
        .sensors
        .iter()
        .map(|n| {
            robot
                .sensors()
                .iter()
                .position(|s| s.name == *n)
                .with_context(|| format!("dataset sensor `{n}` is not on the robot"))
        })
        .collect::<Result<_>>()?;
    let pose_dofs = trained.dofs.pose.len();
    let hand = layout
        .index_of("operator.left_hand")
        .context("the model has no operator.left_hand DoF")?;
    let mut filter = trained.model.filter_with_seed(args.filter_seed);
    let mut row = vec![f64::NAN; trained.model.raw_layout().len()];
    let per_s = 1.0 / sim::conventions::SAMPLE_DT;
    let every = ((args.every_s * per_s).round() as usize).max(1);
    let mut update_time = std::time::Duration::ZERO;
    for (i, f) in rec.frames.iter().enumerate() {
        if f.keypoints.len() * 2 != pose_dofs || f.sensors_raw.len() != robot.sensors().len() {
            bail!(
                "{}: frame {i} has the wrong keypoint or sensor count",
                args.episode.display()
            );
        }
        let t = f64::from(f.t_s);
        for (k, kp) in f.keypoints.iter().enumerate() {
            let seen = kp[2] > 0.0;
            row[2 * k] = if seen { f64::from(kp[0]) } else { f64::NAN };
            row[2 * k + 1] = if seen { f64::from(kp[1]) } else { f64::NAN };
        }
        let flat = args.flat_sensors_after.is_some_and(|a| t > a);
        for (j, &s) in sensor_of.iter().enumerate() {
            row[pose_dofs + j] = if args.no_sensors {
                f64::NAN
            } else if flat {
                1.0
            } else {
                f64::from(f.sensors_raw[s])
            };
        }
        // A failed update keeps the predicted ensemble, as the online loop does.
        let start = std::time::Instant::now();
        let _ = filter.update(&row);
        update_time += start.elapsed();
        if i % every == 0 {
            let ph = filter.phase();
            let y = filter.predict(0.0);
            let ahead = filter.predict(cfg.lookahead);
            println!(
                "{t:5.2} s  phase {:.3} (sd {:.3}, velocity {:+.3} /s)  neck row observed {:>4.0} px, predicted {:>4.0} px  left-hand force asked {:>5.1} raw",
                ph.phase,
                ph.phase_std,
                ph.velocity * per_s,
                row[1],
                y[neck],
                ahead[hand]
            );
        }
    }
    println!(
        "{} updates, {:.0} µs each on average",
        rec.frames.len(),
        update_time.as_secs_f64() * 1e6 / rec.frames.len().max(1) as f64
    );
    Ok(())
}
