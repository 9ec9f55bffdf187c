//! Joint limit bookkeeping for the 12 commanded joints: position limits with a
//! margin, per-tick rate limits and the motor-lead (torque) proxy.

use robots::RobotModel;

use crate::config::RetargetConfig;
use crate::error::{Error, Result};

/// Limits of the 12 commanded joints (L j1–6, R j1–6).
#[derive(Debug, Clone)]
pub struct CommandLimits {
    /// Lowest allowed target (rad): URDF lower limit + margin.
    pub lower: [f64; 12],
    /// Highest allowed target (rad): URDF upper limit − margin.
    pub upper: [f64; 12],
    /// Allowed joint speed (rad/s): velocity fraction × URDF velocity limit.
    pub speed: [f64; 12],
    /// Largest change per tick (rad), independent of dt.
    pub max_step: f64,
}

impl CommandLimits {
    pub fn new(model: &RobotModel, commanded: &[usize; 12], cfg: &RetargetConfig) -> Result<Self> {
        let mut lower = [0.0; 12];
        let mut upper = [0.0; 12];
        let mut speed = [0.0; 12];
        for (k, &dof) in commanded.iter().enumerate() {
            let lim = model.limits(dof);
            let lo = lim.lower + cfg.position_margin_rad;
            let hi = lim.upper - cfg.position_margin_rad;
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(Error::Model {
                    element: format!("dof {dof}"),
                    reason: format!(
                        "limits [{}, {}] leave no room inside position_margin_rad {}",
                        lim.lower, lim.upper, cfg.position_margin_rad
                    ),
                });
            }
            if !(lim.velocity.is_finite() && lim.velocity > 0.0) {
                return Err(Error::Model {
                    element: format!("dof {dof}"),
                    reason: format!("velocity limit {} is not positive", lim.velocity),
                });
            }
            lower[k] = lo;
            upper[k] = hi;
            speed[k] = cfg.velocity_fraction * lim.velocity;
        }
        Ok(Self {
            lower,
            upper,
            speed,
            max_step: cfg.max_step_rad,
        })
    }

    /// Largest target change of joint k in a tick of `dt` seconds (rad).
    pub fn step(&self, k: usize, dt: f64) -> f64 {
        (self.speed[k] * dt).min(self.max_step)
    }

    /// Clamps a desired target into the position limits and to one rate-limited step
    /// from `prev` (which must itself be inside the position limits, so the two
    /// intervals always intersect).
    pub fn clamp(&self, k: usize, desired: f64, prev: f64, dt: f64) -> f64 {
        let s = self.step(k, dt);
        let lo = self.lower[k].max(prev - s);
        let hi = self.upper[k].min(prev + s);
        // max/min rather than f64::clamp, which panics if rounding ever made lo > hi.
        desired.max(lo).min(hi)
    }

    /// Position-limit clamp only.
    pub fn clamp_position(&self, k: usize, value: f64) -> f64 {
        value.max(self.lower[k]).min(self.upper[k])
    }
}
