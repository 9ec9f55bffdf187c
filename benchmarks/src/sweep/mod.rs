//! Parameter sweeps: grids of `--param NAME=v1,v2,...`, deterministic sharding,
//! resumable per-point result files, and a merge that is identical to an unsharded run.
//!
//! # Output layout
//! ```text
//! OUT/grid.json          the sweep definition (job, seed, axes); written first
//! OUT/points/<i>.json    {"index", "params", "result"} per grid point, atomic
//! OUT/sweep.json         all points in index order (written by merge)
//! OUT/sweep.csv          one row per point: index, params, flattened result fields
//! OUT/plots/sweep_<metric>.{svg,png}   each numeric result field vs the first varying parameter
//! ```
//! Point `i` (row-major over the axes in the order given, last axis fastest) belongs to
//! shard `i mod N`. Shards may write to one shared `OUT` or to separate directories;
//! `hugbench merge DIR...` combines them. An unsharded run merges itself at the end.

mod csv;
mod grid;
mod merge;
mod params;
mod plot;
mod run;

pub use grid::{Axis, Grid, MAX_POINTS, Point, Shard};
pub use merge::{MergeSummary, merge};
pub use params::{Kind, ParamSpec, Registry, Value};
pub use plot::{MAX_PLOTS, PLOTS_DIR};
pub use run::{PointRecord, RunSummary, point_path, run_sweep};

/// `OUT/grid.json`.
pub const GRID_FILE: &str = "grid.json";
/// `OUT/points/`.
pub const POINTS_DIR: &str = "points";
/// `OUT/sweep.json`.
pub const SWEEP_JSON: &str = "sweep.json";
/// `OUT/sweep.csv`.
pub const SWEEP_CSV: &str = "sweep.csv";

#[cfg(test)]
mod tests;
