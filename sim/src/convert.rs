//! The one place where nalgebra f64 (crate boundaries) meets rapier's glam f32 math.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::{Pose, Rotation as Quat, Vec3};

/// nalgebra vector → rapier vector.
pub fn vec_to_rapier(v: &Vector3<f64>) -> Vec3 {
    Vec3::new(v.x as f32, v.y as f32, v.z as f32)
}

/// nalgebra point → rapier vector.
pub fn point_to_rapier(p: &Point3<f64>) -> Vec3 {
    Vec3::new(p.x as f32, p.y as f32, p.z as f32)
}

/// rapier vector → nalgebra vector.
pub fn vec_from_rapier(v: Vec3) -> Vector3<f64> {
    Vector3::new(v.x as f64, v.y as f64, v.z as f64)
}

/// nalgebra rotation → rapier rotation.
pub fn rot_to_rapier(q: &UnitQuaternion<f64>) -> Quat {
    let c = q.quaternion().coords; // (i, j, k, w)
    Quat::from_xyzw(c.x as f32, c.y as f32, c.z as f32, c.w as f32).normalize()
}

/// rapier rotation → nalgebra rotation.
pub fn rot_from_rapier(q: Quat) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        q.w as f64, q.x as f64, q.y as f64, q.z as f64,
    ))
}

/// nalgebra isometry → rapier pose.
pub fn iso_to_rapier(iso: &Isometry3<f64>) -> Pose {
    Pose::from_parts(
        vec_to_rapier(&iso.translation.vector),
        rot_to_rapier(&iso.rotation),
    )
}

/// rapier pose → nalgebra isometry.
pub fn iso_from_rapier(p: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(vec_from_rapier(p.translation)),
        rot_from_rapier(p.rotation),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isometry_round_trips() {
        let iso = Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.4, -0.5, 0.6));
        let back = iso_from_rapier(&iso_to_rapier(&iso));
        assert!((back.translation.vector - iso.translation.vector).norm() < 1e-6);
        assert!(back.rotation.angle_to(&iso.rotation) < 1e-6);
    }
}
