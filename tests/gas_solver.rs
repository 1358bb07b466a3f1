//! Properties of the stepper: conservation, well balance, symmetry, order, thread independence.

mod common;
mod gas_common;
use common::on_threads;
use gas_common::*;
use shockbed::gas::*;
use std::f64::consts::PI;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// [`swirl`] on the periodic unit square split into `cells`, porosity `eps`.
fn periodic_swirl(
    cells: [usize; 2],
    numerics: Numerics,
    eps: impl Fn([f64; 2]) -> f64,
) -> Solver<2> {
    solver(
        Grid::new(cells, [0.0; 2], [1.0; 2]),
        numerics,
        Boundaries::all(Boundary::Periodic),
        eps,
        swirl,
    )
}

/// A smooth non-trivial 2D state on the unit square.
fn swirl(x: [f64; 2]) -> Primitive<2> {
    let (sx, sy) = ((2.0 * PI * x[0]).sin(), (2.0 * PI * x[1]).cos());
    Primitive {
        rho: 1.0 + 0.3 * sx * sy,
        u: [0.4 * sy, -0.3 * sx],
        p: 1.0 + 0.2 * sx,
    }
}

#[test]
fn periodic_2d_conserves_mass_momentum_and_energy_to_round_off() {
    for numerics in [
        weno_hll(0.5),
        numerics(ReconstructionKind::WenoZ, RiemannKind::Hllc, 0.5),
    ] {
        let mut s = periodic_swirl([40, 32], numerics, |_| 1.0);
        let before = s.totals();
        cfl_steps(&mut s, 100);
        let after = s.totals();
        assert!(rel(after.mass, before.mass) < 1e-14, "{before:?} {after:?}");
        assert!(
            rel(after.energy, before.energy) < 1e-14,
            "{before:?} {after:?}"
        );
        for k in 0..2 {
            // the initial momentum sums to about zero: compare with the mass-weighted speed scale
            assert!(
                (after.momentum[k] - before.momentum[k]).abs() < 1e-14 * before.mass,
                "{before:?} {after:?}"
            );
        }
    }
}

#[test]
fn periodic_with_porosity_conserves_mass_and_energy() {
    // ∇ε exerts a force (p ∇ε), so momentum is not conserved; mass and energy are.
    let eps = |x: [f64; 2]| 0.6 + 0.3 * (2.0 * PI * x[0]).sin() * (2.0 * PI * x[1]).sin();
    let mut s = periodic_swirl([32, 32], weno_hll(0.5), eps);
    let before = s.totals();
    cfl_steps(&mut s, 100);
    let after = s.totals();
    assert!(rel(after.mass, before.mass) < 1e-14);
    assert!(rel(after.energy, before.energy) < 1e-14);
}

/// docs/physics.md §3.1: uniform p and T at rest in any ε field stays at rest to round-off (the naive
/// scheme gives 172 m/s across 1 → 0.35); air at 1 bar, 298 K.
#[test]
fn gas_at_rest_in_a_porosity_jump_stays_at_rest() {
    let air = IdealGas::default();
    let rest = Primitive {
        rho: air.density(1e5, 298.0),
        u: [0.0; 2],
        p: 1e5,
    };
    let eps = |x: [f64; 2]| {
        let step = if x[0] < 0.5 { 1.0 } else { 0.35 };
        step * (1.0 - 0.2 * (x[1] * 40.0).sin().powi(2))
    };
    let grid = Grid::new([100, 8], [0.0; 2], [1.0, 0.1]);
    let b = Boundaries {
        low: [Boundary::Reflective, Boundary::Periodic],
        high: [Boundary::Transmissive, Boundary::Periodic],
    };
    let porosity = Porosity::new(&grid, &b, eps);
    let scales = Scales {
        rho: rest.rho,
        velocity: air.sound_speed(rest.rho, rest.p),
        p: rest.p,
    };
    let mut s = Solver::new(
        grid.clone(),
        air,
        weno_hll(0.5),
        b,
        porosity,
        scales,
        |_| rest,
    )
    .unwrap();
    cfl_steps(&mut s, 2000);
    let c0 = air.sound_speed(rest.rho, rest.p);
    for c in grid.interior_indices() {
        let w = s.primitive_at(c);
        assert!(w.u.iter().all(|u| u.abs() < 1e-12 * c0), "{w:?}");
        assert!(
            rel(w.p, rest.p) < 1e-12 && rel(w.rho, rest.rho) < 1e-12,
            "{w:?}"
        );
    }
}

/// A planar Riemann problem in 2D (periodic span) has the 1D solution in every row.
#[test]
fn planar_problem_in_2d_equals_1d() {
    let (left, right, x0, t_end) = toro(0);
    let init = Initial::Riemann {
        left,
        right,
        position: x0,
    };
    let mut one = solver(
        Grid::new([200], [0.0], [1.0]),
        weno_hll(0.5),
        Boundaries::all(Boundary::Transmissive),
        |_| 1.0,
        |x| init.at(x[0]).primitive(),
    );
    let b2 = Boundaries {
        low: [Boundary::Transmissive, Boundary::Periodic],
        high: [Boundary::Transmissive, Boundary::Periodic],
    };
    let mut two = solver(
        Grid::new([200, 6], [0.0; 2], [1.0, 0.03]),
        weno_hll(0.5),
        b2,
        |_| 1.0,
        |x| init.at(x[0]).primitive(),
    );
    while one.time() < t_end {
        // the same steps: the 2D CFL rate adds c/Δy, so take the 2D one for both
        let dt = two.stable_dt().min(t_end - one.time());
        one.step(dt).unwrap();
        two.step(dt).unwrap();
    }
    let (p1, p2) = (Profile::of(&one), Profile::of(&two));
    for i in 0..200 {
        assert!(
            rel(p2.rho[i], p1.rho[i]) < 1e-13
                && (p2.u[i] - p1.u[i]).abs() < 1e-13
                && rel(p2.p[i], p1.p[i]) < 1e-13,
            "cell {i}"
        );
    }
    // every row is the same
    let grid = two.grid();
    let w = two.primitives();
    for i in 0..200isize {
        let r0 = w.rho[grid.index([i, 0])];
        for j in 1..6 {
            assert_eq!(w.rho[grid.index([i, j])], r0);
        }
        assert!(w.u[1][grid.index([i, 3])].abs() < 1e-14);
    }
}

/// Sod along x, y and z of a 3D grid gives the same profile on each axis.
#[test]
fn three_dimensional_solver_is_symmetric_in_x_y_z() {
    let (left, right, x0, t_end) = toro(0);
    let n = 48;
    let mut results = Vec::new();
    for axis in 0..3 {
        let mut cells = [5; 3];
        cells[axis] = n;
        let mut upper = [5.0 / n as f64; 3];
        upper[axis] = 1.0;
        let mut b = Boundaries::all(Boundary::Periodic);
        b.low[axis] = Boundary::Transmissive;
        b.high[axis] = Boundary::Transmissive;
        let init = Initial::Riemann {
            left,
            right,
            position: x0,
        };
        let mut s = solver(
            Grid::new(cells, [0.0; 3], upper),
            weno_hll(0.5),
            b,
            |_| 1.0,
            |x| {
                let w = init.at(x[axis]);
                let mut u = [0.0; 3];
                u[axis] = w.u;
                Primitive {
                    rho: w.rho,
                    u,
                    p: w.p,
                }
            },
        );
        run_to(&mut s, t_end);
        let grid = s.grid().clone();
        let w = s.primitives();
        let line: Vec<[f64; 3]> = (0..n as isize)
            .map(|i| {
                let mut idx = [2isize; 3];
                idx[axis] = i;
                let c = grid.index(idx);
                [w.rho[c], w.u[axis][c], w.p[c]]
            })
            .collect();
        results.push((line, s.steps()));
    }
    for axis in 1..3 {
        assert_eq!(results[axis].1, results[0].1);
        for (i, (a, b)) in results[0].0.iter().zip(&results[axis].0).enumerate() {
            for k in 0..3 {
                assert!(
                    (a[k] - b[k]).abs() < 1e-13,
                    "axis {axis} cell {i}: {a:?} vs {b:?}"
                );
            }
        }
    }
}

fn entropy_wave_l1(n: usize, reconstruction: ReconstructionKind) -> f64 {
    let wave = Initial::DensityWave {
        mean: Slab {
            rho: 1.0,
            u: 1.0,
            p: 1.0,
        },
        amplitude: 0.2,
        wavelength: 1.0,
        origin: 0.0,
    };
    let grid = Grid::new([n], [0.0], [1.0]);
    let dx = grid.dx[0];
    let cells = grid.clone();
    // initial cell averages (the scheme is a finite-volume one)
    let mut s = solver(
        grid,
        numerics(reconstruction, RiemannKind::Hll, 0.1),
        Boundaries::all(Boundary::Periodic),
        |_| 1.0,
        |x| {
            wave.cell_average(x[0] - 0.5 * dx, x[0] + 0.5 * dx)
                .primitive()
        },
    );
    run_to(&mut s, 1.0);
    let w = s.primitives();
    (0..n)
        .map(|i| {
            (w.rho[cells.index([i as isize])]
                - wave
                    .cell_average(cells.centre(0, i) - 0.5 * dx, cells.centre(0, i) + 0.5 * dx)
                    .rho)
                .abs()
                * dx
        })
        .sum()
}

/// Order ≥ 4.5 on a smooth advected density wave (CFL 0.1 so RK3's error stays below WENO5's).
#[test]
fn entropy_wave_converges_at_fifth_order() {
    for recon in [ReconstructionKind::Weno5, ReconstructionKind::WenoZ] {
        let e: Vec<f64> = [20, 40, 80]
            .iter()
            .map(|&n| entropy_wave_l1(n, recon))
            .collect();
        let order = (e[1] / e[2]).log2();
        assert!(order >= 4.5, "{recon:?}: errors {e:?}, order {order}");
    }
    let e: Vec<f64> = [40, 80]
        .iter()
        .map(|&n| entropy_wave_l1(n, ReconstructionKind::FirstOrder))
        .collect();
    let order = (e[0] / e[1]).log2();
    assert!((0.8..1.2).contains(&order), "first order: {e:?} {order}");
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let run = |threads: usize| {
        on_threads(threads, || {
            let eps = |x: [f64; 2]| 0.7 + 0.2 * (6.0 * x[0]).sin();
            let mut s = periodic_swirl([64, 80], weno_hll(0.5), eps);
            cfl_steps(&mut s, 20);
            s.conserved().clone()
        })
    };
    assert!(run(1) == run(2), "1 and 2 threads differ");
    assert!(run(2) == run(3), "2 and 3 threads differ");
}

/// A uniform momentum and energy source in a periodic box adds exactly S V t.
#[test]
fn sources_hook_adds_its_momentum_and_energy() {
    let mut s = solver(
        Grid::new([16, 8], [0.0; 2], [1.0, 0.5]),
        weno_hll(0.5),
        Boundaries::all(Boundary::Periodic),
        |_| 0.5,
        |_| Primitive {
            rho: 1.0,
            u: [0.0; 2],
            p: 1.0,
        },
    );
    let before = s.totals();
    let src = s.sources_mut();
    src.momentum[0].iter_mut().for_each(|m| *m = 0.25);
    src.energy.iter_mut().for_each(|e| *e = 0.125);
    let dt = 0.5 * s.stable_dt();
    for _ in 0..10 {
        s.step(dt).unwrap();
    }
    let after = s.totals();
    let volume = 0.5;
    let t = s.time();
    assert!(
        rel(after.momentum[0], 0.25 * volume * t) < 1e-12,
        "{after:?}"
    );
    assert!(
        rel(after.energy - before.energy, 0.125 * volume * t) < 1e-10,
        "{after:?}"
    );
    assert!(rel(after.mass, before.mass) < 1e-15);
}

/// Re-depositing ε between steps keeps (ερ, ερu, ερE): gas mass is unchanged.
#[test]
fn changing_the_porosity_keeps_the_conserved_state() {
    let mut s = solver(
        Grid::new([50], [0.0], [1.0]),
        weno_hll(0.5),
        Boundaries::all(Boundary::Periodic),
        |_| 1.0,
        |x| Primitive {
            rho: 1.0 + 0.1 * (2.0 * PI * x[0]).sin(),
            u: [0.1],
            p: 1.0,
        },
    );
    let before = s.totals();
    let mut eps = s.porosity().eps.clone();
    eps.iter_mut()
        .enumerate()
        .for_each(|(i, e)| *e = 0.5 + 0.01 * (i % 7) as f64);
    s.set_porosity(eps).unwrap();
    assert_eq!(s.totals(), before);
    let c = s.grid().index([10]);
    assert!((s.primitives().rho[c] * s.porosity().eps[c] - s.conserved().mass[c]).abs() < 1e-15);
    let dt = s.stable_dt();
    s.step(dt).unwrap();
    assert!(rel(s.totals().mass, before.mass) < 1e-14);
}

#[test]
fn a_non_physical_state_is_reported_with_its_cell() {
    let grid = Grid::new([20], [0.0], [1.0]);
    let b = Boundaries::all(Boundary::Transmissive);
    let porosity = Porosity::new(&grid, &b, |_| 1.0);
    let err = Solver::new(
        grid,
        UNIT_GAS,
        weno_hll(0.5),
        b,
        porosity,
        UNIT_SCALES,
        |x| Primitive {
            rho: 1.0,
            u: [0.0],
            p: if x[0] > 0.7 { -1.0 } else { 1.0 },
        },
    )
    .err()
    .expect("negative pressure is refused");
    assert_eq!(err.cell, vec![14]);
    assert!(err.p < 0.0);
    assert!(err.to_string().contains("cell [14]"), "{err}");
}

/// A wall reflects a Mach 1.56 shock; the gas at the wall reaches Eq 16's pressure and Eq 26's
/// temperature (here through the exact Riemann solver, which equals them: see gas_fluxes.rs).
#[test]
fn shock_reflection_at_a_wall_reaches_the_exact_reflected_state() {
    let air = IdealGas::default();
    let ahead = Slab {
        rho: air.density(1e5, 298.0),
        u: 0.0,
        p: 1e5,
    };
    let behind = post_shock(&air, 1.56, ahead);
    let exact = ExactRiemann::new(
        behind.primitive(),
        Primitive {
            rho: behind.rho,
            u: [-behind.u],
            p: behind.p,
        },
        air.gamma,
    );
    let t5 = air.temperature(exact.rho_star(true), exact.p_star);
    let grid = Grid::new([400], [0.0], [0.1]);
    let b = Boundaries {
        low: [Boundary::Inflow(InflowState {
            rho: behind.rho,
            u: behind.u,
            p: behind.p,
        })],
        high: [Boundary::Reflective],
    };
    let porosity = Porosity::new(&grid, &b, |_| 1.0);
    let scales = Scales {
        rho: ahead.rho,
        velocity: air.sound_speed(ahead.rho, ahead.p),
        p: ahead.p,
    };
    let init = Initial::Riemann {
        left: behind,
        right: ahead,
        position: 0.07,
    };
    let mut s = Solver::new(grid.clone(), air, weno_hll(0.5), b, porosity, scales, |x| {
        init.at(x[0]).primitive()
    })
    .unwrap();
    // the shock reaches the wall after 0.03 / 540 m/s ≈ 56 µs; wait for the reflected one to
    // travel ~2 cm back
    run_to(&mut s, 1.5e-4);
    let profile = Profile::of(&s);
    // mean over the 40 cells next to the wall (1 cm); measured 1e-5 (p) and 8e-4 (T: the
    // wall-heating entropy error of any shock-capturing scheme)
    let (p, t): (f64, f64) = (360..400).fold((0.0, 0.0), |(p, t), i| {
        (p + profile.p[i] / 40.0, t + profile.temperature[i] / 40.0)
    });
    assert!(rel(p, exact.p_star) < 1e-4, "p {p} vs {}", exact.p_star);
    assert!(rel(t, t5) < 2e-3, "T {t} vs {t5}");
    let u_max = (360..400).map(|i| profile.u[i].abs()).fold(0.0, f64::max);
    assert!(u_max < 0.5, "u {u_max}");
}
