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

/// The three candidate stencils' values and smoothness indicators for the right edge of `v[2]`.
#[inline(always)]
fn candidates(v0: f64, v1: f64, v2: f64, v3: f64, v4: f64) -> ([f64; 3], [f64; 3]) {
    const C: f64 = 13.0 / 12.0;
    let b0 = C * (v0 - 2.0 * v1 + v2).powi(2) + 0.25 * (v0 - 4.0 * v1 + 3.0 * v2).powi(2);
    let b1 = C * (v1 - 2.0 * v2 + v3).powi(2) + 0.25 * (v1 - v3).powi(2);
    let b2 = C * (v2 - 2.0 * v3 + v4).powi(2) + 0.25 * (3.0 * v2 - 4.0 * v3 + v4).powi(2);
    const S: f64 = 1.0 / 6.0;
    let q0 = (2.0 * v0 - 7.0 * v1 + 11.0 * v2) * S;
    let q1 = (-v1 + 5.0 * v2 + 2.0 * v3) * S;
    let q2 = (2.0 * v2 + 5.0 * v3 - v4) * S;
    ([q0, q1, q2], [b0, b1, b2])
}

/// Linear weights of the three stencils.
const LINEAR: [f64; 3] = [0.1, 0.6, 0.3];

#[inline(always)]
fn blend(q: [f64; 3], a: [f64; 3]) -> f64 {
    (a[0] * q[0] + a[1] * q[1] + a[2] * q[2]) / (a[0] + a[1] + a[2])
}

#[inline(always)]
fn jiang_shu(v0: f64, v1: f64, v2: f64, v3: f64, v4: f64, eps: f64) -> f64 {
    let (q, b) = candidates(v0, v1, v2, v3, v4);
    let a = std::array::from_fn(|k| {
        let d = eps + b[k];
        LINEAR[k] / (d * d)
    });
    blend(q, a)
}

#[inline(always)]
fn weno_z(v0: f64, v1: f64, v2: f64, v3: f64, v4: f64, eps: f64) -> f64 {
    let (q, b) = candidates(v0, v1, v2, v3, v4);
    let tau = (b[0] - b[2]).abs();
    let a = std::array::from_fn(|k| {
        let r = tau / (b[k] + eps);
        LINEAR[k] * (1.0 + r * r)
    });
    blend(q, a)
}

impl Reconstruction for Weno5 {
    const HALF_WIDTH: usize = 3;
    #[inline(always)]
    fn faces(v: [f64; 6], eps_w: f64) -> (f64, f64) {
        (
            jiang_shu(v[0], v[1], v[2], v[3], v[4], eps_w),
            jiang_shu(v[5], v[4], v[3], v[2], v[1], eps_w),
        )
    }
}

impl Reconstruction for WenoZ {
    const HALF_WIDTH: usize = 3;
    #[inline(always)]
    fn faces(v: [f64; 6], eps_w: f64) -> (f64, f64) {
        // WENO-Z needs a much smaller regulariser than Jiang-Shu's (Borges et al.: 1e-40).
        let eps = eps_w * 1e-34;
        (
            weno_z(v[0], v[1], v[2], v[3], v[4], eps),
            weno_z(v[5], v[4], v[3], v[2], v[1], eps),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Face value of the cell averages of a polynomial of degree ≤ 4 is exact for the linear
    /// weights; on smooth data the nonlinear weights converge to them.
    #[test]
    fn reproduces_cell_averages_of_a_quartic_at_the_face() {
        // cell averages of f(x) = x^4 over [i, i+1] for i = -2..4; face at x = 1.
        let avg = |i: f64| ((i + 1.0).powi(5) - i.powi(5)) / 5.0;
        let v: [f64; 6] = std::array::from_fn(|m| avg(m as f64 - 2.0) + 1000.0);
        // smoothness indicators are small next to the offset: weights are near linear.
        let (l, r) = Weno5::faces(v, 1e-6 * 1e12);
        assert!((l - 1001.0).abs() < 1e-9, "{l}");
        assert!((r - 1001.0).abs() < 1e-9, "{r}");
        let (l, r) = WenoZ::faces(v, 1e-6);
        assert!((l - 1001.0).abs() < 1e-6, "{l}");
        assert!((r - 1001.0).abs() < 1e-6, "{r}");
    }

    #[test]
    fn a_step_gives_no_overshoot() {
        let v = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0];
        let (l, r) = Weno5::faces(v, 1e-6);
        assert!(l.abs() < 1e-3 && (r - 1.0).abs() < 1e-3, "{l} {r}");
    }
}
