//! shockbed: shock waves driving gas through granular media.
//!
//! Three layers, each usable on its own (see `docs/architecture.md`):
//! [`theory`] (closed forms, docs/physics.md §1), [`infiltration`] (the single-phase model,
//! §2), and the CMP-PIC layers ([`gas`] §3.1, [`parcels`] §3.2, [`coupling`] §3.3-3.5): the
//! solvers, which hold physics and numerics only. [`case`] reads and validates case files,
//! [`drivers`] run them (one time loop for every model), [`output`] writes what they
//! produce, [`error`] maps every failure to a message and an exit code.

#![warn(missing_docs)]

pub mod case;
pub mod coupling;
pub mod drivers;
pub mod error;
pub mod gas;
pub mod infiltration;
pub mod numerics;
pub mod output;
pub mod parcels;
pub mod theory;

pub use error::{Error, Result};
