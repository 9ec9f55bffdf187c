//! Damped least squares for the per-arm pad task: up to four scalar rows (one per
//! channel: the pad's normal speed as a function of the arm's joints 1–6).

use nalgebra::{Matrix4, SMatrix, Vector4, Vector6};

/// Pad-task rows of one arm: row i maps joint velocities (rad/s) to the normal speed
/// (m/s) of channel i's pad. Unused rows are zero.
pub type TaskMatrix = SMatrix<f64, 4, 6>;

/// Joint velocities dq minimising |A dq − b|² + λ² |dq|², i.e.
/// dq = Aᵀ (A Aᵀ + λ² I)⁻¹ b. Zero rows (with zero b) contribute nothing.
/// `lambda` must be > 0, which keeps the 4 × 4 system positive definite.
pub fn solve(a: &TaskMatrix, b: &Vector4<f64>, lambda: f64) -> Vector6<f64> {
    let gram: Matrix4<f64> = a * a.transpose() + Matrix4::identity() * (lambda * lambda);
    match gram.cholesky() {
        Some(chol) => a.transpose() * chol.solve(b),
        // Only reachable with non-finite inputs, which callers reject earlier.
        None => Vector6::zeros(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn small_damping_solves_a_full_rank_task() {
        let a = TaskMatrix::from_row_slice(&[
            0.3, 0.1, 0.0, -0.2, 0.05, 0.0, //
            0.0, 0.4, 0.2, 0.1, 0.0, 0.1, //
            0.1, 0.0, 0.3, 0.0, 0.2, -0.1, //
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ]);
        let b = Vector4::new(0.02, -0.01, 0.03, 0.0);
        let dq = solve(&a, &b, 1e-6);
        assert_relative_eq!(a * dq, b, epsilon = 1e-8);
    }

    #[test]
    fn single_row_matches_closed_form() {
        // One row a: dq = a b / (|a|² + λ²), achieved speed a·dq = b |a|²/(|a|²+λ²).
        let mut a = TaskMatrix::zeros();
        a.set_row(0, &nalgebra::RowVector6::new(0.2, 0.0, 0.1, 0.0, 0.0, 0.0));
        let b = Vector4::new(0.1, 0.0, 0.0, 0.0);
        let lambda = 0.05;
        let dq = solve(&a, &b, lambda);
        let n2 = 0.2f64 * 0.2 + 0.1 * 0.1;
        let expect = 0.1 / (n2 + lambda * lambda);
        assert_relative_eq!(dq[0], 0.2 * expect, epsilon = 1e-12);
        assert_relative_eq!(dq[2], 0.1 * expect, epsilon = 1e-12);
        assert_relative_eq!(
            (a * dq)[0],
            0.1 * n2 / (n2 + lambda * lambda),
            epsilon = 1e-12
        );
    }

    #[test]
    fn damped_step_always_reduces_the_task_residual() {
        let a = TaskMatrix::from_row_slice(&[
            0.3, 0.1, 0.0, -0.2, 0.05, 0.0, //
            0.3, 0.1, 0.0, -0.2, 0.05, 1e-4, // nearly parallel: ill-conditioned
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, //
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ]);
        let b = Vector4::new(0.05, -0.05, 0.0, 0.0);
        for lambda in [1e-3, 0.01, 0.05, 0.2] {
            let dq = solve(&a, &b, lambda);
            assert!((a * dq - b).norm() < b.norm());
            // Damping bounds the joint speed: |dq| ≤ |b| / (2λ).
            assert!(dq.norm() <= b.norm() / (2.0 * lambda) + 1e-12);
        }
    }
}
