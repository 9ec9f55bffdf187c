//! `hugbench sweep --param NAME=v1,v2 ... --out OUT [--shard K/N]`.

use std::path::PathBuf;

use crate::cli::Common;
use crate::sweep::{Grid, Registry, Shard};

/// Arguments of `hugbench sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Parameter and its values, e.g. look_ahead=0,0.05,0.1 (repeat for a Cartesian grid;
    /// see --list-params)
    #[arg(
        long = "param",
        value_name = "NAME=V1,V2,...",
        required_unless_present = "list_params"
    )]
    pub params: Vec<String>,
    /// Output directory (grid.json, points/, sweep.json, sweep.csv); reruns resume
    #[arg(long, value_name = "OUT", required_unless_present_any = ["list_params", "dry_run"])]
    pub out: Option<PathBuf>,
    /// Run only points i with i mod N == K (K is 0-based), e.g. for a Slurm job array
    #[arg(long, value_name = "K/N", default_value = "0/1")]
    pub shard: Shard,
    /// List the sweepable parameters and their valid ranges
    #[arg(long)]
    pub list_params: bool,
    /// Print this shard's points (index and parameters) without running them
    #[arg(long)]
    pub dry_run: bool,
}

/// Runs the command.
pub fn run(args: &Args, common: &Common) -> anyhow::Result<()> {
    let registry = Registry::standard();
    if args.list_params {
        for s in registry.specs() {
            let kind = match s.kind {
                crate::sweep::Kind::Int => "integer",
                crate::sweep::Kind::Float => "real",
            };
            println!(
                "{:<14} {kind:<7} [{}, {}]  {}",
                s.name, s.min, s.max, s.description
            );
        }
        return Ok(());
    }
    let grid = Grid::parse("unassigned", common.seed(), &args.params, &registry)?;
    if args.dry_run {
        for p in grid.shard_points(args.shard) {
            println!("{}\t{}", p.index, p.label());
        }
        return Ok(());
    }
    Err(super::not_built(
        "no experiment is wired to sweep points yet (the grid and shard are valid; --dry-run lists them)",
    ))
}
