//! `hugbench table1 --data DIR --out OUT [--folds 10]`.

use std::path::PathBuf;

use crate::cli::Common;

/// Arguments of `hugbench table1`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Dataset directory (from `hugbench generate`)
    #[arg(long, value_name = "DIR")]
    pub data: PathBuf,
    /// Output directory (table1.json, table1.md, plots)
    #[arg(long, value_name = "OUT")]
    pub out: PathBuf,
    /// Cross-validation folds
    #[arg(long, default_value_t = 10,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(2..=1000))]
    pub folds: usize,
}

/// Runs the command.
pub fn run(_args: &Args, _common: &Common) -> anyhow::Result<()> {
    Err(super::not_built(
        "the Table I cross-validation is not implemented in this build",
    ))
}
