//! The snapshot strips of `hugbench reproduce` (paper Fig. 5): one standard hug, one
//! long hug and one edge case (hugging the air), demonstrated by the scripted operator
//! with the first training participant of the dataset's protocol and its episode settings. Each
//! episode is recorded (`OUT/<name>/episode.jsonl`, the `sim::record` format, so
//! `hugbench render --episode` can redraw it from any view or as a GIF) and drawn as a
//! side-view and a top-view strip of five evenly spaced snapshots.

use std::path::{Path, PathBuf};

use robots::RobotModel;
use sim::episode::{derive_seed, run_episode};
use sim::partner::Behaviour;
use sim::record::Recording;

use super::{View, write_snapshot_strip};
use crate::error::{Error, Result};
use crate::generate::Protocol;

/// RNG stream of the snapshot episodes (independent of the dataset's demos).
const STREAM_SNAPSHOTS: u64 = 0x534e_4150; // "SNAP"

/// The episodes drawn: directory name and behaviour.
pub const EPISODES: [(&str, Behaviour); 3] = [
    ("standard_hug", Behaviour::StandardHugShort),
    ("long_hug", Behaviour::StandardHugLong),
    (
        "edge_case_hugging_the_air",
        Behaviour::HuggingAirWithoutMoving,
    ),
];

/// One recorded and drawn episode.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Directory name under the output (`standard_hug`, …).
    pub name: String,
    /// Behaviour name as in datasets (`standard_hug_short`, …).
    pub behaviour: String,
    /// Partner spec name.
    pub partner: String,
    /// Episode seed.
    pub seed: u64,
    /// Simulated length (s).
    pub duration_s: f64,
    /// The recording.
    pub episode: PathBuf,
    /// Side-view strip (PNG).
    pub side: PathBuf,
    /// Top-view strip (PNG).
    pub top: PathBuf,
}

/// Records and draws [`EPISODES`] into `out` with the first participant and the
/// episode settings of `protocol` (the dataset's), seeded from `seed`.
pub fn write_snapshots(
    model: &RobotModel,
    protocol: &Protocol,
    seed: u64,
    out: &Path,
) -> Result<Vec<Snapshot>> {
    let participant = protocol
        .participants
        .first()
        .ok_or_else(|| Error::arg("snapshots", "the preset has no participants"))?;
    let mut cfg = protocol.episode.clone();
    cfg.record_frames = true;
    let mut shots = Vec::with_capacity(EPISODES.len());
    for (k, (name, behaviour)) in EPISODES.iter().enumerate() {
        let ep_seed = derive_seed(seed, STREAM_SNAPSHOTS + k as u64);
        let run = run_episode(model, &participant.spec, *behaviour, &cfg, ep_seed)
            .map_err(|e| Error::arg(format!("snapshots/{name}"), e.to_string()))?;
        let records = run.records.as_deref().unwrap_or_default();
        let description = format!(
            "{} by {} (scripted operator), seed {ep_seed}",
            behaviour.as_str(),
            participant.spec.name
        );
        let rec = Recording::from_episode(model, &cfg, records, description)
            .map_err(|e| Error::arg(format!("snapshots/{name}"), e.to_string()))?;
        let dir = out.join(name);
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, "create directory", e))?;
        let episode = dir.join("episode.jsonl");
        rec.write(&episode)
            .map_err(|e| Error::invalid(&episode, "recording", e.to_string()))?;
        let side = dir.join("strip_side.png");
        let top = dir.join("strip_top.png");
        write_snapshot_strip(&rec, View::Side, &side)?;
        write_snapshot_strip(&rec, View::Top, &top)?;
        shots.push(Snapshot {
            name: name.to_string(),
            behaviour: behaviour.as_str().to_string(),
            partner: participant.spec.name.clone(),
            seed: ep_seed,
            duration_s: run.summary.duration_s,
            episode,
            side,
            top,
        });
    }
    Ok(shots)
}

/// The report section: one side-view and one top-view strip per episode, with the
/// command that redraws it; paths relative to `base` (the report's directory).
pub fn snapshots_markdown(shots: &[Snapshot], base: &Path) -> String {
    use std::fmt::Write;
    let rel = |p: &Path| p.strip_prefix(base).unwrap_or(p).display().to_string();
    let mut s = String::from(
        "## Snapshots\n\nFive evenly spaced moments of three episodes demonstrated by the scripted \
         operator (paper Fig. 5). Pads are drawn as spheres whose size and colour follow their \
         force (the operator's overlay); the caption gives time, partner phase and per-arm \
         force.\n\n",
    );
    for sh in shots {
        let _ = writeln!(
            s,
            "### {} — `{}`, partner {}, {:.1} s\n\n![{} side]({})\n\n![{} top]({})\n\n\
             Redraw: `hugbench render --episode {} --out DIR --view front --gif`\n",
            sh.name,
            sh.behaviour,
            sh.partner,
            sh.duration_s,
            sh.name,
            rel(&sh.side),
            sh.name,
            rel(&sh.top),
            rel(&sh.episode),
        );
    }
    s
}
