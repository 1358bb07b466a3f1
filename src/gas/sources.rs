//! Source-term hooks through which CMP-PIC adds the interphase exchange (docs/physics.md §3.3).

/// Per-cell sources added to the right-hand side in every SSP-RK3 stage, stored-cell indexed.
///
/// The nozzling terms of docs/physics.md §3.1 are built in: momentum `p ∇ε` always, energy
/// `p ū_p·∇ε` with the parcel velocity `particle_velocity` (zero without parcels).
#[derive(Debug, Clone, PartialEq)]
pub struct Sources<const D: usize> {
    /// Momentum source per axis (N/m³): the exchange `S_m` of docs/physics.md §3.3.
    pub momentum: [Vec<f64>; D],
    /// Energy source (W/m³): the exchange `S_E`, with the `"pdv"` or `"flux"` nozzling.
    pub energy: Vec<f64>,
    /// Mass-weighted parcel velocity ū_p per axis, for the paper's energy nozzling term (m/s).
    pub particle_velocity: [Vec<f64>; D],
}

impl<const D: usize> Sources<D> {
    /// All-zero sources for `len` stored cells.
    pub fn zeros(len: usize) -> Self {
        Self {
            momentum: std::array::from_fn(|_| vec![0.0; len]),
            energy: vec![0.0; len],
            particle_velocity: std::array::from_fn(|_| vec![0.0; len]),
        }
    }
}
