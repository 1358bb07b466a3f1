//! Output files: CSV tables, the JSON summary, PNG figures, ParaView series, checkpoints,
//! progress.
//!
//! Outputs read solver state and are never read by it: the solver folders import nothing
//! from here. A model's driver writes through these helpers.

pub mod checkpoint;
pub mod csv;
pub mod parcels;
pub mod plot;
pub mod progress;
pub mod pvd;
pub mod vti;
pub mod vtu;

use std::path::Path;

use crate::error::{Error, Result};

/// Creates a directory and its parents.
pub fn create_dir(path: &Path) -> Result<()> {
    std::fs::create_dir_all(path).map_err(|e| Error::io(path, e))
}

/// Creates a run's output folder and its parents; a folder that cannot be made is a
/// failed run (exit code 1) that says so.
pub fn create_output_dir(path: &Path) -> Result<()> {
    std::fs::create_dir_all(path).map_err(|source| Error::OutputFolder {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes a file whole.
pub fn write_file(path: &Path, contents: &str) -> Result<()> {
    std::fs::write(path, contents).map_err(|e| Error::io(path, e))
}

/// Writes a file whole through a temporary file in the same folder (named after this
/// process, so several processes may write the same file at once), synced and then renamed
/// over the old one: a reader or a crash sees either the old file or the new one.
pub fn write_file_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    use std::io::Write;
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".tmp-{}", std::process::id()));
    let tmp = Path::new(&tmp);
    let mut file = std::fs::File::create(tmp).map_err(|e| Error::io(tmp, e))?;
    file.write_all(contents)
        .and_then(|_| file.sync_all())
        .map_err(|e| Error::io(tmp, e))?;
    drop(file);
    std::fs::rename(tmp, path).map_err(|e| Error::io(path, e))
}

/// Writes a JSON value, pretty-printed, refusing non-finite numbers (JSON has none).
pub fn write_json(path: &Path, value: &serde_json::Value) -> Result<()> {
    let text = serde_json::to_string_pretty(value).map_err(|e| Error::Output(e.to_string()))?;
    write_file(path, &(text + "\n"))
}
