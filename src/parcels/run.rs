//! The `model = "dem"` driver: sets up the parcels (a packing or a collision test), runs
//! the stepper and writes `parcels.csv`, `profiles.csv`, `vtk/`, the figures and the results.

use std::path::Path;
use std::time::Instant;

use serde_json::{Map, Value};

use crate::case::CaseError;
use crate::case::Invalid;
use crate::case::bed::{Bed, ColumnModel};
use crate::case::common::NumericsModel;
use crate::case::dem::{DemCase, Setup};
use crate::error::{Error, Result};
use crate::output::csv::CsvWriter;
use crate::output::plot::{self, Chart, DiscPicture, Series, Style};
use crate::output::progress::Progress;
use crate::output::{self, json_number, pvd, vtu};
use crate::run::{RunContext, RunReport};

use super::boundary::Domain;
use super::packing::{Packing, PackingError, pack};
use super::profile::Profile;
use super::random::{Random, STREAM_VELOCITY};
use super::store::Parcels;
use super::verlet::{Instability, NoExternal, Simulation, smallest_contact_time};
use super::voronoi;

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

/// The packing of a bed's tables (a DEM or a CMP-PIC case's), at rest.
pub fn pack_bed<const D: usize>(
    bed: &Bed<'_, impl ColumnModel + NumericsModel>,
) -> Result<Packing<D>> {
    pack(&bed.packing_spec::<D>()).map_err(|e| match e {
        PackingError::Unreachable { .. } => {
            let (key, value) = bed.column.target_key();
            Error::Case(CaseError::Limit {
                invalid: Invalid::new(key, value, e.to_string()),
            })
        }
        PackingError::Unstable(instability) => unstable(instability),
    })
}

fn prepare<const D: usize>(case: &DemCase) -> Result<Prepared<D>> {
    let bed = case.bed();
    match case.initial.setup {
        Setup::Packing => {
            let start = Instant::now();
            let packing = pack_bed::<D>(&bed)?;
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
            domain: Domain::with_walls(case.column.extent(), bed.periodic()),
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
    let model = case.parcels.model();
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
    let law = case.contact.law();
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

    let total_steps = (case.time.t_end / dt).round() as u64;
    let mut events: Vec<u64> = case
        .output
        .times
        .iter()
        .map(|t| (t / dt).round() as u64)
        .collect();
    events.push(total_steps);
    events.sort_unstable();
    events.dedup();
    let mut progress = Progress::new(total_steps, &case.name, ctx.quiet);
    let mut solve_seconds = 0.0;
    let mut failure = None;
    'events: for &event in events.iter().filter(|&&e| e > 0) {
        while sim.steps < event {
            let block = (event - sim.steps).min(BLOCK);
            let start = Instant::now();
            let advanced = sim.advance(block, &mut NoExternal);
            solve_seconds += start.elapsed().as_secs_f64();
            if let Err(instability) = advanced {
                failure = Some(instability);
                break 'events;
            }
            progress.set(sim.steps);
        }
        snapshot(case, &sim, &mut writers, dir)?;
    }
    progress.finish();
    // Keep the last good output whether or not the run finished.
    if let Some(out) = writers.parcels.take() {
        out.finish()?;
    }
    let Writers {
        profiles,
        vtk,
        profile_history,
        ..
    } = writers;
    profiles.finish()?;
    if case.output.vtk {
        pvd::write_series(&dir.join("vtk").join("series.pvd"), &vtk)?;
    }
    if let Some(instability) = failure {
        return Err(unstable(instability));
    }
    if case.output.plots {
        write_profile_plot::<D>(case, &profile_history, dir)?;
    }

    let mut r = Map::new();
    let n = sim.parcels.len();
    r.insert("parcels".into(), n.into());
    r.insert("dimension".into(), D.into());
    r.insert("threads".into(), rayon::current_num_threads().into());
    r.insert("dt".into(), json_number(dt));
    r.insert("contact_time_min".into(), json_number(t_c));
    if let Some((max_overlap, steps, seconds)) = prepared.packing {
        let phi_target = case.column.phi_target();
        r.insert("phi_target".into(), json_number(phi_target));
        r.insert(
            "phi_target_3d".into(),
            json_number(case.column.phi_3d(phi_target)),
        );
        let phi_achieved = sim.parcels.solid_measure() / sim.domain.measure();
        r.insert("phi_achieved".into(), json_number(phi_achieved));
        r.insert(
            "phi_achieved_3d".into(),
            json_number(case.column.phi_3d(phi_achieved)),
        );
        r.insert("max_overlap_rel".into(), json_number(max_overlap));
        r.insert("packing_steps".into(), steps.into());
        r.insert("packing_seconds".into(), json_number(seconds));
    }
    if D == 2 {
        let mean = phi_local_initial.iter().sum::<f64>() / n.max(1) as f64;
        r.insert("phi_local_mean".into(), json_number(mean));
    }
    r.insert(
        "parcel_steps_per_second".into(),
        if sim.steps > 0 && solve_seconds > 0.0 {
            json_number(n as f64 * sim.steps as f64 / solve_seconds)
        } else {
            Value::Null
        },
    );
    r.insert("neighbour_rebuilds".into(), sim.rebuilds.into());
    if case.initial.setup == Setup::Collision {
        let after = velocities_by_id(&sim.parcels);
        let pair = -(after[1] - after[0]) / (initial_velocity[1] - initial_velocity[0]);
        let wall = -after[2] / initial_velocity[2];
        let mut m = Map::new();
        m.insert("pair".into(), json_number(pair));
        m.insert("wall".into(), json_number(wall));
        r.insert("restitution_measured".into(), Value::Object(m));
    }
    Ok(RunReport {
        steps: sim.steps,
        wall_seconds: solve_seconds,
        seed: Some(case.initial.seed),
        results: r,
    })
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
