//! Shared set-up for the gas tests: build a solver, run it to a time.
#![allow(dead_code)]

use shockbed::gas::*;

/// L1 bounds (ρ, u, p) of Sod (index 0) and Toro's tests 1-5 at N = 400, WENO5 + HLL,
/// CFL 0.5: the measured value × ~1.15, or the bound the issue named where it is looser
/// (Sod ρ ≤ 2.5e-3 against PyClaw's WENO5 1.4e-3; Toro 3 ρ ≤ 0.06, p ≤ 4). Measured:
/// Sod 1.343e-3, 2.577e-3, 9.48e-4; 1: 1.571e-3, 3.266e-3, 9.95e-4; 2: 2.013e-3, 1.378e-2,
/// 8.68e-4; 3: 3.25e-2, 9.77e-2, 1.946; 4: 0.1220, 3.14e-2, 4.68; 5: 2.92e-2, 0.139, 3.24. Both the solver tests
/// (gas_riemann.rs) and the case tests (gas_cases.rs, through `shockbed run`) hold them.
pub const RIEMANN_L1_BOUNDS: [[f64; 3]; 6] = [
    [1.55e-3, 2.95e-3, 1.09e-3],
    [1.81e-3, 3.76e-3, 1.15e-3],
    [2.32e-3, 1.59e-2, 1.0e-3],
    [0.06, 0.113, 4.0],
    [0.141, 3.62e-2, 5.39],
    [3.37e-2, 0.162, 3.76],
];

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

/// Unit scales of the textbook problems (for the solver's relative tolerances).
pub const UNIT_SCALES: Scales = Scales {
    rho: 1.0,
    velocity: 1.0,
    p: 1.0,
};

/// A solver on `grid` with porosity `eps(x)` and initial state `w(x)`.
pub fn solver<const D: usize>(
    grid: Grid<D>,
    numerics: Numerics,
    boundaries: Boundaries<D>,
    eps: impl Fn([f64; D]) -> f64,
    w: impl Fn([f64; D]) -> Primitive<D>,
) -> Solver<D> {
    let porosity = Porosity::new(&grid, &boundaries, eps);
    Solver::new(
        grid,
        UNIT_GAS,
        numerics,
        boundaries,
        porosity,
        UNIT_SCALES,
        w,
    )
    .expect("physical initial state")
}

/// Sod's states (`toro(0)`) split at `position` along x in a box of square cells, 1 long in
/// x and periodic across; transmissive at x = 0, `x_high` at x = 1; porosity `eps(x)`.
pub fn sod_box<const D: usize>(
    cells: [usize; D],
    position: f64,
    x_high: Boundary,
    eps: impl Fn([f64; D]) -> f64,
) -> Solver<D> {
    let upper = std::array::from_fn(|k| cells[k] as f64 / cells[0] as f64);
    let mut b = Boundaries::all(Boundary::Periodic);
    b.low[0] = Boundary::Transmissive;
    b.high[0] = x_high;
    let (left, right, _, _) = toro(0);
    let init = Initial::Riemann {
        left,
        right,
        position,
    };
    solver(
        Grid::new(cells, [0.0; D], upper),
        weno_hll(0.5),
        b,
        eps,
        |x| init.at(x[0]).primitive(),
    )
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

/// L1 errors (ρ, u, p) of the 1D Riemann problem `toro(n)` on `cells` cells at t_end (the
/// run panics if the solver meets a non-physical state: that it finishes is the positivity
/// check).
pub fn riemann_l1(n: usize, cells: usize, numerics: Numerics) -> [f64; 3] {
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
    profile.l1_error(grid.dx[0], |x| exact.sample((x - x0) / t_end))
}
