//! The porosity field ε with the shared face values that make the scheme well balanced (docs/physics.md §3.1).

use super::boundary::Boundaries;
use super::grid::Grid;

/// Cell porosities (ghosts included) and the per-axis nozzling gradients built from face values.
#[derive(Debug, Clone, PartialEq)]
pub struct Porosity<const D: usize> {
    /// ε per stored cell, in (0, 1].
    pub eps: Vec<f64>,
    /// `(ε_{i+½} − ε_{i−½}) / Δx_k` per axis and stored cell (zero in ghosts).
    pub gradient: [Vec<f64>; D],
}

/// The one face value shared by both sides of face `c+½` along the axis of stride `s`.
#[inline(always)]
pub fn face(eps: &[f64], c: usize, s: usize) -> f64 {
    0.5 * (eps[c] + eps[c + s])
}

impl<const D: usize> Porosity<D> {
    /// Porosity `eps_of(centre)` at every interior cell centre; ghosts follow the boundaries.
    pub fn new(
        grid: &Grid<D>,
        boundaries: &Boundaries<D>,
        eps_of: impl Fn([f64; D]) -> f64,
    ) -> Self {
        let mut eps = vec![1.0; grid.padded_len()];
        for (r, start) in grid.row_starts().enumerate() {
            let idx = grid.row_multi_index(r);
            for i in 0..grid.cells[0] {
                let x = std::array::from_fn(|k| grid.centre(k, if k == 0 { i } else { idx[k] }));
                eps[start + i] = eps_of(x);
            }
        }
        Self::from_cells(grid, boundaries, eps)
    }

    /// Porosity from a stored-cell array whose interior is set; fills ghosts and gradients.
    pub fn from_cells(grid: &Grid<D>, boundaries: &Boundaries<D>, mut eps: Vec<f64>) -> Self {
        boundaries.fill_scalar(grid, &mut eps);
        let mut gradient: [Vec<f64>; D] = std::array::from_fn(|_| vec![0.0; eps.len()]);
        for (k, g) in gradient.iter_mut().enumerate() {
            let s = grid.stride[k];
            let inv = 1.0 / grid.dx[k];
            for c in grid.interior_indices() {
                g[c] = (face(&eps, c, s) - face(&eps, c - s, s)) * inv;
            }
        }
        Self { eps, gradient }
    }

    /// Whether ε = 1 in every interior cell (pure gas).
    pub fn is_pure_gas(&self, grid: &Grid<D>) -> bool {
        grid.interior_indices().all(|c| self.eps[c] == 1.0)
    }
}
