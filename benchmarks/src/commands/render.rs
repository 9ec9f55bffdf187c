//! `hugbench render --episode FILE --out DIR [--view top|side|front|camera] [--gif]
//! [--times t1,t2,..]`: PNG snapshots (default five evenly spaced), a strip of them,
//! and optionally an animated GIF of the whole episode. See [`crate::render`].

use std::path::PathBuf;

use anyhow::Context;
use sim::record::Recording;

use crate::cli::Common;
pub use crate::render::View;
use crate::render::{self, GifOptions, RenderOptions};

/// Arguments of `hugbench render`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recorded episode file (sim::record format, JSON lines)
    #[arg(long, value_name = "FILE")]
    pub episode: PathBuf,
    /// Output directory for frames
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Viewpoint
    #[arg(long, value_enum, default_value_t = View::Top)]
    pub view: View,
    /// Also assemble an animated GIF of the whole episode
    #[arg(long)]
    pub gif: bool,
    /// Snapshot times (s since the episode start) [default: five evenly spaced]
    #[arg(long, value_delimiter = ',', value_name = "T1,T2,..")]
    pub times: Option<Vec<f64>>,
    /// Snapshot width (px)
    #[arg(long, default_value_t = 640, value_name = "PX",
          value_parser = clap::builder::RangedU64ValueParser::<u32>::new().range(16..=4096))]
    pub width: u32,
    /// Do not draw the pose estimator's keypoints (camera view)
    #[arg(long)]
    pub no_keypoints: bool,
}

/// Runs the command.
pub fn run(args: &Args, common: &Common) -> anyhow::Result<()> {
    let rec = Recording::read(&args.episode)?;
    if rec.frames.is_empty() {
        anyhow::bail!("{}: the recording has no frames", args.episode.display());
    }
    let times = args
        .times
        .clone()
        .unwrap_or_else(|| render::default_times(&rec));
    let opts = RenderOptions {
        width_px: args.width,
        keypoints: !args.no_keypoints,
        ..RenderOptions::default()
    };
    let start = std::time::Instant::now();
    let pngs =
        render::write_snapshots(&rec, args.view, &times, &args.out, &opts).context("--times")?;
    let strip = args.out.join(format!("strip_{}.png", args.view.as_str()));
    render::render_strip(
        &rec,
        &times,
        args.view,
        &RenderOptions {
            width_px: 400,
            ..opts.clone()
        },
    )?
    .write_png(&strip)?;
    common.say(&format!(
        "render: {} snapshots and {} in {} ({:.2} s)",
        pngs.len(),
        strip.display(),
        args.out.display(),
        start.elapsed().as_secs_f64()
    ));
    if args.gif {
        let start = std::time::Instant::now();
        let path = args.out.join(format!("episode_{}.gif", args.view.as_str()));
        let g = GifOptions {
            render: RenderOptions {
                keypoints: opts.keypoints,
                ..GifOptions::default().render
            },
            ..GifOptions::default()
        };
        let s = render::write_gif(&rec, args.view, &path, &g)?;
        common.say(&format!(
            "render: {} ({} frames, every {} recorded, {}×{} px, {:.1} KiB, {:.2} s)",
            path.display(),
            s.frames,
            s.frame_skip,
            s.width,
            s.height,
            s.bytes as f64 / 1024.0,
            start.elapsed().as_secs_f64()
        ));
    }
    Ok(())
}
