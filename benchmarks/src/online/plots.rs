//! Online figures (plotters, PNG + SVG, fonts from `crate::plots`): Fig. 7 (phase and
//! phase velocity over a long hug, a delayed start and a no-contact hug), Fig. 8 (edge
//! cases), Fig. 9 (inferred vs realised force) and success against body size.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use sim::partner::Behaviour;

use super::OnlineRun;
use super::run::TrialRun;
use super::summary::{back_max, figure9_trial, left_inferred, pearson};
use crate::error::{Error, Result};
use crate::plots::range;

const SIZE: (u32, u32) = (1500, 1000);
const BLUE: RGBColor = RGBColor(31, 119, 180);
const GREEN_: RGBColor = RGBColor(44, 160, 44);
const RED_: RGBColor = RGBColor(214, 39, 40);
const PURPLE: RGBColor = RGBColor(148, 103, 189);
const ORANGE: RGBColor = RGBColor(255, 127, 14);

struct Line {
    label: String,
    color: RGBColor,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

struct Band {
    color: RGBColor,
    points: Vec<(f64, f64, f64)>,
}

/// A shaded time span (the paper's red / green / blue regions).
struct Span {
    color: RGBColor,
    from: f64,
    to: f64,
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_label: &str,
    lines: &[Line],
    bands: &[Band],
    spans: &[Span],
) -> std::result::Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let xs = range(lines.iter().flat_map(|l| l.points.iter().map(|p| p.0)));
    let ys = range(
        lines
            .iter()
            .flat_map(|l| l.points.iter().map(|p| p.1))
            .chain(
                bands
                    .iter()
                    .flat_map(|b| b.points.iter().flat_map(|p| [p.1, p.2])),
            ),
    );
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(60)
        .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(y_label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(e)?;
    for s in spans {
        let (a, b) = (s.from.max(xs.0), s.to.min(xs.1));
        if b > a {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(a, ys.0), (b, ys.1)],
                    s.color.mix(0.12).filled(),
                )))
                .map_err(e)?;
        }
    }
    for b in bands {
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
        let style = ShapeStyle::from(&l.color).stroke_width(2);
        let c = l.color;
        let pts: Vec<(f64, f64)> = l
            .points
            .iter()
            .copied()
            .filter(|p| p.1.is_finite())
            .collect();
        let anno = if l.dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 8, 5, style))
                .map_err(e)?
        } else {
            chart.draw_series(LineSeries::new(pts, style)).map_err(e)?
        };
        if !l.label.is_empty() {
            anno.label(l.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3))
            });
        }
    }
    if lines.iter().any(|l| !l.label.is_empty()) {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 12))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(e)?;
    }
    Ok(())
}

fn line(label: &str, color: RGBColor, t: &[f64], y: impl Iterator<Item = f64>) -> Line {
    Line {
        label: label.into(),
        color,
        dashed: false,
        points: t.iter().copied().zip(y).collect(),
    }
}

/// Paper Fig. 7 regions: before movement (red), after contact (green), withdrawing (blue).
fn spans(r: &TrialRun) -> Vec<Span> {
    let g = &r.truth;
    let end = r.signals.t_s.last().copied().unwrap_or(0.0);
    let mut v = Vec::new();
    let start = g.walk_start_s.or(g.arm_raise_start_s).unwrap_or(end);
    v.push(Span {
        color: RED_,
        from: 0.0,
        to: start,
    });
    if let Some(c) = g.contact_s.or(g.wrap_start_s) {
        v.push(Span {
            color: GREEN_,
            from: c,
            to: g.release_start_s.unwrap_or(end),
        });
    }
    if let Some(rel) = g.release_start_s {
        v.push(Span {
            color: BLUE,
            from: rel,
            to: end,
        });
    }
    v
}

fn times(r: &TrialRun) -> Vec<f64> {
    r.ticks.iter().map(|t| t.t_s).collect()
}

fn phase_panels<DB: DrawingBackend>(
    cells: &[DrawingArea<DB, Shift>],
    r: &TrialRun,
    title: &str,
) -> std::result::Result<(), String> {
    let t = times(r);
    let sp = spans(r);
    panel(
        &cells[0],
        &format!("{title}: right shoulder (image y)"),
        "pixels",
        &[line("", BLACK, &t, r.shoulder_px.iter().copied())],
        &[],
        &sp,
    )?;
    let band = |f: &dyn Fn(&bip::PhaseEstimate) -> (f64, f64), color| Band {
        color,
        points: r
            .ticks
            .iter()
            .map(|k| {
                let (m, s) = f(&k.phase);
                (k.t_s, m - 2.0 * s, m + 2.0 * s)
            })
            .collect(),
    };
    panel(
        &cells[1],
        "phase (mean ± 2 sd over the ensemble)",
        "phase",
        &[line("", PURPLE, &t, r.ticks.iter().map(|k| k.phase.phase))],
        &[band(&|p| (p.phase, p.phase_std), PURPLE)],
        &sp,
    )?;
    panel(
        &cells[2],
        "phase velocity (mean ± 2 sd), per second",
        "phase / s",
        &[line(
            "",
            ORANGE,
            &t,
            r.ticks.iter().map(|k| 30.0 * k.phase.velocity),
        )],
        &[band(
            &|p| (30.0 * p.velocity, 30.0 * p.velocity_std),
            ORANGE,
        )],
        &sp,
    )
}

fn draw_fig7<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    picks: &[(&str, &TrialRun)],
) -> std::result::Result<(), String> {
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    let cols = area.split_evenly((3, picks.len().max(1)));
    for (c, (title, r)) in picks.iter().enumerate() {
        let cells: Vec<_> = (0..3)
            .map(|row| cols[row * picks.len() + c].clone())
            .collect();
        phase_panels(&cells, r, title)?;
    }
    Ok(())
}

fn draw_fig8<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    picks: &[(&str, &TrialRun)],
) -> std::result::Result<(), String> {
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    let n = picks.len().max(1);
    let cols = area.split_evenly((3, n));
    for (c, (title, r)) in picks.iter().enumerate() {
        let t = times(r);
        let sp = spans(r);
        let s = &r.signals;
        panel(
            &cols[c],
            &format!("{title}: phase"),
            "phase",
            &[line("", PURPLE, &t, r.ticks.iter().map(|k| k.phase.phase))],
            &[],
            &sp,
        )?;
        panel(
            &cols[n + c],
            "arm raise progress and closure (measured)",
            "fraction",
            &[
                line("raise L", BLUE, &s.t_s, s.raise.iter().map(|v| v[0])),
                line("raise R", GREEN_, &s.t_s, s.raise.iter().map(|v| v[1])),
                line("closure L", PURPLE, &s.t_s, s.closure.iter().map(|v| v[0])),
                line("closure R", ORANGE, &s.t_s, s.closure.iter().map(|v| v[1])),
            ],
            &[],
            &sp,
        )?;
        panel(
            &cols[2 * n + c],
            "force asked vs arm reading",
            "raw",
            &[
                line(
                    "largest reference",
                    RED_,
                    &s.t_s,
                    s.max_reference.iter().copied(),
                ),
                line(
                    "left arm reading",
                    BLUE,
                    &s.t_s,
                    s.arm_force.iter().map(|v| v[0]),
                ),
                line(
                    "right arm reading",
                    GREEN_,
                    &s.t_s,
                    s.arm_force.iter().map(|v| v[1]),
                ),
            ],
            &[],
            &sp,
        )?;
    }
    Ok(())
}

fn draw_fig9<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    r: &TrialRun,
    back: &[usize],
    channel_pads: &[Vec<usize>],
) -> std::result::Result<(), String> {
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    let t = times(r);
    let realised: Vec<f64> = r
        .sensors
        .iter()
        .map(|raw| {
            channel_pads[..4]
                .iter()
                .map(|pads| pads.iter().map(|&p| f64::from(raw[p])).fold(0.0, f64::max))
                .sum::<f64>()
                / 4.0
        })
        .collect();
    let sp = spans(r);
    let cells = area.split_evenly((2, 1));
    let g = r.record.force_gap[0];
    panel(
        &cells[0],
        &format!(
            "trial {} ({}, {}): left arm — inferred {:.1}, realised {:.1} raw (gap {:+.1})",
            r.record.index,
            r.record.partner,
            r.record.behaviour,
            g.inferred_raw,
            g.realised_raw,
            g.gap_raw
        ),
        "mean channel force (raw)",
        &[
            line(
                "inferred (model reference)",
                RED_,
                &t,
                left_inferred(r).into_iter(),
            ),
            Line {
                label: "realised (sensors)".into(),
                color: RGBColor(90, 90, 90),
                dashed: true,
                points: t.iter().copied().zip(realised).collect(),
            },
        ],
        &[],
        &sp,
    )?;
    let backs = back_max(r, back);
    let corr = pearson(&left_inferred(r), &backs).map_or("n/a".into(), |c| format!("{c:.2}"));
    panel(
        &cells[1],
        &format!(
            "largest back reading (paper Fig. 9: a back sensor drove the arm force; here r = {corr})"
        ),
        "raw",
        &[line("back", PURPLE, &t, backs.into_iter())],
        &[],
        &sp,
    )
}

fn draw_population<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    runs: &[TrialRun],
) -> std::result::Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    area.fill(&WHITE).map_err(e)?;
    let xs = range(runs.iter().map(|r| r.record.stature_m));
    let mut chart = ChartBuilder::on(area)
        .caption(
            "success vs body size (population mode; 1 = success)",
            ("sans-serif", 20),
        )
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(xs.0..xs.1, -0.15..1.15)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("stature (m)")
        .y_desc("success")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    chart
        .draw_series(runs.iter().map(|r| {
            let y = if r.record.success { 1.0 } else { 0.0 };
            // Deterministic vertical jitter by trial index keeps points apart.
            let j = ((r.record.index * 37) % 11) as f64 / 110.0 - 0.05;
            let color = if r.record.success { GREEN_ } else { RED_ };
            Circle::new((r.record.stature_m, y + j), 5, color.filled())
        }))
        .map_err(e)?;
    // Binned rate over stature quartiles of the sample.
    let mut s: Vec<f64> = runs.iter().map(|r| r.record.stature_m).collect();
    s.sort_by(f64::total_cmp);
    if s.len() >= 4 {
        let edges: Vec<f64> = (0..=4).map(|k| s[(k * (s.len() - 1)) / 4]).collect();
        let mut pts = Vec::new();
        for k in 0..4 {
            let inb: Vec<&TrialRun> = runs
                .iter()
                .filter(|r| {
                    let x = r.record.stature_m;
                    x >= edges[k] && (x < edges[k + 1] || (k == 3 && x <= edges[k + 1]))
                })
                .collect();
            if !inb.is_empty() {
                let rate =
                    inb.iter().filter(|r| r.record.success).count() as f64 / inb.len() as f64;
                pts.push((0.5 * (edges[k] + edges[k + 1]), rate));
            }
        }
        chart
            .draw_series(LineSeries::new(pts, BLUE.stroke_width(3)))
            .map_err(e)?
            .label("success rate per stature quartile")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(3)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(e)?;
    }
    Ok(())
}

enum Fig<'a> {
    F7(Vec<(&'a str, &'a TrialRun)>),
    F8(Vec<(&'a str, &'a TrialRun)>),
    F9(&'a TrialRun, &'a [usize], &'a [Vec<usize>]),
    Pop(&'a [TrialRun]),
}

impl Fig<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        a: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        match self {
            Fig::F7(p) => draw_fig7(a, p),
            Fig::F8(p) => draw_fig8(a, p),
            Fig::F9(r, b, c) => draw_fig9(a, r, b, c),
            Fig::Pop(r) => draw_population(a, r),
        }
    }
}

fn write(out: &Path, stem: &str, fig: &Fig<'_>) -> Result<Vec<PathBuf>> {
    crate::plots::register_fonts();
    let png = out.join(format!("{stem}.png"));
    let svg = out.join(format!("{stem}.svg"));
    let err = |p: &Path, e: String| Error::invalid(p, "plot", e);
    let tmp = out.join(format!(".{stem}.tmp.png"));
    {
        let root = BitMapBackend::new(&tmp, SIZE).into_drawing_area();
        fig.draw(&root).map_err(|e| err(&png, e))?;
        root.present().map_err(|e| err(&png, e.to_string()))?;
    }
    std::fs::rename(&tmp, &png).map_err(|e| Error::io(&png, "rename to", e))?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, SIZE).into_drawing_area();
        fig.draw(&root).map_err(|e| err(&svg, e))?;
        root.present().map_err(|e| err(&svg, e.to_string()))?;
    }
    crate::io::write_atomic(&svg, text.as_bytes())?;
    Ok(vec![png, svg])
}

fn first(runs: &[TrialRun], b: Behaviour) -> Option<&TrialRun> {
    runs.iter()
        .find(|r| r.record.behaviour == b.as_str() && r.record.seen)
        .or_else(|| runs.iter().find(|r| r.record.behaviour == b.as_str()))
}

/// Writes every online figure whose trials exist into `out`.
pub fn write_online_plots(run: &OnlineRun, out: &Path) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let p = &run.protocol;
    let pick = |list: &[(&'static str, Behaviour)]| -> Vec<(&'static str, &TrialRun)> {
        list.iter()
            .filter_map(|(t, b)| first(p, *b).map(|r| (*t, r)))
            .collect()
    };
    let f7 = pick(&[
        ("long hug", Behaviour::StandardHugLong),
        ("delay before hugging", Behaviour::DelayBeforeHugging),
        ("no contact", Behaviour::HuggingWithoutContact),
    ]);
    if !f7.is_empty() {
        files.extend(write(out, "fig7_online_phase", &Fig::F7(f7))?);
    }
    let f8 = pick(&[
        ("hugging the air", Behaviour::HuggingAirWithoutMoving),
        ("delay before hugging", Behaviour::DelayBeforeHugging),
        ("no contact", Behaviour::HuggingWithoutContact),
    ]);
    if !f8.is_empty() {
        files.extend(write(out, "fig8_edge_cases", &Fig::F8(f8))?);
    }
    let robot =
        robots::RobotModel::builtin().map_err(|e| Error::arg("robot model", e.to_string()))?;
    let geo = super::criteria::Geometry::new(&robot)?;
    if let Some(i) = figure9_trial(p, geo.back_pads()) {
        let channels: Vec<Vec<usize>> = (0..8).map(|c| geo.channel_pads(c).to_vec()).collect();
        files.extend(write(
            out,
            "fig9_force_gap",
            &Fig::F9(&p[i], geo.back_pads(), &channels),
        )?);
    }
    if !run.population.is_empty() {
        files.extend(write(out, "population_size", &Fig::Pop(&run.population))?);
    }
    Ok(files)
}
