//! Boundary conditions per face of the box, applied by filling the ghost layers.

use super::grid::{GHOST, Grid};
use super::state::PrimitiveFields;

/// A prescribed inflow state: density, velocity along the face's axis (lab frame), pressure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InflowState {
    /// Density (kg/m³).
    pub rho: f64,
    /// Velocity component along the axis of the face (m/s), positive towards +axis.
    pub u: f64,
    /// Pressure (Pa).
    pub p: f64,
}

/// What one face of the box does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Boundary {
    /// Zero-gradient, non-reflective for waves leaving the domain.
    Transmissive,
    /// A slip wall: mirrored state, normal velocity reversed.
    Reflective,
    /// Wraps to the opposite face (must be set on both faces of the axis).
    Periodic,
    /// Ghost cells hold a fixed state.
    Inflow(InflowState),
}

/// The boundaries of the `2 D` faces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Boundaries<const D: usize> {
    /// Faces at the lower end of each axis.
    pub low: [Boundary; D],
    /// Faces at the upper end of each axis.
    pub high: [Boundary; D],
}

impl<const D: usize> Boundaries<D> {
    /// The same boundary on every face.
    pub fn all(b: Boundary) -> Self {
        Self {
            low: [b; D],
            high: [b; D],
        }
    }
}

/// Where a ghost cell takes its value from.
enum Source {
    Cell(usize, bool),
    Fixed(InflowState),
}

/// Source of ghost layer `g` (1..=GHOST) on the `high` or low side of a line starting at `base`.
fn source(b: Boundary, base: usize, s: usize, n: usize, g: usize, high: bool) -> Source {
    let cell = |i: usize| base + i * s;
    match (b, high) {
        (Boundary::Transmissive, false) => Source::Cell(cell(0), false),
        (Boundary::Transmissive, true) => Source::Cell(cell(n - 1), false),
        (Boundary::Reflective, false) => Source::Cell(cell(g - 1), true),
        (Boundary::Reflective, true) => Source::Cell(cell(n - g), true),
        (Boundary::Periodic, false) => Source::Cell(cell(n - g), false),
        (Boundary::Periodic, true) => Source::Cell(cell(g - 1), false),
        (Boundary::Inflow(state), _) => Source::Fixed(state),
    }
}

/// Storage index of ghost layer `g` of a line.
fn ghost(base: usize, s: usize, n: usize, g: usize, high: bool) -> usize {
    if high {
        base + (n - 1 + g) * s
    } else {
        base - g * s
    }
}

/// Storage indices of the first interior cell of every line along `axis`.
fn lines<const D: usize>(grid: &Grid<D>, axis: usize) -> impl Iterator<Item = usize> + '_ {
    let count: usize = (0..D)
        .filter(|&j| j != axis)
        .map(|j| grid.cells[j])
        .product();
    (0..count).map(move |mut r| {
        let mut idx = [0isize; D];
        for (j, slot) in idx.iter_mut().enumerate() {
            if j != axis {
                *slot = (r % grid.cells[j]) as isize;
                r /= grid.cells[j];
            }
        }
        grid.index(idx)
    })
}

impl<const D: usize> Boundaries<D> {
    /// Fills the ghost layers of the primitive fields.
    pub fn fill_primitive(&self, grid: &Grid<D>, w: &mut PrimitiveFields<D>) {
        for axis in 0..D {
            let (s, n) = (grid.stride[axis], grid.cells[axis]);
            for base in lines(grid, axis) {
                for (high, b) in [(false, self.low[axis]), (true, self.high[axis])] {
                    for g in 1..=GHOST {
                        let dst = ghost(base, s, n, g, high);
                        match source(b, base, s, n, g, high) {
                            Source::Cell(src, flip) => {
                                w.rho[dst] = w.rho[src];
                                w.p[dst] = w.p[src];
                                for (k, u) in w.u.iter_mut().enumerate() {
                                    u[dst] = if flip && k == axis { -u[src] } else { u[src] };
                                }
                            }
                            Source::Fixed(state) => {
                                w.rho[dst] = state.rho;
                                w.p[dst] = state.p;
                                for (k, u) in w.u.iter_mut().enumerate() {
                                    u[dst] = if k == axis { state.u } else { 0.0 };
                                }
                            }
                        }
                    }
                }
            }
        }
    }

    /// Fills the ghost layers of a cell scalar such as the porosity (even across walls; an
    /// inflow face extends its edge value).
    pub fn fill_scalar(&self, grid: &Grid<D>, f: &mut [f64]) {
        for axis in 0..D {
            let (s, n) = (grid.stride[axis], grid.cells[axis]);
            for base in lines(grid, axis) {
                for (high, b) in [(false, self.low[axis]), (true, self.high[axis])] {
                    let b = match b {
                        Boundary::Inflow(_) => Boundary::Transmissive,
                        other => other,
                    };
                    for g in 1..=GHOST {
                        if let Source::Cell(src, _) = source(b, base, s, n, g, high) {
                            f[ghost(base, s, n, g, high)] = f[src];
                        }
                    }
                }
            }
        }
    }
}
