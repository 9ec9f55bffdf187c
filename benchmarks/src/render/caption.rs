//! Caption band (time, phase, per-arm pad force, colour key) and the view label.

use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{FontFamily, FontStyle};
use sim::record::Recording;

use super::overlay;
use super::view::{View, Viewport};

/// Caption text colour.
pub const TEXT_RGB: [u8; 3] = [30, 30, 30];
/// Font family name under which DejaVu Sans is registered with plotters.
const FONT: &str = "hugbench-sans";

fn ensure_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // A failure only loses text; the scene is still drawn.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
}

fn font_px(width: u32) -> f64 {
    (width as f64 / 640.0 * 15.0).clamp(9.0, 30.0)
}

/// Height of the caption band for an image `width` pixels wide.
pub fn height_px(width: u32) -> u32 {
    (3.0 * font_px(width)).round() as u32
}

fn style(px: f64) -> TextStyle<'static> {
    ensure_font();
    static COLOUR: RGBColor = RGBColor(TEXT_RGB[0], TEXT_RGB[1], TEXT_RGB[2]);
    TextStyle::from((FontFamily::Name(FONT), px)).color(&COLOUR)
}

/// Per-arm pad force (N): sum of each arm's pad readings × gain, (left, right).
pub fn arm_forces_n(rec: &Recording, frame: usize) -> (f64, f64) {
    let Some(f) = rec.frames.get(frame) else {
        return (0.0, 0.0);
    };
    let g = rec.header.gain_n_per_count as f64;
    let (mut l, mut r) = (0.0, 0.0);
    for (pad, raw) in rec.header.robot.sensors.iter().zip(&f.sensors_raw) {
        match pad.is_left_arm() {
            Some(true) => l += *raw as f64 * g,
            Some(false) => r += *raw as f64 * g,
            None => {}
        }
    }
    (l, r)
}

/// The caption of `frame`: two lines and a colour key.
pub fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, rec: &Recording, frame: usize) {
    let Some(f) = rec.frames.get(frame) else {
        return;
    };
    let _ = area.fill(&WHITE);
    let (w, _) = area.dim_in_pixel();
    let px = font_px(w);
    let s = style(px);
    let phase = match f.phase_estimate {
        Some(p) => format!("phase {p:.2}"),
        None => "phase -".to_string(),
    };
    let partner = f
        .partner_phase
        .map(|p| p.as_str().replace('_', " "))
        .unwrap_or_else(|| "-".into());
    let (l, r) = arm_forces_n(rec, frame);
    let pad = (0.4 * px) as i32;
    let line1 = format!("t {:.2} s   {phase}   partner: {partner}", f.t_s);
    let line2 = format!("arm force  L {l:.1} N   R {r:.1} N");
    let _ = area.draw(&Text::new(line1, (pad, (0.3 * px) as i32), s.clone()));
    let _ = area.draw(&Text::new(line2, (pad, (1.6 * px) as i32), s.clone()));
    // Colour key of loaded pads, right-aligned on the second line: "1 [bar] 38 N/pad".
    let g = rec.header.gain_n_per_count as f64;
    let lo = format!("{:.0}", overlay::LOADED_RAW as f64 * g);
    let hi = format!("{:.0} N/pad", overlay::FULL_RAW as f64 * g);
    let width_of = |t: &str| {
        area.estimate_text_size(t, &s)
            .map(|(w, _)| w as i32)
            .unwrap_or(0)
    };
    let y_text = (1.6 * px) as i32;
    let x_hi = w as i32 - pad - width_of(&hi);
    let bar_w = (5.0 * px) as i32;
    let x1 = x_hi - (0.4 * px) as i32;
    let x0 = x1 - bar_w;
    let (y0, y1) = ((1.75 * px) as i32, (2.45 * px) as i32);
    for x in x0..x1 {
        let t = (x - x0) as f64 / (bar_w - 1).max(1) as f64;
        let raw = overlay::LOADED_RAW as f64 + t * (overlay::FULL_RAW - overlay::LOADED_RAW) as f64;
        let [cr, cg, cb] = overlay::pad_rgb(raw.round() as u8);
        let _ = area.draw(&PathElement::new(
            vec![(x, y0), (x, y1)],
            RGBColor(cr, cg, cb).stroke_width(1),
        ));
    }
    let x_lo = x0 - (0.4 * px) as i32 - width_of(&lo);
    let _ = area.draw(&Text::new(lo, (x_lo, y_text), s.clone()));
    let _ = area.draw(&Text::new(hi, (x_hi, y_text), s.clone()));
}

/// The view's name (and a 0.5 m scale bar in orthographic views), top left.
pub fn draw_view_label<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    view: View,
    vp: &Viewport,
) {
    let px = font_px(vp.width);
    let s = style(0.9 * px);
    let pad = (0.5 * px) as i32;
    let label = match vp.camera_zoom() {
        Some(z) if z > 1.01 => format!("camera view (cropped, {z:.1}x)"),
        _ => format!("{} view", view.as_str()),
    };
    let _ = area.draw(&Text::new(label, (pad, pad), s.clone()));
    if view != View::Camera {
        let len = (0.5 * vp.px_per_m(&nalgebra::Point3::origin())).round() as i32;
        let y = vp.height as i32 - pad;
        let c = RGBColor(TEXT_RGB[0], TEXT_RGB[1], TEXT_RGB[2]);
        let _ = area.draw(&PathElement::new(
            vec![(pad, y), (pad + len, y)],
            c.stroke_width(2),
        ));
        let _ = area.draw(&Text::new(
            "0.5 m",
            (pad + len + 4, y - (0.9 * px) as i32 + 2),
            s,
        ));
    }
}
