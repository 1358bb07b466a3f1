//! The kernels of one x-row: edge states by reconstruction, the positivity fallback, and
//! the face fluxes from the Riemann solver.

use super::Ctx;
use crate::gas::law::Primitive;
use crate::gas::recon::Reconstruction;
use crate::gas::riemann::RiemannSolver;
use crate::gas::state::{Fields, PrimitiveFields};

/// A face value below this fraction of the smaller adjacent cell value is not trusted.
const POSITIVITY_FRACTION: f64 = 0.5;

/// Edge values of one variable for the `cells` cells `first … first + cells − 1` (contiguous
/// in storage) with the stencil along stride `s`: a loop the compiler vectorises (five
/// contiguous input streams, two output streams, no branches).
#[inline(always)]
fn reconstruct<R: Reconstruction>(
    v: &[f64],
    first: usize,
    s: usize,
    cells: usize,
    regulariser: f64,
    lo: &mut [f64],
    hi: &mut [f64],
) {
    let st: [&[f64]; 5] = std::array::from_fn(|m| &v[first + m * s - 2 * s..][..cells]);
    let (lo, hi) = (&mut lo[..cells], &mut hi[..cells]);
    for j in 0..cells {
        let (l, h) = R::edges(
            [st[0][j], st[1][j], st[2][j], st[3][j], st[4][j]],
            regulariser,
        );
        lo[j] = l;
        hi[j] = h;
    }
}

/// Left (`lo`) and right (`hi`) edge states along stride `s` of the cells `first …`.
#[inline(always)]
pub(super) fn edges<const D: usize, R: Reconstruction>(
    ctx: &Ctx<'_, D>,
    first: usize,
    s: usize,
    cells: usize,
    lo: &mut PrimitiveFields<D>,
    hi: &mut PrimitiveFields<D>,
) {
    let [reg_rho, reg_u, reg_p] = ctx.regulariser;
    reconstruct::<R>(
        &ctx.prim.rho,
        first,
        s,
        cells,
        reg_rho,
        &mut lo.rho,
        &mut hi.rho,
    );
    reconstruct::<R>(&ctx.prim.p, first, s, cells, reg_p, &mut lo.p, &mut hi.p);
    for k in 0..D {
        reconstruct::<R>(
            &ctx.prim.u[k],
            first,
            s,
            cells,
            reg_u,
            &mut lo.u[k],
            &mut hi.u[k],
        );
    }
}

/// Whether a reconstructed side can be trusted: density and pressure above half the smaller
/// adjacent cell value (below that, the update risks turning them negative).
#[inline(always)]
fn trusted(rho: f64, p: f64, rho_floor: f64, p_floor: f64) -> bool {
    (rho > rho_floor) & (p > p_floor)
}

/// The states on both sides of `count` faces: `left` at `left_at + f`, `right` at
/// `right_at + f`.
pub(super) struct Sides<'s, const D: usize> {
    /// States on the left of the faces.
    pub(super) left: &'s mut PrimitiveFields<D>,
    /// Index in `left` of the first face's state.
    pub(super) left_at: usize,
    /// States on the right of the faces.
    pub(super) right: &'s mut PrimitiveFields<D>,
    /// Index in `right` of the first face's state.
    pub(super) right_at: usize,
}

/// Positivity: an untrusted side falls back to its cell average, i.e. first order at that
/// face; so do both sides of a face next to a troubled cell (one whose update went
/// non-physical).
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn limit_positivity<const D: usize>(
    ctx: &Ctx<'_, D>,
    first_left: usize,
    s: usize,
    count: usize,
    sides: &mut Sides<'_, D>,
) {
    let (rho_l, rho_r) = (
        &ctx.prim.rho[first_left..][..count],
        &ctx.prim.rho[first_left + s..][..count],
    );
    let (p_l, p_r) = (
        &ctx.prim.p[first_left..][..count],
        &ctx.prim.p[first_left + s..][..count],
    );
    let (t_l, t_r) = (
        &ctx.troubled[first_left..][..count],
        &ctx.troubled[first_left + s..][..count],
    );
    let (la, ra) = (sides.left_at, sides.right_at);
    let (left, right) = (&mut *sides.left, &mut *sides.right);
    let floors = |f: usize| {
        (
            POSITIVITY_FRACTION * rho_l[f].min(rho_r[f]),
            POSITIVITY_FRACTION * p_l[f].min(p_r[f]),
            (t_l[f] | t_r[f]) == 0,
        )
    };
    let mut any = 0u32;
    {
        let (lr, lp) = (&left.rho[la..][..count], &left.p[la..][..count]);
        let (rr, rp) = (&right.rho[ra..][..count], &right.p[ra..][..count]);
        for f in 0..count {
            let (rf, pf, smooth) = floors(f);
            let ok = smooth & trusted(lr[f], lp[f], rf, pf) & trusted(rr[f], rp[f], rf, pf);
            any += u32::from(!ok);
        }
    }
    if any == 0 {
        return;
    }
    for f in 0..count {
        let (rf, pf, smooth) = floors(f);
        if !(smooth && trusted(left.rho[la + f], left.p[la + f], rf, pf)) {
            left.rho[la + f] = rho_l[f];
            left.p[la + f] = p_l[f];
            for k in 0..D {
                left.u[k][la + f] = ctx.prim.u[k][first_left + f];
            }
        }
        if !(smooth && trusted(right.rho[ra + f], right.p[ra + f], rf, pf)) {
            right.rho[ra + f] = rho_r[f];
            right.p[ra + f] = p_r[f];
            for k in 0..D {
                right.u[k][ra + f] = ctx.prim.u[k][first_left + s + f];
            }
        }
    }
}

/// Face fluxes `ε_face F(W_L, W_R)` of `count` faces along `axis` from reconstructed sides;
/// face `f` lies between stored cells `first_left + f` and `first_left + f + s`.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
pub(super) fn riemann_row<const D: usize, S: RiemannSolver<D>>(
    ctx: &Ctx<'_, D>,
    first_left: usize,
    s: usize,
    axis: usize,
    count: usize,
    mut sides: Sides<'_, D>,
    out: &mut Fields<D>,
) {
    limit_positivity(ctx, first_left, s, count, &mut sides);
    let (left, right) = (&*sides.left, &*sides.right);
    let (la, ra) = (sides.left_at, sides.right_at);
    let eps_l = &ctx.porosity.eps[first_left..][..count];
    let eps_r = &ctx.porosity.eps[first_left + s..][..count];
    let (lr, lp) = (&left.rho[la..][..count], &left.p[la..][..count]);
    let (rr, rp) = (&right.rho[ra..][..count], &right.p[ra..][..count]);
    let lu: [&[f64]; D] = std::array::from_fn(|k| &left.u[k][la..][..count]);
    let ru: [&[f64]; D] = std::array::from_fn(|k| &right.u[k][ra..][..count]);
    let out_mass = &mut out.mass[..count];
    let out_energy = &mut out.energy[..count];
    let out_momentum: [&mut [f64]; D] = out.momentum.each_mut().map(|v| &mut v[..count]);
    for f in 0..count {
        let wl = Primitive {
            rho: lr[f],
            u: std::array::from_fn(|k| lu[k][f]),
            p: lp[f],
        };
        let wr = Primitive {
            rho: rr[f],
            u: std::array::from_fn(|k| ru[k][f]),
            p: rp[f],
        };
        let flux = S::flux(ctx.law, &wl, &wr, axis) * (0.5 * (eps_l[f] + eps_r[f]));
        out_mass[f] = flux.mass;
        for k in 0..D {
            out_momentum[k][f] = flux.momentum[k];
        }
        out_energy[f] = flux.energy;
    }
}
