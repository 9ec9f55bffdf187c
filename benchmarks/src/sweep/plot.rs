//! `OUT/plots/sweep_<metric>.{svg,png}`: each numeric result field against one swept
//! parameter, one line per combination of the other parameters.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use serde_json::Value as Json;

use super::grid::Grid;
use super::run::PointRecord;
use crate::error::{Error, Result};

/// Plots directory under the sweep output.
pub const PLOTS_DIR: &str = "plots";
/// At most this many metrics are plotted (the first ones in name order).
pub const MAX_PLOTS: usize = 32;
/// At most this many lines per plot (the first other-parameter combinations).
const MAX_LINES: usize = 12;

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// Whether an online sweep plots `metric`: the headline rates and the release delay
/// (its per-behaviour counts and interval bounds would fill [`MAX_PLOTS`] first).
fn online_plots(metric: &str) -> bool {
    matches!(
        metric,
        "overall.rate"
            | "seen.rate"
            | "novel.rate"
            | "standard.rate"
            | "edge_cases.rate"
            | "population.rate"
            | "release_delay_median_s"
    )
}

/// Writes an SVG and a PNG per numeric result field (dot-joined path); returns the paths.
/// The x axis is the first parameter with more than one value (else the first); in an
/// online sweep the first such setting axis, the replicates (`data_seed`, `seed`) being
/// lines, and only the headline rates and release delay are plotted.
pub(super) fn write_sweep_plots(
    out: &Path,
    grid: &Grid,
    points: &[PointRecord],
) -> Result<Vec<PathBuf>> {
    use crate::online::sweep::{ONLINE_SWEEP_JOB, REPLICATE_AXES};
    let online = grid.job == ONLINE_SWEEP_JOB;
    let varies = |a: &super::Axis| a.values.len() > 1;
    let x_axis = grid
        .axes
        .iter()
        .position(|a| online && varies(a) && !REPLICATE_AXES.contains(&a.name.as_str()))
        .or_else(|| grid.axes.iter().position(varies))
        .unwrap_or(0);
    let x_name = grid.axes[x_axis].name.clone();
    let mut metrics: BTreeMap<String, Vec<(usize, f64)>> = BTreeMap::new();
    for (k, p) in points.iter().enumerate() {
        let mut leaves = Vec::new();
        numeric_leaves("", &p.result, &mut leaves);
        for (name, v) in leaves {
            if !online || online_plots(&name) {
                metrics.entry(name).or_default().push((k, v));
            }
        }
    }
    crate::plots::register_fonts();
    let mut files = Vec::new();
    for (metric, values) in metrics.into_iter().take(MAX_PLOTS) {
        // Lines keyed by the other parameters, in grid order of first appearance.
        let mut lines: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        for (k, y) in values {
            let Some(point) = grid.point(points[k].index) else {
                continue;
            };
            let x = point.values[x_axis].1.as_f64();
            let key = point
                .values
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != x_axis)
                .map(|(_, (n, v))| format!("{n}={v}"))
                .collect::<Vec<_>>()
                .join(",");
            match lines.iter().position(|(l, _)| *l == key) {
                Some(i) => lines[i].1.push((x, y)),
                None if lines.len() < MAX_LINES => lines.push((key, vec![(x, y)])),
                None => {}
            }
        }
        let dir = out.join(PLOTS_DIR);
        let stem = format!("sweep_{}", file_stem(&metric));
        let svg = dir.join(format!("{stem}.svg"));
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, SIZE).into_drawing_area();
            draw(&root, &metric, &x_name, &lines).map_err(|e| Error::invalid(&svg, "plot", e))?;
        }
        crate::io::write_atomic(&svg, text.as_bytes())?;
        // The bitmap backend encodes by extension, so its temporary ends in .png too.
        let png = dir.join(format!("{stem}.png"));
        let tmp = dir.join(format!(".{stem}.tmp.{}.png", std::process::id()));
        let drawn = {
            let root = BitMapBackend::new(&tmp, SIZE).into_drawing_area();
            draw(&root, &metric, &x_name, &lines)
        };
        if let Err(e) = drawn
            .map_err(|e| Error::invalid(&png, "plot", e))
            .and_then(|()| {
                std::fs::rename(&tmp, &png).map_err(|e| Error::io(&png, "rename into place", e))
            })
        {
            let _ = std::fs::remove_file(&tmp);
            return Err(e);
        }
        files.push(svg);
        files.push(png);
    }
    Ok(files)
}

/// Plot size in pixels (PNG) / user units (SVG).
const SIZE: (u32, u32) = (900, 600);

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    metric: &str,
    x_name: &str,
    lines: &[(String, Vec<(f64, f64)>)],
) -> std::result::Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let xs = range(lines.iter().flat_map(|l| l.1.iter().map(|p| p.0)));
    let has_legend = lines.iter().any(|(l, _)| !l.is_empty());
    let mut ys = range(lines.iter().flat_map(|l| l.1.iter().map(|p| p.1)));
    if has_legend {
        // Headroom so the legend (upper right) does not hide the data.
        ys.1 += (ys.1 - ys.0) * (0.08 * lines.len() as f64).min(0.6);
    }
    let mut chart = ChartBuilder::on(root)
        .caption(format!("{metric} vs {x_name}"), ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(x_name)
        .y_desc(metric)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()
        .map_err(e)?;
    for (i, (label, pts)) in lines.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        let mut pts = pts.clone();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled())))
            .map_err(e)?;
        let series = chart
            .draw_series(LineSeries::new(pts, c.stroke_width(2)))
            .map_err(e)?;
        if !label.is_empty() {
            series.label(label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3))
            });
        }
    }
    if has_legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(e)?;
    }
    root.present().map_err(e)
}

/// Finite numeric leaves of a JSON value, named by dot-joined path (`result` at the top).
fn numeric_leaves(prefix: &str, v: &Json, out: &mut Vec<(String, f64)>) {
    match v {
        Json::Object(map) => {
            for (k, child) in map {
                let path = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                numeric_leaves(&path, child, out);
            }
        }
        Json::Number(n) => {
            if let Some(x) = n.as_f64().filter(|x| x.is_finite()) {
                let name = if prefix.is_empty() {
                    "result".to_string()
                } else {
                    prefix.to_string()
                };
                out.push((name, x));
            }
        }
        _ => {}
    }
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.06).max(1e-9 + lo.abs() * 1e-3);
    (lo - pad, hi + pad)
}

/// A file-name-safe version of a metric path.
fn file_stem(metric: &str) -> String {
    metric
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect()
}
