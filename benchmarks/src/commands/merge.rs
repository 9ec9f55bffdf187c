//! `hugbench merge DIR... [--out OUT]`: combine sweep shards into sweep.json, sweep.csv
//! and plots.

use std::path::PathBuf;

use crate::cli::Common;
use crate::sweep;

/// Arguments of `hugbench merge`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Sweep output directories (shards of one sweep; may be a single shared directory)
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Where to write sweep.json, sweep.csv and plots/ [default: the first DIR]
    #[arg(long, value_name = "OUT")]
    pub out: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: &Args, common: &Common) -> anyhow::Result<()> {
    let out = args.out.clone().unwrap_or_else(|| args.dirs[0].clone());
    let s = sweep::merge(&args.dirs, &out)?;
    common.say(&format!(
        "merged {} points into {} and {} ({} plots in {})",
        s.points,
        out.join(sweep::SWEEP_JSON).display(),
        out.join(sweep::SWEEP_CSV).display(),
        s.plots.len(),
        out.join(sweep::PLOTS_DIR).display()
    ));
    Ok(())
}
