//! First-order (piecewise constant) reconstruction: the Godunov fallback.

use super::Reconstruction;

/// Edge values equal to the cell average.
#[derive(Debug, Clone, Copy, Default)]
pub struct FirstOrder;

impl Reconstruction for FirstOrder {
    #[inline(always)]
    fn edges(v: [f64; 5], _eps_w: f64) -> (f64, f64) {
        (v[2], v[2])
    }
}
