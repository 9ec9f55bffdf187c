//! The robot's physics world: torso + two Panda arms as one rapier multibody with
//! torque-limited joint motors, foam and 61 sensor-pad colliders, and pad forces read
//! from the contact solver.
//!
//! - Time step: [`SimConfig::dt_s`] (default 1/240 s); solver iterations
//!   [`SimConfig::solver_iterations`] (default 4); gravity −z.
//! - The torso is a fixed body; every arm link is a dynamic multibody link, so any
//!   dynamic or fixed body pressing an arm pad gets solver impulses. Partners and
//!   probes pressing the torso pads must be dynamic (fixed–fixed and fixed–kinematic
//!   pairs are not solved).
//! - All robot colliders use `robot_groups()`: no self-contact.
//! - Arm links have gravity scale 0 when [`SimConfig::gravity_compensation`] is on.
//! - Others add their bodies directly to the public [`RobotWorld::physics`].

mod build;
pub mod config;

use std::time::{Duration, Instant};

use nalgebra::Isometry3;
use rapier3d::prelude::*;
use robots::{RobotModel, SENSOR_COUNT};

pub use config::SimConfig;

use crate::convert::iso_from_rapier;
use crate::error::{Error, Result};

/// What a robot collider is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotCollider {
    /// Sensor pad (index into the model's sensors).
    Pad(usize),
    /// Foam shape of a link (model link index).
    Foam(usize),
}

/// The robot in a rapier world. See the module docs for the physics settings.
pub struct RobotWorld {
    /// The whole rapier world; partners and props insert their bodies here.
    pub physics: PhysicsWorld,
    model: RobotModel,
    cfg: SimConfig,
    built: build::Built,
    /// Motor targets per dof (rad).
    targets: Vec<f64>,
    /// Sum of pad forces since the last [`RobotWorld::take_mean_pad_forces`].
    force_sum: [f64; SENSOR_COUNT],
    /// The part of `force_sum` pushed by the `attributed` colliders.
    attributed_sum: [f64; SENSOR_COUNT],
    /// Colliders whose pushes on the pads are also summed apart.
    attributed: Vec<ColliderHandle>,
    force_steps: u32,
    /// Joint angles before the last step (for [`RobotWorld::qd`]).
    q_prev: Vec<f64>,
    steps: u64,
    wall: Duration,
}

impl RobotWorld {
    /// Build the world with the robot at its rest pose, motors holding it there.
    pub fn new(model: &RobotModel, cfg: &SimConfig) -> Result<Self> {
        Self::with_q(model, cfg, &model.rest_q())
    }

    /// Build the world with the robot at `q0` (one angle per dof, rad), motors holding it.
    pub fn with_q(model: &RobotModel, cfg: &SimConfig, q0: &[f64]) -> Result<Self> {
        cfg.validate()?;
        if model.sensors().len() != SENSOR_COUNT {
            return Err(Error::Invalid {
                field: "model sensors".into(),
                reason: format!("need {SENSOR_COUNT}"),
            });
        }
        let q0 = clamp_q(model, q0)?;
        let mut physics = PhysicsWorld {
            gravity: Vec3::new(0.0, 0.0, -crate::conventions::GRAVITY as f32),
            ..PhysicsWorld::default()
        };
        physics.integration_parameters.dt = cfg.dt_s as f32;
        physics.integration_parameters.num_solver_iterations = cfg.solver_iterations;
        let built = build::build(&mut physics, model, cfg, &q0)?;
        Ok(RobotWorld {
            physics,
            model: model.clone(),
            cfg: cfg.clone(),
            built,
            targets: q0,
            force_sum: [0.0; SENSOR_COUNT],
            attributed_sum: [0.0; SENSOR_COUNT],
            attributed: Vec::new(),
            force_steps: 0,
            q_prev: Vec::new(),
            steps: 0,
            wall: Duration::ZERO,
        })
    }

    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    pub fn config(&self) -> &SimConfig {
        &self.cfg
    }

    /// Command joints 1–6 of both arms (rad, order of [`RobotModel::commanded_dofs`]);
    /// joint 7 keeps its target. Targets are clamped to the joint limits.
    pub fn set_targets(&mut self, targets: &[f64; 12]) -> Result<()> {
        let mut all = self.targets.clone();
        for (t, d) in targets.iter().zip(self.model.commanded_dofs()) {
            all[d] = *t;
        }
        self.set_dof_targets(&all)
    }

    /// Command every dof (rad, one per dof), clamped to the limits.
    pub fn set_dof_targets(&mut self, targets: &[f64]) -> Result<()> {
        let t = clamp_q(&self.model, targets)?;
        for (d, h) in self.built.dof_joint.iter().enumerate() {
            let (kp, kd, _) = self.built.gains[d];
            if let Some((mb, id)) = self.physics.multibody_joints.get_mut(*h)
                && let Some(link) = mb.link_mut(id)
            {
                link.joint.data.set_motor_position(
                    JointAxis::AngX,
                    t[d] as f32,
                    kp as f32,
                    kd as f32,
                );
            }
        }
        self.targets = t;
        Ok(())
    }

    /// Current motor targets (rad, per dof).
    pub fn targets(&self) -> &[f64] {
        &self.targets
    }

    /// Teleport the joints to `q` (rad, per dof) at rest, and aim the motors there.
    pub fn reset_q(&mut self, q: &[f64]) -> Result<()> {
        let q = clamp_q(&self.model, q)?;
        build::set_coordinates(&mut self.physics, &self.built.dof_joint, &q);
        self.q_prev.clear();
        self.set_dof_targets(&q)
    }

    /// Motor stiffness (N·m/rad), damping (N·m·s/rad) and torque cap (N·m) of a dof.
    pub fn motor_gains(&self, dof: usize) -> Option<(f64, f64, f64)> {
        self.built.gains.get(dof).copied()
    }

    /// Advance one physics step and accumulate pad forces.
    pub fn step(&mut self) {
        let t0 = Instant::now();
        self.q_prev = self.q();
        self.physics.step();
        let mut total = [0.0; SENSOR_COUNT];
        let mut attributed = [0.0; SENSOR_COUNT];
        for (i, h) in self.built.pads.iter().enumerate().take(SENSOR_COUNT) {
            for (other, f) in self.pair_forces(*h) {
                total[i] += f;
                if self.attributed.contains(&other) {
                    attributed[i] += f;
                }
            }
        }
        for i in 0..SENSOR_COUNT {
            self.force_sum[i] += total[i];
            self.attributed_sum[i] += attributed[i];
        }
        self.force_steps += 1;
        self.steps += 1;
        self.wall += t0.elapsed();
    }

    /// Physics steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * self.cfg.dt_s
    }

    /// Wall-clock time spent inside [`RobotWorld::step`] (for accounting, not results).
    pub fn wall_time(&self) -> Duration {
        self.wall
    }

    /// Joint angles (rad, per dof).
    pub fn q(&self) -> Vec<f64> {
        self.joint_values(|_, link| link.joint().coords()[3] as f64)
    }

    /// Joint velocities (rad/s, per dof) over the last step: (q − q_before) / dt; zero
    /// before the first step and after [`RobotWorld::reset_q`]. (Rapier's internal
    /// multibody velocities keep a solver residual under steady contact load while the
    /// joints stand still, so the finite difference is the honest motion.)
    pub fn qd(&self) -> Vec<f64> {
        if self.q_prev.len() != self.model.dof() {
            return vec![0.0; self.model.dof()];
        }
        let dt = self.cfg.dt_s;
        self.q()
            .iter()
            .zip(&self.q_prev)
            .map(|(a, b)| (a - b) / dt)
            .collect()
    }

    /// Rapier's generalized joint velocities (rad/s, per dof), solver residual included.
    pub fn solver_qd(&self) -> Vec<f64> {
        self.joint_values(|mb, link| mb.joint_velocity(link).get(0).copied().unwrap_or(0.0) as f64)
    }

    fn joint_values(&self, f: impl Fn(&Multibody, &MultibodyLink) -> f64) -> Vec<f64> {
        self.built
            .dof_joint
            .iter()
            .map(|h| {
                self.physics
                    .multibody_joints
                    .get(*h)
                    .and_then(|(mb, id)| mb.link(id).map(|l| f(mb, l)))
                    .unwrap_or(0.0)
            })
            .collect()
    }

    /// World pose of every model link, from the simulated bodies.
    pub fn link_poses(&self) -> Vec<Isometry3<f64>> {
        self.built
            .link_body
            .iter()
            .zip(&self.built.link_offset)
            .map(|(b, off)| match self.physics.bodies.get(*b) {
                Some(rb) => iso_from_rapier(rb.position()) * off,
                None => Isometry3::identity(),
            })
            .collect()
    }

    /// Normal force on each pad (N) after the last step: the solver's normal impulses
    /// over every contact pair of the pad collider, divided by dt. Pairs whose impulse
    /// is at most [`SimConfig::impulse_threshold_ns`] (speculative) count as zero.
    pub fn pad_forces_n(&self) -> [f64; SENSOR_COUNT] {
        let mut out = [0.0; SENSOR_COUNT];
        for (o, h) in out.iter_mut().zip(&self.built.pads) {
            *o = self.pair_forces(*h).map(|(_, f)| f).sum();
        }
        out
    }

    /// Contacts of one pad: (other collider, normal force N), impulse-thresholded.
    pub fn pad_contacts(&self, sensor: usize) -> Vec<(ColliderHandle, f64)> {
        match self.built.pads.get(sensor) {
            Some(h) => self.pair_forces(*h).collect(),
            None => Vec::new(),
        }
    }

    fn pair_forces(&self, h: ColliderHandle) -> impl Iterator<Item = (ColliderHandle, f64)> + '_ {
        let dt = self.cfg.dt_s;
        let thr = self.cfg.impulse_threshold_ns;
        self.physics
            .narrow_phase
            .contact_pairs_with(h)
            .filter_map(move |p| {
                let imp = p.total_impulse_magnitude() as f64;
                if imp > thr {
                    let other = if p.collider1 == h {
                        p.collider2
                    } else {
                        p.collider1
                    };
                    Some((other, imp / dt))
                } else {
                    None
                }
            })
    }

    /// Normal force (N) on each link's foam colliders (not pads) after the last step,
    /// one entry per model link: where [`RobotWorld::foam_force_n`] lands.
    pub fn foam_force_by_link_n(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.model.links().len()];
        for (h, l) in &self.built.foam {
            out[*l] += self.pair_forces(*h).map(|(_, f)| f).sum::<f64>();
        }
        out
    }

    /// Pads in contact (penetrating) with a collider that the solver cannot push against
    /// them because neither body is dynamic — e.g. a kinematic or fixed body on a torso
    /// pad. Such contacts read 0 N; make pressing bodies dynamic. (sensor, other collider)
    pub fn unsolved_pad_contacts(&self) -> Vec<(usize, ColliderHandle)> {
        let dynamic = |c: ColliderHandle| {
            self.physics
                .colliders
                .get(c)
                .and_then(|c| c.parent())
                .and_then(|b| self.physics.bodies.get(b))
                .is_some_and(|b| b.is_dynamic())
        };
        let mut out = Vec::new();
        for (i, h) in self.built.pads.iter().enumerate() {
            for p in self.physics.narrow_phase.contact_pairs_with(*h) {
                let other = if p.collider1 == *h {
                    p.collider2
                } else {
                    p.collider1
                };
                let touching = p
                    .manifolds()
                    .iter()
                    .any(|m| m.points.iter().any(|pt| pt.dist <= 0.0));
                if touching && !dynamic(*h) && !dynamic(other) {
                    out.push((i, other));
                }
            }
        }
        out
    }

    /// Mean pad forces (N) over the steps since the last call (zero if none), then reset.
    /// Call once per sample (every [`crate::conventions::SUBSTEPS`] steps).
    pub fn take_mean_pad_forces(&mut self) -> [f64; SENSOR_COUNT] {
        self.take_mean_pad_forces_split().0
    }

    /// Like [`RobotWorld::take_mean_pad_forces`], with the part of each mean that the
    /// colliders given to [`RobotWorld::set_attributed_colliders`] pushed.
    pub fn take_mean_pad_forces_split(&mut self) -> ([f64; SENSOR_COUNT], [f64; SENSOR_COUNT]) {
        let n = self.force_steps.max(1) as f64;
        let out = (
            self.force_sum.map(|s| s / n),
            self.attributed_sum.map(|s| s / n),
        );
        self.force_sum = [0.0; SENSOR_COUNT];
        self.attributed_sum = [0.0; SENSOR_COUNT];
        self.force_steps = 0;
        out
    }

    /// Colliders whose pushes on the pads are summed apart from the others (e.g. the
    /// partner's own arms, whose press on the robot's torso the robot does not apply).
    pub fn set_attributed_colliders(&mut self, colliders: Vec<ColliderHandle>) {
        self.attributed = colliders;
    }

    /// Pad collider of a sensor.
    pub fn sensor_collider(&self, sensor: usize) -> Option<ColliderHandle> {
        self.built.pads.get(sensor).copied()
    }

    /// All 61 pad colliders, in sensor order.
    pub fn sensor_colliders(&self) -> &[ColliderHandle] {
        &self.built.pads
    }

    /// Rigid body carrying a model link (the arm bases share the torso's).
    pub fn link_body(&self, link: usize) -> Option<RigidBodyHandle> {
        self.built.link_body.get(link).copied()
    }

    /// Fixed torso body.
    pub fn torso_body(&self) -> RigidBodyHandle {
        self.built.link_body[self.model.root()]
    }

    /// The ground collider, if [`SimConfig::ground`] is on.
    pub fn ground_collider(&self) -> Option<ColliderHandle> {
        self.built.ground
    }

    /// Identify a robot collider (pad or foam); `None` for anything else.
    pub fn robot_collider(&self, h: ColliderHandle) -> Option<RobotCollider> {
        if let Some(i) = self.built.pads.iter().position(|p| *p == h) {
            return Some(RobotCollider::Pad(i));
        }
        self.built
            .foam
            .iter()
            .find(|(c, _)| *c == h)
            .map(|(_, l)| RobotCollider::Foam(*l))
    }

    /// Normal force (N) on the robot's foam colliders (not pads) after the last step:
    /// load the pads missed. Useful to check pad coverage.
    pub fn foam_force_n(&self) -> f64 {
        self.built
            .foam
            .iter()
            .map(|(h, _)| self.pair_forces(*h).map(|(_, f)| f).sum::<f64>())
            .sum()
    }
}

fn clamp_q(model: &RobotModel, q: &[f64]) -> Result<Vec<f64>> {
    if q.len() != model.dof() {
        return Err(Error::Invalid {
            field: "q".into(),
            reason: format!("{} values for {} dof", q.len(), model.dof()),
        });
    }
    q.iter()
        .enumerate()
        .map(|(d, v)| {
            if !v.is_finite() {
                return Err(Error::Invalid {
                    field: format!("q[{d}]"),
                    reason: "not finite".into(),
                });
            }
            let l = model.limits(d);
            Ok(v.clamp(l.lower, l.upper))
        })
        .collect()
}
