//! Ensembles of packings and runs continued in place: `--realizations N` runs seeds
//! seed … seed+N−1 into their own folders with the statistics of every summary number,
//! `--restart DIR` continues an interrupted ensemble without re-running finished members,
//! and a cmp-pic run continued in its own folder writes the same files as one that was
//! never stopped.

mod common;

use std::path::Path;

use common::{run_command, shockbed, temp_dir};
use serde_json::Value;

/// The tiny shock tube, to t = 2e-4 s with an output at 1e-4 s.
fn tiny() -> Vec<&'static str> {
    let mut set = common::TINY_TUBE.to_vec();
    set.extend(["time.t_end=2e-4", "output.times=[1e-4]"]);
    set
}

fn run(out: &Path, extra: &[&str]) {
    let mut set = tiny();
    set.extend(extra);
    let mut command = run_command("cmp-pic/C-1.56-0.5-quick", out, &set);
    let o = command.output().expect("run shockbed");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

/// Each top-level number of a member's `summary.json`, parsed from its text by the standard
/// library (exact), is the same f64 as its cell in the first row of `members.csv`: the
/// statistics read what the run wrote, not a neighbouring float.
fn every_number_as_written(summary: &str, members: &str) {
    let mut lines = members.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let first: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut compared = 0;
    for line in summary.lines() {
        let Some((key, text)) = line.strip_prefix("  \"").and_then(|l| l.split_once("\": ")) else {
            continue;
        };
        let Ok(written) = text.trim_end_matches(',').parse::<f64>() else {
            continue;
        };
        let column = header.iter().position(|h| *h == key).unwrap();
        let cell: f64 = first[column].parse().unwrap();
        assert_eq!(
            cell.to_bits(),
            written.to_bits(),
            "{key}: {text} in members.csv as {cell:e}"
        );
        compared += 1;
    }
    assert!(compared >= 10, "{compared} numbers compared");
}

#[test]
fn an_ensemble_gives_the_statistics_of_its_members() {
    let out = temp_dir("ensemble");
    let mut set: Vec<String> = Vec::new();
    for s in tiny() {
        set.extend(["--set".to_string(), s.to_string()]);
    }
    let mut args = vec!["run", "--case", "cmp-pic/C-1.56-0.5-quick", "--quiet"];
    args.extend(set.iter().map(String::as_str));
    let dir = out.to_str().unwrap();
    args.extend(["--realizations", "3", "--out", dir]);
    let o = shockbed(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ensemble = json(&out.join("ensemble.json"));
    assert_eq!(ensemble["finished"], 3);
    assert_eq!(ensemble["seeds"], serde_json::json!([1, 2, 3]));
    // the statistics are those of the members' own summaries
    let phi0: Vec<f64> = (1..=3)
        .map(|s| {
            json(&out.join(format!("seed-{s}/summary.json")))["phi0_measured"]
                .as_f64()
                .unwrap()
        })
        .collect();
    let mean = phi0.iter().sum::<f64>() / 3.0;
    let std = (phi0.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
    let stats = &ensemble["statistics"]["phi0_measured"];
    assert_eq!(stats["n"], 3);
    assert!((stats["mean"].as_f64().unwrap() - mean).abs() <= 1e-15 * mean);
    assert!((stats["std"].as_f64().unwrap() - std).abs() <= 1e-12 * std);
    // three packings are three samples: their fractions differ
    assert!(std > 0.0, "{phi0:?}");
    // one row per member in members.csv
    assert_eq!(read(&out.join("members.csv")).lines().count(), 4);
    every_number_as_written(
        &read(&out.join("seed-1/summary.json")),
        &read(&out.join("members.csv")),
    );

    // Continue it: seed-1 finished (not run again), seed-2 lost its summary (continued in
    // place from its final checkpoint), seed-3 lost everything (run again).
    let marker = out.join("seed-1/marker");
    std::fs::write(&marker, "untouched").unwrap();
    let seed1 = read(&out.join("seed-1/summary.json"));
    std::fs::remove_file(out.join("seed-2/summary.json")).unwrap();
    let seed3 = read(&out.join("seed-3/profiles.csv"));
    std::fs::remove_dir_all(out.join("seed-3")).unwrap();
    let o = shockbed(&["run", "--restart", dir, "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(read(&out.join("seed-1/summary.json")), seed1);
    assert!(marker.is_file());
    assert!(out.join("seed-2/summary.json").is_file());
    assert_eq!(read(&out.join("seed-3/profiles.csv")), seed3);
    let again = json(&out.join("ensemble.json"));
    assert_eq!(again["finished"], 3);
    assert_eq!(
        again["statistics"]["phi0_measured"],
        ensemble["statistics"]["phi0_measured"]
    );
}

#[test]
fn a_run_continued_in_place_writes_what_an_uninterrupted_one_writes() {
    // stopped at an output time of the whole run, so that both land on it
    let whole = temp_dir("whole");
    run(&whole, &[]);
    let part = temp_dir("part");
    run(&part, &["time.t_end=1e-4"]);
    let o = shockbed(&[
        "run",
        "--restart",
        part.to_str().unwrap(),
        "--quiet",
        "--set",
        "time.t_end=2e-4",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["profiles.csv", "history.csv", "parcels.csv"] {
        assert!(read(&part.join(f)) == read(&whole.join(f)), "{f} differs");
    }
}

#[test]
fn a_model_without_packings_has_no_ensemble() {
    let out = temp_dir("no-ensemble");
    let o = common::run_with("validation/sod", &out, &["--realizations", "2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--realizations 2"));
}
