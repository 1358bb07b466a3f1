//! CMP-PIC (docs/physics.md §3.3-3.5): the coupling kernels (cloud-in-cell weights, drag laws, the
//! pressure gradient and its conservative face form), the coupled stepper that drives the gas solver and the DEM, the
//! shock-tube set-up, its diagnostics and the `model = "cmp-pic"` driver.
//!
//! The one place where [`crate::gas`] and [`crate::parcels`] meet: neither imports the
//! other. The kernels are pure functions of a [`Grid`](crate::gas::Grid) and small values.

pub mod added_mass;
pub mod cic;
pub mod compressible_drag;
pub mod diagnostics;
pub mod drag;
pub mod erf_fit;
pub mod gradient;
pub mod pressure;
pub mod stepper;

pub use cic::{Stencil, smooth};
pub use compressible_drag::ParmarTenneti;
pub use drag::{DiFeliceErgun, DragInput, DragKind, DragLaw, Gidaspow, Stokes};
pub use gradient::central_gradient;
pub use stepper::{
    CoupledSimulation, CouplingOptions, EnergyNozzling, MomentumAccount, MomentumBudget,
    PorosityMap, StepError,
};
