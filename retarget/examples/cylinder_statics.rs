//! Static reach of the cylinder rig (`tests/tests/retarget_cylinder.rs`): for each
//! diameter, searches left-arm postures (joints 1–6, joint 7 at 0, right arm mirrored)
//! in which the hand and the distal forearm both touch the cylinder, no other part of
//! the arm is inside it and the hands' padded capsules stay `min_hand_distance_m`
//! apart — both as held and as commanded (the targets lead the held posture by the
//! motors' push, and the controller's hand check judges the targets) — and reports
//! the least joint-torque share (|τ_j| / the sim's torque limit, `torque_scale` ×
//! Panda effort) that holding `FORCE_N` on each of the two contacts takes, without
//! friction. A share above 1 means the posture found needs more than the motors have.
//!
//! `cargo run --release -p retarget --example cylinder_statics [FORCE_N] [TORQUE_SCALE] [WINDOW_RAD]`
//! (defaults 15 N, 0.25, the whole joint range; WINDOW_RAD limits the search to
//! ± that much of the rig's closing reference embrace). Measured (session 22): the
//! whole range gives 0.25 / 0.26 / 0.21 on 0.25 / 0.35 / 0.45 m, ±0.3 rad of the
//! closing reference 0.45 / 0.52 / 0.58 (held hands 0.14 / 0.28 / 0.40 m apart,
//! commanded 0.07 / 0.19 / 0.29 m): holding 15 N on both parts is within the
//! motors and the hand check on every size. It prints each joint's share too. A rig
//! channel reading 50 raw carries more than 15 N, though: its most loaded pad reads
//! 15 N, and its pads together carry 22–31 N (session 23). At 25 N the least shares
//! within ±0.3 rad are 0.75 / 0.87 / 0.96, on joints 2 and 3 (whole range 0.38 /
//! 0.43 / 0.36).

use nalgebra::{Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use retarget::hands::{self, HandShape};
use robots::{ArmPart, Channel, RobotModel, Side, mirror_arm_q};

const DIAMETERS: [f64; 3] = [0.25, 0.35, 0.45];
/// Gap between the chest pads' surface and the cylinder's front (m), as in the rig.
const CHEST_GAP_M: f64 = 0.03;
/// Contact tolerance (m): a touching pad's deepest point lies within this of the
/// surface; no other part goes deeper than this into the cylinder.
const TOL_M: f64 = 0.005;
const MIN_HAND_DISTANCE_M: f64 = 0.02;
/// `sim::robot::SimConfig::kp_per_torque` (1/rad): motor stiffness per unit of torque.
const KP_PER_TORQUE: f64 = 10.0;
/// The rig's closing reference embrace (left arm, joints 1–6).
const CLOSING_LEFT: [f64; 6] = [-0.5, 1.68, -0.85, -1.6, -0.26, 2.0];
const STARTS: usize = 3000;
const ITERS: usize = 400;

struct Rig {
    model: RobotModel,
    left: [usize; 7],
    right: [usize; 7],
    lower: [f64; 6],
    upper: [f64; 6],
    torque: [f64; 7],
    hands: [HandShape; 2],
    /// Left-arm pads: (link, sample points on the outer face in the link frame, part).
    pads: Vec<(usize, Vec<Point3<f64>>, ArmPart)>,
    /// Left-arm capsules: (link, a, b, radius) in the link frame.
    capsules: Vec<(usize, Point3<f64>, Point3<f64>, f64)>,
    chest_front: f64,
}

struct Eval {
    cost: f64,
    share: f64,
    /// |τ_j| / torque limit per joint (1–7).
    shares: [f64; 7],
    feasible: bool,
    /// Hands' clearance held and commanded (m).
    clearance: [f64; 2],
}

impl Rig {
    fn new(torque_scale: f64) -> Self {
        let model = RobotModel::builtin().expect("built-in model");
        let left = model.arm_dofs(Side::Left);
        let right = model.arm_dofs(Side::Right);
        let lower = std::array::from_fn(|k| model.limits(left[k]).lower);
        let upper = std::array::from_fn(|k| model.limits(left[k]).upper);
        let torque = std::array::from_fn(|k| model.limits(left[k]).effort * torque_scale);
        let hands = [0, 4].map(|c| {
            let link = model.sensors()[model.channel_sensors(Channel::ALL[c])[0]].link;
            HandShape::of_link(&model, link, Point3::origin())
        });
        let mut pads = Vec::new();
        for ch in Channel::ALL.iter().filter(|c| c.side == Side::Left) {
            for s in model.channel_sensors(*ch) {
                let spec = &model.sensors()[s];
                let h = spec.half_extents;
                let mut pts = Vec::new();
                for i in 0..5 {
                    for j in 0..3 {
                        let x = -h.x + 2.0 * h.x * i as f64 / 4.0;
                        let y = -h.y + 2.0 * h.y * j as f64 / 2.0;
                        pts.push(spec.pose * Point3::new(x, y, h.z));
                    }
                }
                pads.push((spec.link, pts, ch.part));
            }
        }
        let mut capsules = Vec::new();
        for (l, link) in model.links().iter().enumerate() {
            if !link.name.starts_with("left_link") || link.name == "left_link0" {
                continue;
            }
            for (a, b, radius) in link.collisions.iter().filter_map(|c| c.capsule_segment()) {
                capsules.push((l, a, b, radius));
            }
        }
        let chest_front = model
            .sensors()
            .iter()
            .filter(|s| model.groups()[s.group].starts_with("chest"))
            .map(|s| (s.pose * Point3::new(0.0, 0.0, s.half_extents.z)).x)
            .fold(f64::NEG_INFINITY, f64::max);
        Self {
            model,
            left,
            right,
            lower,
            upper,
            torque,
            hands,
            pads,
            capsules,
            chest_front,
        }
    }

    fn full_q(&self, q6: &[f64; 6]) -> Vec<f64> {
        let mut l = [0.0; 7];
        l[..6].copy_from_slice(q6);
        let r = mirror_arm_q(&l);
        let mut q = self.model.rest_q();
        for i in 0..7 {
            q[self.left[i]] = l[i];
            q[self.right[i]] = r[i];
        }
        q
    }

    fn eval(&self, q6: &[f64; 6], diameter: f64, force: f64) -> Eval {
        let radius = diameter / 2.0;
        let ax = self.chest_front + CHEST_GAP_M + radius;
        let q = self.full_q(q6);
        let poses = self.model.link_poses(&q).expect("poses");
        let gap = |p: &Point3<f64>| (p.x - ax).hypot(p.y) - radius;
        let mut pen = 0.0;
        // Deepest point of each touching part; every other part stays outside.
        let mut best: [Option<(f64, usize, Point3<f64>)>; 2] = [None, None];
        for (link, pts, part) in &self.pads {
            let slot = match part {
                ArmPart::Hand => Some(0),
                ArmPart::ForearmDistal => Some(1),
                _ => None,
            };
            for p in pts {
                let w = poses[*link] * p;
                let g = gap(&w);
                if let Some(s) = slot {
                    if best[s].is_none_or(|(bg, _, _)| g < bg) {
                        best[s] = Some((g, *link, *p));
                    }
                } else {
                    pen += (-TOL_M - g).max(0.0);
                }
            }
        }
        for (link, a, b, r) in &self.capsules {
            for k in 0..=10 {
                let p = poses[*link] * (a + (b - a) * (k as f64 / 10.0));
                pen += (-TOL_M - (gap(&p) - r)).max(0.0);
            }
        }
        let mut tau = [0.0; 7];
        for (g, link, p) in best.iter().flatten() {
            // Touch: the deepest point within [−TOL, 0].
            pen += (g - 0.0).max(0.0) + (-TOL_M - g).max(0.0);
            let w = poses[*link] * p;
            let n = Vector3::new(w.x - ax, w.y, 0.0).normalize();
            let jac = self.model.jacobian(&q, *link, p).expect("jacobian");
            // The cylinder pushes the pad out along n with `force`; the motors hold it.
            for (k, t) in tau.iter_mut().enumerate() {
                let col = jac.fixed_view::<3, 1>(0, self.left[k]);
                *t += force * col.dot(&n);
            }
        }
        let clearance = hands::clearance(&self.hands[0], &self.hands[1], &poses);
        pen += (MIN_HAND_DISTANCE_M - clearance).max(0.0);
        // The controller's hand check judges the commanded hands: the targets lead the
        // held posture by the motors' push, −τ / kp (kp = torque limit × the sim's
        // `kp_per_torque`), so those must keep the minimum too.
        let commanded: [f64; 6] =
            std::array::from_fn(|k| q6[k] - tau[k] / (self.torque[k] * KP_PER_TORQUE));
        let commanded_poses = self
            .model
            .link_poses(&self.full_q(&commanded))
            .expect("poses");
        let commanded_clearance =
            hands::clearance(&self.hands[0], &self.hands[1], &commanded_poses);
        pen += (MIN_HAND_DISTANCE_M - commanded_clearance).max(0.0);
        let share = tau
            .iter()
            .zip(&self.torque)
            .map(|(t, m)| t.abs() / m)
            .fold(0.0, f64::max);
        let feasible = pen == 0.0;
        let shares = std::array::from_fn(|k| tau[k].abs() / self.torque[k]);
        Eval {
            cost: share + 1000.0 * pen,
            share,
            shares,
            feasible,
            clearance: [clearance, commanded_clearance],
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    // Positional numbers, each optional: a malformed one is an error, not a default.
    let arg = |i: usize, name: &str| -> Option<f64> {
        let a = args.get(i)?;
        match a.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => Some(v),
            _ => {
                eprintln!("cylinder_statics: {name} must be a positive number, got {a:?}");
                std::process::exit(2);
            }
        }
    };
    let force = arg(1, "FORCE_N").unwrap_or(15.0);
    let scale = arg(2, "TORQUE_SCALE").unwrap_or(0.25);
    let mut rig = Rig::new(scale);
    // Optional third argument: search within ± this many rad of the rig's closing
    // reference embrace (`CLOSING_LEFT`) instead of the whole joint range.
    if let Some(w) = arg(3, "WINDOW_RAD") {
        for (k, c) in CLOSING_LEFT.iter().enumerate() {
            rig.lower[k] = rig.lower[k].max(c - w);
            rig.upper[k] = rig.upper[k].min(c + w);
        }
        println!("within ±{w} rad of the closing reference {CLOSING_LEFT:?}");
    }
    println!("force {force} N on hand and distal forearm; torque scale {scale}");
    for d in DIAMETERS {
        let mut rng = ChaCha8Rng::seed_from_u64(0x0574_71c5);
        let mut best: Option<([f64; 6], Eval)> = None;
        for _ in 0..STARTS {
            let mut q: [f64; 6] =
                std::array::from_fn(|k| rng.random_range(rig.lower[k]..=rig.upper[k]));
            let mut e = rig.eval(&q, d, force);
            let mut step = 0.3;
            for it in 0..ITERS {
                let k = it % 6;
                let cand_v = q[k] + rng.random_range(-step..=step);
                let mut c = q;
                c[k] = cand_v.clamp(rig.lower[k], rig.upper[k]);
                let ce = rig.eval(&c, d, force);
                if ce.cost < e.cost {
                    q = c;
                    e = ce;
                }
                if it % 60 == 59 {
                    step *= 0.6;
                }
            }
            if e.feasible && best.as_ref().is_none_or(|(_, b)| e.share < b.share) {
                best = Some((q, e));
            }
        }
        match best {
            Some((q, e)) => {
                let (s, [held, commanded]) = (e.share, e.clearance);
                let r: Vec<String> = q.iter().map(|v| format!("{v:.2}")).collect();
                let j: Vec<String> = e.shares.iter().map(|v| format!("{v:.2}")).collect();
                println!(
                    "{d} m: least torque share {s:.2} at left q [{}] (joints 1–7: {}); hands {held:.3} m apart, commanded {commanded:.3} m",
                    r.join(", "),
                    j.join(", ")
                );
            }
            None => println!("{d} m: no posture found touching with both parts"),
        }
    }
}
