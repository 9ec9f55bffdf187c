//! Cost of one controller tick in the worst ordinary case: every channel has a
//! reference force and every pad reads something, so all 8 task rows and all pad
//! Jacobians are built.

use criterion::{Criterion, criterion_group, criterion_main};
use retarget::{RetargetConfig, Retargeter, SENSOR_COUNT, TickInput};
use robots::RobotModel;

fn tick(c: &mut Criterion) {
    let model = match RobotModel::builtin() {
        Ok(m) => m,
        Err(e) => panic!("builtin robot model: {e}"),
    };
    let q = model.rest_q();
    let mut reference_q = [0.0; 12];
    for (k, &dof) in model.commanded_dofs().iter().enumerate() {
        reference_q[k] = q[dof];
    }
    let mut measured = [0.0; SENSOR_COUNT];
    for (s, m) in measured.iter_mut().enumerate() {
        *m = (s % 7) as f64 * 5.0;
    }
    let input = TickInput {
        dt: 1.0 / 30.0,
        reference_q,
        reference_force: [40.0; 8],
        measured,
        q,
    };
    let mut controller = match Retargeter::new(&model, RetargetConfig::default()) {
        Ok(r) => r,
        Err(e) => panic!("controller: {e}"),
    };
    c.bench_function("retarget_tick_all_channels_in_contact", |b| {
        b.iter(|| {
            controller.reset();
            std::hint::black_box(controller.tick(std::hint::black_box(&input)))
        })
    });
}

criterion_group!(benches, tick);
criterion_main!(benches);
