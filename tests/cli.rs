//! The `shockbed` binary: subcommands, outputs and exit codes, as a user scripts them.

mod common;
use common::{shockbed, stderr, temp_dir};

#[test]
fn default_run_writes_every_output() {
    let out = temp_dir("cli-run");
    let o = shockbed(&["run", "--quiet", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "case.toml",
        "summary.json",
        "profiles.csv",
        "history.csv",
        "parcels.csv",
        "checkpoint.bin",
        "vtk/series.pvd",
        "vtk/parcels_0000.vtu",
        "vtk/fields_0000.vti",
        "plots/theta.png",
        "plots/u_p_profile.png",
        "plots/phi_profile.png",
        "plots/w_cf.png",
        "plots/u_f.png",
        "plots/probes.png",
        "plots/p_upstream.png",
        "plots/parcels_velocity.png",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["name"], "C-1.56-0.5-quick");
    assert_eq!(summary["model"], "cmp-pic");
    let profiles = std::fs::read_to_string(out.join("profiles.csv")).unwrap();
    assert_eq!(
        profiles.lines().next().unwrap(),
        "t,x,chi,theta,p,rho,u_f,T,phi,eps,u_p"
    );
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let header = history.lines().next().unwrap();
    for column in [
        "x_cf",
        "x_cf_tail",
        "x_cf_head",
        "w_cf",
        "u_comp",
        "theta_plateau",
        "P_upstream",
        "p_probe_0",
        "p_probe_10",
        "momentum_total",
    ] {
        assert!(
            header.split(',').any(|h| h == column),
            "{column} in {header}"
        );
    }
    for key in [
        "u_comp",
        "V_CF",
        "w_cf",
        "theta_plateau",
        "P_upstream_steady",
        "phi0_measured",
        "phi_comp_measured",
        "phi0_3d",
        "phi_comp_3d",
        "phi0_eff",
        "phi0_interior",
        "V_CF_plug",
        "P_upstream_plug",
    ] {
        assert!(summary[key].as_f64().is_some(), "{key} = {}", summary[key]);
    }
    // the kinematics check meets the bed the front sweeps up: the interior's φ0, a few
    // tenths of a per cent from the whole bed's (its ends pack looser)
    let value = |key: &str| summary[key].as_f64().unwrap();
    let (phi0, interior) = (value("phi0_measured"), value("phi0_interior"));
    assert!(
        (interior / phi0 - 1.0).abs() < 0.01,
        "{interior} against {phi0}"
    );
    let expected = summary["check_kinematics"]["expected"].as_f64().unwrap();
    assert!(
        (expected - (1.0 - interior / value("phi_comp_measured"))).abs() < 1e-12,
        "{expected}"
    );
    // the default run gives what it gave before the drivers were split from the solvers
    let golden = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden/cmp-pic-C-1.56-0.5-quick");
    for f in ["profiles.csv", "history.csv"] {
        let expected = std::fs::read_to_string(golden.join(f)).unwrap();
        assert!(
            std::fs::read_to_string(out.join(f)).unwrap() == expected,
            "{f} differs from tests/golden/cmp-pic-C-1.56-0.5-quick/{f}"
        );
    }
}

#[test]
fn bad_input_exits_with_code_2_and_a_message() {
    let dir = temp_dir("cli-bad");
    let file = dir.join("bad.toml");
    std::fs::write(
        &file,
        "name = \"b\"\nmodel = \"infiltration\"\n[column]\nphi0 = 0.7\n",
    )
    .unwrap();
    let o = shockbed(&[
        "run",
        file.to_str().unwrap(),
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("bad.toml:4: column.phi0 = 0.7: must be below column.phi_comp"),
        "{}",
        stderr(&o)
    );
    let o = shockbed(&["run", "/nonexistent.toml"]);
    assert_eq!(o.status.code(), Some(2));
    let o = shockbed(&["run", "--case", "nope", "--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    let o = shockbed(&[
        "run",
        "--case",
        "infiltration/C-1.56-0.5",
        "--set",
        "numerics.dt=1e-6",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "an explicit step above the stability limit"
    );
    assert!(stderr(&o).contains("numerics.dt"), "{}", stderr(&o));
    let o = shockbed(&[
        "theory",
        "--ms",
        "0.9",
        "--phi0",
        "0.5",
        "--phi-comp",
        "0.676",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let o = shockbed(&["check", "infiltration/C-1.56-0.5", "--set", "shock.mach=1"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn theory_csv_has_the_documented_columns_and_every_row() {
    let o = shockbed(&["theory", "--all", "--format", "csv"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "case,Ms,P_r_bar,phi0,phi_comp,P5_bar,T_r_K,k0_m2,u_comp,V_CF,V_sc,t_sc,theta_plateau_iso,theta_plateau_noniso"
        )
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 15);
    assert!(rows.iter().all(|r| r.split(',').count() == 14));
    let o = shockbed(&["theory", "--case", "C-1.56-0.5", "--format", "json"]);
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((json[0]["phi0_2d"].as_f64().unwrap() - 0.7719).abs() < 1e-4);
    let o = shockbed(&["theory", "--porosity-3d", "0.5"]);
    let e2: f64 = String::from_utf8(o.stdout).unwrap().trim().parse().unwrap();
    assert!((1.0 - e2 - 0.7719).abs() < 1e-4);
}

#[test]
fn cases_show_case_and_check_agree() {
    let o = shockbed(&["cases"]);
    let list = String::from_utf8(o.stdout).unwrap();
    assert!(
        list.lines()
            .any(|l| l.starts_with("infiltration/C-2.04-0.65 ")),
        "{list}"
    );
    let o = shockbed(&["show-case", "infiltration/C-1.56-0.65"]);
    assert!(o.status.success());
    let dir = temp_dir("cli-show");
    let file = dir.join("shown.toml");
    std::fs::write(&file, &o.stdout).unwrap();
    let o = shockbed(&["check", file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
}
