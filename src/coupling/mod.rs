//! CMP-PIC coupling kernels (SPEC §3.3): cloud-in-cell weights, drag laws, the pressure gradient.
//!
//! Pure functions of a [`Grid`](crate::gas::Grid) and small values; the coupled stepper
//! drives them. Nothing here imports the DEM or the gas solver's state.

pub mod cic;
pub mod drag;
pub mod gradient;

pub use cic::{Stencil, smooth};
pub use drag::{DiFeliceErgun, DragInput, DragKind, DragLaw, Gidaspow, Stokes};
pub use gradient::central_gradient;
