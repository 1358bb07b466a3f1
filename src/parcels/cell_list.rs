//! O(N) neighbour search: a sorted cell list (counting sort by cell) and the Verlet
//! neighbour list built from it, rebuilt when parcels have moved half the skin.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::boundary::Domain;
use super::store::Parcels;

/// Parcels per task of the parallel loops: fixed, so the work split (and every result)
/// is the same whatever the thread count. Every loop over chunks writes per-parcel values
/// or takes a maximum (the sum of the speeds is only tested for being finite), so the size
/// only sets how evenly the threads share a bed whose compacted plug costs several times
/// its loose part per parcel: on the 3D quick case 128 was 10 % faster than 512 on 2
/// threads and 64 slower; the full-size 2D run did not change (docs/performance.md,
/// "Finer chunks").
pub const CHUNK: usize = 128;

/// A regular grid of cells over the domain, each at least `min_size` wide.
#[derive(Clone, Debug)]
pub struct CellGrid<const D: usize> {
    low: [f64; D],
    length: [f64; D],
    inverse_size: [f64; D],
    size: [f64; D],
    cells: [usize; D],
    periodic: [bool; D],
}

impl<const D: usize> CellGrid<D> {
    /// Grid over `domain` with cells no narrower than `min_size` (m) (at least one cell per
    /// axis), widened where needed so that there are at most `max_cells` (a sparse box
    /// must not cost memory in proportion to its volume).
    pub fn new(domain: &Domain<D>, min_size: f64, max_cells: usize) -> Self {
        let mut size = min_size;
        loop {
            let grid = Self::with_size(domain, size);
            if grid.len() <= max_cells.max(1) {
                return grid;
            }
            size *= 1.25;
        }
    }

    fn with_size(domain: &Domain<D>, min_size: f64) -> Self {
        let mut grid = Self {
            low: domain.low,
            length: [0.0; D],
            inverse_size: [0.0; D],
            size: [0.0; D],
            cells: [1; D],
            periodic: domain.periodic,
        };
        for k in 0..D {
            let length = domain.length(k);
            let n = ((length / min_size).floor() as usize).max(1);
            grid.length[k] = length;
            grid.cells[k] = n;
            grid.size[k] = length / n as f64;
            grid.inverse_size[k] = n as f64 / length;
        }
        grid
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.cells.iter().product()
    }

    /// True for a grid without cells (never: every axis has at least one).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Cell width along each axis (m).
    pub fn size(&self) -> [f64; D] {
        self.size
    }

    /// Integer cell coordinates of a position (clamped into the grid).
    #[inline]
    pub fn coordinates(&self, position: &[f64; D]) -> [usize; D] {
        let mut c = [0; D];
        for k in 0..D {
            let f = ((position[k] - self.low[k]) * self.inverse_size[k]).floor();
            c[k] = (f.max(0.0) as usize).min(self.cells[k] - 1);
        }
        c
    }

    /// Linear cell index (axis 0 fastest).
    #[inline]
    pub fn index(&self, coordinates: &[usize; D]) -> usize {
        let mut index = 0;
        for k in (0..D).rev() {
            index = index * self.cells[k] + coordinates[k];
        }
        index
    }

    /// Calls `f(cell, shift)` for every cell within `reach` cells of `centre` along each
    /// axis; `shift` is the periodic image offset (m) to add to that cell's positions.
    /// Each (cell, image) pair appears once, also when the grid has fewer than 2·reach + 1
    /// cells along a periodic axis.
    pub fn for_each_cell_within(
        &self,
        centre: &[usize; D],
        reach: usize,
        mut f: impl FnMut(usize, [f64; D]),
    ) {
        let reach = reach as isize;
        let span = 2 * reach + 1;
        let total = span.pow(D as u32);
        'cells: for combination in 0..total {
            let mut rest = combination;
            let mut coordinates = [0; D];
            let mut shift = [0.0; D];
            for k in 0..D {
                let offset = rest % span - reach;
                rest /= span;
                let n = self.cells[k] as isize;
                let c = centre[k] as isize + offset;
                if self.periodic[k] {
                    coordinates[k] = c.rem_euclid(n) as usize;
                    shift[k] = c.div_euclid(n) as f64 * self.length[k];
                } else if (0..n).contains(&c) {
                    coordinates[k] = c as usize;
                } else {
                    continue 'cells;
                }
            }
            f(self.index(&coordinates), shift);
        }
    }

    /// Integer cell coordinate of `x` along axis `k`, not clamped (negative or ≥ the cell
    /// count outside the grid).
    #[inline]
    pub fn cell_coordinate(&self, k: usize, x: f64) -> isize {
        ((x - self.low[k]) * self.inverse_size[k]).floor() as isize
    }

    /// Calls `f(cell, shift)` for every cell with integer coordinates in `lo..=hi` on each
    /// axis. Coordinates past the grid wrap on a periodic axis, `shift` being that image's
    /// offset (m) to add to the cell's positions, and are skipped on the others; each
    /// (cell, image) pair appears once.
    pub fn for_each_cell_in(
        &self,
        lo: [isize; D],
        hi: [isize; D],
        mut f: impl FnMut(usize, [f64; D]),
    ) {
        let mut lo = lo;
        let mut hi = hi;
        for k in 0..D {
            if !self.periodic[k] {
                lo[k] = lo[k].max(0);
                hi[k] = hi[k].min(self.cells[k] as isize - 1);
            }
            if hi[k] < lo[k] {
                return;
            }
        }
        let span: [usize; D] = std::array::from_fn(|k| (hi[k] - lo[k] + 1) as usize);
        let total: usize = span.iter().product();
        for combination in 0..total {
            let mut rest = combination;
            let mut coordinates = [0; D];
            let mut shift = [0.0; D];
            for k in 0..D {
                let c = lo[k] + (rest % span[k]) as isize;
                rest /= span[k];
                let n = self.cells[k] as isize;
                coordinates[k] = c.rem_euclid(n) as usize;
                shift[k] = c.div_euclid(n) as f64 * self.length[k];
            }
            f(self.index(&coordinates), shift);
        }
    }

    /// Counting sort of positions by cell: returns `start` (cell c holds sorted entries
    /// `start[c]..start[c+1]`) and `order` (sorted entry k is position `order[k]`).
    /// Stable: within a cell, parcels keep their storage order.
    pub fn sort(&self, positions: &[[f64; D]]) -> (Vec<u32>, Vec<u32>) {
        let cell: Vec<u32> = positions
            .iter()
            .map(|p| self.index(&self.coordinates(p)) as u32)
            .collect();
        let mut start = vec![0u32; self.len() + 1];
        for &c in &cell {
            start[c as usize + 1] += 1;
        }
        for c in 0..self.len() {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut order = vec![0u32; positions.len()];
        for (k, &c) in cell.iter().enumerate() {
            order[fill[c as usize] as usize] = k as u32;
            fill[c as usize] += 1;
        }
        (start, order)
    }
}

/// Full Verlet neighbour list (every pair stored at both parcels, so each parcel sums
/// its own force without write conflicts): parcel i's neighbours are
/// `index[start[i]..start[i+1]]`, all j with |x_i − x_j| < (d_i + d_j)/2 + skin at build.
/// A checkpoint stores it as it is: its pair order fixes the order of the force sums.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct NeighbourList {
    /// Extra reach beyond contact (m).
    pub skin: f64,
    /// Offsets into `index`, one more than parcels.
    pub start: Vec<u32>,
    /// Neighbour storage indices.
    pub index: Vec<u32>,
}

impl NeighbourList {
    /// Sorts the parcels by cell (better memory locality), then lists neighbours. Wraps
    /// positions into the box first. The parcels' storage order changes (ids do not): new
    /// index k holds old parcel `order[k]`, the order returned beside the list.
    pub fn build<const D: usize>(
        parcels: &mut Parcels<D>,
        domain: &Domain<D>,
        grid: &CellGrid<D>,
        skin: f64,
    ) -> (Self, Vec<u32>) {
        for p in parcels.position.iter_mut() {
            domain.wrap(p);
        }
        let (start, order) = grid.sort(&parcels.position);
        parcels.permute(&order);
        let positions = &parcels.position;
        let diameters = &parcels.diameter;
        let lists: Vec<(Vec<u32>, Vec<u32>)> = (0..parcels.len())
            .into_par_iter()
            .step_by(CHUNK)
            .map(|first| {
                let last = (first + CHUNK).min(positions.len());
                let mut counts = Vec::with_capacity(last - first);
                let mut index = Vec::with_capacity(8 * (last - first));
                for i in first..last {
                    let before = index.len();
                    let xi = positions[i];
                    let ri = 0.5 * diameters[i];
                    grid.for_each_cell_within(&grid.coordinates(&xi), 1, |cell, shift| {
                        for j in start[cell] as usize..start[cell + 1] as usize {
                            if j == i {
                                continue;
                            }
                            let reach = ri + 0.5 * diameters[j] + skin;
                            let mut r2 = 0.0;
                            for k in 0..D {
                                let s = xi[k] - positions[j][k] - shift[k];
                                r2 += s * s;
                            }
                            if r2 < reach * reach {
                                index.push(j as u32);
                            }
                        }
                    });
                    // Ascending neighbour order: the force sum is then independent of
                    // how the cells were visited.
                    index[before..].sort_unstable();
                    counts.push((index.len() - before) as u32);
                }
                (counts, index)
            })
            .collect();
        let mut list = Self {
            skin,
            start: Vec::with_capacity(parcels.len() + 1),
            index: Vec::new(),
        };
        list.start.push(0);
        for (counts, index) in lists {
            for c in counts {
                let last = *list.start.last().unwrap_or(&0);
                list.start.push(last + c);
            }
            list.index.extend_from_slice(&index);
        }
        (list, order)
    }

    /// Whether this is a well-formed list over `parcels` parcels (offsets from 0,
    /// ascending, ending at the entry count; entries in range), as one read from a file
    /// must be before it is indexed.
    pub fn fits(&self, parcels: usize) -> bool {
        self.start.len() == parcels + 1
            && self.start.first() == Some(&0)
            && self.start.windows(2).all(|w| w[0] <= w[1])
            && self.start.last().map(|&l| l as usize) == Some(self.index.len())
            && self.index.iter().all(|&j| (j as usize) < parcels)
    }

    /// Neighbours of parcel i.
    #[inline(always)]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.index[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// Each listed pair once, as storage indices (i < j).
    pub fn pairs(&self) -> Vec<(usize, usize)> {
        let mut pairs = Vec::new();
        for i in 0..self.start.len().saturating_sub(1) {
            for &j in self.of(i) {
                if i < j as usize {
                    pairs.push((i, j as usize));
                }
            }
        }
        pairs
    }
}
