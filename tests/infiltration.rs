//! docs/physics.md §2: the single-phase infiltration model against Eq 24, the similarity solution, its
//! own implicit scheme, and the paper's misprinted sign.

mod common;

use common::{builtin_case, temp_dir};
use shockbed::Error;
use shockbed::case::{Case, CaseError};
use shockbed::drivers::sweep;
use shockbed::drivers::{RunContext, RunReport, run_case};
use shockbed::infiltration::Simulation;
use shockbed::infiltration::diagnostics::gas_velocity;
use shockbed::infiltration::similarity::Similarity;

fn run(name: &str, overrides: &[&str]) -> shockbed::Result<RunReport> {
    let case = builtin_case(name, overrides);
    let ctx = RunContext {
        out_dir: temp_dir("inf"),
        quiet: true,
        threads: Some(1),
    };
    run_case(&case, &ctx)
}

fn number(report: &RunReport, key: &str) -> f64 {
    report.results[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number"))
}

fn plateau_error(report: &RunReport) -> f64 {
    let theta = number(report, "theta_plateau");
    let eq24 = number(report, "theta_plateau_eq24_iso");
    (theta - eq24).abs() / eq24
}

const NO_PLOTS: &str = "output.plots=false";

/// Runs `case` with `overrides` and no plots, checks that its plateau lies within
/// `tolerance` (relative) of Eq 24, and returns the report.
fn check_plateau(case: &str, overrides: &[&str], tolerance: f64) -> RunReport {
    let overrides: Vec<&str> = [NO_PLOTS].iter().chain(overrides).copied().collect();
    let r = run(case, &overrides).unwrap_or_else(|e| panic!("{case} {overrides:?}: {e}"));
    let e = plateau_error(&r);
    assert!(
        e < tolerance,
        "{case} {overrides:?}: plateau off Eq 24 by {:.3} %",
        100.0 * e
    );
    r
}

#[test]
fn plateau_matches_eq24_at_the_paper_grid() {
    for case in ["infiltration/C-1.56-0.5", "infiltration/C-1.56-0.65"] {
        check_plateau(case, &[], 0.05);
    }
}

#[test]
fn plateau_matches_eq24_within_one_percent_when_the_front_is_resolved() {
    // The default 1.53 mm front on a 0.25 mm grid: six nodes across its 5-95 % width
    // (implicit at Δt = 1 µs, which the explicit-implicit test shows agree).
    for case in ["infiltration/C-1.56-0.5", "infiltration/C-1.56-0.65"] {
        let resolved = [
            "numerics.dx=2.5e-4",
            "numerics.scheme=implicit",
            "numerics.dt=1e-6",
        ];
        check_plateau(case, &resolved, 0.01);
    }
}

#[test]
fn the_printed_sign_gives_no_plateau() {
    // Eq 12 as printed (+ before the advective term): the gas is not swept into the
    // compacted bed and the pressure behind the front collapses toward P0.
    let corrected = check_plateau("infiltration/C-1.56-0.5", &[], 0.05);
    let printed = run(
        "infiltration/C-1.56-0.5",
        &[NO_PLOTS, "numerics.advection=as-printed"],
    )
    .unwrap();
    let eq24 = number(&corrected, "theta_plateau_eq24_iso");
    assert!(
        number(&printed, "theta_plateau") < 0.2 * eq24,
        "printed sign: theta_plateau {} vs Eq 24 {eq24}",
        number(&printed, "theta_plateau")
    );
}

#[test]
fn every_table1_row_matches_eq24_in_the_sweep() {
    let out = temp_dir("sweep");
    let rows = sweep::infiltration_table1(&out, &[NO_PLOTS.to_string()], Some(2)).unwrap();
    assert_eq!(rows.len(), 15);
    for r in &rows {
        let theta = r.theta_plateau.expect("every row has a valid window");
        let e = (theta - r.theta_plateau_iso).abs() / r.theta_plateau_iso;
        // C-1.56-0.45 is still relaxing at 12 ms (6.3 % above Eq 24 over the last third of
        // its window); the long-column test below shows it converges to Eq 24.
        let tolerance = if r.case == "C-1.56-0.45" { 0.07 } else { 0.05 };
        assert!(
            e < tolerance,
            "{}: plateau {theta} vs Eq 24 {} ({:.2} %)",
            r.case,
            r.theta_plateau_iso,
            100.0 * e
        );
    }
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(
        csv.lines().next(),
        Some("case,Ms,phi0,theta_plateau,theta_plateau_iso,theta_plateau_noniso")
    );
    assert_eq!(csv.lines().count(), 16);
    assert!(out.join("plots/theta_plateau_vs_phi0.png").is_file());
    // Same numbers on one thread.
    let again =
        sweep::infiltration_table1(&temp_dir("sweep1"), &[NO_PLOTS.to_string()], Some(1)).unwrap();
    assert_eq!(rows, again);
}

fn infiltration(case: &Case) -> &shockbed::case::InfiltrationCase {
    match case {
        Case::Infiltration(c) => c,
        #[allow(unreachable_patterns)]
        _ => panic!("not an infiltration case"),
    }
}

#[test]
fn loose_column_plateau_converges_to_eq24_on_a_long_column() {
    // C-1.56-0.45 on a 2 m column for 50 ms: the plateau's slow transient has decayed.
    let long = [
        "numerics.scheme=implicit",
        "numerics.dt=5e-6",
        "column.length=2.0",
        "time.t_end=0.05",
        "output.times=[0.05]",
    ];
    check_plateau("infiltration/C-1.56-0.45", &long, 0.01);
}

#[test]
fn rigid_column_follows_the_similarity_solution() {
    let case = builtin_case("infiltration/C-1.56-0.5", &["column.rigid=true"]);
    let case = infiltration(&case);
    let problem = shockbed::drivers::infiltration::problem(case);
    let mut sim = Simulation::new(&problem, &shockbed::drivers::infiltration::settings(case));
    let eps = 1.0 - case.column.phi0;
    let diffusivity = problem.permeability(eps) * problem.p_r / (eps * problem.mu);
    let reference = Similarity::new(problem.p0 / problem.p_r);
    for t in [1e-3, 2e-3, 4e-3] {
        sim.run_until(t).unwrap();
        assert!(
            reference.reach(t, diffusivity, 1e-9) < problem.length,
            "disturbance still inside"
        );
        let worst = sim
            .pressure
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                (problem.theta(p) - reference.theta(problem.x(i), sim.time(), diffusivity)).abs()
            })
            .fold(0.0f64, f64::max);
        assert!(worst <= 1e-4, "t = {t}: max |dtheta| = {worst:e}");
    }
}

#[test]
fn explicit_and_implicit_schemes_agree() {
    let explicit = builtin_case("infiltration/C-1.56-0.5", &[]);
    let implicit = builtin_case(
        "infiltration/C-1.56-0.5",
        &["numerics.scheme=implicit", "numerics.dt=1e-6"],
    );
    let (explicit, implicit) = (infiltration(&explicit), infiltration(&implicit));
    let problem = shockbed::drivers::infiltration::problem(explicit);
    let mut a = Simulation::new(
        &problem,
        &shockbed::drivers::infiltration::settings(explicit),
    );
    let mut b = Simulation::new(
        &problem,
        &shockbed::drivers::infiltration::settings(implicit),
    );
    for t in [1e-3, 4e-3] {
        a.run_until(t).unwrap();
        b.run_until(t).unwrap();
        let worst = a
            .pressure
            .iter()
            .zip(&b.pressure)
            .map(|(p, q)| (problem.theta(*p) - problem.theta(*q)).abs())
            .fold(0.0f64, f64::max);
        assert!(
            worst < 2e-3,
            "t = {t}: explicit and implicit differ by {worst}"
        );
    }
    // The gas velocity (a derivative) agrees too, away from the face.
    let (ua, ub) = (
        gas_velocity(&problem, &a.pressure, 4e-3),
        gas_velocity(&problem, &b.pressure, 4e-3),
    );
    let scale = ua.iter().fold(0.0f64, |m, u| m.max(u.abs()));
    let worst = ua
        .iter()
        .zip(&ub)
        .skip(5)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0f64, f64::max);
    assert!(worst < 0.02 * scale, "u_f differs by {worst} of {scale}");
}

#[test]
fn implicit_scheme_is_stable_far_beyond_the_explicit_limit() {
    // Δt = 10 µs is 100× the explicit limit of this case; the plateau still holds.
    check_plateau(
        "infiltration/C-1.56-0.5",
        &["numerics.scheme=implicit", "numerics.dt=1e-5"],
        0.05,
    );
}

#[test]
fn an_unstable_explicit_step_is_refused_naming_the_limit() {
    let err = run("infiltration/C-1.56-0.5", &[NO_PLOTS, "numerics.dt=1e-6"]).unwrap_err();
    assert_eq!(err.exit_code(), 2);
    let Error::Case(CaseError::Limit { invalid }) = &err else {
        panic!("{err}")
    };
    assert_eq!(invalid.key, "numerics.dt");
    assert!(invalid.allowed.contains("limit is numerics.dt <="), "{err}");
    // The rigid column at M = 2.04 exceeds the limit at the paper's Δt (docs/physics.md §2: r = 1.10).
    let err = run("infiltration/C-2.04-0.5", &[NO_PLOTS, "column.rigid=true"]).unwrap_err();
    assert!(
        err.to_string().contains("stability number r = 1.0"),
        "{err}"
    );
}

#[test]
fn adaptive_stepping_halves_the_step_and_keeps_the_physics() {
    let r = check_plateau(
        "infiltration/C-1.56-0.5",
        &["numerics.dt=1e-6", "numerics.adaptive=true"],
        0.05,
    );
    assert!(number(&r, "dt") < 1e-6);
    assert!(number(&r, "max_stability_number") <= 1.0);
}

#[test]
fn gas_mass_is_conserved_by_the_discrete_scheme() {
    // Σ εP Δx over the column changes only by what crosses the two ends: check the balance
    // with the boundary fluxes computed from the same face formula, over 2000 explicit steps.
    let case = builtin_case("infiltration/C-1.56-0.5", &[]);
    let case = infiltration(&case);
    let problem = shockbed::drivers::infiltration::problem(case);
    let mut sim = Simulation::new(&problem, &shockbed::drivers::infiltration::settings(case));
    let dt = case.numerics.dt;
    let n = problem.intervals;
    let content = |sim: &Simulation, t: f64| -> f64 {
        (1..n)
            .map(|i| problem.front.porosity(problem.x(i), t) * sim.pressure[i])
            .sum::<f64>()
    };
    let face_flux = |p: &[f64], t: f64, f: usize| -> f64 {
        // Φ_f Δt/Δx with A3-A6 means, the same discretisation as the solver.
        let node = |i: usize| {
            let x = problem.x(i);
            let e = problem.front.porosity(x, t);
            (
                e,
                problem.permeability(e),
                problem.front.particle_velocity(x, t),
            )
        };
        let (l, r) = (node(f), node(f + 1));
        let k = 2.0 * l.1 * r.1 / (l.1 + r.1);
        let e = 2.0 * l.0 * r.0 / (l.0 + r.0);
        let u = 0.5 * (l.2 + r.2);
        let pm = 0.5 * (p[f] + p[f + 1]);
        dt * k / (problem.mu * problem.dx * problem.dx) * pm * (p[f + 1] - p[f])
            - dt * e * pm * (u - problem.front.compacted_velocity) / problem.dx
    };
    let start = content(&sim, 0.0);
    let mut inflow = 0.0;
    for j in 0..2000 {
        let t = j as f64 * dt;
        inflow += face_flux(&sim.pressure, t, n - 1) - face_flux(&sim.pressure, t, 0);
        sim.step().unwrap();
    }
    let end = content(&sim, sim.time());
    let change = end - start;
    assert!(change > 0.0, "gas enters the column");
    assert!(
        (change - inflow).abs() < 1e-9 * change,
        "change {change}, net inflow {inflow}"
    );
}

#[test]
fn outputs_follow_the_interface() {
    let case = builtin_case(
        "infiltration/C-1.56-0.65",
        &["time.t_end=2e-3", "output.times=[1e-3, 2e-3]"],
    );
    let dir = temp_dir("outputs");
    let ctx = RunContext {
        out_dir: dir.clone(),
        quiet: true,
        threads: None,
    };
    run_case(&case, &ctx).unwrap();
    let profiles = std::fs::read_to_string(dir.join("profiles.csv")).unwrap();
    assert_eq!(profiles.lines().next(), Some("t,x,chi,theta,p,eps,u_p,u_f"));
    assert_eq!(profiles.lines().count(), 1 + 2 * 501);
    let history = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    assert_eq!(history.lines().next(), Some("t,x_cf,theta_plateau"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for key in [
        "name",
        "model",
        "version",
        "wall_seconds",
        "steps",
        "theta_plateau",
        "theta_plateau_eq24_iso",
        "x_cf_final",
        "dt",
        "dx",
        "scheme",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(summary["steps"], 20_000);
    for plot in [
        "theta_profiles.png",
        "gas_velocity.png",
        "theta_plateau.png",
    ] {
        assert!(dir.join("plots").join(plot).is_file(), "{plot}");
    }
    // The resolved case re-runs to the same numbers.
    let again = temp_dir("outputs-again");
    let text = std::fs::read_to_string(dir.join("case.toml")).unwrap();
    let reloaded = shockbed::case::load(
        &shockbed::case::Source {
            origin: "case.toml".into(),
            text,
        },
        &[],
    )
    .unwrap();
    assert_eq!(reloaded, case);
    run_case(
        &reloaded,
        &RunContext {
            out_dir: again.clone(),
            quiet: true,
            threads: Some(2),
        },
    )
    .unwrap();
    assert_eq!(
        profiles,
        std::fs::read_to_string(again.join("profiles.csv")).unwrap()
    );
}
