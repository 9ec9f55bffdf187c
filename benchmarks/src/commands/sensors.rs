//! `hugbench sensors --out DIR`: the calibration run. A dynamic probe presses every
//! pad with a ladder of known forces in the physics world; writes `DIR/sensors.json`
//! ([`sim::calibration::CalibrationReport`]) and `DIR/sensors.md`. Config file section
//! `[sensors]` ([`sim::calibration::CalibrationConfig`]); `--seed` sets the noise seed.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use robots::RobotModel;
use sim::calibration::{self, CalibrationConfig, CalibrationReport};

use crate::cli::Common;
use crate::progress::Progress;

/// `DIR/sensors.json`.
pub const SENSORS_JSON: &str = "sensors.json";
/// `DIR/sensors.md`.
pub const SENSORS_MD: &str = "sensors.md";

/// Arguments of `hugbench sensors`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output directory (sensors.json, sensors.md)
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// The `[sensors]` config section with `--seed` applied.
pub fn config(common: &Common) -> anyhow::Result<CalibrationConfig> {
    let mut cfg: CalibrationConfig = common.config_section("sensors")?;
    if let Some(seed) = common.seed {
        cfg.seed = seed;
    }
    cfg.validate()?;
    Ok(cfg)
}

/// Presses every pad (in parallel in the `--jobs` pool; each press is independent and
/// seeded per pad, so the report does not depend on the job count) and writes the
/// outputs into `out`.
pub fn sensors(
    model: &RobotModel,
    cfg: &CalibrationConfig,
    out: &Path,
    common: &Common,
) -> anyhow::Result<CalibrationReport> {
    let pool = common.pool()?;
    let bar = common.progress("sensor presses");
    bar.started(model.sensors().len() as u64);
    let presses = pool.install(|| {
        (0..model.sensors().len())
            .into_par_iter()
            .map(|i| {
                let r = calibration::calibrate_one(model, cfg, i);
                bar.advanced(1, &model.sensors()[i].name);
                r
            })
            .collect::<Result<Vec<_>, _>>()
    })?;
    bar.finished();
    let report = calibration::report(model, cfg, presses);
    std::fs::create_dir_all(out).map_err(|e| crate::Error::io(out, "create directory", e))?;
    crate::io::write_json(&out.join(SENSORS_JSON), &report)?;
    crate::io::write_markdown(&out.join(SENSORS_MD), &report.to_markdown())?;
    Ok(report)
}

/// Runs the command.
pub fn run(args: &Args, common: &Common) -> anyhow::Result<()> {
    let cfg = config(common)?;
    let model = RobotModel::builtin()?;
    let t0 = std::time::Instant::now();
    let r = sensors(&model, &cfg, &args.out, common)?;
    let non_monotonic = r.sensors.iter().filter(|s| !s.monotonic).count();
    common.say(&format!(
        "sensors: {} pads, {} groups, {} dead, {} non-monotonic, max crosstalk {:.4}; {:.1} s; wrote {}",
        r.count,
        r.groups,
        r.dead.len(),
        non_monotonic,
        r.crosstalk_max,
        t0.elapsed().as_secs_f64(),
        args.out.join(SENSORS_JSON).display()
    ));
    Ok(())
}
