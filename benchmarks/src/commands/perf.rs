//! `hugbench perf --out OUT`.

use std::path::PathBuf;

use crate::cli::Common;

/// Arguments of `hugbench perf`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output directory (perf.json)
    #[arg(long, value_name = "OUT")]
    pub out: PathBuf,
}

/// Runs the command.
pub fn run(_args: &Args, _common: &Common) -> anyhow::Result<()> {
    Err(super::not_built(
        "the speed measurements are not implemented in this build",
    ))
}
