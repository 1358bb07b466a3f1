//! Reconstruction of face values from cell averages along one axis.

pub mod first_order;
pub mod weno5;

pub use first_order::FirstOrder;
pub use weno5::{Weno5, WenoZ};

/// A reconstruction, chosen at compile time so the face loop inlines it.
///
/// `v` holds the five cell values `i−2 … i+2` along the axis; `eps_w` is the smoothness
/// regulariser already scaled by the variable's reference value squared. Returns the values at
/// the left (`i−½⁺`) and right (`i+½⁻`) edges of cell `i`.
pub trait Reconstruction: Copy + Send + Sync {
    /// Left and right edge values of the centre cell.
    fn edges(v: [f64; 5], eps_w: f64) -> (f64, f64);
}
