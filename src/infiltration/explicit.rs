//! Appendix A's explicit scheme (Eq. A9): forward Euler in time, central in space, with the
//! stability number checked at every node and step (SPEC §2).

use super::column::Column;

/// The stability number of a step: max_i r_i with
/// r_i = Δt (k_{i+½}P_{i+½} + k_{i−½}P_{i−½}) / (μ ε_i Δx²); the step is stable when ≤ 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stability {
    pub number: f64,
    /// Node where it is largest.
    pub node: usize,
}

/// The stability number of the step from `p` over the first `faces` faces (a scalar pass:
/// the step itself only flags r_i > 1, which is cheaper than a maximum).
pub fn stability(column: &Column, p: &[f64], faces: usize) -> Stability {
    let faces = faces.clamp(1, column.diffusion.len());
    let d = &column.diffusion;
    let conductance = |f: usize| 0.5 * d[f] * (p[f] + p[f + 1]);
    (1..faces)
        .map(|i| ((conductance(i) + conductance(i - 1)) * column.inv_porosity_old[i], i))
        .fold(Stability { number: 0.0, node: 0 }, |best, (r, i)| {
            if r > best.number { Stability { number: r, node: i } } else { best }
        })
}

/// One explicit step over the first `faces` faces: writes P^{j+1} of nodes 1..faces into
/// `p_new` from `p` (node 0 copied), using the coefficients in `column`; `flux` and
/// `conductance` are face-sized scratch buffers. Nodes from `faces` on are left alone: the
/// caller passes every face, or only those up to where P = P0 and the coefficients take their
/// far-ahead values, beyond which the update is the identity. Returns whether any node's
/// stability number r_i exceeds 1 (the caller then rejects the step; see [`stability`]).
pub fn step(
    column: &Column,
    p: &[f64],
    p_new: &mut [f64],
    flux: &mut [f64],
    conductance: &mut [f64],
    faces: usize,
) -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F (checked just above).
            return unsafe { step_avx512(column, p, p_new, flux, conductance, faces) };
        }
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { step_avx2(column, p, p_new, flux, conductance, faces) };
        }
    }
    step_generic(column, p, p_new, flux, conductance, faces)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn step_avx512(
    c: &Column,
    p: &[f64],
    p_new: &mut [f64],
    flux: &mut [f64],
    g: &mut [f64],
    faces: usize,
) -> bool {
    step_generic(c, p, p_new, flux, g, faces)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn step_avx2(
    c: &Column,
    p: &[f64],
    p_new: &mut [f64],
    flux: &mut [f64],
    g: &mut [f64],
    faces: usize,
) -> bool {
    step_generic(c, p, p_new, flux, g, faces)
}

/// The kernel, written once; the wrappers above compile it for wider vector units. No
/// branches, divisions or allocation in the loops; identical results on every path
/// (no fused multiply-add is formed).
#[inline(always)]
fn step_generic(
    c: &Column,
    p: &[f64],
    p_new: &mut [f64],
    flux: &mut [f64],
    g: &mut [f64],
    faces: usize,
) -> bool {
    let faces = faces.clamp(1, c.diffusion.len());
    let (d, a) = (&c.diffusion[..faces], &c.advection[..faces]);
    let (flux, g) = (&mut flux[..faces], &mut g[..faces]);
    let (left, right) = (&p[..faces], &p[1..faces + 1]);
    for f in 0..faces {
        let (pl, pr) = (left[f], right[f]);
        let sum = pl + pr;
        flux[f] = 0.5 * (d[f] * ((pr - pl) * sum) + a[f] * sum);
        g[f] = 0.5 * d[f] * sum;
    }
    // Interior nodes 1..faces: P_new = (ε_old/ε_new) P + (Φ_{i+½} − Φ_{i−½}) / ε_new.
    let interior = faces - 1;
    let (ratio, inv_new, inv_old) = (
        &c.ratio[1..faces],
        &c.inv_porosity_new[1..faces],
        &c.inv_porosity_old[1..faces],
    );
    let (p_mid, out) = (&p[1..faces], &mut p_new[1..faces]);
    let (f_right, f_left) = (&flux[1..faces], &flux[..interior]);
    let (g_right, g_left) = (&g[1..faces], &g[..interior]);
    for i in 0..interior {
        out[i] = ratio[i] * p_mid[i] + inv_new[i] * (f_right[i] - f_left[i]);
    }
    // Counting, not a maximum: compare-and-add vectorises, a floating max does not.
    let mut exceeded = 0usize;
    for i in 0..interior {
        let r = (g_right[i] + g_left[i]) * inv_old[i];
        exceeded += usize::from(r > 1.0);
    }
    p_new[0] = p[0];
    exceeded > 0
}
