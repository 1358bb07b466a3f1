//! The compressible volume-averaged gas solver (SPEC §3.1): WENO5 + HLL/HLLC + SSP-RK3 in 1D-3D.

pub mod boundary;
pub mod eos;
pub mod exact_riemann;
pub mod grid;
pub mod initial;
pub mod law;
pub mod porosity;
pub mod profile;
pub mod recon;
pub mod riemann;
pub mod rk;
pub mod run;
pub mod solver;
pub mod sources;
pub mod state;

pub use boundary::{Boundaries, Boundary, InflowState};
pub use eos::IdealGas;
pub use exact_riemann::ExactRiemann;
pub use grid::Grid;
pub use initial::{Initial, Slab, post_shock};
pub use law::{ConservationLaw, Conserved, Euler, Primitive};
pub use porosity::Porosity;
pub use profile::Profile;
pub use solver::MIN_CELLS;
pub use solver::{
    NonPhysical, Numerics, Outflow, ReconstructionKind, RiemannKind, Scales, Solver, Totals,
};
pub use sources::Sources;
pub use state::{Fields, PrimitiveFields};
