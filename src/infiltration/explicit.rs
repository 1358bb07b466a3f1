//! Appendix A's explicit scheme (Eq. A9): forward Euler in time, central in space, with the
//! stability number checked at every node and step (docs/physics.md §2).

use super::column::Column;

/// The stability number of a step: max_i r_i with
/// r_i = Δt (k_{i+½}P_{i+½} + k_{i−½}P_{i−½}) / (μ ε_i Δx²); the step is stable when ≤ 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stability {
    /// The largest r_i (-).
    pub number: f64,
    /// Node where it is largest.
    pub node: usize,
}

/// The stability number of the step from `p` over the first `faces` faces (a scalar pass:
/// the step itself only flags r_i > 1, which is cheaper than a maximum).
pub fn stability(column: &Column, p: &[f64], faces: usize) -> Stability {
    let faces = faces.clamp(1, column.half_diffusion.len());
    let d = &column.half_diffusion;
    // The same expression as the kernel's, so both see the same r_i.
    let conductance = |f: usize| d[f] * (p[f] + p[f + 1]);
    (1..faces)
        .map(|i| {
            (
                (conductance(i) + conductance(i - 1)) * column.inv_porosity_old[i],
                i,
            )
        })
        .fold(
            Stability {
                number: 0.0,
                node: 0,
            },
            |best, (r, i)| {
                if r > best.number {
                    Stability { number: r, node: i }
                } else {
                    best
                }
            },
        )
}

/// One explicit step over the first `faces` faces: writes P^{j+1} of nodes 1..faces into
/// `p_new` from `p` (node 0 copied), using the coefficients in `column`. Nodes from `faces` on are left alone: the
/// caller passes every face, or only those up to where P = P0 and the coefficients take their
/// far-ahead values, beyond which the update is the identity. Returns whether any node's
/// stability number r_i exceeds 1 (the caller then rejects the step; see [`stability`]).
pub fn step(column: &Column, p: &[f64], p_new: &mut [f64], faces: usize) -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F (checked just above).
            return unsafe { step_avx512(column, p, p_new, faces) };
        }
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { step_avx2(column, p, p_new, faces) };
        }
    }
    step_generic(column, p, p_new, faces)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn step_avx512(c: &Column, p: &[f64], p_new: &mut [f64], faces: usize) -> bool {
    step_generic(c, p, p_new, faces)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn step_avx2(c: &Column, p: &[f64], p_new: &mut [f64], faces: usize) -> bool {
    step_generic(c, p, p_new, faces)
}

/// The kernel, written once; the wrappers above compile it for wider vector units. One pass,
/// each face flux computed by both its nodes (cheaper than storing it), no branches,
/// divisions or allocation; identical results on every path (no fused multiply-add is
/// formed).
#[inline(always)]
fn step_generic(c: &Column, p: &[f64], p_new: &mut [f64], faces: usize) -> bool {
    let faces = faces.clamp(1, c.half_diffusion.len());
    // Interior nodes 1..faces: P_new = (ε_old/ε_new) P + (Φ_{i+½} − Φ_{i−½}) / ε_new.
    let n = faces - 1;
    let (d_left, d_right) = (&c.half_diffusion[..n], &c.half_diffusion[1..faces]);
    let (a_left, a_right) = (&c.half_advection[..n], &c.half_advection[1..faces]);
    let (left, mid, right) = (&p[..n], &p[1..faces], &p[2..faces + 1]);
    let (ratio, inv_new, inv_old) = (
        &c.ratio[1..faces],
        &c.inv_porosity_new[1..faces],
        &c.inv_porosity_old[1..faces],
    );
    let out = &mut p_new[1..faces];
    // Counting, not a maximum: compare-and-add vectorises, a floating max does not.
    let mut exceeded = 0usize;
    for i in 0..n {
        let (pl, pm, pr) = (left[i], mid[i], right[i]);
        let (sum_left, sum_right) = (pl + pm, pm + pr);
        // (D/2)(P_i + P_{i±1}): the face's conductance, shared by the flux and by r_i.
        let (g_left, g_right) = (d_left[i] * sum_left, d_right[i] * sum_right);
        let flux_left = g_left * (pm - pl) + a_left[i] * sum_left;
        let flux_right = g_right * (pr - pm) + a_right[i] * sum_right;
        out[i] = ratio[i] * pm + inv_new[i] * (flux_right - flux_left);
        let r = (g_right + g_left) * inv_old[i];
        exceeded += usize::from(r > 1.0);
    }
    p_new[0] = p[0];
    exceeded > 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::InfiltrationCase;
    use crate::infiltration::column::FaceTime;

    /// The dispatched kernel (AVX-512 or AVX2 where the CPU has them) and the baseline build
    /// of the same source give the same bits, as docs/conventions.md promises.
    #[test]
    fn every_instruction_set_path_gives_the_same_bits() {
        let case: InfiltrationCase =
            toml::from_str("name = \"t\"\nmodel = \"infiltration\"\n").expect("defaults");
        let problem = crate::drivers::infiltration::problem(&case);
        let dt = case.numerics.dt;
        let t = 2000.0 * dt;
        let column = Column::new(&problem, dt, t, 2001.0 * dt, FaceTime::Old);
        // A pressure field with structure everywhere: P_r decaying to P0 over the column.
        let n = problem.intervals;
        let p: Vec<f64> = (0..=n)
            .map(|i| problem.p0 + (problem.p_r - problem.p0) * (-(i as f64) / 40.0).exp())
            .collect();
        let (mut dispatched, mut baseline) = (vec![0.0; n + 1], vec![0.0; n + 1]);
        let a = step(&column, &p, &mut dispatched, n);
        let b = step_generic(&column, &p, &mut baseline, n);
        assert_eq!(a, b);
        assert_eq!(dispatched, baseline);
    }
}
