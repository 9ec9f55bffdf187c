//! Viewpoints and projections: orthographic top / side / front views fitted to the
//! whole episode, and the overhead camera's pinhole projection.

use nalgebra::{Point3, Vector3};
use sim::camera::Camera;
use sim::record::{BodyShape, Recording, pose_from_f32};

use crate::error::{Error, Result};

/// Rendering viewpoint.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum View {
    /// From above, looking down −z; +x (towards the partner) to the right, +y (the
    /// robot's left) up.
    Top,
    /// From the robot's right side (camera on −y looking along +y); +x to the right,
    /// +z up.
    Side,
    /// From in front of the robot (camera on +x looking back along −x); +y (the
    /// robot's left) to the right, +z up. The partner stands between it and the robot.
    Front,
    /// Through the overhead pose camera (pinhole projection of the recorded camera).
    Camera,
}

impl View {
    /// Lower-case name, as typed and used in file names.
    pub fn as_str(self) -> &'static str {
        match self {
            View::Top => "top",
            View::Side => "side",
            View::Front => "front",
            View::Camera => "camera",
        }
    }
}

/// Margin around the fitted scene in orthographic views (px).
const MARGIN_PX: f64 = 12.0;

#[derive(Debug, Clone)]
enum Projection {
    Ortho {
        right: Vector3<f64>,
        up: Vector3<f64>,
        /// Unit vector from the scene towards the viewer.
        toward: Vector3<f64>,
        /// Pixels per metre.
        scale: f64,
        /// World point mapped to the image centre.
        centre: Point3<f64>,
    },
    Pinhole {
        camera: Camera,
        /// Output pixels per camera pixel.
        scale: f64,
        /// Camera pixel shown at the output's top-left corner.
        offset: (f64, f64),
    },
}

/// Maps world points to pixels (x right, y down) of a `width × height` scene area.
#[derive(Debug, Clone)]
pub struct Viewport {
    proj: Projection,
    /// Scene width (px).
    pub width: u32,
    /// Scene height (px).
    pub height: u32,
}

/// Scene height for a view at `width` pixels.
pub fn scene_height(rec: &Recording, view: View, width: u32) -> u32 {
    match view {
        View::Camera => {
            let c = &rec.header.camera;
            ((width as f64) * c.height_px as f64 / c.width_px.max(1) as f64)
                .round()
                .max(1.0) as u32
        }
        _ => ((width as f64) * 0.68).round().max(1.0) as u32,
    }
}

fn axes(view: View) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    match view {
        View::Top => (Vector3::x(), Vector3::y(), Vector3::z()),
        View::Side => (Vector3::x(), Vector3::z(), -Vector3::y()),
        _ => (Vector3::y(), Vector3::z(), Vector3::x()),
    }
}

/// World-space bounding spheres (centre, radius) of every body in every frame (box
/// corners as points).
fn bounding_spheres(rec: &Recording) -> Vec<(Point3<f64>, f64)> {
    let mut out = Vec::new();
    let mut push = |body: &nalgebra::Isometry3<f64>, s: &BodyShape| {
        let (origin, pts, r): (_, Vec<[f32; 3]>, f64) = match s {
            BodyShape::Capsule {
                origin,
                a,
                b,
                radius,
            } => (origin, vec![*a, *b], *radius as f64),
            BodyShape::Box {
                origin,
                half_extents,
            }
            | BodyShape::RoundBox {
                origin,
                half_extents,
                ..
            } => {
                let h = half_extents;
                let corners = (0..8)
                    .map(|k| {
                        let sg = |bit: usize| if k >> bit & 1 == 1 { 1.0 } else { -1.0 };
                        [sg(0) * h[0], sg(1) * h[1], sg(2) * h[2]]
                    })
                    .collect();
                (origin, corners, 0.0)
            }
            BodyShape::Ball { origin, radius } => (origin, vec![[0.0; 3]], *radius as f64),
        };
        let iso = body * pose_from_f32(origin);
        for p in pts {
            out.push((iso * Point3::from(p.map(|v| v as f64)), r));
        }
    };
    for f in &rec.frames {
        for (pose, link) in f.links.iter().zip(&rec.header.robot.links) {
            let iso = pose_from_f32(pose);
            for s in &link.shapes {
                push(&iso, s);
            }
        }
        for (pose, seg) in f.segments.iter().zip(&rec.header.partner.segments) {
            push(&pose_from_f32(pose), &seg.shape);
        }
    }
    out
}

impl Viewport {
    /// The viewport of `view` for a scene of `width × height` pixels. Orthographic
    /// views are fitted once to the whole episode, so the framing never jumps.
    pub fn new(rec: &Recording, view: View, width: u32, height: u32) -> Result<Viewport> {
        if width < 16 || height < 16 {
            return Err(Error::arg(
                "render size",
                format!("{width}×{height} px is too small (≥ 16×16)"),
            ));
        }
        let spheres = bounding_spheres(rec);
        if view == View::Camera {
            return Self::pinhole(rec, &spheres, width, height);
        }
        let (right, up, toward) = axes(view);
        let (mut u0, mut u1, mut v0, mut v1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (c, r) in &spheres {
            let (u, v) = (c.coords.dot(&right), c.coords.dot(&up));
            u0 = u0.min(u - r);
            u1 = u1.max(u + r);
            v0 = v0.min(v - r);
            v1 = v1.max(v + r);
        }
        if !(u0.is_finite() && v0.is_finite()) {
            (u0, u1, v0, v1) = (-1.0, 1.0, -1.0, 1.0);
        }
        let du = (u1 - u0).max(0.2);
        let dv = (v1 - v0).max(0.2);
        let scale = ((width as f64 - 2.0 * MARGIN_PX) / du)
            .min((height as f64 - 2.0 * MARGIN_PX) / dv)
            .max(1e-3);
        let centre = Point3::from(right * 0.5 * (u0 + u1) + up * 0.5 * (v0 + v1));
        Ok(Viewport {
            proj: Projection::Ortho {
                right,
                up,
                toward,
                scale,
                centre,
            },
            width,
            height,
        })
    }

    /// The camera view, cropped to the bodies' extent over the episode (same aspect,
    /// never beyond the camera image) so that the scene is not a speck in a wide frame.
    fn pinhole(
        rec: &Recording,
        spheres: &[(Point3<f64>, f64)],
        width: u32,
        height: u32,
    ) -> Result<Viewport> {
        let cfg = rec.header.camera.to_config();
        let camera =
            Camera::new(&cfg).map_err(|e| Error::arg("recording camera", e.to_string()))?;
        let (cw, ch) = (cfg.width_px as f64, cfg.height_px as f64);
        let full = Viewport {
            proj: Projection::Pinhole {
                camera: camera.clone(),
                scale: 1.0,
                offset: (0.0, 0.0),
            },
            width: cfg.width_px,
            height: cfg.height_px,
        };
        let (mut u0, mut u1) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut v0, mut v1) = (f64::INFINITY, f64::NEG_INFINITY);
        for (c, r) in spheres {
            if let Some((u, v)) = full.project(c) {
                let rp = r * full.px_per_m(c);
                (u0, u1) = (u0.min(u - rp), u1.max(u + rp));
                (v0, v1) = (v0.min(v - rp), v1.max(v + rp));
            }
        }
        let (mut cu, mut cv, mut half_w) = (0.5 * cw, 0.5 * ch, 0.5 * cw);
        if u0.is_finite() && v0.is_finite() {
            let margin = 1.15;
            half_w = (margin * 0.5 * (u1 - u0))
                .max(margin * 0.5 * (v1 - v0) * cw / ch)
                .clamp(0.05 * cw, 0.5 * cw);
            let half_h = half_w * ch / cw;
            cu = (0.5 * (u0 + u1)).clamp(half_w, cw - half_w);
            cv = (0.5 * (v0 + v1)).clamp(half_h, ch - half_h);
        }
        let scale = width as f64 / (2.0 * half_w);
        let offset = (cu - half_w, cv - half_w * ch / cw);
        Ok(Viewport {
            proj: Projection::Pinhole {
                camera,
                scale,
                offset,
            },
            width,
            height,
        })
    }

    /// Pixel of a world point; `None` when it is behind (or too close to) the camera.
    pub fn project(&self, p: &Point3<f64>) -> Option<(f64, f64)> {
        match &self.proj {
            Projection::Ortho {
                right,
                up,
                scale,
                centre,
                ..
            } => {
                let d = p - centre;
                Some((
                    0.5 * self.width as f64 + scale * d.dot(right),
                    0.5 * self.height as f64 - scale * d.dot(up),
                ))
            }
            Projection::Pinhole { camera, .. } => {
                let c = camera.to_camera(p);
                if c.z < 0.05 {
                    return None;
                }
                let k = camera.config();
                self.from_camera_px(k.fx_px * c.x / c.z + k.cx_px, k.fy_px * c.y / c.z + k.cy_px)
            }
        }
    }

    /// Pixels per metre at world point `p` (perpendicular to the line of sight).
    pub fn px_per_m(&self, p: &Point3<f64>) -> f64 {
        match &self.proj {
            Projection::Ortho { scale, .. } => *scale,
            Projection::Pinhole { camera, scale, .. } => {
                let z = camera.to_camera(p).z.max(0.05);
                scale * camera.config().fx_px / z
            }
        }
    }

    /// Nearness to the viewer (larger is nearer): the painter's sort key.
    pub fn nearness(&self, p: &Point3<f64>) -> f64 {
        match &self.proj {
            Projection::Ortho { toward, .. } => p.coords.dot(toward),
            Projection::Pinhole { camera, .. } => -camera.to_camera(p).z,
        }
    }

    /// Unit vector from `p` towards the viewer.
    pub fn toward_viewer(&self, p: &Point3<f64>) -> Vector3<f64> {
        match &self.proj {
            Projection::Ortho { toward, .. } => *toward,
            Projection::Pinhole { camera, .. } => {
                let c = Point3::from(camera.config().position_m);
                (c - p).try_normalize(1e-12).unwrap_or(Vector3::z())
            }
        }
    }

    /// The camera, for the pinhole view.
    pub fn camera(&self) -> Option<&Camera> {
        match &self.proj {
            Projection::Pinhole { camera, .. } => Some(camera),
            Projection::Ortho { .. } => None,
        }
    }

    /// Output pixel of camera pixel (u, v) (pinhole view), for keypoints.
    pub fn from_camera_px(&self, u: f64, v: f64) -> Option<(f64, f64)> {
        match &self.proj {
            Projection::Pinhole { scale, offset, .. } => {
                Some((scale * (u - offset.0), scale * (v - offset.1)))
            }
            Projection::Ortho { .. } => None,
        }
    }

    /// Zoom of the pinhole view relative to the whole camera image (1 = uncropped).
    pub fn camera_zoom(&self) -> Option<f64> {
        match &self.proj {
            Projection::Pinhole { camera, scale, .. } => {
                Some(scale * camera.config().width_px as f64 / self.width as f64)
            }
            Projection::Ortho { .. } => None,
        }
    }
}
