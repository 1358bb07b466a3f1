//! 3D shock tubes in a narrow periodic section (docs/physics.md, "The 3D shock tube"): a periodic axis needs
//! 3 cells (the depth of the ghost fill), not the 5 of an open one, and gives the answer of
//! a wide one; the case files say which counts are allowed; every 3D built-in case is a
//! Table 1 row; a reduced 3D quick case runs and conserves, and so does a 3D closed box.

mod common;

use shockbed::case::{Case, CmpPicCase};
use shockbed::coupling::stepper::CoupledSimulation;
use shockbed::drivers::cmp_pic::setup;
use shockbed::gas::*;

fn cmp_pic(name: &str, overrides: &[&str]) -> CmpPicCase {
    match common::builtin_case(name, overrides) {
        Case::CmpPic(c) => c,
        other => panic!("{name} is a {} case", other.model()),
    }
}

/// The message refusing built-in case `name` with `overrides`.
fn refused(name: &str, overrides: &[&str]) -> String {
    let source = shockbed::case::builtin::find(name).unwrap().source();
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    shockbed::case::load(&source, &overrides)
        .expect_err("should be refused")
        .to_string()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// A gas solver for Toro's test 1 along x through a smooth porosity dip (so the nozzling
/// terms act), transmissive in x and periodic across, in unit gas.
fn planar<const D: usize>(cells: [usize; D]) -> Solver<D> {
    let dx = 1.0 / cells[0] as f64;
    let grid = Grid::new(
        cells,
        [0.0; D],
        std::array::from_fn(|k| cells[k] as f64 * dx),
    );
    let mut b = Boundaries::all(Boundary::Periodic);
    b.low[0] = Boundary::Transmissive;
    b.high[0] = Boundary::Transmissive;
    let eps = |x: [f64; D]| 1.0 - 0.4 * (-((x[0] - 0.6) / 0.08).powi(2)).exp();
    let porosity = Porosity::new(&grid, &b, eps);
    let numerics = Numerics {
        reconstruction: ReconstructionKind::Weno5,
        riemann: RiemannKind::Hllc,
        cfl: 0.5,
    };
    let scales = Scales {
        rho: 1.0,
        velocity: 1.0,
        p: 1.0,
    };
    let gas = IdealGas { gamma: 1.4, r: 1.0 };
    let (left, right) = (
        Slab {
            rho: 1.0,
            u: 0.75,
            p: 1.0,
        },
        Slab {
            rho: 0.125,
            u: 0.0,
            p: 0.1,
        },
    );
    let init = Initial::Riemann {
        left,
        right,
        position: 0.3,
    };
    Solver::new(grid, gas, numerics, b, porosity, scales, |x| {
        let w = init.at(x[0]);
        let mut u = [0.0; D];
        u[0] = w.u;
        Primitive {
            rho: w.rho,
            u,
            p: w.p,
        }
    })
    .unwrap()
}

#[test]
fn planar_problem_on_a_three_cell_periodic_span_equals_the_1d_result() {
    let n = 200;
    let mut one = planar([n]);
    let mut two = planar([n, 3]);
    let mut three = planar([n, 3, 3]);
    let mut wide = planar([n, 5, 5]);
    while one.time() < 0.2 {
        // the same steps for all: the 3D CFL rate (c/Δy and c/Δz added) is the smallest
        let dt = three.stable_dt().min(0.2 - one.time());
        for s in [&mut one as &mut dyn Step, &mut two, &mut three, &mut wide] {
            s.advance(dt);
        }
    }
    let reference = Profile::of(&one);
    for (name, p) in [
        ("2D, 3 cells", Profile::of(&two)),
        ("3D, 3 x 3 cells", Profile::of(&three)),
        ("3D, 5 x 5 cells", Profile::of(&wide)),
    ] {
        for i in 0..n {
            assert!(
                rel(p.rho[i], reference.rho[i]) < 1e-13
                    && (p.u[i] - reference.u[i]).abs() < 1e-13
                    && rel(p.p[i], reference.p[i]) < 1e-13,
                "{name}, cell {i}: {} {} {} vs {} {} {}",
                p.rho[i],
                p.u[i],
                p.p[i],
                reference.rho[i],
                reference.u[i],
                reference.p[i]
            );
        }
    }
    // and every row of the narrow span is the same, with no transverse velocity
    let (grid, w) = (three.grid(), three.primitives());
    for i in 0..n as isize {
        let first = w.rho[grid.index([i, 0, 0])];
        for (j, k) in [(1, 0), (2, 1), (0, 2), (2, 2)] {
            let c = grid.index([i, j, k]);
            assert!(rel(w.rho[c], first) < 1e-14 && w.u[1][c].abs() < 1e-14);
        }
    }
}

/// One time step of a solver of any dimension.
trait Step {
    fn advance(&mut self, dt: f64);
}

impl<const D: usize> Step for Solver<D> {
    fn advance(&mut self, dt: f64) {
        self.step(dt).expect("physical run");
    }
}

#[test]
fn periodic_axes_need_three_cells_open_ones_five() {
    // 4 mm at 1 mm cells: 4 periodic cells, allowed
    let case = cmp_pic("cmp-pic/C-1.56-0.5-3d-quick", &[]);
    assert_eq!(case.cells(), [120, 4, 4]);
    cmp_pic(
        "cmp-pic/C-1.56-0.5-3d-quick",
        &["column.span=[0.003, 0.003]"],
    );
    // smaller parcels fit a 2 mm span (3 d_max), whose 2 cells the ghost fill cannot wrap
    let small = ["column.d_min=3e-4", "column.d_max=5e-4"];
    let m = refused(
        "cmp-pic/C-1.56-0.5-3d-quick",
        &[small[0], small[1], "column.span=[0.004, 0.002]"],
    );
    assert!(
        m.contains(
            "grid.dx = 0.001: leaves 2 cells across column.span = 0.002 m; a periodic axis \
             needs at least 3 (its ghost layers wrap)"
        ),
        "{m}"
    );
    // the open x axis keeps the WENO5 stencil's five
    let m = refused(
        "cmp-pic/C-1.56-0.5-3d-quick",
        &[
            small[0],
            small[1],
            "column.length=0.003",
            "column.upstream=0.001",
            "shock.offset=5e-4",
        ],
    );
    assert!(
        m.contains("leaves 4 cells across column.length + column.upstream = 0.004 m; an open axis needs at least 5"),
        "{m}"
    );
    // the gas model: 3 cells where periodic, 5 where the faces reflect
    let narrow = common::builtin_case("gas/shock-tube-1.56", &["grid.cells=[100, 3]"]);
    assert_eq!(narrow.model(), "gas");
    let m = refused(
        "gas/shock-tube-1.56",
        &[
            "grid.cells=[100, 3]",
            "boundary.y_low=\"reflective\"",
            "boundary.y_high=\"reflective\"",
        ],
    );
    assert!(
        m.contains(
            "grid.cells = 3: each axis needs at least 5 cells (the WENO5 stencil), a periodic one 3"
        ),
        "{m}"
    );
}

#[test]
fn every_table1_row_has_3d_cases_that_pack_in_3d() {
    for row in shockbed::theory::table1() {
        for suffix in ["-3d", "-3d-quick"] {
            let name = format!("cmp-pic/{}{suffix}", row.case);
            let case = cmp_pic(&name, &[]);
            assert_eq!(case.column.dimension, 3, "{name}");
            assert_eq!(case.column.phi0, row.phi0, "{name}");
            assert_eq!(case.column.phi_comp, row.phi_comp, "{name}");
            assert_eq!(case.shock.mach, row.mach, "{name}");
            let length = if suffix == "-3d" { 0.5 } else { 0.1 };
            assert_eq!(case.column.length, length, "{name}");
            // the default nozzling, which conserves energy in 3D as in 2D (docs/validation.md)
            assert_eq!(
                case.coupling.energy_nozzling,
                shockbed::coupling::EnergyNozzling::Flux,
                "{name}"
            );
        }
    }
    // 0.65 lies above where spheres jam at the default 1 % overlaps
    let m = refused(
        "cmp-pic/C-1.56-0.65-3d-quick",
        &["packing.max_overlap=0.01"],
    );
    assert!(
        m.contains("column.phi0 = 0.65: packing target 0.6500 is above the 0.64")
            && m.contains("packing.max_overlap to at least 0.02"),
        "{m}"
    );
}

/// Steps to exactly `t_end`.
fn run_to<const D: usize>(sim: &mut CoupledSimulation<D>, t_end: f64) {
    while sim.time() < t_end * (1.0 - 1e-14) {
        let dt = sim.stable_dt().min(t_end - sim.time());
        sim.step(dt).unwrap();
    }
}

/// Total momentum along x (kg m/s) and energy (J) of gas and parcels (kinetic).
fn totals(sim: &CoupledSimulation<3>) -> (f64, f64) {
    let p = &sim.dem.parcels;
    let parcels: f64 = p.mass.iter().zip(&p.velocity).map(|(m, v)| m * v[0]).sum();
    (
        sim.gas_momentum()[0] + parcels,
        sim.gas.totals().energy + p.kinetic_energy(),
    )
}

#[test]
fn reduced_3d_quick_case_runs_and_conserves_gas_and_parcel_mass() {
    // the quick case's section and parcels on a 12 mm column, until the shock is 5 mm in
    let case = cmp_pic(
        "cmp-pic/C-1.56-0.5-3d-quick",
        &[
            "column.length=0.012",
            "column.upstream=0.006",
            "shock.offset=0.002",
            "output.probes=[0.0]",
        ],
    );
    let (mut sim, _) = setup::simulation::<3>(&case).unwrap();
    let parcels = sim.dem.parcels.len();
    let parcel_mass: f64 = sim.dem.parcels.mass.iter().sum();
    let gas_mass = sim.gas.totals().mass;
    assert!(parcels > 800, "{parcels} spheres");
    run_to(&mut sim, 2e-5);
    let outflow = sim.gas.boundary_outflow().mass;
    let now = sim.gas.totals().mass;
    assert!(
        rel(now + outflow, gas_mass) < 1e-13,
        "gas mass {now:e} + outflow {outflow:e} vs {gas_mass:e}"
    );
    assert!(outflow < 0.0, "post-shock gas flows in upstream");
    assert_eq!(sim.dem.parcels.len(), parcels);
    assert_eq!(sim.dem.parcels.mass.iter().sum::<f64>(), parcel_mass);
    // the shock has reached the bed and set its face moving
    let fastest = sim
        .dem
        .parcels
        .velocity
        .iter()
        .map(|v| v[0])
        .fold(0.0, f64::max);
    assert!(fastest > 0.1, "fastest sphere {fastest} m/s");
    // φ_local of every sphere from the 3D tessellation
    let phi = shockbed::parcels::profile::local_fraction(
        &sim.dem.parcels.position,
        &sim.dem.parcels.diameter,
        &sim.dem.domain,
    );
    assert!(phi.iter().all(|&f| f > 0.0 && f < 1.03), "{phi:?}");
}

#[test]
fn closed_3d_box_conserves_momentum_and_energy_to_round_off() {
    // periodic box, gas at 10 m/s through spheres at rest on a 4 x 4 x 4 lattice, drag only
    let case = cmp_pic(
        "validation/cmp-pic-closed-box",
        &[
            "column.dimension=3",
            "column.length=0.004",
            "column.span=[0.004, 0.004]",
            "parcels.mass_model=\"sphere\"",
        ],
    );
    let (mut sim, _) = setup::simulation::<3>(&case).unwrap();
    let (momentum, energy) = totals(&sim);
    let gas_start = sim.gas_momentum()[0];
    run_to(&mut sim, 2e-4);
    let (m, e) = totals(&sim);
    assert!(rel(m, momentum) < 1e-12, "momentum {m:e} vs {momentum:e}");
    assert!(rel(e, energy) < 1e-12, "energy {e:e} vs {energy:e}");
    // a real exchange: the spheres took a good share of the gas's momentum
    assert!(sim.gas_momentum()[0] < 0.9 * gas_start);
}

#[test]
fn lattice_shock_on_a_three_cell_section_equals_a_five_cell_one() {
    // one sphere at every cell centre of a 20 mm column: uniform across the section, so
    // the 3 x 3 and 5 x 5 cell sections must agree slice by slice
    let run = |span: &str| {
        let case = cmp_pic(
            "cmp-pic/C-1.56-0.5-3d-quick",
            &[
                "initial.parcels=\"lattice\"",
                "column.length=0.02",
                "column.upstream=0.01",
                "shock.offset=0.003",
                &format!("column.span={span}"),
                "output.probes=[0.0]",
            ],
        );
        setup::simulation::<3>(&case).unwrap().0
    };
    let mut narrow = run("[0.003, 0.003]");
    let mut wide = run("[0.005, 0.005]");
    for _ in 0..150 {
        let dt = narrow.stable_dt().min(wide.stable_dt());
        narrow.step(dt).unwrap();
        wide.step(dt).unwrap();
    }
    let (a, b) = (Profile::of(&narrow.gas), Profile::of(&wide.gas));
    for i in 0..a.x.len() {
        assert!(
            rel(a.rho[i], b.rho[i]) < 1e-12
                && (a.u[i] - b.u[i]).abs() < 1e-9
                && rel(a.p[i], b.p[i]) < 1e-12
                && rel(a.eps[i], b.eps[i]) < 1e-12,
            "cell {i}: {} {} {} vs {} {} {}",
            a.rho[i],
            a.u[i],
            a.p[i],
            b.rho[i],
            b.u[i],
            b.p[i]
        );
    }
    // the spheres of each slice move alike in both
    let slice_velocity = |sim: &CoupledSimulation<3>, x: f64| {
        let p = &sim.dem.parcels;
        let (sum, n) = p
            .position
            .iter()
            .zip(&p.velocity)
            .filter(|(q, _)| (q[0] - x).abs() < 2e-4)
            .fold((0.0, 0), |(s, n), (_, v)| (s + v[0], n + 1));
        sum / n as f64
    };
    let mut moved = 0;
    for i in 0..20 {
        let x = 0.0105 + i as f64 * 1e-3;
        let (u, v) = (slice_velocity(&narrow, x), slice_velocity(&wide, x));
        assert!(
            (u - v).abs() <= 1e-9 * v.abs().max(1.0),
            "slice {i}: {u} vs {v}"
        );
        moved += usize::from(v > 1e-3);
    }
    assert!(moved >= 2, "the shock has set the first slices moving");
}
