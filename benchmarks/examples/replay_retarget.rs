//! Replays a recorded online trial's retargeter inputs open loop and prints what the
//! controller did per tick (targets, offsets, mode) over a time window.
//! `cargo run --release -p benchmarks --example replay_retarget -- EPISODE.jsonl TRACE.csv T0 T1`
//! (files from `hugbench online --trial N --record --traces`).

use std::error::Error;

use retarget::{RetargetConfig, Retargeter, TickInput};
use robots::{Channel, RobotModel};

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() != 4 {
        return Err("usage: replay_retarget EPISODE.jsonl TRACE.csv T0 T1".into());
    }
    let (t0, t1): (f64, f64) = (args[2].parse()?, args[3].parse()?);
    let episode = std::fs::read_to_string(&args[0])?;
    let frames: Vec<serde_json::Value> = episode
        .lines()
        .skip(1)
        .map(serde_json::from_str)
        .collect::<Result<_, _>>()?;
    let trace = std::fs::read_to_string(&args[1])?;
    let mut lines = trace.lines();
    let header: Vec<&str> = lines.next().ok_or("empty trace")?.split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or(format!("no column {name}"))
    };
    let ref_q: Vec<usize> = (0..12)
        .map(|i| col(&format!("ref_q{i}")))
        .collect::<Result<_, _>>()?;
    // The trace names its force columns after the channels (online traces).
    let ref_f: Vec<usize> = Channel::ALL
        .iter()
        .map(|c| col(&format!("ref_{}", c.name())))
        .collect::<Result<_, _>>()?;
    let model = RobotModel::builtin()?;
    let config = match std::env::var("RETARGET_CONFIG") {
        Ok(path) => toml::from_str(&std::fs::read_to_string(path)?)?,
        Err(_) => RetargetConfig::default(),
    };
    let mut rt = Retargeter::new(&model, config)?;
    // `RETARGET_ARM=right` prints the right arm (default: left).
    let a = match std::env::var("RETARGET_ARM").as_deref() {
        Ok("right") => 1,
        _ => 0,
    };
    let (c4, c6) = (4 * a, 6 * a);
    for (k, (row, frame)) in lines.zip(&frames).enumerate() {
        let v: Vec<f64> = row
            .split(',')
            .map(|x| x.parse().unwrap_or(f64::NAN))
            .collect();
        let q: Vec<f64> = serde_json::from_value(frame["joint_positions_rad"].clone())?;
        let raw: Vec<f64> = serde_json::from_value(frame["sensors_raw"].clone())?;
        let recorded: Vec<f64> = serde_json::from_value(frame["joint_commands_rad"].clone())?;
        let input = TickInput {
            dt: 1.0 / 30.0,
            reference_q: std::array::from_fn(|i| v[ref_q[i]]),
            reference_force: std::array::from_fn(|i| v[ref_f[i]]),
            measured: std::array::from_fn(|i| raw[i]),
            q: q.clone(),
        };
        let out = rt.tick(&input)?;
        let t = (k + 1) as f64 / 30.0;
        if t < t0 || t > t1 {
            continue;
        }
        let off = rt.offsets();
        let fo = rt.force_offsets();
        let dofs = model.commanded_dofs();
        let fmt = |a: &[f64]| {
            a.iter()
                .map(|x| format!("{x:6.3}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let lead: Vec<f64> = (c6..c6 + 6).map(|j| out.targets[j] - q[dofs[j]]).collect();
        let rec: Vec<f64> = (c6..c6 + 6).map(|j| out.targets[j] - recorded[j]).collect();
        let refl: Vec<f64> = (c6..c6 + 6)
            .map(|j| input.reference_q[j] - q[dofs[j]])
            .collect();
        println!(
            "{t:5.2} {:?} cap {} F {:?} ref {:?}\n   lead {}\n   ref-q {}\n   off {}\n   force {}\n   vs rec {}",
            out.mode[a],
            out.capped,
            &out.channel_force[c4..c4 + 4],
            input.reference_force[c4..c4 + 4]
                .iter()
                .map(|x| x.round())
                .collect::<Vec<_>>(),
            fmt(&lead),
            fmt(&refl),
            fmt(&off[c6..c6 + 6]),
            fmt(&fo[c6..c6 + 6]),
            fmt(&rec)
        );
    }
    Ok(())
}
