//! The Cartesian grid of a sweep, its points and deterministic shards.

use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::params::{Registry, Value};
use crate::error::{Error, Result};

/// Largest grid accepted (guards against typos like 1000 values × 1000 values).
pub const MAX_POINTS: usize = 1_000_000;

/// One swept parameter and its values, in the order given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// Parameter name.
    pub name: String,
    /// Values, in the order given on the command line.
    pub values: Vec<Value>,
}

/// A sweep definition: what is computed, with which master seed, over which axes.
/// Stored as `OUT/grid.json`; shards and resumed runs must agree on it exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// Name of the per-point job (e.g. "table1"), so different sweeps never mix.
    pub job: String,
    /// Master seed every point is run with (common random numbers across points).
    pub seed: u64,
    /// Axes; the last varies fastest.
    pub axes: Vec<Axis>,
    /// Fingerprint of what every point depends on besides its parameters (the base
    /// configuration, the datasets and through them the robot), set by the job
    /// ([`Grid::with_context`]): a rerun or shard with other settings or data is refused
    /// instead of mixing its points with these. Empty: not pinned.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub context: String,
}

/// One grid point.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Row-major index over the axes.
    pub index: usize,
    /// `(name, value)` per axis, in axis order.
    pub values: Vec<(String, Value)>,
}

impl Point {
    /// The value of parameter `name`, if swept.
    pub fn get(&self, name: &str) -> Option<Value> {
        self.values.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
    }

    /// Parameters as a name-sorted map (the form stored in point files).
    pub fn params(&self) -> BTreeMap<String, Value> {
        self.values.iter().cloned().collect()
    }

    /// `name=value,...` in axis order.
    pub fn label(&self) -> String {
        self.values
            .iter()
            .map(|(n, v)| format!("{n}={v}"))
            .collect::<Vec<_>>()
            .join(",")
    }
}

impl Grid {
    /// Builds a grid from `--param` arguments validated against `registry`.
    pub fn parse(job: &str, seed: u64, args: &[String], registry: &Registry) -> Result<Grid> {
        let axes = args
            .iter()
            .map(|a| registry.parse_axis(a))
            .collect::<Result<Vec<_>>>()?;
        Grid::new(job, seed, axes)
    }

    /// Builds a grid, checking: at least one axis, unique names, non-empty value lists,
    /// at most [`MAX_POINTS`] points.
    pub fn new(job: &str, seed: u64, axes: Vec<Axis>) -> Result<Grid> {
        if axes.is_empty() {
            return Err(Error::arg("--param", "at least one parameter is required"));
        }
        for (i, a) in axes.iter().enumerate() {
            if a.values.is_empty() {
                return Err(Error::arg(format!("--param {}", a.name), "no values"));
            }
            if axes[..i].iter().any(|b| b.name == a.name) {
                return Err(Error::arg(
                    format!("--param {}", a.name),
                    "given more than once",
                ));
            }
        }
        let mut n: usize = 1;
        for a in &axes {
            n = n
                .checked_mul(a.values.len())
                .filter(|&n| n <= MAX_POINTS)
                .ok_or_else(|| {
                    Error::arg("--param", format!("grid larger than {MAX_POINTS} points"))
                })?;
        }
        Ok(Grid {
            job: job.to_string(),
            seed,
            axes,
            context: String::new(),
        })
    }

    /// The grid pinned to `context` (see [`Grid::context`]).
    pub fn with_context(self, context: String) -> Grid {
        Grid { context, ..self }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// Whether the grid has no points (never true for a grid built by [`Grid::new`]).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Point `index` (row-major, last axis fastest), or `None` past the end.
    pub fn point(&self, index: usize) -> Option<Point> {
        if index >= self.len() {
            return None;
        }
        let mut rest = index;
        let mut values = vec![(String::new(), Value::Int(0)); self.axes.len()];
        for (k, a) in self.axes.iter().enumerate().rev() {
            let n = a.values.len();
            values[k] = (a.name.clone(), a.values[rest % n]);
            rest /= n;
        }
        Some(Point { index, values })
    }

    /// All points in index order.
    pub fn points(&self) -> impl Iterator<Item = Point> + '_ {
        (0..self.len()).filter_map(|i| self.point(i))
    }

    /// The points of `shard`, in index order.
    pub fn shard_points(&self, shard: Shard) -> impl Iterator<Item = Point> + '_ {
        self.points().filter(move |p| shard.contains(p.index))
    }
}

/// A deterministic slice of a sweep: shard `index` of `count` (0-based) holds the points
/// whose index is `index` mod `count`. Written `K/N` on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which shard, 0-based.
    pub index: usize,
    /// How many shards.
    pub count: usize,
}

impl Shard {
    /// The whole sweep (`0/1`).
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Whether point `i` belongs to this shard.
    pub fn contains(self, i: usize) -> bool {
        i % self.count == self.index
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = Error;

    /// Parses `K/N` with `0 ≤ K < N`.
    fn from_str(s: &str) -> Result<Shard> {
        let label = format!("--shard {s}");
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| Error::arg(&label, "expected K/N, e.g. 0/4"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| Error::arg(&label, "K is not a number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| Error::arg(&label, "N is not a number"))?;
        if n == 0 {
            return Err(Error::arg(&label, "N must be at least 1"));
        }
        if k >= n {
            return Err(Error::arg(
                &label,
                format!("K must be in 0..{n} (shards are 0-based)"),
            ));
        }
        Ok(Shard { index: k, count: n })
    }
}
