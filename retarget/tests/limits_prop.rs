//! Property test: whatever the references, readings and joint state, the targets
//! stay inside the joint position limits (with margin) and move by at most one
//! rate-limited step per tick.

use proptest::prelude::*;
use retarget::{RetargetConfig, Retargeter, SENSOR_COUNT, TickInput};
use robots::RobotModel;

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn targets_respect_position_and_velocity_limits(
        refs in prop::collection::vec(prop::collection::vec(-4.0f64..4.0, 12), 6),
        forces in prop::collection::vec(prop::collection::vec(0.0f64..255.0, 8), 6),
        readings in prop::collection::vec(prop::collection::vec(0.0f64..255.0, SENSOR_COUNT), 6),
        q_noise in prop::collection::vec(-3.5f64..3.5, 14),
        dt in 0.002f64..0.1,
        follow_targets in any::<bool>(),
    ) {
        let model = RobotModel::builtin().expect("builtin model");
        let cfg = RetargetConfig::default();
        let mut ctl = Retargeter::new(&model, cfg.clone()).expect("ctl");
        let commanded = model.commanded_dofs();
        let mut q: Vec<f64> = q_noise.clone();
        prop_assert_eq!(q.len(), model.dof());
        let mut prev: Option<[f64; 12]> = None;
        for t in 0..6 {
            let mut input = TickInput {
                dt,
                reference_q: [0.0; 12],
                reference_force: [0.0; 8],
                measured: [0.0; SENSOR_COUNT],
                q: q.clone(),
            };
            input.reference_q.copy_from_slice(&refs[t]);
            input.reference_force.copy_from_slice(&forces[t]);
            input.measured.copy_from_slice(&readings[t]);
            let out = ctl.tick(&input).expect("valid input must tick");
            for k in 0..12 {
                let lim = model.limits(commanded[k]);
                let x = out.targets[k];
                prop_assert!(x.is_finite());
                prop_assert!(x >= lim.lower + cfg.position_margin_rad - 1e-12, "joint {} target {} below {}", k, x, lim.lower);
                prop_assert!(x <= lim.upper - cfg.position_margin_rad + 1e-12, "joint {} target {} above {}", k, x, lim.upper);
                let step = (cfg.velocity_fraction * lim.velocity * dt).min(cfg.max_step_rad);
                let from = match prev {
                    Some(p) => p[k],
                    None => q[commanded[k]].clamp(lim.lower + cfg.position_margin_rad, lim.upper - cfg.position_margin_rad),
                };
                prop_assert!((x - from).abs() <= step + 1e-12, "joint {} stepped {} > {}", k, (x - from).abs(), step);
            }
            for f in out.infeasible {
                prop_assert!(f.is_finite() && f >= 0.0);
            }
            prev = Some(out.targets);
            if follow_targets {
                for k in 0..12 {
                    q[commanded[k]] = out.targets[k];
                }
            }
        }
    }
}
