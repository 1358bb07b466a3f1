//! `docs/summary.md` lists every key `summary.json` holds: each model's result struct,
//! with every sometimes-absent part present, is serialised and its keys (nested ones as
//! `object.member`) compared with the keys of the model's table in the docs: none missing,
//! none stale, in the order the file has them.

use std::collections::BTreeMap;

use serde_json::{Map, Value};
use shockbed::drivers::results::{
    CmpPicResults, DemResults, GasResults, Header, InfiltrationResults, L1Error, PackingResults,
    Reflection, Restart, Restitution, to_map,
};

/// The keys of each `## ` section's table in `docs/summary.md`, by the section's title with
/// its backticks removed (`gas`, `Every model`).
fn documented() -> BTreeMap<String, Vec<String>> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/summary.md");
    let text = std::fs::read_to_string(path).expect("docs/summary.md");
    let mut sections = BTreeMap::<String, Vec<String>>::new();
    let mut current = None;
    for line in text.lines() {
        if let Some(title) = line.strip_prefix("## ") {
            current = Some(title.replace('`', ""));
        } else if let (Some(section), Some(row)) = (&current, line.strip_prefix("| `")) {
            let key = row.split('`').next().unwrap_or_default().to_string();
            sections.entry(section.clone()).or_default().push(key);
        }
    }
    sections
}

/// Every key of a JSON object, nested objects' members as `object.member`, in order.
fn keys(map: &Map<String, Value>, prefix: &str, out: &mut Vec<String>) {
    for (key, value) in map {
        let path = format!("{prefix}{key}");
        out.push(path.clone());
        if let Value::Object(inner) = value {
            keys(inner, &format!("{path}."), out);
        }
    }
}

fn check(section: &str, map: Map<String, Value>) {
    let mut written = Vec::new();
    keys(&map, "", &mut written);
    let docs = documented();
    let listed = docs
        .get(section)
        .unwrap_or_else(|| panic!("docs/summary.md has no section `## {section}`"));
    let missing: Vec<&String> = written.iter().filter(|k| !listed.contains(k)).collect();
    let stale: Vec<&String> = listed.iter().filter(|k| !written.contains(k)).collect();
    assert!(
        missing.is_empty(),
        "{section}: keys summary.json writes but docs/summary.md does not list: {missing:?}"
    );
    assert!(
        stale.is_empty(),
        "{section}: keys docs/summary.md lists but summary.json no longer writes \
         (or this test leaves them out): {stale:?}"
    );
    assert_eq!(
        &written, listed,
        "{section}: docs/summary.md lists the keys in another order than summary.json"
    );
}

#[test]
fn the_common_fields_are_documented() {
    let header = Header {
        name: "case",
        model: "gas",
        version: "0.1.0",
        seed: None,
        wall_seconds: 0.0,
        steps: 0,
    };
    check("Every model", to_map(&header).unwrap());
}

#[test]
fn infiltration_results_are_documented() {
    let results = InfiltrationResults {
        max_stability_number: Some(0.0),
        max_newton_iterations: Some(0),
        mean_newton_iterations: Some(0.0),
        similarity_max_abs_error: Some(None),
        ..Default::default()
    };
    check("infiltration", to_map(&results).unwrap());
}

#[test]
fn gas_results_are_documented() {
    let results = GasResults {
        span_variation: Some(0.0),
        l1_error: Some(L1Error::default()),
        reflection: Some(Reflection::default()),
        ..Default::default()
    };
    check("gas", to_map(&results).unwrap());
}

#[test]
fn dem_results_are_documented() {
    let results = DemResults {
        packing: Some(PackingResults::default()),
        phi_local_mean: Some(0.0),
        restitution_measured: Some(Restitution::default()),
        ..Default::default()
    };
    check("dem", to_map(&results).unwrap());
}

#[test]
fn cmp_pic_results_are_documented() {
    let results = CmpPicResults {
        restart: Some(Restart::default()),
        ..Default::default()
    };
    check("cmp-pic", to_map(&results).unwrap());
}
