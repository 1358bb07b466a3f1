//! Contact and wall accelerations of every parcel (the hot kernel), and the elastic energy.

use rayon::prelude::*;

use super::boundary::{Domain, Wall};
use super::cell_list::{CHUNK, NeighbourList};
use super::contact::{ContactLaw, reduced_mass};
use super::forcing::ChunkForcing;
use super::store::{Parcels, gather};

#[cfg(target_arch = "x86_64")]
mod lanes;

/// Damping coefficient γ_n(m*_ij) of every neighbour-list entry, aligned with
/// `neighbours.index`: computed once per list build, so the force loop needs no
/// square root or division for it.
pub fn pair_damping<const D: usize>(
    parcels: &Parcels<D>,
    neighbours: &NeighbourList,
    law: &ContactLaw,
) -> Vec<f64> {
    let mass = &parcels.mass;
    let chunks: Vec<Vec<f64>> = (0..parcels.len())
        .into_par_iter()
        .step_by(CHUNK)
        .map(|first| {
            let last = (first + CHUNK).min(mass.len());
            let mut damping = Vec::new();
            for i in first..last {
                for &j in neighbours.of(i) {
                    damping.push(law.damping(reduced_mass(mass[i], mass[j as usize])));
                }
            }
            damping
        })
        .collect();
    chunks.concat()
}

/// The periodic lengths as plain values, so the hot loop keeps them in registers.
/// Non-periodic axes have length and inverse 0, which makes the image shift vanish.
#[derive(Clone, Copy)]
struct Images<const D: usize> {
    length: [f64; D],
    inverse: [f64; D],
}

impl<const D: usize> Images<D> {
    fn of(domain: &Domain<D>) -> Self {
        let length: [f64; D] = std::array::from_fn(|k| {
            if domain.periodic[k] {
                domain.length(k)
            } else {
                0.0
            }
        });
        Self {
            length,
            inverse: length.map(|l| if l > 0.0 { 1.0 / l } else { 0.0 }),
        }
    }

    /// Shortest image, branch-free: s − L·round(s/L) (one rounding instruction with SSE4.1).
    #[inline(always)]
    fn apply(&self, s: &mut [f64; D]) {
        for k in 0..D {
            s[k] -= self.length[k] * (s[k] * self.inverse[k]).round_ties_even();
        }
    }
}

/// How each parcel runs its pair loop. Both ways give the same bits; they differ in speed
/// only. Where most listed neighbours touch (a compacted bed), every entry is evaluated
/// and the non-touching ones are masked out: the contact test then costs no mispredicted
/// branch, whose flush comes late (after the neighbour's position arrives) and stalls the
/// square-root and division chains of the pairs before it. Where few touch (a loose bed),
/// the branch skips the square root and division of the rest. A parcel's choice follows
/// its number of contacts at the previous evaluation (kept through neighbour rebuilds).
#[derive(Clone, Debug, Default)]
pub(crate) struct PairLoops {
    /// Contacts of each parcel at the last evaluation, in storage order (capped at 255).
    contacts: Vec<u8>,
}

impl PairLoops {
    /// Reorders as [`Parcels::permute`] reorders the parcels.
    pub(crate) fn permute(&mut self, order: &[u32]) {
        if self.contacts.len() == order.len() {
            gather(&mut self.contacts, order);
        }
    }
}

/// A parcel runs masked when it had at least this fraction of its listed neighbours in
/// contact at the previous evaluation. On the full-size 2D shock-tube case, from 1/2 the
/// whole run took 0.81-0.84 of the branching loop's time (paired runs); from 3/4 the plug gains less, and
/// masking every parcel doubles the loose bed's cost (docs/performance.md).
const MASKED_FROM: f64 = 0.5;

/// 1 − 4 ulp of 1: a pair whose overlap/smaller diameter exceeds the running maximum m has
/// an overlap above this × m × smaller, whatever the roundings.
const NEAR_MAXIMUM: f64 = 1.0 - 2.0 * f64::EPSILON;

/// Sets `parcels.acceleration` to Σ_j F_ij/m_i plus the wall forces plus `forcing` (one
/// per chunk of [`CHUNK`] parcels, counted over `tau`), from positions and (half-step)
/// velocities; returns the largest overlap relative to the smaller diameter of its pair
/// (the parcel's own diameter against a wall). `damping` is [`pair_damping`] of the same
/// list; `loops` picks each parcel's pair loop and is updated for the next call.
///
/// Each parcel sums its own neighbours in list order, so the result does not depend on
/// the number of threads. On x86-64 with AVX2 and FMA (and AVX-512 where the CPU has it),
/// each chunk runs the same source compiled for those instructions, the pair loops of a
/// mostly-touching group in the lanes of a register ([`lanes`]), with the same bits (picked
/// at run time; a closure does not inherit a function's target features, so the dispatch
/// sits inside the parallel loop).
#[allow(clippy::too_many_arguments)]
pub(crate) fn accelerate<const D: usize, F: ChunkForcing<D>>(
    parcels: &mut Parcels<D>,
    neighbours: &NeighbourList,
    damping: &[f64],
    law: &ContactLaw,
    domain: &Domain<D>,
    forcing: impl IndexedParallelIterator<Item = F>,
    tau: f64,
    loops: &mut PairLoops,
) -> f64 {
    let kernel = Kernel {
        position: &parcels.position,
        velocity: &parcels.velocity,
        diameter: &parcels.diameter,
        mass: &parcels.mass,
        neighbours,
        damping,
        law,
        walls: &domain.walls,
        images: Images::of(domain),
        tau,
    };
    #[cfg(target_arch = "x86_64")]
    let fast =
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma");
    #[cfg(target_arch = "x86_64")]
    let fast512 = fast && std::arch::is_x86_feature_detected!("avx512f");
    loops.contacts.resize(parcels.len(), 0);
    parcels
        .acceleration
        .par_chunks_mut(CHUNK)
        .zip(loops.contacts.par_chunks_mut(CHUNK))
        .zip(forcing)
        .enumerate()
        .map(|(chunk, ((out, contacts), mut forcing))| {
            #[cfg(target_arch = "x86_64")]
            if fast512 {
                // SAFETY: the CPU supports the features the function is compiled for.
                return unsafe { kernel.chunk_avx512(chunk * CHUNK, out, contacts, &mut forcing) };
            }
            #[cfg(target_arch = "x86_64")]
            if fast {
                // SAFETY: the CPU supports the features the function is compiled for.
                return unsafe { kernel.chunk_avx2(chunk * CHUNK, out, contacts, &mut forcing) };
            }
            kernel.chunk(chunk * CHUNK, out, contacts, &mut forcing)
        })
        .reduce(|| 0.0, f64::max)
}

/// A [`Kernel::chunk_in_lanes`] compiled for the instructions `features`, with the lanes `L`.
macro_rules! chunk_for {
    ($(#[$doc:meta])* $name:ident, $features:literal, $lanes:ty) => {
        $(#[$doc])*
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $features)]
        unsafe fn $name<F: ChunkForcing<D>>(
            &self,
            first: usize,
            out: &mut [[f64; D]],
            contacts: &mut [u8],
            forcing: &mut F,
        ) -> f64 {
            // SAFETY: compiled for the lanes' instructions.
            unsafe { self.chunk_in_lanes::<$lanes, F>(first, out, contacts, forcing) }
        }
    };
}

/// Read-only inputs of the force pass.
struct Kernel<'a, const D: usize> {
    position: &'a [[f64; D]],
    velocity: &'a [[f64; D]],
    diameter: &'a [f64],
    mass: &'a [f64],
    neighbours: &'a NeighbourList,
    damping: &'a [f64],
    law: &'a ContactLaw,
    walls: &'a [Wall],
    images: Images<D>,
    tau: f64,
}

impl<const D: usize> Kernel<'_, D> {
    chunk_for! {
        /// [`Kernel::chunk`] compiled for AVX2 and FMA, the pair loops of four parcels at a
        /// time in the lanes of a register ([`lanes`]; the same bits).
        chunk_avx2, "avx2,fma", lanes::Avx2
    }

    chunk_for! {
        /// The same with AVX-512, eight parcels at a time.
        chunk_avx512, "avx512f,avx2,fma", lanes::Avx512
    }

    /// [`Kernel::chunk`] with the pair loops of each group of `L::LANES` parcels in the
    /// lanes of a register where one of them runs masked, the rest one by one.
    ///
    /// # Safety
    /// The caller is compiled for L's instructions.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn chunk_in_lanes<L: lanes::Lanes, F: ChunkForcing<D>>(
        &self,
        first: usize,
        out: &mut [[f64; D]],
        contacts: &mut [u8],
        forcing: &mut F,
    ) -> f64 {
        let mut max_overlap_rel = 0.0f64;
        let grouped = out.len() / L::LANES * L::LANES;
        for group in (0..grouped).step_by(L::LANES) {
            let parcels = group..group + L::LANES;
            if !parcels
                .clone()
                .any(|offset| self.runs_masked(first + offset, contacts[offset]))
            {
                // a loose group: the branch skips the square root and division of the pairs
                // that do not touch, which the lanes would compute
                self.one_by_one(first, parcels, out, contacts, forcing, &mut max_overlap_rel);
                continue;
            }
            // SAFETY: compiled for L, and the group's parcels exist.
            let forces =
                unsafe { self.group_pair_forces::<L>(first + group, &mut max_overlap_rel) };
            for lane in 0..L::LANES {
                let offset = group + lane;
                contacts[offset] = forces.contacts[lane];
                self.finish_parcel(
                    first,
                    offset,
                    forces.force[lane],
                    &mut out[offset],
                    forcing,
                    &mut max_overlap_rel,
                );
            }
        }
        let rest = grouped..out.len();
        self.one_by_one(first, rest, out, contacts, forcing, &mut max_overlap_rel);
        max_overlap_rel
    }

    /// Accelerations of parcels first.. into `out`; the largest relative overlap. Each
    /// parcel's pair loop is masked or branching by its `contacts` of the last call
    /// ([`PairLoops`]), which it replaces.
    #[inline(always)]
    fn chunk<F: ChunkForcing<D>>(
        &self,
        first: usize,
        out: &mut [[f64; D]],
        contacts: &mut [u8],
        forcing: &mut F,
    ) -> f64 {
        let mut max_overlap_rel = 0.0f64;
        let all = 0..out.len();
        self.one_by_one(first, all, out, contacts, forcing, &mut max_overlap_rel);
        max_overlap_rel
    }

    /// [`Kernel::parcel`] for each of the chunk's parcels `offsets`, in order.
    #[inline(always)]
    fn one_by_one<F: ChunkForcing<D>>(
        &self,
        first: usize,
        offsets: std::ops::Range<usize>,
        out: &mut [[f64; D]],
        contacts: &mut [u8],
        forcing: &mut F,
        max_overlap_rel: &mut f64,
    ) {
        for offset in offsets {
            let (a, contacts) = (&mut out[offset], &mut contacts[offset]);
            self.parcel(first, offset, a, contacts, forcing, max_overlap_rel);
        }
    }

    /// The acceleration of parcel `first + offset` (offset in its chunk) into `a`, its pair
    /// loop masked or branching by its `contacts` of the last call, which it replaces.
    #[inline(always)]
    fn parcel<F: ChunkForcing<D>>(
        &self,
        first: usize,
        offset: usize,
        a: &mut [f64; D],
        contacts: &mut u8,
        forcing: &mut F,
        max_overlap_rel: &mut f64,
    ) {
        let i = first + offset;
        let begin = self.neighbours.start[i] as usize;
        let end = self.neighbours.start[i + 1] as usize;
        let force = if self.runs_masked(i, *contacts) {
            self.pair_forces::<true>(i, begin..end, contacts, max_overlap_rel)
        } else {
            self.pair_forces::<false>(i, begin..end, contacts, max_overlap_rel)
        };
        self.finish_parcel(first, offset, force, a, forcing, max_overlap_rel);
    }

    /// Whether parcel i runs its pair loop masked: it had at least [`MASKED_FROM`] of its
    /// listed neighbours in contact (`contacts`) at the last evaluation.
    #[inline(always)]
    fn runs_masked(&self, i: usize, contacts: u8) -> bool {
        let listed = self.neighbours.start[i + 1] - self.neighbours.start[i];
        f64::from(contacts) >= MASKED_FROM * f64::from(listed)
    }

    /// Adds the walls' forces (and their overlaps to `max_overlap_rel`) and the forcing to
    /// the pair `force` of parcel `first + offset` and writes its acceleration into `a`.
    #[inline(always)]
    fn finish_parcel<F: ChunkForcing<D>>(
        &self,
        first: usize,
        offset: usize,
        mut force: [f64; D],
        a: &mut [f64; D],
        forcing: &mut F,
        max_overlap_rel: &mut f64,
    ) {
        let i = first + offset;
        let (xi, vi, di, mi) = (
            self.position[i],
            self.velocity[i],
            self.diameter[i],
            self.mass[i],
        );
        for wall in self.walls.iter() {
            let overlap = 0.5 * di - wall.distance(xi[wall.axis]);
            if overlap > 0.0 {
                let normal_velocity = wall.normal_sign * (vi[wall.axis] - wall.velocity);
                let magnitude = self.law.normal_force(overlap, normal_velocity, mi);
                force[wall.axis] += wall.normal_sign * magnitude;
                *max_overlap_rel = max_overlap_rel.max(overlap / di);
            }
        }
        let inverse_mass = 1.0 / mi;
        for k in 0..D {
            a[k] = force[k] * inverse_mass;
        }
        forcing.apply(offset, a, vi, mi, self.tau);
    }

    /// Σ_j F_ij over parcel i's list entries `entries`, every entry evaluated and the
    /// non-touching masked out (`MASKED`) or skipped by a branch; counts the contacts
    /// into `contacts` and raises `max_overlap_rel`.
    #[inline(always)]
    fn pair_forces<const MASKED: bool>(
        &self,
        i: usize,
        entries: std::ops::Range<usize>,
        contacts: &mut u8,
        max_overlap_rel: &mut f64,
    ) -> [f64; D] {
        let Kernel {
            position,
            velocity,
            diameter,
            neighbours,
            damping,
            law,
            images,
            ..
        } = self;
        let stiffness = law.stiffness;
        let (xi, vi, di) = (position[i], velocity[i], diameter[i]);
        let mut force = [0.0; D];
        let mut touching_count = 0u32;
        for (&j, &gamma) in neighbours.index[entries.clone()]
            .iter()
            .zip(&damping[entries])
        {
            let j = j as usize;
            let mut separation = [0.0; D];
            for k in 0..D {
                separation[k] = xi[k] - position[j][k];
            }
            images.apply(&mut separation);
            let r2: f64 = separation.iter().map(|s| s * s).sum();
            let dj = diameter[j];
            let contact = 0.5 * (di + dj);
            let touching = r2 < contact * contact;
            if !MASKED && !touching {
                continue;
            }
            touching_count += u32::from(touching);
            let distance = r2.sqrt();
            let overlap = contact - distance;
            // Coincident centres (distance 0) get no force rather than a NaN.
            let nonzero = if distance < f64::MIN_POSITIVE {
                f64::MIN_POSITIVE
            } else {
                distance
            };
            let inverse = 1.0 / nonzero;
            let mut normal_velocity = 0.0;
            for k in 0..D {
                normal_velocity += (vi[k] - velocity[j][k]) * separation[k];
            }
            normal_velocity *= inverse;
            // Eq. 9-10 with the pair's γ_n (clipped at the floor: −∞, or 0 without tension),
            // divided by |x_i − x_j| to scale the separation.
            let magnitude = law.clip(stiffness * overlap - gamma * normal_velocity) * inverse;
            for k in 0..D {
                let sum = force[k] + magnitude * separation[k];
                force[k] = if touching { sum } else { force[k] };
            }
            // The maximum of overlap/smaller, whatever the order of the pairs (as the lanes
            // take it): the product is a cheap filter, a margin of 4 ulp below the maximum so
            // that it passes every pair whose quotient could exceed it. A non-touching pair
            // has overlap ≤ 0 and never raises the maximum.
            let smaller = if dj < di { dj } else { di };
            if overlap > NEAR_MAXIMUM * *max_overlap_rel * smaller {
                let relative = overlap / smaller;
                if relative > *max_overlap_rel {
                    *max_overlap_rel = relative;
                }
            }
        }
        *contacts = touching_count.min(u32::from(u8::MAX)) as u8;
        force
    }
}

/// Elastic energy Σ k_n δ²/2 over overlapping pairs and wall contacts (J).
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

#[cfg(test)]
mod tests {
    use super::super::cell_list::CellGrid;
    use super::super::forcing::Damped;
    use super::super::random::Random;
    use super::*;

    /// Parcels of U(0.5, 1) mm at random in a box with walls on axis 0 and periodic axes
    /// beyond, dense enough that most have several contacts and some none.
    fn dense_bed<const D: usize>(count: usize, speed: f64) -> (Parcels<D>, Domain<D>) {
        let mut periodic = [true; D];
        periodic[0] = false;
        let side = 0.75e-3 * (count as f64 * 0.9).powf(1.0 / D as f64);
        let domain = Domain::with_walls([side; D], periodic);
        let mut random = Random::new(7, 3);
        let mut parcels = Parcels::new();
        for _ in 0..count {
            let position = std::array::from_fn(|_| random.uniform_in(0.0, side));
            let velocity = std::array::from_fn(|_| random.uniform_in(-speed, speed));
            let d = random.uniform_in(0.5e-3, 1e-3);
            parcels.push(position, velocity, d, 2500.0 * d * d * d, d);
        }
        (parcels, domain)
    }

    /// What one pass of the kernel gives: the largest relative overlap, the accelerations
    /// and the contacts counted.
    type Pass<const D: usize> = (f64, Vec<[f64; D]>, Vec<u8>);

    /// One pass of the kernel over a dense bed (1501 parcels: a chunk not a multiple of four)
    /// for each contact law, with and without tension, and for two speeds: 1 m/s, where the
    /// spring dominates the pair force, and 1 km/s, where the dashpot is of its size (so
    /// the last bit of either term shows in the sum): `run(kernel, n)` gives the pass.
    fn on_dense_bed<const D: usize>(
        mut run: impl FnMut(&Kernel<D>, usize) -> Pass<D>,
    ) -> Vec<Pass<D>> {
        let mut passes = Vec::new();
        for (speed, law) in [1.0, 1e3].into_iter().flat_map(|speed| {
            [
                ContactLaw::new(2.25e7, 0.6),
                ContactLaw::without_tension(2.25e7, 0.6),
            ]
            .map(|law| (speed, law))
        }) {
            let (parcels, domain) = dense_bed::<D>(1501, speed);
            let mut parcels = parcels;
            let grid = CellGrid::new(&domain, 1.1e-3, 4 * parcels.len());
            let (neighbours, _) = NeighbourList::build(&mut parcels, &domain, &grid, 1e-4);
            let damping = pair_damping(&parcels, &neighbours, &law);
            let kernel = Kernel {
                position: &parcels.position,
                velocity: &parcels.velocity,
                diameter: &parcels.diameter,
                mass: &parcels.mass,
                neighbours: &neighbours,
                damping: &damping,
                law: &law,
                walls: &domain.walls,
                images: Images::of(&domain),
                tau: 1e-8,
            };
            let pass = run(&kernel, parcels.len());
            assert!(pass.0 > 0.05, "the bed overlaps: {}", pass.0);
            let touching = pass.2.iter().filter(|&&c| c > 0).count();
            assert!(touching > parcels.len() / 2 && touching < parcels.len());
            let contacts: usize = pass.2.iter().map(|&c| usize::from(c)).sum();
            assert!(
                contacts < neighbours.index.len(),
                "listed pairs that do not touch"
            );
            passes.push(pass);
        }
        passes
    }

    /// The scalar kernel, every parcel's loop masked (`contacts` 255) or branching (0).
    fn scalar<const D: usize>(contacts: u8) -> impl FnMut(&Kernel<D>, usize) -> Pass<D> {
        move |kernel, n| {
            let (mut a, mut counted) = (vec![[0.0; D]; n], vec![contacts; n]);
            let worst = kernel.chunk(0, &mut a, &mut counted, &mut Damped(3.0));
            (worst, a, counted)
        }
    }

    fn assert_same<const D: usize>(left: &[Pass<D>], right: &[Pass<D>]) {
        for (l, r) in left.iter().zip(right) {
            assert_eq!(l.0.to_bits(), r.0.to_bits(), "the largest overlap");
            assert_eq!(l.2, r.2, "the same contacts counted");
            for (a, b) in l.1.iter().zip(&r.1) {
                for k in 0..D {
                    assert_eq!(a[k].to_bits(), b[k].to_bits());
                }
            }
        }
    }

    /// The masked and the branching pair loops give the same accelerations and the same
    /// largest overlap, bit for bit, with and without tension, in 2D and 3D: the choice
    /// between them ([`PairLoops`]) is one of speed only.
    fn masked_and_branching_agree<const D: usize>() {
        assert_same(
            &on_dense_bed::<D>(scalar(0)),
            &on_dense_bed::<D>(scalar(u8::MAX)),
        );
    }

    #[test]
    fn masked_and_branching_pair_loops_agree_bit_for_bit() {
        masked_and_branching_agree::<2>();
        masked_and_branching_agree::<3>();
    }

    /// The pair loops of four parcels in the lanes of an AVX2 register, and of eight in
    /// AVX-512 (every group in the lanes, the last parcels of 1501 alone), give the scalar
    /// loop's accelerations, contacts and largest overlap bit for bit, in 2D and 3D, with and
    /// without tension.
    #[cfg(target_arch = "x86_64")]
    fn lanes_and_scalar_agree<const D: usize>() {
        let avx2 = std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma");
        let detected = |feature: &str| match feature {
            "avx2" => avx2,
            _ => avx2 && std::arch::is_x86_feature_detected!("avx512f"),
        };
        let scalar = on_dense_bed::<D>(scalar(0));
        for feature in ["avx2", "avx512f"] {
            if !detected(feature) {
                eprintln!("no {feature} on this CPU: its lanes are not used, nor tested");
                continue;
            }
            let lanes = on_dense_bed::<D>(|kernel, n| {
                let (mut a, mut counted) = (vec![[0.0; D]; n], vec![u8::MAX; n]);
                let mut forcing = Damped(3.0);
                // SAFETY: the CPU has the features (tested above).
                let worst = unsafe {
                    match feature {
                        "avx2" => kernel.chunk_avx2(0, &mut a, &mut counted, &mut forcing),
                        _ => kernel.chunk_avx512(0, &mut a, &mut counted, &mut forcing),
                    }
                };
                (worst, a, counted)
            });
            assert_same(&scalar, &lanes);
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn lanes_and_scalar_pair_loops_agree_bit_for_bit() {
        lanes_and_scalar_agree::<2>();
        lanes_and_scalar_agree::<3>();
    }
}
