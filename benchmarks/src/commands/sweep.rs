//! `hugbench sweep --param NAME=v1,v2 ... --data DIR --out OUT [--shard K/N]`: Table I
//! over a parameter grid; each point is an independent, seeded cross-validation.

use std::path::PathBuf;

use crate::cli::Common;
use crate::offline::{self, SWEEP_JOB};
use crate::progress::Silent;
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
    /// Dataset directory every point is evaluated on (from `hugbench generate`)
    #[arg(long, value_name = "DIR", required_unless_present_any = ["list_params", "dry_run"])]
    pub data: Option<PathBuf>,
    /// Output directory (grid.json, points/, sweep.json, sweep.csv); reruns resume
    #[arg(long, value_name = "OUT", required_unless_present_any = ["list_params", "dry_run"])]
    pub out: Option<PathBuf>,
    /// Cross-validation folds per point [default: 10, or [table1] folds of --config]
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(2..=1000))]
    pub folds: Option<usize>,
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
    let grid = Grid::parse(SWEEP_JOB, common.seed(), &args.params, &registry)?;
    let base = super::table1::config(args.folds, common)?;
    // Check every point's configuration before any work starts.
    for p in grid.shard_points(args.shard) {
        offline::apply_point(&base, grid.seed, &p)?;
    }
    if args.dry_run {
        for p in grid.shard_points(args.shard) {
            println!("{}\t{}", p.index, p.label());
        }
        return Ok(());
    }
    let (Some(data), Some(out)) = (&args.data, &args.out) else {
        anyhow::bail!("--data and --out are required to run a sweep");
    };
    let ds = crate::dataset::load_dataset(data)?;
    let pool = common.pool()?;
    let bar = common.progress("sweep points");
    let summary = crate::sweep::run_sweep(out, &grid, args.shard, &pool, &bar, |p| {
        let (cfg, seed) = offline::apply_point(&base, grid.seed, p)?;
        // Nested in the same pool: folds × variants of each point share its threads.
        let run = offline::run_table1(&ds, &cfg, seed, &pool, &Silent)?;
        Ok(offline::point_result(&run.result))
    })?;
    common.say(&format!(
        "sweep: {} points in shard {} ({} computed, {} reused){}",
        summary.shard_points,
        args.shard,
        summary.computed,
        summary.reused,
        if summary.merged {
            format!("; wrote {}", out.join(crate::sweep::SWEEP_JSON).display())
        } else {
            String::new()
        }
    ));
    Ok(())
}
