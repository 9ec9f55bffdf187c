//! FK against the Panda's modified DH parameters, Jacobians against finite differences.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use robots::{RobotModel, Side};

/// Craig's modified DH: a, d, α per joint (Franka's table), transform Rx(α)·Tx(a)·Rz(θ)·Tz(d).
const DH: [(f64, f64, f64); 8] = [
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -FRAC_PI_2),
    (0.0, 0.316, FRAC_PI_2),
    (0.0825, 0.0, FRAC_PI_2),
    (-0.0825, 0.384, -FRAC_PI_2),
    (0.0, 0.0, FRAC_PI_2),
    (0.088, 0.0, FRAC_PI_2),
    (0.0, 0.107, 0.0), // flange, θ = 0
];

fn dh(a: f64, d: f64, alpha: f64, theta: f64) -> Isometry3<f64> {
    let rx = Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha),
    );
    let tx = Isometry3::translation(a, 0.0, 0.0);
    let rz = Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta),
    );
    let tz = Isometry3::translation(0.0, 0.0, d);
    rx * tx * rz * tz
}

/// Frames 1..7 and the flange in the arm base frame.
fn dh_chain(q: &[f64; 7]) -> Vec<Isometry3<f64>> {
    let mut t = Isometry3::identity();
    let mut out = Vec::new();
    for (i, (a, d, alpha)) in DH.iter().enumerate() {
        let theta = if i < 7 { q[i] } else { 0.0 };
        t *= dh(*a, *d, *alpha, theta);
        out.push(t);
    }
    out
}

fn set_arm(model: &RobotModel, q: &mut [f64], side: Side, arm: &[f64; 7]) {
    for (i, d) in model.arm_dofs(side).iter().enumerate() {
        q[*d] = arm[i];
    }
}

/// Link poses of one arm relative to its base link0, from the model's FK.
fn arm_in_base(model: &RobotModel, q: &[f64], side: Side) -> Vec<Isometry3<f64>> {
    let poses = model.link_poses(q).unwrap();
    let idx = |i: usize| {
        model
            .link_index(&format!("{}_link{i}", side.name()))
            .unwrap()
    };
    let base = poses[idx(0)];
    (1..=7).map(|i| base.inverse() * poses[idx(i)]).collect()
}

fn assert_iso_close(a: &Isometry3<f64>, b: &Isometry3<f64>, tol: f64, what: &str) {
    let dt = (a.translation.vector - b.translation.vector).norm();
    let dr = a.rotation.angle_to(&b.rotation);
    assert!(
        dt < tol && dr < tol,
        "{what}: Δt = {dt:e} m, Δr = {dr:e} rad\n{a:?}\n{b:?}"
    );
}

#[test]
fn all_zero_flange_is_franka_check_value() {
    let model = RobotModel::builtin().unwrap();
    let q = vec![0.0; model.dof()];
    for side in Side::ALL {
        let link7 = arm_in_base(&model, &q, side)[6];
        let flange = link7 * Point3::new(0.0, 0.0, 0.107);
        assert!(
            (flange - Point3::new(0.088, 0.0, 0.926)).norm() < 1e-6,
            "{side:?}: {flange}"
        );
    }
}

#[test]
fn fk_matches_modified_dh() {
    let model = RobotModel::builtin().unwrap();
    let configs = [
        [0.3, -0.7, 1.1, -2.0, 0.5, 1.8, -0.9],
        [-1.45, 1.5, 0.0, -1.0, 0.0, 2.2, 0.0],
        [2.5, 1.7, -2.8, -0.1, 2.8, 3.7, 2.8],
    ];
    for arm in &configs {
        for side in Side::ALL {
            let mut q = model.rest_q();
            set_arm(&model, &mut q, side, arm);
            let ours = arm_in_base(&model, &q, side);
            let theirs = dh_chain(arm);
            for i in 0..7 {
                assert_iso_close(
                    &ours[i],
                    &theirs[i],
                    1e-6,
                    &format!("{side:?} link{}", i + 1),
                );
            }
        }
    }
}

#[test]
fn jacobian_matches_finite_differences() {
    let model = RobotModel::builtin().unwrap();
    let mut q = model.rest_q();
    set_arm(
        &model,
        &mut q,
        Side::Left,
        &[0.3, -0.7, 1.1, -2.0, 0.5, 1.8, -0.9],
    );
    set_arm(
        &model,
        &mut q,
        Side::Right,
        &[-0.4, 1.2, 0.3, -1.1, -0.6, 2.4, 0.7],
    );
    let h = 1e-6;
    for (link, p) in [
        ("left_link7", Point3::new(0.01, -0.02, 0.15)),
        ("right_link5", Point3::new(0.1, 0.0, -0.2)),
        ("torso", Point3::new(0.1, 0.0, 1.0)),
    ] {
        let li = model.link_index(link).unwrap();
        let jac = model.jacobian(&q, li, &p).unwrap();
        for d in 0..model.dof() {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[d] += h;
            qm[d] -= h;
            let tp = model.link_poses(&qp).unwrap()[li];
            let tm = model.link_poses(&qm).unwrap()[li];
            let v = ((tp * p) - (tm * p)) / (2.0 * h);
            let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
            for r in 0..3 {
                assert!(
                    (jac[(r, d)] - v[r]).abs() < 1e-6,
                    "{link} lin row {r} dof {d}: {} vs {}",
                    jac[(r, d)],
                    v[r]
                );
                assert!(
                    (jac[(r + 3, d)] - w[r]).abs() < 1e-6,
                    "{link} ang row {r} dof {d}: {} vs {}",
                    jac[(r + 3, d)],
                    w[r]
                );
            }
        }
    }
}

#[test]
fn wrong_q_length_is_an_error() {
    let model = RobotModel::builtin().unwrap();
    assert!(model.link_poses(&[0.0; 13]).is_err());
    assert!(model.sensor_poses(&[0.0; 15]).is_err());
    assert!(model.jacobian(&[0.0; 3], 0, &Point3::origin()).is_err());
    assert!(model.jacobian(&[0.0; 14], 999, &Point3::origin()).is_err());
    let mut q = vec![0.0; 14];
    q[3] = f64::NAN;
    assert!(model.link_poses(&q).is_err());
}
