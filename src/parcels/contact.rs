//! Normal linear spring-dashpot contact (SPEC §3.2, the paper's Eqs 9-11 as corrected).

use std::f64::consts::PI;

/// The contact law F_i = (k_n δ − γ_n u_n) n_ij while δ > 0, with
/// γ_n = −2 ln(e_p) sqrt(m* k_n)/sqrt(π² + ln² e_p), so that an isolated collision
/// rebounds with restitution e_p exactly (no tension clipping).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLaw {
    /// Normal stiffness k_n (N/m).
    pub stiffness: f64,
    /// Coefficient of restitution e_p, in (0, 1].
    pub restitution: f64,
    /// −2 ln(e_p)/sqrt(π² + ln² e_p): γ_n = damping_factor · sqrt(m* k_n).
    damping_factor: f64,
    /// sqrt(π² + ln² e_p): t_c = this · sqrt(m*/k_n).
    time_factor: f64,
}

impl ContactLaw {
    /// Law with stiffness `k_n` (N/m) and restitution `e_p` (validated by the case).
    pub fn new(stiffness: f64, restitution: f64) -> Self {
        let ln_e = restitution.ln();
        let time_factor = (PI * PI + ln_e * ln_e).sqrt();
        Self {
            stiffness,
            restitution,
            damping_factor: -2.0 * ln_e / time_factor,
            time_factor,
        }
    }

    /// Eq. 11 (corrected): damping coefficient γ_n (kg/s) for reduced mass m*.
    #[inline(always)]
    pub fn damping(&self, reduced_mass: f64) -> f64 {
        self.damping_factor * (reduced_mass * self.stiffness).sqrt()
    }

    /// Contact duration t_c = sqrt(m*/k_n) sqrt(π² + ln² e_p) (s).
    pub fn contact_time(&self, reduced_mass: f64) -> f64 {
        self.time_factor * (reduced_mass / self.stiffness).sqrt()
    }

    /// Eq. 9-10: magnitude along n_ij of the force on parcel i, k_n δ − γ_n u_n, for
    /// overlap δ > 0 (m) and normal relative velocity u_n = (u_i − u_j)·n_ij (m/s)
    /// (negative when approaching).
    #[inline(always)]
    pub fn normal_force(&self, overlap: f64, normal_velocity: f64, reduced_mass: f64) -> f64 {
        self.stiffness * overlap - self.damping(reduced_mass) * normal_velocity
    }
}

/// Reduced mass m* = m_i m_j/(m_i + m_j) of a pair.
#[inline(always)]
pub fn reduced_mass(mass_i: f64, mass_j: f64) -> f64 {
    mass_i * mass_j / (mass_i + mass_j)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SPEC §3.2: t_c = 1.37e-7 s for two 400 µm glass spheres at k_n = 2.25e7, e = 0.6.
    #[test]
    fn contact_time_of_the_smallest_pair() {
        let m = 2500.0 * PI * 4e-4f64.powi(3) / 6.0;
        let t_c = ContactLaw::new(2.25e7, 0.6).contact_time(reduced_mass(m, m));
        assert!((t_c - 1.37e-7).abs() < 0.005e-7, "t_c = {t_c:e}");
    }

    /// The damped oscillator m* δ'' = −k δ − γ δ' has ω_d = π/t_c and rebounds with
    /// exp(−γ t_c/(2 m*)) = e_p.
    #[test]
    fn damping_gives_restitution_over_one_contact_time() {
        for e in [0.1, 0.6, 0.95] {
            let law = ContactLaw::new(1e5, e);
            let m = 3e-6;
            let t_c = law.contact_time(m);
            let rebound = (-law.damping(m) * t_c / (2.0 * m)).exp();
            assert!((rebound - e).abs() < 1e-12, "e = {e}: {rebound}");
            let omega_d = (law.stiffness / m - (law.damping(m) / (2.0 * m)).powi(2)).sqrt();
            assert!((omega_d * t_c - PI).abs() < 1e-12);
        }
        assert_eq!(ContactLaw::new(1e5, 1.0).damping(1.0), 0.0);
    }
}
