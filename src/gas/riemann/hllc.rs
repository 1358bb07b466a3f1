//! HLLC flux (Toro, Spruce, Speares 1994): HLL with the contact wave restored, Euler-specific.

use super::super::law::{ConservationLaw, Conserved, Euler, Primitive};
use super::RiemannSolver;

/// HLLC as a [`RiemannSolver`]: Toro (2009) Eqs 10.37-10.39 with Einfeldt's outer speeds.
#[derive(Debug, Clone, Copy, Default)]
pub struct Hllc;

/// Star state `U*_K` of side K (Toro Eq 10.39).
#[inline(always)]
fn star<const D: usize>(
    law: &Euler,
    w: &Primitive<D>,
    s: f64,
    s_star: f64,
    axis: usize,
) -> Conserved<D> {
    let un = w.u[axis];
    let factor = w.rho * (s - un) / (s - s_star);
    let energy = law.gas.total_energy(w.rho, Euler::kinetic(w), w.p) / w.rho;
    let mut momentum = w.u.map(|v| factor * v);
    momentum[axis] = factor * s_star;
    Conserved {
        mass: factor,
        momentum,
        energy: factor * (energy + (s_star - un) * (s_star + w.p / (w.rho * (s - un)))),
    }
}

impl<const D: usize> RiemannSolver<D> for Hllc {
    #[inline(always)]
    fn flux(law: &Euler, wl: &Primitive<D>, wr: &Primitive<D>, axis: usize) -> Conserved<D> {
        let (sl, sr) = law.wave_speed_bounds(wl, wr, axis);
        let (ul, ur) = (wl.u[axis], wr.u[axis]);
        let ml = wl.rho * (sl - ul);
        let mr = wr.rho * (sr - ur);
        let s_star = (wr.p - wl.p + ml * ul - mr * ur) / (ml - mr);
        let fl = law.flux(wl, axis);
        let fr = law.flux(wr, axis);
        if sl >= 0.0 {
            fl
        } else if sr <= 0.0 {
            fr
        } else if s_star >= 0.0 {
            fl + (star(law, wl, sl, s_star, axis) - law.conserved(wl)) * sl
        } else {
            fr + (star(law, wr, sr, s_star, axis) - law.conserved(wr)) * sr
        }
    }
}
