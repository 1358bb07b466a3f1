//! The output folder of a run, claimed before anything is written: a run never mixes its
//! files with another run's. A folder that holds a run's `summary.json`, `case.toml` or an
//! ensemble's manifest is refused unless the run continues there (`--restart` in place)
//! or is told to replace it (`--overwrite`), which first removes every file a run writes.

use std::path::Path;

use crate::case::CaseError;
use crate::error::{Error, Result};

use super::ensemble::MANIFEST;

/// The files whose presence marks a folder as a run's (or an ensemble's).
pub const MARKERS: &[&str] = &["summary.json", "case.toml", MANIFEST];

/// The files a run of any model (or an ensemble) writes at the top of its folder.
pub const RUN_FILES: &[&str] = &[
    "summary.json",
    "case.toml",
    MANIFEST,
    "members.csv",
    "profiles.csv",
    "history.csv",
    "parcels.csv",
    "checkpoint.bin",
    "sweep.csv",
];

/// The folders a run writes inside its own (their contents are all its).
pub const RUN_FOLDERS: &[&str] = &["vtk", "plots"];

/// Prefix of an ensemble member's folder (`seed-<S>`).
const MEMBER_PREFIX: &str = "seed-";

/// What a run may do with a folder that already holds a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Claim {
    /// Refuse it (the default).
    Fresh,
    /// Remove the run's files first (`--overwrite`).
    Overwrite,
    /// Continue the run that is there (`--restart DIR` in place).
    Continue,
}

/// The marker files `dir` holds, in [`MARKERS`] order.
pub fn markers(dir: &Path) -> Vec<&'static str> {
    MARKERS
        .iter()
        .copied()
        .filter(|m| dir.join(m).is_file())
        .collect()
}

/// Makes `dir` ready for a run: refused (exit code 2) where it holds another run and
/// `claim` is [`Claim::Fresh`]; emptied of every run file with [`Claim::Overwrite`].
pub fn claim(dir: &Path, claim: Claim) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::OutputFolder {
            path: dir.to_path_buf(),
            source: std::io::Error::new(
                std::io::ErrorKind::AlreadyExists,
                "a file of that name is there",
            ),
        });
    }
    let found = markers(dir);
    match claim {
        Claim::Continue => Ok(()),
        Claim::Fresh => refuse_other_run(
            dir,
            &found,
            "run with --overwrite to replace them (its outputs are removed first), or choose a \
             new folder with --out",
        ),
        Claim::Overwrite => remove_run(dir),
    }
}

/// Refuses (exit code 2) a folder that holds the markers `found` of another run, saying
/// how to proceed; Ok when `found` is empty.
pub fn refuse_other_run(dir: &Path, found: &[&str], how: &str) -> Result<()> {
    if found.is_empty() {
        return Ok(());
    }
    Err(CaseError::Argument(format!(
        "--out {}: the folder holds another run's results ({}); {how}",
        dir.display(),
        found.join(", ")
    ))
    .into())
}

/// Removes every file and folder a run writes from `dir` (others are left alone).
pub fn remove_run(dir: &Path) -> Result<()> {
    if !dir.is_dir() {
        return Ok(());
    }
    for file in RUN_FILES {
        let path = dir.join(file);
        if path.is_file() {
            std::fs::remove_file(&path).map_err(|e| Error::io(&path, e))?;
        }
    }
    for folder in RUN_FOLDERS {
        let path = dir.join(folder);
        if path.is_dir() {
            std::fs::remove_dir_all(&path).map_err(|e| Error::io(&path, e))?;
        }
    }
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    for entry in entries {
        let path = entry.map_err(|e| Error::io(dir, e))?.path();
        let member = path
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.starts_with(MEMBER_PREFIX));
        if member && path.is_dir() && !markers(&path).is_empty() {
            remove_run(&path)?;
            // the member's folder is left only if it held files of its own
            let _ = std::fs::remove_dir(&path);
        }
    }
    Ok(())
}
