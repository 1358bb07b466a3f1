//! Structure-of-arrays parcel store: one contiguous vector per field.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};
use serde_with::{As, Same};

/// How a parcel's mass follows from its diameter (`parcels.mass_model`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MassModel {
    /// ρ_p π d³/6: the paper's parcels are spheres (default, and the only choice in 3D).
    Sphere,
    /// ρ_p π d²/4 · h: a disc of thickness h (2D only).
    Disc {
        /// Disc thickness h (m).
        thickness: f64,
    },
}

impl MassModel {
    /// Mass (kg) of a parcel of diameter `d` (m) and material density `rho_p` (kg/m³).
    pub fn mass(self, d: f64, rho_p: f64) -> f64 {
        match self {
            Self::Sphere => rho_p * PI * d * d * d / 6.0,
            Self::Disc { thickness } => rho_p * PI * d * d / 4.0 * thickness,
        }
    }
}

/// Volume (3D) or area (2D) of the contact shape of diameter `d`: the measure that the
/// volume fraction counts (π d²/4 for discs in 2D, π d³/6 for spheres in 3D).
pub fn contact_measure<const D: usize>(d: f64) -> f64 {
    match D {
        1 => d,
        2 => PI * d * d / 4.0,
        _ => PI * d * d * d / 6.0,
    }
}

/// Reorders per-parcel `values` as [`Parcels::permute`] reorders the parcels: new entry k
/// is old entry `order[k]`.
pub(crate) fn gather<T: Copy>(values: &mut Vec<T>, order: &[u32]) {
    *values = order.iter().map(|&k| values[k as usize]).collect();
}

/// The parcels, one entry per parcel in every vector. The storage order changes when
/// the neighbour search sorts the parcels by cell; `id` keeps each parcel's identity.
/// A checkpoint stores them whole, in storage order (the neighbour list indexes it).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Parcels<const D: usize> {
    /// Identity, 0..N in creation order.
    pub id: Vec<u32>,
    /// Position x_i (m).
    #[serde(with = "As::<Vec<[Same; D]>>")]
    pub position: Vec<[f64; D]>,
    /// Velocity u_i (m/s).
    #[serde(with = "As::<Vec<[Same; D]>>")]
    pub velocity: Vec<[f64; D]>,
    /// Acceleration of the last force evaluation (m/s²) (contacts, walls and external).
    #[serde(with = "As::<Vec<[Same; D]>>")]
    pub acceleration: Vec<[f64; D]>,
    /// Parcel diameter d_i (m), used by contacts and volume fractions.
    pub diameter: Vec<f64>,
    /// Parcel mass m_i (kg).
    pub mass: Vec<f64>,
    /// Real particle diameter d_p (m), used by drag.
    pub particle_diameter: Vec<f64>,
}

impl<const D: usize> Parcels<D> {
    /// An empty store.
    pub fn new() -> Self {
        Self {
            id: Vec::new(),
            position: Vec::new(),
            velocity: Vec::new(),
            acceleration: Vec::new(),
            diameter: Vec::new(),
            mass: Vec::new(),
            particle_diameter: Vec::new(),
        }
    }

    /// Number of parcels.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// True when there are no parcels.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Appends a parcel at rest-free state (zero acceleration); its id is the current count.
    pub fn push(
        &mut self,
        position: [f64; D],
        velocity: [f64; D],
        diameter: f64,
        mass: f64,
        particle_diameter: f64,
    ) {
        self.id.push(self.id.len() as u32);
        self.position.push(position);
        self.velocity.push(velocity);
        self.acceleration.push([0.0; D]);
        self.diameter.push(diameter);
        self.mass.push(mass);
        self.particle_diameter.push(particle_diameter);
    }

    /// Checks that every field has one entry per parcel and that the ids are a permutation
    /// of 0..N (what a store read from a file must satisfy before it is indexed); an
    /// error says what is wrong.
    pub fn check(&self) -> Result<(), String> {
        let n = self.len();
        let lengths = [
            self.position.len(),
            self.velocity.len(),
            self.acceleration.len(),
            self.diameter.len(),
            self.mass.len(),
            self.particle_diameter.len(),
        ];
        if lengths.iter().any(|&l| l != n) {
            return Err("parcel fields of different lengths".into());
        }
        let mut seen = vec![false; n];
        for &id in &self.id {
            match seen.get_mut(id as usize) {
                Some(s) if !*s => *s = true,
                _ => return Err(format!("parcel id {id} repeated or out of range")),
            }
        }
        Ok(())
    }

    /// Reorders every field so that new index k holds old parcel `order[k]`.
    pub fn permute(&mut self, order: &[u32]) {
        gather(&mut self.id, order);
        gather(&mut self.position, order);
        gather(&mut self.velocity, order);
        gather(&mut self.acceleration, order);
        gather(&mut self.diameter, order);
        gather(&mut self.mass, order);
        gather(&mut self.particle_diameter, order);
    }

    /// Storage index of each id, `index[id] = k`: also the order that sorts by id.
    pub fn index_of_ids(&self) -> Vec<u32> {
        let mut index = vec![0; self.len()];
        for (k, &id) in self.id.iter().enumerate() {
            index[id as usize] = k as u32;
        }
        index
    }

    /// Total kinetic energy Σ m |u|²/2 (J), summed in storage order.
    pub fn kinetic_energy(&self) -> f64 {
        self.mass
            .iter()
            .zip(&self.velocity)
            .map(|(m, v)| 0.5 * m * v.iter().map(|c| c * c).sum::<f64>())
            .sum()
    }

    /// Total momentum Σ m u (kg m/s).
    pub fn momentum(&self) -> [f64; D] {
        let mut p = [0.0; D];
        for (m, v) in self.mass.iter().zip(&self.velocity) {
            for k in 0..D {
                p[k] += m * v[k];
            }
        }
        p
    }

    /// Total contact measure Σ π d²/4 (2D) or Σ π d³/6 (3D).
    pub fn solid_measure(&self) -> f64 {
        self.diameter.iter().map(|&d| contact_measure::<D>(d)).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_and_disc_masses() {
        // A 400 µm sphere of glass: 2500 π (4e-4)³/6 = 8.3776e-8 kg.
        assert!((MassModel::Sphere.mass(4e-4, 2500.0) - 8.377_580_4e-8).abs() < 1e-15);
        let disc = MassModel::Disc { thickness: 1e-3 };
        assert!((disc.mass(4e-4, 2500.0) - 2500.0 * PI * 4e-8 * 1e-3).abs() < 1e-18);
    }

    #[test]
    fn permute_keeps_fields_together() {
        let mut p = Parcels::<2>::new();
        for k in 0..4 {
            let x = k as f64;
            p.push([x, -x], [2.0 * x, 0.0], 1.0 + x, 10.0 + x, 0.1);
        }
        p.permute(&[2, 0, 3, 1]);
        assert_eq!(p.id, vec![2, 0, 3, 1]);
        for k in 0..4 {
            let x = p.id[k] as f64;
            assert_eq!(p.position[k], [x, -x]);
            assert_eq!(p.velocity[k][0], 2.0 * x);
            assert_eq!(p.diameter[k], 1.0 + x);
            assert_eq!(p.mass[k], 10.0 + x);
        }
        let index = p.index_of_ids();
        assert_eq!(index, vec![1, 3, 0, 2]);
    }
}
