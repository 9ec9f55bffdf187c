//! `hugbench sweep --param NAME=v1,v2 ... --data DIR --out OUT [--shard K/N]`: Table I
//! over a parameter grid; each point is an independent, seeded cross-validation.
//! `--job online`: the online protocol per point instead, optionally on datasets
//! generated per `data_seed` (`OUT/datasets/<preset>_seed<N>/`), with the success
//! pooled over replicates in `OUT/pooled.{json,md}`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::Context;

use super::Preset;
use crate::cli::Common;
use crate::offline::{self, SWEEP_JOB};
use crate::online::sweep::{ONLINE_SWEEP_JOB, apply_point};
use crate::progress::Silent;
use crate::sweep::{Grid, Registry, Shard};

/// What each sweep point computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Job {
    /// Table I: a seeded cross-validation of the four variants on `--data`.
    Table1,
    /// The online closed-loop protocol (`[online]` settings), on `--data` or on a
    /// dataset generated per `data_seed`.
    Online,
}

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
    /// What each point computes
    #[arg(long, value_enum, default_value_t = Job::Table1)]
    pub job: Job,
    /// Dataset directory every point is evaluated on (from `hugbench generate`); with
    /// `--job online` and a `data_seed` axis, leave it out: each point's dataset is
    /// generated (once per seed, reused on reruns) into OUT/datasets/
    #[arg(long, value_name = "DIR")]
    pub data: Option<PathBuf>,
    /// Preset of the datasets a `data_seed` axis generates (`--job online`)
    #[arg(long, value_enum, default_value_t = Preset::Paper)]
    pub preset: Preset,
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
    if args.job == Job::Online {
        return run_online(args, common, &registry);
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
    // Table I's sensor grouping comes from the built-in robot, so it is pinned too.
    let robot = robots::RobotModel::builtin().context("built-in robot model")?;
    let grid = grid.with_context(context(
        &base,
        &robot,
        &[crate::dataset::fingerprint(&ds)?],
    )?);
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

/// The sweep's context fingerprint: the base configuration every point starts from, the
/// robot description, and what identifies the data the points read (see
/// [`crate::sweep::Grid::context`]).
fn context(
    base: &impl serde::Serialize,
    robot: &robots::RobotModel,
    data: &[String],
) -> anyhow::Result<String> {
    let mut text = serde_json::to_string(base).context("sweep base configuration")?;
    text.push('\u{0}');
    text.push_str(robot.fingerprint());
    for d in data {
        text.push('\u{0}');
        text.push_str(d);
    }
    Ok(robots::fingerprint(&text))
}

/// `--job online`: every point is the online protocol with the point's settings, on
/// `--data` or on the dataset generated with its `data_seed`.
fn run_online(args: &Args, common: &Common, registry: &Registry) -> anyhow::Result<()> {
    let grid = Grid::parse(ONLINE_SWEEP_JOB, common.seed(), &args.params, registry)?;
    // `[online]` (repeats, trials, criteria, ...) applies to every point.
    let base: crate::online::OnlineConfig = common.config_section("online")?;
    base.validate().map_err(|e| {
        let e = anyhow::Error::from(e);
        match &common.config {
            Some(p) => e.context(p.display().to_string()),
            None => e,
        }
    })?;
    let mine: Vec<_> = grid.shard_points(args.shard).collect();
    // Every point's configuration is checked before any work starts.
    let applied = mine
        .iter()
        .map(|p| apply_point(&base, grid.seed, p))
        .collect::<crate::Result<Vec<_>>>()?;
    if args.dry_run {
        for p in &mine {
            println!("{}\t{}", p.index, p.label());
        }
        return Ok(());
    }
    let Some(out) = &args.out else {
        anyhow::bail!("--out is required to run a sweep");
    };
    let swept_data = grid.axes.iter().any(|a| a.name == "data_seed");
    if swept_data && args.data.is_some() {
        anyhow::bail!(
            "--data and a data_seed axis exclude each other: with data_seed each point trains on \
             the dataset generated with that seed"
        );
    }
    let pool = common.pool()?;
    // Datasets: generated once per data seed (before any point, so parallel points never
    // write the same directory), resumed on reruns; or the one --data.
    let mut seeds: Vec<Option<u64>> = Vec::new();
    for s in applied.iter().map(|a| a.data_seed) {
        if !seeds.contains(&s) {
            seeds.push(s);
        }
    }
    let keep: crate::generate::KeepCriterion = common.config_section("keep")?;
    let model = robots::RobotModel::builtin().context("built-in robot model")?;
    let mut sets = BTreeMap::new();
    for s in seeds {
        let dir = match s {
            Some(seed) => {
                let dir = out
                    .join("datasets")
                    .join(format!("{}_seed{seed}", args.preset.as_str()));
                let protocol =
                    super::generate::protocol_with_seed(args.preset, None, seed, common)?;
                let bar = common.progress(&format!("dataset seed {seed}"));
                let r = crate::generate::generate_with(
                    &dir,
                    &model,
                    &protocol,
                    &keep,
                    crate::generate::GenerateOptions { record: false },
                    &pool,
                    &bar,
                )?;
                common.say(&format!(
                    "sweep: dataset seed {seed}: {} demos, {} kept ({} reused) -> {}",
                    r.demos,
                    r.kept,
                    r.reused,
                    dir.display()
                ));
                dir
            }
            None => args
                .data
                .clone()
                .context("--data is required unless data_seed is swept")?,
        };
        let ds = crate::dataset::load_dataset(&dir)?;
        let mut trained_on: Vec<String> = ds.kept().map(|d| d.participant.clone()).collect();
        trained_on.sort();
        trained_on.dedup();
        sets.insert(s, (dir, ds, trained_on));
    }
    // Pinned to how the datasets are made (a shard generates only its own seeds'), or to
    // the one --data.
    let data_context = if swept_data {
        let episode =
            super::generate::protocol_with_seed(args.preset, None, grid.seed, common)?.episode;
        vec![
            args.preset.as_str().to_string(),
            serde_json::to_string(&episode).context("episode configuration")?,
            serde_json::to_string(&keep).context("keep criterion")?,
        ]
    } else {
        sets.values()
            .map(|(_, ds, _)| crate::dataset::fingerprint(ds))
            .collect::<crate::Result<_>>()?
    };
    let grid = grid.with_context(context(&base, &model, &data_context)?);
    let bar = common.progress("sweep points");
    let summary = crate::sweep::run_sweep(out, &grid, args.shard, &pool, &bar, |p| {
        let op = apply_point(&base, grid.seed, p)?;
        let (dir, ds, trained_on) = sets
            .get(&op.data_seed)
            .context("dataset of the point was not prepared")?;
        let partners =
            crate::online::protocol_partners(dir, None, trained_on, op.config.novel_partners)?;
        // Nested in the same pool: the trials of each point share its threads.
        let run = crate::online::run_online(
            ds,
            None,
            partners,
            op.population,
            &op.config,
            op.seed,
            &pool,
            &Silent,
        )?;
        Ok(crate::online::sweep::point_result(&run.result))
    })?;
    common.say(&format!(
        "sweep: {} online points in shard {} ({} computed, {} reused){}",
        summary.shard_points,
        args.shard,
        summary.computed,
        summary.reused,
        if summary.merged {
            format!(
                "; wrote {} and {}",
                out.join(crate::sweep::SWEEP_JSON).display(),
                out.join(crate::online::sweep::POOLED_MD).display()
            )
        } else {
            String::new()
        }
    ));
    Ok(())
}
