//! Onset alignment: a piecewise-linear time warp of each demonstration that puts its
//! force onset at one common phase (see [`crate::OnsetAlignment`]).
//!
//! Phase is time over the demo's length, so where a demo's squeeze starts in phase
//! depends on how long it holds: a short hug squeezes later in phase than a long one,
//! and the ensemble mean blends the two. The warp keeps every demo's length (T samples)
//! and maps the samples before the onset onto [0, phase] and the rest onto [phase, 1].

use nalgebra::DMatrix;

/// First row at which any of `cols` reaches `threshold`, if it is an interior row
/// (neither the first nor the last: a warp needs samples on both sides).
pub fn onset_row(demo: &DMatrix<f64>, cols: &[usize], threshold: f64) -> Option<usize> {
    let t = demo.nrows();
    (0..t)
        .find(|&i| cols.iter().any(|&c| demo[(i, c)] >= threshold))
        .filter(|&k| k >= 1 && k + 1 < t)
}

/// The row the onset lands on for a demo of `t` samples warped to `phase`, clamped to
/// the interior.
pub fn target_row(t: usize, phase: f64) -> usize {
    let r = (phase * (t - 1) as f64).round() as usize;
    r.clamp(1, t - 2)
}

/// `demo` resampled (linear interpolation between rows) so that source row `onset`
/// becomes row `target`; the first and last rows stay in place.
pub fn warp(demo: &DMatrix<f64>, onset: usize, target: usize) -> DMatrix<f64> {
    let t = demo.nrows();
    let last = (t - 1) as f64;
    let (k, r) = (onset as f64, target as f64);
    DMatrix::from_fn(t, demo.ncols(), |i, c| {
        let i = i as f64;
        let s = if i <= r {
            i * k / r
        } else {
            k + (i - r) * (last - k) / (last - r)
        };
        let lo = (s.floor() as usize).min(t - 1);
        let hi = (lo + 1).min(t - 1);
        let f = s - lo as f64;
        demo[(lo, c)] * (1.0 - f) + demo[(hi, c)] * f
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_onset_moves_to_the_target_row_and_the_ends_stay() {
        // A ramp column (time) and a force step at row 30 of 101.
        let d = DMatrix::from_fn(101, 2, |i, c| match c {
            0 => i as f64,
            _ => f64::from(u8::from(i >= 30)) * 10.0,
        });
        let k = onset_row(&d, &[1], 5.0).unwrap();
        assert_eq!(k, 30);
        let r = target_row(101, 0.5);
        assert_eq!(r, 50);
        let w = warp(&d, k, r);
        assert_eq!(w.nrows(), 101);
        assert_eq!(w[(0, 0)], 0.0);
        assert_eq!(w[(100, 0)], 100.0);
        assert_eq!(w[(50, 0)], 30.0);
        assert_eq!(onset_row(&w, &[1], 5.0), Some(50));
        // Monotone time: the warp never runs backwards.
        assert!((1..101).all(|i| w[(i, 0)] >= w[(i - 1, 0)]));
    }

    #[test]
    fn no_interior_onset_means_no_warp() {
        let never = DMatrix::from_element(20, 1, 0.0);
        assert_eq!(onset_row(&never, &[0], 1.0), None);
        let at_start = DMatrix::from_element(20, 1, 3.0);
        assert_eq!(onset_row(&at_start, &[0], 1.0), None);
    }
}
