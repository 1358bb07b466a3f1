//! Radical (Laguerre) Voronoi tessellation in 2D for the local solid fraction of
//! polydisperse discs, clipped by walls and periodic across periodic axes.
//!
//! Written here because no crate on these machines does power diagrams: meshless_voronoi
//! and voronoice compute ordinary Voronoi cells only, which misplace the face between a
//! large and a small disc (a small disc's ordinary cell can cut through its big
//! neighbour). Each cell is a convex polygon clipped by the radical lines of its
//! neighbours, with a security radius that proves no farther disc can cut it.

use rayon::prelude::*;

use super::boundary::Domain;
use super::cell_list::{CHUNK, CellGrid};

/// Laguerre cell area of each disc (m²), in input order. Points x belong to the disc with
/// the smallest power |x − x_i|² − r_i². The areas sum to the box area.
pub fn laguerre_areas(positions: &[[f64; 2]], diameters: &[f64], domain: &Domain<2>) -> Vec<f64> {
    let r_max = 0.5 * diameters.iter().fold(0.0f64, |a, &d| a.max(d));
    let cell = (2.0 * r_max).max(f64::MIN_POSITIVE);
    let grid = CellGrid::new(domain, cell, 4 * positions.len() + 64);
    let (start, order) = grid.sort(positions);
    let mut areas = vec![0.0; positions.len()];
    areas
        .par_chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(chunk, out)| {
            for (offset, area) in out.iter_mut().enumerate() {
                let i = chunk * CHUNK + offset;
                *area = cell_area(
                    i, positions, diameters, domain, &grid, &start, &order, r_max,
                );
            }
        });
    areas
}

#[allow(clippy::too_many_arguments)]
fn cell_area(
    i: usize,
    positions: &[[f64; 2]],
    diameters: &[f64],
    domain: &Domain<2>,
    grid: &CellGrid<2>,
    start: &[u32],
    order: &[u32],
    r_max: f64,
) -> f64 {
    let xi = positions[i];
    let ri = 0.5 * diameters[i];
    let size = grid.size();
    let mut search = 4.0 * r_max.max(size[0].min(size[1]) * 0.25);
    let box_half = 0.5 * domain.length(0).max(domain.length(1));
    loop {
        // Every disc within `search` of x_i is visited below. Start from the square of
        // half-width search/2 around x_i (coordinates relative to x_i), cut by the walls.
        let mut polygon: Vec<[f64; 2]> = Vec::with_capacity(16);
        let mut lo = [-0.5 * search; 2];
        let mut hi = [0.5 * search; 2];
        for k in 0..2 {
            if !domain.periodic[k] {
                lo[k] = lo[k].max(domain.low[k] - xi[k]);
                hi[k] = hi[k].min(domain.high[k] - xi[k]);
            }
        }
        polygon.extend_from_slice(&[
            [lo[0], lo[1]],
            [hi[0], lo[1]],
            [hi[0], hi[1]],
            [lo[0], hi[1]],
        ]);
        let reach = (search / size[0].min(size[1])).ceil() as usize;
        let mut scratch = Vec::with_capacity(16);
        grid.for_each_cell_within(&grid.coordinates(&xi), reach, |cell, shift| {
            for &j in &order[start[cell] as usize..start[cell + 1] as usize] {
                let j = j as usize;
                if j == i && shift == [0.0; 2] {
                    continue;
                }
                let q = [
                    positions[j][0] + shift[0] - xi[0],
                    positions[j][1] + shift[1] - xi[1],
                ];
                let q2 = q[0] * q[0] + q[1] * q[1];
                let rj = 0.5 * diameters[j];
                // Keep 2 y·q ≤ |q|² + r_i² − r_j² (power of y to i ≤ power to j).
                clip(
                    &mut polygon,
                    &mut scratch,
                    q,
                    0.5 * (q2 + ri * ri - rj * rj),
                );
            }
        });
        let rho2 = polygon
            .iter()
            .map(|v| v[0] * v[0] + v[1] * v[1])
            .fold(0.0f64, f64::max);
        let rho = rho2.sqrt();
        // A disc at distance D ≥ ρ + sqrt(ρ² + r_max²) has a larger power than x_i at every
        // point within ρ, so it cannot cut the cell: the cell is final when that bound is
        // within `search`. The bound also implies ρ ≤ search/2, so no side of the
        // starting square survives.
        let secure = rho + (rho2 + r_max * r_max).sqrt() <= search;
        if secure || search > 4.0 * box_half {
            return polygon_area(&polygon);
        }
        search *= 2.0;
    }
}

/// Clips a convex polygon to the half-plane y·q ≤ c (Sutherland-Hodgman).
fn clip(polygon: &mut Vec<[f64; 2]>, scratch: &mut Vec<[f64; 2]>, q: [f64; 2], c: f64) {
    let side = |v: &[f64; 2]| v[0] * q[0] + v[1] * q[1] - c;
    if polygon.iter().all(|v| side(v) <= 0.0) {
        return;
    }
    scratch.clear();
    let n = polygon.len();
    for k in 0..n {
        let a = polygon[k];
        let b = polygon[(k + 1) % n];
        let (sa, sb) = (side(&a), side(&b));
        if sa <= 0.0 {
            scratch.push(a);
        }
        if (sa <= 0.0) != (sb <= 0.0) {
            let t = sa / (sa - sb);
            scratch.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
    }
    std::mem::swap(polygon, scratch);
}

/// Shoelace area of a polygon.
fn polygon_area(polygon: &[[f64; 2]]) -> f64 {
    let n = polygon.len();
    let mut twice = 0.0;
    for k in 0..n {
        let a = polygon[k];
        let b = polygon[(k + 1) % n];
        twice += a[0] * b[1] - a[1] * b[0];
    }
    0.5 * twice.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two discs in a periodic 2 × 1 box: the cells are strips bounded by radical lines
    /// at t = (d² + r_1² − r_2²)/(2d) from disc 1 on both sides (d = 1), so
    /// A_1 = 2t = 1 + r_1² − r_2². An ordinary Voronoi diagram would give 1.
    #[test]
    fn radical_line_of_two_unequal_discs() {
        let domain = Domain::<2>::with_walls([2.0, 1.0], [true, true]);
        let (r1, r2) = (0.45, 0.2);
        let areas = laguerre_areas(&[[0.5, 0.5], [1.5, 0.5]], &[2.0 * r1, 2.0 * r2], &domain);
        let expected = 1.0 + r1 * r1 - r2 * r2;
        assert!((areas[0] - expected).abs() < 1e-12, "{areas:?}");
        assert!((areas[1] - (2.0 - expected)).abs() < 1e-12, "{areas:?}");
    }

    /// Monodisperse triangular lattice of touching discs: every cell is the hexagon of area
    /// (√3/2) d² (so φ_local = π/(2√3) = 0.9069).
    #[test]
    fn hexagonal_lattice_gives_hexagonal_cells() {
        let (d, nx, ny) = (1.0, 8, 6);
        let height = 3f64.sqrt() / 2.0 * d;
        let domain = Domain::<2>::with_walls([nx as f64 * d, ny as f64 * height], [true, true]);
        let mut positions = Vec::new();
        for row in 0..ny {
            for col in 0..nx {
                let shift = if row % 2 == 1 { 0.5 * d } else { 0.0 };
                positions.push([col as f64 * d + shift + 0.1, row as f64 * height + 0.2]);
            }
        }
        let hexagon = 3f64.sqrt() / 2.0 * d * d;
        for area in laguerre_areas(&positions, &vec![d; positions.len()], &domain) {
            assert!((area - hexagon).abs() < 1e-12, "{area}");
        }
    }
}
