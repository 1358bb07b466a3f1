//! The infiltration problem in solver units (a driver derives it once from a validated case).

use crate::theory;

use super::front::Front;

/// Everything the schemes need: grid, gas, boundary pressures and the front (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Column length L (m).
    pub length: f64,
    /// Number of node intervals; nodes x_i = i Δx, i = 0..=intervals.
    pub intervals: usize,
    /// Node spacing Δx = L / intervals (m).
    pub dx: f64,
    /// Ambient pressure P0, also the downstream boundary value P(L).
    pub p0: f64,
    /// Face pressure P_r, the upstream boundary value P(0).
    pub p_r: f64,
    /// Gas dynamic viscosity μ (Pa·s).
    pub mu: f64,
    /// Real particle diameter d_p for Eq. 13.
    pub d_p: f64,
    /// The compaction front: ε and u_p profiles (Eqs. A7-A8).
    pub front: Front,
    /// +1 for the corrected advection sign (docs/physics.md §2), −1 for the paper's printed
    /// sign.
    pub advection_sign: f64,
}

impl Problem {
    /// Node positions.
    pub fn x(&self, i: usize) -> f64 {
        i as f64 * self.dx
    }

    /// Eq. 13 at porosity ε.
    pub fn permeability(&self, porosity: f64) -> f64 {
        theory::permeability(porosity, self.d_p)
    }

    /// Scaled pressure θ = (P − P0)/(P_r − P0).
    pub fn theta(&self, p: f64) -> f64 {
        (p - self.p0) / (self.p_r - self.p0)
    }
}
