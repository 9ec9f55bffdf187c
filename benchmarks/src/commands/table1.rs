//! `hugbench table1 --data DIR --out OUT [--folds 10]`: the offline cross-validation of
//! the paper's Table I. Config file section `[table1]` ([`crate::offline::Table1Config`]).

use std::path::{Path, PathBuf};

use crate::cli::Common;
use crate::offline::{self, Table1Config, Table1Run};

/// `OUT/table1.json`.
pub const TABLE1_JSON: &str = "table1.json";
/// `OUT/table1.md`.
pub const TABLE1_MD: &str = "table1.md";

/// Arguments of `hugbench table1`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Dataset directory (from `hugbench generate`)
    #[arg(long, value_name = "DIR")]
    pub data: PathBuf,
    /// Output directory (table1.json, table1.md, plots)
    #[arg(long, value_name = "OUT")]
    pub out: PathBuf,
    /// Cross-validation folds [default: 10, or [table1] folds of --config]
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(2..=1000))]
    pub folds: Option<usize>,
}

/// The `[table1]` config section with `--folds` applied.
pub fn config(args_folds: Option<usize>, common: &Common) -> anyhow::Result<Table1Config> {
    let mut cfg: Table1Config = common.config_section("table1")?;
    if let Some(f) = args_folds {
        cfg.folds = f;
    }
    // Every value checked here came from the config file (--folds is range-checked
    // by clap), so the error names that file.
    if let Err(e) = cfg.validate() {
        return Err(match &common.config {
            Some(p) => anyhow::Error::from(e).context(p.display().to_string()),
            None => e.into(),
        });
    }
    Ok(cfg)
}

/// Writes `table1.json`, `table1.md` and the figures into `out`; returns the files.
pub fn write_outputs(run: &Table1Run, out: &Path) -> crate::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).map_err(|e| crate::Error::io(out, "create directory", e))?;
    let json = out.join(TABLE1_JSON);
    let md = out.join(TABLE1_MD);
    crate::io::write_json(&json, &run.result)?;
    crate::io::write_markdown(&md, &offline::table1_markdown(&run.result))?;
    let mut files = vec![json, md];
    files.extend(crate::plots::write_table1_plots(run, out)?);
    Ok(files)
}

/// Loads the dataset, runs the protocol in the `--jobs` pool and writes the outputs.
pub fn table1(
    data: &Path,
    out: &Path,
    cfg: &Table1Config,
    common: &Common,
) -> anyhow::Result<Table1Run> {
    let ds = crate::dataset::load_dataset(data)?;
    let pool = common.pool()?;
    let bar = common.progress("table1 folds × methods");
    let run = offline::run_table1(&ds, cfg, common.seed(), &pool, &bar)?;
    write_outputs(&run, out)?;
    Ok(run)
}

/// Runs the command.
pub fn run(args: &Args, common: &Common) -> anyhow::Result<()> {
    let cfg = config(args.folds, common)?;
    let run = table1(&args.data, &args.out, &cfg, common)?;
    let r = &run.result;
    let best = r
        .marks
        .best
        .get("0.00")
        .map(|m| {
            m.iter()
                .map(|(k, v)| format!("{k}: {v}"))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_default();
    common.say(&format!(
        "table1: {} demos, {} folds, {:.1} s; best at look-ahead 0.00 — {best}; wrote {}",
        r.demos,
        r.folds,
        r.wall_s,
        args.out.join(TABLE1_JSON).display()
    ));
    Ok(())
}
