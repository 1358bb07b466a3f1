//! The library's one error type and how each kind maps to an exit code.

use std::path::PathBuf;

use crate::case::CaseError;

/// Everything that can stop a run or a command.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: a case file, a key, a value, a command-line argument (exit code 2).
    #[error(transparent)]
    Case(#[from] CaseError),
    /// A file could not be read or written (exit code 1).
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The solution went non-physical: where and when (exit code 1).
    #[error("run went unstable at t = {t:.6e} s, {location}: {detail}")]
    Unstable {
        t: f64,
        location: String,
        detail: String,
    },
    /// Writing an output (plot, CSV, JSON) failed for a reason other than I/O (exit code 1).
    #[error("output: {0}")]
    Output(String),
    /// A checkpoint file exists but cannot be used: corrupt, truncated, or of another
    /// version (exit code 1).
    #[error("{}: not a usable checkpoint: {message}", path.display())]
    Checkpoint { path: PathBuf, message: String },
    /// The run was stopped by Ctrl-C after writing a checkpoint (exit code 130).
    #[error(
        "interrupted at t = {t:.6e} s; checkpoint written to {}; continue with \
         `shockbed run --restart {} --out NEW_DIR`",
        checkpoint.display(),
        dir.display()
    )]
    Interrupted {
        t: f64,
        checkpoint: PathBuf,
        dir: PathBuf,
    },
}

/// `Result` with the library's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Wraps an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// The process exit code: 2 for bad input, 130 for an interrupted run (128 + SIGINT),
    /// 1 for a failed run.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Case(_) => 2,
            Error::Interrupted { .. } => 130,
            _ => 1,
        }
    }
}
