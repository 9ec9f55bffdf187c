//! Writes `robots/data/hugbot.urdf` and `robots/data/hugbot_sensors.toml`.
//!
//! Run from the workspace root: `cargo run -p robots --example generate_hugbot`.
//! The committed files are the data; this program documents how they were laid out.
//!
//! Layout (world frame: z up, robot faces +x, left arm on +y):
//! - torso: 0.40 m wide (y) × 0.30 m deep (x), standing on the ground, top at 1.35 m.
//!   Lower body box z 0–0.80, upper (chest/back) box z 0.80–1.35.
//! - arm bases at (0.08, ±0.22, 1.25): base z points outward (±y), base x points down,
//!   so joint 1 swings the arm in the sagittal plane (shoulder flexion) and joint 2
//!   lifts it from sideways to down (abduction).
//! - foam: Panda coarse capsules with the radius grown by 4 cm.
//! - pads: 2 cm thick boxes whose outer faces stand 8 mm proud of the foam. On each
//!   padded arm part they form a prism circumscribing the capsule (4 faces, 5 on the
//!   upper arm), so any contact on that stretch of the arm meets a pad first; the
//!   hand's prism reaches past its end cap, so the fingertips meet its rims. Chest
//!   (3 × 4) and back (3 × 5) pads tile the front and back faces of the upper torso box.

use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt::Write;

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

const FOAM: f64 = 0.04;
const PAD_PROUD: f64 = 0.008;
const PAD_THICK: f64 = 0.02;
// x = 0.05 keeps the shoulder foam (r 0.1 about the base) behind the chest pads (x ≥ 0.15).
const SHOULDER: [f64; 3] = [0.05, 0.22, 1.25];

struct PandaJoint {
    xyz: [f64; 3],
    rpy: [f64; 3],
    lower: f64,
    upper: f64,
    vel: f64,
    effort: f64,
    mass: f64,
}

fn panda() -> [PandaJoint; 7] {
    let j = |xyz, rpy, lower, upper, vel, effort, mass| PandaJoint {
        xyz,
        rpy,
        lower,
        upper,
        vel,
        effort,
        mass,
    };
    [
        j(
            [0.0, 0.0, 0.333],
            [0.0, 0.0, 0.0],
            -2.8973,
            2.8973,
            2.175,
            87.0,
            2.7907,
        ),
        j(
            [0.0, 0.0, 0.0],
            [-FRAC_PI_2, 0.0, 0.0],
            -1.7628,
            1.7628,
            2.175,
            87.0,
            2.5420,
        ),
        j(
            [0.0, -0.316, 0.0],
            [FRAC_PI_2, 0.0, 0.0],
            -2.8973,
            2.8973,
            2.175,
            87.0,
            2.2513,
        ),
        j(
            [0.0825, 0.0, 0.0],
            [FRAC_PI_2, 0.0, 0.0],
            -3.0718,
            -0.0698,
            2.175,
            87.0,
            2.2037,
        ),
        j(
            [-0.0825, 0.384, 0.0],
            [-FRAC_PI_2, 0.0, 0.0],
            -2.8973,
            2.8973,
            2.61,
            12.0,
            2.2855,
        ),
        j(
            [0.0, 0.0, 0.0],
            [FRAC_PI_2, 0.0, 0.0],
            -0.0175,
            3.7525,
            2.61,
            12.0,
            1.353,
        ),
        j(
            [0.088, 0.0, 0.0],
            [FRAC_PI_2, 0.0, 0.0],
            -2.8973,
            2.8973,
            2.61,
            12.0,
            0.35973,
        ),
    ]
}

/// Padded capsule of link i (centre, bare radius, cylinder length along link z); index 0
/// is link0. Joint housings are spheres (length 0) no wider than the tubes they join, so
/// that no foam stands proud of a pad (rapier_notes pitfall 4): the shoulder (link2)
/// sits on the upper-arm axis, the elbow (link4) and wrist (link6) spheres are small
/// enough to stay below the neighbouring pads.
struct Cap {
    centre: [f64; 3],
    bare_radius: f64,
    length: f64,
}

fn caps() -> [Cap; 8] {
    let c = |centre, bare_radius, length| Cap {
        centre,
        bare_radius,
        length,
    };
    [
        c([-0.075, 0.0, 0.06], 0.06, 0.03),
        c([0.0, 0.0, -0.1915], 0.06, 0.283),
        c([0.0, 0.0, 0.0], 0.06, 0.0),
        // Upper arm tube (link3 origin is at elbow level, the shoulder at z = −0.316).
        c([0.0, 0.0, -0.15], 0.06, 0.20),
        c([0.0, 0.0, 0.0], 0.04, 0.0),
        // Forearm tube (link5 origin is at the wrist, the elbow at z = −0.384); its distal
        // cap ends at the wrist so the distal pads reach the wrist.
        c([0.0, 0.0, -0.205], 0.06, 0.21),
        c([0.0, 0.0, 0.0], 0.03, 0.0),
        // Padded hand (mitten) beyond the wrist housing, past the flange (0.107).
        c([0.0, 0.0, 0.175], 0.04, 0.15),
    ]
}

/// Pad stretches along link z (m): hand on link7, forearm halves on link5, upper arm on link3.
/// The hand's pads run 1 cm past the tip of its end cap (z 0.33): a hand that meets
/// the partner end-on (fingertips on the back) presses the pads' rims, not bare foam.
const HAND_PADS: (f64, f64) = (0.07, 0.34);
const FOREARM_PADS: (f64, f64, f64) = (-0.30, -0.15, 0.0);
const UPPER_ARM_PADS: (f64, f64) = (-0.21, -0.08);

fn rpy(r: &Rotation3<f64>) -> [f64; 3] {
    let (a, b, c) = UnitQuaternion::from_rotation_matrix(r).euler_angles();
    [a, b, c]
}

fn v3(v: [f64; 3]) -> String {
    format!("{:.9} {:.9} {:.9}", v[0], v[1], v[2])
}

fn inertial(out: &mut String, mass: f64, com: [f64; 3], r: f64, len: f64) {
    // Solid cylinder of the bare radius spanning the capsule.
    let l = len + 2.0 * r;
    let ixx = mass * (3.0 * r * r + l * l) / 12.0;
    let izz = mass * r * r / 2.0;
    let _ = writeln!(
        out,
        "    <inertial><origin xyz=\"{}\" rpy=\"0 0 0\"/><mass value=\"{mass:.5}\"/>\
         <inertia ixx=\"{ixx:.6}\" ixy=\"0\" ixz=\"0\" iyy=\"{ixx:.6}\" iyz=\"0\" izz=\"{izz:.6}\"/></inertial>",
        v3(com)
    );
}

struct Pad {
    name: String,
    link: String,
    xyz: [f64; 3],
    rpy: [f64; 3],
    half: [f64; 3],
    group: String,
    channel: Option<String>,
}

/// Pads forming an n-gon prism around link z over z ∈ [z0, z1], circumscribing radius `radius`.
fn prism(
    pads: &mut Vec<Pad>,
    link: &str,
    group: &str,
    n: usize,
    radius: f64,
    (z0, z1): (f64, f64),
    phase: f64,
) {
    let apothem = radius + PAD_PROUD;
    let centre_r = apothem - PAD_THICK / 2.0;
    for k in 0..n {
        let phi = phase + 2.0 * PI * k as f64 / n as f64;
        let nz = Vector3::new(phi.cos(), phi.sin(), 0.0);
        let ny = Vector3::z();
        let nx = ny.cross(&nz);
        let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[nx, ny, nz]));
        pads.push(Pad {
            name: format!("{group}_{k}"),
            link: link.to_string(),
            xyz: [centre_r * phi.cos(), centre_r * phi.sin(), (z0 + z1) / 2.0],
            rpy: rpy(&rot),
            half: [
                apothem * (PI / n as f64).tan(),
                (z1 - z0) / 2.0,
                PAD_THICK / 2.0,
            ],
            group: group.to_string(),
            channel: Some(group.to_string()),
        });
    }
}

/// Grid of pads on a torso face at x = `x_face` with outward normal ±x.
fn grid(pads: &mut Vec<Pad>, prefix: &str, x_face: f64, sign: f64, rows: usize, z0: f64, z1: f64) {
    let cols = [("left", 0.2 / 1.5), ("centre", 0.0), ("right", -0.2 / 1.5)];
    let width = 0.4 / 3.0;
    let height = (z1 - z0) / rows as f64;
    // Pad +z = sign·x; pad +y = world z; pad +x = y × z.
    let nz = Vector3::new(sign, 0.0, 0.0);
    let ny = Vector3::z();
    let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[ny.cross(&nz), ny, nz]));
    for (col, y) in cols {
        let group = format!("{prefix}_{col}");
        for r in 0..rows {
            pads.push(Pad {
                name: format!("{group}_{r}"),
                link: "torso".into(),
                xyz: [
                    x_face + sign * (PAD_PROUD - PAD_THICK / 2.0),
                    y,
                    z0 + height * (r as f64 + 0.5),
                ],
                rpy: rpy(&rot),
                half: [width / 2.0, height / 2.0, PAD_THICK / 2.0],
                group: group.clone(),
                channel: None,
            });
        }
    }
}

fn main() -> std::io::Result<()> {
    let mut u = String::new();
    u.push_str("<?xml version=\"1.0\"?>\n<!-- Generated by robots/examples/generate_hugbot.rs: torso + two padded Franka Panda arms. -->\n");
    u.push_str("<robot name=\"hugbot\">\n");
    u.push_str("  <link name=\"torso\">\n");
    u.push_str("    <inertial><origin xyz=\"0 0 0.8\" rpy=\"0 0 0\"/><mass value=\"40\"/><inertia ixx=\"6.5\" ixy=\"0\" ixz=\"0\" iyy=\"6.4\" iyz=\"0\" izz=\"0.8\"/></inertial>\n");
    u.push_str("    <collision><origin xyz=\"0 0 0.4\" rpy=\"0 0 0\"/><geometry><box size=\"0.3 0.4 0.8\"/></geometry></collision>\n");
    u.push_str("    <collision><origin xyz=\"0 0 1.075\" rpy=\"0 0 0\"/><geometry><box size=\"0.3 0.4 0.55\"/></geometry></collision>\n");
    u.push_str("  </link>\n");

    let mut pads = Vec::new();
    for (side, sy) in [("left", 1.0), ("right", -1.0)] {
        // Base frame columns (x, y, z) in world: x = −z_w, z = ±y_w, y = z × x.
        let bx = Vector3::new(0.0, 0.0, -1.0);
        let bz = Vector3::new(0.0, sy, 0.0);
        let by = bz.cross(&bx);
        let base = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[bx, by, bz]));
        let _ = writeln!(
            u,
            "  <joint name=\"{side}_joint_base\" type=\"fixed\"><parent link=\"torso\"/><child link=\"{side}_link0\"/><origin xyz=\"{}\" rpy=\"{}\"/></joint>",
            v3([SHOULDER[0], sy * SHOULDER[1], SHOULDER[2]]),
            v3(rpy(&base))
        );
        let joints = panda();
        let all_caps = caps();
        for (i, cap) in all_caps.iter().enumerate() {
            let mass = if i == 0 { 2.3966 } else { joints[i - 1].mass };
            let _ = writeln!(u, "  <link name=\"{side}_link{i}\">");
            inertial(&mut u, mass, cap.centre, cap.bare_radius, cap.length);
            let _ = writeln!(
                u,
                "    <collision><origin xyz=\"{}\" rpy=\"0 0 0\"/><geometry><capsule radius=\"{:.4}\" length=\"{:.4}\"/></geometry></collision>",
                v3(cap.centre),
                cap.bare_radius + FOAM,
                cap.length
            );
            u.push_str("  </link>\n");
            if i >= 1 {
                let j = &joints[i - 1];
                let _ = writeln!(
                    u,
                    "  <joint name=\"{side}_joint{i}\" type=\"revolute\"><parent link=\"{side}_link{}\"/><child link=\"{side}_link{i}\"/>\
                     <origin xyz=\"{}\" rpy=\"{}\"/><axis xyz=\"0 0 1\"/>\
                     <limit lower=\"{}\" upper=\"{}\" velocity=\"{}\" effort=\"{}\"/></joint>",
                    i - 1,
                    v3(j.xyz),
                    v3(j.rpy),
                    j.lower,
                    j.upper,
                    j.vel,
                    j.effort
                );
            }
        }
        let c = caps();
        let r = |k: usize| c[k].bare_radius + FOAM;
        let (f0, fm, f1) = FOREARM_PADS;
        prism(
            &mut pads,
            &format!("{side}_link7"),
            &format!("{side}_hand"),
            4,
            r(7),
            HAND_PADS,
            0.0,
        );
        prism(
            &mut pads,
            &format!("{side}_link5"),
            &format!("{side}_forearm_distal"),
            4,
            r(5),
            (fm, f1),
            0.0,
        );
        prism(
            &mut pads,
            &format!("{side}_link5"),
            &format!("{side}_forearm_proximal"),
            4,
            r(5),
            (f0, fm),
            0.0,
        );
        prism(
            &mut pads,
            &format!("{side}_link3"),
            &format!("{side}_upper_arm"),
            5,
            r(3),
            UPPER_ARM_PADS,
            0.0,
        );
    }
    u.push_str("</robot>\n");
    grid(&mut pads, "chest", 0.15, 1.0, 4, 0.80, 1.35);
    grid(&mut pads, "back", -0.15, -1.0, 5, 0.80, 1.35);

    let mut groups: Vec<String> = Vec::new();
    for p in &pads {
        if !groups.contains(&p.group) {
            groups.push(p.group.clone());
        }
    }
    let mut m = String::new();
    let _ = writeln!(
        m,
        "# Generated by robots/examples/generate_hugbot.rs. 61 force-sensing pads."
    );
    let _ = writeln!(
        m,
        "# Pad pose in its link frame (URDF rpy); pad local +z is the outward normal; sizes in m."
    );
    let _ = writeln!(m, "count = {}", pads.len());
    let quoted: Vec<String> = groups.iter().map(|g| format!("\"{g}\"")).collect();
    let _ = writeln!(m, "groups = [{}]", quoted.join(", "));
    for p in &pads {
        let f = |v: [f64; 3]| format!("[{:.9}, {:.9}, {:.9}]", v[0], v[1], v[2]);
        let _ = writeln!(
            m,
            "\n[[sensor]]\nname = \"{}\"\nlink = \"{}\"\nxyz = {}\nrpy = {}\nhalf_extents = {}\ngroup = \"{}\"",
            p.name,
            p.link,
            f(p.xyz),
            f(p.rpy),
            f(p.half),
            p.group
        );
        if let Some(c) = &p.channel {
            let _ = writeln!(m, "channel = \"{c}\"");
        }
    }
    std::fs::write("robots/data/hugbot.urdf", u)?;
    std::fs::write("robots/data/hugbot_sensors.toml", m)?;
    println!("wrote {} sensors in {} groups", pads.len(), groups.len());
    Ok(())
}
