//! Checkpoints and restart of cmp-pic runs through the command line: a restarted run gives
//! bit for bit the profiles of an uninterrupted one, Ctrl-C leaves a checkpoint that can
//! be continued, a checkpoint of another case is refused, a non-physical state stops the
//! run and keeps the last good checkpoint, and bad input names its key (exit code 2).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_shockbed");

use common::TINY_TUBE as TINY;

/// The case every run here starts from, shrunk by [`TINY`].
const QUICK: &str = "cmp-pic/C-1.56-0.5-quick";
use common::shockbed;

/// A fresh output folder, unique to the test.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "shockbed-coupling-restart-{test}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// `words`, then `--out out` and a `--set` for each of `sets`.
fn args(words: &[&str], out: &Path, sets: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = words.iter().map(|s| s.to_string()).collect();
    a.extend(["--out".to_string(), out.display().to_string()]);
    for s in sets {
        a.extend(["--set".to_string(), s.to_string()]);
    }
    a
}

fn tiny_args(out: &Path, extra: &[&str]) -> Vec<String> {
    let sets: Vec<&str> = TINY
        .iter()
        .copied()
        .chain(["output.parcels=false"])
        .chain(extra.iter().copied())
        .collect();
    let words = ["run", "--case", QUICK, "--quiet"];
    args(&words, out, &sets)
}

fn restart(from: &Path, out: &Path, sets: &[&str]) -> Output {
    let from = from.display().to_string();
    shockbed(&args(&["run", "--quiet", "--restart", &from], out, sets))
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn assert_ok(o: &Output, what: &str) {
    assert!(
        o.status.success(),
        "{what}: exit {:?}\n{}",
        o.status.code(),
        stderr(o)
    );
}

/// The data rows of a CSV file whose first column (t) is above `after`, as text.
fn rows_after(path: &Path, after: f64) -> Vec<String> {
    let text = std::fs::read_to_string(path).expect("read csv");
    text.lines()
        .skip(1)
        .filter(|l| {
            let t: f64 = l.split(',').next().unwrap().parse().unwrap();
            t > after
        })
        .map(str::to_string)
        .collect()
}

fn assert_same_rows(expected: &[String], got: &[String], what: &str) {
    assert!(!expected.is_empty(), "{what}: no rows to compare");
    if let Some(k) = (0..expected.len().min(got.len())).find(|&k| expected[k] != got[k]) {
        panic!(
            "{what}: first differing row {k}:\n  uninterrupted {}\n  restarted     {}",
            expected[k], got[k]
        );
    }
    assert_eq!(expected.len(), got.len(), "{what}: row counts differ");
}

#[test]
fn restart_gives_bit_for_bit_the_uninterrupted_profiles() {
    let dir = scratch("bitwise");
    let (full, half, rest) = (dir.join("full"), dir.join("half"), dir.join("rest"));
    let times = "output.times=[5e-5]";
    assert_ok(
        &shockbed(&tiny_args(&full, &["time.t_end=1e-4", times])),
        "uninterrupted",
    );
    assert_ok(
        &shockbed(&tiny_args(&half, &["time.t_end=5e-5", times])),
        "first half",
    );
    assert!(half.join("checkpoint.bin").is_file());
    assert_ok(&restart(&half, &rest, &["time.t_end=1e-4"]), "restart");

    let expected = rows_after(&full.join("profiles.csv"), 5e-5);
    let got = rows_after(&rest.join("profiles.csv"), 5e-5);
    assert_same_rows(&expected, &got, "profiles.csv after t = 5e-5");
    // The final row set (t = t_end) is among them; check it is there.
    assert!(expected[expected.len() - 1].starts_with("0.0001,"));
    let expected = rows_after(&full.join("history.csv"), 5e-5);
    let got = rows_after(&rest.join("history.csv"), 5e-5);
    assert_same_rows(&expected, &got, "history.csv after t = 5e-5");

    // The summary covers the whole run: the same results but wall-clock times.
    let summary = |d: &Path| -> serde_json::Value {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        let m = v.as_object_mut().unwrap();
        for key in [
            "wall_seconds",
            "setup_seconds",
            "seconds",
            "restarted_from",
            "restart_time",
        ] {
            m.remove(key);
        }
        v
    };
    assert_eq!(summary(&full), summary(&rest));
    // ... and so do its clocks: the loop's steps hold the gas, the parcels and the
    // coupling, whose seconds the checkpoint carries, so its wall_seconds must too.
    for d in [&full, &half, &rest] {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        let parts: f64 = ["gas", "parcels", "coupling"]
            .iter()
            .map(|k| v["seconds"][k].as_f64().unwrap())
            .sum();
        let wall = v["wall_seconds"].as_f64().unwrap();
        assert!(
            wall >= parts,
            "{}: wall_seconds {wall} below its parts' {parts}",
            d.display()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn ctrl_c_writes_a_checkpoint_that_restarts() {
    let dir = scratch("ctrlc");
    let (run, rest) = (dir.join("run"), dir.join("rest"));
    // ~1 min of work if left alone; a checkpoint every 1e-5 s shows progress early.
    let mut child = Command::new(BIN)
        .args(tiny_args(
            &run,
            &[
                "time.t_end=1e-2",
                "output.times=[]",
                "output.checkpoint_interval=1e-5",
            ],
        ))
        .stderr(Stdio::piped())
        .spawn()
        .expect("start shockbed");
    let start = Instant::now();
    while !run.join("checkpoint.bin").is_file() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no checkpoint after 60 s"
        );
        if let Some(status) = child.try_wait().unwrap() {
            panic!("shockbed ended before it was interrupted: {status}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    common::send_ctrl_c(&child);
    let out = child.wait_with_output().expect("wait");
    let message = stderr(&out);
    assert_eq!(out.status.code(), Some(130), "{message}");
    assert!(message.contains("interrupted at t = "), "{message}");
    assert!(message.contains("--restart"), "{message}");
    assert!(run.join("checkpoint.bin").is_file());
    // outputs flushed up to the interruption
    let profiles = std::fs::read_to_string(run.join("profiles.csv")).unwrap();
    assert!(profiles.lines().count() > 1);

    // Continue a little beyond the interruption, to completion.
    let t: f64 = message
        .split("interrupted at t = ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .expect("time in the message");
    assert!(t > 0.0 && t < 1e-2, "{t}");
    let t_end = format!("time.t_end={:e}", t + 2e-5);
    let o = restart(&run, &rest, &[&t_end]);
    assert_ok(&o, "restart after Ctrl-C");
    let summary = std::fs::read_to_string(rest.join("summary.json")).unwrap();
    assert!(summary.contains("\"restarted_from\""));
    assert!(!rows_after(&rest.join("profiles.csv"), t).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_run_leaves_a_checkpoint_and_another_case_is_refused() {
    let dir = scratch("mismatch");
    let (a, b, c) = (dir.join("a"), dir.join("b"), dir.join("c"));
    let quick = ["time.t_end=1e-5", "output.times=[]"];
    assert_ok(&shockbed(&tiny_args(&a, &quick)), "run a");
    assert!(a.join("checkpoint.bin").is_file(), "every run leaves one");
    let mut longer = quick.to_vec();
    longer.push("column.length=0.03");
    assert_ok(&shockbed(&tiny_args(&b, &longer)), "run b");
    assert!(b.join("checkpoint.bin").is_file());

    // a's checkpoint beside b's case: refused, naming what differs
    std::fs::copy(a.join("checkpoint.bin"), b.join("checkpoint.bin")).unwrap();
    let o = restart(&b, &c, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("column.length"), "{}", stderr(&o));
    // the same through an override
    let o = restart(&a, &c, &["column.length=0.03"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("column.length = 0.02"),
        "{}",
        stderr(&o)
    );

    // not a run folder (no case.toml): bad input
    let o = restart(&dir.join("nowhere"), &c, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // a run folder without its checkpoint: bad input
    std::fs::remove_file(b.join("checkpoint.bin")).unwrap();
    let o = restart(&b, &c, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("checkpoint"), "{}", stderr(&o));
    // a corrupt checkpoint: a failed run (exit 1), never a panic
    let path = a.join("checkpoint.bin");
    let mut bytes = std::fs::read(&path).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0xff;
    std::fs::write(&path, &bytes).unwrap();
    let o = restart(&a, &c, &[]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("checksum"), "{}", stderr(&o));
    std::fs::write(&path, &bytes[..100]).unwrap();
    let o = restart(&a, &c, &[]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    // --restart with a case as well: refused by the argument parser
    let from = a.display().to_string();
    let words = ["run", "--case", QUICK, "--restart", &from];
    let o = shockbed(&args(&words, &c, &[]));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn non_physical_state_stops_and_keeps_the_last_checkpoint() {
    // μ = 1000 Pa s (5·10⁷ × air) with the implicit drag, which lifts the drag time-step
    // limit: the exchange across the column face is so stiff that the gas there reaches a
    // negative pressure within about ten gas steps (t ≈ 1e-5 s). With air's μ the same case
    // runs (checked below).
    let dir = scratch("unstable");
    let (bad, again, fine) = (dir.join("bad"), dir.join("again"), dir.join("fine"));
    let sets = [
        "time.t_end=1e-4",
        "output.times=[]",
        "coupling.drag=implicit",
        "output.checkpoint_interval=2e-6",
    ];
    let mut stiff = sets.to_vec();
    stiff.push("gas.mu=1000");
    let o = shockbed(&tiny_args(&bad, &stiff));
    let message = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{message}");
    assert!(message.contains("unstable at t = "), "{message}");
    assert!(message.contains("x = ["), "{message}");
    assert!(message.contains("p = -"), "negative pressure: {message}");
    assert!(bad.join("checkpoint.bin").is_file(), "last checkpoint kept");
    assert!(bad.join("profiles.csv").is_file());
    assert!(bad.join("history.csv").is_file());
    let when = |m: &str| m.split("unstable at t = ").nth(1).unwrap().to_string();

    // The kept checkpoint is from before the failure: continuing it fails again, at the
    // same time and place.
    let o = restart(&bad, &again, &[]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(when(&stderr(&o)), when(&message));

    let mut mild = sets.to_vec();
    mild.push("time.t_end=2e-5");
    assert_ok(&shockbed(&tiny_args(&fine, &mild)), "air's viscosity");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_column_and_grid_name_the_key() {
    let dir = scratch("badinput");
    for (set, key) in [
        ("grid.dx=5e-4", "grid.dx"),
        ("shock.offset=0.01", "shock.offset"),
        ("shock.offset=0.02", "shock.offset"),
        ("column.span=[0.0055]", "column.span"),
        ("column.length=0.0205", "column.length"),
    ] {
        let o = shockbed(&tiny_args(&dir.join("x"), &[set, "time.t_end=1e-5"]));
        let message = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{set}: {message}");
        assert!(message.contains(key), "{set}: {message}");
        assert!(!message.contains("panicked"), "{set}: {message}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `shockbed resummarize DIR`: a finished run's steady-window results recomputed from its
/// final checkpoint are, byte for byte, the summary the run wrote (here with a plateau
/// window of more than 9 records to recompute, and an end off the history's grid); a
/// finished run without a checkpoint (restored from a campaign's members.csv)
/// is kept as it was, and a folder with no cmp-pic run is refused (exit code 2).
#[test]
fn resummarize_recomputes_a_finished_runs_summary_from_its_checkpoint() {
    let dir = scratch("resummarize");
    let ensemble = dir.join("ensemble");
    let run = ensemble.join("seed-1");
    // the front is fitted from 40 to 280 µs on this column; the run ends at 275 µs, between
    // two records of the grid, with a front
    let longer = [
        "column.length=0.04",
        "time.t_end=2.75e-4",
        "output.times=[1e-4]",
        "output.history_interval=1e-5",
    ];
    assert_ok(&shockbed(&tiny_args(&run, &longer)), "run");
    let read = |p: &Path| std::fs::read_to_string(p).expect("read");
    let written = read(&run.join("summary.json"));
    let summary: serde_json::Value = serde_json::from_str(&written).unwrap();
    assert!(summary["plateau_records"].as_u64() > Some(9), "{summary}");
    assert!(summary["theta_plateau"].as_f64().is_some(), "{summary}");
    let restored = ensemble.join("seed-2");
    std::fs::create_dir_all(&restored).unwrap();
    for file in ["case.toml", "summary.json"] {
        std::fs::copy(run.join(file), restored.join(file)).unwrap();
    }

    let o = shockbed(&["resummarize", ensemble.to_str().unwrap()]);
    assert_ok(&o, "resummarize");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("1 summaries recomputed, 1 without a checkpoint kept"),
        "{stdout}"
    );
    assert_eq!(read(&run.join("summary.json")), written);

    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = shockbed(&["resummarize", empty.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no finished cmp-pic run"),
        "{}",
        stderr(&o)
    );
}
