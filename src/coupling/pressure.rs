//! The solid's share of the pressure force in the conservative face form (docs/physics.md
//! §3.3): −(1 − ε)∇P per unit volume, discretised so that it and the gas's nozzling P∇ε sum
//! to a difference of face values, and so cancel cell by cell up to the ends of the box.

use super::cic::{cell_above, for_each_interior};
use crate::gas::grid::Grid;

/// The force on the solid of every cell (N in the parcels' units) and at the ends.
///
/// Face f between cells L and R (along axis k, area A) pushes the solid with
/// Φ_f = −A (1 − ε_f)(P_R − P_L), ε_f = (ε_L + ε_R)/2 the gas's face porosity, shared by L and
/// R in proportion to their parcel mass. Per cell this is F_c = −A Δ_c[(1 − ε_f) P_f] − A P_c Δ_c ε_f
/// with the face pressure P_f = P_L + share_L (P_R − P_L): summed with the gas's nozzling
/// A P_c Δ_c ε_f it telescopes, leaving ∓A (1 − ε_f) P_ghost at the two ends of a non-periodic
/// axis (what the gas beyond an end pushes on the solid there). It vanishes for uniform P.
///
/// `p` and `eps` are stored-cell arrays with their ghosts filled (the gas's boundaries);
/// `mass` the (smoothed) parcel mass per cell, interior cells only; `depth` converts 2D
/// per-unit-depth areas (1 in 3D). `force[k]` is overwritten (interior; ghosts 0); the
/// return value is the force on the solid through the ends per axis (N). A face with no
/// parcel mass on either side gives its force to nobody: there ε_f = 1 and Φ_f = 0.
pub fn face_force<const D: usize>(
    grid: &Grid<D>,
    periodic: [bool; D],
    p: &[f64],
    eps: &[f64],
    mass: &[f64],
    depth: f64,
    force: &mut [Vec<f64>; D],
) -> [f64; D] {
    let mut ends = [0.0; D];
    for (k, out) in force.iter_mut().enumerate() {
        out.clear();
        out.resize(grid.padded_len(), 0.0);
        let s = grid.stride[k];
        let area = grid.cell_volume() / grid.dx[k] * depth;
        let solid = |a: usize, b: usize| area * (1.0 - 0.5 * (eps[a] + eps[b]));
        for_each_interior(grid, |c, idx| {
            let i = idx[k];
            // the face above c: to the next cell, the wrapped one, or the ghost (no mass)
            let above = cell_above(grid, periodic[k], k, c, i);
            let phi = -solid(c, c + s) * (p[c + s] - p[c]);
            let above_mass = above.map_or(0.0, |a| mass[a]);
            let total = mass[c] + above_mass;
            if total > 0.0 {
                out[c] += phi * (mass[c] / total);
                if let Some(a) = above {
                    out[a] += phi * (above_mass / total);
                }
            }
            if above.is_none() {
                ends[k] -= solid(c, c + s) * p[c + s];
            }
            if i == 0 && !periodic[k] {
                // the face below the first cell: all of it to the cell
                if mass[c] > 0.0 {
                    out[c] -= solid(c - s, c) * (p[c] - p[c - s]);
                }
                ends[k] += solid(c - s, c) * p[c - s];
            }
        });
    }
    ends
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 1D, 6 cells, a bed in cells 2-5 against the upper end: the cell forces plus the
    /// nozzling telescope to the ends' term, and a uniform pressure pushes nothing.
    #[test]
    fn force_and_nozzling_sum_to_the_ends_term() {
        let grid = Grid::<1>::new([6], [0.0], [6e-3]);
        let len = grid.padded_len();
        let mut eps = vec![1.0; len];
        let mut mass = vec![0.0; len];
        let p: Vec<f64> = (0..len).map(|i| 1e5 + 3e3 * (i as f64).powi(2)).collect();
        for (j, c) in grid.interior_indices().enumerate() {
            if j >= 2 {
                eps[c] = 0.4 + 0.05 * j as f64;
                mass[c] = 1e-6 * j as f64;
            }
        }
        // ghosts copy the edge cells (transmissive)
        let (first, last) = (grid.index([0]), grid.index([5]));
        for g in 0..3 {
            eps[g] = eps[first];
            eps[last + 1 + g] = eps[last];
        }
        let mut force = [Vec::new()];
        let ends = face_force(&grid, [false], &p, &eps, &mass, 1.0, &mut force);
        let face = |c: usize| 0.5 * (eps[c] + eps[c + 1]);
        let nozzling: f64 = grid
            .interior_indices()
            .map(|c| p[c] * (face(c) - face(c - 1)))
            .sum();
        let total: f64 = force[0].iter().sum::<f64>() + nozzling;
        assert!(
            (total - ends[0]).abs() < 1e-12 * ends[0].abs(),
            "{total} vs {ends:?}"
        );
        assert_eq!(force[0][grid.index([0])], 0.0, "no parcels, no force");
        let uniform = vec![2e5; len];
        face_force(&grid, [false], &uniform, &eps, &mass, 1.0, &mut force);
        assert!(force[0].iter().all(|f| f.abs() < 1e-9), "{force:?}");
    }
}
