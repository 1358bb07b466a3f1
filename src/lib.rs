//! shockbed: shock waves driving gas through granular media.
//!
//! Three layers, each usable on its own (see `docs/architecture.md`):
//! [`theory`] (closed forms, SPEC §1), [`infiltration`] (the single-phase model, SPEC §2),
//! and the CMP-PIC layers (gas, parcels, coupling). [`case`] reads and validates case files,
//! [`run`] runs them, [`output`] writes what they produce.

#![warn(missing_docs)]

pub mod case;
pub mod coupling;
pub mod drivers;
pub mod error;
pub mod gas;
pub mod infiltration;
pub mod output;
pub mod parcels;
pub mod theory;

pub use error::{Error, Result};
