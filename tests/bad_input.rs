//! Bad input never takes the machine down and a run never overwrites another's results:
//! the size estimate and its refusal, the output folder's claim (`--overwrite`), the
//! physical bounds of validation, a closed standard output, an output folder that cannot
//! be made.

mod common;

use std::collections::BTreeSet;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{builtin_case, builtin_error, run_command, run_with, shockbed, stderr, temp_dir};
use shockbed::case::size::{self, Limit};

/// The files under `dir`, relative to it.
fn files(dir: &Path) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let name = path.strip_prefix(dir).unwrap().display().to_string();
                out.insert(name);
            }
        }
    }
    out
}

#[test]
fn a_length_typo_is_refused_at_once_with_the_estimate() {
    let out = temp_dir("typo");
    let start = Instant::now();
    let o = shockbed(&[
        "run",
        "--case",
        "cmp-pic/C-1.56-0.5-quick",
        "--set",
        "column.length=1e6",
        "--out",
        out.to_str().unwrap(),
    ]);
    let elapsed = start.elapsed();
    let message = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{message}");
    assert!(elapsed < Duration::from_secs(1), "took {elapsed:?}");
    assert!(message.contains("column.length = 1000000"), "{message}");
    assert!(message.contains("parcels (about"), "{message}");
    assert!(message.contains("TiB"), "{message}");
    assert!(!message.contains("panicked"), "{message}");
    assert!(files(&out).is_empty(), "nothing written: {:?}", files(&out));
}

#[test]
fn max_memory_sets_the_limit_and_names_the_grid_key() {
    let out = temp_dir("max-memory");
    let o = run_with("validation/sod", &out, &["--max-memory", "1MiB"]);
    let message = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{message}");
    assert!(message.contains("grid.cells = [400]"), "{message}");
    assert!(message.contains("--max-memory is 1.0 MiB"), "{message}");
    let o = shockbed(&["run", "--case", "validation/sod", "--max-memory", "lots"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a size"), "{}", stderr(&o));
}

#[test]
fn the_estimate_names_what_drives_it() {
    let quick = size::estimate(&builtin_case("cmp-pic/C-1.56-0.5-quick", &[]));
    // 0.12 m × 10 mm in 1 mm cells; a 0.1 m × 10 mm column at φ_2d ≈ 0.62 of parcels
    // 0.4-0.75 mm
    assert_eq!(quick.cells, 1200.0);
    assert!((2500.0..3500.0).contains(&quick.parcels), "{quick:?}");
    assert!(quick.bytes < 100e6, "{quick:?}");
    assert!(quick.check(1, Limit::Available(1e9)).is_ok());
    let long = size::estimate(&builtin_case(
        "cmp-pic/C-1.56-0.5-quick",
        &["column.length=10"],
    ));
    assert!(
        (long.parcels / quick.parcels - 100.0).abs() < 1.0,
        "{long:?}"
    );
    let fine = size::estimate(&builtin_case(
        "cmp-pic/C-1.56-0.5-quick",
        &[
            "grid.dx=2e-5",
            "column.d_min=1e-5",
            "column.d_max=2e-5",
            "numerics.skin=5e-6",
        ],
    ));
    let refused = fine.check(1, Limit::Flag(1e9)).unwrap_err();
    assert!(
        refused.key == "column.d_min" || refused.key == "grid.dx",
        "{refused}"
    );
    // ensemble members side by side count as many times
    assert!(quick.check(4, Limit::Flag(2.5 * quick.bytes)).is_err());
    let nodes = size::estimate(&builtin_case(
        "infiltration/C-1.56-0.5",
        &["numerics.dx=1e-9", "front.width=1"],
    ));
    let refused = nodes.check(1, Limit::Flag(1e9)).unwrap_err();
    assert_eq!(refused.key, "numerics.dx", "{refused}");
}

#[test]
fn check_prints_the_estimate() {
    let o = shockbed(&["check", "cmp-pic/C-1.56-0.5-quick"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let message = stderr(&o);
    assert!(message.contains("size: 1200 gas cells"), "{message}");
    assert!(message.contains("neighbour-list entries"), "{message}");
    assert!(message.contains("DEM steps"), "{message}");
    let o = shockbed(&[
        "check",
        "cmp-pic/C-1.56-0.5-quick",
        "--set",
        "column.length=1e4",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("`run` would refuse it"),
        "{}",
        stderr(&o)
    );
}

fn quick_infiltration(out: &Path) -> Output {
    shockbed(&[
        "run",
        "--case",
        "infiltration/C-1.56-0.5",
        "--quiet",
        "--set",
        "time.t_end=1e-4",
        "--set",
        "output.times=[1e-4]",
        "--out",
        out.to_str().unwrap(),
    ])
}

fn sod(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", "--case", "validation/sod", "--quiet"];
    args.extend(extra);
    args.extend(["--out", out.to_str().unwrap()]);
    shockbed(&args)
}

#[test]
fn a_run_never_overwrites_another_runs_results() {
    let dir = temp_dir("overwrite");
    let (mixed, clean) = (dir.join("mixed"), dir.join("clean"));
    let o = quick_infiltration(&mixed);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = files(&mixed);
    let o = sod(&mixed, &[]);
    let message = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{message}");
    assert!(message.contains("another run's results"), "{message}");
    assert!(message.contains("--overwrite"), "{message}");
    assert_eq!(files(&mixed), before, "the refused run wrote nothing");

    // with --overwrite the folder ends up as a fresh run's, no infiltration file left
    std::fs::write(mixed.join("notes.txt"), "mine").unwrap();
    let o = sod(&mixed, &["--overwrite"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = sod(&clean, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut expected = files(&clean);
    expected.insert("notes.txt".into());
    assert_eq!(
        files(&mixed),
        expected,
        "only the new run's files and the user's"
    );
    let summary = std::fs::read_to_string(mixed.join("summary.json")).unwrap();
    assert!(summary.contains("\"model\": \"gas\""), "{summary}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn overwrite_removes_an_ensembles_members() {
    let dir = temp_dir("overwrite-ensemble");
    let seed = dir.join("seed-1");
    std::fs::create_dir_all(seed.join("plots")).unwrap();
    for f in ["ensemble.json", "members.csv"] {
        std::fs::write(dir.join(f), "{}").unwrap();
    }
    for f in ["case.toml", "summary.json", "plots/theta.png"] {
        std::fs::write(seed.join(f), "x").unwrap();
    }
    let o = sod(&dir, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("ensemble.json"), "{}", stderr(&o));
    let o = sod(&dir, &["--overwrite"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!seed.exists(), "member folder removed");
    assert!(!dir.join("members.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_mach_number_beyond_the_ideal_gas_is_refused_with_the_reason() {
    let message = builtin_error("cmp-pic/C-1.56-0.5-quick", &["shock.mach=1e9"]).to_string();
    assert!(message.contains("shock.mach = 1000000000"), "{message}");
    assert!(message.contains("T_r ="), "{message}");
    assert!(message.contains("at most 3.66"), "{message}");
    // the same bound in every model with a shock
    let message = builtin_error("infiltration/C-1.56-0.5", &["shock.mach=5"]).to_string();
    assert!(message.contains("shock.mach = 5"), "{message}");
    let message = builtin_error("validation/shock-reflection-1.56", &["initial.mach=4"]);
    assert!(
        message.to_string().contains("initial.mach = 4"),
        "{message}"
    );
    // the limit itself is allowed, just above it is not
    builtin_case("cmp-pic/C-1.56-0.5-quick", &["shock.mach=3.6"]);
    // and through the command line: exit 2, never a run
    let o = shockbed(&[
        "run",
        "--case",
        "cmp-pic/C-1.56-0.5-quick",
        "--set",
        "shock.mach=1e9",
        "--out",
        temp_dir("mach").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!stderr(&o).contains("dt_fraction"), "{}", stderr(&o));
}

#[test]
fn temperatures_gamma_and_soft_contacts_are_refused() {
    let cases = [
        ("validation/sod", "gas.T0=5", "gas.T0 = 5"),
        ("validation/sod", "gas.gamma=2", "gas.gamma = 2"),
        (
            "cmp-pic/C-1.56-0.5-quick",
            "contact.k_n=1",
            "contact.k_n = 1",
        ),
        ("dem/pack-C-1.56-0.5", "initial.speed=1e6", "contact.k_n"),
    ];
    for (case, set, key) in cases {
        let message = builtin_error(case, &[set]).to_string();
        assert!(message.contains(key), "{case} {set}: {message}");
    }
    let message = builtin_error("cmp-pic/C-1.56-0.5-quick", &["contact.k_n=1"]).to_string();
    assert!(message.contains("must be at least"), "{message}");
}

#[test]
fn a_closed_standard_output_ends_quietly() {
    for args in [
        &["cases"][..],
        &["show-case", "cmp-pic/C-1.56-0.5-quick"],
        &["theory", "--all"],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_shockbed"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the binary runs");
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let message = stderr(&o);
        assert!(!message.contains("panicked"), "{args:?}: {message}");
        assert!(message.is_empty(), "{args:?}: {message}");
        assert_eq!(o.status.code(), Some(0), "{args:?}: {message}");
    }
    // through a shell pipe as a user types it
    let bin = env!("CARGO_BIN_EXE_shockbed");
    let o = Command::new("sh")
        .args(["-c", &format!("'{bin}' cases | head -n 1")])
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 1);
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
}

#[test]
fn an_output_folder_that_cannot_be_made_is_a_clear_failure() {
    let dir = temp_dir("unwritable");
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    for out in [file.join("sub"), file.clone()] {
        let o = sod(&out, &[]);
        let message = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{message}");
        assert!(
            message.contains("cannot create the output folder"),
            "{message}"
        );
        assert!(!message.contains("panicked"), "{message}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_long_phase_reports_progress_unless_quiet() {
    let dir = temp_dir("phases");
    let run = |out: &str, quiet: bool| {
        let mut args = vec!["run", "--out", out];
        args.extend(["--set", "time.t_end=1e-4", "--set", "output.times=[]"]);
        args.extend(["--set", "output.plots=false", "--set", "output.vtk=false"]);
        if quiet {
            args.push("--quiet");
        }
        shockbed(&args)
    };
    let loud = dir.join("loud");
    let o = run(loud.to_str().unwrap(), false);
    let message = stderr(&o);
    assert!(o.status.success(), "{message}");
    // stderr is a pipe here: status lines, the first of each phase at once
    assert!(message.contains("packing: 0 of "), "{message}");
    assert!(message.contains("parcels placed"), "{message}");
    assert!(message.contains("settling: energy"), "{message}");
    assert!(message.contains("C-1.56-0.5-quick: 0%"), "{message}");
    let quiet = dir.join("quiet");
    let o = run(quiet.to_str().unwrap(), true);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A disk that fills during a run, simulated by `history.csv` pointing at /dev/full (every
/// write fails with ENOSPC): the run fails (exit 1) naming the file and the reason, and the
/// checkpoint it wrote (atomically, beside) is intact: a run restarts from it.
#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_fails_the_run_and_keeps_the_checkpoint() {
    let dir = temp_dir("full-disk");
    let (full, again) = (dir.join("full"), dir.join("again"));
    std::fs::create_dir_all(&full).unwrap();
    std::os::unix::fs::symlink("/dev/full", full.join("history.csv")).unwrap();
    let mut sets = common::TINY_TUBE.to_vec();
    sets.extend([
        "time.t_end=1e-4",
        "output.times=[5e-5]",
        "output.checkpoint_interval=2e-5",
        "output.parcels=false",
    ]);
    let o = run_command("cmp-pic/C-1.56-0.5-quick", &full, &sets)
        .output()
        .unwrap();
    let message = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{message}");
    assert!(
        message.contains("history.csv") && message.contains("No space left"),
        "{message}"
    );
    assert!(!message.contains("panicked"), "{message}");
    let from = full.to_str().unwrap();
    let o = shockbed(&[
        "run",
        "--restart",
        from,
        "--quiet",
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}
