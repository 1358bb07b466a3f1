//! Normal linear spring-dashpot contact (docs/physics.md §3.2, the paper's Eqs 9-11 as corrected).

use std::f64::consts::PI;

/// The contact law F_i = (k_n δ − γ_n u_n) n_ij while δ > 0, with
/// γ_n = −2 ln(e_p) sqrt(m* k_n)/sqrt(π² + ln² e_p), so that an isolated collision
/// rebounds with restitution e_p exactly (no tension clipping, [`ContactLaw::new`]); or, with
/// [`ContactLaw::without_tension`], the force clipped at F ≥ 0 and γ_n calibrated so that
/// the clipped collision rebounds with e_p (docs/physics.md §3.2's `contact.no_tension`).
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
    /// Lower bound of the normal force: −∞ (tension allowed) or 0 (clipped).
    force_floor: f64,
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
            force_floor: f64::NEG_INFINITY,
        }
    }

    /// The law with the force clipped at F ≥ 0 (no tension) and γ_n = c(e_p) sqrt(m* k_n),
    /// c found by bisection so that the clipped oscillator rebounds with e_p. The contact
    /// time used for Δt stays the unclipped t_c of e_p (the clipped contact is shorter).
    pub fn without_tension(stiffness: f64, restitution: f64) -> Self {
        if restitution >= 1.0 {
            // No damping: the force never pulls, clipping changes nothing.
            return Self {
                force_floor: 0.0,
                ..Self::new(stiffness, restitution)
            };
        }
        let mut hi = 1.0;
        while clipped_restitution(hi) > restitution {
            hi *= 2.0;
        }
        // the rebound falls as the damping grows
        let (lo, hi) =
            crate::numerics::bisect(0.0, hi, 60, |c| clipped_restitution(c) <= restitution);
        Self {
            damping_factor: 0.5 * (lo + hi),
            force_floor: 0.0,
            ..Self::new(stiffness, restitution)
        }
    }

    /// The lower bound of the normal force: −∞, or 0 without tension.
    pub(crate) fn force_floor(&self) -> f64 {
        self.force_floor
    }

    /// Whether the normal force is clipped at zero.
    pub fn no_tension(&self) -> bool {
        self.force_floor == 0.0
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
        self.clip(self.stiffness * overlap - self.damping(reduced_mass) * normal_velocity)
    }

    /// A normal force clipped at the floor (−∞, or 0 without tension), as one comparison:
    /// unlike `f64::max` it keeps a NaN, so a blow-up reaches the stepper's non-finite
    /// check instead of being clipped away (and the contact kernel needs no NaN test).
    #[inline(always)]
    pub fn clip(&self, force: f64) -> f64 {
        if force < self.force_floor {
            self.force_floor
        } else {
            force
        }
    }
}

/// Restitution of the clipped oscillator in units k_n = m* = 1: δ'' = −max(δ + c δ', 0),
/// δ(0) = 0, δ'(0) = 1, until δ returns to 0 (RK4, 1e-4 of the natural period's radian).
/// Once the force reaches zero while separating it stays zero (δ and δ' < 0 both shrink it),
/// so the exit speed is the speed at that moment.
fn clipped_restitution(damping: f64) -> f64 {
    let h = 1e-4;
    let accel = |x: f64, v: f64| -(x + damping * v).max(0.0);
    let (mut x, mut v) = (0.0f64, 1.0f64);
    for _ in 0..10_000_000 {
        let (k1x, k1v) = (v, accel(x, v));
        let (k2x, k2v) = (
            v + 0.5 * h * k1v,
            accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v),
        );
        let (k3x, k3v) = (
            v + 0.5 * h * k2v,
            accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v),
        );
        let (k4x, k4v) = (v + h * k3v, accel(x + h * k3x, v + h * k3v));
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if x <= 0.0 || (v < 0.0 && x + damping * v <= 0.0) {
            return -v;
        }
    }
    0.0
}

/// Reduced mass m* = m_i m_j/(m_i + m_j) of a pair.
#[inline(always)]
pub fn reduced_mass(mass_i: f64, mass_j: f64) -> f64 {
    mass_i * mass_j / (mass_i + mass_j)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Clipping removes the pull before separation, so the same γ_n rebounds faster and the
    /// calibrated γ_n is larger; the two agree as e → 1.
    #[test]
    fn clipping_needs_more_damping_for_the_same_restitution() {
        for e in [0.2, 0.6, 0.9, 0.99] {
            let (free, clipped) = (ContactLaw::new(1e5, e), ContactLaw::without_tension(1e5, e));
            assert!(clipped.damping(1.0) > free.damping(1.0), "e = {e}");
            assert!((clipped_restitution(clipped.damping_factor) - e).abs() < 1e-9);
            // The clipped oscillator with the unclipped γ_n rebounds faster than e_p.
            assert!(clipped_restitution(free.damping_factor) > e, "e = {e}");
        }
        let (free, clipped) = (
            ContactLaw::new(1e5, 0.999),
            ContactLaw::without_tension(1e5, 0.999),
        );
        assert!((clipped.damping(1.0) / free.damping(1.0) - 1.0).abs() < 0.01);
        // Separating fast at a small overlap: the dashpot pulls, unless clipped.
        let (free, clipped) = (
            ContactLaw::new(1e5, 0.6),
            ContactLaw::without_tension(1e5, 0.6),
        );
        assert!(clipped.no_tension() && !free.no_tension());
        assert_eq!(
            clipped.normal_force(1e-6, 10.0, 1e-6),
            0.0,
            "a pull is clipped"
        );
        assert!(free.normal_force(1e-6, 10.0, 1e-6) < 0.0, "a pull is kept");
    }

    /// docs/physics.md §3.2: t_c = 1.37e-7 s for two 400 µm glass spheres at k_n = 2.25e7, e = 0.6.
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
        assert_eq!(ContactLaw::without_tension(1e5, 1.0).damping(1.0), 0.0);
    }
}
