//! `shockbed resummarize DIR`: the steady-window results in `summary.json` of finished
//! cmp-pic runs recomputed from their final checkpoints, after a change to the
//! diagnostics (docs/physics.md §3.5), without running anything again. DIR holds one run,
//! an ensemble or a campaign; every run folder below it with a checkpoint is rewritten.
//! Only the steady-window keys change: what the run was, its budgets and its timings stay.

use std::path::{Path, PathBuf};

use serde_json::{Map, Value};

use crate::case::{self, Case, CaseError, Source};
use crate::error::{Error, Result};
use crate::output;

use super::cmp_pic;
use super::cmp_pic::checkpoint;

/// What `resummarize` did.
#[derive(Debug, Default)]
pub struct Outcome {
    /// The run folders whose `summary.json` was rewritten.
    pub rewritten: Vec<PathBuf>,
    /// Finished cmp-pic runs without a `checkpoint.bin` and their `case.toml` (e.g.
    /// restored from a campaign's `members.csv`): kept as they were.
    pub without_checkpoint: Vec<PathBuf>,
}

/// Rewrites the steady-window results of every finished cmp-pic run in or below `dir`.
pub fn resummarize(dir: &Path) -> Result<Outcome> {
    if !dir.is_dir() {
        return Err(
            CaseError::Argument(format!("resummarize {}: no such folder", dir.display())).into(),
        );
    }
    let mut runs = Vec::new();
    run_folders(dir, &mut runs)?;
    let mut outcome = Outcome::default();
    for (run, summary) in runs {
        if !run.join(checkpoint::FILE).is_file() || !run.join("case.toml").is_file() {
            outcome.without_checkpoint.push(run);
            continue;
        }
        rewrite(&run, summary)?;
        outcome.rewritten.push(run);
    }
    if outcome.rewritten.is_empty() && outcome.without_checkpoint.is_empty() {
        return Err(CaseError::Argument(format!(
            "resummarize {}: no finished cmp-pic run (a folder whose summary.json is of \
             model cmp-pic) in or below it",
            dir.display()
        ))
        .into());
    }
    Ok(outcome)
}

/// The finished cmp-pic run folders in or below `dir` (those with a `summary.json`), in path
/// order, each with its summary.
fn run_folders(dir: &Path, runs: &mut Vec<(PathBuf, Map<String, Value>)>) -> Result<()> {
    if dir.join("summary.json").is_file() {
        let summary = read_summary(dir)?;
        // a restored member's summary holds only its numbers, no model
        let model = summary.get("model").and_then(Value::as_str);
        if model.is_none_or(|m| m == "cmp-pic") {
            runs.push((dir.to_path_buf(), summary));
        }
        return Ok(());
    }
    let mut children: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    children.sort();
    for child in children {
        run_folders(&child, runs)?;
    }
    Ok(())
}

/// The `summary.json` in `dir` as a JSON object.
fn read_summary(dir: &Path) -> Result<Map<String, Value>> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    match serde_json::from_str(&text) {
        Ok(Value::Object(map)) => Ok(map),
        Ok(_) => Err(Error::Output(format!(
            "{}: not a JSON object",
            path.display()
        ))),
        Err(e) => Err(Error::Output(format!("{}: {e}", path.display()))),
    }
}

/// Recomputes the steady-window keys of `summary`, the run in `dir`'s, from its final
/// checkpoint, and writes it back.
fn rewrite(dir: &Path, mut summary: Map<String, Value>) -> Result<()> {
    let path = dir.join("case.toml");
    let case = match case::load(&Source::from_file(&path)?, &[])? {
        Case::CmpPic(case) => case,
        other => {
            return Err(CaseError::Argument(format!(
                "{}: model = \"{}\": only cmp-pic runs have a steady window to recompute",
                path.display(),
                other.model()
            ))
            .into());
        }
    };
    let (t_checkpoint, steady) = cmp_pic::steady_from_checkpoint(&case, dir)?;
    let t_final = summary.get("t_final").and_then(Value::as_f64);
    if t_final != Some(t_checkpoint) {
        return Err(Error::Checkpoint {
            path: dir.join(checkpoint::FILE),
            message: format!(
                "it holds t = {t_checkpoint}, the run ended at t_final = {}: not its final state",
                t_final.map_or("(none)".to_string(), |t| t.to_string())
            ),
        });
    }
    // the keys keep their places (serde_json's preserve_order)
    summary.extend(steady);
    output::write_json(&dir.join("summary.json"), &Value::Object(summary))
}
