//! HLL flux (Harten, Lax, van Leer 1983) with Einfeldt's wave-speed bounds, generic over the law.

use super::super::law::{ConservationLaw, Conserved, Euler, Primitive};
use super::RiemannSolver;

/// The HLL flux of any conservation law:
/// `F = (s⁺ F_L − s⁻ F_R + s⁺ s⁻ (U_R − U_L)) / (s⁺ − s⁻)` with `s⁻ = min(S_L, 0)`,
/// `s⁺ = max(S_R, 0)`, which is `F_L` for `S_L ≥ 0` and `F_R` for `S_R ≤ 0` (branch-free).
#[inline(always)]
pub fn hll<const D: usize, L: ConservationLaw<D>>(
    law: &L,
    wl: &L::Primitive,
    wr: &L::Primitive,
    axis: usize,
) -> L::Conserved {
    let (lo, hi) = law.wave_speed_bounds(wl, wr, axis);
    let sm = lo.min(0.0);
    let sp = hi.max(0.0);
    // sp − sm > 0 whenever a sound speed is positive; the guard keeps a degenerate face finite.
    let inv = 1.0 / (sp - sm).max(f64::MIN_POSITIVE);
    let fl = law.flux(wl, axis);
    let fr = law.flux(wr, axis);
    let ul = law.conserved(wl);
    let ur = law.conserved(wr);
    (fl * sp - fr * sm + (ur - ul) * (sp * sm)) * inv
}

/// HLL as a [`RiemannSolver`] of the Euler equations.
#[derive(Debug, Clone, Copy, Default)]
pub struct Hll;

impl<const D: usize> RiemannSolver<D> for Hll {
    #[inline(always)]
    fn flux(law: &Euler, wl: &Primitive<D>, wr: &Primitive<D>, axis: usize) -> Conserved<D> {
        hll(law, wl, wr, axis)
    }
}
