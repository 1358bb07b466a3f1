//! The library's one error type and how each kind maps to an exit code.

use std::path::PathBuf;

use crate::case::{CaseError, Invalid};
use crate::coupling::StepError;
use crate::gas::NonPhysical;
use crate::infiltration;
use crate::parcels::Instability;

/// Everything that can stop a run or a command.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: a case file, a key, a value, a command-line argument (exit code 2).
    #[error(transparent)]
    Case(#[from] CaseError),
    /// A file could not be read or written (exit code 1).
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder concerned.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// The output folder could not be created (exit code 1).
    #[error("{}: cannot create the output folder: {source}; choose another with --out", path.display())]
    OutputFolder {
        /// The folder.
        path: PathBuf,
        /// Why it could not be created.
        source: std::io::Error,
    },
    /// The solution went non-physical: where and when (exit code 1).
    #[error("run went unstable at t = {t:.6e} s, {location}: {detail}")]
    Unstable {
        /// Simulated time t at which it failed (s).
        t: f64,
        /// Where, in words: cell, node, position or solve.
        location: String,
        /// What: the offending state or reason, in words.
        detail: String,
    },
    /// Writing an output (plot, CSV, JSON) failed for a reason other than I/O (exit code 1).
    #[error("output: {0}")]
    Output(String),
    /// A restart that cannot be: no checkpoint there, or one written for another case
    /// (bad input, exit code 2).
    #[error("{0}")]
    Restart(String),
    /// A checkpoint file exists but cannot be used: corrupt, truncated, or of another
    /// version (exit code 1).
    #[error("{}: not a usable checkpoint: {message}", path.display())]
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// Why it cannot be used.
        message: String,
    },
    /// The run was stopped by Ctrl-C after writing its outputs, and a checkpoint where
    /// the model keeps one (exit code 130).
    #[error("interrupted at t = {t:.6e} s; outputs written to {}{}", dir.display(), resume(checkpoint, dir))]
    Interrupted {
        /// Simulated time t at the stop (s).
        t: f64,
        /// The checkpoint written at the stop, where the model keeps one.
        checkpoint: Option<PathBuf>,
        /// The output folder.
        dir: PathBuf,
    },
    /// An ensemble was stopped by Ctrl-C: its finished members are kept and its
    /// interrupted ones checkpointed (exit code 130).
    #[error(
        "interrupted; finished members kept in {dir}, interrupted ones checkpointed; \
         continue with `shockbed run --restart {dir}`",
        dir = dir.display()
    )]
    EnsembleInterrupted {
        /// The ensemble's folder.
        dir: PathBuf,
    },
    /// A campaign (`shockbed sweep --model cmp-pic`) was stopped by Ctrl-C: its finished
    /// members are kept and its interrupted ones checkpointed (exit code 130).
    #[error(
        "interrupted; finished members kept in {dir}, interrupted ones checkpointed; \
         continue with `shockbed sweep --restart {dir}` (or the same command again)",
        dir = dir.display()
    )]
    CampaignInterrupted {
        /// The campaign's folder.
        dir: PathBuf,
    },
}

fn resume(checkpoint: &Option<PathBuf>, dir: &std::path::Path) -> String {
    checkpoint.as_ref().map_or(String::new(), |c| {
        format!(
            "; checkpoint written to {}; continue with `shockbed run --restart {}` (in place) or \
             `shockbed run --restart {} --out NEW_DIR`",
            c.display(),
            dir.display(),
            dir.display()
        )
    })
}

/// A non-physical gas state: where and when.
impl From<NonPhysical> for Error {
    fn from(e: NonPhysical) -> Self {
        Error::Unstable {
            t: e.t,
            location: format!("cell {:?} (x = {:?} m)", e.cell, e.position),
            detail: format!(
                "rho = {:e} kg/m3, u = {:?} m/s, p = {:e} Pa",
                e.rho, e.u, e.p
            ),
        }
    }
}

/// An unstable DEM step: where and when.
impl From<Instability> for Error {
    fn from(instability: Instability) -> Self {
        let location = instability
            .location
            .iter()
            .map(|x| format!("{x:.6e}"))
            .collect::<Vec<_>>()
            .join(", ");
        let hint = if instability.overlap {
            ": numerics.dt_fraction too large or parcels driven too hard"
        } else {
            ""
        };
        Error::Unstable {
            t: instability.time,
            location: format!("near x = ({location}) m"),
            detail: format!("{}{hint}", instability.detail),
        }
    }
}

/// A failed coupled step: the gas's or the parcels' error.
impl From<StepError> for Error {
    fn from(e: StepError) -> Self {
        match e {
            StepError::Gas(g) => g.into(),
            StepError::Parcels(p) => p.into(),
        }
    }
}

/// A failed infiltration step. A fixed explicit Δt above the stability limit is bad
/// input (it names `numerics.dt` and what to do); the rest are unstable runs.
impl From<infiltration::Failure> for Error {
    fn from(f: infiltration::Failure) -> Self {
        match f {
            infiltration::Failure::StabilityLimit {
                t,
                x,
                number,
                dt,
                dt_limit,
            } => Error::Case(CaseError::Limit {
                invalid: Invalid::new(
                    "numerics.dt",
                    crate::case::num(dt),
                    format!(
                        "the explicit scheme is unstable here (stability number r = {number:.3} > 1 at t = {t:.4e} s, x = {x:.4} m); \
                         the limit is numerics.dt <= {dt_limit:.3e} s. Use a smaller numerics.dt, numerics.adaptive = true, \
                         or numerics.scheme = \"implicit\""
                    ),
                ),
            }),
            infiltration::Failure::Newton {
                t,
                iterations,
                update,
            } => Error::Unstable {
                t,
                location: "implicit solve".into(),
                detail: format!(
                    "Newton did not converge in {iterations} iterations (last update {update:.3e} of P_r); reduce numerics.dt"
                ),
            },
            infiltration::Failure::NonPhysical {
                t,
                node,
                x,
                pressure,
            } => Error::Unstable {
                t,
                location: format!("node {node} (x = {x:.4} m)"),
                detail: format!("pressure P = {pressure}"),
            },
        }
    }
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
            Error::Case(_) | Error::Restart(_) => 2,
            Error::Interrupted { .. }
            | Error::EnsembleInterrupted { .. }
            | Error::CampaignInterrupted { .. } => 130,
            _ => 1,
        }
    }
}
