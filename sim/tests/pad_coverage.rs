//! Pads are the robot's outermost surface over their footprint (rapier_notes pitfall 4):
//! rays shot at each pad's outer face from just outside hit that pad (or a pad of the
//! same group) before any foam collider or other-group pad. Checked at the rest pose and
//! at the closed embrace.

use nalgebra::{Point3, Vector3};
use rapier3d::parry::query::Ray;
use robots::{RobotModel, Side, mirror_arm_q};
use sim::convert::{point_to_rapier, vec_to_rapier};
use sim::robot::{RobotCollider, RobotWorld, SimConfig};

fn uncovered(model: &RobotModel, q: &[f64]) -> Vec<(String, usize)> {
    let world = RobotWorld::with_q(model, &SimConfig::default(), q).unwrap();
    let links = world.link_poses();
    let robot: Vec<_> = world
        .physics
        .colliders
        .iter()
        .filter_map(|(h, c)| world.robot_collider(h).map(|r| (r, c)))
        .collect();
    let mut bad = Vec::new();
    for s in model.sensors() {
        let pose = links[s.link] * s.pose;
        let n = pose.rotation * Vector3::z();
        let mut misses = 0;
        for a in 0..7 {
            for b in 0..7 {
                let u = -0.9 + 1.8 * a as f64 / 6.0;
                let v = -0.9 + 1.8 * b as f64 / 6.0;
                let p = pose
                    * Point3::new(u * s.half_extents.x, v * s.half_extents.y, s.half_extents.z);
                let ray = Ray::new(point_to_rapier(&(p + n * 0.03)), vec_to_rapier(&(-n)));
                let first = robot
                    .iter()
                    .filter_map(|(r, c)| {
                        c.shape()
                            .cast_ray(c.position(), &ray, 0.032, true)
                            .map(|t| (t, *r))
                    })
                    .min_by(|x, y| x.0.total_cmp(&y.0));
                let ok = match first {
                    Some((_, RobotCollider::Pad(j))) => model.sensors()[j].group == s.group,
                    _ => false,
                };
                if !ok {
                    misses += 1;
                }
            }
        }
        if misses > 0 {
            bad.push((s.name.clone(), misses));
        }
    }
    bad
}

#[test]
fn pads_are_outermost_at_rest_and_in_the_embrace() {
    let model = RobotModel::builtin().unwrap();
    let rest = model.rest_q();
    let mut hug = rest.clone();
    let right = mirror_arm_q(&robots::EMBRACE_LEFT);
    for i in 0..7 {
        hug[model.arm_dofs(Side::Left)[i]] = robots::EMBRACE_LEFT[i];
        hug[model.arm_dofs(Side::Right)[i]] = right[i];
    }
    let at_rest = uncovered(&model, &rest);
    let at_hug = uncovered(&model, &hug);
    assert!(
        at_rest.is_empty() && at_hug.is_empty(),
        "rays missing the pad (of 49):\nrest {at_rest:?}\nembrace {at_hug:?}"
    );
}
