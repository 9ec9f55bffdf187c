//! `hugbench reproduce --out OUT [--preset quick|paper]`.

use std::path::PathBuf;

use super::Preset;
use crate::cli::Common;

/// Arguments of `hugbench reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output directory (dataset, table1, online, report.md)
    #[arg(long, value_name = "OUT")]
    pub out: PathBuf,
    /// Protocol size
    #[arg(long, value_enum, default_value_t = Preset::Quick)]
    pub preset: Preset,
}

/// Runs the command.
pub fn run(_args: &Args, _common: &Common) -> anyhow::Result<()> {
    Err(super::not_built(
        "the reproduction pipeline is not implemented in this build",
    ))
}
