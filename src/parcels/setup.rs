//! Initial parcel states that are not packings: random velocities of a given speed, the
//! binary-collision test of the contact law.

use super::random::{Random, STREAM_VELOCITY};
use super::store::{MassModel, Parcels};

/// Random directions at `speed`, then the mass-weighted mean removed (zero momentum).
pub fn random_velocities<const D: usize>(parcels: &mut Parcels<D>, speed: f64, seed: u64) {
    let mut random = Random::new(seed, STREAM_VELOCITY);
    for v in parcels.velocity.iter_mut() {
        *v = random.unit_vector::<D>().map(|c| speed * c);
    }
    let total_mass: f64 = parcels.mass.iter().sum();
    let momentum = parcels.momentum();
    for v in parcels.velocity.iter_mut() {
        for k in 0..D {
            v[k] -= momentum[k] / total_mass;
        }
    }
}

/// Sizes and material of the binary-collision test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Collision {
    /// The smaller diameter (parcels 0 and 2) (m).
    pub d_small: f64,
    /// The larger diameter (parcel 1) (m).
    pub d_large: f64,
    /// Real particle diameter carried for drag (m).
    pub d_p: f64,
    /// Material density (kg/m³).
    pub rho_p: f64,
    /// How mass follows from diameter.
    pub mass_model: MassModel,
    /// Relative speed of the pair, and the speed onto the wall (m/s).
    pub speed: f64,
}

/// Parcel 0 (small) and parcel 1 (large) head-on at the centre of a box of `extent` with
/// zero total momentum and relative speed `speed`; parcel 2 (small) moving at that speed
/// onto the wall at x = 0. Each starts a thousandth of the small diameter from contact.
pub fn binary_collision<const D: usize>(c: &Collision, extent: [f64; D]) -> Parcels<D> {
    let (m0, m1) = (
        c.mass_model.mass(c.d_small, c.rho_p),
        c.mass_model.mass(c.d_large, c.rho_p),
    );
    let speed = c.speed;
    let gap = 1e-3 * c.d_small;
    let mut centre: [f64; D] = std::array::from_fn(|k| if k == 0 { 0.0 } else { 0.5 * extent[k] });
    let along = |x: f64, centre: &mut [f64; D]| {
        centre[0] = x;
        *centre
    };
    let velocity = |u: f64| -> [f64; D] { std::array::from_fn(|k| if k == 0 { u } else { 0.0 }) };
    let mut parcels = Parcels::new();
    let middle = 0.5 * extent[0];
    let half_contact = 0.25 * (c.d_small + c.d_large) + 0.5 * gap;
    parcels.push(
        along(middle - half_contact, &mut centre),
        velocity(speed * m1 / (m0 + m1)),
        c.d_small,
        m0,
        c.d_p,
    );
    parcels.push(
        along(middle + half_contact, &mut centre),
        velocity(-speed * m0 / (m0 + m1)),
        c.d_large,
        m1,
        c.d_p,
    );
    parcels.push(
        along(0.5 * c.d_small + gap, &mut centre),
        velocity(-speed),
        c.d_small,
        m0,
        c.d_p,
    );
    parcels
}
