//! Ctrl-C works the same for every model: the run stops at the next step, writes its
//! outputs up to there and exits with code 130 (the cmp-pic run, which also leaves a
//! checkpoint, is tested in coupling_restart.rs).

mod common;

use std::process::{Command, Stdio};
use std::time::Duration;

use common::temp_dir;

/// Starts `shockbed run --case CASE --set ...` (a run of minutes if left alone), sends
/// SIGINT after a second, and returns the exit code, stderr and the output folder.
fn interrupt(case: &str, set: &[&str]) -> (Option<i32>, String, std::path::PathBuf) {
    let out = temp_dir("interrupt");
    let mut args = vec![
        "run",
        "--case",
        case,
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    for s in set {
        args.extend(["--set", s]);
    }
    let child = Command::new(env!("CARGO_BIN_EXE_shockbed"))
        .args(&args)
        .stderr(Stdio::piped())
        .spawn()
        .expect("start shockbed");
    std::thread::sleep(Duration::from_secs(1));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill -INT");
    assert!(kill.success());
    let o = child.wait_with_output().expect("wait");
    let message = String::from_utf8_lossy(&o.stderr).into_owned();
    (o.status.code(), message, out)
}

/// The time the message names.
fn interrupted_at(message: &str) -> f64 {
    message
        .split("interrupted at t = ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no time in {message}"))
}

/// The last row's time of a CSV file whose first column is t.
fn last_time(path: &std::path::Path) -> f64 {
    let text = std::fs::read_to_string(path).unwrap();
    let last = text.lines().last().unwrap();
    last.split(',').next().unwrap().parse().unwrap()
}

#[test]
fn ctrl_c_stops_a_gas_run_with_its_last_state_written() {
    let (code, message, out) = interrupt("validation/sod", &["time.t_end=1e4"]);
    assert_eq!(code, Some(130), "{message}");
    let t = interrupted_at(&message);
    assert!(t > 0.0 && t < 1e4, "{t}");
    // the last profile and history rows are the state at the interruption
    assert_eq!(last_time(&out.join("profiles.csv")), t);
    assert_eq!(last_time(&out.join("history.csv")), t);
    assert!(!out.join("summary.json").exists());
}

#[test]
fn ctrl_c_stops_a_dem_run_with_its_last_state_written() {
    let (code, message, out) = interrupt("validation/dem-binary-collision", &["time.t_end=1e3"]);
    assert_eq!(code, Some(130), "{message}");
    let t = interrupted_at(&message);
    assert!(t > 0.0 && t < 1e3, "{t}");
    assert_eq!(last_time(&out.join("parcels.csv")), t);
    assert!(!out.join("summary.json").exists());
}

#[test]
fn ctrl_c_stops_an_infiltration_run_with_its_history_written() {
    let (code, message, out) = interrupt("infiltration/C-1.56-0.5", &["time.t_end=1e3"]);
    assert_eq!(code, Some(130), "{message}");
    let t = interrupted_at(&message);
    assert!(t > 0.0 && t < 1e3, "{t}");
    // every profile due before the interruption (1, 2, 4, 8, 12 ms) is written in full
    let profiles = std::fs::read_to_string(out.join("profiles.csv")).unwrap();
    let mut times: Vec<&str> = profiles
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    times.dedup();
    let due = [1e-3, 2e-3, 4e-3, 8e-3, 12e-3]
        .iter()
        .filter(|&&ts| ts < t)
        .count();
    assert_eq!(times.len(), due, "{times:?} at t = {t}");
    assert!(last_time(&out.join("history.csv")) <= t);
    assert!(!out.join("summary.json").exists());
}
