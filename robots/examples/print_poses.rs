//! Prints link origins of the built-in robot for a left-arm configuration given on the
//! command line (7 angles, rad; the right arm mirrors it). Default: the rest pose.
//! `cargo run -p robots --example print_poses -- -1.4 1.5 0 -1.2 0 2.5 0`

use robots::{RobotModel, Side, mirror_arm_q};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = RobotModel::builtin()?;
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse())
        .collect::<Result<_, _>>()?;
    let mut q = model.rest_q();
    if args.len() == 7 {
        let mut left = [0.0; 7];
        left.copy_from_slice(&args);
        let right = mirror_arm_q(&left);
        for i in 0..7 {
            q[model.arm_dofs(Side::Left)[i]] = left[i];
            q[model.arm_dofs(Side::Right)[i]] = right[i];
        }
    }
    let poses = model.link_poses(&q)?;
    for (l, p) in model.links().iter().zip(&poses) {
        let t = p.translation.vector;
        println!("{:<14} {:>7.3} {:>7.3} {:>7.3}", l.name, t.x, t.y, t.z);
    }
    let sp = model.sensor_poses(&q)?;
    for (s, p) in model.sensors().iter().zip(&sp) {
        let t = p.translation.vector;
        let n = p.rotation * nalgebra::Vector3::z();
        println!(
            "{:<24} {:>7.3} {:>7.3} {:>7.3}  n {:>6.2} {:>6.2} {:>6.2}",
            s.name, t.x, t.y, t.z, n.x, n.y, n.z
        );
    }
    Ok(())
}
