//! Hand–hand clearance: each hand is its link's padded capsule (segment + radius);
//! the clearance is the distance between the two segments minus both radii.

use nalgebra::{Isometry3, Point3, Vector3};
use robots::RobotModel;

/// A hand as a segment (endpoints in its link frame) and a radius (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandShape {
    pub link: usize,
    pub a: Point3<f64>,
    pub b: Point3<f64>,
    pub radius: f64,
}

impl HandShape {
    /// The largest capsule of `link`'s collision shapes; a zero-radius point at
    /// `fallback` (in the link frame) if the link has no capsule.
    pub fn of_link(model: &RobotModel, link: usize, fallback: Point3<f64>) -> Self {
        let mut best: Option<HandShape> = None;
        if let Some(l) = model.links().get(link) {
            for (a, b, radius) in l.collisions.iter().filter_map(|c| c.capsule_segment()) {
                let size = radius + (b - a).norm() / 2.0;
                if best.is_none_or(|h| h.radius + (h.b - h.a).norm() / 2.0 < size) {
                    best = Some(HandShape { link, a, b, radius });
                }
            }
        }
        best.unwrap_or(HandShape {
            link,
            a: fallback,
            b: fallback,
            radius: 0.0,
        })
    }
}

/// Surface clearance of two hands at the given link poses (m; negative = overlap).
pub fn clearance(h1: &HandShape, h2: &HandShape, poses: &[Isometry3<f64>]) -> f64 {
    closest(h1, h2, poses).map_or(f64::INFINITY, |c| c.clearance)
}

/// Closest points of two hands' segments (world) and their surface clearance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandGap {
    pub on_first: Point3<f64>,
    pub on_second: Point3<f64>,
    /// Segment distance minus both radii (m).
    pub clearance: f64,
}

/// Closest points and clearance of two hands at the given link poses; `None` if a
/// hand link has no pose.
pub fn closest(h1: &HandShape, h2: &HandShape, poses: &[Isometry3<f64>]) -> Option<HandGap> {
    let (p1, p2) = (poses.get(h1.link)?, poses.get(h2.link)?);
    let (c1, c2) = segment_closest(&(p1 * h1.a), &(p1 * h1.b), &(p2 * h2.a), &(p2 * h2.b));
    Some(HandGap {
        on_first: c1,
        on_second: c2,
        clearance: (c1 - c2).norm() - h1.radius - h2.radius,
    })
}

/// Shortest distance between segments p1–q1 and p2–q2.
pub fn segment_distance(
    p1: &Point3<f64>,
    q1: &Point3<f64>,
    p2: &Point3<f64>,
    q2: &Point3<f64>,
) -> f64 {
    let (c1, c2) = segment_closest(p1, q1, p2, q2);
    (c1 - c2).norm()
}

/// Closest points of segments p1–q1 and p2–q2 (Ericson, Real-Time Collision
/// Detection, §5.1.9), degenerate segments included.
pub fn segment_closest(
    p1: &Point3<f64>,
    q1: &Point3<f64>,
    p2: &Point3<f64>,
    q2: &Point3<f64>,
) -> (Point3<f64>, Point3<f64>) {
    const EPS: f64 = 1e-12;
    let d1: Vector3<f64> = q1 - p1;
    let d2: Vector3<f64> = q2 - p2;
    let r: Vector3<f64> = p1 - p2;
    let a = d1.dot(&d1);
    let e = d2.dot(&d2);
    let f = d2.dot(&r);
    let (s, t);
    if a <= EPS && e <= EPS {
        return (*p1, *p2);
    }
    if a <= EPS {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= EPS {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > EPS {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    (p1 + d1 * s, p2 + d2 * t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Brute-force oracle: minimum over a fine grid of both parameters.
    fn brute(p1: &Point3<f64>, q1: &Point3<f64>, p2: &Point3<f64>, q2: &Point3<f64>) -> f64 {
        let n = 400;
        let mut best = f64::INFINITY;
        for i in 0..=n {
            let s = i as f64 / n as f64;
            let c1 = p1 + (q1 - p1) * s;
            for j in 0..=n {
                let t = j as f64 / n as f64;
                let c2 = p2 + (q2 - p2) * t;
                best = best.min((c1 - c2).norm());
            }
        }
        best
    }

    #[test]
    fn matches_closed_forms_and_brute_force() {
        let o = Point3::origin();
        // Crossing skew segments 1 apart.
        let d = segment_distance(
            &Point3::new(-1.0, 0.0, 0.0),
            &Point3::new(1.0, 0.0, 0.0),
            &Point3::new(0.0, -1.0, 1.0),
            &Point3::new(0.0, 1.0, 1.0),
        );
        assert_relative_eq!(d, 1.0, epsilon = 1e-12);
        // Parallel, offset along the axis: endpoint to endpoint.
        let d = segment_distance(
            &o,
            &Point3::new(1.0, 0.0, 0.0),
            &Point3::new(2.0, 1.0, 0.0),
            &Point3::new(3.0, 1.0, 0.0),
        );
        assert_relative_eq!(d, 2f64.sqrt(), epsilon = 1e-12);
        // Point to segment.
        let d = segment_distance(
            &Point3::new(0.5, 2.0, 0.0),
            &Point3::new(0.5, 2.0, 0.0),
            &o,
            &Point3::new(1.0, 0.0, 0.0),
        );
        assert_relative_eq!(d, 2.0, epsilon = 1e-12);
        let cases = [
            [
                0.1, 0.2, 0.3, 0.9, -0.4, 0.2, -0.3, 0.5, 0.1, 0.4, 0.7, -0.2,
            ],
            [0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.2, 0.0, 0.5, 1.2, 1.0, 0.5],
            [0.3, -0.1, 0.0, 0.3, 0.6, 0.1, 0.9, 0.2, -0.3, 1.5, 0.2, 0.4],
        ];
        for c in cases {
            let p = |i: usize| Point3::new(c[i], c[i + 1], c[i + 2]);
            let d = segment_distance(&p(0), &p(3), &p(6), &p(9));
            let b = brute(&p(0), &p(3), &p(6), &p(9));
            assert!(d <= b + 1e-12 && b - d < 5e-3, "{d} vs brute {b}");
        }
    }
}
