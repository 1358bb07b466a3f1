//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use shockbed::case::{self, Case, builtin};

/// A fresh, empty folder under the system temp dir, unique to this test process and call.
pub fn temp_dir(tag: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("shockbed-test-{}-{tag}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A built-in case with `--set` overrides.
pub fn builtin_case(name: &str, overrides: &[&str]) -> Case {
    let source = builtin::find(name).unwrap().source();
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    case::load(&source, &overrides).unwrap()
}
