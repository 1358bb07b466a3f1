//! CMP-PIC campaigns (`shockbed sweep --model cmp-pic --over table1`): Table 1 rows × N
//! packings on a tiny shock tube. A campaign run again (or with `--restart`) never re-runs
//! a finished member and continues an interrupted one from its checkpoint, and `--restart
//! DIR --realizations N` resizes it without re-running a member; running every
//! member alone (`--member K`) and collecting (`--collect`) gives the sweep's aggregates,
//! and so does a campaign restored from its `members.csv` into another folder; the
//! aggregates are the statistics of the members' summaries.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use common::shockbed;
use serde_json::{Value, json};
use shockbed::drivers::RunContext;
use shockbed::drivers::campaign::{self, Plan, Size};
use shockbed::theory;

const ROWS: &str = "C-1.56-0.5,C-2.04-0.6";

/// `--set` pairs of the tiny shock tube, to t = 2e-4 s with an output at 1e-4 s.
fn tiny_set() -> Vec<String> {
    let mut set: Vec<&str> = common::TINY_TUBE.to_vec();
    set.extend(["time.t_end=2e-4", "output.times=[1e-4]"]);
    set.iter()
        .flat_map(|s| ["--set".to_string(), s.to_string()])
        .collect()
}

/// `shockbed sweep --model cmp-pic` over ROWS × 2 packings of the tiny tube into `out`.
fn campaign_args(out: &Path) -> Vec<String> {
    let mut args: Vec<String> = [
        "sweep",
        "--model",
        "cmp-pic",
        "--over",
        "table1",
        "--realizations",
        "2",
        "--size",
        "quick",
        "--dimension",
        "2",
        "--rows",
        ROWS,
        "--quiet",
        "--threads",
        "2",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    args.push(out.to_str().unwrap().to_string());
    args.extend(tiny_set());
    args
}

fn succeeds<S: AsRef<std::ffi::OsStr>>(args: &[S]) {
    let o = shockbed(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Exit code 2 with a message that contains `needle`.
fn refused<S: AsRef<std::ffi::OsStr>>(args: &[S], needle: &str) {
    let o = shockbed(args);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(needle), "{stderr}");
}

/// `shockbed sweep --model cmp-pic --realizations 2 --out DIR`, before any row or size.
fn bare_campaign_args(dir: &str) -> [&str; 7] {
    [
        "sweep",
        "--model",
        "cmp-pic",
        "--realizations",
        "2",
        "--out",
        dir,
    ]
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn json_file(path: &Path) -> Value {
    serde_json::from_str(&read(path)).unwrap()
}

/// A CSV file without the columns that depend on the machine (timings, thread counts).
fn without_timings(text: &str) -> Vec<Vec<String>> {
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    let keep: Vec<usize> = (0..rows[0].len())
        .filter(|&c| !rows[0][c].contains("seconds") && rows[0][c] != "threads")
        .collect();
    rows.iter()
        .map(|r| keep.iter().map(|&c| r[c].to_string()).collect())
        .collect()
}

#[test]
fn a_campaign_run_again_skips_finished_members_and_continues_interrupted_ones() {
    let out = common::temp_dir("campaign-resume");
    succeeds(&campaign_args(&out));
    let manifest = json_file(&out.join("campaign.json"));
    assert_eq!(manifest["members"].as_array().unwrap().len(), 4);
    assert_eq!(manifest["members"][3]["folder"], "C-2.04-0.6/seed-2");
    let member = |k: usize| out.join(manifest["members"][k]["folder"].as_str().unwrap());
    let table = read(&out.join("table1.csv"));
    let profiles: Vec<String> = (0..4)
        .map(|k| read(&member(k).join("profiles.csv")))
        .collect();

    // member 0 finished (untouched), member 1 was interrupted at t = 1e-4 s (a run of its
    // packing stopped there, with its checkpoint), member 3 never started
    let marker = member(0).join("marker");
    std::fs::write(&marker, "untouched").unwrap();
    let summary0 = read(&member(0).join("summary.json"));
    std::fs::remove_dir_all(member(1)).unwrap();
    let mut part = common::run_command("cmp-pic/C-1.56-0.5-quick", &member(1), &[]);
    part.args(tiny_set())
        .args(["--set", "time.t_end=1e-4", "--set", "initial.seed=2"]);
    assert!(part.status().unwrap().success());
    // an interrupted run leaves its checkpoint and no summary.json
    std::fs::remove_file(member(1).join("summary.json")).unwrap();
    std::fs::remove_dir_all(member(3)).unwrap();
    std::fs::remove_file(out.join("table1.csv")).unwrap();

    succeeds(&campaign_args(&out));
    assert!(marker.is_file());
    assert_eq!(read(&member(0).join("summary.json")), summary0);
    let continued = json_file(&member(1).join("summary.json"));
    assert_eq!(continued["restart_time"], json!(1e-4));
    for k in [1, 3] {
        assert!(
            read(&member(k).join("profiles.csv")) == profiles[k],
            "member {k}'s profiles differ from the uninterrupted run's"
        );
    }
    assert_eq!(read(&out.join("table1.csv")), table);

    // --restart DIR: the plan from campaign.json; only the missing member runs
    std::fs::remove_dir_all(member(2)).unwrap();
    succeeds(&["sweep", "--restart", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(read(&member(0).join("summary.json")), summary0);
    assert_eq!(read(&member(2).join("profiles.csv")), profiles[2]);
    assert_eq!(read(&out.join("table1.csv")), table);

    // another plan in the same folder is refused; one that differs only in N is pointed
    // at --restart DIR --realizations N
    let mut other = campaign_args(&out);
    let n = other.iter().position(|a| a == "--realizations").unwrap();
    other[n + 1] = "3".into();
    refused(&other, "holds a campaign of another plan");
    refused(&other, "--realizations 3`");

    // shrunk to one packing a row: the aggregates are over seed 1 only, the seed-2
    // folders stay on disk, and no member runs
    let dir = out.to_str().unwrap();
    succeeds(&["sweep", "--restart", dir, "--realizations", "1", "--quiet"]);
    let shrunk = json_file(&out.join("campaign.json"));
    assert_eq!(shrunk["realizations"], json!(1));
    assert_eq!(shrunk["members"].as_array().unwrap().len(), 2);
    assert_eq!(shrunk["members"][1]["folder"], "C-2.04-0.6/seed-1");
    assert_eq!(read(&out.join("members.csv")).lines().count(), 1 + 2);
    assert_eq!(
        json_file(&out.join("C-2.04-0.6/ensemble.json"))["finished"],
        json!(1)
    );
    assert!(member(3).join("summary.json").is_file());
    assert_eq!(read(&member(0).join("summary.json")), summary0);

    // grown back to two: the same members, none run again, the same aggregates
    succeeds(&["sweep", "--restart", dir, "--realizations", "2", "--quiet"]);
    assert_eq!(
        json_file(&out.join("campaign.json"))["members"],
        manifest["members"]
    );
    assert!(marker.is_file());
    assert_eq!(read(&member(0).join("summary.json")), summary0);
    assert_eq!(read(&member(3).join("profiles.csv")), profiles[3]);
    assert_eq!(read(&out.join("table1.csv")), table);
    refused(
        &["sweep", "--restart", dir, "--realizations", "0"],
        "--realizations 0: must be at least 1",
    );
}

#[test]
fn every_member_alone_then_collect_gives_the_sweeps_aggregates() {
    let whole = common::temp_dir("campaign-whole");
    succeeds(&campaign_args(&whole));
    let split = common::temp_dir("campaign-split");
    let mut args = campaign_args(&split);
    args.extend(["--member".to_string(), String::new()]);
    let last = args.len() - 1;
    for k in 0..4 {
        args[last] = k.to_string();
        succeeds(&args);
        // a member alone writes no aggregates
        assert!(!split.join("table1.csv").exists());
    }
    args[last] = "4".into();
    refused(
        &args,
        "--member 4: the campaign has 4 members (indices 0 to 3)",
    );
    succeeds(&["sweep", "--collect", split.to_str().unwrap(), "--quiet"]);

    assert_eq!(
        read(&split.join("table1.csv")),
        read(&whole.join("table1.csv"))
    );
    let members = read(&split.join("members.csv"));
    assert_eq!(members.lines().count(), 5);
    assert_eq!(
        without_timings(&members),
        without_timings(&read(&whole.join("members.csv")))
    );
    for figure in [
        "fig5b_velocities.png",
        "fig7_theta_plateau.png",
        "fig14_velocity_spike.png",
        "fig16_temperature_spike.png",
        "fig17_p_upstream.png",
        "w_cf_vs_phi0.png",
        "phi_comp_vs_table1.png",
    ] {
        let a = std::fs::read(split.join("plots").join(figure)).unwrap();
        let b = std::fs::read(whole.join("plots").join(figure)).unwrap();
        assert!(a == b, "{figure} differs");
    }
}

/// `scripts/campaign-restore.py MEMBERS_CSV DIR` (a campaign moved to another machine by its
/// members.csv): the finished members written back into an empty folder of the same plan
/// count as finished, and collected they give the original aggregates byte for byte.
#[test]
fn a_campaign_restored_from_its_members_csv_collects_the_same_aggregates() {
    let whole = common::temp_dir("campaign-original");
    succeeds(&campaign_args(&whole));
    let moved = common::temp_dir("campaign-moved");
    // the plan's folder as another machine starts it: a member run alone writes campaign.json
    let mut args = campaign_args(&moved);
    args.extend(["--member".to_string(), "0".to_string()]);
    succeeds(&args);
    let manifest = json_file(&moved.join("campaign.json"));
    let folders: Vec<&str> = manifest["members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["folder"].as_str().unwrap())
        .collect();
    std::fs::remove_dir_all(moved.join(folders[0])).unwrap();

    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/campaign-restore.py");
    let restore = std::process::Command::new("python3")
        .arg(&script)
        .arg(whole.join("members.csv"))
        .arg(&moved)
        .output()
        .expect("this test runs scripts/campaign-restore.py with python3");
    assert!(
        restore.status.success(),
        "{}",
        String::from_utf8_lossy(&restore.stderr)
    );
    assert_eq!(
        String::from_utf8_lossy(&restore.stdout).trim(),
        format!(
            "4 members restored, 0 already finished, in {}",
            moved.display()
        )
    );
    // the campaign counts them as finished: run again, it runs none of them
    succeeds(&campaign_args(&moved));
    for folder in &folders {
        let member = moved.join(folder);
        assert!(json_file(&member.join("summary.json"))["restored_from"].is_string());
        assert!(!member.join("profiles.csv").exists(), "{folder} ran again");
    }
    succeeds(&["sweep", "--collect", moved.to_str().unwrap(), "--quiet"]);
    for file in ["members.csv", "table1.csv"] {
        assert!(
            read(&moved.join(file)) == read(&whole.join(file)),
            "{file} differs"
        );
    }
    for row in ROWS.split(',') {
        let ensemble = Path::new(row).join("ensemble.json");
        assert_eq!(
            json_file(&moved.join(&ensemble)),
            json_file(&whole.join(&ensemble)),
            "{row}"
        );
    }
}

#[test]
fn bad_campaign_arguments_are_refused_with_the_flag_and_value() {
    let out = common::temp_dir("campaign-bad");
    let dir = out.to_str().unwrap();
    let base = bare_campaign_args(dir);
    let with = |extra: &[&str]| -> Vec<String> {
        base.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    refused(
        &with(&["--rows", "C-1.56-0.51"]),
        "`C-1.56-0.51` is not a Table 1 row",
    );
    refused(&with(&["--rows", "C-1.56-0.5,C-1.56-0.5"]), "listed twice");
    refused(&with(&["--dimension", "4"]), "--dimension 4: allowed: 2, 3");
    refused(
        &with(&["--size", "huge"]),
        "--size huge: allowed: quick, full",
    );
    refused(
        &[
            "sweep",
            "--model",
            "cmp-pic",
            "--realizations",
            "0",
            "--out",
            dir,
        ],
        "--realizations 0: must be at least 1",
    );
    refused(
        &["sweep", "--model", "cmp-pic", "--out", dir],
        "--realizations N is required",
    );
    refused(&with(&["--set", "column.phi0=2"]), "column.phi0");
    refused(&["sweep", "--collect", dir], "no campaign.json there");
    refused(&["sweep", "--restart", dir], "no campaign.json there");
    refused(
        &["sweep", "--model", "infiltration", "--realizations", "2"],
        "--realizations: only with --model cmp-pic",
    );
    refused(&["sweep", "--model", "dem"], "--model dem: allowed");
}

/// A member's `summary.json` with the given numbers (nested keys joined by `.`).
fn fake_summary(dir: &Path, numbers: &[(&str, Option<f64>)]) {
    let mut value = json!({"name": "fake", "model": "cmp-pic"});
    for (key, v) in numbers {
        let mut at = &mut value;
        let parts: Vec<&str> = key.split('.').collect();
        for part in &parts[..parts.len() - 1] {
            at = at
                .as_object_mut()
                .unwrap()
                .entry(part.to_string())
                .or_insert(json!({}));
        }
        at[parts[parts.len() - 1]] = json!(v);
    }
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("summary.json"), value.to_string()).unwrap();
}

/// table1.csv as one map per row, column name → value (NaN for an empty field).
fn table_rows(text: &str) -> Vec<BTreeMap<String, f64>> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            header
                .iter()
                .zip(l.split(','))
                .map(|(h, v)| (h.to_string(), v.parse().unwrap_or(f64::NAN)))
                .collect()
        })
        .collect()
}

#[test]
fn the_aggregates_are_the_statistics_of_the_members() {
    let out = common::temp_dir("campaign-stats");
    let plan = Plan::new(Some(ROWS), 3, Size::Quick, 2, Vec::new()).unwrap();
    let members = plan.members(&out).unwrap();
    assert_eq!(members.len(), 6);
    // row 0: u_comp 1, 2, 4; V_CF 10, null, 20; row 1: u_comp 3, 3, 3
    let u_comp = [1.0, 2.0, 4.0, 3.0, 3.0, 3.0];
    let v_cf = [
        Some(10.0),
        None,
        Some(20.0),
        Some(5.0),
        Some(6.0),
        Some(7.0),
    ];
    let rel = [0.1, -0.1, 0.3, 0.0, 0.0, 0.0];
    for (k, m) in members.iter().enumerate() {
        let seed = Some(m.seed as f64);
        fake_summary(
            &m.member.out_dir,
            &[
                ("seed", seed),
                ("u_comp", Some(u_comp[k])),
                ("V_CF", v_cf[k]),
                ("check_momentum.rel_error", Some(rel[k])),
            ],
        );
    }
    let ctx = RunContext {
        out_dir: out.clone(),
        quiet: true,
        threads: Some(2),
    };
    // every member has finished: nothing runs, the aggregates are written
    let report = campaign::run(&plan, &ctx, None).unwrap();
    assert_eq!(report.pending, 0);
    assert_eq!(report.collected.unwrap().finished, 6);

    let rows = table_rows(&read(&out.join("table1.csv")));
    assert_eq!(rows.len(), 2);
    let (a, b) = (&rows[0], &rows[1]);
    assert_eq!(a["members"], 3.0);
    assert_eq!(a["u_comp_mean"], 7.0 / 3.0);
    // Σ (u − 7/3)² = 42/9 over n − 1 = 2
    let std = (7.0f64 / 3.0).sqrt();
    assert!((a["u_comp_std"] - std).abs() < 1e-15);
    assert!((a["u_comp_stderr"] - std / 3f64.sqrt()).abs() < 1e-15);
    assert_eq!(a["u_comp_n"], 3.0);
    // a null is left out: two members have V_CF
    assert_eq!((a["V_CF_mean"], a["V_CF_n"]), (15.0, 2.0));
    assert!((a["V_CF_std"] - 50f64.sqrt()).abs() < 1e-13);
    assert!((a["V_CF_stderr"] - 5.0).abs() < 1e-13);
    assert!((a["check_momentum.rel_error_mean"] - 0.1).abs() < 1e-15);
    assert_eq!((b["u_comp_mean"], b["u_comp_std"]), (3.0, 0.0));
    assert_eq!(b["V_CF_mean"], 6.0);
    // a key no member has: no value, n = 0
    assert!(a["w_cf_mean"].is_nan() && a["w_cf_n"] == 0.0);
    // Table 1's values and the theory beside them
    let row = theory::table1_case("C-2.04-0.6").unwrap();
    let th = theory::evaluate_table1(&row);
    assert_eq!(b["Ms"], 2.04);
    assert_eq!(b["phi0_table1"], 0.6);
    assert_eq!(b["P_r_table1"], row.p_r_bar * 1e5);
    assert_eq!(b["P5_eq16"], th.p5_bar * 1e5);
    assert_eq!(b["V_CF_eq15_table1"], th.v_cf);
    assert_eq!(b["theta_plateau_eq24_iso_table1"], th.theta_plateau_iso);
    assert!(b["theta_plateau_single_phase"] > 0.0);

    // members.csv: one row per member, labelled by index and row, with its seed
    let members_csv = read(&out.join("members.csv"));
    let lines: Vec<&str> = members_csv.lines().collect();
    assert_eq!(lines.len(), 7);
    assert!(lines[0].starts_with("member,row,"), "{}", lines[0]);
    assert!(lines[0].contains(",seed,") || lines[0].ends_with(",seed"));
    assert!(lines[4].starts_with("3,C-2.04-0.6,"), "{}", lines[4]);
}

#[test]
fn docs_summary_lists_every_column_of_table1_csv() {
    let text = read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/summary.md"));
    let section = text
        .split("\n## Campaigns\n")
        .nth(1)
        .expect("a Campaigns section");
    // the table of columns: the one headed `| column |`
    let columns_table = section
        .split("| column |")
        .nth(1)
        .expect("a table of columns");
    let documented: Vec<&str> = columns_table
        .lines()
        .filter_map(|l| l.strip_prefix("| `")?.split('`').next())
        .collect();
    let columns: Vec<&str> = campaign::table::REFERENCE_COLUMNS
        .iter()
        .chain(campaign::table::MEASURED)
        .copied()
        .collect();
    assert_eq!(documented, columns);
}

/// A campaign into a folder that holds another run's results is refused (exit 2) before
/// anything is written there; the other run's files stay as they were.
#[test]
fn a_campaign_never_writes_into_another_runs_folder() {
    let out = common::temp_dir("campaign-foreign");
    let o = common::run_with("validation/sod", &out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = read(&out.join("summary.json"));
    let dir = out.to_str().unwrap();
    let args = bare_campaign_args(dir);
    refused(&args, "holds another run's results (summary.json");
    assert_eq!(read(&out.join("summary.json")), summary);
    assert!(!out.join("campaign.json").exists());
}
