//! One case per model gives, file by file, exactly what the code gave before the drivers
//! were split from the solvers (tests/golden/, written by the earlier code; see its
//! README). A refactor that changes a single bit of a result fails here.

mod common;

use std::path::Path;

use common::{run_command, temp_dir};

/// Runs the built-in `case` and compares each of `files` with `tests/golden/<golden>/`.
fn assert_same_as_golden(case: &str, golden: &str, files: &[&str]) {
    let out = temp_dir(golden);
    let o = run_command(case, &out, &[])
        .output()
        .expect("the binary runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    compare(&out, golden, files);
}

fn compare(out: &Path, golden: &str, files: &[&str]) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(golden);
    for f in files {
        let expected = std::fs::read_to_string(dir.join(f)).unwrap();
        let got = std::fs::read_to_string(out.join(f)).unwrap();
        if got != expected {
            let line = got
                .lines()
                .zip(expected.lines())
                .position(|(a, b)| a != b)
                .map_or_else(
                    || "the line count".to_string(),
                    |n| format!("line {}", n + 1),
                );
            panic!("{golden}/{f} differs from the golden file at {line}");
        }
    }
}

#[test]
fn infiltration_as_before() {
    assert_same_as_golden(
        "infiltration/C-1.56-0.5",
        "infiltration-C-1.56-0.5",
        &["profiles.csv", "history.csv"],
    );
}

#[test]
fn gas_as_before() {
    assert_same_as_golden("validation/sod", "sod", &["profiles.csv", "history.csv"]);
}

#[test]
fn dem_as_before() {
    assert_same_as_golden(
        "validation/dem-binary-collision",
        "dem-binary-collision",
        &["profiles.csv", "parcels.csv"],
    );
}

#[test]
fn cmp_pic_as_before() {
    assert_same_as_golden(
        "validation/cmp-pic-closed-box",
        "cmp-pic-closed-box",
        &["profiles.csv", "history.csv", "parcels.csv"],
    );
}
