//! Headless rendering of recorded episodes ([`sim::record`]): orthographic top / side /
//! front views and the overhead camera's view, software-rasterised with plotters'
//! bitmap backend (no GPU). Each image shows the robot's padded links, the partner's
//! capsules, the 61 pads as the operator's force overlay ([`overlay`] documents the
//! colour map), in the camera view the pose estimator's 2D keypoints, and a caption
//! with time, phase estimate, partner phase and per-arm pad force.
//!
//! Captions use DejaVu Sans (the `dejavu` crate, embedded at build time) through
//! plotters' ab_glyph text rendering.
//!
//! API: [`Renderer`] (one frame → [`Image`]), [`default_times`], [`write_snapshots`],
//! [`render_strip`] / [`write_snapshot_strip`] (for reports), [`write_gif`].

mod caption;
pub mod gif;
pub mod image;
pub mod overlay;
pub mod scene;
pub mod snapshots;
pub mod synthetic;
pub mod view;

use std::path::{Path, PathBuf};

use nalgebra::Point3;
use plotters::prelude::*;
use sim::record::Recording;

pub use self::image::Image;
pub use self::view::{View, Viewport};
use crate::error::{Error, Result};

/// Background of the scene.
pub const BACKGROUND: [u8; 3] = [247, 247, 244];
/// Colour of the floor grid / ground line.
pub const GRID: [u8; 3] = [222, 222, 216];
/// Colour of keypoints and the skeleton drawn between them.
pub const KEYPOINT: [u8; 3] = [0, 140, 255];

/// How to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Image width (px); the height follows from the view (16–4096).
    pub width_px: u32,
    /// Draw the estimator's keypoints (camera view only).
    pub keypoints: bool,
    /// Draw the caption band below the scene.
    pub caption: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width_px: 640,
            keypoints: true,
            caption: true,
        }
    }
}

/// Renders frames of one recording from one viewpoint.
pub struct Renderer<'a> {
    rec: &'a Recording,
    view: View,
    vp: Viewport,
    opts: RenderOptions,
    caption_px: u32,
}

impl<'a> Renderer<'a> {
    /// Validates the recording and fits the viewport to the whole episode.
    pub fn new(rec: &'a Recording, view: View, opts: &RenderOptions) -> Result<Renderer<'a>> {
        rec.validate()
            .map_err(|e| Error::arg("recording", e.to_string()))?;
        if !(16..=4096).contains(&opts.width_px) {
            return Err(Error::arg(
                "width_px",
                format!("is {}, must be 16–4096", opts.width_px),
            ));
        }
        let h = view::scene_height(rec, view, opts.width_px);
        let vp = Viewport::new(rec, view, opts.width_px, h)?;
        let caption_px = if opts.caption {
            caption::height_px(opts.width_px)
        } else {
            0
        };
        Ok(Renderer {
            rec,
            view,
            vp,
            opts: opts.clone(),
            caption_px,
        })
    }

    /// Image size (px).
    pub fn size(&self) -> (u32, u32) {
        (self.vp.width, self.vp.height + self.caption_px)
    }

    /// The scene's projection (the scene occupies the top `viewport().height` rows).
    pub fn viewport(&self) -> &Viewport {
        &self.vp
    }

    /// Pixel where pad `sensor`'s sphere is centred in `frame`.
    pub fn pad_pixel(&self, frame: usize, sensor: usize) -> Option<(f64, f64)> {
        self.vp
            .project(&scene::pad_centre(self.rec, frame, sensor)?)
    }

    /// Renders frame `frame`.
    pub fn render(&self, frame: usize) -> Result<Image> {
        if frame >= self.rec.frames.len() {
            return Err(Error::arg(
                "frame",
                format!("{frame} is out of range (0–{})", self.rec.frames.len()),
            ));
        }
        let (w, h) = self.size();
        let mut img = Image::filled(w, h, BACKGROUND);
        {
            let root = BitMapBackend::with_buffer(&mut img.rgb, (w, h)).into_drawing_area();
            let (scene_area, caption_area) = root.split_vertically(self.vp.height);
            self.draw_floor(&scene_area);
            scene::draw_bodies_and_pads(&scene_area, self.rec, frame, &self.vp);
            if self.opts.keypoints && self.view == View::Camera {
                self.draw_keypoints(&scene_area, frame);
            }
            caption::draw_view_label(&scene_area, self.view, &self.vp);
            if self.opts.caption {
                caption::draw(&caption_area, self.rec, frame);
            }
            root.present()
                .map_err(|e| Error::arg("render", e.to_string()))?;
        }
        Ok(img)
    }

    fn draw_floor<DB: DrawingBackend>(&self, area: &DrawingArea<DB, plotters::coord::Shift>) {
        let col = RGBColor(GRID[0], GRID[1], GRID[2]);
        let line = |a: Point3<f64>, b: Point3<f64>| {
            // Short pieces, so that lines crossing behind the camera are still drawn where visible.
            let n = 40;
            for k in 0..n {
                let p = a + (b - a) * (k as f64 / n as f64);
                let q = a + (b - a) * ((k + 1) as f64 / n as f64);
                if let (Some(p), Some(q)) = (self.vp.project(&p), self.vp.project(&q)) {
                    let (p, q) = ((p.0 as i32, p.1 as i32), (q.0 as i32, q.1 as i32));
                    let _ = area.draw(&PathElement::new(vec![p, q], col.stroke_width(1)));
                }
            }
        };
        match self.view {
            View::Side | View::Front => {
                line(Point3::new(-6.0, -6.0, 0.0), Point3::new(6.0, 6.0, 0.0));
            }
            View::Top | View::Camera => {
                for k in -8..=8 {
                    let s = 0.5 * k as f64;
                    line(Point3::new(s, -4.0, 0.0), Point3::new(s, 4.0, 0.0));
                    line(Point3::new(-4.0, s, 0.0), Point3::new(4.0, s, 0.0));
                }
            }
        }
    }

    fn draw_keypoints<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, plotters::coord::Shift>,
        frame: usize,
    ) {
        let Some(f) = self.rec.frames.get(frame) else {
            return;
        };
        let col = RGBColor(KEYPOINT[0], KEYPOINT[1], KEYPOINT[2]);
        let pt = |i: usize| {
            let k = f.keypoints.get(i).filter(|k| k[2] > 0.0)?;
            let (x, y) = self.vp.from_camera_px(k[0] as f64, k[1] as f64)?;
            Some((x.round() as i32, y.round() as i32))
        };
        // BODY_25 1–8: neck, R shoulder/elbow/wrist, L shoulder/elbow/wrist, mid-hip.
        for (a, b) in [(0, 1), (1, 2), (2, 3), (0, 4), (4, 5), (5, 6), (0, 7)] {
            if let (Some(p), Some(q)) = (pt(a), pt(b)) {
                let _ = area.draw(&PathElement::new(vec![p, q], col.stroke_width(2)));
            }
        }
        for i in 0..f.keypoints.len() {
            if let Some(p) = pt(i) {
                let _ = area.draw(&Circle::new(p, 5, WHITE.filled()));
                let _ = area.draw(&Circle::new(p, 4, col.filled()));
            }
        }
    }
}

/// Five snapshot times evenly spaced over the episode: the centres of five equal
/// intervals (as the five stages of the paper's Fig. 5).
pub fn default_times(rec: &Recording) -> Vec<f64> {
    let (t0, t1) = rec.time_span_s();
    (0..5)
        .map(|k| t0 + (t1 - t0) * (k as f64 + 0.5) / 5.0)
        .collect()
}

/// Frame indices of `times`; a time more than one frame period outside the episode is
/// an error naming it.
pub fn frames_at(rec: &Recording, times: &[f64]) -> Result<Vec<usize>> {
    let (t0, t1) = rec.time_span_s();
    let slack = 1.0 / rec.header.sample_hz as f64;
    times
        .iter()
        .map(|&t| {
            if !t.is_finite() || t < t0 - slack || t > t1 + slack {
                return Err(Error::arg(
                    "times",
                    format!("{t} s is outside the episode ({t0:.3}–{t1:.3} s)"),
                ));
            }
            rec.frame_at(t)
                .ok_or_else(|| Error::arg("recording", "has no frames"))
        })
        .collect()
}

/// Writes one PNG per time to `out_dir` as `{view}_{t:.2}s.png`; returns the paths.
pub fn write_snapshots(
    rec: &Recording,
    view: View,
    times: &[f64],
    out_dir: &Path,
    opts: &RenderOptions,
) -> Result<Vec<PathBuf>> {
    let r = Renderer::new(rec, view, opts)?;
    let mut out = Vec::new();
    for &i in &frames_at(rec, times)? {
        let path = out_dir.join(format!("{}_{:.2}s.png", view.as_str(), rec.frames[i].t_s));
        r.render(i)?.write_png(&path)?;
        out.push(path);
    }
    Ok(out)
}

/// Gap between tiles of a strip (px).
const STRIP_GAP_PX: u32 = 4;

/// The snapshots at `times` side by side (left to right), separated by white gaps.
pub fn render_strip(
    rec: &Recording,
    times: &[f64],
    view: View,
    opts: &RenderOptions,
) -> Result<Image> {
    let r = Renderer::new(rec, view, opts)?;
    let frames = frames_at(rec, times)?;
    if frames.is_empty() {
        return Err(Error::arg("times", "no snapshot time given"));
    }
    let (w, h) = r.size();
    let n = frames.len() as u32;
    let mut strip = Image::filled(n * w + (n - 1) * STRIP_GAP_PX, h, [255, 255, 255]);
    for (k, &i) in frames.iter().enumerate() {
        strip.blit(&r.render(i)?, k as u32 * (w + STRIP_GAP_PX), 0);
    }
    Ok(strip)
}

/// Tile width of [`write_snapshot_strip`] (px).
pub const STRIP_TILE_WIDTH_PX: u32 = 400;

/// Five evenly spaced snapshots ([`default_times`]) of `rec` from `view`, 400 px each,
/// in one PNG: what `hugbench reproduce` embeds in `report.md`.
pub fn write_snapshot_strip(rec: &Recording, view: View, out_png: &Path) -> Result<()> {
    let opts = RenderOptions {
        width_px: STRIP_TILE_WIDTH_PX,
        ..RenderOptions::default()
    };
    render_strip(rec, &default_times(rec), view, &opts)?.write_png(out_png)
}

/// GIF settings.
#[derive(Debug, Clone, PartialEq)]
pub struct GifOptions {
    /// Frame drawing options (default width 480 px, to keep files small).
    pub render: RenderOptions,
    /// Target frame rate (Hz): every k-th recorded frame is kept, k = round(sample rate / fps) ≥ 1.
    pub fps: f64,
}

impl Default for GifOptions {
    fn default() -> Self {
        GifOptions {
            render: RenderOptions {
                width_px: 480,
                ..RenderOptions::default()
            },
            fps: 10.0,
        }
    }
}

/// What [`write_gif`] produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GifStats {
    /// Frames in the GIF.
    pub frames: usize,
    /// Recorded frames per GIF frame.
    pub frame_skip: usize,
    /// File size (bytes).
    pub bytes: u64,
    /// Image size (px).
    pub width: u32,
    pub height: u32,
}

/// An animated GIF of the whole episode, written atomically to `out_gif`.
pub fn write_gif(
    rec: &Recording,
    view: View,
    out_gif: &Path,
    opts: &GifOptions,
) -> Result<GifStats> {
    if !(opts.fps.is_finite() && opts.fps > 0.0) {
        return Err(Error::arg("fps", format!("is {}, must be > 0", opts.fps)));
    }
    let r = Renderer::new(rec, view, &opts.render)?;
    if rec.frames.is_empty() {
        return Err(Error::arg("recording", "has no frames"));
    }
    let hz = rec.header.sample_hz as f64;
    let skip = ((hz / opts.fps).round() as usize).max(1);
    let delay_cs = (100.0 * skip as f64 / hz).round().clamp(2.0, 65535.0) as u16;
    let (w, h) = r.size();
    let mut exact = vec![
        BACKGROUND,
        GRID,
        KEYPOINT,
        [255, 255, 255],
        caption::TEXT_RGB,
        overlay::IDLE_RGB,
    ];
    for c in [
        scene::ROBOT_FILL,
        scene::ROBOT_LINE,
        scene::PARTNER_FILL,
        scene::PARTNER_LINE,
        scene::PAD_LINE,
    ] {
        exact.push([c.0, c.1, c.2]);
    }
    let mut g = gif::GifWriter::new(w, h, &exact)?;
    for i in (0..rec.frames.len()).step_by(skip) {
        g.push(&r.render(i)?, delay_cs)?;
    }
    let frames = g.frames;
    let bytes = g.finish()?;
    crate::io::write_atomic(out_gif, &bytes)?;
    Ok(GifStats {
        frames,
        frame_skip: skip,
        bytes: bytes.len() as u64,
        width: w,
        height: h,
    })
}
