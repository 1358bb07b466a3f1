//! Tables that several models share.

use serde::{Deserialize, Serialize};

use super::{Invalid, num, require_positive};

/// `[gas]`: the ideal gas and the ambient state ahead of the shock (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GasProperties {
    /// Ratio of specific heats γ.
    pub gamma: f64,
    /// Specific gas constant R (J/(kg K)).
    #[serde(rename = "R")]
    pub r_gas: f64,
    /// Dynamic viscosity μ (Pa s), constant (SPEC: no Sutherland law).
    pub mu: f64,
    /// Ambient pressure P0 (Pa).
    #[serde(rename = "P0")]
    pub p0: f64,
    /// Ambient temperature T0 (K).
    #[serde(rename = "T0")]
    pub t0: f64,
}

impl Default for GasProperties {
    /// Air at the paper's ambient state (`data/constants.csv`).
    fn default() -> Self {
        GasProperties {
            gamma: 1.4,
            r_gas: 287.05,
            mu: 1.81e-5,
            p0: 1.0e5,
            t0: 298.0,
        }
    }
}

impl GasProperties {
    pub fn validate(&self) -> Result<(), Invalid> {
        if !(self.gamma > 1.0 && self.gamma.is_finite()) {
            return Err(Invalid::new(
                "gas.gamma",
                num(self.gamma),
                "must be above 1",
            ));
        }
        require_positive("gas.R", self.r_gas)?;
        require_positive("gas.mu", self.mu)?;
        require_positive("gas.P0", self.p0)?;
        require_positive("gas.T0", self.t0)
    }
}
