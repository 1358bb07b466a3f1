//! Structure-of-arrays cell fields: conserved (ερ, ερu, ερE) and primitive (ρ, u, p) per cell,
//! and the solver state a checkpoint keeps.

use serde::{Deserialize, Serialize};
use serde_with::{As, Same};

use super::Outflow;

/// The conserved variables of every stored cell, one contiguous array per component.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fields<const D: usize> {
    /// ερ (kg/m³ of mixture volume).
    pub mass: Vec<f64>,
    /// ερu per axis.
    #[serde(with = "As::<[Same; D]>")]
    pub momentum: [Vec<f64>; D],
    /// ερE.
    pub energy: Vec<f64>,
}

impl<const D: usize> Fields<D> {
    /// All components zero, `len` cells.
    pub fn zeros(len: usize) -> Self {
        Self {
            mass: vec![0.0; len],
            momentum: std::array::from_fn(|_| vec![0.0; len]),
            energy: vec![0.0; len],
        }
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.mass.len()
    }

    /// Whether there are no cells.
    pub fn is_empty(&self) -> bool {
        self.mass.is_empty()
    }

    /// The components in the order mass, momentum 0..D, energy.
    pub fn components(&self) -> impl Iterator<Item = &Vec<f64>> {
        std::iter::once(&self.mass)
            .chain(self.momentum.iter())
            .chain(std::iter::once(&self.energy))
    }

    /// The components, mutably, in the order of [`Fields::components`].
    pub fn components_mut(&mut self) -> impl Iterator<Item = &mut Vec<f64>> {
        std::iter::once(&mut self.mass)
            .chain(self.momentum.iter_mut())
            .chain(std::iter::once(&mut self.energy))
    }
}

/// What a checkpoint keeps of a [`Solver`](super::Solver) ([`Solver::save`](super::Solver::save),
/// [`Solver::restore`](super::Solver::restore)): everything else is set up from the case
/// (grid, gas, numerics, boundaries) or recomputed (primitives, porosity).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolverState<const D: usize> {
    /// Time (s).
    pub t: f64,
    /// Steps taken.
    pub steps: u64,
    /// Mass and energy that have left through the boundaries since the start.
    pub outflow: Outflow,
    /// The conserved variables of every stored cell, ghosts included.
    pub conserved: Fields<D>,
}

/// The pure-gas primitive variables of every stored cell (ghosts filled by the boundaries).
#[derive(Debug, Clone, PartialEq)]
pub struct PrimitiveFields<const D: usize> {
    /// Density ρ (kg/m³).
    pub rho: Vec<f64>,
    /// Velocity per axis (m/s).
    pub u: [Vec<f64>; D],
    /// Pressure p (Pa).
    pub p: Vec<f64>,
}

impl<const D: usize> PrimitiveFields<D> {
    /// All zero, `len` cells.
    pub fn zeros(len: usize) -> Self {
        Self {
            rho: vec![0.0; len],
            u: std::array::from_fn(|_| vec![0.0; len]),
            p: vec![0.0; len],
        }
    }
}
