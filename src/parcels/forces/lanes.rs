//! The pair loop of four parcels at once, one parcel per AVX2 lane (x86-64 with AVX2).
//!
//! Each lane runs its own parcel's list entries in list order, with the operations of the
//! scalar loop ([`Kernel::pair_forces`]) in the same order and no fused multiply-add, so
//! every force has the same bits. A lane whose list is shorter than the group's longest
//! runs on masked. Nothing branches on a contact, and the square root and the divisions of
//! four pairs share one instruction each. The neighbours' data are read by plain loads into
//! the lanes: AVX2 gathers were slower (docs/performance.md).

use std::arch::x86_64::*;

use super::Kernel;

/// Parcels per group: the f64 lanes of an AVX2 register.
pub(super) const LANES: usize = 4;

/// What a group's pair loop gives each of its parcels.
pub(super) struct GroupForces<const D: usize> {
    /// Σ_j F_ij of each parcel (N).
    pub force: [[f64; D]; LANES],
    /// Contacts of each parcel (capped at 255).
    pub contacts: [u8; LANES],
}

/// The four values at `base + index[l] * stride` in the lanes (a macro: a closure would not
/// inherit the caller's AVX2).
macro_rules! load {
    ($base:expr, $index:expr, $stride:expr) => {
        _mm256_setr_pd(
            *$base.add($index[0] * $stride),
            *$base.add($index[1] * $stride),
            *$base.add($index[2] * $stride),
            *$base.add($index[3] * $stride),
        )
    };
}

impl<const D: usize> Kernel<'_, D> {
    /// Σ_j F_ij of parcels `first` … `first` + 3, each as [`Kernel::pair_forces`] gives it,
    /// bit for bit, with their contacts; raises `max_overlap_rel` to the largest overlap
    /// relative to the smaller diameter of its pair.
    ///
    /// # Safety
    /// The CPU must support AVX2 (the caller is compiled with it), and parcels `first` …
    /// `first` + 3 must exist.
    #[inline(always)]
    pub(super) unsafe fn group_pair_forces(
        &self,
        first: usize,
        max_overlap_rel: &mut f64,
    ) -> GroupForces<D> {
        let start = &self.neighbours.start[first..=first + LANES];
        let begin: [usize; LANES] = std::array::from_fn(|l| start[l] as usize);
        let listed: [usize; LANES] = std::array::from_fn(|l| (start[l + 1] - start[l]) as usize);
        let longest = listed.iter().copied().max().unwrap_or(0);
        let own: [usize; LANES] = std::array::from_fn(|l| first + l);
        let position = self.position.as_ptr().cast::<f64>();
        let velocity = self.velocity.as_ptr().cast::<f64>();
        let diameter = self.diameter.as_ptr();
        // SAFETY (for the loads below): the group's parcels exist, every list entry below
        // `start[i + 1]` exists and names a parcel; a lane past its list reads its own parcel.
        unsafe {
            let zero = _mm256_setzero_pd();
            let (mut xi, mut vi) = ([zero; D], [zero; D]);
            let (mut length, mut inverse_length) = ([zero; D], [zero; D]);
            for k in 0..D {
                xi[k] = load!(position.add(k), own, D);
                vi[k] = load!(velocity.add(k), own, D);
                length[k] = _mm256_set1_pd(self.images.length[k]);
                inverse_length[k] = _mm256_set1_pd(self.images.inverse[k]);
            }
            let di = load!(diameter, own, 1);
            let stiffness = _mm256_set1_pd(self.law.stiffness);
            let floor = _mm256_set1_pd(self.law.force_floor());
            let half = _mm256_set1_pd(0.5);
            let one = _mm256_set1_pd(1.0);
            let tiny = _mm256_set1_pd(f64::MIN_POSITIVE);
            let mut force = [zero; D];
            let mut contacts = _mm256_setzero_si256();
            let mut worst = zero;
            for entry in 0..longest {
                let mut j = own;
                let mut gamma = [0.0; LANES];
                let mut active = [0i64; LANES];
                for l in 0..LANES {
                    if entry < listed[l] {
                        let at = begin[l] + entry;
                        j[l] = *self.neighbours.index.get_unchecked(at) as usize;
                        gamma[l] = *self.damping.get_unchecked(at);
                        active[l] = -1;
                    }
                }
                let active = _mm256_castsi256_pd(_mm256_loadu_si256(active.as_ptr().cast()));
                let gamma = _mm256_loadu_pd(gamma.as_ptr());
                let mut separation = [zero; D];
                for k in 0..D {
                    let s = _mm256_sub_pd(xi[k], load!(position.add(k), j, D));
                    let image = _mm256_round_pd::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(
                        _mm256_mul_pd(s, inverse_length[k]),
                    );
                    separation[k] = _mm256_sub_pd(s, _mm256_mul_pd(length[k], image));
                }
                let mut r2 = _mm256_mul_pd(separation[0], separation[0]);
                for s in &separation[1..] {
                    r2 = _mm256_add_pd(r2, _mm256_mul_pd(*s, *s));
                }
                let dj = load!(diameter, j, 1);
                let contact = _mm256_mul_pd(half, _mm256_add_pd(di, dj));
                let touching = _mm256_and_pd(
                    active,
                    _mm256_cmp_pd::<_CMP_LT_OQ>(r2, _mm256_mul_pd(contact, contact)),
                );
                let distance = _mm256_sqrt_pd(r2);
                let overlap = _mm256_sub_pd(contact, distance);
                // coincident centres (distance 0) get no force rather than a NaN
                let nonzero =
                    _mm256_blendv_pd(distance, tiny, _mm256_cmp_pd::<_CMP_LT_OQ>(distance, tiny));
                let inverse = _mm256_div_pd(one, nonzero);
                let mut normal_velocity = zero;
                for k in 0..D {
                    let relative = _mm256_sub_pd(vi[k], load!(velocity.add(k), j, D));
                    normal_velocity =
                        _mm256_add_pd(normal_velocity, _mm256_mul_pd(relative, separation[k]));
                }
                normal_velocity = _mm256_mul_pd(normal_velocity, inverse);
                // Eq. 9-10, clipped at the floor as ContactLaw::clip does
                let magnitude = _mm256_sub_pd(
                    _mm256_mul_pd(stiffness, overlap),
                    _mm256_mul_pd(gamma, normal_velocity),
                );
                let below = _mm256_cmp_pd::<_CMP_LT_OQ>(magnitude, floor);
                let magnitude = _mm256_mul_pd(_mm256_blendv_pd(magnitude, floor, below), inverse);
                for k in 0..D {
                    let sum = _mm256_add_pd(force[k], _mm256_mul_pd(magnitude, separation[k]));
                    force[k] = _mm256_blendv_pd(force[k], sum, touching);
                }
                // the exact maximum of overlap/smaller over the touching pairs
                let smaller = _mm256_blendv_pd(di, dj, _mm256_cmp_pd::<_CMP_LT_OQ>(dj, di));
                worst = _mm256_max_pd(
                    worst,
                    _mm256_and_pd(touching, _mm256_div_pd(overlap, smaller)),
                );
                contacts = _mm256_sub_epi64(contacts, _mm256_castpd_si256(touching));
            }
            let mut lanes = [[0.0; LANES]; D];
            for k in 0..D {
                _mm256_storeu_pd(lanes[k].as_mut_ptr(), force[k]);
            }
            let mut worst_lanes = [0.0; LANES];
            _mm256_storeu_pd(worst_lanes.as_mut_ptr(), worst);
            let mut counted = [0i64; LANES];
            _mm256_storeu_si256(counted.as_mut_ptr().cast(), contacts);
            for w in worst_lanes {
                if w > *max_overlap_rel {
                    *max_overlap_rel = w;
                }
            }
            GroupForces {
                force: std::array::from_fn(|l| std::array::from_fn(|k| lanes[k][l])),
                contacts: counted.map(|c| c.min(i64::from(u8::MAX)) as u8),
            }
        }
    }
}
