//! `hugbench generate --out DIR [--preset quick|paper] [--seed N] [--partners FILE] [--jobs N]
//! [--record]`.
//!
//! Optional `--config` tables: `[episode]` (`sim::episode::EpisodeConfig`) and
//! `[keep]` (`generate::KeepCriterion`).

use std::path::PathBuf;

use anyhow::Context;
use robots::RobotModel;

use super::Preset;
use crate::cli::Common;
use crate::generate::{GenerateOptions, KeepCriterion, Protocol, generate_with};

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
    /// Also keep each demo's episode recording, `DIR/demos/<id>/episode.jsonl` (for
    /// `hugbench render --episode`)
    #[arg(long)]
    pub record: bool,
}

/// CPU time of this process so far (s): Linux `/proc/self/stat` user + system ticks at
/// the usual 100 per second; `None` elsewhere. Timing only, never written to the data.
fn process_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14, 15.
    let rest = &text[text.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// The generation protocol of `preset` with the `--seed`, the partner file (if any)
/// and the `[episode]` config section applied.
pub fn protocol(
    preset: Preset,
    partners: Option<&std::path::Path>,
    common: &Common,
) -> anyhow::Result<Protocol> {
    protocol_with_seed(preset, partners, common.seed(), common)
}

/// [`protocol`] with master seed `seed` instead of `--seed`.
pub fn protocol_with_seed(
    preset: Preset,
    partners: Option<&std::path::Path>,
    seed: u64,
    common: &Common,
) -> anyhow::Result<Protocol> {
    let partners = match partners {
        Some(p) => Some(sim::partner::read_partners(p)?),
        None => None,
    };
    let mut protocol = Protocol::preset(preset, seed, partners)?;
    if common.config.is_some() {
        let table = common.config_table()?;
        if table.contains_key("episode") {
            protocol.episode = common.config_section("episode")?;
            protocol.validate()?;
        }
    }
    Ok(protocol)
}

/// Runs the command.
pub fn run(args: &Args, common: &Common) -> anyhow::Result<()> {
    let model = RobotModel::builtin().context("built-in robot model")?;
    let protocol = protocol(args.preset, args.partners.as_deref(), common)?;
    let keep: KeepCriterion = common.config_section("keep")?;
    let pool = common.pool()?;
    let bar = common.progress("generate");
    let opts = GenerateOptions {
        record: args.record,
    };
    let cpu0 = process_cpu_s();
    let r = generate_with(&args.out, &model, &protocol, &keep, opts, &pool, &bar)?;
    if let (Some(a), Some(b)) = (cpu0, process_cpu_s())
        && b > a
        && r.simulated_s > 0.0
    {
        common.say(&format!(
            "generate: {:.1} CPU s for {:.0} simulated s: {:.1}x real time per CPU second",
            b - a,
            r.simulated_s,
            r.simulated_s / (b - a)
        ));
    }
    common.say(&format!(
        "generate: {} demos ({} kept, {} dropped, {} reused), mean length {:.1} s, {:.0} s simulated in {:.1} s wall on {} threads ({:.1}x real time per thread) -> {}",
        r.demos,
        r.kept,
        r.dropped,
        r.reused,
        r.mean_length_s,
        r.simulated_s,
        r.wall_s,
        r.threads,
        r.real_time_factor_per_thread(),
        args.out.display()
    ));
    // Spatial sparsity: how many pads ever read contact, and how often.
    let touched = r
        .sensor_contact_fraction
        .iter()
        .filter(|(_, f)| *f > 0.0)
        .count();
    let mut by_frames = r.sensor_contact_frame_fraction.clone();
    by_frames.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
    let mean = by_frames.iter().map(|x| x.1).sum::<f64>() / by_frames.len().max(1) as f64;
    common.say(&format!(
        "generate: {touched} of {} sensors read contact in some kept demo; mean contact frame fraction {:.3}",
        by_frames.len(),
        mean
    ));
    let demos_frac: std::collections::BTreeMap<&str, f64> = r
        .sensor_contact_fraction
        .iter()
        .map(|(n, f)| (n.as_str(), *f))
        .collect();
    for (name, f) in by_frames.iter().filter(|x| x.1 > 0.0) {
        common.say(&format!(
            "  {name:<28} frames {f:.3}  demos {:.2}",
            demos_frac.get(name.as_str()).copied().unwrap_or(0.0)
        ));
    }
    Ok(())
}
