//! Forward kinematics and geometric Jacobians.

use nalgebra::{Isometry3, Matrix6xX, Point3, Translation3, Unit, UnitQuaternion};

use crate::error::{Error, Result};
use crate::model::RobotModel;

impl RobotModel {
    fn check_q(&self, q: &[f64]) -> Result<()> {
        if q.len() != self.dof() {
            return Err(Error::Invalid {
                file: "<q>".into(),
                element: "q".into(),
                reason: format!("has {} values; the robot has {} dof", q.len(), self.dof()),
            });
        }
        if let Some(i) = q.iter().position(|v| !v.is_finite()) {
            return Err(Error::Invalid {
                file: "<q>".into(),
                element: format!("q[{i}]"),
                reason: "is not finite".into(),
            });
        }
        Ok(())
    }

    /// Transform of joint `k` at angle `q` (child frame in parent frame).
    fn joint_transform(&self, k: usize, q: &[f64]) -> Isometry3<f64> {
        let j = &self.joints[k];
        match j.dof {
            Some(d) => {
                let rot = UnitQuaternion::from_axis_angle(&Unit::new_unchecked(j.axis), q[d]);
                j.origin * Isometry3::from_parts(Translation3::identity(), rot)
            }
            None => j.origin,
        }
    }

    /// World pose of every link (root at identity).
    pub fn link_poses(&self, q: &[f64]) -> Result<Vec<Isometry3<f64>>> {
        self.check_q(q)?;
        let mut poses = vec![Isometry3::identity(); self.links.len()];
        for &k in &self.joint_order {
            let j = &self.joints[k];
            poses[j.child] = poses[j.parent] * self.joint_transform(k, q);
        }
        Ok(poses)
    }

    /// World pose of every sensor pad centre (local +z = outward normal).
    pub fn sensor_poses(&self, q: &[f64]) -> Result<Vec<Isometry3<f64>>> {
        let links = self.link_poses(q)?;
        Ok(self
            .sensors
            .iter()
            .map(|s| links[s.link] * s.pose)
            .collect())
    }

    /// Geometric Jacobian (6 × dof, world frame) of a point fixed in `link`:
    /// rows 0..3 its linear velocity, rows 3..6 the link's angular velocity.
    pub fn jacobian(
        &self,
        q: &[f64],
        link: usize,
        point_in_link: &Point3<f64>,
    ) -> Result<Matrix6xX<f64>> {
        if link >= self.links.len() {
            return Err(Error::Invalid {
                file: "<jacobian>".into(),
                element: "link".into(),
                reason: format!("link index {link} ≥ {} links", self.links.len()),
            });
        }
        let poses = self.link_poses(q)?;
        let p = poses[link] * point_in_link;
        let mut jac = Matrix6xX::zeros(self.dof());
        let mut cur = link;
        while let Some(k) = self.links[cur].parent_joint {
            let j = &self.joints[k];
            if let Some(d) = j.dof {
                // The joint frame does not move with its own rotation: parent pose × origin.
                let frame = poses[j.parent] * j.origin;
                let axis = frame.rotation * j.axis;
                let o = Point3::from(frame.translation.vector);
                let lin = axis.cross(&(p - o));
                jac.fixed_view_mut::<3, 1>(0, d).copy_from(&lin);
                jac.fixed_view_mut::<3, 1>(3, d).copy_from(&axis);
            }
            cur = j.parent;
        }
        Ok(jac)
    }
}
