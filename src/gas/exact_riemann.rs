//! Exact solution of the Riemann problem of the 1D Euler equations (Toro 2009, chapter 4).

use super::law::Primitive;

/// The self-similar solution of a Riemann problem for an ideal gas (no vacuum).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactRiemann {
    /// Left state.
    pub left: Primitive<1>,
    /// Right state.
    pub right: Primitive<1>,
    /// Ratio of specific heats.
    pub gamma: f64,
    /// Pressure in the star region (Pa).
    pub p_star: f64,
    /// Velocity of the contact (m/s).
    pub u_star: f64,
}

/// Toro's pressure function `f_K(p)` and its derivative (Eqs 4.6-4.7, 4.37).
fn pressure_function(p: f64, w: &Primitive<1>, gamma: f64) -> (f64, f64) {
    let c = (gamma * w.p / w.rho).sqrt();
    if p > w.p {
        let a = 2.0 / ((gamma + 1.0) * w.rho);
        let b = (gamma - 1.0) / (gamma + 1.0) * w.p;
        let q = (a / (p + b)).sqrt();
        ((p - w.p) * q, q * (1.0 - 0.5 * (p - w.p) / (b + p)))
    } else {
        let ratio = p / w.p;
        let e = (gamma - 1.0) / (2.0 * gamma);
        (
            2.0 * c / (gamma - 1.0) * (ratio.powf(e) - 1.0),
            ratio.powf(-(gamma + 1.0) / (2.0 * gamma)) / (w.rho * c),
        )
    }
}

impl ExactRiemann {
    /// Solves for the star state by Newton's method from the two-rarefaction guess.
    pub fn new(left: Primitive<1>, right: Primitive<1>, gamma: f64) -> Self {
        let cl = (gamma * left.p / left.rho).sqrt();
        let cr = (gamma * right.p / right.rho).sqrt();
        let z = (gamma - 1.0) / (2.0 * gamma);
        let du = right.u[0] - left.u[0];
        let guess = ((cl + cr - 0.5 * (gamma - 1.0) * du)
            / (cl / left.p.powf(z) + cr / right.p.powf(z)))
        .powf(1.0 / z);
        let mut p = guess.max(1e-12 * left.p.min(right.p));
        for _ in 0..100 {
            let (fl, dl) = pressure_function(p, &left, gamma);
            let (fr, dr) = pressure_function(p, &right, gamma);
            let next = (p - (fl + fr + du) / (dl + dr)).max(1e-14 * p);
            let change = 2.0 * (next - p).abs() / (next + p);
            p = next;
            if change < 1e-15 {
                break;
            }
        }
        let (fl, _) = pressure_function(p, &left, gamma);
        let (fr, _) = pressure_function(p, &right, gamma);
        Self {
            left,
            right,
            gamma,
            p_star: p,
            u_star: 0.5 * (left.u[0] + right.u[0]) + 0.5 * (fr - fl),
        }
    }

    /// Density in the star region on the left (`true`) or right side of the contact.
    pub fn rho_star(&self, left_side: bool) -> f64 {
        let g = self.gamma;
        let w = if left_side { &self.left } else { &self.right };
        let ratio = self.p_star / w.p;
        if self.p_star > w.p {
            let k = (g - 1.0) / (g + 1.0);
            w.rho * (ratio + k) / (k * ratio + 1.0)
        } else {
            w.rho * ratio.powf(1.0 / g)
        }
    }

    /// Speeds of the outermost signals: the left wave (shock or rarefaction head) and the
    /// right one (m/s).
    pub fn wave_speeds(&self) -> (f64, f64) {
        let g = self.gamma;
        let outer = |w: &Primitive<1>, sign: f64| {
            let c = (g * w.p / w.rho).sqrt();
            let factor = if self.p_star > w.p {
                ((g + 1.0) / (2.0 * g) * self.p_star / w.p + (g - 1.0) / (2.0 * g)).sqrt()
            } else {
                1.0
            };
            w.u[0] + sign * c * factor
        };
        (outer(&self.left, -1.0), outer(&self.right, 1.0))
    }

    /// The solution at `xi = (x − x0)/t` (Toro's sampling, section 4.5).
    pub fn sample(&self, xi: f64) -> Primitive<1> {
        let g = self.gamma;
        let state = |rho: f64, u: f64, p: f64| Primitive { rho, u: [u], p };
        // Work on the left wave; the right one is its mirror image.
        let left_of_contact = xi <= self.u_star;
        let (w, sign) = if left_of_contact {
            (self.left, 1.0)
        } else {
            (
                Primitive {
                    rho: self.right.rho,
                    u: [-self.right.u[0]],
                    p: self.right.p,
                },
                -1.0,
            )
        };
        let xi = sign * xi;
        let u_star = sign * self.u_star;
        let c = (g * w.p / w.rho).sqrt();
        let un = w.u[0];
        let out = |rho: f64, u: f64, p: f64| state(rho, sign * u, p);
        let rho_star = self.rho_star(left_of_contact);
        if self.p_star > w.p {
            let speed =
                un - c * ((g + 1.0) / (2.0 * g) * self.p_star / w.p + (g - 1.0) / (2.0 * g)).sqrt();
            if xi <= speed {
                out(w.rho, un, w.p)
            } else {
                out(rho_star, u_star, self.p_star)
            }
        } else {
            let head = un - c;
            let c_star = c * (self.p_star / w.p).powf((g - 1.0) / (2.0 * g));
            let tail = u_star - c_star;
            if xi <= head {
                out(w.rho, un, w.p)
            } else if xi >= tail {
                out(rho_star, u_star, self.p_star)
            } else {
                let k = 2.0 / (g + 1.0) + (g - 1.0) / ((g + 1.0) * c) * (un - xi);
                let rho = w.rho * k.powf(2.0 / (g - 1.0));
                let u = 2.0 / (g + 1.0) * (c + 0.5 * (g - 1.0) * un + xi);
                out(rho, u, w.p * k.powf(2.0 * g / (g - 1.0)))
            }
        }
    }
}
