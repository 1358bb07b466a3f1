//! The rigid-skeleton reference (docs/physics.md §2, Morrison's problem):
//! ε ∂P/∂t = (k/μ) ∂x(P ∂x P) with P(0) = P_r, P(∞) = P0 has P = P_r g(s), s = x/√(D_r t),
//! D_r = k P_r/(ε μ), where (g g')' + (s/2) g' = 0, g(0) = 1, g(∞) = P0/P_r. Solved by
//! shooting on g'(0) with RK4.

/// The similarity profile g(s), tabulated on a fine grid.
#[derive(Debug, Clone)]
pub struct Similarity {
    /// g(∞) = P0/P_r.
    pub far_value: f64,
    step: f64,
    /// g at s = i·step.
    g: Vec<f64>,
    /// g' at s = i·step.
    slope: Vec<f64>,
}

/// Span of s beyond which g = g(∞) to within 1e-12 for any g(∞) ≥ 0.01.
const S_MAX: f64 = 12.0;
/// RK4 step in s.
const STEP: f64 = 1e-3;

/// Right-hand side in the variables (g, q = g g'): g' = q/g, q' = −(s/2) q/g.
fn rhs(s: f64, g: f64, q: f64) -> (f64, f64) {
    (q / g, -0.5 * s * q / g)
}

/// Integrates from s = 0 with g'(0) = −slope0; returns the table, or None when g fell below
/// g(∞) (slope too steep).
fn integrate(slope0: f64, far_value: f64, keep: bool) -> (bool, f64, Vec<f64>, Vec<f64>) {
    let n = (S_MAX / STEP).round() as usize;
    let (mut g, mut q) = (1.0, -slope0);
    let (mut gs, mut qs) = (Vec::new(), Vec::new());
    if keep {
        gs.reserve(n + 1);
        qs.reserve(n + 1);
    }
    for i in 0..n {
        if keep {
            gs.push(g);
            qs.push(q / g);
        }
        let s = i as f64 * STEP;
        let h = STEP;
        let k1 = rhs(s, g, q);
        let k2 = rhs(s + h / 2.0, g + h / 2.0 * k1.0, q + h / 2.0 * k1.1);
        let k3 = rhs(s + h / 2.0, g + h / 2.0 * k2.0, q + h / 2.0 * k2.1);
        let k4 = rhs(s + h, g + h * k3.0, q + h * k3.1);
        g += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        q += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        if g < far_value || g.is_nan() {
            return (false, g, gs, qs);
        }
    }
    if keep {
        gs.push(g);
        qs.push(q / g);
    }
    (true, g, gs, qs)
}

impl Similarity {
    /// Solves the boundary-value problem for g(∞) = `far_value` in (0, 1).
    pub fn new(far_value: f64) -> Similarity {
        // Bracket g'(0): too shallow ends above g(∞), too steep crosses below it.
        let (mut shallow, mut steep) = (0.0, 1.0);
        while integrate(steep, far_value, false).0 {
            steep *= 2.0;
        }
        for _ in 0..200 {
            let mid = 0.5 * (shallow + steep);
            if mid == shallow || mid == steep {
                break;
            }
            let (stayed_above, _, _, _) = integrate(mid, far_value, false);
            if stayed_above {
                shallow = mid;
            } else {
                steep = mid;
            }
        }
        let (_, _, g, slope) = integrate(shallow, far_value, true);
        Similarity {
            far_value,
            step: STEP,
            g,
            slope,
        }
    }

    /// g(s) by cubic Hermite interpolation of the table; g(∞) beyond it.
    pub fn g(&self, s: f64) -> f64 {
        let u = s / self.step;
        let i = u.floor() as usize;
        if s < 0.0 {
            return 1.0;
        }
        if i + 1 >= self.g.len() {
            return self.far_value;
        }
        let t = u - i as f64;
        let (g0, g1) = (self.g[i], self.g[i + 1]);
        let (m0, m1) = (self.slope[i] * self.step, self.slope[i + 1] * self.step);
        let t2 = t * t;
        let t3 = t2 * t;
        (2.0 * t3 - 3.0 * t2 + 1.0) * g0
            + (t3 - 2.0 * t2 + t) * m0
            + (-2.0 * t3 + 3.0 * t2) * g1
            + (t3 - t2) * m1
    }

    /// g'(0), the dimensionless face flux.
    pub fn face_slope(&self) -> f64 {
        self.slope[0]
    }

    /// Scaled pressure θ = (P − P0)/(P_r − P0) at depth x and time t for diffusivity D_r.
    pub fn theta(&self, x: f64, t: f64, diffusivity: f64) -> f64 {
        (self.g(x / (diffusivity * t).sqrt()) - self.far_value) / (1.0 - self.far_value)
    }

    /// Depth beyond which θ < `threshold` at time t.
    pub fn reach(&self, t: f64, diffusivity: f64, threshold: f64) -> f64 {
        let k = self
            .g
            .iter()
            .position(|&g| (g - self.far_value) / (1.0 - self.far_value) < threshold)
            .unwrap_or(self.g.len());
        k as f64 * self.step * (diffusivity * t).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::Similarity;

    #[test]
    fn linear_limit_is_the_erfc_profile() {
        // For g(∞) → 1 the equation linearises: g − g∞ ∝ erfc(s/2).
        let far = 0.999;
        let sim = Similarity::new(far);
        for s in [0.1, 0.5, 1.0, 2.0, 3.0] {
            let theta = (sim.g(s) - far) / (1.0 - far);
            assert!(
                (theta - libm::erfc(s / 2.0)).abs() < 2e-3,
                "s = {s}: {theta}"
            );
        }
    }

    #[test]
    fn satisfies_the_ode_and_its_boundary_values() {
        let sim = Similarity::new(1.0 / 6.03);
        assert!((sim.g(0.0) - 1.0).abs() < 1e-15);
        assert!((sim.g(11.0) - sim.far_value).abs() < 1e-10);
        // Residual of (g g')' + (s/2) g' = 0 by central differences.
        let h = 1e-3;
        for s in [0.2, 0.6, 1.0, 1.4] {
            let gg = |s: f64| sim.g(s) * (sim.g(s + 1e-6) - sim.g(s - 1e-6)) / 2e-6;
            let lhs = (gg(s + h) - gg(s - h)) / (2.0 * h);
            let g1 = (sim.g(s + h) - sim.g(s - h)) / (2.0 * h);
            assert!((lhs + 0.5 * s * g1).abs() < 1e-4, "s = {s}");
        }
    }
}
