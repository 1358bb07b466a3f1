//! The Euler equations as a conservation law: states, fluxes along an axis, wave-speed bounds.

use super::eos::IdealGas;
use std::ops::{Add, Mul, Sub};

/// A conservation law in `D` dimensions, as the generic numerics (HLL) see it.
pub trait ConservationLaw<const D: usize> {
    /// The state the reconstruction works on.
    type Primitive: Copy;
    /// The conserved variables and their fluxes.
    type Conserved: Copy
        + Add<Output = Self::Conserved>
        + Sub<Output = Self::Conserved>
        + Mul<f64, Output = Self::Conserved>;
    /// Conserved variables of a primitive state.
    fn conserved(&self, w: &Self::Primitive) -> Self::Conserved;
    /// Physical flux along `axis`.
    fn flux(&self, w: &Self::Primitive, axis: usize) -> Self::Conserved;
    /// Lower and upper bounds of the signal speeds of the Riemann problem `(wl, wr)` along `axis`.
    fn wave_speed_bounds(
        &self,
        wl: &Self::Primitive,
        wr: &Self::Primitive,
        axis: usize,
    ) -> (f64, f64);
}

/// Primitive state of the pure gas: density (kg/m³), velocity (m/s), pressure (Pa).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Primitive<const D: usize> {
    /// Density ρ.
    pub rho: f64,
    /// Velocity u.
    pub u: [f64; D],
    /// Pressure p.
    pub p: f64,
}

/// Conserved variables of the pure gas (ρ, ρu, ρE), or their fluxes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conserved<const D: usize> {
    /// Mass ρ.
    pub mass: f64,
    /// Momentum ρu.
    pub momentum: [f64; D],
    /// Total energy ρE.
    pub energy: f64,
}

impl<const D: usize> Add for Conserved<D> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self {
            mass: self.mass + o.mass,
            momentum: std::array::from_fn(|k| self.momentum[k] + o.momentum[k]),
            energy: self.energy + o.energy,
        }
    }
}

impl<const D: usize> Sub for Conserved<D> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self {
            mass: self.mass - o.mass,
            momentum: std::array::from_fn(|k| self.momentum[k] - o.momentum[k]),
            energy: self.energy - o.energy,
        }
    }
}

impl<const D: usize> Mul<f64> for Conserved<D> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: f64) -> Self {
        Self {
            mass: self.mass * s,
            momentum: self.momentum.map(|m| m * s),
            energy: self.energy * s,
        }
    }
}

/// The Euler equations of an ideal gas (docs/physics.md §3.1 with ε = 1; the solver multiplies by ε).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Euler {
    /// Equation of state.
    pub gas: IdealGas,
}

impl Euler {
    /// Half the squared speed `|u|²/2`.
    #[inline(always)]
    pub fn kinetic<const D: usize>(w: &Primitive<D>) -> f64 {
        0.5 * w.u.iter().map(|v| v * v).sum::<f64>()
    }

    /// Primitive state of conserved variables.
    #[inline(always)]
    pub fn primitive<const D: usize>(&self, q: &Conserved<D>) -> Primitive<D> {
        let rho = q.mass;
        let u = q.momentum.map(|m| m / rho);
        let kinetic = 0.5 * u.iter().map(|v| v * v).sum::<f64>();
        Primitive {
            rho,
            u,
            p: self.gas.pressure(rho, kinetic, q.energy),
        }
    }
}

impl<const D: usize> ConservationLaw<D> for Euler {
    type Primitive = Primitive<D>;
    type Conserved = Conserved<D>;

    #[inline(always)]
    fn conserved(&self, w: &Primitive<D>) -> Conserved<D> {
        Conserved {
            mass: w.rho,
            momentum: w.u.map(|v| w.rho * v),
            energy: self.gas.total_energy(w.rho, Self::kinetic(w), w.p),
        }
    }

    #[inline(always)]
    fn flux(&self, w: &Primitive<D>, axis: usize) -> Conserved<D> {
        let un = w.u[axis];
        let energy = self.gas.total_energy(w.rho, Self::kinetic(w), w.p);
        let mut momentum = w.u.map(|v| w.rho * v * un);
        momentum[axis] += w.p;
        Conserved {
            mass: w.rho * un,
            momentum,
            energy: (energy + w.p) * un,
        }
    }

    /// Einfeldt's bounds: the extreme of each side's acoustic speeds and the Roe-averaged ones.
    #[inline(always)]
    fn wave_speed_bounds(&self, wl: &Primitive<D>, wr: &Primitive<D>, axis: usize) -> (f64, f64) {
        let g = self.gas.gamma;
        let (inv_l, inv_r) = (1.0 / wl.rho, 1.0 / wr.rho);
        let cl = (g * wl.p * inv_l).sqrt();
        let cr = (g * wr.p * inv_r).sqrt();
        let sl = wl.rho.sqrt();
        let sr = wr.rho.sqrt();
        let wsum = 1.0 / (sl + sr);
        let hl = (self.gas.total_energy(wl.rho, Self::kinetic(wl), wl.p) + wl.p) * inv_l;
        let hr = (self.gas.total_energy(wr.rho, Self::kinetic(wr), wr.p) + wr.p) * inv_r;
        let mut roe_kinetic = 0.0;
        let mut roe_un = 0.0;
        for k in 0..D {
            let v = (sl * wl.u[k] + sr * wr.u[k]) * wsum;
            roe_kinetic += 0.5 * v * v;
            if k == axis {
                roe_un = v;
            }
        }
        let roe_h = (sl * hl + sr * hr) * wsum;
        let roe_c = ((g - 1.0) * (roe_h - roe_kinetic)).max(0.0).sqrt();
        let lo = (wl.u[axis] - cl).min(roe_un - roe_c);
        let hi = (wr.u[axis] + cr).max(roe_un + roe_c);
        (lo, hi)
    }
}
