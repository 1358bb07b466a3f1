//! Contact and wall accelerations of every parcel (the hot kernel), and the elastic energy.

use rayon::prelude::*;

use super::boundary::Domain;
use super::cell_list::{CHUNK, NeighbourList};
use super::contact::{ContactLaw, reduced_mass};
use super::store::Parcels;

/// Damping coefficient γ_n(m*_ij) of every neighbour-list entry, aligned with
/// `neighbours.index`: computed once per list build, so the force loop needs no
/// square root or division for it.
pub fn pair_damping<const D: usize>(
    parcels: &Parcels<D>,
    neighbours: &NeighbourList,
    law: &ContactLaw,
) -> Vec<f64> {
    let mut damping = Vec::with_capacity(neighbours.index.len());
    for i in 0..parcels.len() {
        for &j in neighbours.of(i) {
            damping.push(law.damping(reduced_mass(parcels.mass[i], parcels.mass[j as usize])));
        }
    }
    damping
}

/// The periodic lengths as plain values, so the hot loop keeps them in registers.
#[derive(Clone, Copy)]
struct Images<const D: usize> {
    periodic: [bool; D],
    length: [f64; D],
    half: [f64; D],
}

impl<const D: usize> Images<D> {
    fn of(domain: &Domain<D>) -> Self {
        let length: [f64; D] = std::array::from_fn(|k| domain.length(k));
        Self { periodic: domain.periodic, length, half: length.map(|l| 0.5 * l) }
    }

    #[inline(always)]
    fn apply(&self, s: &mut [f64; D]) {
        for k in 0..D {
            if self.periodic[k] {
                if s[k] > self.half[k] {
                    s[k] -= self.length[k];
                } else if s[k] < -self.half[k] {
                    s[k] += self.length[k];
                }
            }
        }
    }
}

/// Sets `parcels.acceleration` to Σ_j F_ij/m_i plus the wall forces, from positions and
/// (half-step) velocities; returns the largest overlap relative to the smaller diameter
/// of its pair (the parcel's own diameter against a wall). `damping` is
/// [`pair_damping`] of the same list.
///
/// Each parcel sums its own neighbours in list order, so the result does not depend on
/// the number of threads. On x86-64 with AVX2 and FMA the same source is compiled a
/// second time for those instructions and picked at run time.
pub fn contact_accelerations<const D: usize>(
    parcels: &mut Parcels<D>,
    neighbours: &NeighbourList,
    damping: &[f64],
    law: &ContactLaw,
    domain: &Domain<D>,
) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU supports the features the function is compiled for.
            return unsafe { accelerations_avx2(parcels, neighbours, damping, law, domain) };
        }
    }
    accelerations_portable(parcels, neighbours, damping, law, domain)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn accelerations_avx2<const D: usize>(
    parcels: &mut Parcels<D>,
    neighbours: &NeighbourList,
    damping: &[f64],
    law: &ContactLaw,
    domain: &Domain<D>,
) -> f64 {
    accelerations_portable(parcels, neighbours, damping, law, domain)
}

#[inline(always)]
fn accelerations_portable<const D: usize>(
    parcels: &mut Parcels<D>,
    neighbours: &NeighbourList,
    damping: &[f64],
    law: &ContactLaw,
    domain: &Domain<D>,
) -> f64 {
    let Parcels { position, velocity, acceleration, diameter, mass, .. } = parcels;
    let (position, velocity, diameter, mass) = (&*position, &*velocity, &*diameter, &*mass);
    let images = Images::of(domain);
    let stiffness = law.stiffness;
    let walls = &domain.walls;
    acceleration
        .par_chunks_mut(CHUNK)
        .enumerate()
        .map(|(chunk, out)| {
            let mut max_overlap_rel = 0.0f64;
            for (offset, a) in out.iter_mut().enumerate() {
                let i = chunk * CHUNK + offset;
                let (xi, vi, di, mi) = (position[i], velocity[i], diameter[i], mass[i]);
                let mut force = [0.0; D];
                let first = neighbours.start[i] as usize;
                let last = neighbours.start[i + 1] as usize;
                for (&j, &gamma) in neighbours.index[first..last].iter().zip(&damping[first..last]) {
                    let j = j as usize;
                    let mut separation = [0.0; D];
                    for k in 0..D {
                        separation[k] = xi[k] - position[j][k];
                    }
                    images.apply(&mut separation);
                    let r2: f64 = separation.iter().map(|s| s * s).sum();
                    let dj = diameter[j];
                    let contact = 0.5 * (di + dj);
                    // Branch-free: about half the listed neighbours touch, so a branch on
                    // contact would be mispredicted often; the force is selected instead.
                    // Coincident centres (distance 0) get no force rather than a NaN.
                    if r2 >= contact * contact {
                        continue;
                    }
                    let distance = r2.sqrt();
                    let overlap = contact - distance;
                    let inverse = 1.0 / distance.max(f64::MIN_POSITIVE);
                    let mut normal_velocity = 0.0;
                    for k in 0..D {
                        normal_velocity += (vi[k] - velocity[j][k]) * separation[k];
                    }
                    normal_velocity *= inverse;
                    // Eq. 9-10 with the pair's γ_n, zero when apart.
                    let magnitude = if overlap > 0.0 {
                        (stiffness * overlap - gamma * normal_velocity) * inverse
                    } else {
                        0.0
                    };
                    for k in 0..D {
                        force[k] += magnitude * separation[k];
                    }
                    let smaller = di.min(dj);
                    if overlap > max_overlap_rel * smaller {
                        max_overlap_rel = overlap / smaller;
                    }
                }
                for wall in walls {
                    let overlap = 0.5 * di - wall.distance(xi[wall.axis]);
                    if overlap > 0.0 {
                        let normal_velocity = wall.normal_sign * (vi[wall.axis] - wall.velocity);
                        let magnitude = law.normal_force(overlap, normal_velocity, mi);
                        force[wall.axis] += wall.normal_sign * magnitude;
                        max_overlap_rel = max_overlap_rel.max(overlap / di);
                    }
                }
                let inverse_mass = 1.0 / mi;
                for k in 0..D {
                    a[k] = force[k] * inverse_mass;
                }
            }
            max_overlap_rel
        })
        .reduce(|| 0.0, f64::max)
}

/// Elastic energy Σ k_n δ²/2 over overlapping pairs and wall contacts [J].
pub fn elastic_energy<const D: usize>(
    parcels: &Parcels<D>,
    neighbours: &NeighbourList,
    law: &ContactLaw,
    domain: &Domain<D>,
) -> f64 {
    let mut energy = 0.0;
    for (i, j) in neighbours.pairs() {
        let mut separation = [0.0; D];
        for k in 0..D {
            separation[k] = parcels.position[i][k] - parcels.position[j][k];
        }
        domain.minimum_image(&mut separation);
        let distance = separation.iter().map(|s| s * s).sum::<f64>().sqrt();
        let overlap = 0.5 * (parcels.diameter[i] + parcels.diameter[j]) - distance;
        if overlap > 0.0 {
            energy += 0.5 * law.stiffness * overlap * overlap;
        }
    }
    for (x, d) in parcels.position.iter().zip(&parcels.diameter) {
        for wall in &domain.walls {
            let overlap = 0.5 * d - wall.distance(x[wall.axis]);
            if overlap > 0.0 {
                energy += 0.5 * law.stiffness * overlap * overlap;
            }
        }
    }
    energy
}
