//! Bare robot world (torso + two Panda multibody arms + 61 pads, no partner): cost of
//! one physics step and of one 30 Hz sample (8 steps + pad forces + sensor model).
//! Real-time factor = (1/240 s) / step time.

use criterion::{Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robots::RobotModel;
use sim::robot::{RobotWorld, SimConfig};
use sim::sensor::{SensorConfig, SensorModel};

fn model() -> RobotModel {
    match RobotModel::builtin() {
        Ok(m) => m,
        Err(e) => panic!("builtin robot model: {e}"),
    }
}

fn world(model: &RobotModel, iterations: usize) -> RobotWorld {
    let cfg = SimConfig {
        solver_iterations: iterations,
        ..SimConfig::default()
    };
    match RobotWorld::new(model, &cfg) {
        Ok(w) => w,
        Err(e) => panic!("robot world: {e}"),
    }
}

fn step(c: &mut Criterion) {
    let model = model();
    for iterations in [4, 2] {
        let mut w = world(&model, iterations);
        // Swing the arms so the motors work (a static world would be cheaper than use).
        let mut t = [0.0; 12];
        for (k, d) in model.commanded_dofs().iter().enumerate() {
            t[k] = model.rest_q()[*d] + if k % 6 == 0 { -0.5 } else { 0.0 };
        }
        if let Err(e) = w.set_targets(&t) {
            panic!("targets: {e}");
        }
        c.bench_function(&format!("world_step_bare_{iterations}_iterations"), |b| {
            b.iter(|| w.step())
        });
    }
}

fn sample(c: &mut Criterion) {
    let model = model();
    let mut w = world(&model, 4);
    let mut sensors = match SensorModel::new(&model, &SensorConfig::default()) {
        Ok(s) => s,
        Err(e) => panic!("sensor model: {e}"),
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    c.bench_function("world_sample_bare_8_steps_and_sensors", |b| {
        b.iter(|| {
            for _ in 0..sim::conventions::SUBSTEPS {
                w.step();
            }
            let f = w.take_mean_pad_forces();
            sensors.read(&f, &w.q(), &mut rng)
        })
    });
}

criterion_group!(benches, step, sample);
criterion_main!(benches);
