//! The compressible volume-averaged gas solver (docs/physics.md §3.1): WENO5 + HLL/HLLC + SSP-RK3 in 1D-3D.

pub mod boundary;
pub mod eos;
pub mod exact_riemann;
pub mod grid;
pub mod initial;
pub mod law;
pub mod numerics;
pub mod porosity;
pub mod profile;
pub mod recon;
pub mod reference;
pub mod riemann;
pub mod rk;
pub mod solver;
pub mod sources;
pub mod state;
mod sweep;

pub use boundary::{Boundaries, Boundary, InflowState};
pub use eos::IdealGas;
pub use exact_riemann::ExactRiemann;
pub use grid::Grid;
pub use initial::{Initial, Slab, post_shock};
pub use law::{ConservationLaw, Conserved, Euler, Primitive};
pub use numerics::{Numerics, ReconstructionKind, RiemannKind, Scales};
pub use porosity::Porosity;
pub use profile::Profile;
pub use reference::Reference;
pub use solver::{MIN_CELLS, MIN_CELLS_PERIODIC, NonPhysical, Outflow, Solver, Totals, min_cells};
pub use sources::Sources;
pub use state::{Fields, PrimitiveFields};
