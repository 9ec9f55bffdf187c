//! `hugbench online --data DIR --out OUT [--partners FILE] [--variant NAME]
//! [--lookahead X] [--population N] [--model FILE] [--save-model FILE]`: the closed-loop
//! online protocol (paper §IV-C) with objective success criteria. Config file section
//! `[online]` ([`crate::online::OnlineConfig`]).

use std::path::{Path, PathBuf};

use crate::cli::Common;
use crate::online::{self, OnlineConfig, OnlineRun};

/// Arguments of `hugbench online`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Dataset directory to train on (from `hugbench generate`)
    #[arg(long, value_name = "DIR")]
    pub data: PathBuf,
    /// Output directory (online.json, online.md, plots)
    #[arg(long, value_name = "OUT")]
    pub out: PathBuf,
    /// Partner list: a `partners.toml` of `hugbench generate` (seen flags) or a
    /// `[[partner]]` list [default: DIR/partners.toml]
    #[arg(long, value_name = "FILE")]
    pub partners: Option<PathBuf>,
    /// Also test against N novel partners sampled across the anthropometric range
    #[arg(long, value_name = "N",
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100_000))]
    pub population: Option<usize>,
    /// Model variant: all, mifs, group, group_ols [default: group_ols, the paper's]
    #[arg(long, value_name = "NAME")]
    pub variant: Option<String>,
    /// Who drives the robot: bip (the model) or operator (the scripted teleoperator that
    /// made the demos: a reference run under the same criteria) [default: bip]
    #[arg(long, value_name = "NAME")]
    pub controller: Option<String>,
    /// Phase look-ahead of the references (0–1) [default: 0.05]
    #[arg(long, value_name = "X")]
    pub lookahead: Option<f64>,
    /// Use this saved model (`bip::Model::save` JSON) instead of training
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Save the trained model here
    #[arg(long, value_name = "FILE", conflicts_with = "model")]
    pub save_model: Option<PathBuf>,
    /// Also write one CSV of per-frame signals per trial into OUT/traces/
    #[arg(long)]
    pub traces: bool,
    /// Also keep each trial's episode recording in OUT/episodes/ (for `hugbench render`)
    #[arg(long)]
    pub record: bool,
    /// Run the protocol once per named perception fault (repeatable; `all` = every
    /// preset: none, dead_left_hand, dead_back, stuck_chest, stuck_left_upper_arm,
    /// occlusion_1s, occlusion_3s) into OUT/faults/NAME/, with OUT/faults.json and
    /// OUT/faults.md comparing the success rates
    #[arg(long, value_name = "NAME")]
    pub fault: Vec<String>,
    /// Run the protocol this many times over (new trial seeds, same model and
    /// partners) for tighter intervals [default: 1]
    #[arg(long, value_name = "K")]
    pub repeats: Option<usize>,
    /// Run only this trial index (repeatable; protocol trials first, then population):
    /// each is the same trial as in the full run, for debugging one with --traces or
    /// --record
    #[arg(long = "trial", value_name = "N")]
    pub trial: Vec<usize>,
}

/// The `(name, faults)` list of `--fault` (`all` expands to every preset).
pub fn fault_list(names: &[String]) -> anyhow::Result<Vec<(String, online::Faults)>> {
    let mut out: Vec<(String, online::Faults)> = Vec::new();
    for n in names {
        let expanded: Vec<&str> = if n == "all" {
            online::Faults::PRESETS.to_vec()
        } else {
            vec![n.as_str()]
        };
        for e in expanded {
            if !out.iter().any(|(k, _)| k == e) {
                out.push((e.to_string(), online::Faults::preset(e)?));
            }
        }
    }
    Ok(out)
}

/// The `[online]` config section with the command-line overrides applied.
pub fn config(args: &Args, common: &Common) -> anyhow::Result<OnlineConfig> {
    let mut cfg: OnlineConfig = common.config_section("online")?;
    // The file's section must be valid on its own; its errors name the file.
    if let Some(p) = &common.config {
        cfg.validate()
            .map_err(|e| anyhow::Error::from(e).context(p.display().to_string()))?;
    }
    if let Some(v) = &args.variant {
        cfg.variant = v.clone();
    }
    if let Some(c) = &args.controller {
        cfg.controller = c.clone();
    }
    if let Some(l) = args.lookahead {
        cfg.lookahead = l;
    }
    if args.record {
        cfg.record = true;
    }
    if let Some(k) = args.repeats {
        cfg.repeats = k;
    }
    cfg.trials.extend(&args.trial);
    cfg.trials.sort_unstable();
    cfg.trials.dedup();
    cfg.validate()?;
    Ok(cfg)
}

/// Loads the dataset and partners, runs the protocol in the `--jobs` pool and writes
/// the outputs into `out`.
#[allow(clippy::too_many_arguments)]
pub fn online(
    data_dir: &Path,
    out: &Path,
    partners: Option<&Path>,
    population: usize,
    model: Option<&Path>,
    save_model: Option<&Path>,
    cfg: &OnlineConfig,
    common: &Common,
) -> anyhow::Result<OnlineRun> {
    let ds = crate::dataset::load_dataset(data_dir)?;
    let variant = online::parse_variant(&cfg.variant)?;
    let trained = match model {
        Some(p) => Some(online::train::load(p, &ds, variant)?),
        None => None,
    };
    let trained_on: Vec<String> = match &trained {
        Some(t) => t.participants.clone(),
        None => {
            let mut v: Vec<String> = ds.kept().map(|d| d.participant.clone()).collect();
            v.sort();
            v.dedup();
            v
        }
    };
    let list = online::protocol_partners(data_dir, partners, &trained_on, cfg.novel_partners)?;
    let pool = common.pool()?;
    let bar = common.progress("online trials");
    let run = online::run_online(
        &ds,
        trained,
        list,
        population,
        cfg,
        common.seed(),
        &pool,
        &bar,
    )?;
    if let Some(w) = &run.result.model.robot_mismatch {
        eprintln!("warning: {}: {w}", data_dir.display());
    }
    if let Some(p) = save_model {
        run.trained
            .model
            .save(p)
            .map_err(|e| crate::Error::invalid(p, "model", e.to_string()))?;
    }
    online::write_outputs(&run, out)?;
    Ok(run)
}

/// `--fault`: the protocol under each fault.
fn run_faults(args: &Args, common: &Common, cfg: &OnlineConfig) -> anyhow::Result<()> {
    let list = fault_list(&args.fault)?;
    let ds = crate::dataset::load_dataset(&args.data)?;
    let variant = online::parse_variant(&cfg.variant)?;
    let trained = match &args.model {
        Some(p) => online::train::load(p, &ds, variant)?,
        None => online::train(
            &ds,
            variant,
            &cfg.bip,
            crate::offline::derive_seed(common.seed(), online::run::STREAM_TRAIN, 0),
        )?,
    };
    let partners = online::protocol_partners(
        &args.data,
        args.partners.as_deref(),
        &trained.participants,
        cfg.novel_partners,
    )?;
    let pool = common.pool()?;
    let bar = common.progress("online trials under faults");
    let rep = online::run_faults(
        &ds,
        Some(trained),
        partners,
        args.population.unwrap_or(0),
        cfg,
        &list,
        common.seed(),
        &pool,
        &bar,
        &args.out,
    )?;
    for f in &rep.faults {
        common.say(&format!(
            "fault {}: success {}/{} (seen {}/{}, novel {}/{}); largest true reading {:.0} raw; {} non-finite frames",
            f.name,
            f.overall.successes,
            f.overall.trials,
            f.seen.successes,
            f.seen.trials,
            f.novel.successes,
            f.novel.trials,
            f.max_sensor_raw,
            f.nonfinite_frames
        ));
    }
    common.say(&format!(
        "wrote {}",
        args.out.join(online::FAULTS_MD).display()
    ));
    Ok(())
}

/// Runs the command.
pub fn run(args: &Args, common: &Common) -> anyhow::Result<()> {
    let cfg = config(args, common)?;
    if !args.fault.is_empty() {
        return run_faults(args, common, &cfg);
    }
    let run = online(
        &args.data,
        &args.out,
        args.partners.as_deref(),
        args.population.unwrap_or(0),
        args.model.as_deref(),
        args.save_model.as_deref(),
        &cfg,
        common,
    )?;
    if args.traces {
        online::write_traces(&run, &args.out)?;
    }
    if cfg.record {
        online::write_recordings(&run, &args.out)?;
    }
    let s = &run.result.success_rate;
    let rate = |r: &online::Rate| format!("{}/{}", r.successes, r.trials);
    let mut line = format!(
        "online: {} success overall {} (seen {}, novel {}; paper 54/66, 19/22, 35/44)",
        if cfg.controller == "operator" {
            "scripted operator (reference)"
        } else {
            run.result.model.variant.as_str()
        },
        rate(&s.overall),
        rate(&s.seen),
        rate(&s.novel)
    );
    if let Some(p) = &run.result.population {
        line.push_str(&format!("; population {}", rate(&p.rate)));
    }
    line.push_str(&format!(
        "; {:.1} s; wrote {}",
        run.result.timings.wall_s,
        args.out.join(online::ONLINE_JSON).display()
    ));
    common.say(&line);
    Ok(())
}
