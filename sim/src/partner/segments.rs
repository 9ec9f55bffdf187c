//! Segment geometry and masses of a partner body, derived from its measurements.
//!
//! Heights are Drillis–Contini fractions of stature (as tabulated by Winter), masses
//! are Winter's fractions of body mass. Limb radii follow from segment mass and
//! length at tissue density 1050 kg/m³ (a cylinder of that mass and length).
//! Frames: partner-local, x forward, y to the partner's left, z up, origin on the
//! ground below the mid-hip.

use super::population::TORSO_CORNER_FRACTION;
use super::spec::BodySpec;

/// Winter's segment mass fractions of total body mass.
pub mod winter {
    /// One hand.
    pub const HAND: f64 = 0.006;
    /// One forearm.
    pub const FOREARM: f64 = 0.016;
    /// One upper arm.
    pub const UPPER_ARM: f64 = 0.028;
    /// Trunk (thorax, abdomen, pelvis).
    pub const TRUNK: f64 = 0.497;
    /// Head and neck.
    pub const HEAD_NECK: f64 = 0.081;
}

/// Hip (greater trochanter) height / stature.
pub const HIP_HEIGHT_FRACTION: f64 = 0.530;
/// Shoulder (acromion) height / stature.
pub const SHOULDER_HEIGHT_FRACTION: f64 = 0.818;
/// Head centre height / stature.
pub const HEAD_CENTRE_FRACTION: f64 = 0.936;
/// Head radius / stature.
pub const HEAD_RADIUS_FRACTION: f64 = 0.058;
/// OpenPose's neck keypoint sits this fraction of stature above the shoulders.
pub const NECK_ABOVE_SHOULDER_FRACTION: f64 = 0.025;
/// Soft-tissue density (kg/m³).
pub const TISSUE_DENSITY: f64 = 1050.0;

/// Side of a limb.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Side {
    Right,
    Left,
}

impl Side {
    /// +1 on the partner's left (y > 0), −1 on the right.
    pub fn y_sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// Derived geometry and masses of one body (m, kg).
#[derive(Debug, Clone, PartialEq)]
pub struct BodyGeometry {
    pub stature_m: f64,
    pub mass_kg: f64,
    /// Mid-hip height; the torso body's origin.
    pub hip_height_m: f64,
    pub shoulder_height_m: f64,
    pub neck_height_m: f64,
    pub head_centre_height_m: f64,
    pub head_radius_m: f64,
    /// Torso rounded box: half depth (x), half breadth (y), half height (z), and the
    /// corner radius (included in the half extents).
    pub torso_half_extents_m: [f64; 3],
    pub torso_corner_radius_m: f64,
    /// Height of the torso box centre.
    pub torso_centre_height_m: f64,
    /// |y| of the shoulder joint centres.
    pub shoulder_half_width_m: f64,
    pub upper_arm_length_m: f64,
    pub forearm_length_m: f64,
    pub hand_length_m: f64,
    pub upper_arm_radius_m: f64,
    pub forearm_radius_m: f64,
    pub hand_radius_m: f64,
    pub upper_arm_mass_kg: f64,
    pub forearm_mass_kg: f64,
    pub hand_mass_kg: f64,
    pub trunk_mass_kg: f64,
    pub head_mass_kg: f64,
    /// Mass not modelled as a segment (legs): carried by the driven torso body so the
    /// partner's total mass is right.
    pub legs_mass_kg: f64,
}

fn limb_radius(mass: f64, length: f64) -> f64 {
    (mass / (TISSUE_DENSITY * std::f64::consts::PI * length)).sqrt()
}

impl BodyGeometry {
    /// Geometry of a (validated) body.
    pub fn new(b: &BodySpec) -> Self {
        let h = b.stature_m;
        let m = b.weight_kg;
        let hip = HIP_HEIGHT_FRACTION * h;
        let shoulder = SHOULDER_HEIGHT_FRACTION * h;
        let upper_arm_mass = winter::UPPER_ARM * m;
        let forearm_mass = winter::FOREARM * m;
        let hand_mass = winter::HAND * m;
        let upper_arm_radius = limb_radius(upper_arm_mass, b.upper_arm_length_m);
        let forearm_radius = limb_radius(forearm_mass, b.forearm_length_m);
        let hand_radius = limb_radius(hand_mass, b.hand_length_m);
        let trunk = winter::TRUNK * m;
        let head = winter::HEAD_NECK * m;
        let arms = 2.0 * (upper_arm_mass + forearm_mass + hand_mass);
        Self {
            stature_m: h,
            mass_kg: m,
            hip_height_m: hip,
            shoulder_height_m: shoulder,
            neck_height_m: shoulder + NECK_ABOVE_SHOULDER_FRACTION * h,
            head_centre_height_m: HEAD_CENTRE_FRACTION * h,
            head_radius_m: HEAD_RADIUS_FRACTION * h,
            torso_half_extents_m: [
                0.5 * b.chest_depth_m,
                0.5 * b.chest_breadth_m,
                0.5 * (shoulder - hip),
            ],
            torso_corner_radius_m: TORSO_CORNER_FRACTION * b.chest_depth_m,
            torso_centre_height_m: 0.5 * (shoulder + hip),
            shoulder_half_width_m: (0.5 * b.biacromial_breadth_m - upper_arm_radius).max(0.08),
            upper_arm_length_m: b.upper_arm_length_m,
            forearm_length_m: b.forearm_length_m,
            hand_length_m: b.hand_length_m,
            upper_arm_radius_m: upper_arm_radius,
            forearm_radius_m: forearm_radius,
            hand_radius_m: hand_radius,
            upper_arm_mass_kg: upper_arm_mass,
            forearm_mass_kg: forearm_mass,
            hand_mass_kg: hand_mass,
            trunk_mass_kg: trunk,
            head_mass_kg: head,
            legs_mass_kg: m - trunk - head - arms,
        }
    }

    /// Distance from the mid-hip (torso body origin) to the chest front (m).
    pub fn chest_front_m(&self) -> f64 {
        self.torso_half_extents_m[0]
    }

    /// Scale of the maximal joint torques relative to a 75 kg, 1.75 m adult:
    /// muscle cross-section ∝ mass^(2/3), lever arms ∝ stature.
    pub fn strength_scale(&self) -> f64 {
        (self.mass_kg / 75.0).powf(2.0 / 3.0) * (self.stature_m / 1.75)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masses_add_up_and_radii_are_plausible() {
        let g = BodyGeometry::new(&BodySpec::default());
        let sum = g.trunk_mass_kg
            + g.head_mass_kg
            + g.legs_mass_kg
            + 2.0 * (g.upper_arm_mass_kg + g.forearm_mass_kg + g.hand_mass_kg);
        assert!((sum - g.mass_kg).abs() < 1e-9);
        // A cylinder of the computed radius has the segment's mass.
        let v = std::f64::consts::PI * g.upper_arm_radius_m.powi(2) * g.upper_arm_length_m;
        assert!((v * TISSUE_DENSITY - g.upper_arm_mass_kg).abs() < 1e-9);
        assert!((0.03..0.07).contains(&g.upper_arm_radius_m));
        assert!((0.025..0.06).contains(&g.forearm_radius_m));
        assert!(g.legs_mass_kg > 0.25 * g.mass_kg);
    }
}
