//! The `model = "infiltration"` driver: runs the time loop and writes profiles, history,
//! summary results and the figures (Figs. 6c/d, 8c/d and θ_plateau(t)); or keeps the
//! profiles and history in memory ([`solve`]).

use crate::case::InfiltrationCase;
use crate::drivers::results::{InfiltrationResults, to_map};
use crate::drivers::{RunContext, RunReport};
use crate::error::Result;
use crate::infiltration::Scheme;
use crate::output;
use crate::output::csv::{CsvWriter, Rows, Table};
use crate::output::plot::{self, Chart, Series, Style};
use crate::output::progress::Progress;
use crate::theory;

use crate::case::infiltration::Advection;
use crate::infiltration::diagnostics::{self, gas_velocity};
use crate::infiltration::front::Front;
use crate::infiltration::front::WIDTH_5_95_PER_ERF_PARAMETER;
use crate::infiltration::similarity::Similarity;
use crate::infiltration::{Problem, Settings, Simulation};

use super::run_loop::{
    self, Control, Cursor, End, Ending, Finish, History, LoopReport, Model, Observer, Schedule,
    Targets,
};

/// The columns of `profiles.csv`.
pub const PROFILE_COLUMNS: &[&str] = &["t", "x", "chi", "theta", "p", "eps", "u_p", "u_f"];

/// The columns of `history.csv`.
pub const HISTORY_COLUMNS: &[&str] = &["t", "x_cf", "theta_plateau"];

/// One recorded profile, kept for the figures.
struct Snapshot {
    t: f64,
    theta: Vec<f64>,
    gas_velocity: Vec<f64>,
}

/// The problem of a validated case in solver units: Eqs 14-15 give the front's speeds.
pub fn problem(case: &InfiltrationCase) -> Problem {
    let c = &case.column;
    let p_r = case.face_pressure();
    let erf_width = case.front.width / WIDTH_5_95_PER_ERF_PARAMETER;
    let front = if c.rigid {
        Front::rigid(1.0 - c.phi0, erf_width)
    } else {
        let u = theory::compacted_velocity(p_r, case.gas.p0, c.rho_p, c.phi0, c.phi_comp);
        let v = theory::compaction_front_speed(p_r, case.gas.p0, c.rho_p, c.phi0, c.phi_comp);
        Front {
            porosity_compacted: 1.0 - c.phi_comp,
            porosity_initial: 1.0 - c.phi0,
            compacted_velocity: u,
            relative_speed: v - u,
            erf_width,
        }
    };
    Problem {
        length: c.length,
        intervals: case.intervals(),
        dx: c.length / case.intervals() as f64,
        p0: case.gas.p0,
        p_r,
        mu: case.gas.mu,
        d_p: c.d_p,
        front,
        advection_sign: match case.numerics.advection {
            Advection::Corrected => 1.0,
            Advection::AsPrinted => -1.0,
        },
    }
}

/// The solver's stepping settings of a case.
pub fn settings(case: &InfiltrationCase) -> Settings {
    let n = &case.numerics;
    Settings {
        scheme: n.scheme,
        dt: n.dt,
        adaptive: n.adaptive,
        newton_tolerance: n.newton_tolerance,
    }
}

/// The infiltration solver steps with a fixed Δt (halved when adaptive): it reaches a time
/// at the step nearest to it.
impl Model for Simulation {
    fn time(&self) -> f64 {
        Simulation::time(self)
    }

    fn steps(&self) -> u64 {
        self.steps
    }

    fn reached(&self, t: f64) -> bool {
        Simulation::time(self) >= t - 0.5 * self.dt
    }

    fn advance(&mut self, targets: Targets) -> Result<()> {
        self.run_until(targets.event)?;
        Ok(self.check_physical()?)
    }
}

/// What an infiltration run writes as it goes: profiles at the output times, the
/// plateau's history at every record and output time (into files, or into memory).
struct Outputs<'a, R: Rows> {
    problem: &'a Problem,
    profiles: R,
    history: R,
    plateau_history: Vec<(f64, f64)>,
    snapshots: Vec<Snapshot>,
}

impl<R: Rows> Outputs<'_, R> {
    /// A `history.csv` row, once per time, where the front tail has a plateau.
    fn plateau(&mut self, sim: &Simulation) -> Result<()> {
        let t = sim.time();
        if let Some(theta) = diagnostics::plateau(self.problem, &sim.pressure, t)
            && self
                .plateau_history
                .last()
                .is_none_or(|&(last, _)| t > last)
        {
            self.history
                .row(&[t, self.problem.front.position(t), theta])?;
            self.plateau_history.push((t, theta));
        }
        Ok(())
    }

    fn profile(&mut self, sim: &Simulation) -> Result<()> {
        let snapshot = write_profile(&mut self.profiles, self.problem, sim)?;
        self.snapshots.push(snapshot);
        Ok(())
    }
}

impl<R: Rows> Observer<Simulation> for Outputs<'_, R> {
    fn snapshot(&mut self, sim: &Simulation) -> Result<()> {
        self.plateau(sim)?;
        self.profile(sim)
    }

    fn record(&mut self, sim: &Simulation) -> Result<Control> {
        self.plateau(sim)?;
        Ok(Control::Continue)
    }

    fn finish(&mut self, sim: &Simulation, finish: Finish, _: Cursor) -> Result<()> {
        if finish.ending != Ending::Failed {
            self.plateau(sim)?;
        }
        if finish.output_due {
            self.profile(sim)?;
        }
        self.profiles.flush()?;
        self.history.flush()
    }
}

/// A run of the case's time loop, its profiles and history sent to `profiles` and
/// `history`.
fn simulate<'a, R: Rows>(
    case: &InfiltrationCase,
    problem: &'a Problem,
    profiles: R,
    history: R,
    quiet: bool,
) -> Result<(Simulation, Outputs<'a, R>, LoopReport)> {
    let mut sim = Simulation::new(problem, &settings(case));
    let mut outputs = Outputs {
        problem,
        profiles,
        history,
        plateau_history: Vec::new(),
        snapshots: Vec::new(),
    };
    let schedule = Schedule::new(End::Time(case.time.t_end), case.output.times.clone())
        .with_history(History::every(case.output.history_interval));
    let mut progress = Progress::new(1000, &case.name, quiet);
    let report = run_loop::run(&mut sim, &schedule, &mut outputs, &mut progress)?;
    Ok((sim, outputs, report))
}

/// What the run reports: its steps, time and the summary's results.
fn run_report<R: Rows>(
    case: &InfiltrationCase,
    sim: &Simulation,
    outputs: &Outputs<'_, R>,
    report: &LoopReport,
    reference: Option<&(Similarity, f64)>,
) -> Result<RunReport> {
    let results = results(
        case,
        outputs.problem,
        sim,
        &outputs.plateau_history,
        &outputs.snapshots,
        reference,
    );
    Ok(RunReport {
        steps: sim.steps,
        wall_seconds: report.step_seconds,
        seed: None,
        results: to_map(&results)?,
    })
}

/// Runs the case and writes its outputs into `ctx.out_dir`.
pub fn run(case: &InfiltrationCase, ctx: &RunContext) -> Result<RunReport> {
    let problem = problem(case);
    let dir = &ctx.out_dir;
    let profiles = CsvWriter::create(&dir.join("profiles.csv"), PROFILE_COLUMNS)?;
    let history = CsvWriter::create(&dir.join("history.csv"), HISTORY_COLUMNS)?;
    let (sim, outputs, report) = simulate(case, &problem, profiles, history, ctx.quiet)?;
    report.check_interrupted(dir, None)?;

    // The rigid column's reference, solved once for the summary and the figure.
    let reference = case.column.rigid.then(|| similarity_reference(&problem));
    let run = run_report(case, &sim, &outputs, &report, reference.as_ref())?;
    if case.output.plots {
        write_plots(
            dir,
            case,
            &problem,
            &outputs.snapshots,
            &outputs.plateau_history,
            reference.as_ref(),
        )?;
    }
    Ok(run)
}

/// A run kept in memory: the tables `profiles.csv` and `history.csv` would hold, and the
/// report whose results `summary.json` would hold.
#[derive(Debug, Clone)]
pub struct Solution {
    /// The profiles at the output times, columns [`PROFILE_COLUMNS`].
    pub profiles: Table,
    /// The plateau's history, columns [`HISTORY_COLUMNS`].
    pub history: Table,
    /// Steps, time and the summary's results.
    pub report: RunReport,
}

/// Runs the case without writing anything (no files, no figures, no progress display);
/// Ctrl-C (or [`super::interrupt::request`]) stops it with [`crate::Error::Interrupted`].
pub fn solve(case: &InfiltrationCase) -> Result<Solution> {
    let problem = problem(case);
    let (sim, outputs, report) = simulate(
        case,
        &problem,
        Table::new(PROFILE_COLUMNS),
        Table::new(HISTORY_COLUMNS),
        true,
    )?;
    report.check_interrupted(std::path::Path::new("(memory)"), None)?;
    let reference = case.column.rigid.then(|| similarity_reference(&problem));
    let report = run_report(case, &sim, &outputs, &report, reference.as_ref())?;
    Ok(Solution {
        profiles: outputs.profiles,
        history: outputs.history,
        report,
    })
}

fn write_profile(out: &mut impl Rows, problem: &Problem, sim: &Simulation) -> Result<Snapshot> {
    let t = sim.time();
    let u_f = gas_velocity(problem, &sim.pressure, t);
    let mut theta = Vec::with_capacity(sim.pressure.len());
    for (i, (&p, &uf)) in sim.pressure.iter().zip(&u_f).enumerate() {
        let x = problem.x(i);
        let th = problem.theta(p);
        theta.push(th);
        out.row(&[
            t,
            x,
            x / problem.length,
            th,
            p,
            problem.front.porosity(x, t),
            problem.front.particle_velocity(x, t),
            uf,
        ])?;
    }
    Ok(Snapshot {
        t,
        theta,
        gas_velocity: u_f,
    })
}

/// The rigid column's reference: Morrison's similarity solution and its diffusivity D_r.
fn similarity_reference(problem: &Problem) -> (Similarity, f64) {
    let eps = problem.front.porosity_initial;
    let diffusivity = problem.permeability(eps) * problem.p_r / (eps * problem.mu);
    (Similarity::new(problem.p0 / problem.p_r), diffusivity)
}

/// Whether the similarity solution still holds at t: its disturbance (θ ≥ 1e-9) has not
/// reached the last node.
fn similarity_applies(problem: &Problem, reference: &(Similarity, f64), t: f64) -> bool {
    reference.0.reach(t, reference.1, 1e-9) < problem.length - problem.dx
}

fn results(
    case: &InfiltrationCase,
    problem: &Problem,
    sim: &Simulation,
    plateau_history: &[(f64, f64)],
    snapshots: &[Snapshot],
    reference: Option<&(Similarity, f64)>,
) -> InfiltrationResults {
    let c = &case.column;
    let (p0, p_r) = (case.gas.p0, problem.p_r);
    let t_r = theory::reflected_temperature(case.shock.mach, case.gas.gamma, case.gas.t0);
    let window_end = diagnostics::valid_window_end(problem, case.time.t_end);
    let front = &problem.front;
    let implicit = match case.numerics.scheme {
        Scheme::Explicit => false,
        Scheme::Implicit => true,
    };
    InfiltrationResults {
        theta_plateau: (!c.rigid)
            .then(|| diagnostics::steady_plateau(plateau_history, window_end))
            .flatten(),
        theta_plateau_eq24_iso: theory::plateau_isothermal(c.phi0, c.phi_comp, p0, p_r),
        theta_plateau_eq24_noniso: theory::plateau_nonisothermal(
            c.phi0,
            c.phi_comp,
            p0,
            p_r,
            t_r,
            case.gas.t0,
        ),
        x_cf_final: front.position(sim.time()),
        dt: sim.dt,
        dx: problem.dx,
        scheme: if implicit { "implicit" } else { "explicit" },
        p_r,
        u_comp: front.compacted_velocity,
        v_cf: front.relative_speed + front.compacted_velocity,
        t_valid_end: window_end,
        front_reached_end: window_end < case.time.t_end,
        max_stability_number: (!implicit).then_some(sim.max_stability),
        max_newton_iterations: implicit.then_some(sim.max_newton_iterations),
        mean_newton_iterations: implicit
            .then(|| sim.newton_iterations as f64 / sim.steps.max(1) as f64),
        similarity_max_abs_error: reference
            .map(|reference| similarity_error(problem, snapshots, reference)),
    }
}

/// Largest |θ − θ_similarity| over the snapshots the similarity solution still holds at.
fn similarity_error(
    problem: &Problem,
    snapshots: &[Snapshot],
    reference: &(Similarity, f64),
) -> Option<f64> {
    snapshots
        .iter()
        .filter(|s| similarity_applies(problem, reference, s.t))
        .flat_map(|s| {
            s.theta
                .iter()
                .enumerate()
                .map(|(i, th)| (th - reference.0.theta(problem.x(i), s.t, reference.1)).abs())
        })
        .fold(None, |m: Option<f64>, e| Some(m.map_or(e, |m| m.max(e))))
}

/// A chart titled "<case>: `title`" with the axes' labels and no series yet.
fn chart(case: &InfiltrationCase, title: &str, x_label: &str, y_label: &str) -> Chart {
    Chart {
        title: format!("{}: {title}", case.name),
        x_label: x_label.into(),
        y_label: y_label.into(),
        ..Chart::default()
    }
}

fn time_label(t: f64) -> String {
    format!("t = {:.3} ms", t * 1e3)
}

fn write_plots(
    dir: &std::path::Path,
    case: &InfiltrationCase,
    problem: &Problem,
    snapshots: &[Snapshot],
    plateau_history: &[(f64, f64)],
    reference: Option<&(Similarity, f64)>,
) -> Result<()> {
    let dir = dir.join("plots");
    output::create_dir(&dir)?;
    let n = problem.intervals;
    let chi: Vec<f64> = (0..=n).map(|i| problem.x(i) / problem.length).collect();
    let mut theta = chart(
        case,
        "scaled pressure in the column",
        "chi = x / L",
        "theta = (P - P0) / (P_r - P0)",
    );
    for s in snapshots {
        theta.series.push(Series::new(
            time_label(s.t),
            chi.iter().copied().zip(s.theta.iter().copied()).collect(),
            Style::Line,
        ));
        if let Some(reference) = reference
            .as_ref()
            .filter(|r| similarity_applies(problem, r, s.t))
        {
            theta.series.push(Series::new(
                format!("similarity, {}", time_label(s.t)),
                (0..=n)
                    .map(|i| (chi[i], reference.0.theta(problem.x(i), s.t, reference.1)))
                    .collect(),
                Style::Dashed,
            ));
        }
    }
    plot::write_png(&dir.join("theta_profiles.png"), &theta)?;
    write_velocity_plot(&dir, case, problem, snapshots)?;
    write_plateau_plot(&dir, case, problem, plateau_history)
}

/// Fig. 8c/d: the gas velocity u_f/V_sc against x/d_p at every output time.
fn write_velocity_plot(
    dir: &std::path::Path,
    case: &InfiltrationCase,
    problem: &Problem,
    snapshots: &[Snapshot],
) -> Result<()> {
    let n = problem.intervals;
    let c = &case.column;
    let p5 = theory::reflected_pressure(case.shock.mach, case.gas.gamma, case.gas.p0);
    let v_sc = theory::velocity_scale(p5, case.gas.p0, c.length, case.gas.mu, c.phi0, c.d_p);
    let mut velocity = chart(case, "gas velocity (lab frame)", "x / d_p", "u_f / V_sc");
    for s in snapshots {
        velocity.series.push(Series::new(
            time_label(s.t),
            (0..=n)
                .map(|i| (problem.x(i) / c.d_p, s.gas_velocity[i] / v_sc))
                .collect(),
            Style::Line,
        ));
    }
    plot::write_png(&dir.join("gas_velocity.png"), &velocity)
}

/// θ_plateau(t) at the front tail against Eq 24, with the end of the valid window.
fn write_plateau_plot(
    dir: &std::path::Path,
    case: &InfiltrationCase,
    problem: &Problem,
    plateau_history: &[(f64, f64)],
) -> Result<()> {
    let c = &case.column;
    if !c.rigid && !plateau_history.is_empty() {
        let eq24 = theory::plateau_isothermal(c.phi0, c.phi_comp, case.gas.p0, problem.p_r);
        let (t0, t1) = (plateau_history[0].0 * 1e3, case.time.t_end * 1e3);
        let window_end = diagnostics::valid_window_end(problem, case.time.t_end) * 1e3;
        let title = "plateau pressure behind the front";
        let plateau = Chart {
            y_range: Some((0.0, 1.0)),
            series: vec![
                Series::new(
                    "solver",
                    plateau_history
                        .iter()
                        .map(|&(t, th)| (t * 1e3, th))
                        .collect(),
                    Style::Line,
                ),
                Series::new(
                    "Eq 24, isothermal",
                    vec![(t0, eq24), (t1, eq24)],
                    Style::Dashed,
                ),
                Series::new(
                    "end of the valid window",
                    vec![(window_end, 0.0), (window_end, 1.0)],
                    Style::Dashed,
                ),
            ],
            ..chart(case, title, "t (ms)", "theta at the front tail")
        };
        plot::write_png(&dir.join("theta_plateau.png"), &plateau)?;
    }
    Ok(())
}
