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

/// Runs the command: `--n` partners from the default population with `--seed`,
/// written atomically as `[[partner]]` tables (`sim::partner::read_partners` reads them).
pub fn run(args: &Args, common: &Common) -> anyhow::Result<()> {
    match &args.command {
        PartnersCommand::Sample(a) => {
            let specs = sim::partner::sample_population(a.n, common.seed())?;
            sim::partner::write_partners(&a.out, &specs)?;
            common.say(&format!(
                "partners: {} specs -> {}",
                specs.len(),
                a.out.display()
            ));
            Ok(())
        }
    }
}
