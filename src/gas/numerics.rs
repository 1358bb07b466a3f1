//! The numerical choices of a gas run: reconstruction, Riemann solver, Courant number, and the
//! reference scales that make the WENO regulariser dimensionless.

use serde::{Deserialize, Serialize};

use super::recon::weno5::EPS_JIANG_SHU;

/// Which reconstruction the stepper uses (`numerics.reconstruction` in case files:
/// `weno5`, `wenoz`, `first-order`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReconstructionKind {
    /// WENO5, Jiang-Shu weights (the default).
    #[default]
    Weno5,
    /// WENO5, WENO-Z weights.
    #[serde(rename = "wenoz")]
    WenoZ,
    /// Piecewise constant (first order).
    FirstOrder,
}

/// Which Riemann solver the stepper uses (`numerics.riemann`: `hll`, `hllc`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RiemannKind {
    /// HLL with Einfeldt's speeds (the default).
    #[default]
    Hll,
    /// HLLC.
    Hllc,
}

/// Numerical choices of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Numerics {
    /// Reconstruction of the primitive variables.
    pub reconstruction: ReconstructionKind,
    /// Face flux.
    pub riemann: RiemannKind,
    /// Courant number in (0, 1].
    pub cfl: f64,
}

/// Reference values (ρ0, c0, P0) that make the WENO regulariser meaningful in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scales {
    /// Reference density (kg/m³).
    pub rho: f64,
    /// Reference speed (m/s).
    pub velocity: f64,
    /// Reference pressure (Pa).
    pub p: f64,
}

impl Scales {
    /// The WENO regulariser ε_W of ρ, u and P: [`EPS_JIANG_SHU`] times ρ0², c0², P0².
    pub(super) fn regulariser(&self) -> [f64; 3] {
        [
            self.rho * self.rho,
            self.velocity * self.velocity,
            self.p * self.p,
        ]
        .map(|s| EPS_JIANG_SHU * s)
    }
}
