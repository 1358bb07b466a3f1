//! Appendix A's explicit scheme (Eq. A9): forward Euler in time, central in space, with the
//! stability number checked at every node and step (SPEC §2).

use super::column::Column;

/// Result of one explicit step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepCheck {
    /// max_i r_i, r_i = Δt (k_{i+½}P_{i+½} + k_{i−½}P_{i−½}) / (μ ε_i Δx²); stable when ≤ 1.
    pub stability: f64,
    /// Node where it is largest.
    pub node: usize,
}

/// One explicit step over the first `faces` faces: writes P^{j+1} of nodes 1..faces into
/// `p_new` from `p` (node 0 copied), using the coefficients in `column`; `flux` and
/// `conductance` are face-sized scratch buffers. Nodes from `faces` on are left alone: the
/// caller passes every face, or only those up to where P = P0 and the coefficients take their
/// far-ahead values, beyond which the update is the identity. Returns the stability number of
/// the step (the caller rejects the step if it exceeds 1).
pub fn step(
    column: &Column,
    p: &[f64],
    p_new: &mut [f64],
    flux: &mut [f64],
    conductance: &mut [f64],
    faces: usize,
) -> StepCheck {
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
unsafe fn step_avx512(c: &Column, p: &[f64], p_new: &mut [f64], flux: &mut [f64], g: &mut [f64], faces: usize) -> StepCheck {
    step_generic(c, p, p_new, flux, g, faces)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn step_avx2(c: &Column, p: &[f64], p_new: &mut [f64], flux: &mut [f64], g: &mut [f64], faces: usize) -> StepCheck {
    step_generic(c, p, p_new, flux, g, faces)
}

/// Lanes of the stability-number maximum (a fixed count, so the result does not depend on
/// the instruction set: max is exact and order-free).
const LANES: usize = 8;

/// The kernel, written once; the wrappers above compile it for wider vector units. No
/// branches, divisions or allocation in the loops; identical results on every path
/// (no fused multiply-add is formed).
#[inline(always)]
fn step_generic(c: &Column, p: &[f64], p_new: &mut [f64], flux: &mut [f64], g: &mut [f64], faces: usize) -> StepCheck {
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
    let mut lane_max = [0.0f64; LANES];
    let chunks = interior / LANES;
    for chunk in 0..chunks {
        let base = chunk * LANES;
        for l in 0..LANES {
            let i = base + l;
            let r = (g_right[i] + g_left[i]) * inv_old[i];
            // A select, not f64::max: it vectorises (NaN is caught by the positivity check).
            lane_max[l] = if r > lane_max[l] { r } else { lane_max[l] };
        }
    }
    for i in chunks * LANES..interior {
        let r = (g_right[i] + g_left[i]) * inv_old[i];
        lane_max[0] = if r > lane_max[0] { r } else { lane_max[0] };
    }
    p_new[0] = p[0];
    let stability = lane_max.iter().fold(0.0f64, |m, &v| m.max(v));
    // Locating the node costs a pass only when the step is refused.
    let node = if stability > 1.0 {
        (1..faces)
            .find(|&i| (g[i] + g[i - 1]) * c.inv_porosity_old[i] == stability)
            .unwrap_or(1)
    } else {
        0
    };
    StepCheck { stability, node }
}
