//! Gas solver benchmarks: right-hand side and whole SSP-RK3 steps, 1D and 2D, 1 and 2 threads.
//!
//! Cell-updates per second = cells / (time of one step); criterion's `Throughput::Elements`
//! prints them directly ("elem/s").

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use shockbed::gas::*;

/// The tests' set-up helpers (Sod's states, the solver builder), shared rather than copied.
#[path = "../tests/gas_common/mod.rs"]
mod gas_common;

fn sod<const D: usize>(cells: [usize; D]) -> Solver<D> {
    let position = gas_common::toro(0).2;
    let mut s = gas_common::sod_box(cells, position, Boundary::Transmissive, |_| 1.0);
    // a few steps so the waves exist (the shock, contact and rarefaction cells are not uniform)
    gas_common::cfl_steps(&mut s, 5);
    s
}

fn bench_steps<const D: usize>(c: &mut Criterion, name: &str, cells: [usize; D], samples: usize) {
    let mut group = c.benchmark_group(format!("gas_step_{name}"));
    group.throughput(Throughput::Elements(cells.iter().product::<usize>() as u64));
    group.sample_size(samples);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut s = sod(cells);
        let dt = 0.2 * s.stable_dt();
        group.bench_function(format!("{threads}t"), |b| {
            b.iter(|| pool.install(|| s.step(dt).unwrap()));
        });
    }
    group.finish();
}

fn bench_rhs(c: &mut Criterion) {
    let mut group = c.benchmark_group("gas_rhs_1d_1e5");
    group.throughput(Throughput::Elements(100_000));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut s = sod([100_000]);
    let mut out = s.conserved().clone();
    group.bench_function("1t", |b| b.iter(|| pool.install(|| s.rhs(&mut out))));
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_rhs(c);
    bench_steps(c, "1d_1e4", [10_000], 50);
    bench_steps(c, "1d_1e5", [100_000], 20);
    bench_steps(c, "2d_1000x1000", [1000, 1000], 10);
}

criterion_group!(gas, benches);
criterion_main!(gas);
