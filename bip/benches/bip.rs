//! Filter step and training cost at paper scale (E ≈ 108 demos, 100 DoFs × 8 basis
//! functions ≈ 800 states, 80 observed DoFs) and with 4× the DoFs and 4× the ensemble;
//! also at intprim's reported size (state 690) and a Group + OLS-like size (state ≈ 360).

use std::hint::black_box;
use std::time::Duration;

use bip::{BipConfig, Dataset, DofKind, DofLayout};
use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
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

/// CPU time of the benchmark thread (`clock_gettime(CLOCK_THREAD_CPUTIME_ID)`, ns), so a
/// shared machine's load does not inflate the figure the way it inflates wall time.
struct CpuTime;

#[repr(C)]
struct Timespec {
    tv_sec: i64,
    tv_nsec: i64,
}

unsafe extern "C" {
    fn clock_gettime(clock: i32, tp: *mut Timespec) -> i32;
}

/// Linux `CLOCK_THREAD_CPUTIME_ID`.
const CLOCK_THREAD_CPUTIME_ID: i32 = 3;

fn thread_cpu_ns() -> u64 {
    let mut t = Timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid, writable timespec (64-bit Linux layout); the call only writes it.
    let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut t) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64
}

impl Measurement for CpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, i: u64) -> u64 {
        thread_cpu_ns() - i
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &NsFormatter
    }
}

struct NsFormatter;

impl ValueFormatter for NsFormatter {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (div, unit) = if typical < 1e3 {
            (1.0, "ns cpu")
        } else if typical < 1e6 {
            (1e3, "µs cpu")
        } else {
            (1e6, "ms cpu")
        };
        values.iter_mut().for_each(|v| *v /= div);
        unit
    }
    fn scale_throughputs(&self, _: f64, _: &Throughput, values: &mut [f64]) -> &'static str {
        values.iter_mut().for_each(|v| *v = 1e9 / *v);
        "iter/s cpu"
    }
    fn scale_for_machines(&self, _: &mut [f64]) -> &'static str {
        "ns"
    }
}

fn bench_step<M: Measurement>(c: &mut Criterion<M>, name: &str) {
    let mut g = c.benchmark_group(name);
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

fn bench_fit<M: Measurement>(c: &mut Criterion<M>, name: &str) {
    let mut g = c.benchmark_group(name);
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

fn wall(c: &mut Criterion) {
    bench_step(c, "filter_step");
    bench_fit(c, "fit");
}

fn cpu(c: &mut Criterion<CpuTime>) {
    bench_step(c, "filter_step_cpu");
    bench_fit(c, "fit_cpu");
}

criterion_group!(wall_time, wall);
criterion_group! {
    name = cpu_time;
    config = Criterion::default().with_measurement(CpuTime);
    targets = cpu
}
criterion_main!(wall_time, cpu_time);
