//! The `model = "infiltration"` driver: runs the time loop and writes profiles, history,
//! summary results and the figures (Figs. 6c/d, 8c/d and θ_plateau(t)).

use std::time::Instant;

use serde_json::{Map, Value};

use super::Scheme;
use crate::case::InfiltrationCase;
use crate::error::Result;
use crate::output::csv::CsvWriter;
use crate::output::plot::{self, Chart, Series, Style};
use crate::output::progress::Progress;
use crate::output::{self, json_number};
use crate::run::{RunContext, RunReport};
use crate::theory;

use super::diagnostics::{self, gas_velocity};
use super::similarity::Similarity;
use super::{Problem, Simulation};

/// One recorded profile, kept for the figures.
struct Snapshot {
    t: f64,
    theta: Vec<f64>,
    gas_velocity: Vec<f64>,
}

/// The times at which the loop pauses: history records, profile outputs and the end.
fn event_times(case: &InfiltrationCase) -> Vec<f64> {
    let t_end = case.time.t_end;
    let interval = case.output.history_interval;
    let count = (t_end / interval).floor() as usize;
    let mut times: Vec<f64> = (1..=count).map(|k| k as f64 * interval).collect();
    times.extend(&case.output.times);
    times.push(t_end);
    times.sort_by(f64::total_cmp);
    times.dedup_by(|a, b| (*a - *b).abs() < 1e-12 * t_end);
    times
}

/// Runs the case and writes its outputs into `ctx.out_dir`.
pub fn run(case: &InfiltrationCase, ctx: &RunContext) -> Result<RunReport> {
    let problem = Problem::from_case(case);
    let mut sim = Simulation::new(&problem, &case.numerics);
    let dir = &ctx.out_dir;
    let mut profiles = CsvWriter::create(
        &dir.join("profiles.csv"),
        &["t", "x", "chi", "theta", "p", "eps", "u_p", "u_f"],
    )?;
    let mut history = CsvWriter::create(&dir.join("history.csv"), &["t", "x_cf", "theta_plateau"])?;
    let mut output_times = case.output.times.clone();
    output_times.sort_by(f64::total_cmp);
    let t_end = case.time.t_end;
    let tolerance = 1e-9 * t_end;
    let mut plateau_history: Vec<(f64, f64)> = Vec::new();
    let mut snapshots: Vec<Snapshot> = Vec::new();
    let mut progress = Progress::new(1000, &case.name, ctx.quiet);
    let mut solve_seconds = 0.0;
    let mut next_output = 0;
    for t_event in event_times(case) {
        let start = Instant::now();
        sim.run_until(t_event)?;
        solve_seconds += start.elapsed().as_secs_f64();
        sim.check_physical()?;
        let t = sim.time();
        if let Some(theta) = diagnostics::plateau(&problem, &sim.pressure, t) {
            if plateau_history.last().is_none_or(|&(last, _)| t > last) {
                history.row(&[t, problem.front.position(t), theta])?;
                plateau_history.push((t, theta));
            }
        }
        while next_output < output_times.len() && output_times[next_output] <= t_event + tolerance {
            snapshots.push(write_profile(&mut profiles, &problem, &sim)?);
            next_output += 1;
        }
        progress.set((1000.0 * t / t_end) as u64);
    }
    progress.finish();
    profiles.finish()?;
    history.finish()?;

    // The rigid column's exact reference, solved once for the summary and the figure.
    let reference = case.column.rigid.then(|| similarity_reference(&problem));
    let results = results(
        case,
        &problem,
        &sim,
        &plateau_history,
        &snapshots,
        reference.as_ref(),
    );
    if case.output.plots {
        write_plots(
            dir,
            case,
            &problem,
            &snapshots,
            &plateau_history,
            reference.as_ref(),
        )?;
    }
    Ok(RunReport {
        steps: sim.steps,
        wall_seconds: solve_seconds,
        seed: None,
        results,
    })
}

fn write_profile(out: &mut CsvWriter, problem: &Problem, sim: &Simulation) -> Result<Snapshot> {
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
) -> Map<String, Value> {
    let c = &case.column;
    let t_end = sim.time();
    let window_end = diagnostics::valid_window_end(problem, case.time.t_end);
    let mut r = Map::new();
    let steady = (!c.rigid)
        .then(|| diagnostics::steady_plateau(plateau_history, window_end))
        .flatten();
    r.insert(
        "theta_plateau".into(),
        steady.map_or(Value::Null, json_number),
    );
    let p_r = problem.p_r;
    let t_r = theory::reflected_temperature(case.shock.mach, case.gas.gamma, case.gas.t0);
    r.insert(
        "theta_plateau_eq24_iso".into(),
        json_number(theory::plateau_isothermal(
            c.phi0,
            c.phi_comp,
            case.gas.p0,
            p_r,
        )),
    );
    r.insert(
        "theta_plateau_eq24_noniso".into(),
        json_number(theory::plateau_nonisothermal(
            c.phi0,
            c.phi_comp,
            case.gas.p0,
            p_r,
            t_r,
            case.gas.t0,
        )),
    );
    r.insert(
        "x_cf_final".into(),
        json_number(problem.front.position(t_end)),
    );
    r.insert("dt".into(), json_number(sim.dt));
    r.insert("dx".into(), json_number(problem.dx));
    r.insert(
        "scheme".into(),
        match case.numerics.scheme {
            Scheme::Explicit => "explicit",
            Scheme::Implicit => "implicit",
        }
        .into(),
    );
    r.insert("P_r".into(), json_number(p_r));
    r.insert(
        "u_comp".into(),
        json_number(problem.front.compacted_velocity),
    );
    r.insert(
        "V_CF".into(),
        json_number(problem.front.relative_speed + problem.front.compacted_velocity),
    );
    r.insert("t_valid_end".into(), json_number(window_end));
    r.insert(
        "front_reached_end".into(),
        (window_end < case.time.t_end).into(),
    );
    match case.numerics.scheme {
        Scheme::Explicit => r.insert(
            "max_stability_number".into(),
            json_number(sim.max_stability),
        ),
        Scheme::Implicit => {
            r.insert(
                "max_newton_iterations".into(),
                sim.max_newton_iterations.into(),
            );
            r.insert(
                "mean_newton_iterations".into(),
                json_number(sim.newton_iterations as f64 / sim.steps.max(1) as f64),
            )
        }
    };
    if let Some(reference) = reference {
        let error = snapshots
            .iter()
            .filter(|s| similarity_applies(problem, reference, s.t))
            .flat_map(|s| {
                s.theta
                    .iter()
                    .enumerate()
                    .map(|(i, th)| (th - reference.0.theta(problem.x(i), s.t, reference.1)).abs())
            })
            .fold(None, |m: Option<f64>, e| Some(m.map_or(e, |m| m.max(e))));
        r.insert(
            "similarity_max_abs_error".into(),
            error.map_or(Value::Null, json_number),
        );
    }
    r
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
    let mut theta = Chart {
        title: format!("{}: scaled pressure in the column", case.name),
        x_label: "chi = x / L".into(),
        y_label: "theta = (P - P0) / (P_r - P0)".into(),
        ..Chart::default()
    };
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

    let c = &case.column;
    let p5 = theory::reflected_pressure(case.shock.mach, case.gas.gamma, case.gas.p0);
    let v_sc = theory::velocity_scale(p5, case.gas.p0, c.length, case.gas.mu, c.phi0, c.d_p);
    let mut velocity = Chart {
        title: format!("{}: gas velocity (lab frame)", case.name),
        x_label: "x / d_p".into(),
        y_label: "u_f / V_sc".into(),
        ..Chart::default()
    };
    for s in snapshots {
        velocity.series.push(Series::new(
            time_label(s.t),
            (0..=n)
                .map(|i| (problem.x(i) / c.d_p, s.gas_velocity[i] / v_sc))
                .collect(),
            Style::Line,
        ));
    }
    plot::write_png(&dir.join("gas_velocity.png"), &velocity)?;

    if !c.rigid && !plateau_history.is_empty() {
        let eq24 = theory::plateau_isothermal(c.phi0, c.phi_comp, case.gas.p0, problem.p_r);
        let (t0, t1) = (plateau_history[0].0 * 1e3, case.time.t_end * 1e3);
        let window_end = diagnostics::valid_window_end(problem, case.time.t_end) * 1e3;
        let plateau = Chart {
            title: format!("{}: plateau pressure behind the front", case.name),
            x_label: "t (ms)".into(),
            y_label: "theta at the front tail".into(),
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
            ..Chart::default()
        };
        plot::write_png(&dir.join("theta_plateau.png"), &plateau)?;
    }
    Ok(())
}
