//! Cost of one controller tick in the worst ordinary case: every channel has a
//! reference force and every pad reads something, so all 8 task rows and all pad
//! Jacobians are built.

use criterion::{Criterion, criterion_group, criterion_main};
use retarget::{MotorLeadLaw, RetargetConfig, Retargeter, SENSOR_COUNT, TickInput};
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
    // The default law, and the opt-in motor-lead law (its lead step and summed
    // approach solve), side by side.
    let lead_law = RetargetConfig {
        motor_lead_law: Some(MotorLeadLaw::default()),
        ..RetargetConfig::default()
    };
    // The law's tick is only measured if it takes the law's path on this input.
    let first_targets = |config: &RetargetConfig| match Retargeter::new(&model, config.clone())
        .and_then(|mut r| r.tick(&input))
    {
        Ok(o) => o.targets,
        Err(e) => panic!("controller: {e}"),
    };
    assert_ne!(
        first_targets(&RetargetConfig::default()),
        first_targets(&lead_law),
        "the motor-lead law did not act on the benchmark's input"
    );
    for (name, config) in [
        (
            "retarget_tick_all_channels_in_contact",
            RetargetConfig::default(),
        ),
        (
            "retarget_tick_all_channels_in_contact_motor_lead_law",
            lead_law,
        ),
    ] {
        let mut controller = match Retargeter::new(&model, config) {
            Ok(r) => r,
            Err(e) => panic!("controller: {e}"),
        };
        c.bench_function(name, |b| {
            b.iter(|| {
                controller.reset();
                std::hint::black_box(controller.tick(std::hint::black_box(&input)))
            })
        });
    }
}

criterion_group!(benches, tick);
criterion_main!(benches);
