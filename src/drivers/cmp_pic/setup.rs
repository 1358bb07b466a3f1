//! Builds a coupled simulation from a validated `model = "cmp-pic"` case (SPEC §3.4).

use crate::case::cmp_pic::{
    Arrangement, CmpPicCase, DragIntegration, EndKind, GasStart, PorosityMap as MapName,
};
use crate::case::{CaseError, Invalid};
use crate::error::{Error, Result};
use crate::gas::{
    Boundaries, Boundary, Grid, IdealGas, InflowState, Porosity, Scales, Slab, Solver, post_shock,
};
use crate::output::progress::{PHASE, Progress};
use crate::parcels::random_layer::{LayerSpec, place};
use crate::parcels::verlet::smallest_contact_time;
use crate::parcels::{ContactLaw, Domain, Forcing, Parcels, Simulation};

use crate::coupling::stepper::{CoupledSimulation, CouplingOptions, PorosityMap};

/// The ideal gas of a case.
pub fn ideal_gas(case: &CmpPicCase) -> IdealGas {
    IdealGas {
        gamma: case.gas.gamma,
        r: case.gas.r_gas,
    }
}

/// The gas ahead of the shock, at rest at P0, T0.
pub fn ambient(case: &CmpPicCase) -> Slab {
    Slab {
        rho: ideal_gas(case).density(case.gas.p0, case.gas.t0),
        u: 0.0,
        p: case.gas.p0,
    }
}

/// The gas grid: square cells over the tube and the span.
pub fn grid<const D: usize>(case: &CmpPicCase) -> Grid<D> {
    let cells = case.cells();
    let dx = case.grid.dx;
    Grid::new(
        std::array::from_fn(|k| cells[k]),
        [0.0; D],
        std::array::from_fn(|k| cells[k] as f64 * dx),
    )
}

/// Periodic axes of the parcels and of the coupling kernels.
pub fn periodic<const D: usize>(case: &CmpPicCase) -> [bool; D] {
    std::array::from_fn(|k| k > 0 || case.periodic_x())
}

/// The contact law of a case.
pub fn contact_law(case: &CmpPicCase) -> ContactLaw {
    case.contact.law()
}

/// The parcels and their box: a packed column shifted behind the upstream gas region, the
/// lattice of one d_min parcel per cell centre of the column, or the curtain's layer; the
/// packing's progress shown unless `quiet`.
pub fn parcels<const D: usize>(case: &CmpPicCase, quiet: bool) -> Result<(Parcels<D>, Domain<D>)> {
    let extent: [f64; D] = std::array::from_fn(|k| {
        if k == 0 {
            case.tube_length()
        } else {
            case.column.span[k - 1]
        }
    });
    let domain = Domain::with_walls(extent, periodic(case));
    let x0 = case.column_start();
    match case.initial.parcels {
        Arrangement::Packing => {
            let mut parcels = crate::drivers::dem::pack_bed::<D>(&case.bed(), quiet)?.parcels;
            for x in parcels.position.iter_mut() {
                x[0] += x0;
            }
            Ok((parcels, domain))
        }
        Arrangement::Lattice => {
            let c = &case.column;
            let dx = case.grid.dx;
            let mut counts: [usize; D] = std::array::from_fn(|k| case.cells()[k]);
            counts[0] = (c.length / dx).round() as usize;
            let mass = case.parcels.model().mass(c.d_min, c.rho_p);
            let velocity: [f64; D] = std::array::from_fn(|k| {
                if k == 0 {
                    case.initial.parcel_velocity
                } else {
                    0.0
                }
            });
            let mut parcels = Parcels::new();
            let total: usize = counts.iter().product();
            for n in 0..total {
                let mut rest = n;
                let position: [f64; D] = std::array::from_fn(|k| {
                    let i = rest % counts[k];
                    rest /= counts[k];
                    (i as f64 + 0.5) * dx + if k == 0 { x0 } else { 0.0 }
                });
                parcels.push(position, velocity, c.d_min, mass, c.d_p);
            }
            Ok((parcels, domain))
        }
        Arrangement::Curtain => Ok((curtain(case)?, domain)),
    }
}

/// The curtain: real particles at rest, placed at random without overlap in the layer
/// (each its own drag diameter), the layer periodic across like the gas.
fn curtain<const D: usize>(case: &CmpPicCase) -> Result<Parcels<D>> {
    let c = &case.column;
    let layer = case.filled_length();
    let spec = LayerSpec {
        origin: std::array::from_fn(|k| if k == 0 { case.column_start() } else { 0.0 }),
        extent: std::array::from_fn(|k| if k == 0 { layer } else { c.span[k - 1] }),
        periodic: std::array::from_fn(|k| k > 0),
        solid_fraction: c.phi0,
        d_min: c.d_min,
        d_max: c.d_max,
        seed: case.initial.seed,
    };
    let (positions, diameters) = place(&spec).map_err(|stalled| {
        Error::Case(CaseError::Limit {
            invalid: Invalid::new(
                "column.phi0",
                c.phi0,
                format!(
                    "the curtain's random placement stalled at {:.3} after {} of {} particles",
                    stalled.reached, stalled.placed, stalled.wanted
                ),
            ),
        })
    })?;
    let model = case.parcels.model();
    let mut parcels = Parcels::new();
    for (x, d) in positions.into_iter().zip(diameters) {
        parcels.push(x, [0.0; D], d, model.mass(d, c.rho_p), d);
    }
    Ok(parcels)
}

/// The gas ends along x (an inflow end holds `upstream`); the span is periodic.
fn boundaries<const D: usize>(case: &CmpPicCase, upstream: Slab) -> Boundaries<D> {
    let end = |kind: EndKind| match kind {
        EndKind::Transmissive => Boundary::Transmissive,
        EndKind::Periodic => Boundary::Periodic,
        EndKind::Inflow => Boundary::Inflow(InflowState {
            rho: upstream.rho,
            u: upstream.u,
            p: upstream.p,
        }),
    };
    let axis = |k: usize, kind: EndKind| {
        if k == 0 {
            end(kind)
        } else {
            Boundary::Periodic
        }
    };
    Boundaries {
        low: std::array::from_fn(|k| axis(k, case.boundary.upstream)),
        high: std::array::from_fn(|k| axis(k, case.boundary.downstream)),
    }
}

/// The gas solver of a case at t = 0, before the parcels give it their porosity.
pub fn gas_solver<const D: usize>(case: &CmpPicCase) -> Result<Solver<D>> {
    let gas = ideal_gas(case);
    let grid = grid::<D>(case);
    let ahead = ambient(case);
    let behind = post_shock(&gas, case.shock.mach, ahead);
    let uniform = case.initial.gas == GasStart::Uniform;
    let shock_at = case.column_start() - case.shock.offset;
    // an inflow end holds the gas that starts next to it
    let upstream = if uniform {
        Slab {
            u: case.initial.gas_velocity,
            ..ahead
        }
    } else {
        behind
    };
    let boundaries = boundaries::<D>(case, upstream);
    let porosity = Porosity::new(&grid, &boundaries, |_| 1.0);
    let reference = if uniform { ahead } else { behind };
    let scales = Scales {
        rho: reference.rho,
        velocity: gas.sound_speed(reference.rho, reference.p),
        p: reference.p,
    };
    let numerics = crate::gas::Numerics {
        reconstruction: case.numerics.reconstruction,
        riemann: case.numerics.riemann,
        cfl: case.numerics.cfl,
    };
    let dx = grid.dx[0];
    let gas_velocity = case.initial.gas_velocity;
    Solver::new(grid, gas, numerics, boundaries, porosity, scales, |x| {
        if uniform {
            Slab {
                u: gas_velocity,
                ..ahead
            }
            .primitive()
        } else {
            // the cell cut by the shock gets the volume average of the two states
            let behind_share = ((shock_at - (x[0] - 0.5 * dx)) / dx).clamp(0.0, 1.0);
            let mix = |a: f64, b: f64| behind_share * a + (1.0 - behind_share) * b;
            let mass = mix(behind.rho, ahead.rho);
            let momentum = mix(behind.rho * behind.u, 0.0);
            let energy = mix(
                gas.total_energy(behind.rho, 0.5 * behind.u * behind.u, behind.p) * behind.rho,
                gas.total_energy(ahead.rho, 0.0, ahead.p) * ahead.rho,
            );
            let u = momentum / mass;
            Slab {
                rho: mass,
                u,
                p: gas.pressure(mass, 0.5 * u * u, energy / mass),
            }
            .primitive()
        }
    })
    .map_err(Error::from)
}

/// The coupling options of a case.
pub fn options(case: &CmpPicCase, dem_dt: f64) -> CouplingOptions {
    let k = &case.coupling;
    CouplingOptions {
        drag_law: k.drag_law,
        added_mass: k.added_mass,
        implicit_drag: k.drag == DragIntegration::Implicit,
        drag: k.drag != DragIntegration::Off,
        frozen_bed: k.frozen_bed,
        nozzling: k.energy_nozzling,
        map: match (k.porosity_map, case.column.dimension) {
            (MapName::Eq21, 2) => PorosityMap::Eq21 {
                knee: case.column.knee,
            },
            _ => PorosityMap::Identity,
        },
        smoothing: k.smoothing,
        pressure_gradient: k.pressure_gradient,
        min_porosity: k.min_porosity,
        normalise: case.column.dimension == 2,
        viscosity: case.gas.mu,
        particle_density: case.column.rho_p,
        dem_dt,
        conservative: k.conservative,
    }
}

/// DEM steps between velocity quenches while a packing settles.
const QUENCH_INTERVAL: u64 = 20;
/// Most quenches before the bed is taken as it is.
const QUENCH_LIMIT: usize = 2000;
/// The bed is quiescent when its kinetic + elastic energy falls below this fraction of
/// the energy it left the packing generator with.
const QUENCH_TOLERANCE: f64 = 1e-6;

/// Lets a fresh packing settle before the shock arrives: the generator leaves overlaps of
/// up to `packing.max_overlap`, whose elastic energy would set the bed rattling at
/// m/s. DEM steps with the velocities zeroed every [`QUENCH_INTERVAL`] steps drain it.
/// Returns the energy left, relative to the start.
fn quench<const D: usize>(dem: &mut Simulation<D>, progress: &mut Progress) -> Result<f64> {
    let start = dem.energy();
    if start <= 0.0 {
        return Ok(0.0);
    }
    let mut energy = start;
    for _ in 0..QUENCH_LIMIT {
        dem.advance(QUENCH_INTERVAL, &mut Forcing::None)?;
        for v in dem.parcels.velocity.iter_mut() {
            *v = [0.0; D];
        }
        energy = dem.energy();
        progress.settling(energy / start, QUENCH_TOLERANCE);
        if energy <= QUENCH_TOLERANCE * start {
            break;
        }
    }
    dem.time = 0.0;
    dem.steps = 0;
    dem.refresh_forces();
    Ok(energy / start)
}

/// The coupled simulation of a case at t = 0, and the energy the settled bed kept
/// relative to the packing (0 for a lattice).
pub fn simulation<const D: usize>(case: &CmpPicCase) -> Result<(CoupledSimulation<D>, f64)> {
    simulation_shown(case, true)
}

/// [`simulation`], with the packing's and the settling's progress shown unless `quiet`.
pub fn simulation_shown<const D: usize>(
    case: &CmpPicCase,
    quiet: bool,
) -> Result<(CoupledSimulation<D>, f64)> {
    let (parcels, domain) = parcels::<D>(case, quiet)?;
    let law = contact_law(case);
    let dem_dt = case.numerics.dt_fraction * smallest_contact_time(&parcels.mass, &law);
    let mut dem = Simulation::new(parcels, domain, law, dem_dt, case.numerics.skin);
    let residual = match case.initial.parcels {
        Arrangement::Packing => {
            let mut progress = Progress::new(PHASE, "settling", quiet);
            let residual = quench(&mut dem, &mut progress);
            progress.finish();
            residual?
        }
        Arrangement::Lattice | Arrangement::Curtain => 0.0,
    };
    let gas = gas_solver::<D>(case)?;
    let sim = CoupledSimulation::new(gas, dem, options(case, dem_dt), periodic(case))?;
    Ok((sim, residual))
}
