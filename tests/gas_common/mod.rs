//! Shared set-up for the gas tests: build a solver, run it to a time.
#![allow(dead_code)]

use shockbed::gas::*;

/// Unit gas of the textbook problems (R = 1 so T = p/ρ).
pub const UNIT_GAS: IdealGas = IdealGas { gamma: 1.4, r: 1.0 };

pub fn numerics(reconstruction: ReconstructionKind, riemann: RiemannKind, cfl: f64) -> Numerics {
    Numerics {
        reconstruction,
        riemann,
        cfl,
    }
}

pub fn weno_hll(cfl: f64) -> Numerics {
    numerics(ReconstructionKind::Weno5, RiemannKind::Hll, cfl)
}

/// A solver on `grid` with porosity `eps(x)` and initial state `w(x)`.
pub fn solver<const D: usize>(
    grid: Grid<D>,
    numerics: Numerics,
    boundaries: Boundaries<D>,
    eps: impl Fn([f64; D]) -> f64,
    w: impl Fn([f64; D]) -> Primitive<D>,
) -> Solver<D> {
    let porosity = Porosity::new(&grid, &boundaries, eps);
    let scales = Scales {
        rho: 1.0,
        velocity: 1.0,
        p: 1.0,
    };
    Solver::new(grid, UNIT_GAS, numerics, boundaries, porosity, scales, w)
        .expect("physical initial state")
}

/// `n` steps at the CFL time step.
pub fn cfl_steps<const D: usize>(solver: &mut Solver<D>, n: usize) {
    for _ in 0..n {
        let dt = solver.stable_dt();
        solver.step(dt).expect("physical run");
    }
}

/// Steps at the CFL time step up to exactly `t_end`.
pub fn run_to<const D: usize>(solver: &mut Solver<D>, t_end: f64) {
    while solver.time() < t_end {
        let dt = solver.stable_dt().min(t_end - solver.time());
        solver.step(dt).expect("physical run");
    }
}

/// Toro's test problems (Toro 2009, Table 6.2 / 10.1; test 0 is Sod): left, right, x0, t_end.
pub fn toro(n: usize) -> (Slab, Slab, f64, f64) {
    let s = |rho, u, p| Slab { rho, u, p };
    match n {
        0 => (s(1.0, 0.0, 1.0), s(0.125, 0.0, 0.1), 0.5, 0.2),
        1 => (s(1.0, 0.75, 1.0), s(0.125, 0.0, 0.1), 0.3, 0.2),
        2 => (s(1.0, -2.0, 0.4), s(1.0, 2.0, 0.4), 0.5, 0.15),
        3 => (s(1.0, 0.0, 1000.0), s(1.0, 0.0, 0.01), 0.5, 0.012),
        4 => (
            s(5.99924, 19.5975, 460.894),
            s(5.99242, -6.19633, 46.0950),
            0.4,
            0.035,
        ),
        5 => (
            s(1.0, -19.59745, 1000.0),
            s(1.0, -19.59745, 0.01),
            0.8,
            0.012,
        ),
        _ => unreachable!("Toro's set has tests 1-5"),
    }
}

/// L1 errors (ρ, u, p) of the 1D Riemann problem `toro(n)` on `cells` cells at t_end, and the
/// smallest density and pressure met at the end.
pub fn riemann_l1(n: usize, cells: usize, numerics: Numerics) -> ([f64; 3], f64, f64) {
    let (left, right, x0, t_end) = toro(n);
    let grid = Grid::new([cells], [0.0], [1.0]);
    let init = Initial::Riemann {
        left,
        right,
        position: x0,
    };
    let mut s = solver(
        grid.clone(),
        numerics,
        Boundaries::all(Boundary::Transmissive),
        |_| 1.0,
        |x| init.at(x[0]).primitive(),
    );
    run_to(&mut s, t_end);
    let exact = ExactRiemann::new(left.primitive(), right.primitive(), UNIT_GAS.gamma);
    let profile = Profile::of(&s);
    let err = profile.l1_error(grid.dx[0], |x| exact.sample((x - x0) / t_end));
    let min_rho = profile.rho.iter().cloned().fold(f64::INFINITY, f64::min);
    let min_p = profile.p.iter().cloned().fold(f64::INFINITY, f64::min);
    (err, min_rho, min_p)
}
