//! The closed loop: a trained BIP model as a [`sim::episode::Controller`].
//!
//! Per 30 Hz frame: keypoints (confidence 0 → NaN, i.e. missing) and the 61 raw sensor
//! readings fill one raw sample in the training layout (controlled columns NaN; the
//! filter masks them), [`bip::Filter::update`] groups / selects the sensors exactly as
//! the variant was trained and runs the ensemble update, and the prediction at
//! φ̂ + look-ahead gives 12 reference joints and 8 reference channel forces. The episode
//! runner passes them through `retarget::Retargeter` to the motors, as it does for the
//! scripted operator.
//!
//! Perception faults ([`super::Faults`]) are applied to the observation before the
//! filter sees it. A prediction that is not finite is never sent: the controller holds
//! its previous command (the rest posture and no force on the first frame) and the
//! trace marks the frame, so that the `filter_finite` criterion can fail the trial
//! instead of the run aborting.

use bip::{Filter, Model, PhaseEstimate};
use robots::{Channel, RobotModel, SENSOR_COUNT};
use sim::episode::{Command, Controller, FrameObs};

use super::faults::FaultMask;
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
    /// Whether the prediction was not finite (the previous command was held).
    pub nonfinite: bool,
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
    /// Rest posture of the commanded joints (the fallback command).
    rest_q: [f64; 12],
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
        let commanded = robot.commanded_dofs();
        let rest = robot.rest_q();
        let rest_q: [f64; 12] =
            std::array::from_fn(|k| rest.get(commanded[k]).copied().unwrap_or(0.0));
        Ok(LoopMap {
            sensor_col,
            joint_dof,
            channel_dof,
            commanded,
            rest_q,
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
    faults: FaultMask,
    row: Vec<f64>,
    last: Option<Command>,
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
            faults: FaultMask::none(),
            row,
            last: None,
            trace: Vec::new(),
        }
    }

    /// The same controller seeing its inputs through `faults`.
    pub fn with_faults(mut self, faults: FaultMask) -> Self {
        self.faults = faults;
        self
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
        let mut keypoints = obs.keypoints;
        self.faults.apply_keypoints(obs.t_s, &mut keypoints);
        let mut sensors = obs.sensors;
        self.faults.apply_sensors(&mut sensors);
        for (k, kp) in keypoints.iter().enumerate() {
            let seen = kp.confidence > 0.0;
            self.row[2 * k] = if seen { obs.pose[2 * k] } else { f64::NAN };
            self.row[2 * k + 1] = if seen { obs.pose[2 * k + 1] } else { f64::NAN };
        }
        for (i, &c) in self.map.sensor_col.iter().enumerate() {
            self.row[c] = f64::from(sensors[i]);
        }
        // A failed update keeps the predicted ensemble (the filter stays usable); the
        // trace records it rather than aborting the trial.
        let update_failed = self.filter.update(&self.row).is_err();
        let y = self.filter.predict(self.lookahead);
        let reference_q: [f64; 12] = std::array::from_fn(|k| y[self.map.joint_dof[k]]);
        let force: [f64; 8] = std::array::from_fn(|c| y[self.map.channel_dof[c]]);
        let nonfinite = reference_q.iter().chain(&force).any(|v| !v.is_finite());
        let cmd = if nonfinite {
            self.last.unwrap_or(Command {
                reference_q: self.map.rest_q,
                reference_force: [0.0; 8],
            })
        } else {
            Command {
                reference_q,
                reference_force: force.map(|f| f.clamp(0.0, 255.0)),
            }
        };
        self.last = Some(cmd);
        let q: [f64; 12] = std::array::from_fn(|k| {
            obs.q
                .get(self.map.commanded[k])
                .copied()
                .unwrap_or(f64::NAN)
        });
        self.trace.push(Tick {
            t_s: obs.t_s,
            phase: self.filter.phase(),
            q,
            reference_q: cmd.reference_q,
            reference_force: cmd.reference_force,
            update_failed,
            nonfinite,
        });
        Ok(cmd)
    }

    fn name(&self) -> &str {
        "bip"
    }

    /// Finished once the phase estimate has reached the end of the interaction.
    fn finished(&self) -> bool {
        self.filter.phase().phase >= self.finish_phase
    }
}

/// Any controller (the scripted operator) with its trace recorded in the [`Tick`]
/// layout, so that the same criteria judge it. It has no phase estimate: the phase
/// fields are 0.
pub struct Traced<C> {
    inner: C,
    commanded: [usize; 12],
    trace: Vec<Tick>,
}

impl<C: Controller> Traced<C> {
    /// Records `inner` on `robot`.
    pub fn new(inner: C, robot: &RobotModel) -> Self {
        Traced {
            inner,
            commanded: robot.commanded_dofs(),
            trace: Vec::new(),
        }
    }

    /// The trace, one entry per frame.
    pub fn into_trace(self) -> Vec<Tick> {
        self.trace
    }
}

impl<C: Controller> Controller for Traced<C> {
    fn tick(&mut self, obs: &FrameObs) -> sim::Result<Command> {
        let cmd = self.inner.tick(obs)?;
        self.trace.push(Tick {
            t_s: obs.t_s,
            phase: PhaseEstimate {
                phase: 0.0,
                phase_std: 0.0,
                velocity: 0.0,
                velocity_std: 0.0,
            },
            q: std::array::from_fn(|k| obs.q.get(self.commanded[k]).copied().unwrap_or(f64::NAN)),
            reference_q: cmd.reference_q,
            reference_force: cmd.reference_force,
            update_failed: false,
            nonfinite: cmd
                .reference_q
                .iter()
                .chain(&cmd.reference_force)
                .any(|v| !v.is_finite()),
        });
        Ok(cmd)
    }

    fn name(&self) -> &str {
        self.inner.name()
    }

    fn finished(&self) -> bool {
        self.inner.finished()
    }
}
