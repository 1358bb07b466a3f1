//! CMP-PIC against conservation laws and analytical limits (docs/physics.md §3.3): the closed box, the
//! momentum budget of small 2D and 3D shock tubes (closed to round-off by the conservative
//! exchange, not by the earlier one; the same bits on 1 and 2 threads), the bed at rest, a
//! parcel relaxing in a stream, a shock through a frozen bed against the 1D gas solver, and
//! the kinematics and momentum checks of the quick shock-tube case.

mod common;

use shockbed::case::{Case, CmpPicCase};
use shockbed::coupling::MomentumBudget;
use shockbed::coupling::stepper::CoupledSimulation;
use shockbed::drivers::cmp_pic::setup;

fn cmp_pic(name: &str, overrides: &[&str]) -> CmpPicCase {
    match common::builtin_case(name, overrides) {
        Case::CmpPic(c) => c,
        other => panic!("{name} is a {} case", other.model()),
    }
}

/// A 2D case whose bed is held fixed (`coupling.frozen_bed`), with `overrides`, and its
/// simulation.
fn frozen_bed(name: &str, overrides: &[&str]) -> (CmpPicCase, CoupledSimulation<2>) {
    let mut sets = vec!["coupling.frozen_bed=true"];
    sets.extend(overrides);
    let case = cmp_pic(name, &sets);
    let sim = setup::simulation::<2>(&case).unwrap().0;
    (case, sim)
}

/// Steps to exactly `t_end`.
fn run_to<const D: usize>(sim: &mut CoupledSimulation<D>, t_end: f64) {
    while sim.time() < t_end * (1.0 - 1e-14) {
        let dt = sim.stable_dt().min(t_end - sim.time());
        sim.step(dt).unwrap();
    }
}

fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn closed_box_conserves_momentum_and_energy_to_round_off() {
    let dir = common::temp_dir("closed-box");
    let status = common::run_command("validation/cmp-pic-closed-box", &dir, &[])
        .status()
        .unwrap();
    assert!(status.success());
    let history = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let (gas, parcels, total, energy) = (
        column(&history, "momentum_gas"),
        column(&history, "momentum_parcels"),
        column(&history, "momentum_total"),
        column(&history, "energy_total"),
    );
    assert!(total.len() > 50, "{} records", total.len());
    // the drag hands most of the gas's momentum to the (heavier) discs: a real exchange
    assert!(parcels.last().unwrap() > &(0.9 * gas[0]), "{parcels:?}");
    for (m, e) in total.iter().zip(&energy) {
        assert!(
            (m - total[0]).abs() <= 1e-12 * total[0].abs(),
            "{m} vs {}",
            total[0]
        );
        // the kinetic energy lost by the gas (2e-4 of its total) returns as heat
        assert!(
            (e - energy[0]).abs() <= 1e-12 * energy[0].abs(),
            "{e} vs {}",
            energy[0]
        );
    }
}

/// The quick case cut to a 20 mm column behind 6 mm of gas, run for 60 µs (the shock has
/// crossed the face, reflected and set the first parcels moving) in `D` dimensions (3D: a
/// 5 mm × 5 mm periodic section, identity map; 2D: Eq. 21), with `more` overrides.
fn small_shock_tube<const D: usize>(more: &[&str]) -> CoupledSimulation<D> {
    let mut sim = small_shock_tube_at_start::<D>(more);
    run_to(&mut sim, 6e-5);
    sim
}

/// [`small_shock_tube`] before its first step.
fn small_shock_tube_at_start<const D: usize>(more: &[&str]) -> CoupledSimulation<D> {
    let mut overrides = vec![
        "column.length=0.02",
        "column.upstream=0.006",
        "shock.offset=0.002",
        "output.probes=[0.0]",
    ];
    if D == 3 {
        overrides.extend(["column.dimension=3", "column.span=[0.005, 0.005]"]);
    }
    overrides.extend(more);
    let case = cmp_pic("cmp-pic/C-1.56-0.5-quick", &overrides);
    setup::simulation::<D>(&case).unwrap().0
}

/// `residual` within `tolerance` of what crossed the boundaries along x, on every axis.
fn budget_closes<const D: usize>(b: &MomentumBudget<D>, tolerance: f64) -> bool {
    let crossed = b.gas_outflow[0].abs() + b.solid_through_ends[0].abs() + b.walls[0].abs();
    b.residual.iter().all(|r| r.abs() <= tolerance * crossed)
}

/// What the parcels gained against what the gas gave up, and the residual, for messages.
fn describe<const D: usize>(sim: &CoupledSimulation<D>) -> String {
    let a = sim.momentum_account();
    let b = sim.momentum_budget();
    format!(
        "drag on parcels {:e} from gas {:e}; pressure on parcels {:e}, nozzling {:e}, \
         ends {:e}; outflow {:e}, walls {:e}; residual {:?}, rel {:e}",
        a.drag_on_parcels[0],
        a.drag_from_gas[0],
        a.pressure_on_parcels[0],
        a.nozzling_to_gas[0],
        b.solid_through_ends[0],
        b.gas_outflow[0],
        b.walls[0],
        b.residual,
        b.rel_error[0]
    )
}

#[test]
fn shock_tube_momentum_budget_closes_to_round_off_in_2d_and_3d() {
    // 2D with Eq. 21's affine map: the parcels' own solid fraction is not the gas's, so
    // only the scaled exchange hands over exactly what the gas gives up
    check_budget_closes::<2>();
    check_budget_closes::<3>();
}

/// The parcels took up a tenth of what the gas lost through its ends, and the budget closes.
fn check_budget_closes<const D: usize>() {
    let sim = small_shock_tube::<D>(&[]);
    let b = sim.momentum_budget();
    assert!(
        b.parcel_change[0] > 0.1 * b.gas_outflow[0].abs(),
        "{D}D: {}",
        describe(&sim)
    );
    assert!(budget_closes(&b, 1e-10), "{D}D: {}", describe(&sim));
}

/// The small shock tube's pressure-coupling energy with `nozzling`: the pressure work on the
/// parcels, the nozzling energy the gas took, and the gas's own residual (its energy change
/// with the outflow and the drag work it gave up, less the nozzling), in J.
fn pressure_energy<const D: usize>(nozzling: &str) -> (f64, f64, f64) {
    let mut sim =
        small_shock_tube_at_start::<D>(&[&format!("coupling.energy_nozzling={nozzling}")]);
    let start = sim.gas.totals().energy * sim.depth();
    run_to(&mut sim, 6e-5);
    let t = sim.transfers();
    let outflow = sim.gas.boundary_outflow().energy * sim.depth();
    let gas_change = sim.gas.totals().energy * sim.depth() - start + outflow;
    (
        t.pressure_work,
        t.nozzling,
        gas_change + t.drag_work_from_gas - t.nozzling,
    )
}

#[test]
fn flux_nozzling_conserves_energy_to_round_off_in_2d_and_3d() {
    for (d, [flux, pdv, paper]) in [
        (2, ["flux", "pdv", "paper"].map(pressure_energy::<2>)),
        (3, ["flux", "pdv", "paper"].map(pressure_energy::<3>)),
    ] {
        let (work, nozzling, residual) = flux;
        assert!(
            work > 0.0,
            "{d}D: the pressure does work on the bed: {work:e} J"
        );
        // the gas took what is counted (to the round-off of its whole energy, 1e-11 of the
        // work measured), and that is what the parcels gained (1e-16 measured)
        assert!(
            residual.abs() <= 1e-10 * work,
            "{d}D: gas residual {residual:e} J"
        );
        assert!(
            (nozzling + work).abs() <= 1e-12 * work,
            "{d}D: nozzling {nozzling:e} J against pressure work {work:e} J"
        );
        if d == 3 {
            // the identity map: in the continuum −P∇·((1 − ε)u_p) is −P ∂ε/∂t, and the two
            // discretisations agree (by 2.2-2.7 % over seeds 1-4); the paper's form, which
            // leaves out the compaction work, does not (86 %)
            assert!(
                (nozzling / pdv.1 - 1.0).abs() < 0.05,
                "flux {nozzling:e} J, pdv {:e} J",
                pdv.1
            );
            assert!(
                (paper.1 / pdv.1 - 1.0).abs() > 0.3,
                "paper {:e} J, pdv {:e} J",
                paper.1,
                pdv.1
            );
        }
    }
}

#[test]
fn the_earlier_exchange_does_not_close_the_momentum_budget() {
    // unscaled drag and −∇P/ρ_p by central differences: in 2D what the parcels receive is
    // not what the gas gives up (here 2 % more, in a compacted plug 6-13 % less), and the
    // pressure pair conserves only to truncation
    let sim = small_shock_tube::<2>(&["coupling.conservative=false"]);
    let a = sim.momentum_account();
    assert!(
        (a.drag_on_parcels[0] / a.drag_from_gas[0] - 1.0).abs() > 0.01,
        "{}",
        describe(&sim)
    );
    assert!(
        !budget_closes(&sim.momentum_budget(), 1e-3),
        "{}",
        describe(&sim)
    );
    let sim = small_shock_tube::<3>(&["coupling.conservative=false"]);
    assert!(
        !budget_closes(&sim.momentum_budget(), 1e-4),
        "{}",
        describe(&sim)
    );
}

#[test]
fn shock_tube_gives_the_same_bits_on_one_and_two_threads() {
    // 3D: ~2,400 spheres, more than one chunk of the drag hook and of the contact kernel
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let sim = small_shock_tube::<3>(&[]);
            let budget = sim.momentum_budget();
            (
                sim.dem.parcels.velocity.clone(),
                budget.residual,
                budget.gas_change,
            )
        })
    };
    let (one, two) = (run(1), run(2));
    assert!(one.0.len() > 2048, "{} parcels", one.0.len());
    assert!(one == two, "1 and 2 threads differ");
}

#[test]
fn frozen_packed_bed_in_gas_at_rest_stays_at_rest() {
    let (case, mut sim) = frozen_bed(
        "cmp-pic/C-1.56-0.5-quick",
        &[
            "initial.gas=\"uniform\"",
            "column.length=0.03",
            "column.upstream=0.005",
            "output.probes=[0.0]",
        ],
    );
    let eps = &sim.gas.porosity().eps;
    let grid = sim.gas.grid().clone();
    let spread = grid
        .interior_indices()
        .map(|c| eps[c])
        .fold((1.0f64, 0.0f64), |(lo, hi), e| (lo.min(e), hi.max(e)));
    assert!(spread.0 < 0.5 && spread.1 == 1.0, "ε spans {spread:?}");
    for _ in 0..300 {
        let dt = sim.stable_dt();
        sim.step(dt).unwrap();
    }
    let prim = sim.gas.primitives();
    let u_max = grid
        .interior_indices()
        .flat_map(|c| prim.u.iter().map(move |u| u[c].abs()))
        .fold(0.0, f64::max);
    let p_dev = grid
        .interior_indices()
        .map(|c| (prim.p[c] / case.gas.p0 - 1.0).abs())
        .fold(0.0, f64::max);
    // round-off (measured 3e-13 m/s); an ε reconstructed on each side instead of shared
    // faces drives ~100 m/s here
    assert!(u_max < 1e-10, "spurious gas velocity {u_max} m/s");
    assert!(p_dev < 1e-12, "pressure deviation {p_dev}");
}

#[test]
fn parcels_in_a_uniform_stream_relax_with_the_stokes_time() {
    // 3D periodic 5 mm box of gas at 10 m/s, one sphere at rest at every cell centre (so the
    // gas stays uniform and each parcel sees the same stream), Stokes drag: momentum is
    // shared, so the slip decays at λ = D (1 + m_p/M_gas) and u_p → the common velocity.
    let case = cmp_pic(
        "validation/cmp-pic-closed-box",
        &[
            "column.dimension=3",
            "column.length=0.005",
            "column.span=[0.005, 0.005]",
            "column.d_min=1e-4",
            "column.d_max=1e-4",
            "column.d_p=1e-5",
            "numerics.dt_fraction=0.2",
            "parcels.mass_model=\"sphere\"",
            "coupling.drag_law=\"stokes\"",
        ],
    );
    let mut sim = setup::simulation::<3>(&case).unwrap().0;
    let parcel_mass: f64 = sim.dem.parcels.mass.iter().sum();
    let gas_mass = sim.gas.totals().mass;
    let u0 = case.initial.gas_velocity;
    let rate = 18.0 * case.gas.mu / (case.column.rho_p * case.column.d_p.powi(2));
    let lambda = rate * (1.0 + parcel_mass / gas_mass);
    let common_velocity = gas_mass * u0 / (gas_mass + parcel_mass);
    assert!(
        parcel_mass / gas_mass > 0.3,
        "the two-way correction must matter"
    );
    let tau = 1.0 / lambda;
    for k in 1..=4 {
        let t = 0.5 * k as f64 * tau;
        run_to(&mut sim, t);
        let exact = common_velocity * (1.0 - (-lambda * t).exp());
        let one_way = u0 * (1.0 - (-rate * t).exp());
        for v in &sim.dem.parcels.velocity {
            assert!(
                (v[0] - exact).abs() < 2e-3 * common_velocity,
                "t = {t:e}: u_p = {}, exact {exact}, one-way {one_way}",
                v[0]
            );
        }
        assert!((one_way - exact).abs() > 0.05 * common_velocity);
    }
}

#[test]
fn shock_through_a_frozen_bed_in_2d_equals_the_1d_gas_solver() {
    // a lattice bed (uniform across the span) held fixed, drag off: only ε couples
    let (case, mut sim) = frozen_bed(
        "cmp-pic/C-1.56-0.5-quick",
        &[
            "initial.parcels=\"lattice\"",
            "column.length=0.03",
            "column.upstream=0.02",
            "column.d_min=7.5e-4",
            "coupling.drag=\"off\"",
            "parcels.mass_model=\"disc\"",
            "coupling.porosity_map=\"identity\"",
            "output.probes=[0.0]",
        ],
    );
    let grid = sim.gas.grid().clone();
    let eps_bed = sim.gas.porosity().eps[grid.index([30, 2])];
    let nx = grid.cells[0];
    let t_end = 6e-5; // the shock has crossed the face and 15 mm of the bed
    run_to(&mut sim, t_end);
    let reference = |eps_right: f64| -> Vec<f64> {
        let text = format!(
            "name = \"frozen-bed-1d\"\nmodel = \"gas\"\n[grid]\ncells = {nx}\nlength = {}\n\
             [initial]\nkind = \"shock\"\nmach = 1.56\nposition = {}\n\
             [porosity]\nprofile = \"step\"\nleft = 1.0\nright = {eps_right}\nposition = {}\n\
             [time]\nt_end = {t_end}\n",
            case.tube_length(),
            case.column_start() - case.shock.offset,
            case.column_start(),
        );
        let source = shockbed::case::Source {
            origin: "test".into(),
            text,
        };
        let Case::Gas(gas_case) = shockbed::case::load(&source, &[]).unwrap() else {
            unreachable!()
        };
        let mut solver = shockbed::drivers::gas::setup::<1>(&gas_case)
            .unwrap()
            .solver;
        while solver.time() < t_end * (1.0 - 1e-14) {
            let dt = solver.stable_dt().min(t_end - solver.time());
            solver.step(dt).unwrap();
        }
        let g = solver.grid();
        (0..nx)
            .map(|i| solver.primitives().p[g.index([i as isize])])
            .collect()
    };
    let p_1d = reference(eps_bed);
    let p_no_bed = reference(1.0);
    let prim = sim.gas.primitives();
    // L1 distance of every row of the 2D run from a 1D profile, relative to the L1 of P − P0
    let distance = |p_ref: &[f64]| {
        let (mut diff, mut scale) = (0.0, 0.0);
        for (i, p1) in p_ref.iter().enumerate() {
            scale += (p1 - case.gas.p0).abs() * grid.cells[1] as f64;
            for j in 0..grid.cells[1] {
                diff += (prim.p[grid.index([i as isize, j as isize])] - p1).abs();
            }
        }
        diff / scale
    };
    let jump = p_1d
        .iter()
        .fold(0.0f64, |m, p| m.max(p / case.gas.p0 - 1.0));
    assert!(eps_bed < 0.6, "ε of the bed {eps_bed}");
    assert!(
        jump > 2.0,
        "the shock must be in the domain: max P/P0 − 1 = {jump}"
    );
    // the 2D run takes smaller CFL steps (its rate adds c/Δy): differences are truncation
    let same = distance(&p_1d);
    let without = distance(&p_no_bed);
    assert!(
        same < 1e-3,
        "L1 distance from the 1D solver with the bed's ε: {same}"
    );
    assert!(
        without > 0.2,
        "L1 distance from a 1D run without the bed: {without}"
    );
}

/// An ensemble of four packings of the quick case (seeds 1-4), judged by its statistics,
/// never by one member. The 0.1 m column is too short for a steady front (w_CF keeps
/// growing), so the jump conditions are bounds here; docs/validation.md has the full-size
/// ensembles. Measured (5 members, seeds 1-5): the momentum check −12 ± 5 % (mean ±
/// standard error), all of it in the jump part (u_comp V_CF against the parcels' momentum
/// rate, −12 ± 5 %) while the drive part (that rate against the pressure difference) is
/// +0.06 ± 0.01 %; the kinematics check +19 ± 3 %, which is φ_comp wrong by only 1.4 %: in
/// 2D the discs compact from 0.77 to 0.83, and 1 − φ0/φ_comp multiplies an error of φ_comp
/// by φ0/(φ_comp − φ0) ≈ 15.
#[test]
fn quick_shock_tube_ensemble_meets_the_jump_conditions() {
    let dir = common::temp_dir("quick-ensemble");
    let status = common::run_command(
        "cmp-pic/C-1.56-0.5-quick",
        &dir,
        &[
            "output.vtk=false",
            "output.plots=false",
            "output.parcels=false",
        ],
    )
    .args(["--realizations", "4"])
    .status()
    .unwrap();
    assert!(status.success());
    let ensemble: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("ensemble.json")).unwrap()).unwrap();
    let stat = |key: &str, what: &str| ensemble["statistics"][key][what].as_f64().unwrap();
    let mean_and_stderr = |key: &str| (stat(key, "mean"), stat(key, "stderr"));
    // what every member promises, whatever its packing: its momentum budget closes
    let worst_budget = stat("momentum_budget.rel_error", "max");
    assert!(worst_budget < 1e-10, "momentum budget: {worst_budget}");
    // momentum: u_comp V_CF = (P_upstream − P0)/(ρ_p φ0,eff), within 10 % plus 3 standard
    // errors
    let (mean, stderr) = mean_and_stderr("check_momentum.rel_error");
    assert!(
        mean.abs() < 0.1 + 3.0 * stderr,
        "momentum check {mean} ± {stderr}"
    );
    // Newton's second law for the bed: the parcels' momentum grows at the rate the pressure
    // difference across the bed drives, (P_upstream − P0) per unit area, within 1 % plus 2
    // standard errors (the gas in the pores holds almost no momentum); what the momentum
    // check misses is in its jump part, u_comp V_CF against that rate
    let (drive, drive_stderr) = mean_and_stderr("check_momentum_drive.rel_error");
    assert!(
        drive.abs() < 0.01 + 2.0 * drive_stderr,
        "momentum drive {drive} ± {drive_stderr}"
    );
    // mass: the compacted fraction that u_comp/V_CF implies, φ0/(1 − u/V), is the one
    // measured behind the front, within 2 %
    let phi0 = stat("phi0_measured", "mean");
    let phi_comp = stat("phi_comp_measured", "mean");
    let implied = phi0 / (1.0 - stat("check_kinematics.measured", "mean"));
    assert!(
        (implied / phi_comp - 1.0).abs() < 0.02,
        "φ0 {phi0}: φ_comp {phi_comp} measured, {implied} from u_comp / V_CF"
    );
    // the bed compacts, below the jamming of discs (docs/physics.md §1)
    assert!(
        phi_comp > phi0 + 0.02 && phi_comp < 0.85,
        "φ0 {phi0}, φ_comp {phi_comp}"
    );
}

#[test]
fn gas_through_a_fixed_2d_bed_is_slowed_as_ergun_says_at_the_3d_porosity() {
    // A periodic lattice of 0.9 mm discs (2D fraction 0.636, ε3D = 0.742 by Eq 21) held
    // fixed, gas moving at 1 m/s through it: with uniform ε and no pressure gradient the
    // momentum balance is ερ du/dt = −β(u) u with Ergun's β = a + b u at ε3D, so
    // u(t) = A u0 e^{−At} / (A + B u0 (1 − e^{−At})), A = a/(ερ), B = b/(ερ). This is the
    // resistance a steady flow would meet: without docs/physics.md §3.3's normalisation the 2D bed
    // would be 1.3-1.8× too resistant.
    let (case, mut sim) = frozen_bed(
        "validation/cmp-pic-closed-box",
        &[
            "column.length=0.01",
            "column.d_min=9e-4",
            "column.d_max=9e-4",
            "parcels.mass_model=\"sphere\"",
            "coupling.porosity_map=\"eq21\"",
            "initial.gas_velocity=1.0",
            "numerics.cfl=0.05",
        ],
    );
    let grid = sim.gas.grid().clone();
    let eps = sim.gas.porosity().eps[grid.index([3, 2])];
    let rho = case.gas.p0 / (case.gas.r_gas * case.gas.t0);
    let (mu, d) = (case.gas.mu, case.column.d_p);
    let a = 150.0 * (1.0 - eps).powi(2) * mu / (eps * d * d);
    let b = 1.75 * (1.0 - eps) * rho / d;
    let (rate_a, rate_b) = (a / (eps * rho), b / (eps * rho));
    let u0 = case.initial.gas_velocity;
    assert!((eps - 0.742).abs() < 0.01, "ε3D of the bed {eps}");
    assert!(b * u0 > 0.1 * a, "both Ergun terms must matter");
    for k in 1..=3 {
        let t = k as f64 / rate_a;
        run_to(&mut sim, t);
        let totals = sim.gas.totals();
        let u = totals.momentum[0] / totals.mass;
        let decay = (-rate_a * t).exp();
        let exact = rate_a * u0 * decay / (rate_a + rate_b * u0 * (1.0 - decay));
        assert!(
            (u / exact - 1.0).abs() < 0.01,
            "t = {t:e} s: u = {u} m/s, Ergun {exact} m/s (ε {eps})"
        );
    }
}
