//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde_json::Value;
use shockbed::case::{self, Case, CaseError, builtin};
use shockbed::drivers::{RunContext, run_case};

/// A fresh, empty folder under the system temp dir, unique to this test process and call.
pub fn temp_dir(tag: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("shockbed-test-{}-{tag}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A built-in case with `--set` overrides, or the error that refuses them.
pub fn load_builtin(name: &str, overrides: &[&str]) -> Result<Case, CaseError> {
    let source = builtin::find(name)
        .unwrap_or_else(|e| panic!("{e}"))
        .source();
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    case::load(&source, &overrides)
}

/// A built-in case with `--set` overrides.
pub fn builtin_case(name: &str, overrides: &[&str]) -> Case {
    load_builtin(name, overrides).unwrap_or_else(|e| panic!("{name} {overrides:?}: {e}"))
}

/// The error that refuses a built-in case with `--set` overrides.
pub fn builtin_error(name: &str, overrides: &[&str]) -> CaseError {
    load_builtin(name, overrides).expect_err("should be refused")
}

/// Runs a built-in case with `--set` overrides on `threads` threads into a fresh folder
/// (named after `tag`); the folder and its `summary.json`.
pub fn run_builtin(name: &str, overrides: &[&str], tag: &str, threads: usize) -> (PathBuf, Value) {
    let case = builtin_case(name, overrides);
    let dir = temp_dir(tag);
    let ctx = RunContext {
        out_dir: dir.clone(),
        quiet: true,
        threads: Some(threads),
    };
    run_case(&case, &ctx).unwrap_or_else(|e| panic!("{name} {overrides:?}: {e}"));
    let summary = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    (
        dir,
        serde_json::from_str(&summary).expect("summary.json is JSON"),
    )
}

/// `shockbed run --case CASE --quiet --out OUT FLAGS…` run to its end.
pub fn run_with(case: &str, out: &std::path::Path, flags: &[&str]) -> std::process::Output {
    run_command(case, out, &[])
        .args(flags)
        .output()
        .expect("the binary runs")
}

/// The binary run with `args` to its end.
pub fn shockbed<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_shockbed"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// What a finished command wrote on stderr.
pub fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `shockbed run --case CASE --quiet --out OUT --set S ...`, ready to run or spawn.
pub fn run_command(case: &str, out: &std::path::Path, set: &[&str]) -> std::process::Command {
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_shockbed"));
    command.args(["run", "--case", case, "--quiet", "--out"]);
    command.arg(out);
    for s in set {
        command.args(["--set", s]);
    }
    command
}

/// `f`'s value, computed on a fresh rayon pool of `threads` threads (the solvers' parallel
/// loops then run on that many).
pub fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
        .install(f)
}

/// Sends SIGINT (Ctrl-C) to a running child process.
pub fn send_ctrl_c(child: &std::process::Child) {
    let kill = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill -INT");
    assert!(kill.success());
}

/// `--set` overrides that make `cmp-pic/C-1.56-0.5-quick` a tiny shock tube: 1 cm of gas,
/// 2 cm of column, 5 mm span, 1 mm cells (about half a second to t = 1e-4 s in release).
pub const TINY_TUBE: &[&str] = &[
    "column.length=0.02",
    "column.upstream=0.01",
    "column.span=[0.005]",
    "shock.offset=2e-3",
    "output.probes=[0.0]",
    "output.vtk=false",
    "output.plots=false",
    "time.stop_margin=0",
];
