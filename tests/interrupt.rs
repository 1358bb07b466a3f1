//! Ctrl-C works the same for every model: the run stops at the next step, writes its
//! outputs up to there and exits with code 130 (the cmp-pic run, which also leaves a
//! checkpoint, is tested in coupling_restart.rs).

mod common;

use std::path::PathBuf;
use std::process::Stdio;
use std::time::Duration;

use common::{run_command, send_ctrl_c, temp_dir};

/// Starts `shockbed run --case CASE --set ...` (a run of minutes if left alone), sends
/// SIGINT after a second, checks that it exits with code 130, names a time within the run
/// and writes no summary, and returns that time and the output folder.
fn interrupt(case: &str, set: &[&str], t_end: f64) -> (f64, PathBuf) {
    let out = temp_dir("interrupt");
    let child = run_command(case, &out, set)
        .stderr(Stdio::piped())
        .spawn()
        .expect("start shockbed");
    std::thread::sleep(Duration::from_secs(1));
    send_ctrl_c(&child);
    let o = child.wait_with_output().expect("wait");
    let message = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(130), "{message}");
    let t: f64 = message
        .split("interrupted at t = ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no time in {message}"));
    assert!(t > 0.0 && t < t_end, "{t}");
    assert!(!out.join("summary.json").exists());
    (t, out)
}

/// The last row's time of a CSV file whose first column is t.
fn last_time(path: &std::path::Path) -> f64 {
    let text = std::fs::read_to_string(path).unwrap();
    let last = text.lines().last().unwrap();
    last.split(',').next().unwrap().parse().unwrap()
}

/// Whether a CSV time and the message's 7-digit one are the same time.
fn same_time(csv: f64, message: f64) -> bool {
    (csv - message).abs() <= 5e-7 * message
}

#[test]
fn ctrl_c_stops_a_gas_run_with_its_last_state_written() {
    let (t, out) = interrupt("validation/sod", &["time.t_end=1e4"], 1e4);
    // the last profile and history rows are the state at the interruption (the message
    // gives its time to 7 digits)
    assert!(same_time(last_time(&out.join("profiles.csv")), t));
    assert!(same_time(last_time(&out.join("history.csv")), t));
}

#[test]
fn ctrl_c_stops_a_dem_run_with_its_last_state_written() {
    let (t, out) = interrupt("validation/dem-binary-collision", &["time.t_end=1e3"], 1e3);
    assert!(same_time(last_time(&out.join("parcels.csv")), t));
}

#[test]
fn ctrl_c_stops_an_infiltration_run_with_its_history_written() {
    let (t, out) = interrupt("infiltration/C-1.56-0.5", &["time.t_end=1e3"], 1e3);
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
}
