//! `hugbench partners sample --n N --seed S --out FILE`.

use std::path::PathBuf;

use crate::cli::Common;

/// Arguments of `hugbench partners`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to do with partners.
    #[command(subcommand)]
    pub command: PartnersCommand,
}

/// `hugbench partners` subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum PartnersCommand {
    /// Sample partner specs from the body-size population (seeded); writes TOML
    Sample(SampleArgs),
}

/// Arguments of `hugbench partners sample`.
#[derive(Debug, clap::Args)]
pub struct SampleArgs {
    /// Number of partners to sample
    #[arg(long, value_name = "N",
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100_000))]
    pub n: usize,
    /// Output TOML file
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
}

/// Runs the command.
pub fn run(args: &Args, _common: &Common) -> anyhow::Result<()> {
    match &args.command {
        PartnersCommand::Sample(_) => Err(super::not_built(
            "partner sampling is not wired to the sim crate in this build",
        )),
    }
}
