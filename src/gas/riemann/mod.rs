//! Approximate Riemann solvers: the numerical flux at one face from its left and right states.

pub mod hll;
pub mod hllc;

use super::law::{Conserved, Euler, Primitive};

pub use hll::{Hll, hll};
pub use hllc::Hllc;

/// A numerical flux for the Euler equations, chosen at compile time so the face loop inlines it.
pub trait RiemannSolver<const D: usize>: Copy + Send + Sync {
    /// Flux along `axis` through a face with states `wl` (left) and `wr` (right).
    fn flux(law: &Euler, wl: &Primitive<D>, wr: &Primitive<D>, axis: usize) -> Conserved<D>;
}
