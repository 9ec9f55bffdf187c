//! Channel geometry: which pads feed each operator channel, their aggregate reading,
//! and the channel's "normal speed" row of the arm Jacobian.

use nalgebra::{Isometry3, Matrix3xX, Point3, RowVector6, Vector3};
use robots::{Channel, RobotModel, Side};

use crate::error::{Error, Result};

/// Fewest pads a channel needs for [`ChannelPads::floor`] to be taken as its common
/// reading (the built-in robot has 4 or 5 per channel).
pub const COMMON_MODE_MIN_PADS: usize = 3;

/// Pads of one operator channel.
#[derive(Debug, Clone)]
pub struct ChannelPads {
    /// Sensor indices (into the 61 readings).
    pub sensors: Vec<usize>,
    /// Carrying link of each sensor.
    pub links: Vec<usize>,
    /// Pad pose in its link frame (+z outward).
    pub poses: Vec<Isometry3<f64>>,
}

impl ChannelPads {
    /// Channel reading: the maximum over its pads (raw counts). The operator suit has
    /// one sensor per region, which reads like the most loaded of the robot's pads
    /// there; a sum would grow with the number of pads touched. The same max
    /// aggregation defines the BIP "Group" inputs.
    pub fn reading(&self, measured: &[f64]) -> f64 {
        self.sensors
            .iter()
            .map(|&s| measured[s])
            .fold(0.0, f64::max)
    }

    /// Reading of the channel's least loaded pad (raw counts): what its pads all read
    /// alike. 0 for a channel of fewer than [`COMMON_MODE_MIN_PADS`] pads, which
    /// cannot tile a link all round (a body pressing one side of it may load them all).
    pub fn floor(&self, measured: &[f64]) -> f64 {
        if self.sensors.len() < COMMON_MODE_MIN_PADS {
            return 0.0;
        }
        self.sensors
            .iter()
            .map(|&s| measured[s])
            .fold(f64::INFINITY, f64::min)
    }
}

/// Gathers the pads of all 8 channels; every channel must have at least one pad on a
/// link moved by its own arm.
pub fn channel_pads(model: &RobotModel) -> Result<[ChannelPads; 8]> {
    let specs = model.sensors();
    let build = |ch: Channel| -> Result<ChannelPads> {
        let sensors = model.channel_sensors(ch);
        if sensors.is_empty() {
            return Err(Error::Model {
                element: format!("channel {}", ch.name()),
                reason: "no sensors feed this channel".into(),
            });
        }
        let mut pads = ChannelPads {
            sensors: Vec::new(),
            links: Vec::new(),
            poses: Vec::new(),
        };
        for s in sensors {
            let spec = specs.get(s).ok_or_else(|| Error::Model {
                element: format!("channel {}", ch.name()),
                reason: format!("sensor index {s} out of range"),
            })?;
            pads.sensors.push(s);
            pads.links.push(spec.link);
            pads.poses.push(spec.pose);
        }
        Ok(pads)
    };
    let mut out = Vec::with_capacity(8);
    for ch in Channel::ALL {
        out.push(build(ch)?);
    }
    out.try_into().map_err(|_| Error::Model {
        element: "channels".into(),
        reason: "expected 8 channels".into(),
    })
}

/// Linear and angular Jacobian blocks (3 × 6 each) of a link origin with respect to one
/// arm's joints 1–6.
#[derive(Debug, Clone)]
pub struct LinkJacobian {
    pub origin: Point3<f64>,
    pub linear: Matrix3xX<f64>,
    pub angular: Matrix3xX<f64>,
}

impl LinkJacobian {
    /// From the model's 6 × dof Jacobian of the link origin, keeping `cols`.
    pub fn new(
        model: &RobotModel,
        q: &[f64],
        link: usize,
        origin: Point3<f64>,
        cols: &[usize; 6],
    ) -> Result<Self> {
        let j = model.jacobian(q, link, &Point3::origin())?;
        let mut linear = Matrix3xX::zeros(6);
        let mut angular = Matrix3xX::zeros(6);
        for (k, &c) in cols.iter().enumerate() {
            for r in 0..3 {
                linear[(r, k)] = j[(r, c)];
                angular[(r, k)] = j[(r + 3, c)];
            }
        }
        Ok(Self {
            origin,
            linear,
            angular,
        })
    }

    /// Row mapping the arm's joint speeds to the speed of point `p` (world, on this
    /// link) along the unit direction `n`: n·(v_o + ω × (p − o)).
    pub fn normal_row(&self, p: &Point3<f64>, n: &Vector3<f64>) -> RowVector6<f64> {
        let r = p - self.origin;
        // n·(ω × r) = (r × n)·ω
        let rxn = r.cross(n);
        let row = n.transpose() * &self.linear + rxn.transpose() * &self.angular;
        RowVector6::from_iterator(row.iter().copied())
    }
}

/// Which arm a channel belongs to (0 left, 1 right).
pub fn arm_of(ch: Channel) -> usize {
    match ch.side {
        Side::Left => 0,
        Side::Right => 1,
    }
}
