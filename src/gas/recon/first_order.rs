//! First-order (piecewise constant) reconstruction: the Godunov fallback.

use super::Reconstruction;

/// Face values equal to the adjacent cell averages.
#[derive(Debug, Clone, Copy, Default)]
pub struct FirstOrder;

impl Reconstruction for FirstOrder {
    const HALF_WIDTH: usize = 1;
    #[inline(always)]
    fn faces(v: [f64; 6], _eps_w: f64) -> (f64, f64) {
        (v[2], v[3])
    }
}
