//! Running the points of one shard: resume, parallel jobs, atomic per-point files.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::grid::{Grid, Point, Shard};
use super::params::Value;
use super::{GRID_FILE, POINTS_DIR};
use crate::error::{Error, Result};
use crate::io;
use crate::progress::Progress;

/// Content of `OUT/points/<index>.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointRecord {
    /// Grid index.
    pub index: usize,
    /// The point's parameters (name-sorted).
    pub params: BTreeMap<String, Value>,
    /// What the job returned.
    pub result: serde_json::Value,
}

/// What [`run_sweep`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunSummary {
    /// Points belonging to the shard.
    pub shard_points: usize,
    /// Points computed now.
    pub computed: usize,
    /// Points skipped because a valid result file already existed.
    pub reused: usize,
    /// Whether `sweep.json`/`sweep.csv` were written (unsharded runs only).
    pub merged: bool,
}

/// `OUT/points/<index>.json`.
pub fn point_path(out: &Path, index: usize) -> PathBuf {
    out.join(POINTS_DIR).join(format!("{index}.json"))
}

/// Runs the points of `shard` in `pool`, writing each result atomically as soon as it is
/// done, and skipping points whose file already exists and matches the point (resume).
/// `OUT/grid.json` pins the sweep: a directory holding a different sweep is refused.
/// An unsharded run (`Shard::ALL`) ends by merging itself into `sweep.json` + `sweep.csv`.
///
/// `job` gets the point (its parameters) and returns a JSON value; the master seed is
/// `grid.seed`. A failing job stops the sweep with an error naming the point; results
/// already written stay valid for a rerun.
pub fn run_sweep<F>(
    out: &Path,
    grid: &Grid,
    shard: Shard,
    pool: &rayon::ThreadPool,
    progress: &dyn Progress,
    job: F,
) -> Result<RunSummary>
where
    F: Fn(&Point) -> anyhow::Result<serde_json::Value> + Sync,
{
    if shard.count == 0 || shard.index >= shard.count {
        return Err(Error::arg("--shard", format!("invalid shard {shard}")));
    }
    pin_grid(out, grid)?;
    let mine: Vec<Point> = grid.shard_points(shard).collect();
    let pending: Vec<&Point> = mine
        .iter()
        .filter(|p| read_point(out, p).is_none())
        .collect();
    let reused = mine.len() - pending.len();
    progress.started(pending.len() as u64);
    let result = pool.install(|| {
        pending.par_iter().try_for_each(|p| -> Result<()> {
            let value = job(p).map_err(|e| Error::Job {
                index: p.index,
                label: p.label(),
                message: format!("{e:#}").replace('\n', " "),
            })?;
            let rec = PointRecord {
                index: p.index,
                params: p.params(),
                result: value,
            };
            io::write_json(&point_path(out, p.index), &rec)?;
            progress.advanced(1, &p.label());
            Ok(())
        })
    });
    progress.finished();
    result?;
    let merged = shard == Shard::ALL;
    if merged {
        super::merge(&[out.to_path_buf()], out)?;
    }
    Ok(RunSummary {
        shard_points: mine.len(),
        computed: pending.len(),
        reused,
        merged,
    })
}

/// Writes `OUT/grid.json`, or checks that the one present describes the same sweep.
fn pin_grid(out: &Path, grid: &Grid) -> Result<()> {
    let path = out.join(GRID_FILE);
    if path.exists() {
        let existing: Grid = io::read_json(&path)?;
        if existing != *grid {
            return Err(Error::invalid(
                &path,
                "grid",
                "this directory holds a different sweep (job, seed, parameters, or the settings or data every point shares differ); use another --out",
            ));
        }
        return Ok(());
    }
    io::write_json(&path, grid)
}

/// The stored result of `p`, if its file exists, parses, and matches the point.
pub(super) fn read_point(out: &Path, p: &Point) -> Option<PointRecord> {
    let rec: PointRecord = io::read_json(&point_path(out, p.index)).ok()?;
    (rec.index == p.index && rec.params == p.params()).then_some(rec)
}
