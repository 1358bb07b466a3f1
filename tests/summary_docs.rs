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

/// Each section of the docs against its struct, every sometimes-absent part present.
#[test]
fn every_key_of_summary_json_is_documented() {
    let sections = [
        (
            "Every model",
            to_map(&Header {
                name: "case",
                model: "gas",
                version: "0.1.0",
                seed: None,
                wall_seconds: 0.0,
                steps: 0,
            }),
        ),
        (
            "infiltration",
            to_map(&InfiltrationResults {
                max_stability_number: Some(0.0),
                max_newton_iterations: Some(0),
                mean_newton_iterations: Some(0.0),
                similarity_max_abs_error: Some(None),
                ..Default::default()
            }),
        ),
        (
            "gas",
            to_map(&GasResults {
                span_variation: Some(0.0),
                l1_error: Some(L1Error::default()),
                reflection: Some(Reflection::default()),
                ..Default::default()
            }),
        ),
        (
            "dem",
            to_map(&DemResults {
                packing: Some(PackingResults::default()),
                phi_local_mean: Some(0.0),
                restitution_measured: Some(Restitution::default()),
                ..Default::default()
            }),
        ),
        (
            "cmp-pic",
            to_map(&CmpPicResults {
                restart: Some(Restart::default()),
                ..Default::default()
            }),
        ),
    ];
    for (section, map) in sections {
        check(section, map.unwrap_or_else(|e| panic!("{section}: {e}")));
    }
}
