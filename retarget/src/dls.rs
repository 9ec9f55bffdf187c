//! Damped least squares for the per-arm task: up to five scalar rows (one per
//! channel: the pad's normal speed as a function of the arm's joints 1–6; and the
//! hand–hand separation speed).

use nalgebra::{SMatrix, SVector, Vector6};

/// Number of task rows per arm: 4 channels + hand separation.
pub const ROWS: usize = 5;
/// Task rows of one arm: row i maps joint velocities (rad/s) to a speed (m/s). Unused
/// rows are zero.
pub type TaskMatrix = SMatrix<f64, ROWS, 6>;
/// Commanded speeds of the task rows (m/s).
pub type TaskVector = SVector<f64, ROWS>;

/// Joint velocities dq minimising |A dq − b|² + λ² |dq|², i.e.
/// dq = Aᵀ (A Aᵀ + λ² I)⁻¹ b. Zero rows (with zero b) contribute nothing.
/// `lambda` must be > 0, which keeps the system positive definite.
pub fn solve(a: &TaskMatrix, b: &TaskVector, lambda: f64) -> Vector6<f64> {
    let gram = a * a.transpose() + SMatrix::<f64, ROWS, ROWS>::identity() * (lambda * lambda);
    match gram.cholesky() {
        Some(chol) => a.transpose() * chol.solve(b),
        // Only reachable with non-finite inputs, which callers reject earlier.
        None => Vector6::zeros(),
    }
}

/// Task priority: rows are solved level by level (level 0 first), each level by
/// damped least squares in what the levels before it leave free, their (damped) null
/// space: dq ← dq + N (AₗN)⁺ (bₗ − Aₗdq), then N ← N (I − (AₗN)⁺AₗN). A row can thus
/// only use joint motion that (to first order) leaves the speeds of higher-priority
/// rows unchanged. With all rows on one level this is [`solve`].
pub fn solve_prioritised(
    a: &TaskMatrix,
    b: &TaskVector,
    level: &[u8; ROWS],
    lambda: f64,
) -> Vector6<f64> {
    let mut dq = Vector6::zeros();
    let mut null = SMatrix::<f64, 6, 6>::identity();
    let top = level.iter().copied().max().unwrap_or(0);
    for l in 0..=top {
        let mut al = TaskMatrix::zeros();
        let mut bl = TaskVector::zeros();
        for i in 0..ROWS {
            if level[i] == l {
                al.set_row(i, &a.row(i));
                bl[i] = b[i];
            }
        }
        if al.iter().all(|v| *v == 0.0) {
            continue;
        }
        let aln = al * null;
        let gram =
            aln * aln.transpose() + SMatrix::<f64, ROWS, ROWS>::identity() * (lambda * lambda);
        let Some(chol) = gram.cholesky() else {
            break;
        };
        // (AₗN)⁺ = (AₗN)ᵀ (AₗN (AₗN)ᵀ + λ²I)⁻¹
        dq += null * (aln.transpose() * chol.solve(&(bl - al * dq)));
        null -= null * (aln.transpose() * chol.solve(&aln));
    }
    dq
}

/// Rows solved one by one and summed (each its own damped least squares,
/// dq = Σᵢ aᵢᵀ bᵢ / (|aᵢ|² + λ²)), except row `held`, which keeps its priority: the
/// sum loses its component along that row, which then gets its own speed. Rows
/// that share joints do not compete for an exact joint solve: each pulls its own
/// way and a coupled row's error is left to the next tick (the motor-lead law's
/// approach rows; see `RetargetConfig::motor_lead_law`).
pub fn solve_summed(a: &TaskMatrix, b: &TaskVector, held: usize, lambda: f64) -> Vector6<f64> {
    let lambda2 = lambda * lambda;
    let mut dq = Vector6::zeros();
    for i in (0..ROWS).filter(|&i| i != held) {
        let row = a.row(i);
        dq += row.transpose() * (b[i] / (row.norm_squared() + lambda2));
    }
    let h = a.row(held);
    let hh = h.norm_squared();
    if hh > 0.0 {
        dq -= h.transpose() * ((h * dq)[0] / (hh + lambda2));
        dq += h.transpose() * (b[held] / (hh + lambda2));
    }
    dq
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
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, //
            0.2, 0.0, 0.0, 0.1, 0.0, 0.3,
        ]);
        let b = TaskVector::from_row_slice(&[0.02, -0.01, 0.03, 0.0, 0.01]);
        let dq = solve(&a, &b, 1e-6);
        assert_relative_eq!(a * dq, b, epsilon = 1e-8);
    }

    #[test]
    fn single_row_matches_closed_form() {
        // One row a: dq = a b / (|a|² + λ²), achieved speed a·dq = b |a|²/(|a|²+λ²).
        let mut a = TaskMatrix::zeros();
        a.set_row(0, &nalgebra::RowVector6::new(0.2, 0.0, 0.1, 0.0, 0.0, 0.0));
        let b = TaskVector::from_row_slice(&[0.1, 0.0, 0.0, 0.0, 0.0]);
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
    fn low_priority_rows_leave_high_rows_alone() {
        let a = TaskMatrix::from_row_slice(&[
            0.3, 0.1, 0.0, -0.2, 0.05, 0.0, //
            0.25, 0.1, 0.05, -0.2, 0.05, 0.02, // close to row 0: competes with it
            0.0, 0.4, 0.2, 0.1, 0.0, 0.1, //
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, //
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ]);
        let b = TaskVector::from_row_slice(&[0.0, 0.1, 0.05, 0.0, 0.0]);
        let high = [0, 1, 1, 1, 1];
        let lambda = 1e-3;
        let dq = solve_prioritised(&a, &b, &high, lambda);
        let speed = a * dq;
        // The high row (hold: 0) is kept; the low rows still get most of their speed.
        assert!(speed[0].abs() < 1e-3, "high row speed {}", speed[0]);
        assert!(speed[1] > 0.05 && speed[2] > 0.04, "{speed:?}");
        // Joint solve of the same rows lets the low rows drag the high one more.
        let plain = solve(&a, &b, 0.05);
        let prio = solve_prioritised(&a, &b, &high, 0.05);
        assert!((a * prio)[0].abs() <= (a * plain)[0].abs() + 1e-12);
        // All high: same as the plain solve.
        let all = solve_prioritised(&a, &b, &[0; ROWS], 0.05);
        assert_relative_eq!(all, plain, epsilon = 1e-12);
    }

    /// Summed rows: each row alone gets its closed-form speed; with the held row
    /// present the sum keeps (almost) none of its motion along it.
    #[test]
    fn summed_rows_keep_the_held_row() {
        let mut a = TaskMatrix::zeros();
        a.set_row(
            0,
            &nalgebra::RowVector6::new(0.3, 0.1, 0.0, -0.2, 0.05, 0.0),
        );
        let b = TaskVector::from_row_slice(&[0.05, 0.0, 0.0, 0.0, 0.0]);
        let lambda = 1e-3;
        assert_relative_eq!(
            solve_summed(&a, &b, 4, lambda),
            solve(&a, &b, lambda),
            epsilon = 1e-12
        );
        a.set_row(1, &nalgebra::RowVector6::new(0.0, 0.4, 0.2, 0.1, 0.0, 0.1));
        a.set_row(
            4,
            &nalgebra::RowVector6::new(0.25, 0.1, 0.05, -0.2, 0.05, 0.02),
        );
        let b = TaskVector::from_row_slice(&[0.05, 0.04, 0.0, 0.0, 0.0]);
        let dq = solve_summed(&a, &b, 4, lambda);
        let speed = a * dq;
        assert!(speed[4].abs() < 1e-4, "held row speed {}", speed[4]);
        assert!(speed[1] > 0.02, "{speed:?}");
    }

    #[test]
    fn damped_step_always_reduces_the_task_residual() {
        let a = TaskMatrix::from_row_slice(&[
            0.3, 0.1, 0.0, -0.2, 0.05, 0.0, //
            0.3, 0.1, 0.0, -0.2, 0.05, 1e-4, // nearly parallel: ill-conditioned
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, //
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, //
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ]);
        let b = TaskVector::from_row_slice(&[0.05, -0.05, 0.0, 0.0, 0.0]);
        for lambda in [1e-3, 0.01, 0.05, 0.2] {
            let dq = solve(&a, &b, lambda);
            assert!((a * dq - b).norm() < b.norm());
            // Damping bounds the joint speed: |dq| ≤ |b| / (2λ).
            assert!(dq.norm() <= b.norm() / (2.0 * lambda) + 1e-12);
        }
    }
}
