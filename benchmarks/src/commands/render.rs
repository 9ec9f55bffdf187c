//! `hugbench render --episode FILE --out DIR [--view top|side|front|camera] [--gif]`.

use std::path::PathBuf;

use crate::cli::Common;

/// Arguments of `hugbench render`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recorded episode file
    #[arg(long, value_name = "FILE")]
    pub episode: PathBuf,
    /// Output directory for frames
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Viewpoint
    #[arg(long, value_enum, default_value_t = View::Top)]
    pub view: View,
    /// Also assemble an animated GIF
    #[arg(long)]
    pub gif: bool,
}

/// Rendering viewpoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum View {
    /// From above (z down).
    Top,
    /// From the robot's left (−y).
    Side,
    /// From in front of the robot (+x, looking back at it).
    Front,
    /// Through the overhead pose camera.
    Camera,
}

/// Runs the command.
pub fn run(_args: &Args, _common: &Common) -> anyhow::Result<()> {
    Err(super::not_built(
        "episode rendering is not implemented in this build",
    ))
}
