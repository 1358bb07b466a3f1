//! The block-parallel passes over the gas grid: the right-hand-side sweep (chosen per scheme
//! pair and instruction set), primitive recovery and the CFL wave rate.
//!
//! Every pass walks the grid in blocks along the slowest axis (rayon splits the blocks; each
//! cell's value is computed by the same operations whatever the thread count, so results do
//! not depend on it). Inside a block, x-rows are processed in storage order; for every axis
//! the face fluxes of a row are computed in one contiguous loop over x, reusing the upper
//! faces of the previous row as the lower faces of the next.
//!
//! The only `unsafe` of the gas solver is here: blocks write disjoint x-rows of one output
//! through [`SharedMut`].

mod row;

use super::eos::IdealGas;
use super::grid::Grid;
use super::law::Euler;
use super::numerics::{Numerics, ReconstructionKind, RiemannKind};
use super::porosity::Porosity;
use super::recon::{FirstOrder, Reconstruction, Weno5, WenoZ};
use super::riemann::{Hll, Hllc, RiemannSolver};
use super::rk::Stage;
use super::solver::Outflow;
use super::sources::Sources;
use super::state::{Fields, PrimitiveFields};
use rayon::prelude::*;
use row::Row;
use std::ops::Range;
use std::sync::Mutex;

/// What one sweep writes into its target.
#[derive(Debug, Clone, Copy)]
pub(super) enum Update {
    /// `target = L(U)`.
    Rhs,
    /// An SSP-RK3 stage: `target = a base + b (src + Δt L(src))`.
    Stage { stage: Stage, dt: f64 },
}

/// Per-worker buffers, reused across stages so the time loop does not allocate.
struct Scratch<const D: usize> {
    /// x-fluxes of a row's `len + 1` faces.
    faces: Fields<D>,
    /// Transverse fluxes through a row's upper faces.
    upper: Fields<D>,
    /// The row's right-hand side `L(U)`.
    rhs: Fields<D>,
    /// Reconstructed left edges (`i−½⁺`) of the cells.
    lo: PrimitiveFields<D>,
    /// Reconstructed right edges (`i+½⁻`) of the cells.
    hi: PrimitiveFields<D>,
    /// Per transverse axis `a` (index `a − 1`), one carry per row position in the axes below.
    carry: Vec<Vec<Carry<D>>>,
}

/// What a transverse sweep carries from one row to the next along its axis: the flux through
/// the row's lower face and the reconstructed upper-edge states of the row.
struct Carry<const D: usize> {
    /// Flux through the lower face of the next row.
    flux: Fields<D>,
    /// Upper-edge states of the last row.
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
pub(super) struct Ctx<'a, const D: usize> {
    /// The grid.
    pub(super) grid: &'a Grid<D>,
    /// The Euler equations.
    pub(super) law: &'a Euler,
    /// Primitives of `src`, ghosts filled.
    pub(super) prim: &'a PrimitiveFields<D>,
    /// Porosity and its gradient.
    pub(super) porosity: &'a Porosity<D>,
    /// Interphase sources, if any.
    pub(super) sources: Option<&'a Sources<D>>,
    /// WENO regulariser of ρ, u and P.
    pub(super) regulariser: [f64; 3],
    /// The step's initial state U^n.
    pub(super) base: &'a Fields<D>,
    /// The stage's source U^(k−1).
    pub(super) src: &'a Fields<D>,
    /// 1 where a cell went non-physical and its faces fall back to first order.
    pub(super) troubled: &'a [u8],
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

/// Right-hand side of one block's rows, applied to `target` as `update` says: per x-row, the
/// x-flux divergence, each transverse one, then the nozzling and interphase sources.
#[inline(always)]
fn sweep_block<const D: usize, R: Reconstruction, S: RiemannSolver<D>>(
    task: Task<'_, D>,
    scratch: &mut Scratch<D>,
) -> Outflow {
    let Task {
        ctx,
        block,
        target,
        update,
    } = task;
    let grid = ctx.grid;
    let (rows, x0, len) = block_rows(grid, block);
    let mut outflow = Outflow::default();
    for r in rows {
        let row = Row {
            idx: grid.row_multi_index(r),
            start: grid.row_start(r) + x0,
            len,
            x0,
            block_start: block.start,
        };
        row::x_divergence::<D, R, S>(ctx, &row, scratch, &mut outflow);
        for a in 1..D {
            row::transverse_divergence::<D, R, S>(ctx, &row, a, scratch, &mut outflow);
        }
        row::add_sources(ctx, &row, &mut scratch.rhs);
        let start = row.start;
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
pub(super) fn physical(rho: f64, p: f64) -> bool {
    // `&` rather than `&&`: no branches, so the loops around it vectorise
    (rho > 0.0) & (rho < f64::INFINITY) & (p > 0.0) & (p < f64::INFINITY)
}

/// The block decomposition, the chosen kernel and the per-worker buffers of the sweeps.
pub(super) struct Sweeper<const D: usize> {
    sweep: SweepFn<D>,
    blocks: Vec<Range<usize>>,
    block_len: usize,
    pool: Mutex<Vec<Scratch<D>>>,
    outflows: Vec<Outflow>,
}

impl<const D: usize> Sweeper<D> {
    /// The blocks of `grid` and the sweep compiled for `numerics` on this machine.
    pub(super) fn new(grid: &Grid<D>, numerics: &Numerics) -> Self {
        let (blocks, block_len) = Self::blocks(grid);
        Self {
            sweep: sweep_for::<D>(numerics),
            blocks,
            block_len,
            pool: Mutex::new(Vec::new()),
            outflows: Vec::new(),
        }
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

    /// One sweep over all blocks into `target`; returns the outflow through the boundaries.
    pub(super) fn run(
        &mut self,
        ctx: &Ctx<'_, D>,
        target: &mut Fields<D>,
        update: Update,
    ) -> Outflow {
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
                let task = Task {
                    ctx,
                    block,
                    target: &target,
                    update,
                };
                let out = sweep(task, &mut scratch);
                pool.lock().unwrap_or_else(|e| e.into_inner()).push(scratch);
                out
            })
            .collect_into_vec(&mut self.outflows);
        // summed in block order, so the total does not depend on the thread count
        self.outflows
            .iter()
            .fold(Outflow::default(), |s, o| Outflow {
                mass: s.mass + o.mass,
                momentum: std::array::from_fn(|k| s.momentum[k] + o.momentum[k]),
                energy: s.energy + o.energy,
            })
    }

    /// Primitive recovery of `q` into `prim` in the interior; returns the first cell (storage order) that is not
    /// physical.
    pub(super) fn primitives(
        &self,
        grid: &Grid<D>,
        law: &Euler,
        porosity: &Porosity<D>,
        q: &Fields<D>,
        prim: &mut PrimitiveFields<D>,
    ) -> Option<usize> {
        let target = SharedMut::new(&mut prim.rho, &mut prim.u, &mut prim.p);
        let gm1 = law.gas.gamma - 1.0;
        self.blocks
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

    /// The largest `Σ_k (|u_k| + c) / Δx_k` over the interior cells.
    pub(super) fn max_wave_rate(
        &self,
        grid: &Grid<D>,
        gas: &IdealGas,
        prim: &PrimitiveFields<D>,
    ) -> f64 {
        let inv_dx = grid.dx.map(|d| 1.0 / d);
        self.blocks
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
            .reduce(|| 0.0, f64::max)
    }
}

/// The sweep, instantiated for the chosen schemes.
type SweepFn<const D: usize> = fn(Task<'_, D>, &mut Scratch<D>) -> Outflow;

/// One block of one sweep: what to read, which rows, where and how to write.
#[derive(Clone, Copy)]
struct Task<'a, const D: usize> {
    ctx: &'a Ctx<'a, D>,
    block: &'a Range<usize>,
    target: &'a SharedMut<D>,
    update: Update,
}

impl Outflow {
    /// Adds `sign × Σ_f flux[f]` over `faces` (sign carries the face area and direction).
    fn add<const D: usize>(&mut self, flux: &Fields<D>, faces: Range<usize>, sign: f64) {
        let sum = |v: &[f64]| v[faces.clone()].iter().sum::<f64>();
        self.mass += sign * sum(&flux.mass);
        for (total, m) in self.momentum.iter_mut().zip(&flux.momentum) {
            *total += sign * sum(m);
        }
        self.energy += sign * sum(&flux.energy);
    }
}

/// The sweep compiled for AVX-512F, AVX2 or the baseline, chosen by run-time detection (the
/// kernels are `#[inline(always)]`, so they are compiled for the feature set of the function
/// they land in). No fused multiply-add is formed, so every path gives the same bits.
fn sweep_for<const D: usize>(numerics: &Numerics) -> SweepFn<D> {
    // One instantiation per instruction set; `$feature` is a string literal.
    macro_rules! isa {
        ($name:ident, $feature:literal, $r:ty, $s:ty) => {{
            #[target_feature(enable = $feature)]
            fn $name<const D: usize>(task: Task<'_, D>, scratch: &mut Scratch<D>) -> Outflow {
                sweep_block::<D, $r, $s>(task, scratch)
            }
            // SAFETY: only chosen after detecting the feature at run time.
            let entry: SweepFn<D> = |task, scratch| unsafe { $name::<D>(task, scratch) };
            entry
        }};
    }
    macro_rules! pick {
        ($r:ty, $s:ty) => {{
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx512f") {
                    return isa!(avx512, "avx512f", $r, $s);
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    return isa!(avx2, "avx2", $r, $s);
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
