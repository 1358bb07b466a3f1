//! The gas stepper: composes reconstruction, Riemann flux, porosity, sources and SSP-RK3.
//!
//! This file is the solver's API (construction, stepping, accessors, totals); the parallel
//! passes over the grid, and all their `unsafe`, are in `gas/sweep/`.

use super::boundary::Boundaries;
use super::eos::IdealGas;
use super::grid::{GHOST, Grid};
use super::law::{ConservationLaw, Euler, Primitive};
pub use super::numerics::{Numerics, ReconstructionKind, RiemannKind, Scales};
use super::porosity::Porosity;
use super::rk::SSP_RK3;
use super::sources::Sources;
use super::state::{Fields, PrimitiveFields};
use super::sweep::{Ctx, Sweeper, Update, physical};

/// Fewest cells along an open axis (transmissive, reflective, inflow): the WENO5 stencil
/// spans five cells.
pub const MIN_CELLS: usize = 5;

/// Fewest cells along a periodic axis: the ghost fill copies interior cell n − g into lower
/// ghost layer g and cell g − 1 into upper layer g, g = 1..=[`GHOST`], so n ≥ GHOST. A face's WENO5
/// stencil reads at most GHOST cells on each side, and on a periodic axis those are the true
/// periodic neighbours, so three cells give the same fluxes as any wider periodic span
/// carrying the same data (docs/physics.md §3.1).
pub const MIN_CELLS_PERIODIC: usize = GHOST;

/// Fewest cells an axis needs: [`MIN_CELLS_PERIODIC`] if it is periodic, else [`MIN_CELLS`].
pub const fn min_cells(periodic: bool) -> usize {
    if periodic {
        MIN_CELLS_PERIODIC
    } else {
        MIN_CELLS
    }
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

/// The compressible volume-averaged gas on a `D`-dimensional grid (docs/physics.md §3.1).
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
    /// Σ_k w_k P^(k) of the last step (allocated with the sources, empty without).
    mean_pressure: Vec<f64>,
    t: f64,
    steps: u64,
}

/// Redos of a stage with first-order faces around troubled cells before a step gives up.
pub const MAX_RETRIES: usize = 4;

/// Mass, momentum and energy leaving through the domain's faces per unit time (kg/s, N, W;
/// per unit span in 1D/2D) in one right-hand-side evaluation, or integrated over time.
///
/// The momentum is the face flux ε(ρu u_n + P n): with the pressure, so at a reflective
/// wall it is the force the gas exerts on the wall (the wall's impulse on the gas, negated).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Outflow {
    /// Net mass flux out of the box.
    pub mass: f64,
    /// Net momentum flux out of the box per axis (x, y, z; unused axes 0).
    pub momentum: [f64; 3],
    /// Net energy flux out of the box.
    pub energy: f64,
}

impl<const D: usize> Solver<D> {
    /// A solver with the gas in state `initial(x)` at every cell centre x; an error if that
    /// state is not physical somewhere.
    ///
    /// Every axis should have at least [`min_cells`] cells (the case layer checks this); one
    /// with fewer than [`GHOST`], which the ghost fill would read past, panics here.
    pub fn new(
        grid: Grid<D>,
        gas: IdealGas,
        numerics: Numerics,
        boundaries: Boundaries<D>,
        porosity: Porosity<D>,
        scales: Scales,
        initial: impl Fn([f64; D]) -> Primitive<D>,
    ) -> Result<Self, NonPhysical> {
        for (k, &n) in grid.cells.iter().enumerate() {
            assert!(
                n >= GHOST,
                "axis {k} has {n} cells; the ghost fill copies up to {GHOST} of them"
            );
        }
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
        let regulariser = scales.regulariser();
        let sweeper = Sweeper::new(&grid, &numerics);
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
            sweeper,
            outflow: Outflow::default(),
            mean_pressure: Vec::new(),
            t: 0.0,
            steps: 0,
        };
        solver.refresh_primitives()?;
        Ok(solver)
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
    /// mass stays exactly conserved; primitives are recomputed (docs/physics.md §3.1).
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

    /// [`Solver::set_porosity`] after adding `density` (J/m³, interior of a stored-cell
    /// array) to the cells' energy ερE, keeping their mass and momentum: energy the coupling
    /// hands over between steps, with one primitive recovery for both.
    pub fn set_porosity_adding_energy(
        &mut self,
        eps: Vec<f64>,
        density: &[f64],
    ) -> Result<(), NonPhysical> {
        for c in self.grid.interior_indices() {
            self.state.energy[c] += density[c];
        }
        self.set_porosity(eps)
    }

    /// The interphase sources, created (zero) on first use; they act in every later stage.
    pub fn sources_mut(&mut self) -> &mut Sources<D> {
        let len = self.grid.padded_len();
        if self.mean_pressure.len() != len {
            self.mean_pressure = vec![0.0; len];
        }
        self.sources.get_or_insert_with(|| Sources::zeros(len))
    }

    /// Recomputes primitives and ghosts from the conserved state.
    fn refresh_primitives(&mut self) -> Result<(), NonPhysical> {
        let bad = self.sweeper.primitives(
            &self.grid,
            &self.law,
            &self.porosity,
            &self.state,
            &mut self.prim,
        );
        self.boundaries.fill_primitive(&self.grid, &mut self.prim);
        match bad {
            Some(c) => Err(self.non_physical(c, &self.state)),
            None => Ok(()),
        }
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
        let max_rate = self
            .sweeper
            .max_wave_rate(&self.grid, &self.law.gas, &self.prim);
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
        let with_sources = self.sources.is_some();
        if with_sources {
            self.mean_pressure.fill(0.0);
        }
        for (k, stage) in SSP_RK3.iter().enumerate() {
            let update = Update::Stage { stage: *stage, dt };
            if with_sources {
                // the pressures this stage's nozzling uses (its source's, ghosts filled)
                for (m, p) in self.mean_pressure.iter_mut().zip(&self.prim.p) {
                    *m += stage.flux_weight * p;
                }
            }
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
                let bad = self.sweeper.primitives(
                    &self.grid,
                    &self.law,
                    &self.porosity,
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
                self.sweeper
                    .primitives(&self.grid, &self.law, &self.porosity, src, &mut self.prim);
                self.boundaries.fill_primitive(&self.grid, &mut self.prim);
            }
            if retries > 0 {
                self.troubled.iter_mut().for_each(|t| *t = 0);
            }
            self.boundaries.fill_primitive(&self.grid, &mut self.prim);
        }
        std::mem::swap(&mut self.state, &mut self.stage);
        for (stage, o) in SSP_RK3.iter().zip(&stage_outflow) {
            let w = dt * stage.flux_weight;
            self.outflow.mass += w * o.mass;
            for (total, m) in self.outflow.momentum.iter_mut().zip(&o.momentum) {
                *total += w * m;
            }
            self.outflow.energy += w * o.energy;
        }
        self.t += dt;
        self.steps += 1;
        Ok(())
    }

    /// The pressure of every stored cell averaged over the last step's stages with the
    /// flux weights, Σ_k w_k P^(k) (Pa, ghosts included; Σ_k w_k = 1): the nozzling P∇ε of
    /// the step added exactly Δt · (this) ∇ε. Empty without sources.
    pub fn mean_pressure(&self) -> &[f64] {
        &self.mean_pressure
    }

    /// Mass (kg), momentum (N s) and energy (J) that have left through the boundaries since
    /// the start (per unit span in 1D/2D): for mass and energy, the totals now plus this
    /// equal the initial totals to round-off; momentum also changes by the nozzling P∇ε
    /// and the sources.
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
