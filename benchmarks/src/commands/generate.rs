//! `hugbench generate --out DIR [--preset quick|paper] [--seed N] [--partners FILE] [--jobs N]`.
//!
//! Optional `--config` tables: `[episode]` (`sim::episode::EpisodeConfig`) and
//! `[keep]` (`generate::KeepCriterion`).

use std::path::PathBuf;

use anyhow::Context;
use robots::RobotModel;

use super::Preset;
use crate::cli::Common;
use crate::generate::{KeepCriterion, Protocol, generate};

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
pub fn run(args: &Args, common: &Common) -> anyhow::Result<()> {
    let model = RobotModel::builtin().context("built-in robot model")?;
    let partners = match &args.partners {
        Some(p) => Some(sim::partner::read_partners(p)?),
        None => None,
    };
    let mut protocol = Protocol::preset(args.preset, common.seed(), partners)?;
    if common.config.is_some() {
        let table = common.config_table()?;
        if table.contains_key("episode") {
            protocol.episode = common.config_section("episode")?;
            protocol.validate()?;
        }
    }
    let keep: KeepCriterion = common.config_section("keep")?;
    let pool = common.pool()?;
    let bar = common.progress("generate");
    let r = generate(&args.out, &model, &protocol, &keep, &pool, &bar)?;
    common.say(&format!(
        "generate: {} demos ({} kept, {} dropped, {} reused), mean length {:.1} s, {:.0} s simulated in {:.1} s wall -> {}",
        r.demos,
        r.kept,
        r.dropped,
        r.reused,
        r.mean_length_s,
        r.simulated_s,
        r.wall_s,
        args.out.display()
    ));
    Ok(())
}
