//! The layout is the architecture (docs/architecture.md): the solver folders hold physics
//! and numerics only, and the folders depend on each other without a cycle. Read from the
//! source, so that an import that breaks the layering fails here.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The folders of src/ and whether each is a solver.
const FOLDERS: [(&str, bool); 7] = [
    ("case", false),
    ("coupling", true),
    ("drivers", false),
    ("gas", true),
    ("infiltration", true),
    ("output", false),
    ("parcels", true),
];

/// What no solver file may name: the case schemas, the drivers, the outputs, the file
/// system, the library's error type (solvers report their own typed errors).
const FORBIDDEN_IN_SOLVERS: [&str; 5] = [
    "crate::case",
    "crate::drivers",
    "crate::output",
    "crate::error",
    "std::fs",
];

fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files.extend(rust_files(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
    files
}

/// A file's code without its unit tests (`#[cfg(test)]` and everything after it).
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    match text.find("#[cfg(test)]") {
        Some(at) => text[..at].to_string(),
        None => text,
    }
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn solver_folders_name_no_schema_driver_output_or_file() {
    let mut found = Vec::new();
    for (folder, _) in FOLDERS.iter().filter(|(_, solver)| *solver) {
        for file in rust_files(&src().join(folder)) {
            let code = code(&file);
            for pattern in FORBIDDEN_IN_SOLVERS {
                if code.contains(pattern) {
                    found.push(format!("{} names {pattern}", file.display()));
                }
            }
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}

/// Which folders each folder's code names (`crate::<folder>`).
fn dependencies() -> BTreeMap<&'static str, Vec<&'static str>> {
    FOLDERS
        .iter()
        .map(|&(folder, _)| {
            let code: String = rust_files(&src().join(folder))
                .iter()
                .map(|f| code(f))
                .collect();
            let uses = FOLDERS
                .iter()
                .map(|&(other, _)| other)
                .filter(|&other| other != folder && code.contains(&format!("crate::{other}")))
                .collect();
            (folder, uses)
        })
        .collect()
}

#[test]
fn folders_depend_on_each_other_without_a_cycle() {
    let graph = dependencies();
    // depth-first search, keeping the path, from every folder
    fn visit<'a>(
        graph: &BTreeMap<&'a str, Vec<&'a str>>,
        node: &'a str,
        path: &mut Vec<&'a str>,
    ) -> Option<String> {
        if let Some(at) = path.iter().position(|&n| n == node) {
            return Some(format!("{} -> {node}", path[at..].join(" -> ")));
        }
        path.push(node);
        for &next in &graph[node] {
            if let Some(cycle) = visit(graph, next, path) {
                return Some(cycle);
            }
        }
        path.pop();
        None
    }
    for &(folder, _) in &FOLDERS {
        if let Some(cycle) = visit(&graph, folder, &mut Vec::new()) {
            panic!("import cycle: {cycle} ({graph:?})");
        }
    }
    // the solvers sit at the bottom: the gas solver and the DEM name no other folder
    assert!(graph["gas"].is_empty(), "{:?}", graph["gas"]);
    assert!(graph["parcels"].is_empty(), "{:?}", graph["parcels"]);
}
