//! `hugbench reproduce --out OUT [--preset quick|paper]`: dataset, Table I, the online
//! protocol, and `OUT/report.md` tying them together.
//!
//! Layout: `OUT/data/` (dataset), `OUT/table1/` (table1.json, table1.md, figures),
//! `OUT/online/` (online.json, online.md, figures), `OUT/snapshots/` (recorded episodes and
//! snapshot strips; neither with `--synthetic`), `OUT/report.md`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::Preset;
use crate::cli::Common;
use crate::dataset;
use crate::offline::{self, Table1Config};
use crate::report::{self, DataSource, OnlineSection, ReproduceReport, Stage};

/// Arguments of `hugbench reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output directory (data/, table1/, online/, report.md)
    #[arg(long, value_name = "OUT")]
    pub out: PathBuf,
    /// Protocol size: `paper` (the default) is the paper's protocol, `quick` a small one
    /// for checks
    #[arg(long, value_enum, default_value_t = Preset::Paper)]
    pub preset: Preset,
    /// Use this existing dataset instead of generating one
    #[arg(long, value_name = "DIR", conflicts_with = "synthetic")]
    pub data: Option<PathBuf>,
    /// Partner specs (TOML from `hugbench partners sample`) for the generated dataset
    /// (and hence the online protocol's partners) instead of the preset's
    #[arg(long, value_name = "FILE", conflicts_with_all = ["data", "synthetic"])]
    pub partners: Option<PathBuf>,
    /// Use the synthetic hug-like fixture instead of the simulator (a pipeline check; the
    /// report says so)
    #[arg(long)]
    pub synthetic: bool,
    /// Online protocol: also test N novel partners sampled across the body-size range
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub population: usize,
    /// Cross-validation folds [default: 5 for quick, 10 for paper]
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(2..=1000))]
    pub folds: Option<usize>,
}

/// Synthetic fixture size per preset: (demos, frame range).
fn synthetic_size(p: Preset) -> (usize, (usize, usize)) {
    match p {
        Preset::Quick => (40, (90, 180)),
        Preset::Paper => (150, (150, 300)),
    }
}

fn default_folds(p: Preset) -> usize {
    match p {
        Preset::Quick => 5,
        Preset::Paper => 10,
    }
}

/// The online stage: the closed-loop protocol ([`crate::online`]) trained on `data`'s
/// kept demos, against its seen and novel partners (and `population` sampled ones),
/// written into `out`; returns the report section (online.md one heading level down,
/// figures relative to the report), the stand-alone command and the result. The
/// synthetic fixture has no simulated partners, so the stage is reported as not run
/// there.
pub fn online_stage(
    data: &Path,
    out: &Path,
    rel_out: &str,
    population: usize,
    source: &DataSource,
    common: &Common,
) -> anyhow::Result<(OnlineSection, String, Option<crate::online::OnlineResult>)> {
    let extra = if population > 0 {
        format!(" --population {population}")
    } else {
        String::new()
    };
    let command = online_command(data, out, &extra, common);
    if *source == DataSource::Synthetic {
        return Ok((
            OnlineSection::NotRun {
                reason: "the dataset is the synthetic fixture (`--synthetic`), which has no simulated \
                         partners for the robot to hug; run without `--synthetic` for the closed-loop protocol"
                    .into(),
            },
            command,
            None,
        ));
    }
    let cfg: crate::online::OnlineConfig = common.config_section("online")?;
    cfg.validate()?;
    let run = super::online::online(data, out, None, population, None, None, &cfg, common)?;
    let md = crate::online::online_markdown(&run.result, &format!("{rel_out}/"));
    Ok((
        OnlineSection::Done {
            markdown: demote_headings(&md),
        },
        command,
        Some(run.result),
    ))
}

/// The stand-alone `hugbench online` command of a stage, with `extra` arguments.
fn online_command(data: &Path, out: &Path, extra: &str, common: &Common) -> String {
    let mut command = format!(
        "hugbench online --data {} --out {} --seed {}{extra}",
        data.display(),
        out.display(),
        common.seed()
    );
    if let Some(c) = &common.config {
        command.push_str(&format!(" --config {}", c.display()));
    }
    command
}

/// The teacher's reference: the scripted operator on the model's protocol trials (no
/// population: it is the model's generalisation figure), written into `out`; returns
/// the report subsection and the stand-alone command.
fn operator_stage(
    data: &Path,
    out: &Path,
    rel_out: &str,
    model: &crate::online::OnlineResult,
    common: &Common,
) -> anyhow::Result<(String, String)> {
    let command = online_command(data, out, " --controller operator", common);
    let mut cfg: crate::online::OnlineConfig = common.config_section("online")?;
    cfg.controller = "operator".into();
    cfg.validate()?;
    let run = super::online::online(data, out, None, 0, None, None, &cfg, common)?;
    let md = crate::online::teacher_comparison_markdown(model, &run.result, rel_out);
    Ok((md, command))
}

/// online.md inside the report: its title dropped (the report has its own heading) and
/// every other heading one level down.
fn demote_headings(md: &str) -> String {
    let mut o = String::new();
    for line in md.lines() {
        if line.starts_with("# ") {
            continue;
        }
        if line.starts_with('#') {
            o.push('#');
        }
        o.push_str(line);
        o.push('\n');
    }
    o.trim_start().to_string()
}

/// Provides the dataset in `OUT/data` (or `--data`): reuse, synthesise, or generate.
fn dataset_stage(
    args: &Args,
    common: &Common,
    data_dir: &Path,
) -> anyhow::Result<(DataSource, String)> {
    let seed = common.seed();
    if let Some(d) = &args.data {
        dataset::load_manifest(d)?;
        return Ok((
            DataSource::Given,
            format!("hugbench table1 --data {}", d.display()),
        ));
    }
    if args.synthetic {
        let (n, frames) = synthetic_size(args.preset);
        let ds = offline::fixture::synthetic_dataset(seed, n, frames)?;
        let reuse = dataset::load_dataset(data_dir).is_ok_and(|old| old == ds);
        if !reuse {
            dataset::write_dataset(data_dir, &ds)?;
        }
        return Ok((
            DataSource::Synthetic,
            format!(
                "(synthetic fixture: {n} demos, {}–{} frames, seed {seed})",
                frames.0, frames.1
            ),
        ));
    }
    let mut cmd = format!(
        "hugbench generate --out {} --preset {} --seed {seed}",
        data_dir.display(),
        args.preset.as_str()
    );
    if let Some(p) = &args.partners {
        cmd.push_str(&format!(" --partners {}", p.display()));
    }
    // With a partner file, generate itself decides which demos can be reused.
    if args.partners.is_none()
        && let Ok(m) = dataset::load_manifest(data_dir)
        && m.seed == seed
        && m.preset == args.preset.as_str()
    {
        return Ok((DataSource::Reused, cmd));
    }
    let gen_args = super::generate::Args {
        out: data_dir.to_path_buf(),
        preset: args.preset,
        partners: args.partners.clone(),
        record: false,
    };
    super::generate::run(&gen_args, common)?;
    Ok((DataSource::Generated, cmd))
}

/// Runs the command.
pub fn run(args: &Args, common: &Common) -> anyhow::Result<()> {
    let out = &args.out;
    std::fs::create_dir_all(out).map_err(|e| crate::Error::io(out, "create directory", e))?;
    let seed = common.seed();
    let jobs = common.pool()?.current_num_threads();
    let data_dir = args.data.clone().unwrap_or_else(|| out.join("data"));
    let mut stages = Vec::new();

    let t = Instant::now();
    let (source, data_cmd) = dataset_stage(args, common, &data_dir)?;
    stages.push(Stage {
        name: "dataset".into(),
        command: data_cmd,
        wall_s: t.elapsed().as_secs_f64(),
    });

    let t = Instant::now();
    let mut cfg: Table1Config = super::table1::config(args.folds, common)?;
    if args.folds.is_none()
        && common
            .config_section::<toml::Table>("table1")?
            .get("folds")
            .is_none()
    {
        cfg.folds = default_folds(args.preset);
    }
    let t1_dir = out.join("table1");
    let run = super::table1::table1(&data_dir, &t1_dir, &cfg, common)?;
    stages.push(Stage {
        name: "table1".into(),
        command: format!(
            "hugbench table1 --data {} --out {} --folds {} --seed {seed}",
            data_dir.display(),
            t1_dir.display(),
            cfg.folds
        ),
        wall_s: t.elapsed().as_secs_f64(),
    });

    let t = Instant::now();
    let online_dir = out.join("online");
    let (mut online, online_cmd, online_result) = online_stage(
        &data_dir,
        &online_dir,
        "online",
        args.population,
        &source,
        common,
    )?;
    if matches!(online, OnlineSection::Done { .. }) {
        stages.push(Stage {
            name: "online".into(),
            command: online_cmd,
            wall_s: t.elapsed().as_secs_f64(),
        });
    }
    if let (Some(model), OnlineSection::Done { markdown }) = (&online_result, &mut online) {
        let t = Instant::now();
        let dir = out.join("online_operator");
        let (md, command) = operator_stage(&data_dir, &dir, "online_operator", model, common)?;
        markdown.push_str("\n\n");
        markdown.push_str(md.trim_end());
        stages.push(Stage {
            name: "online (scripted operator)".into(),
            command,
            wall_s: t.elapsed().as_secs_f64(),
        });
    }

    // Snapshot strips (paper Fig. 5) of scripted-operator episodes; skipped for the
    // synthetic fixture, which has no simulated partners.
    let snapshots_md = if args.synthetic {
        None
    } else {
        let t = Instant::now();
        let snap_dir = out.join("snapshots");
        let model = robots::RobotModel::builtin()?;
        let protocol = super::generate::protocol(args.preset, args.partners.as_deref(), common)?;
        let shots = crate::render::snapshots::write_snapshots(&model, &protocol, seed, &snap_dir)?;
        stages.push(Stage {
            name: "snapshots".into(),
            command: format!(
                "hugbench render --episode {} --out DIR (one per episode under {})",
                shots
                    .first()
                    .map_or_else(String::new, |s| s.episode.display().to_string()),
                snap_dir.display()
            ),
            wall_s: t.elapsed().as_secs_f64(),
        });
        Some(crate::render::snapshots::snapshots_markdown(&shots, out))
    };

    let mut command = format!(
        "hugbench reproduce --out {} --preset {} --seed {seed}",
        out.display(),
        args.preset.as_str()
    );
    if args.synthetic {
        command.push_str(" --synthetic");
    }
    if let Some(d) = &args.data {
        command.push_str(&format!(" --data {}", d.display()));
    }
    if let Some(p) = &args.partners {
        command.push_str(&format!(" --partners {}", p.display()));
    }
    if let Some(f) = args.folds {
        command.push_str(&format!(" --folds {f}"));
    }
    if args.population > 0 {
        command.push_str(&format!(" --population {}", args.population));
    }
    if let Some(c) = &common.config {
        command.push_str(&format!(" --config {}", c.display()));
    }
    let rel = |p: &Path| p.strip_prefix(out).unwrap_or(p).display().to_string();
    let rep = ReproduceReport {
        command,
        preset: args.preset.as_str().into(),
        seed,
        jobs,
        data_source: source,
        data_dir: rel(&data_dir),
        table1: &run.result,
        table1_md: offline::table1_markdown(&run.result),
        table1_dir: rel(&t1_dir),
        online,
        snapshots_md,
        stages,
    };
    report::write_report(out, &rep)?;
    common.say(&format!(
        "reproduce: wrote {}",
        out.join("report.md").display()
    ));
    Ok(())
}
