//! URDF → links and joints, validated (urdf-rs parses, this module checks).

use nalgebra::{Isometry3, Matrix3, Point3, Translation3, UnitQuaternion, Vector3};

use crate::channel::Side;
use crate::error::{Error, Result};
use crate::model::{Collision, DOF, Joint, JointLimits, Link, Shape};

/// Kinematic part of a model, as parsed from a URDF.
pub(crate) struct Kinematics {
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    pub joint_order: Vec<usize>,
    pub dof_joint: Vec<usize>,
    pub arm_dofs: [[usize; 7]; 2],
    pub root: usize,
}

fn invalid(file: &str, element: impl Into<String>, reason: impl Into<String>) -> Error {
    Error::Invalid {
        file: file.to_string(),
        element: element.into(),
        reason: reason.into(),
    }
}

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// URDF pose (xyz, rpy = fixed-axis roll-pitch-yaw) → isometry, rejecting NaN/inf.
fn pose(p: &urdf_rs::Pose, file: &str, element: &str) -> Result<Isometry3<f64>> {
    if !finite3(&p.xyz.0) {
        return Err(invalid(
            file,
            element,
            format!("origin xyz {:?} is not finite", p.xyz.0),
        ));
    }
    if !finite3(&p.rpy.0) {
        return Err(invalid(
            file,
            element,
            format!("origin rpy {:?} is not finite", p.rpy.0),
        ));
    }
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Ok(Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, ya),
    ))
}

fn collision(c: &urdf_rs::Collision, file: &str, element: &str) -> Result<Collision> {
    let origin = pose(&c.origin, file, element)?;
    let positive = |v: f64| v.is_finite() && v > 0.0;
    let shape = match &c.geometry {
        urdf_rs::Geometry::Capsule { radius, length } => {
            if !(positive(*radius) && length.is_finite() && *length >= 0.0) {
                return Err(invalid(
                    file,
                    element,
                    "capsule radius must be > 0 and length ≥ 0, finite",
                ));
            }
            Shape::Capsule {
                radius: *radius,
                half_length: length / 2.0,
            }
        }
        urdf_rs::Geometry::Sphere { radius } => {
            if !positive(*radius) {
                return Err(invalid(
                    file,
                    element,
                    "sphere radius must be finite and > 0",
                ));
            }
            Shape::Capsule {
                radius: *radius,
                half_length: 0.0,
            }
        }
        urdf_rs::Geometry::Box { size } => {
            if !size.0.iter().all(|s| positive(*s)) {
                return Err(invalid(
                    file,
                    element,
                    format!("box size {:?} must be finite and > 0", size.0),
                ));
            }
            Shape::Box {
                half_extents: Vector3::new(size.0[0], size.0[1], size.0[2]) / 2.0,
            }
        }
        other => {
            return Err(invalid(
                file,
                element,
                format!("unsupported collision geometry {other:?} (use capsule, sphere or box)"),
            ));
        }
    };
    Ok(Collision { origin, shape })
}

fn link(l: &urdf_rs::Link, file: &str) -> Result<Link> {
    let el = format!("link `{}`", l.name);
    let i = &l.inertial;
    let com_pose = pose(&i.origin, file, &format!("{el} inertial"))?;
    let m = i.mass.value;
    if !(m.is_finite() && m >= 0.0) {
        return Err(invalid(
            file,
            format!("{el} inertial mass"),
            format!("mass {m} must be finite and ≥ 0"),
        ));
    }
    let t = &i.inertia;
    let local = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    if local.iter().any(|v| !v.is_finite()) {
        return Err(invalid(
            file,
            format!("{el} inertial inertia"),
            "inertia is not finite",
        ));
    }
    if m > 0.0 && (t.ixx <= 0.0 || t.iyy <= 0.0 || t.izz <= 0.0) {
        return Err(invalid(
            file,
            format!("{el} inertial inertia"),
            "diagonal must be > 0 for a massive link",
        ));
    }
    let r = com_pose.rotation.to_rotation_matrix();
    let inertia = r.matrix() * local * r.matrix().transpose();
    let collisions = l
        .collision
        .iter()
        .enumerate()
        .map(|(k, c)| collision(c, file, &format!("{el} collision {k}")))
        .collect::<Result<Vec<_>>>()?;
    Ok(Link {
        name: l.name.clone(),
        mass: m,
        com: Point3::from(com_pose.translation.vector),
        inertia,
        collisions,
        parent_joint: None,
    })
}

pub(crate) fn parse(text: &str, file: &str) -> Result<Kinematics> {
    let robot =
        urdf_rs::read_from_string(text).map_err(|e| invalid(file, "robot", e.to_string()))?;
    if robot.links.is_empty() {
        return Err(invalid(file, "robot", "no links"));
    }
    let mut links = robot
        .links
        .iter()
        .map(|l| link(l, file))
        .collect::<Result<Vec<_>>>()?;
    for (i, l) in links.iter().enumerate() {
        if links[..i].iter().any(|o| o.name == l.name) {
            return Err(invalid(
                file,
                format!("link `{}`", l.name),
                "duplicate link name",
            ));
        }
    }
    let names: Vec<String> = links.iter().map(|l| l.name.clone()).collect();
    let find = |name: &str| names.iter().position(|l| l == name);

    let mut joints = Vec::with_capacity(robot.joints.len());
    for (k, j) in robot.joints.iter().enumerate() {
        let el = format!("joint `{}`", j.name);
        if robot.joints[..k].iter().any(|o| o.name == j.name) {
            return Err(invalid(file, el, "duplicate joint name"));
        }
        let parent = find(&j.parent.link).ok_or_else(|| {
            invalid(
                file,
                format!("{el} parent"),
                format!("unknown link `{}`", j.parent.link),
            )
        })?;
        let child = find(&j.child.link).ok_or_else(|| {
            invalid(
                file,
                format!("{el} child"),
                format!("unknown link `{}`", j.child.link),
            )
        })?;
        if parent == child {
            return Err(invalid(file, el, "parent and child are the same link"));
        }
        let origin = pose(&j.origin, file, &format!("{el} origin"))?;
        let (axis, limits) = match j.joint_type {
            urdf_rs::JointType::Fixed => (Vector3::z(), None),
            urdf_rs::JointType::Revolute => {
                let a = Vector3::new(j.axis.xyz.0[0], j.axis.xyz.0[1], j.axis.xyz.0[2]);
                let n = a.norm();
                if !(n.is_finite() && n > 1e-9) {
                    return Err(invalid(
                        file,
                        format!("{el} axis"),
                        format!("axis {:?} is not a finite non-zero vector", j.axis.xyz.0),
                    ));
                }
                let l = &j.limit;
                let ok = [l.lower, l.upper, l.velocity, l.effort]
                    .iter()
                    .all(|v| v.is_finite())
                    && l.lower <= l.upper
                    && l.velocity > 0.0
                    && l.effort > 0.0;
                if !ok {
                    return Err(invalid(
                        file,
                        format!("{el} limit"),
                        format!(
                            "need finite lower ≤ upper, velocity > 0, effort > 0 (got {} {} {} {})",
                            l.lower, l.upper, l.velocity, l.effort
                        ),
                    ));
                }
                let lim = JointLimits {
                    lower: l.lower,
                    upper: l.upper,
                    velocity: l.velocity,
                    effort: l.effort,
                };
                (a / n, Some(lim))
            }
            ref other => {
                return Err(invalid(
                    file,
                    el,
                    format!("unsupported joint type {other:?} (use revolute or fixed)"),
                ));
            }
        };
        if links[child].parent_joint.is_some() {
            return Err(invalid(
                file,
                format!("{el} child"),
                format!("link `{}` has two parent joints", j.child.link),
            ));
        }
        links[child].parent_joint = Some(k);
        joints.push(Joint {
            name: j.name.clone(),
            parent,
            child,
            origin,
            axis,
            limits,
            dof: None,
        });
    }

    let roots: Vec<usize> = (0..links.len())
        .filter(|&i| links[i].parent_joint.is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(invalid(
                file,
                "robot",
                "no root link (the joints form a cycle)",
            ));
        }
        many => {
            let names: Vec<&str> = many.iter().map(|&i| links[i].name.as_str()).collect();
            return Err(invalid(
                file,
                "robot",
                format!("several root links {names:?}; expected one (the torso)"),
            ));
        }
    };

    // Topological order: breadth first from the root; unreachable links mean a cycle.
    let mut joint_order = Vec::with_capacity(joints.len());
    let mut frontier = vec![root];
    while let Some(l) = frontier.pop() {
        for (k, j) in joints.iter().enumerate() {
            if j.parent == l {
                joint_order.push(k);
                frontier.push(j.child);
            }
        }
        if joint_order.len() > joints.len() {
            return Err(invalid(file, "robot", "joint graph has a cycle"));
        }
    }
    if joint_order.len() != joints.len() {
        return Err(invalid(
            file,
            "robot",
            "some links are not connected to the root (cycle)",
        ));
    }

    let mut arm_dofs = [[0usize; 7]; 2];
    let mut dof_joint = Vec::with_capacity(DOF);
    for (side, slots) in Side::ALL.iter().zip(arm_dofs.iter_mut()) {
        for (i, slot) in slots.iter_mut().enumerate() {
            let name = format!("{}_joint{}", side.name(), i + 1);
            let k = joints
                .iter()
                .position(|j| j.name == name)
                .ok_or_else(|| invalid(file, format!("joint `{name}`"), "missing arm joint"))?;
            if joints[k].limits.is_none() {
                return Err(invalid(
                    file,
                    format!("joint `{name}`"),
                    "arm joint must be revolute",
                ));
            }
            *slot = dof_joint.len();
            joints[k].dof = Some(dof_joint.len());
            dof_joint.push(k);
        }
    }
    if let Some(j) = joints
        .iter()
        .find(|j| j.limits.is_some() && j.dof.is_none())
    {
        return Err(invalid(
            file,
            format!("joint `{}`", j.name),
            "revolute joint that is not one of the 14 arm joints",
        ));
    }
    Ok(Kinematics {
        links,
        joints,
        joint_order,
        dof_joint,
        arm_dofs,
        root,
    })
}
