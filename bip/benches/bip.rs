//! Filter step and training cost at paper scale (E ≈ 108 demos, 100 DoFs × 8 basis
//! functions ≈ 800 states, 80 observed DoFs) and with 4× the DoFs and 4× the ensemble;
//! also at intprim's reported size (state 690) and a Group + OLS-like size (state ≈ 360).

use std::hint::black_box;
use std::time::Duration;

use bip::{BipConfig, Dataset, DofKind, DofLayout};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `demos` smooth random demos of `dofs` DoFs (first 80 % observed), 100–150 samples each.
fn dataset(demos: usize, dofs: usize, seed: u64) -> Dataset {
    let observed = dofs * 4 / 5;
    let names = (0..dofs).map(|d| format!("dof{d}")).collect();
    let kinds = (0..dofs)
        .map(|d| {
            if d < observed {
                DofKind::InputForce
            } else {
                DofKind::Joint
            }
        })
        .collect();
    let layout = DofLayout::new(names, kinds).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let freq: Vec<f64> = (0..dofs).map(|_| rng.random_range(0.5..3.0)).collect();
    let data = (0..demos)
        .map(|_| {
            let t = rng.random_range(100..=150);
            let shift: Vec<f64> = (0..dofs).map(|_| rng.random_range(-0.3..0.3)).collect();
            DMatrix::from_fn(t, dofs, |i, d| {
                let p = i as f64 / (t - 1) as f64;
                (freq[d] * std::f64::consts::TAU * p + shift[d]).sin() + 0.02 * rng.random::<f64>()
            })
        })
        .collect();
    Dataset::new(layout, data).unwrap()
}

fn bench_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("filter_step");
    g.measurement_time(Duration::from_secs(4))
        .warm_up_time(Duration::from_secs(1));
    let cases = [
        ("group_ols_size", 108, 45),
        ("intprim_size", 108, 86),
        ("paper", 108, 100),
        ("4x_dofs", 108, 400),
        ("4x_ensemble", 432, 100),
    ];
    for (label, e, dofs) in cases {
        let data = dataset(e, dofs, 1);
        let model = BipConfig::default().fit(&data).unwrap();
        let test = dataset(1, dofs, 2).demos()[0].clone();
        let rows: Vec<Vec<f64>> = (0..test.nrows())
            .map(|t| test.row(t).iter().copied().collect())
            .collect();
        let id = format!(
            "{label}/E{}_state{}_obs{}",
            model.ensemble_size(),
            model.state_dim(),
            dofs * 4 / 5
        );
        g.bench_function(BenchmarkId::from_parameter(id), |b| {
            let mut f = model.filter();
            let mut k = 0;
            b.iter(|| {
                if k % rows.len() == 0 {
                    f = model.filter();
                }
                f.update(black_box(&rows[k % rows.len()])).unwrap();
                k += 1;
                black_box(f.predict(0.05));
            });
        });
    }
    g.finish();
}

fn bench_fit(c: &mut Criterion) {
    let mut g = c.benchmark_group("fit");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(5))
        .warm_up_time(Duration::from_secs(1));
    for (label, e, dofs) in [("paper", 108, 100), ("4x_dofs", 108, 400)] {
        let data = dataset(e, dofs, 1);
        g.bench_function(
            BenchmarkId::from_parameter(format!("{label}/E{e}_dofs{dofs}")),
            |b| {
                b.iter(|| black_box(BipConfig::default().fit(black_box(&data)).unwrap()));
            },
        );
    }
    g.finish();
}

criterion_group!(benches, bench_step, bench_fit);
criterion_main!(benches);
