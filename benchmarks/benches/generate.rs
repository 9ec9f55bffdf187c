//! Generation speed and force fidelity versus physics rate and solver iterations:
//! `cargo bench -p benchmarks --bench generate` (release; about a minute).
//!
//! 1. Speed: one full demonstration episode — articulated partner (standard short
//!    hug from 2 m), 61 sensors, overhead camera, scripted operator, retargeter —
//!    on one thread; simulated seconds per second of that thread's CPU time (the
//!    real-time factor per core, robust to other load on the machine; Linux
//!    `/proc/thread-self/schedstat`) and per wall second, best of two runs.
//! 2. Fidelity of a steady squeeze: the arms close at the embrace posture on a
//!    floating 30 kg torso-sized box (free only along x), with the motors' torque
//!    budget on a ladder; after 2 s, over 1 s: mean total pad force, its jitter
//!    (standard deviation over mean) at the 30 Hz sample rate and per physics step,
//!    and whether the mean grows strictly along the ladder (monotonic response),
//!    compared with a fine reference (960 Hz, 8 iterations).
//!
//! Timing figures are wall-clock and vary with the machine and its load.

use std::time::Instant;

use rapier3d::prelude::*;
use robots::{RobotModel, Side, mirror_arm_q};
use sim::episode::{EpisodeConfig, run_episode};
use sim::partner::{Behaviour, PartnerSpec};
use sim::robot::{RobotWorld, SimConfig};

/// (physics Hz, solver iterations) compared; the default first.
const CONFIGS: [(u32, usize); 6] = [(240, 4), (240, 2), (240, 1), (120, 4), (120, 2), (480, 2)];
/// Fine reference of the squeeze: (physics Hz, solver iterations).
const REFERENCE: (u32, usize) = (960, 8);
/// Torque budgets (fraction of the Panda's) of the squeeze ladder.
const LADDER: [f64; 5] = [0.10, 0.15, 0.20, 0.25, 0.30];

fn sim_config(hz: u32, iterations: usize) -> SimConfig {
    SimConfig {
        dt_s: 1.0 / hz as f64,
        solver_iterations: iterations,
        ..SimConfig::default()
    }
}

/// CPU time of the calling thread (s), if the kernel reports it.
fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// One speed measurement of a full episode.
struct Speed {
    sim_s: f64,
    cpu_s: f64,
    wall_s: f64,
    both_arms_frames: u32,
    peak_channel_raw: f64,
}

fn episode_speed(model: &RobotModel, hz: u32, iterations: usize) -> Speed {
    let cfg = EpisodeConfig {
        sim: sim_config(hz, iterations),
        ..EpisodeConfig::default()
    };
    let (mut best_cpu, mut best_wall) = (f64::INFINITY, f64::INFINITY);
    let mut last = None;
    for _ in 0..2 {
        let (t0, c0) = (Instant::now(), thread_cpu_s());
        let out = run_episode(
            model,
            &PartnerSpec::default(),
            Behaviour::StandardHugShort,
            &cfg,
            1,
        )
        .expect("episode");
        let wall = t0.elapsed().as_secs_f64();
        best_wall = best_wall.min(wall);
        best_cpu = best_cpu.min(match (c0, thread_cpu_s()) {
            (Some(a), Some(b)) => b - a,
            _ => wall,
        });
        last = Some(out);
    }
    let out = last.expect("ran");
    Speed {
        sim_s: out.summary.duration_s,
        cpu_s: best_cpu,
        wall_s: best_wall,
        both_arms_frames: out.summary.both_arms_contact_frames,
        peak_channel_raw: out
            .summary
            .peak_channel_raw
            .iter()
            .cloned()
            .fold(0.0, f64::max),
    }
}

/// Steady squeeze at one torque budget: (mean N, 30 Hz jitter, per-step jitter).
fn squeeze(model: &RobotModel, hz: u32, iterations: usize, torque_scale: f64) -> (f64, f64, f64) {
    let cfg = SimConfig {
        torque_scale,
        ..sim_config(hz, iterations)
    };
    let mut w = RobotWorld::new(model, &cfg).expect("world");
    let body = w.physics.bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(Vec3::new(0.158 + 0.125 + 0.02, 0.0, 1.15))
            .gravity_scale(0.0)
            .lock_rotations()
            .enabled_translations(true, false, false)
            .linear_damping(2.0)
            .build(),
    );
    let col = ColliderBuilder::cuboid(0.125, 0.18, 0.25)
        .mass(30.0)
        .friction(0.8)
        .collision_groups(sim::conventions::partner_groups())
        .build();
    w.physics
        .colliders
        .insert_with_parent(col, body, &mut w.physics.bodies);
    let mut left = robots::EMBRACE_LEFT;
    left[3] = -1.8;
    let right = mirror_arm_q(&left);
    let mut t = model.rest_q();
    for i in 0..7 {
        t[model.arm_dofs(Side::Left)[i]] = left[i];
        t[model.arm_dofs(Side::Right)[i]] = right[i];
    }
    w.set_dof_targets(&t).expect("targets");
    let substeps = (hz / 30) as usize;
    let (settle, measure) = (2 * hz as usize, hz as usize);
    let (mut frames, mut steps) = (Vec::new(), Vec::new());
    for k in 0..settle + measure {
        w.step();
        if k >= settle {
            steps.push(w.pad_forces_n().iter().sum::<f64>());
        }
        if (k + 1) % substeps == 0 {
            let mean = w.take_mean_pad_forces();
            if k >= settle {
                frames.push(mean.iter().sum::<f64>());
            }
        }
    }
    let stats = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
        (m, sd / m.max(1e-9))
    };
    let (mean, jitter_frames) = stats(&frames);
    let (_, jitter_steps) = stats(&steps);
    (mean, jitter_frames, jitter_steps)
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument, if any, is ignored.
    let model = RobotModel::builtin().expect("model");
    println!("## Episode speed (one thread, standard short hug from 2 m, seed 1)\n");
    println!(
        "| physics Hz | solver iterations | simulated s | CPU s | × real time per core (CPU) | wall s | × real time (wall) | both-arm contact frames | peak channel raw |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (hz, it) in CONFIGS {
        let s = episode_speed(&model, hz, it);
        println!(
            "| {hz} | {it} | {:.2} | {:.3} | {:.1} | {:.3} | {:.1} | {} | {:.0} |",
            s.sim_s,
            s.cpu_s,
            s.sim_s / s.cpu_s,
            s.wall_s,
            s.sim_s / s.wall_s,
            s.both_arms_frames,
            s.peak_channel_raw
        );
    }
    println!(
        "\n## Steady squeeze (arms at the embrace on a floating 30 kg box; 1 s after 2 s settling)\n"
    );
    println!(
        "| physics Hz | solver iterations | mean total pad force N per torque budget {LADDER:?} | jitter 30 Hz % | jitter per step % | monotonic | vs {} Hz/{} % |",
        REFERENCE.0, REFERENCE.1
    );
    println!("|---:|---:|---|---:|---:|---|---:|");
    let mut reference: Option<Vec<f64>> = None;
    for (hz, it) in std::iter::once(REFERENCE).chain(CONFIGS) {
        let rows: Vec<(f64, f64, f64)> =
            LADDER.iter().map(|&s| squeeze(&model, hz, it, s)).collect();
        let means: Vec<f64> = rows.iter().map(|r| r.0).collect();
        let jf = rows.iter().map(|r| r.1).fold(0.0, f64::max);
        let js = rows.iter().map(|r| r.2).fold(0.0, f64::max);
        let monotonic = means.windows(2).all(|w| w[1] > w[0]);
        let reference = reference.get_or_insert_with(|| means.clone());
        let dev = means
            .iter()
            .zip(reference.iter())
            .map(|(m, r)| (m / r - 1.0).abs())
            .fold(0.0, f64::max);
        let list: Vec<String> = means.iter().map(|m| format!("{m:.1}")).collect();
        println!(
            "| {hz} | {it} | {} | {:.2} | {:.2} | {} | {:.1} |",
            list.join(", "),
            100.0 * jf,
            100.0 * js,
            if monotonic { "yes" } else { "NO" },
            100.0 * dev
        );
    }
    println!(
        "\n(jitter: worst over the ladder; vs the reference (first row): largest relative deviation of the mean over the ladder)"
    );
}
