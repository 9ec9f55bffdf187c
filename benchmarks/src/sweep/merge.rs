//! Merging shard directories into `sweep.json` + `sweep.csv`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::grid::{Axis, Grid};
use super::run::{PointRecord, point_path};
use super::{GRID_FILE, POINTS_DIR, SWEEP_CSV, SWEEP_JSON};
use crate::error::{Error, Result};
use crate::io;

/// What [`merge`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MergeSummary {
    /// Points in the merged sweep.
    pub points: usize,
    /// Plots written (SVG + PNG per numeric result field, at most [`super::MAX_PLOTS`] fields).
    pub plots: Vec<PathBuf>,
}

/// `sweep.json`.
#[derive(Serialize)]
struct SweepFile<'a> {
    version: u32,
    job: &'a str,
    seed: u64,
    params: &'a [Axis],
    points: &'a [PointRecord],
}

/// Combines the point files of `dirs` (shard outputs of one sweep, possibly the same
/// directory) into `out/sweep.json`, `out/sweep.csv` and `out/plots/`, sorted by point index. The
/// result depends only on the points, never on how they were sharded. Errors: missing or
/// differing `grid.json`, a malformed or mismatched point file, the same point with
/// different results in two directories, or missing points (listed).
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<MergeSummary> {
    let Some(first) = dirs.first() else {
        return Err(Error::arg("merge", "no sweep directories given"));
    };
    let grid = read_grid(first)?;
    for d in &dirs[1..] {
        if read_grid(d)? != grid {
            return Err(Error::invalid(
                d.join(GRID_FILE),
                "grid",
                format!(
                    "differs from {}: not shards of one sweep",
                    first.join(GRID_FILE).display()
                ),
            ));
        }
    }
    let mut found: BTreeMap<usize, (PointRecord, PathBuf)> = BTreeMap::new();
    for d in dirs {
        for (index, path) in list_points(d)? {
            let Some(p) = grid.point(index) else {
                return Err(Error::invalid(
                    &path,
                    "index",
                    format!("{index} is outside the grid of {} points", grid.len()),
                ));
            };
            let rec: PointRecord = io::read_json(&path)?;
            if rec.index != index || rec.params != p.params() {
                return Err(Error::invalid(
                    &path,
                    "params",
                    format!("do not match grid point {index} ({})", p.label()),
                ));
            }
            if let Some((prev, prev_path)) = found.get(&index) {
                if prev.result != rec.result {
                    return Err(Error::invalid(
                        &path,
                        "result",
                        format!("differs from {} for the same point", prev_path.display()),
                    ));
                }
                continue;
            }
            found.insert(index, (rec, path));
        }
    }
    let missing: Vec<usize> = (0..grid.len()).filter(|i| !found.contains_key(i)).collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(8).map(|i| i.to_string()).collect();
        return Err(Error::arg(
            "merge",
            format!(
                "{} of {} points missing (e.g. {}); run the shards that hold them (point i is in shard i mod N)",
                missing.len(),
                grid.len(),
                shown.join(", ")
            ),
        ));
    }
    let points: Vec<PointRecord> = found.into_values().map(|(r, _)| r).collect();
    let file = SweepFile {
        version: 1,
        job: &grid.job,
        seed: grid.seed,
        params: &grid.axes,
        points: &points,
    };
    io::write_json(&out.join(SWEEP_JSON), &file)?;
    io::write_atomic(
        &out.join(SWEEP_CSV),
        super::csv::sweep_csv(&grid, &points).as_bytes(),
    )?;
    if grid.job == crate::online::sweep::ONLINE_SWEEP_JOB {
        use crate::online::sweep::{POOLED_JSON, POOLED_MD, pooled, pooled_markdown};
        let settings = pooled(&points)?;
        io::write_json(&out.join(POOLED_JSON), &settings)?;
        io::write_markdown(&out.join(POOLED_MD), &pooled_markdown(&settings))?;
    }
    let plots = super::plot::write_sweep_plots(out, &grid, &points)?;
    Ok(MergeSummary {
        points: points.len(),
        plots,
    })
}

fn read_grid(dir: &Path) -> Result<Grid> {
    let path = dir.join(GRID_FILE);
    if !path.exists() {
        return Err(Error::invalid(
            &path,
            "grid",
            "missing: not a sweep output directory",
        ));
    }
    io::read_json(&path)
}

/// `(index, path)` of every `points/<index>.json`; temporaries and other files are ignored.
fn list_points(dir: &Path) -> Result<Vec<(usize, PathBuf)>> {
    let pdir = dir.join(POINTS_DIR);
    if !pdir.exists() {
        return Ok(Vec::new());
    }
    let mut v = Vec::new();
    for entry in std::fs::read_dir(&pdir).map_err(|e| Error::io(&pdir, "list", e))? {
        let entry = entry.map_err(|e| Error::io(&pdir, "list", e))?;
        let name = entry.file_name();
        let Some(stem) = name.to_str().and_then(|n| n.strip_suffix(".json")) else {
            continue;
        };
        if stem.is_empty() || !stem.bytes().all(|b| b.is_ascii_digit()) {
            continue;
        }
        if let Ok(i) = stem.parse::<usize>() {
            // Canonical names only: "007.json" would shadow "7.json" ambiguously.
            if point_path(dir, i) == entry.path() {
                v.push((i, entry.path()));
            }
        }
    }
    Ok(v)
}
