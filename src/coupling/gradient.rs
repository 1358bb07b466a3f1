//! The pressure gradient ∇P at cell centres (docs/physics.md §3.3), read by the parcels' −∇P/ρ_p force (Eq. 8).

use super::cic::for_each_interior;
use crate::gas::grid::Grid;

/// ∂P/∂x_k at every interior cell centre, second-order central differences, one-sided
/// (second-order, 3-point) at the ends of non-periodic axes; periodic axes wrap (docs/physics.md §3.3).
/// `p` and every `out[k]` are stored-cell arrays of `grid.padded_len()`; ghosts of `out` are left 0.
///
/// Interior: (P_{i+1} − P_{i−1}) / (2Δx); first cell (−3P_0 + 4P_1 − P_2) / (2Δx), last cell
/// (3P_{n−1} − 4P_{n−2} + P_{n−3}) / (2Δx): all exact for quadratic P. Only interior values of
/// `p` are read, so the result does not depend on how the gas boundaries filled the ghosts.
///
/// # Panics
/// If a non-periodic axis has fewer than 3 interior cells (the case layer guarantees ≥ 5).
pub fn central_gradient<const D: usize>(
    grid: &Grid<D>,
    periodic: [bool; D],
    p: &[f64],
    out: &mut [Vec<f64>; D],
) {
    for (k, gradient) in out.iter_mut().enumerate() {
        let n = grid.cells[k];
        assert!(
            periodic[k] || n >= 3,
            "the one-sided gradient along non-periodic axis {k} needs 3 cells, not {n}"
        );
        let s = grid.stride[k];
        let half_inverse = 0.5 / grid.dx[k];
        gradient.clear();
        gradient.resize(grid.padded_len(), 0.0);
        for_each_interior(grid, |c, idx| {
            let i = idx[k];
            gradient[c] = half_inverse
                * if i == 0 && !periodic[k] {
                    -3.0 * p[c] + 4.0 * p[c + s] - p[c + 2 * s]
                } else if i + 1 == n && !periodic[k] {
                    3.0 * p[c] - 4.0 * p[c - s] + p[c - 2 * s]
                } else {
                    let below = if i > 0 { c - s } else { c + (n - 1) * s };
                    let above = if i + 1 < n { c + s } else { c - (n - 1) * s };
                    p[above] - p[below]
                };
        });
    }
}
