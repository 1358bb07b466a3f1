//! Ideal-gas equation of state: pressure, sound speed and temperature from density and energy.

/// A calorically perfect gas, `p = ρ R T = (γ − 1) ρ e`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdealGas {
    /// Ratio of specific heats γ (1.4 for air).
    pub gamma: f64,
    /// Specific gas constant R (J/(kg K); 287.05 for air).
    pub r: f64,
}

impl Default for IdealGas {
    fn default() -> Self {
        Self {
            gamma: 1.4,
            r: 287.05,
        }
    }
}

impl IdealGas {
    /// Speed of sound `c = sqrt(γ p / ρ)` (m/s).
    #[inline(always)]
    pub fn sound_speed(&self, rho: f64, p: f64) -> f64 {
        (self.gamma * p / rho).sqrt()
    }

    /// Temperature `T = p / (ρ R)` (K).
    #[inline(always)]
    pub fn temperature(&self, rho: f64, p: f64) -> f64 {
        p / (rho * self.r)
    }

    /// Density `ρ = p / (R T)` (kg/m³).
    #[inline(always)]
    pub fn density(&self, p: f64, temperature: f64) -> f64 {
        p / (self.r * temperature)
    }

    /// Total energy per unit volume `ρE = p/(γ−1) + ρ|u|²/2` (J/m³).
    #[inline(always)]
    pub fn total_energy(&self, rho: f64, kinetic: f64, p: f64) -> f64 {
        // a multiply by the loop-invariant 1/(γ−1), which the compiler hoists out of face loops
        p * (1.0 / (self.gamma - 1.0)) + rho * kinetic
    }

    /// Pressure from density, specific kinetic energy `|u|²/2` and total energy per volume.
    #[inline(always)]
    pub fn pressure(&self, rho: f64, kinetic: f64, total_energy: f64) -> f64 {
        (self.gamma - 1.0) * (total_energy - rho * kinetic)
    }
}
