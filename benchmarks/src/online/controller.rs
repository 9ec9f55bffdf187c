//! The closed loop: a trained BIP model as a [`sim::episode::Controller`].
//!
//! Per 30 Hz frame: keypoints (confidence 0 → NaN, i.e. missing) and the 61 raw sensor
//! readings fill one raw sample in the training layout (controlled columns NaN; the
//! filter masks them), [`bip::Filter::update`] groups / selects the sensors exactly as
//! the variant was trained and runs the ensemble update, and the prediction at
//! φ̂ + look-ahead gives 12 reference joints and 8 reference channel forces. The episode
//! runner passes them through `retarget::Retargeter` to the motors, as it does for the
//! scripted operator.

use bip::{Filter, Model, PhaseEstimate};
use robots::{Channel, RobotModel, SENSOR_COUNT};
use sim::episode::{Command, Controller, FrameObs};

use super::train::Trained;
use crate::dataset::{JOINT_DOFS, OPERATOR_DOFS, POSE_DOFS, SENSOR_DOFS};
use crate::error::{Error, Result};

/// What the controller saw and did at one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// Frame time (s since the episode start).
    pub t_s: f64,
    /// Phase and phase-velocity estimate after this frame's update.
    pub phase: PhaseEstimate,
    /// Measured joints 1–6, left arm then right (rad).
    pub q: [f64; 12],
    /// Reference joints sent (rad).
    pub reference_q: [f64; 12],
    /// Reference channel forces sent, `Channel::ALL` order (raw, clamped to 0–255).
    pub reference_force: [f64; 8],
    /// Whether the filter rejected this frame's update (numerical failure).
    pub update_failed: bool,
}

/// Index maps from the robot's frame observation to the model's raw layout and from
/// the model's prediction to the robot's command.
#[derive(Debug, Clone)]
pub struct LoopMap {
    /// Raw column of robot sensor `i` (model sensor order).
    sensor_col: [usize; SENSOR_COUNT],
    /// Model-layout index of reference joint k (left j1–6, right j1–6).
    joint_dof: [usize; 12],
    /// Model-layout index of the reference force of `Channel::ALL[c]`.
    channel_dof: [usize; 8],
    /// Commanded model dofs (for the measured joints).
    commanded: [usize; 12],
    raw_width: usize,
}

impl LoopMap {
    /// Builds the maps for `trained` on `robot`; errors name the missing column.
    pub fn new(trained: &Trained, robot: &RobotModel) -> Result<LoopMap> {
        let names = &trained.dofs;
        let err = |what: String| Error::arg("online model", what);
        if names.pose.len() != POSE_DOFS
            || names.sensors.len() != SENSOR_DOFS
            || names.joints.len() != JOINT_DOFS
            || names.operator.len() != OPERATOR_DOFS
        {
            return Err(err("the dataset's column counts are not 16/61/12/8".into()));
        }
        let mut sensor_col = [0; SENSOR_COUNT];
        for (i, s) in robot.sensors().iter().enumerate() {
            let k = names
                .sensors
                .iter()
                .position(|n| *n == s.name)
                .ok_or_else(|| err(format!("robot sensor `{}` is not a dataset column", s.name)))?;
            sensor_col[i] = POSE_DOFS + k;
        }
        let layout = trained.model.layout();
        let find = |name: String| {
            layout
                .index_of(&name)
                .ok_or_else(|| err(format!("`{name}` missing from the model layout")))
        };
        let mut joint_dof = [0; 12];
        for (k, n) in names.joints.iter().enumerate() {
            joint_dof[k] = find(format!("joint.{n}"))?;
        }
        let mut channel_dof = [usize::MAX; 8];
        for n in &names.operator {
            let ch = Channel::from_name(n)
                .ok_or_else(|| err(format!("`{n}` is not an operator channel name")))?;
            let c = Channel::ALL
                .iter()
                .position(|&x| x == ch)
                .ok_or_else(|| err(format!("channel `{n}` unknown to the robot")))?;
            channel_dof[c] = find(format!("operator.{n}"))?;
        }
        if channel_dof.contains(&usize::MAX) {
            return Err(err("the dataset lacks some operator channels".into()));
        }
        Ok(LoopMap {
            sensor_col,
            joint_dof,
            channel_dof,
            commanded: robot.commanded_dofs(),
            raw_width: trained.model.raw_layout().len(),
        })
    }
}

/// A trained BIP model driving the robot (see the module docs).
#[derive(Debug, Clone)]
pub struct BipController {
    filter: Filter,
    map: LoopMap,
    lookahead: f64,
    finish_phase: f64,
    row: Vec<f64>,
    trace: Vec<Tick>,
}

impl BipController {
    /// A fresh filter of `model` (perturbations from `seed`) predicting at φ̂ +
    /// `lookahead`; reports itself finished once φ̂ ≥ `finish_phase`.
    pub fn new(model: &Model, map: LoopMap, lookahead: f64, finish_phase: f64, seed: u64) -> Self {
        let row = vec![f64::NAN; map.raw_width];
        BipController {
            filter: model.filter_with_seed(seed),
            map,
            lookahead,
            finish_phase,
            row,
            trace: Vec::new(),
        }
    }

    /// Everything seen and sent so far, one entry per frame.
    pub fn trace(&self) -> &[Tick] {
        &self.trace
    }

    /// Consumes the controller, returning its trace.
    pub fn into_trace(self) -> Vec<Tick> {
        self.trace
    }
}

impl Controller for BipController {
    fn tick(&mut self, obs: &FrameObs) -> sim::Result<Command> {
        for (k, kp) in obs.keypoints.iter().enumerate() {
            let seen = kp.confidence > 0.0;
            self.row[2 * k] = if seen { obs.pose[2 * k] } else { f64::NAN };
            self.row[2 * k + 1] = if seen { obs.pose[2 * k + 1] } else { f64::NAN };
        }
        for (i, &c) in self.map.sensor_col.iter().enumerate() {
            self.row[c] = f64::from(obs.sensors[i]);
        }
        // A failed update keeps the predicted ensemble (the filter stays usable); the
        // trace records it rather than aborting the trial.
        let update_failed = self.filter.update(&self.row).is_err();
        let y = self.filter.predict(self.lookahead);
        let reference_q: [f64; 12] = std::array::from_fn(|k| y[self.map.joint_dof[k]]);
        let reference_force: [f64; 8] =
            std::array::from_fn(|c| match y[self.map.channel_dof[c]] {
                f if f.is_finite() => f.clamp(0.0, 255.0),
                _ => 0.0,
            });
        if reference_q.iter().any(|v| !v.is_finite()) {
            return Err(sim::Error::Invalid {
                field: "bip prediction".into(),
                reason: format!("non-finite reference joint at t = {:.3} s", obs.t_s),
            });
        }
        let q: [f64; 12] = std::array::from_fn(|k| {
            obs.q.get(self.map.commanded[k]).copied().unwrap_or(f64::NAN)
        });
        self.trace.push(Tick {
            t_s: obs.t_s,
            phase: self.filter.phase(),
            q,
            reference_q,
            reference_force,
            update_failed,
        });
        Ok(Command {
            reference_q,
            reference_force,
        })
    }

    fn name(&self) -> &str {
        "bip"
    }

    /// Finished once the phase estimate has reached the end of the interaction.
    fn finished(&self) -> bool {
        self.filter.phase().phase >= self.finish_phase
    }
}
