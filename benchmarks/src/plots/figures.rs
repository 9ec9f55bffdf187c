//! The three Table I figures, drawn on any plotters backend.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::dataset::JOINT_DOFS;
use crate::offline::{BASELINE_NAME, METRICS, PlotTrace, Table1Result, look_ahead_key};

/// Samples per second of the dataset.
const HZ: f64 = 30.0;

const PALETTE: [RGBColor; 5] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
];

/// One line of a panel.
struct Line {
    label: String,
    color: RGBColor,
    dashed: bool,
    width: u32,
    points: Vec<(f64, f64)>,
}

/// A mean ± sd band.
struct Band {
    color: RGBColor,
    /// (x, lo, hi)
    points: Vec<(f64, f64, f64)>,
}

/// Axis range of the finite `values`, padded by 6 % ((0, 1) when there are none).
pub(crate) fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.06).max(1e-6);
    (lo - pad, hi + pad)
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[Line],
    band: Option<&Band>,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let xs = range(lines.iter().flat_map(|l| l.points.iter().map(|p| p.0)));
    let ys = range(
        lines
            .iter()
            .flat_map(|l| l.points.iter().map(|p| p.1))
            .chain(
                band.into_iter()
                    .flat_map(|b| b.points.iter().flat_map(|p| [p.1, p.2])),
            ),
    );
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 22))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(e)?;
    if let Some(b) = band {
        let mut poly: Vec<(f64, f64)> = b.points.iter().map(|p| (p.0, p.2)).collect();
        poly.extend(b.points.iter().rev().map(|p| (p.0, p.1)));
        chart
            .draw_series(std::iter::once(Polygon::new(
                poly,
                b.color.mix(0.25).filled(),
            )))
            .map_err(e)?;
    }
    for l in lines {
        let style = ShapeStyle::from(&l.color).stroke_width(l.width);
        let c = l.color;
        let anno = if l.dashed {
            chart
                .draw_series(DashedLineSeries::new(l.points.iter().copied(), 8, 5, style))
                .map_err(e)?
        } else {
            chart
                .draw_series(LineSeries::new(l.points.iter().copied(), style))
                .map_err(e)?
        };
        if !l.label.is_empty() {
            anno.label(l.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3))
            });
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(e)?;
    Ok(())
}

fn find(names: &[String], want: &[&str], fallback: usize) -> usize {
    names
        .iter()
        .position(|n| want.iter().all(|w| n.contains(w)))
        .unwrap_or(fallback)
}

/// Fig. 6 analogue: left / right shoulder-pitch joint (Panda joint 2) and the mean of the
/// two hand-channel operator forces, truth vs the references at each look-ahead, on one
/// held-out demo.
pub fn draw_fig6<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &PlotTrace,
) -> Result<(), String> {
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    let names = &p.mapping.joint_names;
    let lj = find(names, &["left", "joint2"], 1);
    let rj = find(names, &["right", "joint2"], 7);
    let ops = &p.mapping.operator_names;
    let lh = JOINT_DOFS + find(ops, &["left", "hand"], 0);
    let rh = JOINT_DOFS + find(ops, &["right", "hand"], 4);
    let t = p.truth.nrows();
    let time = |i: usize| i as f64 / HZ;
    let series = |col: &dyn Fn(&nalgebra::DMatrix<f64>, usize) -> f64| -> Vec<Line> {
        let mut v = vec![Line {
            label: "ground truth".into(),
            color: BLACK,
            dashed: false,
            width: 3,
            points: (0..t).map(|i| (time(i), col(&p.truth, i))).collect(),
        }];
        for (k, &l) in p.look_aheads.iter().enumerate() {
            v.push(Line {
                label: format!("look-ahead {}", look_ahead_key(l)),
                color: PALETTE[k % PALETTE.len()],
                dashed: false,
                width: 2,
                points: (0..t)
                    .map(|i| (time(i), col(&p.trace.predictions[k], i)))
                    .collect(),
            });
        }
        v
    };
    let panels = area.split_evenly((3, 1));
    let title = |what: &str| format!("{what} — demo {} ({})", p.demo_id, p.variant);
    panel(
        &panels[0],
        &title("left shoulder pitch"),
        "time (s)",
        "joint (rad)",
        &series(&|m, i| m[(i, lj)]),
        None,
    )?;
    panel(
        &panels[1],
        &title("right shoulder pitch"),
        "time (s)",
        "joint (rad)",
        &series(&|m, i| m[(i, rj)]),
        None,
    )?;
    panel(
        &panels[2],
        &title("mean hand-channel force"),
        "time (s)",
        "force (raw)",
        &series(&|m, i| 0.5 * (m[(i, lh)] + m[(i, rh)])),
        None,
    )?;
    Ok(())
}

/// Fig. 7 analogue: the ensemble's phase and phase velocity (mean ± sd) over the
/// interaction, with the demo's time-normalised phase for reference.
pub fn draw_fig7<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &PlotTrace,
) -> Result<(), String> {
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    let t = p.trace.phase.len();
    let time = |i: usize| i as f64 / HZ;
    let denom = (t.max(2) - 1) as f64;
    let panels = area.split_evenly((2, 1));
    let ph = &p.trace.phase;
    panel(
        &panels[0],
        &format!("phase — demo {} ({})", p.demo_id, p.variant),
        "time (s)",
        "phase",
        &[
            Line {
                label: "ensemble mean".into(),
                color: PALETTE[0],
                dashed: false,
                width: 2,
                points: (0..t).map(|i| (time(i), ph[i].phase)).collect(),
            },
            Line {
                label: "t / (T - 1)".into(),
                color: BLACK,
                dashed: true,
                width: 2,
                points: (0..t).map(|i| (time(i), i as f64 / denom)).collect(),
            },
        ],
        Some(&Band {
            color: PALETTE[0],
            points: (0..t)
                .map(|i| {
                    (
                        time(i),
                        ph[i].phase - ph[i].phase_std,
                        ph[i].phase + ph[i].phase_std,
                    )
                })
                .collect(),
        }),
    )?;
    panel(
        &panels[1],
        "phase velocity (mean ± sd of the ensemble)",
        "time (s)",
        "phase velocity (1/s)",
        &[
            Line {
                label: "ensemble mean".into(),
                color: PALETTE[2],
                dashed: false,
                width: 2,
                points: (0..t).map(|i| (time(i), ph[i].velocity * HZ)).collect(),
            },
            Line {
                label: "1 / duration".into(),
                color: BLACK,
                dashed: true,
                width: 2,
                points: (0..t).map(|i| (time(i), HZ / denom)).collect(),
            },
        ],
        Some(&Band {
            color: PALETTE[2],
            points: (0..t)
                .map(|i| {
                    (
                        time(i),
                        (ph[i].velocity - ph[i].velocity_std) * HZ,
                        (ph[i].velocity + ph[i].velocity_std) * HZ,
                    )
                })
                .collect(),
        }),
    )?;
    Ok(())
}

/// MAE against look-ahead, one panel per metric: each variant (solid: primary error,
/// dashed: forecast error) and the baseline (grey).
pub fn draw_mae_lookahead<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    r: &Table1Result,
) -> Result<(), String> {
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    let panels = area.split_evenly((3, 1));
    let las: Vec<f64> = r.config.look_aheads.clone();
    for (pi, metric) in METRICS.iter().enumerate() {
        let mut lines = Vec::new();
        let mut add = |s: &crate::offline::Scores, color: RGBColor, dashed: bool, label: String| {
            let points = las
                .iter()
                .filter_map(|&l| {
                    s.mae
                        .get(&look_ahead_key(l))
                        .and_then(|e| e.get(metric))
                        .map(|v| (l, v))
                })
                .collect();
            lines.push(Line {
                label,
                color,
                dashed,
                width: 2,
                points,
            });
        };
        for (k, v) in r.variants.iter().enumerate() {
            add(v, PALETTE[k % PALETTE.len()], false, v.name.clone());
        }
        for (k, v) in r.forecast.variants.iter().enumerate() {
            add(
                v,
                PALETTE[k % PALETTE.len()],
                true,
                format!("{} (forecast)", v.name),
            );
        }
        add(
            &r.baseline,
            RGBColor(130, 130, 130),
            false,
            BASELINE_NAME.into(),
        );
        let (title, unit) = match *metric {
            "joints" => ("joints", "MAE (rad)"),
            "left" => ("left-arm force", "MAE (raw)"),
            _ => ("right-arm force", "MAE (raw)"),
        };
        panel(
            &panels[pi],
            &format!("{title}: MAE vs look-ahead"),
            "phase look-ahead",
            unit,
            &lines,
            None,
        )?;
    }
    Ok(())
}
