//! `hugbench sensors --out DIR`: probe every pad with known forces.

use std::path::PathBuf;

use crate::cli::Common;

/// Arguments of `hugbench sensors`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output directory (sensors.json, sensors.md)
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Runs the command.
pub fn run(_args: &Args, _common: &Common) -> anyhow::Result<()> {
    Err(super::not_built(
        "the sensor probe experiment is not implemented in this build",
    ))
}
