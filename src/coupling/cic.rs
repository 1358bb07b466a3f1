//! Cloud-in-cell (linear, bilinear, trilinear) weights between points and interior cells, and
//! the conservative 1-2-1 smoothing pass (docs/physics.md §3.3).

use crate::gas::grid::{GHOST, Grid};

/// The cells (storage indices of a `Grid<D>`) and cloud-in-cell weights of one point; Σ w = 1.
///
/// Every cell is an interior cell: the weights never reach the ghost layers. Storage indices
/// are `u32`, so a grid may hold at most `u32::MAX` stored cells ([`Stencil::new`] asserts it).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Stencil {
    /// Storage indices of the `len` cells.
    pub cells: [u32; 8],
    /// Weight of each cell, in [0, 1]; the first `len` sum to 1.
    pub weights: [f64; 8],
    /// Number of cells in use, 2^D (some may carry zero weight).
    pub len: u8,
}

/// The two interior cells along one axis and the weight of the upper one.
///
/// `s` is the point's fractional cell coordinate (cell centres at whole numbers). On a
/// periodic axis both cells wrap into [0, n); otherwise `s` is clamped to [0, n − 1], so a
/// point within half a cell of an end (or beyond it) puts all its weight into the edge cell.
fn axis_pair(s: f64, n: usize, periodic: bool) -> ([usize; 2], f64) {
    if periodic {
        let lower = s.floor();
        let fraction = s - lower;
        let low = (lower as isize).rem_euclid(n as isize) as usize;
        ([low, (low + 1) % n], fraction)
    } else {
        let last = (n - 1) as f64;
        let s = s.clamp(0.0, last);
        // The pair's lower cell stops at n − 2 so that the upper one stays inside (n ≥ 2);
        // a single cell takes everything.
        let low = s.floor().min((n.max(2) - 2) as f64);
        let fraction = s - low;
        let low = low as usize;
        ([low, (low + 1).min(n - 1)], fraction)
    }
}

impl Stencil {
    /// Bilinear (2D) / trilinear (3D) / linear (1D) weights of point `x` on `grid`.
    ///
    /// Along axis k the fractional cell coordinate is s = (x_k − lower_k)/Δx_k − ½; the point
    /// weighs 1 − f on cell ⌊s⌋ and f on ⌊s⌋ + 1, f = s − ⌊s⌋ (wrapped on periodic axes,
    /// clamped to the edge cell on the others, see [`Stencil`]). The weights of the cells are
    /// the products of the per-axis weights.
    pub fn new<const D: usize>(grid: &Grid<D>, periodic: [bool; D], x: [f64; D]) -> Self {
        const { assert!(D >= 1 && D <= 3, "cloud-in-cell stencils are 1D, 2D or 3D") };
        assert!(
            grid.padded_len() <= u32::MAX as usize,
            "the grid's storage indices must fit u32"
        );
        let pairs: [([usize; 2], f64); D] = std::array::from_fn(|k| {
            let s = (x[k] - grid.lower[k]) / grid.dx[k] - 0.5;
            axis_pair(s, grid.cells[k], periodic[k])
        });
        let len = 1usize << D;
        let mut stencil = Self {
            len: len as u8,
            ..Self::default()
        };
        for corner in 0..len {
            let mut cell = 0;
            let mut weight = 1.0;
            for (k, (cells, fraction)) in pairs.iter().enumerate() {
                let upper = (corner >> k) & 1 == 1;
                cell += (cells[usize::from(upper)] + GHOST) * grid.stride[k];
                weight *= if upper { *fraction } else { 1.0 - fraction };
            }
            stencil.cells[corner] = cell as u32;
            stencil.weights[corner] = weight;
        }
        stencil
    }

    /// The cells and weights in use.
    pub fn iter(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        let len = usize::from(self.len);
        self.cells[..len]
            .iter()
            .zip(&self.weights[..len])
            .map(|(&c, &w)| (c as usize, w))
    }

    /// Σ_c w_c `field[c]`.
    pub fn interpolate(&self, field: &[f64]) -> f64 {
        self.iter().map(|(c, w)| w * field[c]).sum()
    }

    /// `field[c] += w_c · amount` for each cell of the stencil.
    pub fn deposit(&self, field: &mut [f64], amount: f64) {
        for (c, w) in self.iter() {
            field[c] += w * amount;
        }
    }
}

/// Calls `visit(storage index, interior multi-index)` for every interior cell, in storage order.
pub(crate) fn for_each_interior<const D: usize>(
    grid: &Grid<D>,
    mut visit: impl FnMut(usize, [usize; D]),
) {
    for (r, start) in grid.row_starts().enumerate() {
        let mut idx = grid.row_multi_index(r);
        for i in 0..grid.cells[0] {
            idx[0] = i;
            visit(start + i, idx);
        }
    }
}

/// Storage indices of the neighbours of interior cell `c` (axis-k index `i`) along axis `k`,
/// interior cells only: wrapped on a periodic axis, the cell itself (reflection) at the ends
/// of a non-periodic one.
fn axis_neighbours<const D: usize>(
    grid: &Grid<D>,
    periodic: bool,
    k: usize,
    c: usize,
    i: usize,
) -> [usize; 2] {
    let n = grid.cells[k];
    let s = grid.stride[k];
    let below = if i > 0 {
        c - s
    } else if periodic {
        c + (n - 1) * s
    } else {
        c
    };
    [below, cell_above(grid, periodic, k, c, i).unwrap_or(c)]
}

/// The interior cell above interior cell `c` (axis-k index `i`) along axis `k`, across the
/// face they share: the next one, the wrapped one on a periodic axis, none at the upper end
/// of a non-periodic one.
pub(crate) fn cell_above<const D: usize>(
    grid: &Grid<D>,
    periodic: bool,
    k: usize,
    c: usize,
    i: usize,
) -> Option<usize> {
    let (n, s) = (grid.cells[k], grid.stride[k]);
    if i + 1 < n {
        Some(c + s)
    } else if periodic {
        Some(c - (n - 1) * s)
    } else {
        None
    }
}

/// One 1-2-1 filter pass along every axis over the interior: f_i ← (f_{i−1} + 2 f_i + f_{i+1})/4
/// (docs/physics.md §3.3, optional smoothing of the deposited fields).
///
/// Periodic axes wrap; at the ends of a non-periodic axis the missing neighbour is the cell
/// itself (reflection), so Σ_c f_c V_c is unchanged to round-off and nothing leaks. `field` is a
/// stored-cell array of `grid.padded_len()` whose ghosts are neither read nor written;
/// `scratch` is resized to that length.
pub fn smooth<const D: usize>(
    grid: &Grid<D>,
    periodic: [bool; D],
    field: &mut [f64],
    scratch: &mut Vec<f64>,
) {
    scratch.resize(grid.padded_len(), 0.0);
    for k in 0..D {
        scratch.copy_from_slice(field);
        for_each_interior(grid, |c, idx| {
            let [below, above] = axis_neighbours(grid, periodic[k], k, c, idx[k]);
            field[c] = 0.25 * (scratch[below] + 2.0 * scratch[c] + scratch[above]);
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_pair_wraps_and_clamps() {
        // Periodic: s = −0.3 lies between the last cell and cell 0.
        let ([low, high], f) = axis_pair(-0.3, 4, true);
        assert_eq!((low, high), (3, 0));
        assert!((f - 0.7).abs() < 1e-15);
        // Non-periodic: beyond the upper end all weight goes to the edge cell.
        let ([low, high], f) = axis_pair(7.2, 4, false);
        assert_eq!((low, high), (2, 3));
        assert_eq!(f, 1.0);
        let ([low, high], f) = axis_pair(-2.0, 4, false);
        assert_eq!((low, high, f), (0, 1, 0.0));
        // A single cell takes everything.
        assert_eq!(axis_pair(0.4, 1, false), ([0, 0], 0.0));
    }
}
