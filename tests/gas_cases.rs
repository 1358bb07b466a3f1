//! The built-in gas validation cases, each run through the case layer as a user runs them,
//! with stored tolerances; bad gas input refused with exit code 2; an unstable run stopped.

mod common;
mod gas_common;

use std::path::Path;
use std::process::Command;

use common::{builtin_case, builtin_error, run_builtin, temp_dir};
use gas_common::RIEMANN_L1_BOUNDS;
use serde_json::Value;
use shockbed::case::{self, Source};
use shockbed::drivers::{RunContext, run_case};

/// Runs a built-in case with overrides on two threads; returns its summary and output folder.
fn run(name: &str, overrides: &[&str]) -> (Value, std::path::PathBuf) {
    let (out, summary) = run_builtin(name, overrides, &name.replace('/', "-"), 2);
    (summary, out)
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}

/// Conservation (corrected for what crossed the boundaries) and the common outputs of case
/// `name`.
fn check_common(name: &str, s: &Value, out: &Path) {
    assert!(num(s, "mass_rel_error") < 1e-12, "{name}: {s}");
    assert!(num(s, "energy_rel_error") < 1e-12, "{name}: {s}");
    for f in [
        "case.toml",
        "profiles.csv",
        "history.csv",
        "plots/rho.png",
        "plots/u.png",
        "plots/p.png",
    ] {
        assert!(out.join(f).is_file(), "{name}: missing {f}");
    }
    let profiles = std::fs::read_to_string(out.join("profiles.csv")).unwrap();
    assert!(
        profiles.starts_with("t,x,rho,u,p,T,eps\n"),
        "{name}: profiles.csv header"
    );
}

/// [`run`], then [`check_common`].
fn run_checked(name: &str, overrides: &[&str]) -> (Value, std::path::PathBuf) {
    let (s, out) = run(name, overrides);
    check_common(name, &s, &out);
    (s, out)
}

/// Sod (validation/sod) and Toro's tests 1-5 (validation/toro-N) within their L1 bounds,
/// `gas_common::RIEMANN_L1_BOUNDS` in the same order, shared with the solver tests. Toro 2
/// and 3 are also the positivity checks: a non-physical state would have stopped the run
/// (exit 1), so finishing is the check.
#[test]
fn riemann_cases_are_within_their_l1_bounds() {
    // Sod measured 1.343e-3, 2.577e-3, 9.48e-4; issue: ρ ≤ 2.5e-3 (PyClaw WENO5 1.4e-3).
    // Toro 3 measured 3.25e-2, 9.77e-2, 1.95; issue: ρ ≤ 0.06, p ≤ 4.
    let names = [
        "validation/sod",
        "validation/toro-1",
        "validation/toro-2",
        "validation/toro-3",
        "validation/toro-4",
        "validation/toro-5",
    ];
    for (name, bound) in names.into_iter().zip(RIEMANN_L1_BOUNDS) {
        let (s, _) = run_checked(name, &[]);
        for (k, var) in ["rho", "u", "p"].iter().enumerate() {
            let e = s["l1_error"][var].as_f64().unwrap();
            assert!(e <= bound[k], "{name} {var}: L1 {e:e} > {:e}", bound[k]);
        }
    }
}

/// The reflected state of each shock-reflection case equals Eq 16 (pressure) and Eq 26
/// (temperature): exactly for the exact solver, within the tolerances for the run's.
#[test]
fn shock_reflections_reach_eqs_16_and_26() {
    for (name, p_tol, t_tol) in [
        ("validation/shock-reflection-1.56", 2e-4, 5e-4), // measured 3.3e-5, 8.7e-5
        ("validation/shock-reflection-2.04", 5e-4, 2e-4), // measured 1.7e-4, 1.1e-5
    ] {
        let (s, _) = run_checked(name, &[]);
        let rel = |a: &str, b: &str| (num(&s, a) - num(&s, b)).abs() / num(&s, b);
        assert!(rel("reflected_p_exact", "reflected_p_eq16") < 1e-12, "{s}");
        assert!(rel("reflected_T_exact", "reflected_T_eq26") < 1e-12, "{s}");
        assert!(rel("reflected_p", "reflected_p_eq16") < p_tol, "{s}");
        assert!(rel("reflected_T", "reflected_T_eq26") < t_tol, "{s}");
    }
}

#[test]
fn entropy_wave_is_fifth_order() {
    let (fine, _) = run_checked("validation/entropy-wave", &[]);
    let (coarse, _) = run("validation/entropy-wave", &["grid.cells=40"]);
    let (ef, ec) = (
        fine["l1_error"]["rho"].as_f64().unwrap(),
        coarse["l1_error"]["rho"].as_f64().unwrap(),
    );
    assert!(ef < 3.8e-7, "{ef}"); // measured 3.31e-7
    let order = (ec / ef).log2();
    assert!(order >= 4.5, "order {order} ({ec:e} -> {ef:e})");
}

#[test]
fn porosity_at_rest_stays_at_rest() {
    let (s, _) = run_checked("validation/porosity-at-rest", &[]);
    // 2000 steps across ε 1 → 0.35; the naive scheme gives 172 m/s (docs/physics.md §3.1); c0 = 346 m/s
    assert!(num(&s, "max_speed") < 1e-12 * 346.0, "{s}");
}

#[test]
fn porosity_step_shock_conserves_and_settles_into_nozzle_flow() {
    let (_, out) = run_checked("validation/porosity-step-shock", &[]);
    // behind the shock the flow across the step is steady: ε ρ u and the total enthalpy
    // h + u²/2 are the same on both sides (any consistent steady quasi-1D state has this)
    let text = std::fs::read_to_string(out.join("profiles.csv")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let t_end = rows.last().unwrap()[0];
    let at = |x: f64| {
        rows.iter()
            .filter(|r| r[0] == t_end)
            .min_by(|a, b| (a[1] - x).abs().total_cmp(&(b[1] - x).abs()))
            .unwrap()
            .clone()
    };
    let (a, b) = (at(0.09), at(0.11));
    let cp = 1.4 / 0.4 * 287.05;
    let flux = |r: &Vec<f64>| r[6] * r[2] * r[3];
    let enthalpy = |r: &Vec<f64>| cp * r[5] + 0.5 * r[3] * r[3];
    assert!((a[6] - 1.0).abs() < 1e-12 && (b[6] - 0.5).abs() < 1e-12);
    assert!((flux(&a) - flux(&b)).abs() < 0.01 * flux(&a), "{a:?} {b:?}");
    assert!(
        (enthalpy(&a) - enthalpy(&b)).abs() < 0.002 * enthalpy(&a),
        "{a:?} {b:?}"
    );
}

#[test]
fn planar_shock_2d_is_the_1d_solution() {
    let (two, out) = run_checked("validation/planar-shock-2d", &[]);
    // every row identical: only the round-off of the span average itself remains
    assert!(num(&two, "span_variation") < 1e-14, "rows differ: {two}");
    for f in ["vtk/series.pvd", "vtk/gas_0000.vti", "vtk/gas_0001.vti"] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    let (one, _) = run("validation/planar-shock-2d", &["grid.cells=400"]);
    // the same scheme; only the CFL step differs (the 2D one also counts c/Δy)
    for var in ["rho", "u", "p"] {
        let (e2, e1) = (
            two["l1_error"][var].as_f64().unwrap(),
            one["l1_error"][var].as_f64().unwrap(),
        );
        assert!((e2 - e1).abs() < 0.1 * e1, "{var}: 2D {e2:e} vs 1D {e1:e}");
    }
}

#[test]
fn thread_count_does_not_change_the_numbers() {
    let case = builtin_case(
        "validation/planar-shock-2d",
        &["time.t_end=2e-5", "output.plots=false"],
    );
    let read = |threads| {
        let out = temp_dir(&format!("threads-{threads}"));
        run_case(
            &case,
            &RunContext {
                out_dir: out.clone(),
                quiet: true,
                threads: Some(threads),
            },
        )
        .unwrap();
        (
            std::fs::read(out.join("profiles.csv")).unwrap(),
            std::fs::read(out.join("history.csv")).unwrap(),
        )
    };
    assert!(read(1) == read(2), "1 and 2 threads differ");
}

fn refused(overrides: &[&str]) -> String {
    builtin_error("validation/sod", overrides).to_string()
}

#[test]
fn bad_gas_input_is_refused_with_key_value_and_range() {
    for (set, expect) in [
        (
            "initial.left.rho=-1.0",
            "initial.left.rho = -1: must be positive",
        ),
        (
            "initial.right.p=0.0",
            "initial.right.p = 0: must be positive",
        ),
        ("numerics.cfl=0.0", "numerics.cfl = 0: must lie in (0, 1]"),
        ("numerics.cfl=1.5", "numerics.cfl = 1.5: must lie in (0, 1]"),
        (
            "grid.cells=3",
            "grid.cells = 3: each axis needs at least 5 cells",
        ),
        (
            "grid.cells=[400, 2]",
            "grid.cells = 2: each axis needs at least 5 cells",
        ),
        (
            "porosity.value=0.0",
            "porosity.value = 0: must lie in (0, 1]",
        ),
        (
            "porosity.value=1.2",
            "porosity.value = 1.2: must lie in (0, 1]",
        ),
        ("boundary.x_low=periodic", "periodic must be set on both"),
        ("time.steps=0", "time.steps = 0: must be at least 1"),
    ] {
        let m = refused(&[set]);
        assert!(m.contains(expect), "--set {set}: {m}");
    }
    let m = refused(&["numerics.reconstruction=weno7"]);
    assert!(
        m.contains("weno7") && m.contains("did you mean `weno5`?"),
        "{m}"
    );
    let m = refused(&["numerics.riemann=hlle"]);
    assert!(m.contains("hlle") && m.contains("`hll`"), "{m}");
    // the line is named for a value in the file
    let source = Source {
        origin: "bad.toml".into(),
        text: "name = \"b\"\nmodel = \"gas\"\n[numerics]\ncfl = -0.5\n".into(),
    };
    let m = case::load(&source, &[]).unwrap_err().to_string();
    assert_eq!(m, "bad.toml:4: numerics.cfl = -0.5: must lie in (0, 1]");
}

#[test]
fn bad_gas_input_exits_with_code_2() {
    let o = Command::new(env!("CARGO_BIN_EXE_shockbed"))
        .args(["check", "validation/sod", "--set", "initial.left.p=-1"])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("initial.left.p = -1: must be positive"));
}

/// Gas sucked out through an inflow face faster than it can follow: the run stops with time,
/// cell and state, exit code 1, and the profiles end with the last good state (no NaN).
#[test]
fn an_unstable_run_stops_with_where_and_when_and_keeps_the_last_good_output() {
    let out = temp_dir("unstable");
    let o = Command::new(env!("CARGO_BIN_EXE_shockbed"))
        .args([
            "run",
            "--case",
            "validation/sod",
            "--quiet",
            "--set",
            "boundary.x_low=inflow",
        ])
        .args(["--set", "boundary.inflow={rho=1.0,u=-50.0,p=1.0}", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("run went unstable at t = ")
            && err.contains("cell [0]")
            && err.contains("p = -"),
        "{err}"
    );
    let profiles = std::fs::read_to_string(out.join("profiles.csv")).unwrap();
    let last_t: f64 = profiles
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(last_t > 0.0 && last_t < 0.2, "{last_t}");
}

#[test]
fn a_3d_run_writes_vtk_and_its_span_average_is_planar() {
    let (s, out) = run_checked(
        "validation/sod",
        &["grid.cells=[100, 5, 5]", "output.times=[0.1]"],
    );
    assert_eq!(s["dimension"], 3);
    assert!(num(&s, "span_variation") < 1e-14, "{s}");
    // three records (t = 0, 0.1, 0.2), each an image of 100 × 5 × 5 cells
    let pvd = std::fs::read_to_string(out.join("vtk/series.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 3, "{pvd}");
    let vti = std::fs::read(out.join("vtk/gas_0002.vti")).unwrap();
    let head = String::from_utf8_lossy(&vti[..1200]);
    assert!(
        head.contains("WholeExtent=\"0 100 0 5 0 5\"") && head.contains("Name=\"u_z\""),
        "{head}"
    );
    // as accurate as 1D on the same 100 cells (ρ: 4.96e-3 in 1D, 4.89e-3 here: the 3D CFL
    // step is smaller)
    let e3 = s["l1_error"]["rho"].as_f64().unwrap();
    assert!(e3 < 1.05 * 4.96e-3, "{e3}");
}
