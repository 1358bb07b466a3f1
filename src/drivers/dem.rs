//! The `model = "dem"` driver: sets up the parcels (a packing or a collision test), runs
//! the stepper and writes `parcels.csv`, `profiles.csv`, `vtk/`, the figures and the results.

use std::path::Path;
use std::time::Instant;

use crate::case::CaseError;
use crate::case::Invalid;
use crate::case::dem::{DemCase, MassModel as CaseMassModel, Setup, XBoundary};
use crate::drivers::results::{DemResults, PackingResults, Restitution, to_map};
use crate::drivers::{RunContext, RunReport};

use super::run_loop::{self, Cursor, End, Ending, Finish, Model, Schedule, Targets};
use crate::error::{Error, Result};
use crate::output::csv::CsvWriter;
use crate::output::plot::{self, Chart, DiscPicture, Series, Style};
use crate::output::progress::Progress;
use crate::output::{self, pvd, vtu};

use crate::parcels::boundary::Domain;
use crate::parcels::contact::ContactLaw;
use crate::parcels::packing::{PackingError, PackingSpec, pack};
use crate::parcels::profile::Profile;
use crate::parcels::random::{Random, STREAM_VELOCITY};
use crate::parcels::store::{MassModel, Parcels};
use crate::parcels::verlet::{Instability, NoExternal, Simulation, smallest_contact_time};
use crate::parcels::voronoi;

/// Steps between progress updates (and the longest uninterrupted `advance`).
const BLOCK: u64 = 1000;

/// What the setup produced besides the parcels.
struct Prepared<const D: usize> {
    parcels: Parcels<D>,
    domain: Domain<D>,
    /// Packing: largest overlap, relaxation steps, seconds.
    packing: Option<(f64, u64, f64)>,
}

/// The parcels and box a case starts from (its packing with the initial velocities, or
/// the collision set-up), for benchmarks and callers that drive the stepper themselves.
pub fn initial_state<const D: usize>(case: &DemCase) -> Result<(Parcels<D>, Domain<D>)> {
    let prepared = prepare::<D>(case)?;
    Ok((prepared.parcels, prepared.domain))
}

/// Runs the case and writes its outputs into `ctx.out_dir`.
pub fn run(case: &DemCase, ctx: &RunContext) -> Result<RunReport> {
    match case.column.dimension {
        2 => run_in::<2>(case, ctx),
        _ => run_in::<3>(case, ctx),
    }
}

fn mass_model(case: &DemCase) -> MassModel {
    match case.parcels.mass_model {
        CaseMassModel::Sphere => MassModel::Sphere,
        CaseMassModel::Disc => MassModel::Disc {
            thickness: case.parcels.disc_thickness,
        },
    }
}

fn extent<const D: usize>(case: &DemCase) -> [f64; D] {
    std::array::from_fn(|k| {
        if k == 0 {
            case.column.length
        } else {
            case.column.span[k - 1]
        }
    })
}

fn periodic<const D: usize>(case: &DemCase) -> [bool; D] {
    std::array::from_fn(|k| k > 0 || case.boundary.x == XBoundary::Periodic)
}

fn prepare<const D: usize>(case: &DemCase) -> Result<Prepared<D>> {
    let c = &case.column;
    match case.initial.setup {
        Setup::Packing => {
            let spec = PackingSpec::<D> {
                extent: extent(case),
                periodic: periodic(case),
                phi_target: case.phi_target(),
                d_min: c.d_min,
                d_max: c.d_max,
                rho_p: c.rho_p,
                mass_model: mass_model(case),
                particle_diameter: c.d_p,
                stiffness: case.contact.k_n,
                max_overlap_rel: case.packing.max_overlap,
                seed: case.initial.seed,
            };
            let start = Instant::now();
            let packing = pack(&spec).map_err(|e| match e {
                PackingError::Unreachable { .. } => Error::Case(CaseError::Limit {
                    invalid: Invalid::new(
                        if c.phi_2d.is_some() {
                            "column.phi_2d"
                        } else {
                            "column.phi0"
                        },
                        if c.phi_2d.is_some() {
                            case.phi_target()
                        } else {
                            c.phi0
                        },
                        e.to_string(),
                    ),
                }),
                PackingError::Unstable(instability) => unstable(instability),
            })?;
            let seconds = start.elapsed().as_secs_f64();
            let mut parcels = packing.parcels;
            if case.initial.speed > 0.0 {
                random_velocities(&mut parcels, case.initial.speed, case.initial.seed);
            }
            Ok(Prepared {
                parcels,
                domain: packing.domain,
                packing: Some((packing.max_overlap_rel, packing.steps, seconds)),
            })
        }
        Setup::Collision => Ok(Prepared {
            parcels: collision_parcels(case),
            domain: Domain::with_walls(extent(case), periodic(case)),
            packing: None,
        }),
    }
}

/// Random directions at `speed`, then the mass-weighted mean removed (zero momentum).
fn random_velocities<const D: usize>(parcels: &mut Parcels<D>, speed: f64, seed: u64) {
    let mut random = Random::new(seed, STREAM_VELOCITY);
    for v in parcels.velocity.iter_mut() {
        *v = random.unit_vector::<D>().map(|c| speed * c);
    }
    let total_mass: f64 = parcels.mass.iter().sum();
    let momentum = parcels.momentum();
    for v in parcels.velocity.iter_mut() {
        for k in 0..D {
            v[k] -= momentum[k] / total_mass;
        }
    }
}

/// Parcel 0 (d_min) and parcel 1 (d_max) head-on at the column centre with zero total
/// momentum and relative speed `initial.speed`; parcel 2 (d_min) moving at that speed
/// onto the wall at x = 0. Each starts a thousandth of d_min from contact.
fn collision_parcels<const D: usize>(case: &DemCase) -> Parcels<D> {
    let c = &case.column;
    let model = mass_model(case);
    let (m0, m1) = (model.mass(c.d_min, c.rho_p), model.mass(c.d_max, c.rho_p));
    let speed = case.initial.speed;
    let gap = 1e-3 * c.d_min;
    let mut centre: [f64; D] =
        std::array::from_fn(|k| if k == 0 { 0.0 } else { 0.5 * c.span[k - 1] });
    let along = |x: f64, centre: &mut [f64; D]| {
        centre[0] = x;
        *centre
    };
    let velocity = |u: f64| -> [f64; D] { std::array::from_fn(|k| if k == 0 { u } else { 0.0 }) };
    let mut parcels = Parcels::new();
    let middle = 0.5 * c.length;
    let half_contact = 0.25 * (c.d_min + c.d_max) + 0.5 * gap;
    parcels.push(
        along(middle - half_contact, &mut centre),
        velocity(speed * m1 / (m0 + m1)),
        c.d_min,
        m0,
        c.d_p,
    );
    parcels.push(
        along(middle + half_contact, &mut centre),
        velocity(-speed * m0 / (m0 + m1)),
        c.d_max,
        m1,
        c.d_p,
    );
    parcels.push(
        along(0.5 * c.d_min + gap, &mut centre),
        velocity(-speed),
        c.d_min,
        m0,
        c.d_p,
    );
    parcels
}

/// The run error of an unstable DEM step: where and when.
pub(crate) fn unstable(instability: Instability) -> Error {
    let location = instability
        .location
        .iter()
        .map(|x| format!("{x:.6e}"))
        .collect::<Vec<_>>()
        .join(", ");
    Error::Unstable {
        t: instability.time,
        location: format!("near x = ({location}) m"),
        detail: instability.detail,
    }
}

/// Open output files of a run.
struct Writers {
    parcels: Option<CsvWriter>,
    profiles: CsvWriter,
    vtk: Vec<(f64, String)>,
    /// Span-averaged φ(x) of each snapshot, for the figure.
    profile_history: Vec<(f64, Vec<(f64, f64)>)>,
}

/// One snapshot: every parcel by id, the profiles and a VTK file; returns the local
/// solid fractions (by id).
fn snapshot<const D: usize>(
    case: &DemCase,
    sim: &Simulation<D>,
    writers: &mut Writers,
    dir: &Path,
) -> Result<Vec<f64>> {
    let t = sim.time;
    let vtk = case
        .output
        .vtk
        .then(|| format!("parcels_{:04}.vtu", writers.vtk.len()));
    let (profile, phi_local) = write_parcels(
        sim,
        t,
        case.output.profile_dx,
        writers.parcels.as_mut(),
        vtk.as_ref()
            .map(|name| dir.join("vtk").join(name))
            .as_deref(),
    )?;
    for ((x, phi), u) in profile.x.iter().zip(&profile.phi).zip(&profile.velocity) {
        writers.profiles.row(&[t, *x, *phi, *u])?;
    }
    writers.profile_history.push((
        t,
        profile
            .x
            .iter()
            .copied()
            .zip(profile.phi.iter().copied())
            .collect(),
    ));
    if let Some(name) = vtk {
        writers.vtk.push((t, name));
    }
    Ok(phi_local)
}

/// The DEM steps with a fixed Δt: it reaches a time at the step nearest to it.
impl<const D: usize> Model for Simulation<D> {
    fn time(&self) -> f64 {
        self.time
    }

    fn steps(&self) -> u64 {
        self.steps
    }

    fn reached(&self, t: f64) -> bool {
        self.steps >= (t / self.dt).round() as u64
    }

    fn advance(&mut self, targets: Targets) -> Result<()> {
        let goal = (targets.event / self.dt).round() as u64;
        let block = goal.saturating_sub(self.steps).clamp(1, BLOCK);
        Ok(Simulation::advance(self, block, &mut NoExternal)?)
    }
}

/// What a DEM run writes: a snapshot (parcels, profiles, VTK) at every output time and
/// at the end.
struct Observer<'a, const D: usize> {
    case: &'a DemCase,
    writers: Writers,
    dir: &'a Path,
}

impl<const D: usize> run_loop::Observer<Simulation<D>> for Observer<'_, D> {
    fn snapshot(&mut self, sim: &Simulation<D>) -> Result<()> {
        snapshot(self.case, sim, &mut self.writers, self.dir).map(|_| ())
    }

    fn finish(&mut self, sim: &Simulation<D>, finish: Finish, _: Cursor) -> Result<()> {
        // the last state is written however the run ended, but after a failed step (and
        // not again when no step was taken: a packing alone)
        if finish.ending != Ending::Failed && finish.steps > 0 {
            self.snapshot(sim)?;
        }
        if let Some(out) = self.writers.parcels.as_mut() {
            out.flush()?;
        }
        self.writers.profiles.flush()?;
        if self.case.output.vtk {
            pvd::write_series(&self.dir.join("vtk").join("series.pvd"), &self.writers.vtk)?;
        }
        Ok(())
    }
}

/// Header of `parcels.csv`.
pub const PARCELS_HEADER: [&str; 10] =
    ["t", "id", "x", "y", "z", "vx", "vy", "vz", "d", "phi_local"];

/// Writes every parcel by id at time `t` as `parcels.csv` rows and (when given) a `.vtu`
/// file; returns the span-averaged profile (bins of `bin` m) and φ_local by id.
pub fn write_parcels<const D: usize>(
    sim: &Simulation<D>,
    t: f64,
    bin: f64,
    csv: Option<&mut CsvWriter>,
    vtu_path: Option<&Path>,
) -> Result<(Profile, Vec<f64>)> {
    let p = &sim.parcels;
    let domain = &sim.domain;
    let order = p.index_of_ids();
    let mut position: Vec<[f64; D]> = order.iter().map(|&k| p.position[k as usize]).collect();
    for x in position.iter_mut() {
        domain.wrap(x);
    }
    let diameter: Vec<f64> = order.iter().map(|&k| p.diameter[k as usize]).collect();
    // Between neighbour rebuilds parcels may sit up to a skin outside a periodic box.
    let mut wrapped = p.clone();
    for x in wrapped.position.iter_mut() {
        domain.wrap(x);
    }
    let profile = Profile::along_x(&wrapped, domain, bin);
    let phi_local = local_fraction(&position, &diameter, domain, &profile);
    let point =
        |x: &[f64; D]| -> [f64; 3] { std::array::from_fn(|k| if k < D { x[k] } else { 0.0 }) };
    let velocity: Vec<[f64; 3]> = order
        .iter()
        .map(|&k| point(&p.velocity[k as usize]))
        .collect();
    if let Some(out) = csv {
        for id in 0..position.len() {
            let x = point(&position[id]);
            let v = velocity[id];
            out.row(&[
                t,
                id as f64,
                x[0],
                x[1],
                x[2],
                v[0],
                v[1],
                v[2],
                diameter[id],
                phi_local[id],
            ])?;
        }
    }
    if let Some(path) = vtu_path {
        let points: Vec<[f64; 3]> = position.iter().map(point).collect();
        let ids: Vec<f64> = (0..points.len()).map(|id| id as f64).collect();
        vtu::write_points(
            path,
            &points,
            &[
                ("id", &ids),
                ("diameter", &diameter),
                ("phi_local", &phi_local),
            ],
            &[("velocity", &velocity)],
        )?;
    }
    Ok((profile, phi_local))
}

/// φ_local per parcel: the radical Voronoi fraction in 2D; in 3D (no tessellation yet)
/// the span-averaged fraction of the parcel's profile bin.
fn local_fraction<const D: usize>(
    position: &[[f64; D]],
    diameter: &[f64],
    domain: &Domain<D>,
    profile: &Profile,
) -> Vec<f64> {
    if D == 2 {
        let planar: Vec<[f64; 2]> = position.iter().map(|x| [x[0], x[1]]).collect();
        let plane = Domain::<2> {
            low: [domain.low[0], domain.low[1]],
            high: [domain.high[0], domain.high[1]],
            periodic: [domain.periodic[0], domain.periodic[1]],
            walls: Vec::new(),
        };
        return voronoi::local_volume_fraction(&planar, diameter, &plane);
    }
    let width = profile
        .x
        .get(1)
        .map_or(domain.length(0), |x1| x1 - profile.x[0]);
    position
        .iter()
        .map(|x| {
            let b = ((x[0] - domain.low[0]) / width).floor().max(0.0) as usize;
            profile.phi[b.min(profile.phi.len() - 1)]
        })
        .collect()
}

fn run_in<const D: usize>(case: &DemCase, ctx: &RunContext) -> Result<RunReport> {
    let dir = &ctx.out_dir;
    let prepared = prepare::<D>(case)?;
    let mut domain = prepared.domain;
    if case.boundary.piston_speed > 0.0 {
        for wall in domain
            .walls
            .iter_mut()
            .filter(|w| w.axis == 0 && w.normal_sign > 0.0)
        {
            wall.velocity = case.boundary.piston_speed;
        }
    }
    let law = if case.contact.no_tension {
        ContactLaw::without_tension(case.contact.k_n, case.contact.restitution)
    } else {
        ContactLaw::new(case.contact.k_n, case.contact.restitution)
    };
    let t_c = smallest_contact_time(&prepared.parcels.mass, &law);
    let dt = case.numerics.dt_fraction * t_c;
    let mut sim = Simulation::new(prepared.parcels, domain, law, dt, case.numerics.skin);
    let initial_velocity = velocities_by_id(&sim.parcels);

    if case.output.vtk {
        output::create_dir(&dir.join("vtk"))?;
    }
    let mut writers = Writers {
        parcels: if case.output.parcels {
            Some(CsvWriter::create(
                &dir.join("parcels.csv"),
                &PARCELS_HEADER,
            )?)
        } else {
            None
        },
        profiles: CsvWriter::create(&dir.join("profiles.csv"), &["t", "x", "phi", "u_p"])?,
        vtk: Vec::new(),
        profile_history: Vec::new(),
    };
    let phi_local_initial = snapshot(case, &sim, &mut writers, dir)?;
    if case.output.plots && D == 2 && case.initial.setup == Setup::Packing {
        write_packing_picture(case, &sim, &phi_local_initial, dir)?;
    }

    let schedule = Schedule::new(End::Time(case.time.t_end), case.output.times.clone());
    let mut progress = Progress::new(1000, &case.name, ctx.quiet);
    let mut observer = Observer { case, writers, dir };
    let report = run_loop::run(&mut sim, &schedule, &mut observer, &mut progress)?;
    report.check_interrupted(dir, None)?;
    let solve_seconds = report.step_seconds;
    let Writers {
        profile_history, ..
    } = observer.writers;
    if case.output.plots {
        write_profile_plot::<D>(case, &profile_history, dir)?;
    }

    let results = Ran {
        sim: &sim,
        contact_time: t_c,
        packing: prepared.packing,
        phi_local_initial: &phi_local_initial,
        initial_velocity: &initial_velocity,
        solve_seconds,
    }
    .results(case);
    Ok(RunReport {
        steps: sim.steps,
        wall_seconds: solve_seconds,
        seed: Some(case.initial.seed),
        results: to_map(&results)?,
    })
}

/// What a finished DEM run's results are made of.
struct Ran<'a, const D: usize> {
    sim: &'a Simulation<D>,
    /// Contact time of the lightest contact (s).
    contact_time: f64,
    /// The packing generator's largest relative overlap, steps and seconds.
    packing: Option<(f64, u64, f64)>,
    phi_local_initial: &'a [f64],
    /// x-velocity of each parcel by id at t = 0 (m/s).
    initial_velocity: &'a [f64],
    /// The time loop's seconds.
    solve_seconds: f64,
}

impl<const D: usize> Ran<'_, D> {
    fn results(self, case: &DemCase) -> DemResults {
        let sim = self.sim;
        let n = sim.parcels.len();
        let phi_achieved = sim.parcels.solid_measure() / sim.domain.measure();
        let packing = self
            .packing
            .map(|(max_overlap, steps, seconds)| PackingResults {
                phi_target: case.phi_target(),
                phi_target_3d: case.phi_3d(case.phi_target()),
                phi_achieved,
                phi_achieved_3d: case.phi_3d(phi_achieved),
                max_overlap_rel: max_overlap,
                packing_steps: steps,
                packing_seconds: seconds,
            });
        DemResults {
            parcels: n,
            dimension: D,
            threads: rayon::current_num_threads(),
            dt: sim.dt,
            contact_time_min: self.contact_time,
            packing,
            phi_local_mean: (D == 2)
                .then(|| self.phi_local_initial.iter().sum::<f64>() / n.max(1) as f64),
            parcel_steps_per_second: (sim.steps > 0 && self.solve_seconds > 0.0)
                .then(|| n as f64 * sim.steps as f64 / self.solve_seconds),
            neighbour_rebuilds: sim.rebuilds,
            restitution_measured: (case.initial.setup == Setup::Collision)
                .then(|| self.restitution()),
        }
    }

    /// The collision test's restitution: the pair (ids 0, 1) and the parcel at the wall (2).
    fn restitution(&self) -> Restitution {
        let (before, after) = (self.initial_velocity, velocities_by_id(&self.sim.parcels));
        Restitution {
            pair: -(after[1] - after[0]) / (before[1] - before[0]),
            wall: -after[2] / before[2],
        }
    }
}

/// x-velocity of each parcel by id.
fn velocities_by_id<const D: usize>(parcels: &Parcels<D>) -> Vec<f64> {
    parcels
        .index_of_ids()
        .iter()
        .map(|&k| parcels.velocity[k as usize][0])
        .collect()
}

fn write_profile_plot<const D: usize>(
    case: &DemCase,
    profile_history: &[(f64, Vec<(f64, f64)>)],
    dir: &Path,
) -> Result<()> {
    let plots = dir.join("plots");
    output::create_dir(&plots)?;
    let series = profile_history
        .iter()
        .map(|(t, points)| Series::new(format!("t = {t:.3e} s"), points.clone(), Style::Line))
        .collect();
    plot::write_png(
        &plots.join("phi_profile.png"),
        &Chart {
            title: format!("{}: span-averaged solid fraction", case.name),
            x_label: "x (m)".into(),
            y_label: if D == 2 {
                "phi (2D area fraction)".into()
            } else {
                "phi".into()
            },
            series,
            ..Chart::default()
        },
    )
}

/// The packing at t = 0 coloured by φ_local (the paper's Fig. 3 inset): a window of the
/// column at most five spans long, so that the discs stay visible.
fn write_packing_picture<const D: usize>(
    case: &DemCase,
    sim: &Simulation<D>,
    phi_local: &[f64],
    dir: &Path,
) -> Result<()> {
    let plots = dir.join("plots");
    output::create_dir(&plots)?;
    let span = case.column.span[0];
    let window = case.column.length.min(5.0 * span);
    let p = &sim.parcels;
    let order = p.index_of_ids();
    let discs: Vec<(f64, f64, f64, f64)> = (0..p.len())
        .filter_map(|id| {
            let k = order[id] as usize;
            let mut x = p.position[k];
            sim.domain.wrap(&mut x);
            (x[0] <= window).then(|| (x[0], x[1], 0.5 * p.diameter[k], phi_local[id]))
        })
        .collect();
    plot::write_discs_png(
        &plots.join("packing.png"),
        &DiscPicture {
            title: format!(
                "{}: local area fraction (radical Voronoi), 0.6 dark to 0.95 yellow",
                case.name
            ),
            discs,
            x_range: (0.0, window),
            y_range: (0.0, span),
            value_range: (0.6, 0.95),
        },
        1600,
    )
}
