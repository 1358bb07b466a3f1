//! Structured Cartesian grid in `D` dimensions with ghost layers: extents, strides, cell centres.

/// Ghost layers on each side of every axis (WENO5 needs three).
pub const GHOST: usize = 3;

/// A uniform Cartesian grid of `D` dimensions, stored x-fastest with [`GHOST`] ghost layers.
///
/// Conventions (docs/conventions.md): cell `i` along axis `k` spans
/// `[lower[k] + i dx[k], lower[k] + (i+1) dx[k]]`; face `i+½` lies between cells `i` and `i+1`;
/// padded index `i + GHOST` stores interior cell `i`; axis 0 is x, 1 is y, 2 is z.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid<const D: usize> {
    /// Interior cells along each axis.
    pub cells: [usize; D],
    /// Lower corner of the domain (m).
    pub lower: [f64; D],
    /// Upper corner of the domain (m).
    pub upper: [f64; D],
    /// Cell widths (m).
    pub dx: [f64; D],
    /// Padded extents (`cells + 2 GHOST`).
    pub padded: [usize; D],
    /// Strides of the padded storage per axis (x fastest).
    pub stride: [usize; D],
}

impl<const D: usize> Grid<D> {
    /// A grid of `cells` cells over the box `[lower, upper]`.
    pub fn new(cells: [usize; D], lower: [f64; D], upper: [f64; D]) -> Self {
        let dx = std::array::from_fn(|k| (upper[k] - lower[k]) / cells[k] as f64);
        let padded = std::array::from_fn(|k| cells[k] + 2 * GHOST);
        let mut stride = [1; D];
        for k in 1..D {
            stride[k] = stride[k - 1] * padded[k - 1];
        }
        Self {
            cells,
            lower,
            upper,
            dx,
            padded,
            stride,
        }
    }

    /// Number of interior cells.
    pub fn interior_len(&self) -> usize {
        self.cells.iter().product()
    }

    /// Number of stored cells, ghosts included.
    pub fn padded_len(&self) -> usize {
        self.padded.iter().product()
    }

    /// Cell volume (m^D).
    pub fn cell_volume(&self) -> f64 {
        self.dx.iter().product()
    }

    /// Storage index of the interior cell with multi-index `idx` (ghosts at negative indices).
    pub fn index(&self, idx: [isize; D]) -> usize {
        idx.iter()
            .zip(&self.stride)
            .map(|(&i, &s)| (i + GHOST as isize) * s as isize)
            .sum::<isize>() as usize
    }

    /// Centre of interior cell `i` along axis `k` (m).
    pub fn centre(&self, k: usize, i: usize) -> f64 {
        self.lower[k] + (i as f64 + 0.5) * self.dx[k]
    }

    /// Storage indices of the first cell of every interior x-row, in storage order.
    ///
    /// A row is the `cells[0]` interior cells at fixed indices on axes 1..D.
    pub fn row_starts(&self) -> impl Iterator<Item = usize> + '_ {
        let rows: usize = self.cells[1..].iter().product();
        (0..rows).map(move |r| self.row_start(r))
    }

    /// Storage index of the first cell of interior row number `r` (rows ordered y fastest).
    pub fn row_start(&self, mut r: usize) -> usize {
        let mut idx = [0isize; D];
        for (k, slot) in idx.iter_mut().enumerate().skip(1) {
            *slot = (r % self.cells[k]) as isize;
            r /= self.cells[k];
        }
        self.index(idx)
    }

    /// Interior multi-index of the row number `r` (x index 0).
    pub fn row_multi_index(&self, mut r: usize) -> [usize; D] {
        let mut idx = [0usize; D];
        for (k, slot) in idx.iter_mut().enumerate().skip(1) {
            *slot = r % self.cells[k];
            r /= self.cells[k];
        }
        idx
    }

    /// Storage indices of all interior cells, in storage order.
    pub fn interior_indices(&self) -> impl Iterator<Item = usize> + '_ {
        self.row_starts()
            .flat_map(move |start| start..start + self.cells[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strides_and_indices_agree() {
        let g = Grid::new([4, 5, 6], [0.0; 3], [1.0, 2.0, 3.0]);
        assert_eq!(g.padded, [10, 11, 12]);
        assert_eq!(g.stride, [1, 10, 110]);
        assert_eq!(g.index([0, 0, 0]), 3 + 30 + 330);
        assert_eq!(g.interior_indices().count(), 120);
        assert_eq!(g.row_start(1), g.index([0, 1, 0]));
        assert_eq!(g.row_start(5), g.index([0, 0, 1]));
        assert!((g.cell_volume() - 0.25 * 0.4 * 0.5).abs() < 1e-15);
    }
}
