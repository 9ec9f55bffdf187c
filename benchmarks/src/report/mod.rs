//! `report.md` of `hugbench reproduce`: the commands and seeds, the dataset, Table I with
//! the paper's numbers, the figures, the online section (or an honest "not run"), and
//! what differs from the paper.

use std::fmt::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::offline::Table1Result;

/// Where the reproduction's dataset came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DataSource {
    /// Generated now by `hugbench generate` (simulated partners, operator, robot).
    Generated,
    /// A complete dataset already in the output directory, reused.
    Reused,
    /// A dataset directory given with `--data`.
    Given,
    /// The synthetic hug-like fixture (`--synthetic`): NOT the simulator; pipeline check only.
    Synthetic,
}

/// The online protocol's part of the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum OnlineSection {
    /// Not run; the reason is printed in the report.
    NotRun {
        /// Why (e.g. the online protocol is not built yet).
        reason: String,
    },
    /// Run: markdown to include verbatim (tables, links to plots relative to OUT).
    Done {
        /// The section body.
        markdown: String,
    },
}

/// One stage of the run and its wall time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stage {
    /// Stage name.
    pub name: String,
    /// Command line that reproduces the stage alone.
    pub command: String,
    /// Wall time, s.
    pub wall_s: f64,
}

/// Everything `report.md` is made of.
#[derive(Debug, Clone, PartialEq)]
pub struct ReproduceReport<'a> {
    /// The command line of the whole run.
    pub command: String,
    /// Preset name.
    pub preset: String,
    /// Master seed.
    pub seed: u64,
    /// Worker threads.
    pub jobs: usize,
    /// Dataset origin.
    pub data_source: DataSource,
    /// Dataset directory relative to the report.
    pub data_dir: String,
    /// Table I result.
    pub table1: &'a Table1Result,
    /// `table1.md` (embedded).
    pub table1_md: String,
    /// Directory of the Table I outputs relative to the report (e.g. "table1").
    pub table1_dir: String,
    /// Online section.
    pub online: OnlineSection,
    /// Snapshot-strip section (markdown, paths relative to the report), if drawn.
    pub snapshots_md: Option<String>,
    /// Stages in order.
    pub stages: Vec<Stage>,
}

/// The markdown of `report.md`.
pub fn render_report(r: &ReproduceReport<'_>) -> String {
    let mut o = String::new();
    let t = r.table1;
    let _ = writeln!(o, "# hugbench reproduction report\n");
    let _ = writeln!(
        o,
        "Re-creation of Campbell & Yamane, \"Learning Whole-Body Human-Robot Haptic Interaction in Social \
         Contexts\" (ICRA 2020) in simulation. Preset `{}`, master seed {}, {} worker thread(s) (results do \
         not depend on the thread count).\n",
        r.preset, r.seed, r.jobs
    );
    let _ = writeln!(
        o,
        "Reproduce everything with:\n\n```sh\n{}\n```\n",
        r.command
    );
    let _ = writeln!(
        o,
        "## Stages\n\n| stage | command | wall time (s) |\n|---|---|---|"
    );
    for s in &r.stages {
        let _ = writeln!(o, "| {} | `{}` | {:.1} |", s.name, s.command, s.wall_s);
    }
    let _ = writeln!(o, "\n## Dataset\n");
    let source = match r.data_source {
        DataSource::Generated => {
            "generated in this run by `hugbench generate` (simulated partners, scripted operator, physics)"
        }
        DataSource::Reused => {
            "reused from a complete earlier `hugbench generate` run in the same directory"
        }
        DataSource::Given => "given with `--data`",
        DataSource::Synthetic => {
            "**the synthetic hug-like fixture (`--synthetic`), NOT the physics simulation**: seeded analytic \
             time series in the real layout, used to check the pipeline end to end. Its numbers say nothing \
             about the robot, the partners or the paper"
        }
    };
    let _ = writeln!(
        o,
        "`{}/`: {}. Manifest preset `{}`, generation seed {}; {} demonstrations stored, {} kept by the \
         significant-contact criterion and cross-validated.\n",
        r.data_dir, source, t.dataset.preset, t.dataset.seed, t.dataset.stored, t.dataset.kept
    );
    let _ = writeln!(o, "## Offline evaluation (Table I)\n");
    let _ = writeln!(
        o,
        "Files: `{d}/table1.json` (all numbers, per-demo errors, p-values), `{d}/table1.md`.\n",
        d = r.table1_dir
    );
    // Embed table1.md one heading level down.
    for line in r.table1_md.lines() {
        if line.starts_with('#') {
            let _ = writeln!(o, "#{line}");
        } else {
            let _ = writeln!(o, "{line}");
        }
    }
    let _ = writeln!(o, "\n### Figures\n");
    let d = &r.table1_dir;
    let _ = writeln!(
        o,
        "Fig. 6 analogue — predicted vs true shoulder-pitch joints and mean hand-channel force at each \
         look-ahead, held-out demo `{}` (Group + OLS); larger look-aheads respond earlier:\n\n![fig6]({d}/{}.png)\n",
        t.demo_ids
            .get(t.config.plot_demo)
            .map_or("?", String::as_str),
        crate::plots::FIG6
    );
    let _ = writeln!(
        o,
        "Fig. 7 analogue — the ensemble's phase and phase velocity (mean ± sd) over the same interaction:\n\n\
         ![fig7]({d}/{}.png)\n",
        crate::plots::FIG7
    );
    let _ = writeln!(
        o,
        "MAE against look-ahead per variant (solid: primary error, dashed: forecast error, grey: baseline):\n\n\
         ![mae]({d}/{}.png)\n\nSVG versions sit beside the PNGs.\n",
        crate::plots::MAE_LOOKAHEAD
    );
    let _ = writeln!(o, "## Online evaluation (closed loop)\n");
    match &r.online {
        OnlineSection::NotRun { reason } => {
            let _ = writeln!(o, "Not run: {reason}.\n");
        }
        OnlineSection::Done { markdown } => {
            let _ = writeln!(o, "{markdown}\n");
        }
    }
    if let Some(md) = &r.snapshots_md {
        let _ = writeln!(o, "{md}");
    }
    let _ = writeln!(o, "## How this differs from the paper\n");
    let _ = writeln!(
        o,
        "- Partners, operator and robot are simulated (rapier physics, capsule partners sampled from \
         body-size statistics, a scripted teleoperator) instead of people and a real padded robot; force \
         units are this simulator's raw sensor / operator values, so absolute MAEs are not comparable with \
         the paper's — compare the ordering of the methods and the effect of look-ahead.\n\
         - The paper's dimensions come from its own basis counts and sensor selections; ours follow from \
         `table1.config.bip` (see `table1.json`), reported per fold in `state_dim_per_fold`.\n\
         - Table entries are means over held-out demos of per-demo MAEs; significance is a two-sided \
         Mann-Whitney U test over the per-demo errors ({}), as the paper uses, although the samples are \
         paired by demo.\n\
         - The baseline row (training mean trajectory replayed at the mean training duration) is not in the \
         paper; it shows what inference adds over a fixed script.",
        t.test.rule
    );
    o
}

/// Writes `OUT/report.md` atomically.
pub fn write_report(out: &Path, r: &ReproduceReport<'_>) -> Result<()> {
    crate::io::write_markdown(&out.join("report.md"), &render_report(r))
}
