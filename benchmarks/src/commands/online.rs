//! `hugbench online --data DIR --out OUT [--partners FILE] [--population N]`.

use std::path::PathBuf;

use crate::cli::Common;

/// Arguments of `hugbench online`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Dataset directory to train on
    #[arg(long, value_name = "DIR")]
    pub data: PathBuf,
    /// Output directory (online.json, online.md, plots)
    #[arg(long, value_name = "OUT")]
    pub out: PathBuf,
    /// Partner specs (TOML) to test against
    #[arg(long, value_name = "FILE")]
    pub partners: Option<PathBuf>,
    /// Also test against N freshly sampled partners
    #[arg(long, value_name = "N",
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100_000))]
    pub population: Option<usize>,
}

/// Runs the command.
pub fn run(_args: &Args, _common: &Common) -> anyhow::Result<()> {
    Err(super::not_built(
        "the closed-loop online protocol is not implemented in this build",
    ))
}
