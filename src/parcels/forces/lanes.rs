//! The pair loop of several parcels at once, one parcel per f64 lane of a vector register:
//! four with AVX2, eight with AVX-512 (x86-64).
//!
//! Each lane runs its own parcel's list entries in list order, with the operations of the
//! scalar loop ([`Kernel::pair_forces`]) in the same order and no fused multiply-add, so
//! every force has the same bits. A lane whose list is shorter than the group's longest
//! runs on masked. Nothing branches on a contact, and the square root and the divisions of
//! a group's pairs share one instruction each. The neighbours' data are read by plain loads
//! into the lanes: AVX2 gathers were slower (docs/performance.md).

use std::arch::x86_64::*;

use super::Kernel;

/// The most lanes of any [`Lanes`].
pub(super) const MAX_LANES: usize = 8;

/// A register of f64 lanes and its comparison masks: the operations the pair loop needs.
/// Every method is an intrinsic of the instruction set it names and must be called from a
/// function compiled for it (they are inlined there).
pub(super) trait Lanes: Copy {
    /// Lanes in a register.
    const LANES: usize;
    /// A lane-wise comparison's result.
    type Mask: Copy;
    unsafe fn splat(x: f64) -> Self;
    /// The lanes from `values[..LANES]`.
    unsafe fn from(values: &[f64; MAX_LANES]) -> Self;
    /// Lane l from `base + index[l] * stride`.
    unsafe fn gather(base: *const f64, index: &[usize; MAX_LANES], stride: usize) -> Self;
    unsafe fn store(self, out: &mut [f64; MAX_LANES]);
    unsafe fn add(self, other: Self) -> Self;
    unsafe fn sub(self, other: Self) -> Self;
    unsafe fn mul(self, other: Self) -> Self;
    unsafe fn div(self, other: Self) -> Self;
    unsafe fn sqrt(self) -> Self;
    /// Rounded to the nearest integer, ties to even.
    unsafe fn round(self) -> Self;
    unsafe fn max(self, other: Self) -> Self;
    /// self < other, false where either is NaN.
    unsafe fn less(self, other: Self) -> Self::Mask;
    /// The mask of the lanes whose bit is set in `bits`.
    unsafe fn lanes(bits: u8) -> Self::Mask;
    unsafe fn both(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// `on` where the mask is set, `off` elsewhere.
    unsafe fn select(mask: Self::Mask, on: Self, off: Self) -> Self;
}

/// Four lanes of AVX2.
#[derive(Clone, Copy)]
pub(super) struct Avx2(__m256d);

/// Eight lanes of AVX-512.
#[derive(Clone, Copy)]
pub(super) struct Avx512(__m512d);

impl Lanes for Avx2 {
    const LANES: usize = 4;
    type Mask = __m256d;
    #[inline(always)]
    unsafe fn splat(x: f64) -> Self {
        unsafe { Self(_mm256_set1_pd(x)) }
    }
    #[inline(always)]
    unsafe fn from(values: &[f64; MAX_LANES]) -> Self {
        unsafe { Self(_mm256_loadu_pd(values.as_ptr())) }
    }
    #[inline(always)]
    unsafe fn gather(base: *const f64, index: &[usize; MAX_LANES], stride: usize) -> Self {
        unsafe {
            Self(_mm256_setr_pd(
                *base.add(index[0] * stride),
                *base.add(index[1] * stride),
                *base.add(index[2] * stride),
                *base.add(index[3] * stride),
            ))
        }
    }
    #[inline(always)]
    unsafe fn store(self, out: &mut [f64; MAX_LANES]) {
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    unsafe fn add(self, other: Self) -> Self {
        unsafe { Self(_mm256_add_pd(self.0, other.0)) }
    }
    #[inline(always)]
    unsafe fn sub(self, other: Self) -> Self {
        unsafe { Self(_mm256_sub_pd(self.0, other.0)) }
    }
    #[inline(always)]
    unsafe fn mul(self, other: Self) -> Self {
        unsafe { Self(_mm256_mul_pd(self.0, other.0)) }
    }
    #[inline(always)]
    unsafe fn div(self, other: Self) -> Self {
        unsafe { Self(_mm256_div_pd(self.0, other.0)) }
    }
    #[inline(always)]
    unsafe fn sqrt(self) -> Self {
        unsafe { Self(_mm256_sqrt_pd(self.0)) }
    }
    #[inline(always)]
    unsafe fn round(self) -> Self {
        unsafe {
            Self(_mm256_round_pd::<
                { _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC },
            >(self.0))
        }
    }
    #[inline(always)]
    unsafe fn max(self, other: Self) -> Self {
        unsafe { Self(_mm256_max_pd(self.0, other.0)) }
    }
    #[inline(always)]
    unsafe fn less(self, other: Self) -> Self::Mask {
        unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, other.0) }
    }
    #[inline(always)]
    unsafe fn lanes(bits: u8) -> Self::Mask {
        let lane = |l: u8| if bits >> l & 1 == 1 { -1 } else { 0 };
        unsafe { _mm256_castsi256_pd(_mm256_setr_epi64x(lane(0), lane(1), lane(2), lane(3))) }
    }
    #[inline(always)]
    unsafe fn both(a: Self::Mask, b: Self::Mask) -> Self::Mask {
        unsafe { _mm256_and_pd(a, b) }
    }
    #[inline(always)]
    unsafe fn select(mask: Self::Mask, on: Self, off: Self) -> Self {
        unsafe { Self(_mm256_blendv_pd(off.0, on.0, mask)) }
    }
}

impl Lanes for Avx512 {
    const LANES: usize = 8;
    type Mask = __mmask8;
    #[inline(always)]
    unsafe fn splat(x: f64) -> Self {
        unsafe { Self(_mm512_set1_pd(x)) }
    }
    #[inline(always)]
    unsafe fn from(values: &[f64; MAX_LANES]) -> Self {
        unsafe { Self(_mm512_loadu_pd(values.as_ptr())) }
    }
    #[inline(always)]
    unsafe fn gather(base: *const f64, index: &[usize; MAX_LANES], stride: usize) -> Self {
        unsafe {
            Self(_mm512_setr_pd(
                *base.add(index[0] * stride),
                *base.add(index[1] * stride),
                *base.add(index[2] * stride),
                *base.add(index[3] * stride),
                *base.add(index[4] * stride),
                *base.add(index[5] * stride),
                *base.add(index[6] * stride),
                *base.add(index[7] * stride),
            ))
        }
    }
    #[inline(always)]
    unsafe fn store(self, out: &mut [f64; MAX_LANES]) {
        unsafe { _mm512_storeu_pd(out.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    unsafe fn add(self, other: Self) -> Self {
        unsafe { Self(_mm512_add_pd(self.0, other.0)) }
    }
    #[inline(always)]
    unsafe fn sub(self, other: Self) -> Self {
        unsafe { Self(_mm512_sub_pd(self.0, other.0)) }
    }
    #[inline(always)]
    unsafe fn mul(self, other: Self) -> Self {
        unsafe { Self(_mm512_mul_pd(self.0, other.0)) }
    }
    #[inline(always)]
    unsafe fn div(self, other: Self) -> Self {
        unsafe { Self(_mm512_div_pd(self.0, other.0)) }
    }
    #[inline(always)]
    unsafe fn sqrt(self) -> Self {
        unsafe { Self(_mm512_sqrt_pd(self.0)) }
    }
    #[inline(always)]
    unsafe fn round(self) -> Self {
        unsafe {
            Self(_mm512_roundscale_pd::<
                { _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC },
            >(self.0))
        }
    }
    #[inline(always)]
    unsafe fn max(self, other: Self) -> Self {
        unsafe { Self(_mm512_max_pd(self.0, other.0)) }
    }
    #[inline(always)]
    unsafe fn less(self, other: Self) -> Self::Mask {
        unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, other.0) }
    }
    #[inline(always)]
    unsafe fn lanes(bits: u8) -> Self::Mask {
        bits
    }
    #[inline(always)]
    unsafe fn both(a: Self::Mask, b: Self::Mask) -> Self::Mask {
        a & b
    }
    #[inline(always)]
    unsafe fn select(mask: Self::Mask, on: Self, off: Self) -> Self {
        unsafe { Self(_mm512_mask_blend_pd(mask, off.0, on.0)) }
    }
}

/// What a group's pair loop gives each of its parcels (the first [`Lanes::LANES`]).
pub(super) struct GroupForces<const D: usize> {
    /// Σ_j F_ij of each parcel (N).
    pub force: [[f64; D]; MAX_LANES],
    /// Contacts of each parcel (capped at 255).
    pub contacts: [u8; MAX_LANES],
}

impl<const D: usize> Kernel<'_, D> {
    /// Σ_j F_ij of parcels `first` … `first + L::LANES − 1`, each as [`Kernel::pair_forces`]
    /// gives it, bit for bit, with their contacts; raises `max_overlap_rel` to the largest
    /// overlap relative to the smaller diameter of its pair.
    ///
    /// # Safety
    /// The CPU must support L's instructions (the caller is compiled with them), and the
    /// group's parcels must exist.
    #[inline(always)]
    pub(super) unsafe fn group_pair_forces<L: Lanes>(
        &self,
        first: usize,
        max_overlap_rel: &mut f64,
    ) -> GroupForces<D> {
        let n = L::LANES;
        let start = &self.neighbours.start[first..=first + n];
        let mut begin = [0usize; MAX_LANES];
        let mut listed = [0usize; MAX_LANES];
        let mut own = [first; MAX_LANES];
        for l in 0..n {
            begin[l] = start[l] as usize;
            listed[l] = (start[l + 1] - start[l]) as usize;
            own[l] = first + l;
        }
        let longest = listed.iter().copied().max().unwrap_or(0);
        let position = self.position.as_ptr().cast::<f64>();
        let velocity = self.velocity.as_ptr().cast::<f64>();
        let diameter = self.diameter.as_ptr();
        // SAFETY (for the loads below): the group's parcels exist, every list entry below
        // `start[i + 1]` exists and names a parcel; a lane past its list reads its own parcel.
        unsafe {
            let zero = L::splat(0.0);
            let (mut xi, mut vi) = ([zero; D], [zero; D]);
            let (mut length, mut inverse_length) = ([zero; D], [zero; D]);
            for k in 0..D {
                xi[k] = L::gather(position.add(k), &own, D);
                vi[k] = L::gather(velocity.add(k), &own, D);
                length[k] = L::splat(self.images.length[k]);
                inverse_length[k] = L::splat(self.images.inverse[k]);
            }
            let di = L::gather(diameter, &own, 1);
            let stiffness = L::splat(self.law.stiffness);
            let floor = L::splat(self.law.force_floor());
            let (half, one) = (L::splat(0.5), L::splat(1.0));
            let tiny = L::splat(f64::MIN_POSITIVE);
            let mut force = [zero; D];
            let mut contacts = zero;
            let mut worst = zero;
            for entry in 0..longest {
                let mut j = own;
                let mut gamma = [0.0; MAX_LANES];
                let mut active = 0u8;
                for l in 0..n {
                    if entry < listed[l] {
                        let at = begin[l] + entry;
                        j[l] = *self.neighbours.index.get_unchecked(at) as usize;
                        gamma[l] = *self.damping.get_unchecked(at);
                        active |= 1 << l;
                    }
                }
                let gamma = L::from(&gamma);
                let mut separation = [zero; D];
                for k in 0..D {
                    let s = xi[k].sub(L::gather(position.add(k), &j, D));
                    separation[k] = s.sub(length[k].mul(s.mul(inverse_length[k]).round()));
                }
                let mut r2 = separation[0].mul(separation[0]);
                for s in &separation[1..] {
                    r2 = r2.add(s.mul(*s));
                }
                let dj = L::gather(diameter, &j, 1);
                let contact = half.mul(di.add(dj));
                let touching = L::both(L::lanes(active), r2.less(contact.mul(contact)));
                let distance = r2.sqrt();
                let overlap = contact.sub(distance);
                // coincident centres (distance 0) get no force rather than a NaN
                let nonzero = L::select(distance.less(tiny), tiny, distance);
                let inverse = one.div(nonzero);
                let mut normal_velocity = zero;
                for k in 0..D {
                    let relative = vi[k].sub(L::gather(velocity.add(k), &j, D));
                    normal_velocity = normal_velocity.add(relative.mul(separation[k]));
                }
                normal_velocity = normal_velocity.mul(inverse);
                // Eq. 9-10, clipped at the floor as ContactLaw::clip does
                let magnitude = stiffness.mul(overlap).sub(gamma.mul(normal_velocity));
                let magnitude = L::select(magnitude.less(floor), floor, magnitude).mul(inverse);
                for k in 0..D {
                    let sum = force[k].add(magnitude.mul(separation[k]));
                    force[k] = L::select(touching, sum, force[k]);
                }
                // the exact maximum of overlap/smaller over the touching pairs
                let smaller = L::select(dj.less(di), dj, di);
                worst = worst.max(L::select(touching, overlap.div(smaller), zero));
                contacts = L::select(touching, contacts.add(one), contacts);
            }
            let mut lanes = [[0.0; MAX_LANES]; D];
            for k in 0..D {
                force[k].store(&mut lanes[k]);
            }
            let (mut worst_lanes, mut counted) = ([0.0; MAX_LANES], [0.0; MAX_LANES]);
            worst.store(&mut worst_lanes);
            contacts.store(&mut counted);
            for &w in &worst_lanes[..n] {
                if w > *max_overlap_rel {
                    *max_overlap_rel = w;
                }
            }
            GroupForces {
                force: std::array::from_fn(|l| std::array::from_fn(|k| lanes[k][l])),
                contacts: counted.map(|c| c.min(f64::from(u8::MAX)) as u8),
            }
        }
    }
}
