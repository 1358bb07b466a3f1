//! Contact and wall accelerations of every parcel (the hot kernel), and the elastic energy.

use rayon::prelude::*;

use super::boundary::Domain;
use super::cell_list::{CHUNK, NeighbourList};
use super::contact::{ContactLaw, reduced_mass};
use super::store::Parcels;

/// Sets `parcels.acceleration` to Σ_j F_ij/m_i plus the wall forces, from positions and
/// (half-step) velocities; returns the largest overlap relative to the smaller diameter
/// of its pair (the parcel's own diameter against a wall).
///
/// Each parcel sums its own neighbours in list order, so the result does not depend on
/// the number of threads. On x86-64 with AVX2 and FMA the same source is compiled a
/// second time for those instructions and picked at run time.
pub fn contact_accelerations<const D: usize>(
    parcels: &mut Parcels<D>,
    neighbours: &NeighbourList,
    law: &ContactLaw,
    domain: &Domain<D>,
) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU supports the features the function is compiled for.
            return unsafe { accelerations_avx2(parcels, neighbours, law, domain) };
        }
    }
    accelerations_portable(parcels, neighbours, law, domain)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn accelerations_avx2<const D: usize>(
    parcels: &mut Parcels<D>,
    neighbours: &NeighbourList,
    law: &ContactLaw,
    domain: &Domain<D>,
) -> f64 {
    accelerations_portable(parcels, neighbours, law, domain)
}

#[inline(always)]
fn accelerations_portable<const D: usize>(
    parcels: &mut Parcels<D>,
    neighbours: &NeighbourList,
    law: &ContactLaw,
    domain: &Domain<D>,
) -> f64 {
    let Parcels { position, velocity, acceleration, diameter, mass, .. } = parcels;
    let (position, velocity, diameter, mass) = (&*position, &*velocity, &*diameter, &*mass);
    acceleration
        .par_chunks_mut(CHUNK)
        .enumerate()
        .map(|(chunk, out)| {
            let mut max_overlap_rel = 0.0f64;
            for (offset, a) in out.iter_mut().enumerate() {
                let i = chunk * CHUNK + offset;
                let (xi, vi, di, mi) = (position[i], velocity[i], diameter[i], mass[i]);
                let mut force = [0.0; D];
                for &j in neighbours.of(i) {
                    let j = j as usize;
                    let mut separation = [0.0; D];
                    for k in 0..D {
                        separation[k] = xi[k] - position[j][k];
                    }
                    domain.minimum_image(&mut separation);
                    let r2: f64 = separation.iter().map(|s| s * s).sum();
                    let contact = 0.5 * (di + diameter[j]);
                    if r2 >= contact * contact {
                        continue;
                    }
                    let distance = r2.sqrt();
                    let overlap = contact - distance;
                    let mut normal = [0.0; D];
                    if distance > 0.0 {
                        for k in 0..D {
                            normal[k] = separation[k] / distance;
                        }
                    } else {
                        // Coincident centres: push apart along x (ids order the pair).
                        normal[0] = if i < j { 1.0 } else { -1.0 };
                    }
                    let mut normal_velocity = 0.0;
                    for k in 0..D {
                        normal_velocity += (vi[k] - velocity[j][k]) * normal[k];
                    }
                    let magnitude =
                        law.normal_force(overlap, normal_velocity, reduced_mass(mi, mass[j]));
                    for k in 0..D {
                        force[k] += magnitude * normal[k];
                    }
                    max_overlap_rel = max_overlap_rel.max(overlap / di.min(diameter[j]));
                }
                for wall in &domain.walls {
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
