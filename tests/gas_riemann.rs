//! Riemann problems against Toro's exact solver: Sod and Toro's tests 1-5, stored L1 errors.

use shockbed::gas::*;

struct Problem {
    left: Slab,
    right: Slab,
    x0: f64,
    t_end: f64,
}

fn toro(n: usize) -> Problem {
    let s = |rho, u, p| Slab { rho, u, p };
    match n {
        0 => Problem {
            left: s(1.0, 0.0, 1.0),
            right: s(0.125, 0.0, 0.1),
            x0: 0.5,
            t_end: 0.2,
        },
        1 => Problem {
            left: s(1.0, 0.75, 1.0),
            right: s(0.125, 0.0, 0.1),
            x0: 0.3,
            t_end: 0.2,
        },
        2 => Problem {
            left: s(1.0, -2.0, 0.4),
            right: s(1.0, 2.0, 0.4),
            x0: 0.5,
            t_end: 0.15,
        },
        3 => Problem {
            left: s(1.0, 0.0, 1000.0),
            right: s(1.0, 0.0, 0.01),
            x0: 0.5,
            t_end: 0.012,
        },
        4 => Problem {
            left: s(5.99924, 19.5975, 460.894),
            right: s(5.99242, -6.19633, 46.0950),
            x0: 0.4,
            t_end: 0.035,
        },
        5 => Problem {
            left: s(1.0, -19.59745, 1000.0),
            right: s(1.0, -19.59745, 0.01),
            x0: 0.8,
            t_end: 0.012,
        },
        _ => unreachable!(),
    }
}

/// L1 errors (ρ, u, p) at t_end, Σ |q − q_exact(x_c)| Δx over [0, 1].
fn l1(
    problem: &Problem,
    cells: usize,
    reconstruction: ReconstructionKind,
    riemann: RiemannKind,
) -> [f64; 3] {
    let gas = IdealGas { gamma: 1.4, r: 1.0 };
    let grid = Grid::new([cells], [0.0], [1.0]);
    let b = Boundaries::all(Boundary::Transmissive);
    let porosity = Porosity::new(&grid, &b, |_| 1.0);
    let init = Initial::Riemann {
        left: problem.left,
        right: problem.right,
        position: problem.x0,
    };
    let scales = Scales {
        rho: 1.0,
        velocity: 1.0,
        p: problem.left.p.max(problem.right.p),
    };
    let numerics = Numerics {
        reconstruction,
        riemann,
        cfl: 0.5,
    };
    let mut solver = Solver::new(grid.clone(), gas, numerics, b, porosity, scales, |x| {
        init.at(x[0]).primitive()
    })
    .unwrap();
    while solver.time() < problem.t_end {
        let dt = solver.stable_dt().min(problem.t_end - solver.time());
        solver.step(dt).unwrap();
    }
    let exact = ExactRiemann::new(
        problem.left.primitive(),
        problem.right.primitive(),
        gas.gamma,
    );
    let w = solver.primitives();
    let mut err = [0.0; 3];
    for i in 0..cells {
        let c = grid.index([i as isize]);
        let e = exact.sample((grid.centre(0, i) - problem.x0) / problem.t_end);
        err[0] += (w.rho[c] - e.rho).abs() * grid.dx[0];
        err[1] += (w.u[0][c] - e.u[0]).abs() * grid.dx[0];
        err[2] += (w.p[c] - e.p).abs() * grid.dx[0];
    }
    err
}

#[test]
fn print_all() {
    for n in 0..6 {
        for (r, s) in [
            (ReconstructionKind::FirstOrder, RiemannKind::Hll),
            (ReconstructionKind::WenoZ, RiemannKind::Hll),
            (ReconstructionKind::Weno5, RiemannKind::Hll),
            (ReconstructionKind::Weno5, RiemannKind::Hllc),
        ] {
            let e = l1(&toro(n), 400, r, s);
            println!("toro {n} {r:?} {s:?}: {e:?}");
        }
    }
}
