//! The 3D scene of one frame as projected 2D primitives, drawn far to near
//! (painter's algorithm) into a plotters bitmap area.
//!
//! Capsules become 2D capsules (two discs and the quad between them; under the
//! pinhole each end has its own radius), boxes their visible faces shaded by a fixed
//! light, balls discs. Pads are the force overlay ([`super::overlay`]).

use nalgebra::{Isometry3, Point3, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;
use sim::record::{BodyShape, Recording, pose_from_f32};

use super::overlay;
use super::view::Viewport;

/// Fill and outline of robot links.
pub const ROBOT_FILL: RGBColor = RGBColor(178, 190, 206);
pub const ROBOT_LINE: RGBColor = RGBColor(70, 80, 96);
/// Fill and outline of partner segments.
pub const PARTNER_FILL: RGBColor = RGBColor(222, 178, 146);
pub const PARTNER_LINE: RGBColor = RGBColor(125, 88, 62);
/// Outline of pad spheres.
pub const PAD_LINE: RGBColor = RGBColor(55, 55, 55);

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
type P2 = (f64, f64);

#[derive(Debug, Clone)]
enum Prim {
    Capsule {
        a: P2,
        ra: f64,
        b: P2,
        rb: f64,
        fill: RGBColor,
        line: RGBColor,
    },
    Faces {
        faces: Vec<(Vec<P2>, RGBColor)>,
        line: RGBColor,
    },
    Disc {
        c: P2,
        r: f64,
        fill: RGBColor,
        line: RGBColor,
    },
}

#[derive(Debug, Clone)]
struct Item {
    near: f64,
    prim: Prim,
}

fn shade(c: RGBColor, k: f64) -> RGBColor {
    let f = |v: u8| (v as f64 * k).round().clamp(0.0, 255.0) as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}

fn body_items(
    vp: &Viewport,
    body: &Isometry3<f64>,
    shape: &BodyShape,
    fill: RGBColor,
    line: RGBColor,
    out: &mut Vec<Item>,
) {
    let pt = |p: &[f32; 3]| Point3::from(p.map(|v| v as f64));
    match shape {
        BodyShape::Capsule {
            origin,
            a,
            b,
            radius,
        } => {
            let iso = body * pose_from_f32(origin);
            let (wa, wb) = (iso * pt(a), iso * pt(b));
            let (Some(pa), Some(pb)) = (vp.project(&wa), vp.project(&wb)) else {
                return;
            };
            let r = *radius as f64;
            out.push(Item {
                near: vp.nearness(&nalgebra::center(&wa, &wb)),
                prim: Prim::Capsule {
                    a: pa,
                    ra: r * vp.px_per_m(&wa),
                    b: pb,
                    rb: r * vp.px_per_m(&wb),
                    fill,
                    line,
                },
            });
        }
        BodyShape::Box {
            origin,
            half_extents,
        }
        | BodyShape::RoundBox {
            origin,
            half_extents,
            ..
        } => {
            let iso = body * pose_from_f32(origin);
            let h = Vector3::from(half_extents.map(|v| v as f64));
            let centre = iso * Point3::origin();
            let mut faces = Vec::new();
            for axis in 0..3 {
                for sign in [-1.0, 1.0] {
                    let mut n = Vector3::zeros();
                    n[axis] = sign;
                    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                    let corners =
                        [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(su, sv)| {
                            let mut p = Vector3::zeros();
                            p[axis] = sign * h[axis];
                            p[u] = su * h[u];
                            p[v] = sv * h[v];
                            iso * Point3::from(p)
                        });
                    let wn = iso.rotation * n;
                    let fc = iso * Point3::from(n.component_mul(&h));
                    let toward = vp.toward_viewer(&fc);
                    if wn.dot(&toward) <= 1e-9 {
                        continue;
                    }
                    let Some(poly) = corners
                        .iter()
                        .map(|c| vp.project(c))
                        .collect::<Option<Vec<P2>>>()
                    else {
                        return;
                    };
                    // Light from the viewer, a little from above.
                    let light = (toward + Vector3::new(0.0, 0.0, 0.6)).normalize();
                    faces.push((poly, shade(fill, 0.62 + 0.38 * wn.dot(&light).max(0.0))));
                }
            }
            if !faces.is_empty() {
                out.push(Item {
                    near: vp.nearness(&centre),
                    prim: Prim::Faces { faces, line },
                });
            }
        }
        BodyShape::Ball { origin, radius } => {
            let c = body * pose_from_f32(origin) * Point3::origin();
            let Some(pc) = vp.project(&c) else { return };
            out.push(Item {
                near: vp.nearness(&c),
                prim: Prim::Disc {
                    c: pc,
                    r: *radius as f64 * vp.px_per_m(&c),
                    fill,
                    line,
                },
            });
        }
    }
}

/// World centre of pad `sensor`'s outer face in frame `frame` (`None` if out of range).
pub fn pad_centre(rec: &Recording, frame: usize, sensor: usize) -> Option<Point3<f64>> {
    let f = rec.frames.get(frame)?;
    let pad = rec.header.robot.sensors.get(sensor)?;
    let link = pose_from_f32(f.links.get(pad.link as usize)?);
    Some(link * pose_from_f32(&pad.pose) * Point3::new(0.0, 0.0, pad.half_extents[2] as f64))
}

fn ipt(p: P2) -> (i32, i32) {
    (
        p.0.round().clamp(-1e6, 1e6) as i32,
        p.1.round().clamp(-1e6, 1e6) as i32,
    )
}

fn disc(area: &Area<'_>, c: P2, r: f64, colour: RGBColor) {
    let r = r.round().clamp(1.0, 1e5) as i32;
    let _ = area.draw(&Circle::new(ipt(c), r, colour.filled()));
}

/// The quad of a 2D capsule between discs (a, ra) and (b, rb).
fn capsule_quad(a: P2, ra: f64, b: P2, rb: f64) -> Option<Vec<(i32, i32)>> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len = (dx * dx + dy * dy).sqrt();
    if len < 0.5 {
        return None;
    }
    let (nx, ny) = (-dy / len, dx / len);
    Some(vec![
        ipt((a.0 + nx * ra, a.1 + ny * ra)),
        ipt((b.0 + nx * rb, b.1 + ny * rb)),
        ipt((b.0 - nx * rb, b.1 - ny * rb)),
        ipt((a.0 - nx * ra, a.1 - ny * ra)),
    ])
}

fn draw_capsule(area: &Area<'_>, a: P2, ra: f64, b: P2, rb: f64, fill: RGBColor, line: RGBColor) {
    // Outline: the same capsule one pixel larger, underneath.
    for (col, grow) in [(line, 1.0), (fill, 0.0)] {
        disc(area, a, ra + grow, col);
        disc(area, b, rb + grow, col);
        if let Some(q) = capsule_quad(a, ra + grow, b, rb + grow) {
            let _ = area.draw(&Polygon::new(q, col.filled()));
        }
    }
}

fn draw_item(area: &Area<'_>, item: &Item) {
    match &item.prim {
        Prim::Capsule {
            a,
            ra,
            b,
            rb,
            fill,
            line,
        } => draw_capsule(area, *a, *ra, *b, *rb, *fill, *line),
        Prim::Faces { faces, line } => {
            for (poly, col) in faces {
                let pts: Vec<(i32, i32)> = poly.iter().map(|p| ipt(*p)).collect();
                let _ = area.draw(&Polygon::new(pts.clone(), col.filled()));
                let mut closed = pts;
                closed.push(closed[0]);
                let _ = area.draw(&PathElement::new(closed, line.stroke_width(1)));
            }
        }
        Prim::Disc { c, r, fill, line } => {
            disc(area, *c, r + 1.0, *line);
            disc(area, *c, *r, *fill);
        }
    }
}

/// Draws the robot, the partner and the pad overlay of `frame`.
pub fn draw_bodies_and_pads(area: &Area<'_>, rec: &Recording, frame: usize, vp: &Viewport) {
    let Some(f) = rec.frames.get(frame) else {
        return;
    };
    let mut items = Vec::new();
    for (pose, link) in f.links.iter().zip(&rec.header.robot.links) {
        let iso = pose_from_f32(pose);
        for s in &link.shapes {
            body_items(vp, &iso, s, ROBOT_FILL, ROBOT_LINE, &mut items);
        }
    }
    for (pose, seg) in f.segments.iter().zip(&rec.header.partner.segments) {
        body_items(
            vp,
            &pose_from_f32(pose),
            &seg.shape,
            PARTNER_FILL,
            PARTNER_LINE,
            &mut items,
        );
    }
    items.sort_by(|a, b| a.near.total_cmp(&b.near));
    for it in &items {
        draw_item(area, it);
    }
    let mut pads: Vec<(bool, f64, Prim)> = Vec::new();
    for (i, raw) in f.sensors_raw.iter().enumerate() {
        let Some(c) = pad_centre(rec, frame, i) else {
            continue;
        };
        let Some(pc) = vp.project(&c) else { continue };
        let [r, g, b] = overlay::pad_rgb(*raw);
        pads.push((
            overlay::load_fraction(*raw).is_some(),
            vp.nearness(&c),
            Prim::Disc {
                c: pc,
                r: overlay::pad_radius_m(*raw) * vp.px_per_m(&c),
                fill: RGBColor(r, g, b),
                line: PAD_LINE,
            },
        ));
    }
    pads.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    for (_, near, prim) in pads {
        draw_item(area, &Item { near, prim });
    }
}
