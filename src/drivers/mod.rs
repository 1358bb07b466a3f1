//! Drivers: each model's case → solver adapter and its observers (the files it writes),
//! and the one time loop they all run under. Runs a case: prepares the output folder,
//! dispatches to the model's driver in a thread pool of the requested size, and writes
//! `case.toml` and `summary.json`.

pub mod campaign;
pub mod cmp_pic;
pub mod dem;
pub mod ensemble;
pub mod folder;
pub mod gas;
pub mod infiltration;
pub mod interrupt;
pub mod results;
pub mod resummarize;
pub mod run_loop;
pub mod sweep;

use std::path::{Path, PathBuf};

use serde_json::{Map, Value};

use crate::case::{Case, CaseError};
use crate::error::{Error, Result};
use crate::output;

/// Where and how a run writes, and on how many threads.
#[derive(Debug, Clone)]
pub struct RunContext {
    /// The output folder (created if missing).
    pub out_dir: PathBuf,
    /// No progress bar, no status lines.
    pub quiet: bool,
    /// Worker threads; `None` lets rayon choose (one per core).
    pub threads: Option<usize>,
}

/// What a model's driver reports back.
#[derive(Debug, Clone, Default)]
pub struct RunReport {
    /// Steps the model took (gas steps for CMP-PIC).
    pub steps: u64,
    /// Time of the solve itself (the time loop), s.
    pub wall_seconds: f64,
    /// The packing seed, for models that have one.
    pub seed: Option<u64>,
    /// The model's own results (its [`results`] struct as JSON), written into
    /// `summary.json` after the common fields.
    pub results: Map<String, Value>,
}

/// Runs a validated case into `ctx.out_dir`.
pub fn run_case(case: &Case, ctx: &RunContext) -> Result<RunReport> {
    run_or_restart(case, ctx, None)
}

/// Continues the cmp-pic run whose output folder `from` holds a checkpoint, under `case`
/// (the run's resolved case, perhaps with overrides), writing into `ctx.out_dir`.
pub fn restart_case(case: &Case, ctx: &RunContext, from: &Path) -> Result<RunReport> {
    if !matches!(case, Case::CmpPic(_)) {
        return Err(CaseError::Argument(format!(
            "--restart {}: only cmp-pic runs leave checkpoints; this is a {} case",
            from.display(),
            case.model()
        ))
        .into());
    }
    run_or_restart(case, ctx, Some(from))
}

/// Whether two paths name the same folder.
pub fn same_folder(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

fn run_or_restart(case: &Case, ctx: &RunContext, from: Option<&Path>) -> Result<RunReport> {
    output::create_output_dir(&ctx.out_dir)?;
    let case_file = ctx.out_dir.join("case.toml");
    let fresh = !case_file.exists();
    output::write_file(&case_file, &case.to_toml())?;
    let report = solve(case, ctx, from).inspect_err(|e| {
        // a run refused before it started (bad input, an unusable checkpoint) leaves the
        // folder as it found it, so that it can be run into again
        if fresh && (e.exit_code() == 2 || matches!(e, Error::Checkpoint { .. })) {
            let _ = std::fs::remove_file(&case_file);
        }
    })?;
    output::write_json(
        &ctx.out_dir.join("summary.json"),
        &Value::Object(summary(case, &report)?),
    )?;
    Ok(report)
}

/// Runs the model's driver on a thread pool of the requested size.
fn solve(case: &Case, ctx: &RunContext, from: Option<&Path>) -> Result<RunReport> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(ctx.threads.unwrap_or(0))
        .build()
        .map_err(|e| Error::Output(format!("cannot start the thread pool: {e}")))?;
    pool.install(|| match case {
        Case::Infiltration(c) => infiltration::run(c, ctx),
        Case::Gas(c) => gas::run(c, ctx),
        Case::Dem(c) => dem::run(c, ctx),
        Case::CmpPic(c) => match from {
            Some(from) => cmp_pic::restart(c, ctx, from),
            None => cmp_pic::run(c, ctx),
        },
    })
}

/// `summary.json`: the common fields ([`results::Header`]), then the model's results.
pub fn summary(case: &Case, report: &RunReport) -> Result<Map<String, Value>> {
    let mut s = results::to_map(&results::Header {
        name: case.name(),
        model: case.model(),
        version: env!("CARGO_PKG_VERSION"),
        seed: report.seed,
        wall_seconds: report.wall_seconds,
        steps: report.steps,
    })?;
    s.extend(report.results.clone());
    Ok(s)
}
