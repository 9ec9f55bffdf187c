//! The operator's force overlay: every pad drawn as a sphere whose colour and size
//! follow its raw reading.
//!
//! Colour map (raw 8-bit counts; newtons at the default gain of 0.3 N/count):
//! - idle, raw < [`LOADED_RAW`] (3 counts ≈ 0.9 N, above the sensor noise): grey
//!   [`IDLE_RGB`], radius [`IDLE_RADIUS_M`];
//! - loaded, raw ≥ [`LOADED_RAW`]: `t = (raw − 3) / (FULL_RAW − 3)` clamped to [0, 1]
//!   with [`FULL_RAW`] = 128 counts (≈ 38 N, a firm hug on one pad); colour from
//!   yellow (255, 220, 0) at t = 0 to red (255, 0, 0) at t = 1 (green channel
//!   `220·(1 − t)`, blue 0), radius from [`LOADED_MIN_RADIUS_M`] to
//!   [`LOADED_MAX_RADIUS_M`] linearly in t.
//!
//! Loaded pads are drawn after idle ones (each set far to near), over the bodies: the
//! operator sees every reading, even on a pad hidden behind the partner.

/// Raw counts from which a pad counts as loaded.
pub const LOADED_RAW: u8 = 3;
/// Raw counts at which the colour reaches full red and the sphere its largest size.
pub const FULL_RAW: u8 = 128;
/// Colour of an idle pad.
pub const IDLE_RGB: [u8; 3] = [150, 150, 150];
/// Sphere radius of an idle pad (m).
pub const IDLE_RADIUS_M: f64 = 0.010;
/// Sphere radius of a just-loaded pad (m).
pub const LOADED_MIN_RADIUS_M: f64 = 0.016;
/// Sphere radius of a pad at or above [`FULL_RAW`] (m).
pub const LOADED_MAX_RADIUS_M: f64 = 0.040;

/// Load fraction t ∈ [0, 1] of a loaded pad; `None` when idle.
pub fn load_fraction(raw: u8) -> Option<f64> {
    if raw < LOADED_RAW {
        return None;
    }
    Some(((raw - LOADED_RAW) as f64 / (FULL_RAW - LOADED_RAW) as f64).clamp(0.0, 1.0))
}

/// Colour of a pad reading.
pub fn pad_rgb(raw: u8) -> [u8; 3] {
    match load_fraction(raw) {
        None => IDLE_RGB,
        Some(t) => [255, (220.0 * (1.0 - t)).round() as u8, 0],
    }
}

/// Sphere radius of a pad reading (m).
pub fn pad_radius_m(raw: u8) -> f64 {
    match load_fraction(raw) {
        None => IDLE_RADIUS_M,
        Some(t) => LOADED_MIN_RADIUS_M + (LOADED_MAX_RADIUS_M - LOADED_MIN_RADIUS_M) * t,
    }
}

/// Whether an RGB pixel lies in the loaded colour range (yellow … red).
pub fn is_loaded_colour(p: [u8; 3]) -> bool {
    p[0] >= 235 && p[1] <= 230 && p[2] <= 40
}

/// Whether an RGB pixel is the idle grey (within a small tolerance).
pub fn is_idle_colour(p: [u8; 3]) -> bool {
    p.iter().all(|c| c.abs_diff(IDLE_RGB[0]) <= 6)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_map_is_monotone_and_classified() {
        assert_eq!(pad_rgb(0), IDLE_RGB);
        assert_eq!(pad_rgb(LOADED_RAW - 1), IDLE_RGB);
        assert_eq!(pad_rgb(LOADED_RAW), [255, 220, 0]);
        assert_eq!(pad_rgb(FULL_RAW), [255, 0, 0]);
        assert_eq!(pad_rgb(255), [255, 0, 0]);
        let mut prev_g = 255u8;
        let mut prev_r = 0.0;
        for raw in LOADED_RAW..=255 {
            let c = pad_rgb(raw);
            assert!(is_loaded_colour(c) && !is_idle_colour(c), "{raw}: {c:?}");
            assert!(c[1] <= prev_g && pad_radius_m(raw) >= prev_r);
            prev_g = c[1];
            prev_r = pad_radius_m(raw);
        }
        for raw in 0..LOADED_RAW {
            assert!(is_idle_colour(pad_rgb(raw)) && !is_loaded_colour(pad_rgb(raw)));
            assert!(pad_radius_m(raw) < LOADED_MIN_RADIUS_M);
        }
    }
}
