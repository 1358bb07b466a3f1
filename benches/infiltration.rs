//! Whole runs of the single-phase model (docs/physics.md §2), the figures in docs/performance.md.
//!
//! cargo bench --bench infiltration

use criterion::{Criterion, criterion_group, criterion_main};
use shockbed::case::{self, Case, InfiltrationCase, builtin};
use shockbed::infiltration::Simulation;

fn case(overrides: &[&str]) -> InfiltrationCase {
    let source = builtin::find("infiltration/C-1.56-0.5").unwrap().source();
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    match case::load(&source, &overrides).unwrap() {
        Case::Infiltration(c) => c,
        _ => unreachable!("an infiltration case"),
    }
}

/// The solve alone: initial state to t_end, no output.
fn solve(case: &InfiltrationCase) -> f64 {
    let problem = shockbed::drivers::infiltration::problem(case);
    let mut sim = Simulation::new(&problem, &shockbed::drivers::infiltration::settings(case));
    sim.run_until(case.time.t_end).unwrap();
    sim.pressure[problem.intervals / 2]
}

fn appendix_a(c: &mut Criterion) {
    let mut group = c.benchmark_group("infiltration");
    group.sample_size(10);
    let explicit = case(&[]);
    group.bench_function("explicit C-1.56-0.5 500 nodes x 120000 steps", |b| {
        b.iter(|| solve(&explicit))
    });
    let implicit = case(&["numerics.scheme=implicit", "numerics.dt=1e-5"]);
    group.bench_function("implicit C-1.56-0.5 dt 10us 1200 steps", |b| {
        b.iter(|| solve(&implicit))
    });
    group.finish();
}

criterion_group!(benches, appendix_a);
criterion_main!(benches);
