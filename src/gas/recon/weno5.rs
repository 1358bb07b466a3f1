//! Fifth-order WENO reconstruction: Jiang & Shu (1996) weights, and WENO-Z (Borges et al. 2008).

use super::Reconstruction;

/// WENO5 with the Jiang-Shu weights `α_k = d_k / (ε_W + β_k)²`, ε_W = 1e-6 in scaled units.
#[derive(Debug, Clone, Copy, Default)]
pub struct Weno5;

/// WENO5 with the WENO-Z weights `α_k = d_k (1 + (τ₅ / (β_k + ε_W))²)`, `τ₅ = |β₀ − β₂|`.
#[derive(Debug, Clone, Copy, Default)]
pub struct WenoZ;

/// The Jiang-Shu regulariser in units of the variable's reference value squared.
pub const EPS_JIANG_SHU: f64 = 1e-6;

/// Linear weights of the three stencils for the right edge (mirrored for the left edge).
const LINEAR: [f64; 3] = [0.1, 0.6, 0.3];

/// Smoothness indicators β₀, β₁, β₂ of the stencils {−2,−1,0}, {−1,0,1}, {0,1,2}; both edges
/// of the centre cell use the same three (Jiang & Shu 1996, Eq 3.2-3.4).
#[inline(always)]
fn smoothness(v: &[f64; 5]) -> [f64; 3] {
    const C: f64 = 13.0 / 12.0;
    let sq = |x: f64| x * x;
    [
        C * sq(v[0] - 2.0 * v[1] + v[2]) + 0.25 * sq(v[0] - 4.0 * v[1] + 3.0 * v[2]),
        C * sq(v[1] - 2.0 * v[2] + v[3]) + 0.25 * sq(v[1] - v[3]),
        C * sq(v[2] - 2.0 * v[3] + v[4]) + 0.25 * sq(3.0 * v[2] - 4.0 * v[3] + v[4]),
    ]
}

/// Candidate values at the right edge (`hi`, stencils 0, 1, 2) and the left edge (`lo`,
/// stencils 2, 1, 0 in the order of `LINEAR`) of the centre cell.
#[inline(always)]
fn candidates(v: &[f64; 5]) -> ([f64; 3], [f64; 3]) {
    const S: f64 = 1.0 / 6.0;
    let hi = [
        (2.0 * v[0] - 7.0 * v[1] + 11.0 * v[2]) * S,
        (-v[1] + 5.0 * v[2] + 2.0 * v[3]) * S,
        (2.0 * v[2] + 5.0 * v[3] - v[4]) * S,
    ];
    let lo = [
        (2.0 * v[4] - 7.0 * v[3] + 11.0 * v[2]) * S,
        (-v[3] + 5.0 * v[2] + 2.0 * v[1]) * S,
        (2.0 * v[2] + 5.0 * v[1] - v[0]) * S,
    ];
    (lo, hi)
}

/// `Σ α_k q_k / Σ α_k` for `α_k = d_k n_k / m_k`, with one division: every α_k is multiplied
/// by `m_0 m_1 m_2` (the m_k are squares of sums ≥ ε_W, so the products stay in range).
#[inline(always)]
fn blend(q: [f64; 3], n: [f64; 3], m: [f64; 3]) -> f64 {
    let a0 = LINEAR[0] * n[0] * m[1] * m[2];
    let a1 = LINEAR[1] * n[1] * m[0] * m[2];
    let a2 = LINEAR[2] * n[2] * m[0] * m[1];
    (a0 * q[0] + a1 * q[1] + a2 * q[2]) / (a0 + a1 + a2)
}

/// Reverses a per-stencil triple into the order the left edge's linear weights use.
#[inline(always)]
fn mirrored(x: [f64; 3]) -> [f64; 3] {
    [x[2], x[1], x[0]]
}

impl Reconstruction for Weno5 {
    #[inline(always)]
    fn edges(v: [f64; 5], eps_w: f64) -> (f64, f64) {
        let b = smoothness(&v);
        let m = b.map(|b| (eps_w + b) * (eps_w + b));
        let (lo, hi) = candidates(&v);
        (blend(lo, [1.0; 3], mirrored(m)), blend(hi, [1.0; 3], m))
    }
}

impl Reconstruction for WenoZ {
    #[inline(always)]
    fn edges(v: [f64; 5], eps_w: f64) -> (f64, f64) {
        // WENO-Z wants a much smaller regulariser than Jiang-Shu's (Borges et al.: 1e-40);
        // 1e-36 in scaled units keeps the products in `blend` far from underflow.
        let eps = eps_w * 1e-30;
        let b = smoothness(&v);
        let tau = (b[0] - b[2]).abs();
        // α_k = d_k (1 + (τ/(β_k+ε))²) = d_k ((β_k+ε)² + τ²) / (β_k+ε)²
        let m = b.map(|b| (eps + b) * (eps + b));
        let n = m.map(|m| m + tau * tau);
        let (lo, hi) = candidates(&v);
        (blend(lo, mirrored(n), mirrored(m)), blend(hi, n, m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cell averages of x⁴ (cells [i, i+1], i = −2..2): with near-linear weights the edges of the
    /// centre cell are exact, f(0) = 0 and f(1) = 1.
    #[test]
    fn reproduces_a_quartic_at_both_edges() {
        let avg = |i: f64| ((i + 1.0).powi(5) - i.powi(5)) / 5.0;
        let v: [f64; 5] = std::array::from_fn(|m| avg(m as f64 - 2.0));
        // a regulariser far above the smoothness indicators makes the weights linear
        let (lo, hi) = Weno5::edges(v, 1e16);
        assert!(lo.abs() < 1e-12 && (hi - 1.0).abs() < 1e-12, "{lo} {hi}");
    }

    #[test]
    fn mirror_symmetric() {
        let v = [0.3, 1.7, 0.2, 5.0, -1.0];
        let r = [v[4], v[3], v[2], v[1], v[0]];
        for (a, b) in [
            (Weno5::edges(v, 1e-6), Weno5::edges(r, 1e-6)),
            (WenoZ::edges(v, 1e-6), WenoZ::edges(r, 1e-6)),
        ] {
            assert!(
                (a.0 - b.1).abs() < 1e-14 && (a.1 - b.0).abs() < 1e-14,
                "{a:?} {b:?}"
            );
        }
    }

    #[test]
    fn a_step_gives_no_overshoot() {
        for (lo, hi) in [
            Weno5::edges([0.0, 0.0, 0.0, 1.0, 1.0], 1e-6),
            Weno5::edges([0.0, 0.0, 1.0, 1.0, 1.0], 1e-6),
        ] {
            assert!(
                (-1e-3..=1.001).contains(&lo) && (-1e-3..=1.001).contains(&hi),
                "{lo} {hi}"
            );
        }
    }
}
