//! The kernels of one x-row: edge states by reconstruction, the positivity fallback, and
//! the face fluxes from the Riemann solver.

use super::{Ctx, Scratch};
use crate::gas::grid::Grid;
use crate::gas::law::Primitive;
use crate::gas::recon::Reconstruction;
use crate::gas::riemann::RiemannSolver;
use crate::gas::solver::Outflow;
use crate::gas::state::{Fields, PrimitiveFields};

/// One interior x-row of a block.
pub(super) struct Row<const D: usize> {
    /// Interior multi-index (component 0 unused: `x0` and `len` give the x-range).
    pub(super) idx: [usize; D],
    /// Stored index of the first cell.
    pub(super) start: usize,
    /// Number of cells.
    pub(super) len: usize,
    /// Interior x-index of the first cell.
    pub(super) x0: usize,
    /// Index along the slowest axis where the row's block begins.
    pub(super) block_start: usize,
}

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
fn edges<const D: usize, R: Reconstruction>(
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
struct Sides<'s, const D: usize> {
    /// States on the left of the faces.
    left: &'s mut PrimitiveFields<D>,
    /// Index in `left` of the first face's state.
    left_at: usize,
    /// States on the right of the faces.
    right: &'s mut PrimitiveFields<D>,
    /// Index in `right` of the first face's state.
    right_at: usize,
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
fn riemann_row<const D: usize, S: RiemannSolver<D>>(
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

/// Area of a face normal to `axis`: the product of the other cell widths (per unit span in
/// 1D/2D).
#[inline(always)]
fn face_area<const D: usize>(grid: &Grid<D>, axis: usize) -> f64 {
    (0..D).filter(|&k| k != axis).map(|k| grid.dx[k]).product()
}

/// `rhs = −(F_{i+½} − F_{i−½}) / Δx` of the row; its faces on the domain boundary go into
/// `outflow`.
#[inline(always)]
pub(super) fn x_divergence<const D: usize, R: Reconstruction, S: RiemannSolver<D>>(
    ctx: &Ctx<'_, D>,
    row: &Row<D>,
    scratch: &mut Scratch<D>,
    outflow: &mut Outflow,
) {
    let grid = ctx.grid;
    let (start, len, x0) = (row.start, row.len, row.x0);
    // Along x the cells are contiguous: one reconstruction of the len + 2 cells around
    // the row gives both sides of its len + 1 faces.
    let (lo, hi) = (&mut scratch.lo, &mut scratch.hi);
    edges::<D, R>(ctx, start - 1, 1, len + 2, lo, hi);
    let sides = Sides {
        left: hi,
        left_at: 0,
        right: lo,
        right_at: 1,
    };
    riemann_row::<D, S>(ctx, start - 1, 1, 0, len + 1, sides, &mut scratch.faces);
    if x0 == 0 {
        outflow.add(&scratch.faces, 0..1, -face_area(grid, 0));
    }
    if x0 + len == grid.cells[0] {
        outflow.add(&scratch.faces, len..len + 1, face_area(grid, 0));
    }
    let inv = 1.0 / grid.dx[0];
    for (rhs, faces) in scratch.rhs.components_mut().zip(scratch.faces.components()) {
        for (o, w) in rhs[..len].iter_mut().zip(faces[..len + 1].windows(2)) {
            *o = -(w[1] - w[0]) * inv;
        }
    }
}

/// Which of axis `a`'s carries belongs to the row at `idx`: the row's position in the axes
/// between x and `a` (the carry is shared along `a` and the axes above it).
#[inline(always)]
fn carry_slot<const D: usize>(grid: &Grid<D>, idx: &[usize; D], a: usize) -> usize {
    let mut slot = 0;
    let mut width = 1;
    for (i, n) in idx[1..a].iter().zip(&grid.cells[1..a]) {
        slot += i * width;
        width *= n;
    }
    slot
}

/// `rhs −= (F_{j+½} − F_{j−½}) / Δx_a` of the row along transverse axis `a`. The lower face's
/// flux is carried from the previous row along `a` (computed here for the first row of the
/// sweep); the upper face's is computed and carried on. Faces on the domain boundary go into
/// `outflow`.
#[inline(always)]
pub(super) fn transverse_divergence<const D: usize, R: Reconstruction, S: RiemannSolver<D>>(
    ctx: &Ctx<'_, D>,
    row: &Row<D>,
    a: usize,
    scratch: &mut Scratch<D>,
    outflow: &mut Outflow,
) {
    let grid = ctx.grid;
    let (idx, start, len) = (&row.idx, row.start, row.len);
    let sa = grid.stride[a];
    let slot = carry_slot(grid, idx, a);
    let sweep_start = if a == D - 1 { row.block_start } else { 0 };
    let carry = &mut scratch.carry[a - 1][slot];
    let (lo, hi) = (&mut scratch.lo, &mut scratch.hi);
    if idx[a] == sweep_start {
        // the lower face of the sweep's first row: edges of the row below and this one
        edges::<D, R>(ctx, start - sa, sa, len, lo, &mut carry.hi);
        edges::<D, R>(ctx, start, sa, len, lo, hi);
        let sides = Sides {
            left: &mut carry.hi,
            left_at: 0,
            right: lo,
            right_at: 0,
        };
        riemann_row::<D, S>(ctx, start - sa, sa, a, len, sides, &mut carry.flux);
        std::mem::swap(&mut carry.hi, hi);
    }
    // the upper face: this row's upper edges (carried) and the next row's lower ones
    edges::<D, R>(ctx, start + sa, sa, len, lo, hi);
    let sides = Sides {
        left: &mut carry.hi,
        left_at: 0,
        right: lo,
        right_at: 0,
    };
    riemann_row::<D, S>(ctx, start, sa, a, len, sides, &mut scratch.upper);
    std::mem::swap(&mut carry.hi, hi);
    if idx[a] == 0 {
        outflow.add(&carry.flux, 0..len, -face_area(grid, a));
    }
    if idx[a] == grid.cells[a] - 1 {
        outflow.add(&scratch.upper, 0..len, face_area(grid, a));
    }
    let carry = &mut carry.flux;
    let inv = 1.0 / grid.dx[a];
    for ((rhs, up), lo) in scratch
        .rhs
        .components_mut()
        .zip(scratch.upper.components())
        .zip(carry.components())
    {
        for ((o, u), l) in rhs[..len].iter_mut().zip(&up[..len]).zip(&lo[..len]) {
            *o -= (u - l) * inv;
        }
    }
    std::mem::swap(&mut scratch.upper, carry);
}

/// Adds the nozzling term P ∇ε to the row's momentum (docs/physics.md §3.1), with the same face values as
/// the fluxes, and the interphase sources when there are any: S_m to the momentum, S_e and
/// P u_p · ∇ε to the energy.
#[inline(always)]
pub(super) fn add_sources<const D: usize>(ctx: &Ctx<'_, D>, row: &Row<D>, rhs: &mut Fields<D>) {
    let (start, len) = (row.start, row.len);
    let p = &ctx.prim.p[start..][..len];
    for k in 0..D {
        let grad = &ctx.porosity.gradient[k][start..][..len];
        for ((o, p), g) in rhs.momentum[k][..len].iter_mut().zip(p).zip(grad) {
            *o += p * g;
        }
    }
    if let Some(src) = ctx.sources {
        for k in 0..D {
            let grad = &ctx.porosity.gradient[k][start..][..len];
            let up = &src.particle_velocity[k][start..][..len];
            let sm = &src.momentum[k][start..][..len];
            for (f, o) in rhs.momentum[k][..len].iter_mut().enumerate() {
                *o += sm[f];
            }
            for (f, o) in rhs.energy[..len].iter_mut().enumerate() {
                *o += p[f] * up[f] * grad[f];
            }
        }
        let se = &src.energy[start..][..len];
        for (o, s) in rhs.energy[..len].iter_mut().zip(se) {
            *o += s;
        }
    }
}
