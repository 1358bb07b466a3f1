//! Accelerations other than contacts, applied at every force evaluation of the Verlet
//! stepper inside its per-parcel pass (so no extra pass over the parcels per step).

/// What acts on the parcels besides contacts and walls during [`super::Simulation::advance`].
#[derive(Clone, Debug, Default, PartialEq)]
pub enum Forcing<const D: usize> {
    /// Nothing.
    #[default]
    None,
    /// Viscous drag −u/τ on every parcel, given as the rate 1/τ (1/s): drains kinetic energy.
    Damping(f64),
    /// The same acceleration on every parcel (gravity) (m/s²).
    Constant([f64; D]),
    /// A carrier gas's forcing, one per parcel in the parcels' storage order (the stepper
    /// reorders it with the parcels at every neighbour rebuild).
    Gas(Vec<GasForcing<D>>),
}

impl<const D: usize> Forcing<D> {
    /// Reorders the per-parcel forcing as [`super::Parcels::permute`] reorders the parcels.
    pub fn permute(&mut self, order: &[u32]) {
        if let Self::Gas(each) = self {
            super::store::gather(each, order);
        }
    }
}

/// A carrier gas's forcing of one parcel, frozen over a gas step (docs/physics.md §3.3):
/// drag σ D (ū_f − u), which follows the parcel's velocity at every kick, plus a constant
/// pressure-gradient acceleration; each kick's impulses and work are summed, so the gas can
/// be given exactly what the parcel took.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GasForcing<const D: usize> {
    /// Drag rate D_i (1/s), or D_i times the implicit relaxation factor.
    pub drag_rate: f64,
    /// ū_f,i (m/s).
    pub gas_velocity: [f64; D],
    /// −∇P/ρ_p at the parcel (m/s²).
    pub pressure_acceleration: [f64; D],
    /// σ_i: the factor of the drag acceleration and work on the parcel (1 unless the
    /// exchange is conservative).
    pub scale: f64,
    /// Σ of the unscaled drag impulses m τ D (ū_f − u), what the gas gives up (N s).
    pub impulse: [f64; D],
    /// Σ of the unscaled drag work (J).
    pub work: f64,
    /// Σ of the pressure-gradient impulses (N s).
    pub pressure_impulse: [f64; D],
    /// Σ of the pressure-gradient work (J).
    pub pressure_work: f64,
    /// Σ of the contact and wall impulses (N s; summed over parcels the pairs cancel,
    /// leaving the walls').
    pub contact_impulse: [f64; D],
    /// The added mass (none by default).
    pub added_mass: AddedMass,
}

impl<const D: usize> Default for GasForcing<D> {
    fn default() -> Self {
        Self {
            drag_rate: 0.0,
            gas_velocity: [0.0; D],
            pressure_acceleration: [0.0; D],
            scale: 1.0,
            impulse: [0.0; D],
            work: 0.0,
            pressure_impulse: [0.0; D],
            pressure_work: 0.0,
            contact_impulse: [0.0; D],
            added_mass: AddedMass::default(),
        }
    }
}

impl<const D: usize> GasForcing<D> {
    /// One evaluation used over `tau` (s): adds σ D (ū_f − u) + the pressure acceleration to
    /// `a` (which holds the contact part), solves for the added mass
    /// ([`AddedMass::acceleration`]) and sums the impulses and work; `v` is the parcel's
    /// (half-step) velocity and `m` its mass. The impulse summed for the gas is the unscaled
    /// m τ [D (ū_f − u) + C_M (a_∇P − r a)]; the parcel takes σ times it. The work is the
    /// impulse times the mean velocity over the kick.
    #[inline(always)]
    pub fn apply(&mut self, a: &mut [f64; D], v: [f64; D], m: f64, tau: f64) {
        let mut impulse = [0.0; D];
        for k in 0..D {
            self.contact_impulse[k] += m * tau * a[k];
            let drag = self.drag_rate * (self.gas_velocity[k] - v[k]);
            let pressure = self.pressure_acceleration[k];
            // a + (σ drag + a_∇P), summed as without added mass (bit for bit the same then)
            let other = a[k] + (self.scale * drag + pressure);
            a[k] = self.added_mass.acceleration(other, pressure);
            impulse[k] = m * tau * (drag + self.added_mass.exchange(pressure, a[k]));
        }
        let mut work = 0.0;
        let mut pressure_work = 0.0;
        for k in 0..D {
            let mean = v[k] + 0.5 * tau * a[k];
            let pressure_impulse = m * tau * self.pressure_acceleration[k];
            work += impulse[k] * mean;
            pressure_work += pressure_impulse * mean;
            self.impulse[k] += impulse[k];
            self.pressure_impulse[k] += pressure_impulse;
        }
        self.work += work;
        self.pressure_work += pressure_work;
    }
}

/// The added mass of one parcel through a gas step (the law: `coupling::added_mass`):
/// F_am/m = C_M (a_∇P − r a), r = ρ_f/ρ_p, solved for the parcel's own acceleration a at
/// every kick, a = (a_other + σ C_M a_∇P)/(1 + σ C_M r): the parcel's effective inertia,
/// stable at any C_M r. Holds C_M, r and σ at tⁿ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AddedMass {
    /// σ C_M: the coefficient at the parcel's interpolated solid fraction, times σ.
    scaled_coefficient: f64,
    /// C_M.
    coefficient: f64,
    /// ρ_f/ρ_p, the gas density at the parcel over the material's.
    density_ratio: f64,
    /// 1 / (1 + σ C_M r): the parcel's inverse effective inertia, per unit of its mass.
    inverse_inertia: f64,
}

impl Default for AddedMass {
    /// No added mass.
    fn default() -> Self {
        Self::new(0.0, 0.0, 1.0)
    }
}

impl AddedMass {
    /// The added mass of a parcel with coefficient C_M, density ratio r and drag scale σ.
    pub fn new(coefficient: f64, density_ratio: f64, scale: f64) -> Self {
        let scaled_coefficient = scale * coefficient;
        Self {
            scaled_coefficient,
            coefficient,
            density_ratio,
            inverse_inertia: 1.0 / (1.0 + scaled_coefficient * density_ratio),
        }
    }

    /// The parcel's acceleration (one component, m/s²) with the added mass: `other` is the
    /// acceleration of every other force (contacts, σ × drag, pressure), `pressure` the
    /// pressure-gradient acceleration a_∇P. Without added mass it is `other` exactly.
    #[inline(always)]
    pub fn acceleration(&self, other: f64, pressure: f64) -> f64 {
        (other + self.scaled_coefficient * pressure) * self.inverse_inertia
    }

    /// The exchange per unit parcel mass before the scale σ, C_M (a_∇P − r a), given the
    /// parcel's acceleration `acceleration` from [`AddedMass::acceleration`]: the gas takes
    /// minus this times the parcel's mass.
    #[inline(always)]
    pub fn exchange(&self, pressure: f64, acceleration: f64) -> f64 {
        self.coefficient * (pressure - self.density_ratio * acceleration)
    }
}

/// The forcing of the parcels of one chunk of the per-parcel pass, by offset in the chunk.
pub(crate) trait ChunkForcing<const D: usize>: Send {
    /// Adds parcel `offset`'s forcing to `a` (its contact acceleration), given its velocity
    /// `v` and mass `m`, for an evaluation used over `tau`.
    fn apply(&mut self, offset: usize, a: &mut [f64; D], v: [f64; D], m: f64, tau: f64);
}

/// No forcing.
#[derive(Clone, Copy)]
pub(crate) struct Unforced;

impl<const D: usize> ChunkForcing<D> for Unforced {
    #[inline(always)]
    fn apply(&mut self, _: usize, _: &mut [f64; D], _: [f64; D], _: f64, _: f64) {}
}

/// [`Forcing::Damping`].
#[derive(Clone, Copy)]
pub(crate) struct Damped(pub f64);

impl<const D: usize> ChunkForcing<D> for Damped {
    #[inline(always)]
    fn apply(&mut self, _: usize, a: &mut [f64; D], v: [f64; D], _: f64, _: f64) {
        for k in 0..D {
            a[k] -= self.0 * v[k];
        }
    }
}

/// [`Forcing::Constant`].
#[derive(Clone, Copy)]
pub(crate) struct Accelerated<const D: usize>(pub [f64; D]);

impl<const D: usize> ChunkForcing<D> for Accelerated<D> {
    #[inline(always)]
    fn apply(&mut self, _: usize, a: &mut [f64; D], _: [f64; D], _: f64, _: f64) {
        for k in 0..D {
            a[k] += self.0[k];
        }
    }
}

impl<const D: usize> ChunkForcing<D> for &mut [GasForcing<D>] {
    #[inline(always)]
    fn apply(&mut self, offset: usize, a: &mut [f64; D], v: [f64; D], m: f64, tau: f64) {
        self[offset].apply(a, v, m, tau);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The implicit acceleration satisfies m a = m a_other + σ F_am with F_am evaluated at
    /// that same a (the force balance, not a lagged one), at a density ratio far beyond the
    /// curtain's 1e-3, where an explicit added mass would be unstable (σ C_M r > 1).
    #[test]
    fn implicit_acceleration_balances_the_forces() {
        let (other, pressure, scale) = (120.0, -35.0, 0.9);
        let added = AddedMass::new(1.5, 4.0, scale);
        let a = added.acceleration(other, pressure);
        let balance = other + scale * added.exchange(pressure, a);
        assert!((a - balance).abs() < 1e-12 * a.abs(), "{a} vs {balance}");
        // a body as light as the gas in a pure pressure gradient: a = (1 + C_M)/(1/r + C_M) a_∇P
        let neutral = AddedMass::new(0.5, 1.0, 1.0);
        assert!((neutral.acceleration(pressure, pressure) - pressure).abs() < 1e-12);
        let off = AddedMass::default();
        assert_eq!(off.acceleration(other, pressure), other);
        assert_eq!(off.exchange(pressure, other), 0.0);
    }
}
