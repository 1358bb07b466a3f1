//! The `model = "dem"` cases end to end: the collision validation case measured from
//! `parcels.csv`, the built-in packings hitting their targets, the outputs, and bad input
//! rejected with the key named and exit code 2.

mod common;

use std::path::PathBuf;

use common::{builtin_case, builtin_error, temp_dir as out_dir};
use serde_json::Value;
use shockbed::case::{self, Case, CaseError, Source, builtin};
use shockbed::drivers::{RunContext, run_case};

/// Runs a built-in case on one thread: its output folder and summary.
fn run_builtin(name: &str, overrides: &[&str], tag: &str) -> (PathBuf, Value) {
    common::run_builtin(name, overrides, tag, 1)
}

/// The summary of a run of the built-in case `name`; its output folder is removed.
fn run_summary(name: &str, overrides: &[&str], tag: &str) -> Value {
    let (dir, summary) = run_builtin(name, overrides, tag);
    let _ = std::fs::remove_dir_all(&dir);
    summary
}

/// A packing's summary: the achieved fraction within 0.005 of `target`, overlaps ≤ 1 %.
fn check_packing(name: &str, s: &Value, target: f64) {
    let achieved = s["phi_achieved"].as_f64().expect("achieved");
    assert!(
        (achieved - target).abs() <= 0.005,
        "{name}: phi {achieved} vs {target}"
    );
    assert!(
        s["max_overlap_rel"].as_f64().expect("overlap") <= 0.01,
        "{name}: {s}"
    );
}

/// Rows of parcels.csv as (t, id, vx).
fn parcel_rows(dir: &std::path::Path) -> Vec<(f64, usize, f64)> {
    let text = std::fs::read_to_string(dir.join("parcels.csv")).expect("parcels.csv");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,id,x,y,z,vx,vy,vz,d,phi_local"));
    lines
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|v| v.parse().expect("number")).collect();
            (f[0], f[1] as usize, f[5])
        })
        .collect()
}

#[test]
fn collision_case_restitution_from_parcels_csv() {
    for e in [0.2, 0.6, 0.9] {
        for (fraction, tolerance) in [(0.01, 0.005), (0.05, 0.025)] {
            let (dir, summary) = run_builtin(
                "validation/dem-binary-collision",
                &[
                    &format!("contact.restitution={e}"),
                    &format!("numerics.dt_fraction={fraction}"),
                ],
                &format!("collision-{e}-{fraction}"),
            );
            let rows = parcel_rows(&dir);
            let t_end = rows.last().expect("rows").0;
            let v = |t: f64, id: usize| rows.iter().find(|r| r.0 == t && r.1 == id).expect("row").2;
            let pair = -(v(t_end, 1) - v(t_end, 0)) / (v(0.0, 1) - v(0.0, 0));
            let wall = -v(t_end, 2) / v(0.0, 2);
            assert!(
                (pair - e).abs() < tolerance,
                "e = {e} at dt_fraction {fraction}: pair {pair}"
            );
            assert!(
                (wall - e).abs() < tolerance,
                "e = {e} at dt_fraction {fraction}: wall {wall}"
            );
            let measured = &summary["restitution_measured"];
            assert!((measured["pair"].as_f64().expect("pair") - pair).abs() < 1e-12);
            assert!((measured["wall"].as_f64().expect("wall") - wall).abs() < 1e-12);
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
}

/// `parcels.mass_model = "disc"` changes the masses (and so t_c and Δt), not the law.
#[test]
fn disc_masses_collide_with_the_same_restitution() {
    let sphere = run_summary("validation/dem-binary-collision", &[], "sphere");
    let disc = run_summary(
        "validation/dem-binary-collision",
        &["parcels.mass_model=\"disc\"", "parcels.disc_thickness=1e-4"],
        "disc",
    );
    // Disc of 0.4 mm, 0.1 mm thick: 2500 π (0.4e-3)²/4 · 1e-4 kg; t_c of two of them.
    let m = 2500.0 * std::f64::consts::PI * 0.16e-6 / 4.0 * 1e-4;
    let t_c =
        (m / 2.0 / 2.25e7).sqrt() * (std::f64::consts::PI.powi(2) + 0.6f64.ln().powi(2)).sqrt();
    assert!((disc["contact_time_min"].as_f64().expect("t_c") - t_c).abs() < 1e-12 * t_c);
    assert!(disc["contact_time_min"].as_f64() < sphere["contact_time_min"].as_f64());
    let e = disc["restitution_measured"]["pair"].as_f64().expect("pair");
    assert!((e - 0.6).abs() < 0.025, "{e}");
}

/// Every `dem/pack-*` case (Table 1's φ0 up to 0.6: 0.625 and 0.65 lie above the jamming
/// fraction of frictionless discs in 2D and are refused), on a 30 mm stretch of its column (the full 0.5 m ones are
/// timed in docs/performance.md), reaches its 2D target within 0.005 with overlaps ≤ 1 %;
/// the targets are docs/physics.md §1's Eq. 21 images of the Table 1 φ0.
#[test]
fn built_in_packings_hit_their_targets() {
    let spec_targets = [
        (0.4, 0.7158),
        (0.45, 0.7439),
        (0.5, 0.7719),
        (0.55, 0.8000),
        (0.575, 0.8140),
        (0.6, 0.8281),
    ];
    let cases: Vec<String> = builtin::all()
        .into_iter()
        .map(|b| b.name)
        .filter(|n| n.starts_with("dem/pack-"))
        .collect();
    assert_eq!(cases.len(), spec_targets.len());
    for name in cases {
        let s = run_summary(
            &name,
            &[
                "column.length=0.03",
                "output.parcels=false",
                "output.vtk=false",
                "output.plots=false",
            ],
            "pack",
        );
        let target = s["phi_target"].as_f64().expect("target");
        let phi0 = s["phi_target_3d"].as_f64().expect("3d");
        let expected = spec_targets
            .iter()
            .find(|(p, _)| (p - phi0).abs() < 1e-9)
            .expect("Table 1 phi0")
            .1;
        assert!(
            (target - expected).abs() < 6e-5,
            "{name}: target {target} vs Eq 21 {expected}"
        );
        check_packing(&name, &s, target);
    }
}

#[test]
fn outputs_of_a_short_run() {
    let (dir, s) = run_builtin(
        "dem/pack-C-1.56-0.5",
        &[
            "column.length=0.01",
            "column.span=[0.005]",
            "initial.speed=1.0",
            "time.t_end=2e-6",
            "output.times=[1e-6]",
        ],
        "outputs",
    );
    let n = s["parcels"].as_u64().expect("parcels") as usize;
    for key in [
        "phi_target",
        "phi_achieved",
        "max_overlap_rel",
        "parcel_steps_per_second",
        "steps",
        "wall_seconds",
    ] {
        assert!(s[key].is_number(), "summary.json lacks {key}: {s}");
    }
    // t = 0, the output time and the end.
    let rows = parcel_rows(&dir);
    assert_eq!(rows.len(), 3 * n);
    let series = std::fs::read_to_string(dir.join("vtk/series.pvd")).expect("pvd");
    assert_eq!(series.matches("<DataSet").count(), 3);
    for k in 0..3 {
        assert!(dir.join(format!("vtk/parcels_{k:04}.vtu")).exists());
    }
    assert!(dir.join("plots/packing.png").exists());
    assert!(dir.join("profiles.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The same case in 3D: spheres in a 5 mm box pack to φ0 with small overlaps.
#[test]
fn three_dimensional_packing() {
    let s = run_summary(
        "dem/pack-C-1.56-0.5",
        &[
            "column.dimension=3",
            "column.length=5e-3",
            "column.span=[5e-3, 5e-3]",
            "output.plots=false",
            "output.vtk=false",
        ],
        "three-d",
    );
    assert_eq!(s["dimension"].as_u64(), Some(3));
    check_packing("dem/pack-C-1.56-0.5 in 3D", &s, 0.5);
    assert!(s["parcels"].as_u64().expect("n") > 400);
}

fn load_error(overrides: &[&str]) -> CaseError {
    builtin_error("dem/pack-C-1.56-0.5", overrides)
}

#[test]
fn bad_input_names_the_key() {
    let refused = |overrides: &[&str], key: &str| {
        let error = load_error(overrides);
        let message = error.to_string();
        assert!(
            matches!(error, CaseError::Invalid { .. }),
            "{overrides:?}: {message}"
        );
        assert!(
            message.contains(key),
            "{overrides:?}: `{message}` does not name {key}"
        );
    };
    // a value out of its range: the message names the key it was set to
    for set in [
        "contact.restitution=0",
        "contact.restitution=1.5",
        "contact.k_n=-1",
        "column.rho_p=0",
        "column.d_min=0",
        "column.d_max=-1e-3",
        "column.d_min=1e-3",
        "column.phi0=0.65",
        "column.length=1e-3",
        "column.span=[1e-3]",
        "column.span=[0.01, 0.01]",
        "column.dimension=4",
        "numerics.dt_fraction=0.5",
    ] {
        refused(&[set], set.split('=').next().expect("KEY=VALUE"));
    }
    // values that do not go together: the message names the one that is refused
    refused(
        &[
            "parcels.mass_model=\"disc\"",
            "column.dimension=3",
            "column.span=[0.01, 0.01]",
        ],
        "parcels.mass_model",
    );
    refused(
        &["boundary.piston_speed=1", "boundary.x=\"periodic\""],
        "boundary.piston_speed",
    );
    refused(&["time.t_end=1e-3", "output.times=[2e-3]"], "output.times");
    let unknown = case::load(
        &Source {
            origin: "test.toml".into(),
            text: "name = \"x\"\nmodel = \"dem\"\n[contact]\nrestitutoin = 0.5\n".into(),
        },
        &[],
    )
    .expect_err("unknown key");
    assert!(unknown.to_string().contains("restitution"), "{unknown}");
}

/// The binary exits with 2 on bad input, and on a target the packing cannot reach (the
/// generator stops and says so instead of looping).
#[test]
fn exit_code_two_on_bad_input_and_unreachable_packing() {
    let binary = env!("CARGO_BIN_EXE_shockbed");
    let run = |extra: &[&str]| {
        let dir = out_dir("exit");
        let mut args = vec!["run", "--case", "dem/pack-C-1.56-0.5", "--quiet", "--out"];
        let dir_text = dir.to_string_lossy().to_string();
        args.push(&dir_text);
        for e in extra {
            args.push("--set");
            args.push(e);
        }
        let out = std::process::Command::new(binary)
            .args(&args)
            .output()
            .expect("runs");
        let _ = std::fs::remove_dir_all(&dir);
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).to_string(),
        )
    };
    let (code, stderr) = run(&["contact.restitution=0"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("contact.restitution"), "{stderr}");
    let (code, stderr) = run(&[
        "column.length=5e-3",
        "column.span=[5e-3]",
        "column.phi_2d=0.835",
        "packing.max_overlap=0.001",
        "output.plots=false",
    ]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("above what frictionless parcels"),
        "{stderr}"
    );
}

/// A collision driven far too hard (5 km/s: the overlap passes half a diameter within a
/// few steps) is refused at validation, naming the stiffness (exit code 2, nothing
/// written); run anyway through the library, past validation, it stops with when, where
/// and why (exit code 1), and keeps the output written before (the t = 0 rows), with no
/// non-finite number in it.
#[test]
fn an_unstable_run_stops_and_keeps_the_last_good_output() {
    let dir = out_dir("unstable");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_shockbed"))
        .args([
            "run",
            "--case",
            "validation/dem-binary-collision",
            "--quiet",
            "--set",
            "initial.speed=5000",
            "--out",
        ])
        .arg(&dir)
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("contact.k_n") && stderr.contains("too soft"),
        "{stderr}"
    );
    assert!(!dir.join("parcels.csv").exists(), "refused before writing");

    let Case::Dem(mut case) = builtin_case("validation/dem-binary-collision", &[]) else {
        panic!("a dem case");
    };
    case.initial.speed = 5000.0;
    let ctx = RunContext {
        out_dir: dir.clone(),
        quiet: true,
        threads: Some(1),
    };
    let error = run_case(&Case::Dem(case), &ctx).expect_err("unstable");
    let message = error.to_string();
    assert_eq!(error.exit_code(), 1, "{message}");
    assert!(
        message.contains("unstable at t =") && message.contains("near x = ("),
        "{message}"
    );
    let rows = parcel_rows(&dir);
    assert_eq!(rows.len(), 3);
    assert!(rows.iter().all(|r| r.0 == 0.0));
    assert!(dir.join("vtk/series.pvd").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
