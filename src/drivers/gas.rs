//! The `model = "gas"` driver: builds the solver a case describes, runs the time loop and
//! writes `profiles.csv`, `history.csv`, VTK image data (2D/3D), plots and the summary results.

use std::path::Path;

use crate::case::GasCase;
use crate::case::gas::{BoundaryKind, InitialKind, PorosityProfile, StateSpec};
use crate::drivers::results::{GasResults, L1Error, Reflection, to_map};
use crate::drivers::{RunContext, RunReport};

use super::run_loop::{self, Control, Cursor, End, Finish, History, Model, Schedule, Targets};
use crate::error::Result;
use crate::gas::boundary::{Boundaries, Boundary, InflowState};
use crate::gas::eos::IdealGas;
use crate::gas::exact_riemann::ExactRiemann;
use crate::gas::grid::Grid;
use crate::gas::initial::{Initial, Slab, post_shock};
use crate::gas::law::Primitive;
use crate::gas::porosity::Porosity;
use crate::gas::profile::Profile;
use crate::gas::reference::Reference;
use crate::gas::solver::{Numerics, Scales, Solver};
use crate::output::csv::CsvWriter;
use crate::output::plot::{self, Chart, Series, Style};
use crate::output::progress::Progress;
use crate::output::{self, pvd, vti};
use crate::theory;

/// The solver and the exact reference a case describes.
pub struct Setup<const D: usize> {
    /// The solver at t = 0.
    pub solver: Solver<D>,
    /// The exact solution to compare with, where the case has one.
    pub reference: Option<Reference>,
}

fn slab(s: &StateSpec) -> Slab {
    Slab {
        rho: s.rho,
        u: s.u,
        p: s.p,
    }
}

/// The grid of the case: one length gives square cells.
pub fn grid<const D: usize>(case: &GasCase) -> Grid<D> {
    let cells: [usize; D] = std::array::from_fn(|k| case.grid.cells.0[k]);
    let lengths = &case.grid.length.0;
    let dx0 = lengths[0] / cells[0] as f64;
    let length: [f64; D] =
        std::array::from_fn(|k| lengths.get(k).copied().unwrap_or(dx0 * cells[k] as f64));
    let lower: [f64; D] =
        std::array::from_fn(|k| case.grid.origin.0.get(k).copied().unwrap_or(0.0));
    Grid::new(cells, lower, std::array::from_fn(|k| lower[k] + length[k]))
}

/// The initial condition, and the shock's (behind, ahead) states when there is one.
fn initial(
    case: &GasCase,
    gas: &IdealGas,
    x_length: f64,
    x0: f64,
) -> (Initial, Option<(Slab, Slab)>) {
    let i = &case.initial;
    match i.kind {
        InitialKind::Riemann => (
            Initial::Riemann {
                left: slab(&i.left),
                right: slab(&i.right),
                position: i.position,
            },
            None,
        ),
        InitialKind::Shock => {
            let ahead = Slab {
                rho: gas.density(case.gas.p0, case.gas.t0),
                u: 0.0,
                p: case.gas.p0,
            };
            let behind = post_shock(gas, i.mach, ahead);
            (
                Initial::Riemann {
                    left: behind,
                    right: ahead,
                    position: i.position,
                },
                Some((behind, ahead)),
            )
        }
        InitialKind::DensityWave => (
            Initial::DensityWave {
                mean: slab(&i.state),
                amplitude: i.amplitude,
                wavelength: i.wavelength.unwrap_or(x_length),
                origin: x0,
            },
            None,
        ),
        InitialKind::Uniform => (Initial::Uniform(slab(&i.state)), None),
    }
}

fn boundary(kind: BoundaryKind, inflow: Slab) -> Boundary {
    match kind {
        BoundaryKind::Transmissive => Boundary::Transmissive,
        BoundaryKind::Reflective => Boundary::Reflective,
        BoundaryKind::Periodic => Boundary::Periodic,
        BoundaryKind::Inflow => Boundary::Inflow(InflowState {
            rho: inflow.rho,
            u: inflow.u,
            p: inflow.p,
        }),
    }
}

/// Builds the solver and its reference from a validated case.
pub fn setup<const D: usize>(case: &GasCase) -> Result<Setup<D>> {
    let gas = IdealGas {
        gamma: case.gas.gamma,
        r: case.gas.r_gas,
    };
    let grid = grid::<D>(case);
    let (x_lo, x_hi) = (grid.lower[0], grid.upper[0]);
    let (init, shock) = initial(case, &gas, x_hi - x_lo, x_lo);
    let b = &case.boundary;
    // an inflow face holds `[boundary] inflow`, or the initial state next to it, moving
    // along the face's axis only
    let face = |k: usize, kind: BoundaryKind, x: f64| {
        let state = b.inflow.as_ref().map_or(init.at(x), slab);
        let u = if k == 0 { state.u } else { 0.0 };
        boundary(kind, Slab { u, ..state })
    };
    let boundaries = Boundaries {
        low: std::array::from_fn(|k| face(k, b.axis(k).0, x_lo)),
        high: std::array::from_fn(|k| face(k, b.axis(k).1, x_hi)),
    };
    let porosity = porosity(case, &grid, &boundaries);
    let numerics = Numerics {
        reconstruction: case.numerics.reconstruction,
        riemann: case.numerics.riemann,
        cfl: case.numerics.cfl,
    };
    let dx = grid.dx[0];
    let scales = scales(&init, &gas);
    let solver = Solver::new(grid, gas, numerics, boundaries, porosity, scales, |x| {
        init.cell_average(x[0] - 0.5 * dx, x[0] + 0.5 * dx)
            .primitive()
    })?;
    let reference = (case.porosity.profile == PorosityProfile::Uniform)
        .then(|| reference(case, init, shock, &gas, x_hi))
        .flatten();
    Ok(Setup { solver, reference })
}

/// The porosity field of `[porosity]`.
fn porosity<const D: usize>(
    case: &GasCase,
    grid: &Grid<D>,
    boundaries: &Boundaries<D>,
) -> Porosity<D> {
    let p = &case.porosity;
    Porosity::new(grid, boundaries, |x| match p.profile {
        PorosityProfile::Uniform => p.value,
        PorosityProfile::Step => {
            if x[0] < p.position {
                p.left
            } else {
                p.right
            }
        }
        PorosityProfile::Smooth => {
            p.left + (p.right - p.left) * 0.5 * (1.0 + ((x[0] - p.position) / p.width).tanh())
        }
    })
}

/// The reconstruction's scales: the densest and the highest-pressure initial state.
fn scales(init: &Initial, gas: &IdealGas) -> Scales {
    let states: Vec<Slab> = match *init {
        Initial::Riemann { left, right, .. } => vec![left, right],
        Initial::DensityWave {
            mean, amplitude, ..
        } => vec![Slab {
            rho: mean.rho * (1.0 + amplitude),
            ..mean
        }],
        Initial::Uniform(s) => vec![s],
    };
    let rho_ref = states.iter().map(|s| s.rho).fold(0.0, f64::max);
    let p_ref = states.iter().map(|s| s.p).fold(0.0, f64::max);
    Scales {
        rho: rho_ref,
        velocity: gas.sound_speed(rho_ref, p_ref),
        p: p_ref,
    }
}

/// The exact solution a uniform-porosity case is compared with, if it has one: a Riemann
/// problem, a shock reflecting from the wall at `wall`, a periodic density wave.
fn reference(
    case: &GasCase,
    init: Initial,
    shock: Option<(Slab, Slab)>,
    gas: &IdealGas,
    wall: f64,
) -> Option<Reference> {
    let b = &case.boundary;
    match (init, shock) {
        (Initial::Riemann { .. }, Some((behind, ahead)))
            if b.x_high == BoundaryKind::Reflective =>
        {
            let mirror = Primitive {
                rho: behind.rho,
                u: [-behind.u],
                p: behind.p,
            };
            Some(Reference::Reflection {
                behind,
                ahead,
                speed: case.initial.mach * gas.sound_speed(ahead.rho, ahead.p),
                position: case.initial.position,
                wall,
                reflected: ExactRiemann::new(behind.primitive(), mirror, gas.gamma),
            })
        }
        (
            Initial::Riemann {
                left,
                right,
                position,
            },
            _,
        ) => Some(Reference::Riemann {
            exact: ExactRiemann::new(left.primitive(), right.primitive(), gas.gamma),
            position,
        }),
        (wave @ Initial::DensityWave { .. }, _) if b.x_low == BoundaryKind::Periodic => {
            Some(Reference::Wave(wave))
        }
        _ => None,
    }
}

/// Runs the case and writes its outputs into `ctx.out_dir`.
pub fn run(case: &GasCase, ctx: &RunContext) -> Result<RunReport> {
    match case.dimension() {
        1 => run_in::<1>(case, ctx),
        2 => run_in::<2>(case, ctx),
        _ => run_in::<3>(case, ctx),
    }
}

/// Writers of the fields at output times.
struct Recorder<'a> {
    dir: &'a Path,
    profiles: CsvWriter,
    vtk: Option<Vec<(f64, String)>>,
}

impl Recorder<'_> {
    fn record<const D: usize>(&mut self, solver: &Solver<D>) -> Result<Profile> {
        let t = solver.time();
        let profile = Profile::of(solver);
        for i in 0..profile.x.len() {
            self.profiles.row(&[
                t,
                profile.x[i],
                profile.rho[i],
                profile.u[i],
                profile.p[i],
                profile.temperature[i],
                profile.eps[i],
            ])?;
        }
        if let Some(series) = &mut self.vtk {
            let file = format!("gas_{:04}.vti", series.len());
            vti::write_gas(&self.dir.join("vtk").join(&file), solver)?;
            series.push((t, file));
        }
        Ok(profile)
    }

    fn finish(&mut self) -> Result<()> {
        self.profiles.flush()?;
        if let Some(series) = &self.vtk {
            pvd::write_series(&self.dir.join("vtk").join("series.pvd"), series)?;
        }
        Ok(())
    }
}

/// The gas solver takes CFL steps, shortened to land on the output times and the end.
impl<const D: usize> Model for Solver<D> {
    fn time(&self) -> f64 {
        Solver::time(self)
    }

    fn steps(&self) -> u64 {
        Solver::steps(self)
    }

    fn advance(&mut self, targets: Targets) -> Result<()> {
        let dt = self.stable_dt();
        Ok(self.step(targets.step_from(Solver::time(self), dt))?)
    }
}

/// What a gas run writes: profiles (and VTK) at the output times and the end, the
/// conserved totals in `history.csv`.
struct Observer<'a> {
    recorder: Recorder<'a>,
    history: CsvWriter,
    /// Time of the last `history.csv` row.
    last_history: Option<f64>,
    /// The span-averaged profile of the last state written.
    profile: Option<Profile>,
}

impl Observer<'_> {
    /// A `history.csv` row: the totals and what left through the boundaries.
    fn history<const D: usize>(&mut self, solver: &Solver<D>) -> Result<()> {
        let totals = solver.totals();
        let out = solver.boundary_outflow();
        let mut row = vec![solver.time(), totals.mass];
        row.extend(totals.momentum);
        row.extend([totals.energy, out.mass, out.energy]);
        self.last_history = Some(solver.time());
        self.history.row(&row)
    }
}

impl<const D: usize> run_loop::Observer<Solver<D>> for Observer<'_> {
    fn snapshot(&mut self, solver: &Solver<D>) -> Result<()> {
        self.recorder.record(solver).map(|_| ())
    }

    fn record(&mut self, solver: &Solver<D>) -> Result<Control> {
        self.history(solver)?;
        Ok(Control::Continue)
    }

    /// The last good state, however the run ended (a failed step leaves the solver at the
    /// start of that step), once.
    fn finish(&mut self, solver: &Solver<D>, finish: Finish, _: Cursor) -> Result<()> {
        if finish.steps > 0 {
            self.profile = Some(self.recorder.record(solver)?);
            if self.last_history != Some(solver.time()) {
                self.history(solver)?;
            }
        }
        self.recorder.finish()?;
        self.history.flush()
    }
}

fn run_in<const D: usize>(case: &GasCase, ctx: &RunContext) -> Result<RunReport> {
    let Setup {
        mut solver,
        reference,
    } = setup::<D>(case)?;
    let dir = &ctx.out_dir;
    let vtk = (D > 1 && case.output.vtk).then(Vec::new);
    if vtk.is_some() {
        output::create_dir(&dir.join("vtk"))?;
    }
    let recorder = Recorder {
        dir,
        profiles: CsvWriter::create(
            &dir.join("profiles.csv"),
            &["t", "x", "rho", "u", "p", "T", "eps"],
        )?,
        vtk,
    };
    let axes = ["x", "y", "z"];
    let mut header = vec!["t".to_string(), "mass".to_string()];
    header.extend((0..D).map(|k| format!("momentum_{}", axes[k])));
    header.extend(["energy", "mass_outflow", "energy_outflow"].map(String::from));
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let history = CsvWriter::create(&dir.join("history.csv"), &header)?;
    let initial_totals = solver.totals();
    let mut observer = Observer {
        recorder,
        history,
        last_history: None,
        profile: None,
    };
    observer.recorder.record(&solver)?;
    observer.history(&solver)?;
    let end = match case.time.steps {
        Some(n) => End::Steps(n),
        None => End::Time(case.time.t_end),
    };
    let schedule = Schedule::new(end, case.output.times.clone())
        .with_history(History::Rows(case.output.history_rows.max(1)));
    let mut progress = Progress::new(1000, &case.name, ctx.quiet);
    let report = run_loop::run(&mut solver, &schedule, &mut observer, &mut progress)?;
    report.check_interrupted(dir, None)?;
    let loop_seconds = report.step_seconds;
    let profile = observer.profile.unwrap_or_else(|| Profile::of(&solver));
    let results = to_map(&results(
        case,
        &solver,
        &profile,
        reference.as_ref(),
        &initial_totals,
        loop_seconds,
    ))?;
    if case.output.plots {
        write_plots(dir, case, &solver, &profile, reference.as_ref())?;
    }
    Ok(RunReport {
        steps: solver.steps(),
        wall_seconds: loop_seconds,
        seed: None,
        results,
    })
}

/// Exact cell values of the final profile, if the case has a reference.
fn exact_profile<const D: usize>(
    solver: &Solver<D>,
    profile: &Profile,
    reference: Option<&Reference>,
) -> Option<Vec<Primitive<1>>> {
    let dx = solver.grid().dx[0];
    let t = solver.time();
    reference.map(|r| {
        profile
            .x
            .iter()
            .map(|&x| r.cell_value(x - 0.5 * dx, x + 0.5 * dx, t))
            .collect()
    })
}

fn results<const D: usize>(
    case: &GasCase,
    solver: &Solver<D>,
    profile: &Profile,
    reference: Option<&Reference>,
    initial: &crate::gas::solver::Totals<D>,
    loop_seconds: f64,
) -> GasResults {
    let grid = solver.grid();
    let cells = grid.interior_len();
    let now = solver.totals();
    let out = solver.boundary_outflow();
    let w = solver.primitives();
    let speed = grid
        .interior_indices()
        .map(|c| (0..D).map(|k| w.u[k][c] * w.u[k][c]).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    // how far any cell's density is from its x-row's span average (0 for planar flow)
    let span_variation = (D > 1).then(|| {
        let nx = grid.cells[0];
        grid.row_starts()
            .flat_map(|start| (0..nx).map(move |i| (start + i, i)))
            .map(|(c, i)| ((w.rho[c] - profile.rho[i]) / profile.rho[i]).abs())
            .fold(0.0, f64::max)
    });
    let min = |v: &[f64]| {
        grid.interior_indices()
            .map(|c| v[c])
            .fold(f64::INFINITY, f64::min)
    };
    let n = solver.numerics();
    GasResults {
        cells,
        dimension: D,
        t_end: solver.time(),
        cell_updates_per_second: cells as f64 * solver.steps() as f64 / loop_seconds,
        mass_rel_error: (now.mass + out.mass - initial.mass).abs() / initial.mass,
        energy_rel_error: (now.energy + out.energy - initial.energy).abs() / initial.energy,
        max_speed: speed,
        span_variation,
        min_rho: min(&w.rho),
        min_p: min(&w.p),
        l1_error: exact_profile(solver, profile, reference).map(|exact| {
            let dx = grid.dx[0];
            let mut e = L1Error::default();
            for (i, x) in exact.iter().enumerate() {
                e.rho += (profile.rho[i] - x.rho).abs() * dx;
                e.u += (profile.u[i] - x.u[0]).abs() * dx;
                e.p += (profile.p[i] - x.p).abs() * dx;
            }
            e
        }),
        reflection: reflection(case, solver, profile, reference),
        reconstruction: n.reconstruction,
        riemann: n.riemann,
    }
}

/// A reflection case's reflected state: Eqs. 16 and 26, the exact solution, and the
/// final profile's mean over the middle 40 % between the reflected shock and the wall
/// (away from the shock's smearing and the wall-heating error of shock capturing).
fn reflection<const D: usize>(
    case: &GasCase,
    solver: &Solver<D>,
    profile: &Profile,
    reference: Option<&Reference>,
) -> Option<Reflection> {
    let Some(reference @ Reference::Reflection { reflected, .. }) = reference else {
        return None;
    };
    let measured = reference.reflected_shock(solver.time()).and_then(|x_r| {
        let wall = solver.grid().upper[0];
        let (a, b) = (x_r + 0.3 * (wall - x_r), wall - 0.3 * (wall - x_r));
        let inside: Vec<usize> = (0..profile.x.len())
            .filter(|&i| profile.x[i] >= a && profile.x[i] <= b)
            .collect();
        (!inside.is_empty()).then(|| {
            let n = inside.len() as f64;
            (
                inside.iter().map(|&i| profile.p[i]).sum::<f64>() / n,
                inside.iter().map(|&i| profile.temperature[i]).sum::<f64>() / n,
            )
        })
    });
    let g = case.gas.gamma;
    Some(Reflection {
        reflected_p_eq16: theory::reflected_pressure(case.initial.mach, g, case.gas.p0),
        reflected_t_eq26: theory::reflected_temperature(case.initial.mach, g, case.gas.t0),
        reflected_p_exact: reflected.p_star,
        reflected_t_exact: solver
            .gas()
            .temperature(reflected.rho_star(true), reflected.p_star),
        reflected_p: measured.map(|m| m.0),
        reflected_t: measured.map(|m| m.1),
    })
}

fn write_plots<const D: usize>(
    dir: &Path,
    case: &GasCase,
    solver: &Solver<D>,
    profile: &Profile,
    reference: Option<&Reference>,
) -> Result<()> {
    let dir = dir.join("plots");
    output::create_dir(&dir)?;
    let exact = exact_profile(solver, profile, reference);
    let t = solver.time();
    let span = if D > 1 { ", span-averaged" } else { "" };
    type Field<'a> = (&'a str, &'a str, &'a [f64], fn(&Primitive<1>) -> f64);
    let fields: [Field; 3] = [
        ("rho", "density (kg/m3)", &profile.rho, |w| w.rho),
        ("u", "velocity (m/s)", &profile.u, |w| w.u[0]),
        ("p", "pressure (Pa)", &profile.p, |w| w.p),
    ];
    for (name, label, values, pick) in fields {
        let mut chart = Chart {
            title: format!("{}: {name} at t = {t:.4e} s{span}", case.name),
            x_label: "x (m)".into(),
            y_label: label.into(),
            ..Chart::default()
        };
        chart.series.push(Series::new(
            "solver",
            profile
                .x
                .iter()
                .copied()
                .zip(values.iter().copied())
                .collect(),
            Style::Line,
        ));
        if let Some(exact) = &exact {
            chart.series.push(Series::new(
                "exact",
                profile
                    .x
                    .iter()
                    .copied()
                    .zip(exact.iter().map(pick))
                    .collect(),
                Style::Dashed,
            ));
        }
        plot::write_png(&dir.join(format!("{name}.png")), &chart)?;
    }
    Ok(())
}
