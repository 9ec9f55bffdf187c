//! Configuration of the robot's physics world.

use serde::{Deserialize, Serialize};

use crate::conventions;
use crate::error::{Error, Result};

/// Physics world settings. Defaults: 240 Hz, 4 solver iterations, a quarter of the
/// Panda torque limits, gravity-compensated arms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Physics time step (s). Default [`conventions::DT`] (1/240 s).
    pub dt_s: f64,
    /// Rapier velocity-solver iterations per step (rapier's default 4; 1–2 are faster
    /// and noisier, see shared/rapier_notes.md).
    pub solver_iterations: usize,
    /// Fraction of each Panda joint's torque limit available to its motor. Full
    /// torques squeeze ~350 N per forearm pad; 0.25 gives hug-level tens of N.
    pub torque_scale: f64,
    /// Motor stiffness per unit of available torque (1/rad): kp = torque · this.
    /// 10 /rad saturates the motor at 0.1 rad of tracking error.
    pub kp_per_torque: f64,
    /// Motor damping per unit of available torque (s/rad): kd = torque · this.
    pub kd_per_torque: f64,
    /// Cancel gravity on the arm links, as the Panda's own controller does; the
    /// motors' whole torque budget then acts on contacts.
    pub gravity_compensation: bool,
    /// Friction coefficient of the foam and pads.
    pub foam_friction: f64,
    /// Add a fixed ground plane (z = 0, PROP group) to the world.
    pub ground: bool,
    /// Solver impulses at or below this (N·s) count as no contact (speculative pairs).
    pub impulse_threshold_ns: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            dt_s: conventions::DT,
            solver_iterations: 4,
            torque_scale: 0.25,
            kp_per_torque: 10.0,
            kd_per_torque: 1.0,
            gravity_compensation: true,
            foam_friction: 0.8,
            ground: true,
            impulse_threshold_ns: 1e-7,
        }
    }
}

impl SimConfig {
    /// Check every field; errors name the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, reason: &str| {
            Err(Error::Invalid {
                field: field.into(),
                reason: reason.into(),
            })
        };
        if !(self.dt_s.is_finite() && self.dt_s > 0.0 && self.dt_s <= 0.02) {
            return bad("dt_s", "must be in (0, 0.02] s");
        }
        if !(1..=64).contains(&self.solver_iterations) {
            return bad("solver_iterations", "must be in 1..=64");
        }
        if !(self.torque_scale.is_finite() && self.torque_scale > 0.0 && self.torque_scale <= 1.0) {
            return bad("torque_scale", "must be in (0, 1]");
        }
        if !(self.kp_per_torque.is_finite() && self.kp_per_torque > 0.0) {
            return bad("kp_per_torque", "must be finite and > 0");
        }
        if !(self.kd_per_torque.is_finite() && self.kd_per_torque >= 0.0) {
            return bad("kd_per_torque", "must be finite and ≥ 0");
        }
        if !(self.foam_friction.is_finite() && self.foam_friction >= 0.0) {
            return bad("foam_friction", "must be finite and ≥ 0");
        }
        if !(self.impulse_threshold_ns.is_finite() && self.impulse_threshold_ns >= 0.0) {
            return bad("impulse_threshold_ns", "must be finite and ≥ 0");
        }
        Ok(())
    }
}
