//! The gas stepper: composes reconstruction, Riemann flux, porosity, sources and SSP-RK3.
//!
//! One right-hand-side evaluation walks the grid in blocks along the slowest axis (rayon
//! splits the blocks; each cell's value is computed by the same operations whatever the
//! thread count, so results do not depend on it). Inside a block, x-rows are processed in
//! storage order; for every axis the face fluxes of a row are computed in one contiguous loop
//! over x, reusing the upper faces of the previous row as the lower faces of the next.

use super::boundary::Boundaries;
use super::eos::IdealGas;
use super::grid::{GHOST, Grid};
use super::law::{ConservationLaw, Euler, Primitive};
use super::porosity::Porosity;
use super::recon::{FirstOrder, Reconstruction, Weno5, WenoZ};
use super::riemann::{Hll, Hllc, RiemannSolver};
use super::rk::{SSP_RK3, Stage};
use super::sources::Sources;
use super::state::{Fields, PrimitiveFields};
use rayon::prelude::*;
use std::ops::Range;
use std::sync::Mutex;

/// Fewest cells per axis: the WENO5 stencil spans five cells.
pub const MIN_CELLS: usize = 5;

/// A face value below this fraction of the smaller adjacent cell value is not trusted.
const POSITIVITY_FRACTION: f64 = 0.5;

/// Which reconstruction the stepper uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReconstructionKind {
    /// WENO5, Jiang-Shu weights.
    Weno5,
    /// WENO5, WENO-Z weights.
    WenoZ,
    /// Piecewise constant (first order).
    FirstOrder,
}

/// Which Riemann solver the stepper uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RiemannKind {
    /// HLL with Einfeldt's speeds.
    Hll,
    /// HLLC.
    Hllc,
}

/// Numerical choices of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Numerics {
    /// Reconstruction of the primitive variables.
    pub reconstruction: ReconstructionKind,
    /// Face flux.
    pub riemann: RiemannKind,
    /// Courant number in (0, 1].
    pub cfl: f64,
}

/// Reference values (ρ0, c0, P0) that make the WENO regulariser meaningful in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scales {
    /// Reference density (kg/m³).
    pub rho: f64,
    /// Reference speed (m/s).
    pub velocity: f64,
    /// Reference pressure (Pa).
    pub p: f64,
}

/// A step produced a non-physical state: where and when, and the state found there.
#[derive(Debug, Clone, PartialEq)]
pub struct NonPhysical {
    /// Time at the start of the failed step (s).
    pub t: f64,
    /// Interior multi-index of the first bad cell.
    pub cell: Vec<usize>,
    /// Its centre (m).
    pub position: Vec<f64>,
    /// Density found there (kg/m³).
    pub rho: f64,
    /// Velocity found there (m/s).
    pub u: Vec<f64>,
    /// Pressure found there (Pa).
    pub p: f64,
}

impl std::fmt::Display for NonPhysical {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "non-physical gas state in cell {:?} at x = {:?} m: rho = {:e} kg/m3, u = {:?} m/s, p = {:e} Pa",
            self.cell, self.position, self.rho, self.u, self.p
        )
    }
}

/// Totals over the interior: mass (kg), momentum (kg m/s), energy (J), per unit span in 1D/2D.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Totals<const D: usize> {
    /// Σ ερ V.
    pub mass: f64,
    /// Σ ερu V.
    pub momentum: [f64; D],
    /// Σ ερE V.
    pub energy: f64,
}

/// What one sweep writes into its target.
#[derive(Debug, Clone, Copy)]
enum Update {
    /// `target = L(U)`.
    Rhs,
    /// An SSP-RK3 stage: `target = a base + b (src + Δt L(src))`.
    Stage { stage: Stage, dt: f64 },
}

/// Per-worker buffers, reused across stages so the time loop does not allocate.
struct Scratch<const D: usize> {
    faces: Fields<D>,
    upper: Fields<D>,
    rhs: Fields<D>,
    lo: PrimitiveFields<D>,
    hi: PrimitiveFields<D>,
    carry: Vec<Vec<Carry<D>>>,
}

/// What a transverse sweep carries from one row to the next along its axis: the flux through
/// the row's lower face and the reconstructed upper-edge states of the row.
struct Carry<const D: usize> {
    flux: Fields<D>,
    hi: PrimitiveFields<D>,
}

impl<const D: usize> Scratch<D> {
    fn new(grid: &Grid<D>, len: usize) -> Self {
        let carry = (1..D)
            .map(|a| {
                let slots: usize = grid.cells[1..a].iter().product();
                (0..slots)
                    .map(|_| Carry {
                        flux: Fields::zeros(len),
                        // swapped with `Scratch::hi`, so the same length
                        hi: PrimitiveFields::zeros(len + 2),
                    })
                    .collect()
            })
            .collect();
        Self {
            faces: Fields::zeros(len + 1),
            upper: Fields::zeros(len),
            rhs: Fields::zeros(len),
            lo: PrimitiveFields::zeros(len + 2),
            hi: PrimitiveFields::zeros(len + 2),
            carry,
        }
    }
}

/// Raw component pointers of a field set that blocks write disjointly.
#[derive(Clone, Copy)]
struct SharedMut<const D: usize> {
    ptrs: [*mut f64; 2],
    momentum: [*mut f64; D],
}

// SAFETY: the pointers are only dereferenced through `rows`, whose callers write disjoint
// cell ranges (each x-row belongs to exactly one block) while the owner is mutably borrowed.
unsafe impl<const D: usize> Send for SharedMut<D> {}
unsafe impl<const D: usize> Sync for SharedMut<D> {}

impl<const D: usize> SharedMut<D> {
    fn new(first: &mut [f64], momentum: &mut [Vec<f64>; D], last: &mut [f64]) -> Self {
        Self {
            ptrs: [first.as_mut_ptr(), last.as_mut_ptr()],
            momentum: std::array::from_fn(|k| momentum[k].as_mut_ptr()),
        }
    }

    /// The components' cells `start..start+len`, in the order first, momentum, last.
    ///
    /// # Safety
    /// No other live reference may cover these cells, and the range must be in bounds.
    unsafe fn rows(&self, start: usize, len: usize) -> impl DoubleEndedIterator<Item = &mut [f64]> {
        let one = move |p: *mut f64| unsafe { std::slice::from_raw_parts_mut(p.add(start), len) };
        std::iter::once(one(self.ptrs[0]))
            .chain(self.momentum.iter().map(move |&p| one(p)))
            .chain(std::iter::once(one(self.ptrs[1])))
    }
}

/// Everything a sweep reads.
struct Ctx<'a, const D: usize> {
    grid: &'a Grid<D>,
    law: &'a Euler,
    prim: &'a PrimitiveFields<D>,
    porosity: &'a Porosity<D>,
    sources: Option<&'a Sources<D>>,
    regulariser: [f64; 3],
    base: &'a Fields<D>,
    src: &'a Fields<D>,
    troubled: &'a [u8],
}

/// What a sweep of `$solver` reads, with the stage source `$src` (a macro rather than a
/// method, so the sweep's target can be borrowed mutably from another field at the same time).
macro_rules! context {
    ($solver:ident, $src:expr) => {
        Ctx {
            grid: &$solver.grid,
            law: &$solver.law,
            prim: &$solver.prim,
            porosity: &$solver.porosity,
            sources: $solver.sources.as_ref(),
            regulariser: $solver.regulariser,
            base: &$solver.state,
            src: $src,
            troubled: &$solver.troubled,
        }
    };
}

/// The compressible volume-averaged gas on a `D`-dimensional grid (SPEC §3.1).
pub struct Solver<const D: usize> {
    grid: Grid<D>,
    law: Euler,
    numerics: Numerics,
    boundaries: Boundaries<D>,
    porosity: Porosity<D>,
    sources: Option<Sources<D>>,
    state: Fields<D>,
    stage: Fields<D>,
    spare: Fields<D>,
    prim: PrimitiveFields<D>,
    troubled: Vec<u8>,
    regulariser: [f64; 3],
    sweeper: Sweeper<D>,
    outflow: Outflow,
    t: f64,
    steps: u64,
}

/// Interior x-row numbers and x-range of a block along the slowest axis.
fn block_rows<const D: usize>(
    grid: &Grid<D>,
    block: &Range<usize>,
) -> (Range<usize>, usize, usize) {
    if D == 1 {
        (0..1, block.start, block.len())
    } else {
        let slab: usize = grid.cells[1..D - 1].iter().product();
        (block.start * slab..block.end * slab, 0, grid.cells[0])
    }
}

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
    left: &'s mut PrimitiveFields<D>,
    left_at: usize,
    right: &'s mut PrimitiveFields<D>,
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

/// Right-hand side of one block's rows, applied to `target` as `update` says.
#[inline(always)]
fn sweep_block<const D: usize, R: Reconstruction, S: RiemannSolver<D>>(
    ctx: &Ctx<'_, D>,
    block: &Range<usize>,
    scratch: &mut Scratch<D>,
    target: &SharedMut<D>,
    update: Update,
) -> Outflow {
    let grid = ctx.grid;
    let (rows, x0, len) = block_rows(grid, block);
    let mut outflow = Outflow::default();
    let face_area = |a: usize| -> f64 { (0..D).filter(|&k| k != a).map(|k| grid.dx[k]).product() };
    for r in rows {
        let idx = grid.row_multi_index(r);
        let start = grid.row_start(r) + x0;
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
            outflow.add(&scratch.faces, 0..1, -face_area(0));
        }
        if x0 + len == grid.cells[0] {
            outflow.add(&scratch.faces, len..len + 1, face_area(0));
        }
        let inv = 1.0 / grid.dx[0];
        for (rhs, faces) in scratch.rhs.components_mut().zip(scratch.faces.components()) {
            for (o, w) in rhs[..len].iter_mut().zip(faces[..len + 1].windows(2)) {
                *o = -(w[1] - w[0]) * inv;
            }
        }
        for a in 1..D {
            let sa = grid.stride[a];
            let mut slot = 0;
            let mut width = 1;
            for (i, n) in idx[1..a].iter().zip(&grid.cells[1..a]) {
                slot += i * width;
                width *= n;
            }
            let sweep_start = if a == D - 1 { block.start } else { 0 };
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
                outflow.add(&carry.flux, 0..len, -face_area(a));
            }
            if idx[a] == grid.cells[a] - 1 {
                outflow.add(&scratch.upper, 0..len, face_area(a));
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
        // Nozzling (SPEC §3.1): momentum p ∇ε with the same face values as the fluxes.
        let p = &ctx.prim.p[start..][..len];
        for k in 0..D {
            let grad = &ctx.porosity.gradient[k][start..][..len];
            for ((o, p), g) in scratch.rhs.momentum[k][..len].iter_mut().zip(p).zip(grad) {
                *o += p * g;
            }
        }
        if let Some(src) = ctx.sources {
            for k in 0..D {
                let grad = &ctx.porosity.gradient[k][start..][..len];
                let up = &src.particle_velocity[k][start..][..len];
                let sm = &src.momentum[k][start..][..len];
                for (f, o) in scratch.rhs.momentum[k][..len].iter_mut().enumerate() {
                    *o += sm[f];
                }
                for (f, o) in scratch.rhs.energy[..len].iter_mut().enumerate() {
                    *o += p[f] * up[f] * grad[f];
                }
            }
            let se = &src.energy[start..][..len];
            for (o, s) in scratch.rhs.energy[..len].iter_mut().zip(se) {
                *o += s;
            }
        }
        // SAFETY: row `r` of this block is written by this block only.
        let rows = unsafe { target.rows(start, len) };
        let inputs = ctx.base.components().zip(ctx.src.components());
        for ((t, (b, u)), l) in rows.zip(inputs).zip(scratch.rhs.components()) {
            let l = &l[..len];
            match update {
                Update::Rhs => t.copy_from_slice(l),
                Update::Stage { stage, dt } => {
                    let b = &b[start..][..len];
                    let u = &u[start..][..len];
                    for (((t, b), u), l) in t.iter_mut().zip(b).zip(u).zip(l) {
                        *t = stage.a * b + stage.b * (u + dt * l);
                    }
                }
            }
        }
    }
    outflow
}

/// Whether a density and pressure are positive and finite.
#[inline(always)]
fn physical(rho: f64, p: f64) -> bool {
    // `&` rather than `&&`: no branches, so the loops around it vectorise
    (rho > 0.0) & (rho < f64::INFINITY) & (p > 0.0) & (p < f64::INFINITY)
}

/// Redos of a stage with first-order faces around troubled cells before a step gives up.
pub const MAX_RETRIES: usize = 4;

/// The block decomposition, the chosen kernel and the per-worker buffers of the sweeps.
struct Sweeper<const D: usize> {
    sweep: SweepFn<D>,
    blocks: Vec<Range<usize>>,
    block_len: usize,
    pool: Mutex<Vec<Scratch<D>>>,
    outflows: Vec<Outflow>,
}

impl<const D: usize> Sweeper<D> {
    /// One sweep over all blocks into `target`; returns the outflow through the boundaries.
    fn run(&mut self, ctx: &Ctx<'_, D>, target: &mut Fields<D>, update: Update) -> Outflow {
        let target = SharedMut::new(&mut target.mass, &mut target.momentum, &mut target.energy);
        // one scratch per worker that can run at once, allocated on the first sweep only
        let workers = rayon::current_num_threads().min(self.blocks.len());
        let scratches = self.pool.get_mut().unwrap_or_else(|e| e.into_inner());
        while scratches.len() < workers {
            scratches.push(Scratch::new(ctx.grid, self.block_len));
        }
        let (sweep, pool, block_len) = (self.sweep, &self.pool, self.block_len);
        self.blocks
            .par_iter()
            .map(|block| {
                let popped = pool.lock().unwrap_or_else(|e| e.into_inner()).pop();
                let mut scratch = popped.unwrap_or_else(|| Scratch::new(ctx.grid, block_len));
                let out = sweep(ctx, block, &mut scratch, &target, update);
                pool.lock().unwrap_or_else(|e| e.into_inner()).push(scratch);
                out
            })
            .collect_into_vec(&mut self.outflows);
        // summed in block order, so the total does not depend on the thread count
        self.outflows
            .iter()
            .fold(Outflow::default(), |s, o| Outflow {
                mass: s.mass + o.mass,
                energy: s.energy + o.energy,
            })
    }
}

/// The sweep, instantiated for the chosen schemes.
type SweepFn<const D: usize> =
    fn(&Ctx<'_, D>, &Range<usize>, &mut Scratch<D>, &SharedMut<D>, Update) -> Outflow;

/// Mass and energy leaving through the domain's faces per unit time (kg/s, W; per unit span
/// in 1D/2D) in one right-hand-side evaluation, or integrated over time.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Outflow {
    /// Net mass flux out of the box.
    pub mass: f64,
    /// Net energy flux out of the box.
    pub energy: f64,
}

impl Outflow {
    /// Adds `sign × Σ_f flux[f]` over `faces` (sign carries the face area and direction).
    fn add<const D: usize>(&mut self, flux: &Fields<D>, faces: Range<usize>, sign: f64) {
        let sum = |v: &[f64]| v[faces.clone()].iter().sum::<f64>();
        self.mass += sign * sum(&flux.mass);
        self.energy += sign * sum(&flux.energy);
    }
}

/// The sweep compiled for AVX-512F, AVX2 or the baseline, chosen by run-time detection (the
/// kernels are `#[inline(always)]`, so they are compiled for the feature set of the function
/// they land in). No fused multiply-add is formed, so every path gives the same bits.
fn sweep_for<const D: usize>(numerics: &Numerics) -> SweepFn<D> {
    // One instantiation per instruction set; `$feature` is a string literal.
    macro_rules! isa {
        ($name:ident, $entry:ident, $feature:literal, $r:ty, $s:ty) => {
            #[target_feature(enable = $feature)]
            fn $name<const D: usize>(
                ctx: &Ctx<'_, D>,
                block: &Range<usize>,
                scratch: &mut Scratch<D>,
                target: &SharedMut<D>,
                update: Update,
            ) -> Outflow {
                sweep_block::<D, $r, $s>(ctx, block, scratch, target, update)
            }
            fn $entry<const D: usize>(
                ctx: &Ctx<'_, D>,
                block: &Range<usize>,
                scratch: &mut Scratch<D>,
                target: &SharedMut<D>,
                update: Update,
            ) -> Outflow {
                // SAFETY: only chosen after detecting the feature at run time.
                unsafe { $name::<D>(ctx, block, scratch, target, update) }
            }
        };
    }
    macro_rules! pick {
        ($r:ty, $s:ty) => {{
            #[cfg(target_arch = "x86_64")]
            {
                isa!(avx512, avx512_entry, "avx512f", $r, $s);
                isa!(avx2, avx2_entry, "avx2", $r, $s);
                if std::arch::is_x86_feature_detected!("avx512f") {
                    return avx512_entry::<D>;
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    return avx2_entry::<D>;
                }
            }
            sweep_block::<D, $r, $s>
        }};
    }
    use ReconstructionKind as Rk;
    use RiemannKind as Rs;
    match (numerics.reconstruction, numerics.riemann) {
        (Rk::Weno5, Rs::Hll) => pick!(Weno5, Hll),
        (Rk::Weno5, Rs::Hllc) => pick!(Weno5, Hllc),
        (Rk::WenoZ, Rs::Hll) => pick!(WenoZ, Hll),
        (Rk::WenoZ, Rs::Hllc) => pick!(WenoZ, Hllc),
        (Rk::FirstOrder, Rs::Hll) => pick!(FirstOrder, Hll),
        (Rk::FirstOrder, Rs::Hllc) => pick!(FirstOrder, Hllc),
    }
}

impl<const D: usize> Solver<D> {
    /// A solver with the gas in state `initial(x)` at every cell centre x; an error if that
    /// state is not physical somewhere.
    ///
    /// The grid must have at least [`MIN_CELLS`] cells per axis (the case layer checks this).
    pub fn new(
        grid: Grid<D>,
        gas: IdealGas,
        numerics: Numerics,
        boundaries: Boundaries<D>,
        porosity: Porosity<D>,
        scales: Scales,
        initial: impl Fn([f64; D]) -> Primitive<D>,
    ) -> Result<Self, NonPhysical> {
        let law = Euler { gas };
        let len = grid.padded_len();
        let mut state = Fields::zeros(len);
        for (r, start) in grid.row_starts().enumerate() {
            let idx = grid.row_multi_index(r);
            for i in 0..grid.cells[0] {
                let x = std::array::from_fn(|k| grid.centre(k, if k == 0 { i } else { idx[k] }));
                let q = law.conserved(&initial(x));
                let c = start + i;
                let eps = porosity.eps[c];
                state.mass[c] = eps * q.mass;
                for k in 0..D {
                    state.momentum[k][c] = eps * q.momentum[k];
                }
                state.energy[c] = eps * q.energy;
            }
        }
        let (blocks, block_len) = Self::blocks(&grid);
        let regulariser = [
            scales.rho * scales.rho,
            scales.velocity * scales.velocity,
            scales.p * scales.p,
        ]
        .map(|s| super::recon::weno5::EPS_JIANG_SHU * s);
        let mut solver = Self {
            stage: state.clone(),
            spare: state.clone(),
            prim: PrimitiveFields::zeros(len),
            troubled: vec![0; len],
            grid,
            law,
            numerics,
            boundaries,
            porosity,
            sources: None,
            state,
            regulariser,
            sweeper: Sweeper {
                sweep: sweep_for::<D>(&numerics),
                blocks,
                block_len,
                pool: Mutex::new(Vec::new()),
                outflows: Vec::new(),
            },
            outflow: Outflow::default(),
            t: 0.0,
            steps: 0,
        };
        solver.refresh_primitives()?;
        Ok(solver)
    }

    /// Blocks along the slowest axis: about 16k cells each, at least 8 slabs in 2D/3D.
    fn blocks(grid: &Grid<D>) -> (Vec<Range<usize>>, usize) {
        let n = grid.cells[D - 1];
        let slab: usize = grid.cells[..D - 1].iter().product();
        let size = if D == 1 {
            4096
        } else {
            16384usize.div_ceil(slab).max(8)
        }
        .min(n);
        let blocks = (0..n.div_ceil(size))
            .map(|b| b * size..((b + 1) * size).min(n))
            .collect();
        let len = if D == 1 { size } else { grid.cells[0] };
        (blocks, len)
    }

    /// The grid.
    pub fn grid(&self) -> &Grid<D> {
        &self.grid
    }

    /// The equation of state.
    pub fn gas(&self) -> &IdealGas {
        &self.law.gas
    }

    /// The numerics.
    pub fn numerics(&self) -> &Numerics {
        &self.numerics
    }

    /// Time (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Conserved variables (ερ, ερu, ερE) of every stored cell.
    pub fn conserved(&self) -> &Fields<D> {
        &self.state
    }

    /// Pure-gas primitives of every stored cell, consistent with [`Solver::conserved`].
    pub fn primitives(&self) -> &PrimitiveFields<D> {
        &self.prim
    }

    /// The porosity field.
    pub fn porosity(&self) -> &Porosity<D> {
        &self.porosity
    }

    /// Replaces the porosity (interior of a stored-cell array), keeping (ερ, ερu, ερE) so gas
    /// mass stays exactly conserved; primitives are recomputed (SPEC §3.1).
    pub fn set_porosity(&mut self, eps: Vec<f64>) -> Result<(), NonPhysical> {
        self.porosity = Porosity::from_cells(&self.grid, &self.boundaries, eps);
        self.refresh_primitives()
    }

    /// Replaces the porosity keeping the primitive state (ρ, u, P) of every cell, so
    /// (ερ, ερu, ερE) scale with ε: for setting up an initial condition in a new ε field.
    pub fn set_initial_porosity(&mut self, eps: Vec<f64>) -> Result<(), NonPhysical> {
        for c in self.grid.interior_indices() {
            let ratio = eps[c] / self.porosity.eps[c];
            for field in self.state.components_mut() {
                field[c] *= ratio;
            }
        }
        self.set_porosity(eps)
    }

    /// The interphase sources, created (zero) on first use; they act in every later stage.
    pub fn sources_mut(&mut self) -> &mut Sources<D> {
        let len = self.grid.padded_len();
        self.sources.get_or_insert_with(|| Sources::zeros(len))
    }

    /// Recomputes primitives and ghosts from the conserved state.
    fn refresh_primitives(&mut self) -> Result<(), NonPhysical> {
        let bad = Self::primitives_from(
            &self.grid,
            &self.law,
            &self.porosity,
            &self.sweeper.blocks,
            &self.state,
            &mut self.prim,
        );
        self.boundaries.fill_primitive(&self.grid, &mut self.prim);
        match bad {
            Some(c) => Err(self.non_physical(c, &self.state)),
            None => Ok(()),
        }
    }

    /// Primitive recovery in the interior; returns the first cell (storage order) that is not
    /// physical.
    fn primitives_from(
        grid: &Grid<D>,
        law: &Euler,
        porosity: &Porosity<D>,
        blocks: &[Range<usize>],
        q: &Fields<D>,
        prim: &mut PrimitiveFields<D>,
    ) -> Option<usize> {
        let target = SharedMut::new(&mut prim.rho, &mut prim.u, &mut prim.p);
        let gm1 = law.gas.gamma - 1.0;
        blocks
            .par_iter()
            .filter_map(|block| {
                let (rows, x0, len) = block_rows(grid, block);
                let mut first_bad = None;
                for r in rows {
                    let start = grid.row_start(r) + x0;
                    // SAFETY: each row belongs to one block.
                    let mut out = unsafe { target.rows(start, len) };
                    let (Some(rho), Some(p)) = (out.next(), out.next_back()) else {
                        unreachable!("primitive fields have density and pressure")
                    };
                    let mut u: [&mut [f64]; D] = std::array::from_fn(|_| &mut [][..]);
                    for (slot, v) in u.iter_mut().zip(out) {
                        *slot = v;
                    }
                    let eps = &porosity.eps[start..][..len];
                    let mass = &q.mass[start..][..len];
                    let energy = &q.energy[start..][..len];
                    let momentum: [&[f64]; D] =
                        std::array::from_fn(|k| &q.momentum[k][start..][..len]);
                    let mut row_bad = false;
                    for f in 0..len {
                        // two divisions a cell, the rest multiplies
                        let inv_eps = 1.0 / eps[f];
                        let inv_mass = 1.0 / mass[f];
                        let r = mass[f] * inv_eps;
                        let mut kinetic = 0.0;
                        for (u, m) in u.iter_mut().zip(&momentum) {
                            let v = m[f] * inv_mass;
                            u[f] = v;
                            kinetic += 0.5 * v * v;
                        }
                        let pf = gm1 * (energy[f] * inv_eps - r * kinetic);
                        rho[f] = r;
                        p[f] = pf;
                        row_bad |= !physical(r, pf);
                    }
                    if row_bad && first_bad.is_none() {
                        first_bad = (0..len)
                            .find(|&f| !physical(rho[f], p[f]))
                            .map(|f| start + f);
                    }
                }
                first_bad
            })
            .min()
    }

    fn non_physical(&self, c: usize, q: &Fields<D>) -> NonPhysical {
        let mut rest = c;
        let cell: Vec<usize> = (0..D)
            .map(|k| {
                let i = rest % self.grid.padded[k];
                rest /= self.grid.padded[k];
                i - GHOST
            })
            .collect();
        let position = (0..D).map(|k| self.grid.centre(k, cell[k])).collect();
        let eps = self.porosity.eps[c];
        let rho = q.mass[c] / eps;
        let u: Vec<f64> = (0..D).map(|k| q.momentum[k][c] / q.mass[c]).collect();
        let kinetic = 0.5 * u.iter().map(|v| v * v).sum::<f64>();
        NonPhysical {
            t: self.t,
            cell,
            position,
            rho,
            p: self.law.gas.pressure(rho, kinetic, q.energy[c] / eps),
            u,
        }
    }

    /// The CFL time step `cfl / max_c Σ_k (|u_k| + c) / Δx_k`.
    pub fn stable_dt(&self) -> f64 {
        let grid = &self.grid;
        let prim = &self.prim;
        let gas = &self.law.gas;
        let inv_dx = grid.dx.map(|d| 1.0 / d);
        let max_rate = self
            .sweeper
            .blocks
            .par_iter()
            .map(|block| {
                let (rows, x0, len) = block_rows(grid, block);
                let mut m = 0.0f64;
                for r in rows {
                    let start = grid.row_start(r) + x0;
                    for c in start..start + len {
                        let sound = gas.sound_speed(prim.rho[c], prim.p[c]);
                        let mut rate = 0.0;
                        for (u, inv) in prim.u.iter().zip(&inv_dx) {
                            rate += (u[c].abs() + sound) * inv;
                        }
                        m = m.max(rate);
                    }
                }
                m
            })
            .reduce(|| 0.0, f64::max);
        self.numerics.cfl / max_rate
    }

    /// The right-hand side `L(U)` of the current state into `out` (stored-cell arrays; ghosts
    /// untouched). For benchmarks and tests; stepping does not use it.
    pub fn rhs(&mut self, out: &mut Fields<D>) {
        let ctx = context!(self, &self.state);
        self.sweeper.run(&ctx, out, Update::Rhs);
    }

    /// One SSP-RK3 step of length `dt`.
    ///
    /// A stage that leaves a cell non-physical is redone with first-order faces around the
    /// troubled cells (up to [`MAX_RETRIES`] times); if that does not help, the state stays at
    /// the start of the step and the error says where.
    pub fn step(&mut self, dt: f64) -> Result<(), NonPhysical> {
        let mut stage_outflow = [Outflow::default(); 3];
        for (k, stage) in SSP_RK3.iter().enumerate() {
            let update = Update::Stage { stage: *stage, dt };
            let mut retries = 0;
            loop {
                let (src, target) = match k {
                    0 => (&self.state, &mut self.stage),
                    1 => (&self.stage, &mut self.spare),
                    _ => (&self.spare, &mut self.stage),
                };
                let ctx = context!(self, src);
                stage_outflow[k] = self.sweeper.run(&ctx, target, update);
                let target: &Fields<D> = target;
                let bad = Self::primitives_from(
                    &self.grid,
                    &self.law,
                    &self.porosity,
                    &self.sweeper.blocks,
                    target,
                    &mut self.prim,
                );
                let Some(first) = bad else { break };
                if retries == MAX_RETRIES {
                    let failed = if k == 1 { &self.spare } else { &self.stage };
                    let err = self.non_physical(first, failed);
                    self.troubled.iter_mut().for_each(|t| *t = 0);
                    self.refresh_primitives()?;
                    return Err(err);
                }
                retries += 1;
                for c in self.grid.interior_indices() {
                    if !physical(self.prim.rho[c], self.prim.p[c]) {
                        self.troubled[c] = 1;
                    }
                }
                // Back to the primitives of the stage's source for the retry.
                Self::primitives_from(
                    &self.grid,
                    &self.law,
                    &self.porosity,
                    &self.sweeper.blocks,
                    src,
                    &mut self.prim,
                );
                self.boundaries.fill_primitive(&self.grid, &mut self.prim);
            }
            if retries > 0 {
                self.troubled.iter_mut().for_each(|t| *t = 0);
            }
            self.boundaries.fill_primitive(&self.grid, &mut self.prim);
        }
        std::mem::swap(&mut self.state, &mut self.stage);
        for (stage, o) in SSP_RK3.iter().zip(&stage_outflow) {
            self.outflow.mass += dt * stage.flux_weight * o.mass;
            self.outflow.energy += dt * stage.flux_weight * o.energy;
        }
        self.t += dt;
        self.steps += 1;
        Ok(())
    }

    /// Mass (kg) and energy (J) that have left through the boundaries since the start (per
    /// unit span in 1D/2D): the totals now plus this equal the initial totals, to round-off.
    pub fn boundary_outflow(&self) -> Outflow {
        self.outflow
    }

    /// Totals of mass, momentum and energy over the interior (in storage order, so the sum
    /// does not depend on the thread count).
    pub fn totals(&self) -> Totals<D> {
        let v = self.grid.cell_volume();
        let mut t = Totals {
            mass: 0.0,
            momentum: [0.0; D],
            energy: 0.0,
        };
        for c in self.grid.interior_indices() {
            t.mass += self.state.mass[c];
            for k in 0..D {
                t.momentum[k] += self.state.momentum[k][c];
            }
            t.energy += self.state.energy[c];
        }
        t.mass *= v;
        t.momentum = t.momentum.map(|m| m * v);
        t.energy *= v;
        t
    }

    /// Primitive state of a stored cell.
    pub fn primitive_at(&self, c: usize) -> Primitive<D> {
        Primitive {
            rho: self.prim.rho[c],
            u: std::array::from_fn(|k| self.prim.u[k][c]),
            p: self.prim.p[c],
        }
    }

    /// The solver's own state for a checkpoint: time, step count, cumulative boundary
    /// outflow and the conserved fields.
    pub fn save(&self) -> super::state::SolverState<D> {
        super::state::SolverState {
            t: self.t,
            steps: self.steps,
            outflow: self.outflow,
            conserved: self.state.clone(),
        }
    }

    /// Continues from a [`Solver::save`]d state. Call [`Solver::set_porosity`] afterwards
    /// with the porosity the state was saved with (it recomputes the primitives). An error
    /// names a field whose length does not fit the grid.
    pub fn restore(&mut self, saved: super::state::SolverState<D>) -> Result<(), String> {
        let len = self.grid.padded_len();
        let state = saved.conserved;
        for (name, field) in [("mass", &state.mass), ("energy", &state.energy)]
            .into_iter()
            .chain(state.momentum.iter().map(|m| ("momentum", m)))
        {
            if field.len() != len {
                return Err(format!(
                    "gas {name} has {} stored cells, the grid {len}",
                    field.len()
                ));
            }
        }
        self.stage = state.clone();
        self.spare = state.clone();
        self.state = state;
        self.t = saved.t;
        self.steps = saved.steps;
        self.outflow = saved.outflow;
        Ok(())
    }
}
