//! `hugbench generate --out DIR [--preset quick|paper] [--partners FILE]`.

use std::path::PathBuf;

use super::Preset;
use crate::cli::Common;

/// Arguments of `hugbench generate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Dataset directory to write (resumes an interrupted run in the same directory)
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Protocol size
    #[arg(long, value_enum, default_value_t = Preset::Quick)]
    pub preset: Preset,
    /// Partner specs (TOML from `hugbench partners sample`) instead of the preset's
    #[arg(long, value_name = "FILE")]
    pub partners: Option<PathBuf>,
}

/// Runs the command.
pub fn run(_args: &Args, _common: &Common) -> anyhow::Result<()> {
    Err(super::not_built(
        "demonstration generation is not implemented in this build",
    ))
}
