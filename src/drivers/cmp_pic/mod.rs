//! The `model = "cmp-pic"` driver: sets up the shock tube (or the closed box), runs the
//! coupled stepper and writes `profiles.csv`, `history.csv`, `parcels.csv`, `vtk/`, the
//! figures and the results of SPEC §3.5.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::case::cmp_pic::{CmpPicCase, GasStart};
use crate::drivers::results::{CmpPicResults, Restart, Seconds, to_map};
use crate::drivers::{RunContext, RunReport, same_folder};
use serde_json::{Map, Value};

use super::run_loop::{
    self, Control, Cursor, End, Ending, Finish, History, LANDING, Model, Schedule, Targets,
};
use crate::error::Result;
use crate::output::csv::{CsvWriter, format_number};
use crate::output::progress::Progress;
use crate::output::{self, pvd};
use crate::parcels::store::contact_measure;
use crate::theory;

use crate::coupling::CoupledSimulation;
use crate::coupling::diagnostics::{Front, FrontSettings, Profile, Record, SURFACE_CLEARANCE};

use checkpoint::{Bed, DriverState};

pub mod checkpoint;
pub mod curtain;
pub mod plots;
pub mod setup;
mod summary;

/// Steady-window averages use the records whose front head is within this fraction of
/// the column from its initial face.
pub const STEADY_FRACTION: f64 = 0.75;

/// Header of `profiles.csv` (INTERFACE.md).
pub const PROFILE_HEADER: [&str; 11] = [
    "t", "x", "chi", "theta", "p", "rho", "u_f", "T", "phi", "eps", "u_p",
];

/// Front columns of `history.csv`, before the probes.
const HISTORY_FRONT: [&str; 17] = [
    "t",
    "x_us",
    "x_cf",
    "x_cf_tail",
    "x_cf_head",
    "w_cf",
    "u_comp",
    "phi_comp",
    "theta_plateau",
    "P_upstream",
    "u_spike",
    "T_spike",
    "w_cf_crossings",
    "x_cf_phi",
    "w_cf_phi",
    "u_plug",
    "phi_plug",
];

/// Conservation columns of `history.csv`, after the probes (x components; energies in J).
const HISTORY_TOTALS: [&str; 6] = [
    "momentum_gas",
    "momentum_parcels",
    "momentum_total",
    "energy_gas",
    "energy_parcels",
    "energy_total",
];

/// Budget columns of `history.csv`, last (cumulative since t = 0; x components, N s; J):
/// the `momentum_budget` and `energy_budget` of docs/summary.md at every record.
const HISTORY_BUDGETS: [&str; 12] = [
    "momentum_gas_outflow",
    "momentum_solid_through_ends",
    "momentum_walls",
    "momentum_drag_on_parcels",
    "momentum_drag_from_gas",
    "momentum_residual",
    "energy_gas_outflow",
    "energy_drag_work_on_parcels",
    "energy_drag_work_from_gas",
    "energy_pressure_work",
    "energy_nozzling",
    "energy_nozzling_not_conserved",
];

/// The name of a probe's column: `p_probe_<distance from the column face in mm>`.
pub fn probe_column(distance: f64) -> String {
    format!(
        "p_probe_{}",
        format_number((distance * 1e3 * 1e6).round() / 1e6)
    )
}

/// Runs the case and writes its outputs into `ctx.out_dir`.
pub fn run(case: &CmpPicCase, ctx: &RunContext) -> Result<RunReport> {
    run_from(case, ctx, None)
}

/// Continues the run whose output folder `from` holds a [`checkpoint::FILE`], under
/// `case` (its resolved case, perhaps with a later `time.t_end`), writing into
/// `ctx.out_dir`: profiles and history from the restart time on, a summary of the whole run.
pub fn restart(case: &CmpPicCase, ctx: &RunContext, from: &Path) -> Result<RunReport> {
    run_from(case, ctx, Some(from))
}

fn run_from(case: &CmpPicCase, ctx: &RunContext, from: Option<&Path>) -> Result<RunReport> {
    match case.column.dimension {
        2 => run_in::<2>(case, ctx, from),
        _ => run_in::<3>(case, ctx, from),
    }
}

fn bed<const D: usize>(case: &CmpPicCase, sim: &CoupledSimulation<D>) -> Bed {
    let p = &sim.dem.parcels;
    let column_measure = case.filled_length() * case.column.span.iter().product::<f64>();
    let solid: f64 = p.diameter.iter().map(|&d| contact_measure::<D>(d)).sum();
    let phi0 = solid / column_measure;
    let mean_diameter = p.diameter.iter().sum::<f64>() / p.len().max(1) as f64;
    let clearance = SURFACE_CLEARANCE * mean_diameter;
    let start = case.column_start();
    let profile = Profile::of(sim);
    let grid = sim.gas.grid();
    let eps = &sim.gas.porosity().eps;
    let solid_3d: f64 =
        grid.interior_indices().map(|c| 1.0 - eps[c]).sum::<f64>() * grid.cell_volume();
    Bed {
        phi0,
        phi0_interior: profile.mean_over(
            &profile.phi,
            start + clearance,
            start + case.filled_length() - clearance,
        ),
        phi0_3d: case.column.phi_3d(phi0),
        phi0_eff: solid_3d / column_measure,
        mean_diameter,
        mass: p.mass.iter().sum(),
    }
}

/// Open output files and what the figures need.
struct Outputs {
    profiles: CsvWriter,
    history: CsvWriter,
    parcels: Option<CsvWriter>,
    vtk: Vec<(f64, Vec<String>)>,
    records: Vec<Record>,
    /// Pressures at the probes (Pa) of each record, in `case.output.probes` order (NaN
    /// for the records restored from a checkpoint, which does not keep them).
    probe_pressures: Vec<Vec<f64>>,
    /// Snapshots written before a restart (numbers the VTK files on).
    snapshot_offset: u64,
    /// Profiles of each snapshot, for the figures.
    snapshots: Vec<(f64, Profile, Front)>,
    /// The curtain's `fronts.csv` (curtain runs only).
    fronts: Option<CsvWriter>,
    /// The rows of `fronts.csv` this run wrote, for the figure.
    front_rows: Vec<[f64; 6]>,
    /// The particles' x at each snapshot of a curtain run (a subsample), for the figure.
    curtain_particles: Vec<Vec<f64>>,
}

struct Context<'a> {
    case: &'a CmpPicCase,
    dir: &'a Path,
    settings: FrontSettings,
}

impl Context<'_> {
    fn snapshot<const D: usize>(
        &self,
        sim: &CoupledSimulation<D>,
        out: &mut Outputs,
    ) -> Result<Front> {
        let t = sim.time();
        let profile = Profile::of(sim);
        let front = Front::of(&profile, &self.settings);
        let (p0, p_r) = (self.settings.p0, self.settings.p_r);
        let length = self.case.column.length;
        let x_us = if front.x_us.is_finite() {
            front.x_us
        } else {
            self.case.column_start()
        };
        for i in 0..profile.gas.x.len() {
            out.profiles.row(&[
                t,
                profile.gas.x[i],
                (profile.gas.x[i] - x_us) / length,
                (profile.gas.p[i] - p0) / (p_r - p0),
                profile.gas.p[i],
                profile.gas.rho[i],
                profile.gas.u[i],
                profile.gas.temperature[i],
                profile.phi[i],
                profile.gas.eps[i],
                profile.u_p[i],
            ])?;
        }
        let index = out.snapshot_offset + out.snapshots.len() as u64;
        let vtk = self.case.output.vtk;
        let parcels_file = format!("parcels_{index:04}.vtu");
        output::parcels::write(
            &sim.dem,
            t,
            self.case.grid.dx,
            out.parcels.as_mut(),
            vtk.then(|| self.dir.join("vtk").join(&parcels_file))
                .as_deref(),
        )?;
        if vtk {
            let fields_file = format!("fields_{index:04}.vti");
            output::vti::write_gas(&self.dir.join("vtk").join(&fields_file), &sim.gas)?;
            out.vtk.push((t, vec![parcels_file, fields_file]));
        }
        if out.fronts.is_some() {
            out.curtain_particles
                .push(curtain::picture_positions(&sim.dem.parcels));
        }
        out.snapshots.push((t, profile, front));
        Ok(front)
    }

    /// Writes the record of now; returns the front's head where the stop rule may stop on
    /// it (none where no front is fitted, or where the gas has not reached its head).
    fn record<const D: usize>(
        &self,
        sim: &CoupledSimulation<D>,
        out: &mut Outputs,
    ) -> Result<Option<f64>> {
        let profile = Profile::of(sim);
        let front = Front::of(&profile, &self.settings);
        let t = sim.time();
        let mut row = vec![
            t,
            front.x_us,
            front.x_cf,
            front.x_tail,
            front.x_head,
            front.w_cf,
            front.u_comp,
            front.phi_comp,
            front.theta_plateau,
            front.p_upstream,
            front.velocity_spike,
            front.temperature_spike,
            front.w_cf_crossings,
            front.x_cf_phi,
            front.w_cf_phi,
            front.u_plug,
            front.phi_plug,
        ];
        let x0 = self.case.column_start();
        let probes: Vec<f64> = self
            .case
            .output
            .probes
            .iter()
            .map(|&probe| profile.at(&profile.gas.p, x0 + probe))
            .collect();
        row.extend(&probes);
        let gas = sim.gas_momentum()[0];
        let parcels = sim.dem.parcels.momentum()[0];
        let energy_gas = sim.gas.totals().energy * sim.depth();
        let energy_parcels = sim.dem.energy();
        row.extend([
            gas,
            parcels,
            gas + parcels,
            energy_gas,
            energy_parcels,
            energy_gas + energy_parcels,
        ]);
        row.extend(budget_columns(sim));
        out.history.sparse_row(&row)?;
        if let Some(fronts) = out.fronts.as_mut() {
            let arrival = curtain::arrival_time(self.case);
            let row = curtain::fronts_row(&sim.dem.parcels, x0, t, arrival);
            fronts.row(&row)?;
            out.front_rows.push(row);
        }
        out.records.push(Record {
            t,
            front,
            parcel_momentum: parcels,
        });
        out.probe_pressures.push(probes);
        Ok(profile
            .gas_has_reached(front.x_head, self.settings.p0)
            .then_some(front.x_head))
    }
}

/// The steady-window results of the finished run in `dir`, recomputed from its final
/// checkpoint with this build's diagnostics (`shockbed resummarize`), and the checkpoint's
/// time.
pub fn steady_from_checkpoint(case: &CmpPicCase, dir: &Path) -> Result<(f64, Map<String, Value>)> {
    match case.column.dimension {
        2 => steady_from_checkpoint_in::<2>(case, dir),
        _ => steady_from_checkpoint_in::<3>(case, dir),
    }
}

fn steady_from_checkpoint_in<const D: usize>(
    case: &CmpPicCase,
    dir: &Path,
) -> Result<(f64, Map<String, Value>)> {
    // a finished run records its last state before the final checkpoint, so the
    // checkpoint's records are the whole history
    let (sim, state) = checkpoint::read::<D>(&dir.join(checkpoint::FILE), case)?;
    let last = Front::of(&Profile::of(&sim), &front_settings(case, &state.bed));
    let steady = summary::steady(case, &state.bed, &state.records, &last);
    Ok((sim.time(), to_map(&steady)?))
}

/// The values of [`HISTORY_BUDGETS`] now.
fn budget_columns<const D: usize>(sim: &CoupledSimulation<D>) -> [f64; 12] {
    let b = sim.momentum_budget();
    let a = sim.momentum_account();
    let e = sim.transfers();
    [
        b.gas_outflow[0],
        b.solid_through_ends[0],
        b.walls[0],
        a.drag_on_parcels[0],
        a.drag_from_gas[0],
        b.residual[0],
        sim.gas.boundary_outflow().energy * sim.depth(),
        e.drag_work,
        e.drag_work_from_gas,
        e.pressure_work,
        e.nozzling,
        e.nozzling + e.pressure_work,
    ]
}

/// The coupled stepper takes gas steps (CFL and drag limits), shortened to land on the
/// output times and the end.
impl<const D: usize> Model for CoupledSimulation<D> {
    fn time(&self) -> f64 {
        CoupledSimulation::time(self)
    }

    fn steps(&self) -> u64 {
        self.gas.steps()
    }

    fn advance(&mut self, targets: Targets) -> Result<()> {
        let dt = self.stable_dt();
        Ok(self.step(targets.step_from(CoupledSimulation::time(self), dt))?)
    }
}

/// What a cmp-pic run writes as it goes, and the checkpoints.
struct Observer<'a, const D: usize> {
    context: Context<'a>,
    out: Outputs,
    /// The loop state a fresh run or the checkpoint started from.
    start: DriverState,
    checkpoint: PathBuf,
    /// Stop when the front head comes within `time.stop_margin` of the downstream end (a
    /// head the shock's gas has reached: [`Profile::gas_has_reached`]).
    wall: Option<f64>,
    stopped_by_front: bool,
    final_front: Option<Front>,
}

impl<const D: usize> Observer<'_, D> {
    /// The outputs at the start: the snapshot, and the first history record of a fresh run.
    /// A run `continued` in place writes its start again only where an uninterrupted run
    /// has a snapshot (an output time), so that its files are the uninterrupted run's.
    fn write_start(
        &mut self,
        sim: &CoupledSimulation<D>,
        continued: bool,
        fresh: bool,
    ) -> Result<()> {
        let t_start = sim.time();
        let at_output = self
            .context
            .case
            .output
            .times
            .iter()
            .any(|&ts| (t_start - ts).abs() <= LANDING * ts);
        if !continued || at_output {
            self.context.snapshot(sim, &mut self.out)?;
        }
        if fresh {
            self.context.record(sim, &mut self.out)?;
        }
        Ok(())
    }

    /// Writes `checkpoint.bin`: the simulation and everything a restart needs besides it.
    fn save(&mut self, sim: &CoupledSimulation<D>, cursor: Cursor) -> Result<()> {
        let state = DriverState {
            next_record: cursor.next_history,
            snapshots: self.out.snapshot_offset + self.out.snapshots.len() as u64,
            records: self.out.records.clone(),
            step_seconds: self.start.step_seconds + cursor.step_seconds,
            output_seconds: self.start.output_seconds + cursor.observer_seconds,
            ..self.start.clone()
        };
        checkpoint::write(&self.checkpoint, self.context.case, sim, &state)
    }

    /// Closes the tables and writes the VTK series.
    fn close(&mut self) -> Result<()> {
        self.out.profiles.flush()?;
        self.out.history.flush()?;
        for table in [self.out.parcels.as_mut(), self.out.fronts.as_mut()]
            .into_iter()
            .flatten()
        {
            table.flush()?;
        }
        if self.context.case.output.vtk {
            pvd::write_parts(
                &self.context.dir.join("vtk").join("series.pvd"),
                &self.out.vtk,
            )?;
        }
        Ok(())
    }
}

impl<const D: usize> run_loop::Observer<CoupledSimulation<D>> for Observer<'_, D> {
    fn snapshot(&mut self, sim: &CoupledSimulation<D>) -> Result<()> {
        self.context.snapshot(sim, &mut self.out).map(|_| ())
    }

    fn record(&mut self, sim: &CoupledSimulation<D>) -> Result<Control> {
        let head = self.context.record(sim, &mut self.out)?;
        if let (Some(wall), Some(head)) = (self.wall, head)
            && head >= wall
        {
            self.stopped_by_front = true;
            return Ok(Control::Stop);
        }
        Ok(Control::Continue)
    }

    fn checkpoint(&mut self, sim: &CoupledSimulation<D>, cursor: Cursor) -> Result<()> {
        self.save(sim, cursor)
    }

    /// The final checkpoint (a failed step leaves the gas and the parcels out of step with
    /// each other: the last good checkpoint stays), then the last good state's record and
    /// snapshot, whether or not the run finished.
    fn finish(&mut self, sim: &CoupledSimulation<D>, finish: Finish, cursor: Cursor) -> Result<()> {
        if finish.ending != Ending::Failed {
            self.save(sim, cursor)?;
        }
        if self.out.records.last().map(|r| r.t) != Some(sim.time()) {
            self.context.record(sim, &mut self.out)?;
        }
        self.final_front = Some(self.context.snapshot(sim, &mut self.out)?);
        self.close()
    }
}

/// A fresh run's simulation at t = 0 and its loop state, or the checkpoint's.
fn start<const D: usize>(
    case: &CmpPicCase,
    from: Option<&Path>,
    quiet: bool,
) -> Result<(CoupledSimulation<D>, DriverState)> {
    match from {
        None => {
            let (sim, settle_residual) = setup::simulation_shown::<D>(case, quiet)?;
            let start = DriverState {
                next_record: case.output.history_interval,
                snapshots: 0,
                records: Vec::new(),
                initial_energy: sim.gas.totals().energy * sim.depth(),
                initial_parcel_energy: sim.dem.energy(),
                bed: bed(case, &sim),
                settle_residual,
                step_seconds: 0.0,
                output_seconds: 0.0,
            };
            Ok((sim, start))
        }
        Some(from) => checkpoint::read::<D>(&from.join(checkpoint::FILE), case),
    }
}

/// The front diagnostics' settings for a run whose bed measured `bed`.
fn front_settings(case: &CmpPicCase, bed: &Bed) -> FrontSettings {
    let p0 = case.gas.p0;
    let p_r = case.p_r();
    FrontSettings {
        phi0: bed.phi0,
        mean_parcel_diameter: bed.mean_diameter,
        p0,
        p_r,
        t_r: theory::reflected_temperature(case.shock.mach, case.gas.gamma, case.gas.t0),
        velocity_floor: 0.05 * ((p_r - p0) / case.column.rho_p).sqrt(),
    }
}

/// The open tables of a run starting from `start`: new ones, or, for a run continued in
/// place from its checkpoint at `continued`, the folder's own tables cut back to that time.
fn outputs(
    case: &CmpPicCase,
    dir: &Path,
    start: &DriverState,
    continued: Option<f64>,
) -> Result<Outputs> {
    if case.output.vtk {
        output::create_dir(&dir.join("vtk"))?;
    }
    let mut history_header: Vec<String> = HISTORY_FRONT.iter().map(|s| s.to_string()).collect();
    history_header.extend(case.output.probes.iter().map(|&p| probe_column(p)));
    history_header.extend(HISTORY_TOTALS.iter().map(|s| s.to_string()));
    history_header.extend(HISTORY_BUDGETS.iter().map(|s| s.to_string()));
    let history_header: Vec<&str> = history_header.iter().map(String::as_str).collect();
    // the tables keep what came before the checkpoint's time t0, and the history its record
    // at t0 if it is one of the checkpoint's (not the last-state row of an interruption)
    let recorded_at = |t0: f64| start.records.last().is_some_and(|r| r.t == t0);
    let table = |file: &str, header: &[&str], keep_at_start: bool| match continued {
        None => CsvWriter::create(&dir.join(file), header),
        Some(t0) => CsvWriter::resume(&dir.join(file), header, |t| {
            t < t0 || (keep_at_start && t == t0 && recorded_at(t0))
        }),
    };
    let parcels = case
        .output
        .parcels
        .then(|| table("parcels.csv", &output::parcels::HEADER, false))
        .transpose()?;
    let fronts = case
        .is_curtain()
        .then(|| table("fronts.csv", &curtain::FRONTS_HEADER, true))
        .transpose()?;
    let vtk = match continued {
        Some(t0) if case.output.vtk => {
            let mut parts = pvd::read_parts(&dir.join("vtk").join("series.pvd"))?;
            parts.retain(|(t, _)| *t < t0);
            parts
        }
        _ => Vec::new(),
    };
    Ok(Outputs {
        profiles: table("profiles.csv", &PROFILE_HEADER, false)?,
        history: table("history.csv", &history_header, true)?,
        parcels,
        vtk,
        records: start.records.clone(),
        probe_pressures: vec![vec![f64::NAN; case.output.probes.len()]; start.records.len()],
        snapshot_offset: start.snapshots,
        snapshots: Vec::new(),
        fronts,
        front_rows: Vec::new(),
        curtain_particles: Vec::new(),
    })
}

/// The run's end, output times, history (first record at `first_record`) and checkpoints.
fn schedule(case: &CmpPicCase, first_record: f64) -> Schedule {
    let end = match case.time.steps {
        Some(n) => End::Steps(n),
        None => End::Time(case.time.t_end),
    };
    Schedule::new(end, case.output.times.clone())
        .with_history(History::Every {
            interval: case.output.history_interval,
            first: first_record,
        })
        .with_checkpoints(case.output.checkpoint_interval)
}

fn run_in<const D: usize>(
    case: &CmpPicCase,
    ctx: &RunContext,
    from: Option<&Path>,
) -> Result<RunReport> {
    let dir = &ctx.out_dir;
    let setup_start = Instant::now();
    let (mut sim, start) = start::<D>(case, from, ctx.quiet)?;
    let setup_seconds = setup_start.elapsed().as_secs_f64();
    let t_start = sim.time();
    let continued = from.is_some_and(|f| same_folder(f, dir));
    let margin_stop = case.initial.gas == GasStart::Shock && case.time.stop_margin > 0.0;
    let mut observer = Observer {
        context: Context {
            case,
            dir,
            settings: front_settings(case, &start.bed),
        },
        out: outputs(case, dir, &start, continued.then_some(t_start))?,
        checkpoint: dir.join(checkpoint::FILE),
        wall: margin_stop.then(|| case.tube_length() - case.time.stop_margin),
        stopped_by_front: false,
        final_front: None,
        start,
    };
    observer.write_start(&sim, continued, from.is_none())?;
    let schedule = schedule(case, observer.start.next_record);
    let mut progress = Progress::new(1000, &case.name, ctx.quiet);
    let report = run_loop::run(&mut sim, &schedule, &mut observer, &mut progress)?;
    report.check_interrupted(dir, Some(observer.checkpoint.clone()))?;
    let Observer {
        out,
        start,
        final_front,
        stopped_by_front,
        ..
    } = observer;
    let final_front = final_front.expect("finish took the final snapshot");
    if case.output.plots {
        let figures = Progress::new(1, "writing figures", ctx.quiet);
        plots::write_all(
            case,
            &out.snapshots,
            &out.records,
            &out.probe_pressures,
            dir,
        )?;
        plots::write_parcels_picture(case, &sim.dem.parcels, &final_front, sim.time(), dir)?;
        if case.is_curtain() {
            let snapshots: Vec<curtain::CurtainSnapshot<'_>> = out
                .snapshots
                .iter()
                .zip(&out.curtain_particles)
                .map(|((t, profile, _), particles)| curtain::CurtainSnapshot {
                    t: *t,
                    profile,
                    particles,
                })
                .collect();
            curtain::write_figures(case, &out.front_rows, &snapshots, dir)?;
        }
        figures.finish();
    }
    let timing = sim.timing();
    let results = CmpPicResults {
        run: summary::run_facts(case, &sim, &start, setup_seconds, stopped_by_front),
        restart: from.map(|from| Restart {
            restarted_from: from.display().to_string(),
            restart_time: t_start,
        }),
        steady: summary::steady(case, &start.bed, &out.records, &final_front),
        momentum_budget: summary::momentum_budget(&sim),
        energy_budget: summary::energy_budget(&sim, &start),
        seconds: Seconds {
            gas: timing.gas,
            parcels: timing.parcels,
            coupling: timing.coupling,
            output: start.output_seconds + report.observer_seconds,
        },
    };
    Ok(RunReport {
        steps: sim.gas.steps(),
        wall_seconds: start.step_seconds + report.step_seconds,
        seed: Some(case.initial.seed),
        results: to_map(&results)?,
    })
}
