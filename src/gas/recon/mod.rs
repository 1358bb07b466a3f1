//! Reconstruction of face values from cell averages along one axis.

pub mod first_order;
pub mod weno5;

pub use first_order::FirstOrder;
pub use weno5::{Weno5, WenoZ};

/// A reconstruction, chosen at compile time so the face loop inlines it.
///
/// `v` holds the six cell values `c−2, c−1, c, c+1, c+2, c+3` around the face `c+½`;
/// `eps_w` is the smoothness regulariser already scaled by the variable's reference value squared.
/// Returns the left (`c+½⁻`, from cell `c`'s side) and right (`c+½⁺`) face values.
pub trait Reconstruction: Copy + Send + Sync {
    /// Cells the stencil reaches on each side of a face, i.e. ghost layers needed.
    const HALF_WIDTH: usize;
    /// Left and right values at the face.
    fn faces(v: [f64; 6], eps_w: f64) -> (f64, f64);
}
