//! The CMP-PIC stepper (docs/physics.md §3.3): one gas step = deposit, DEM sub-cycles against the
//! gas at tⁿ, then SSP-RK3 of the gas with the accumulated exchange as a constant source.
//!
//! Within a gas step each parcel's cloud-in-cell stencil, interpolated gas state, drag
//! rate D_i and pressure-gradient acceleration are frozen at tⁿ (the gas is frozen and a
//! parcel moves a few µm of a mm-sized cell); the slip in the drag acceleration
//! D_i (ū_f,i − u_i) follows the parcel's velocity at every DEM kick. Each kick's impulse
//! J_i = m_i τ D_i (ū_f,i − u_i) and work J_i·(u_before + u_after)/2 are summed per
//! parcel and deposited to the gas with the same stencil. With `conservative` (the default)
//! each parcel's drag is scaled by σ_i = Σ_c w_ic s_c, s_c what the gas gives up per unit of
//! deposited impulse, and the pressure force is the face form of [`super::pressure`]: then
//! what the parcels gain is, cell by cell, what the gas loses, in any geometry and with the
//! Eq. 21 map, and the momentum budget of [`CoupledSimulation::momentum_budget`] closes to
//! round-off.

// Vector components are written `for k in 0..D` across several arrays at once, the way
// the equations read (as in `parcels`).
#![allow(clippy::needless_range_loop)]

use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_with::{As, Same};

use crate::gas::state::SolverState;
use crate::gas::{Grid, NonPhysical, Solver, Sources};
use crate::parcels::forcing::AddedMass;
use crate::parcels::store::contact_measure;
use crate::parcels::{ContactLaw, Forcing, GasForcing, Instability, Simulation};
use crate::theory;

use super::added_mass::AddedMassKind;
use super::cic::{Stencil, cell_above, for_each_interior, smooth};
use super::drag::{DragInput, DragKind, DragLaw, momentum_coefficient};
use super::gradient::central_gradient;
use super::pressure::face_force;

/// How the deposited solid fraction becomes the gas's porosity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PorosityMap {
    /// ε = 1 − φ.
    Identity,
    /// Eq. 21 with its knee ε_k (docs/physics.md §1): 2D area porosity → 3D-equivalent porosity.
    Eq21 {
        /// ε_k.
        knee: f64,
    },
}

impl PorosityMap {
    /// ε from a deposited solid fraction φ (clamped to [0, 1] first).
    pub fn porosity(self, solid_fraction: f64) -> f64 {
        let e = (1.0 - solid_fraction).clamp(0.0, 1.0);
        match self {
            Self::Identity => e,
            Self::Eq21 { knee } => theory::porosity_3d_from_2d(e, knee),
        }
    }
}

/// The gas's energy source from the porosity field (`coupling.energy_nozzling`, spelt
/// `"paper"`, `"pdv"`, `"flux"`; docs/physics.md, "Energy budget").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EnergyNozzling {
    /// The paper's Eq 3: P ū_p·∇ε.
    Paper,
    /// −P (ε^{n+1} − εⁿ)/Δt: the solid's volume work where ε is the parcels' own fraction
    /// (the identity map).
    Pdv,
    /// −P ∇·((1 − ε) ū_p), the divergence of the (mapped) solid flux, taken as the parcels'
    /// pressure work handed back to the gas less a face-flux divergence: conserves energy to
    /// round-off with any porosity map.
    Flux,
}

/// The coupling choices of a run (`[coupling]`, docs/physics.md §3.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CouplingOptions {
    /// The drag law.
    pub drag_law: DragKind,
    /// The added-mass coefficient ([`super::added_mass`]; not on a frozen bed).
    pub added_mass: AddedMassKind,
    /// Per-cell exact relaxation of the slip over the gas step (`coupling.drag = "implicit"`).
    pub implicit_drag: bool,
    /// Drag at all (`coupling.drag = "off"` turns it off).
    pub drag: bool,
    /// Parcels held fixed: no DEM sub-cycles; the gas still feels their drag.
    pub frozen_bed: bool,
    /// The energy source of the porosity field.
    pub nozzling: EnergyNozzling,
    /// How the deposited solid fraction becomes the gas's porosity.
    pub map: PorosityMap,
    /// 1-2-1 smoothing passes of the deposited solid fraction.
    pub smoothing: usize,
    /// The −∇P/ρ_p force on the parcels.
    pub pressure_gradient: bool,
    /// Floor of ε.
    pub min_porosity: f64,
    /// In 2D, scale the gas's share of the exchange by the 3D-equivalent solid fraction
    /// (docs/physics.md §3.3); off in 3D where the two forms coincide.
    pub normalise: bool,
    /// Gas viscosity μ (Pa s).
    pub viscosity: f64,
    /// Particle material density ρ_p (kg/m³).
    pub particle_density: f64,
    /// Largest DEM step (s): a gas step is split into ⌈Δt_gas / this⌉ equal sub-steps.
    pub dem_dt: f64,
    /// The conservative exchange of docs/physics.md §3.3 (`coupling.conservative`): drag
    /// scaled per parcel by σ_i, the face form of the pressure force (at Pⁿ in the
    /// sub-cycles, brought to the gas's stage-mean pressure after the gas step); off, the
    /// earlier scheme (drag unscaled, −∇P/ρ_p by central differences).
    pub conservative: bool,
}

/// Cumulative energy transfers since t = 0 (J; per unit depth × the equivalent depth in 2D).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyTransfers {
    /// Work of the drag on the parcels.
    pub drag_work: f64,
    /// Work of the pressure force on the parcels.
    pub pressure_work: f64,
    /// Energy the nozzling term added to the gas: the paper's form with the gas's stage-mean
    /// pressure, pdv at Pⁿ (its constant source), flux what it handed back; exact each way.
    pub nozzling: f64,
    /// Drag work the gas gave up (its exchange source; equals `drag_work` when conservative).
    pub drag_work_from_gas: f64,
}

/// Cumulative momentum transfers since t = 0 and the momenta at t = 0 (N s per axis; 2D gas
/// terms per unit depth × the equivalent depth).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MomentumAccount<const D: usize> {
    /// Gas momentum at t = 0.
    #[serde(with = "As::<[Same; D]>")]
    pub gas_start: [f64; D],
    /// Parcel momentum at t = 0.
    #[serde(with = "As::<[Same; D]>")]
    pub parcels_start: [f64; D],
    /// Drag (and added-mass) impulse the parcels received.
    #[serde(with = "As::<[Same; D]>")]
    pub drag_on_parcels: [f64; D],
    /// Drag (and added-mass) impulse the gas gave up (its exchange source).
    #[serde(with = "As::<[Same; D]>")]
    pub drag_from_gas: [f64; D],
    /// Pressure impulse on the parcels.
    #[serde(with = "As::<[Same; D]>")]
    pub pressure_on_parcels: [f64; D],
    /// Impulse of the nozzling P∇ε on the gas, Δt P̄∇ε with its stage-mean pressure (exact).
    #[serde(with = "As::<[Same; D]>")]
    pub nozzling_to_gas: [f64; D],
    /// Pressure impulse on the solid through the ends of the box: ∓A (1 − ε_f) P at the end
    /// faces ([`face_force`]).
    #[serde(with = "As::<[Same; D]>")]
    pub solid_through_ends: [f64; D],
    /// Impulse of the parcels' walls on the parcels (for a frozen bed: of what holds it).
    #[serde(with = "As::<[Same; D]>")]
    pub walls: [f64; D],
}

impl<const D: usize> Default for MomentumAccount<D> {
    fn default() -> Self {
        Self {
            gas_start: [0.0; D],
            parcels_start: [0.0; D],
            drag_on_parcels: [0.0; D],
            drag_from_gas: [0.0; D],
            pressure_on_parcels: [0.0; D],
            nozzling_to_gas: [0.0; D],
            solid_through_ends: [0.0; D],
            walls: [0.0; D],
        }
    }
}

/// The momentum budget of a run since t = 0 (N s per axis, the parcels' units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MomentumBudget<const D: usize> {
    /// Change of the gas's momentum.
    pub gas_change: [f64; D],
    /// Change of the parcels' momentum.
    pub parcel_change: [f64; D],
    /// Momentum the gas carried out through the boundary faces (flux with its pressure; at a
    /// reflective wall, the force on the wall).
    pub gas_outflow: [f64; D],
    /// See [`MomentumAccount::solid_through_ends`].
    pub solid_through_ends: [f64; D],
    /// See [`MomentumAccount::walls`].
    pub walls: [f64; D],
    /// gas change + parcel change + gas outflow − solid through ends − walls: zero to
    /// round-off when the exchange is conservative.
    pub residual: [f64; D],
    /// |residual| / (|gas outflow| + |solid through ends| + |walls|), per axis (0 when nothing
    /// crossed).
    pub rel_error: [f64; D],
}

/// Wall-clock seconds spent in each part of the coupled step since the start.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Gas: CFL and SSP-RK3.
    pub gas: f64,
    /// DEM sub-cycles (contacts, Verlet, the drag kicks).
    pub parcels: f64,
    /// Deposition, interpolation, drag rates, exchange sources.
    pub coupling: f64,
}

/// Which pressure [`CoupledSimulation::pressure_fields`] takes the face form of.
#[derive(Clone, Copy)]
enum Pressure {
    /// Pⁿ, the gas's at the start of the step.
    Start,
    /// P̄ − Pⁿ, the step's stage mean less Pⁿ (in `pressure_start`).
    Change,
}

/// Reorders `stencils` (in the order of `ids`) to the order `new_ids`, and records it.
fn follow_order(stencils: &mut Vec<Stencil>, ids: &mut [u32], new_ids: &[u32]) {
    let mut slot = vec![0u32; ids.len()];
    for (i, &id) in ids.iter().enumerate() {
        slot[id as usize] = i as u32;
    }
    *stencils = new_ids
        .iter()
        .map(|id| stencils[slot[*id as usize] as usize])
        .collect();
    ids.copy_from_slice(new_ids);
}

/// Gas and parcels coupled four-way.
pub struct CoupledSimulation<const D: usize> {
    /// The gas solver (its porosity and sources set by the coupling).
    pub gas: Solver<D>,
    /// The DEM simulation of the parcels.
    pub dem: Simulation<D>,
    options: CouplingOptions,
    periodic: [bool; D],
    /// Deposited solid fraction φ_c in the run's geometry (stored cells).
    solid: Vec<f64>,
    /// Σ_i w_ic m_i (kg).
    parcel_mass: Vec<f64>,
    /// Σ_i w_ic m_i u_i (kg m/s).
    parcel_momentum: [Vec<f64>; D],
    /// Gas depth the parcels' mass stands for in 2D (m); 1 in 3D (docs/physics.md §3.3 normalisation).
    depth: f64,
    /// What each parcel carries through the gas step, in the parcels' storage order (the
    /// DEM permutes it with them at every neighbour rebuild).
    frozen: Vec<GasForcing<D>>,
    /// Each parcel's cloud-in-cell stencil at tⁿ, in the order of `frozen_ids`: the storage
    /// order of tⁿ until the sub-cycles end, then brought into the new one.
    stencils: Vec<Stencil>,
    /// Parcel ids in the order of `stencils`.
    frozen_ids: Vec<u32>,
    /// −∇P at cell centres (earlier scheme), or the parcels' pressure acceleration per cell
    /// (conservative: the face form over the smoothed mass, smoothed back).
    gradient: [Vec<f64>; D],
    /// s_c: what the gas gives up per unit of impulse deposited in cell c (conservative).
    drag_scale: Vec<f64>,
    /// The parcel mass smoothed as the solid fraction is (conservative pressure force).
    smoothed_mass: Vec<f64>,
    /// Force on the solid through the ends at tⁿ (N; [`face_force`]).
    ends_force: [f64; D],
    /// Pⁿ (stored cells, ghosts included); after the gas step P̄ − Pⁿ.
    pressure_start: Vec<f64>,
    /// Σ_i w_ic W_i of the parcels' pressure work W_i (J), for the `"flux"` nozzling.
    work_deposit: Vec<f64>,
    scratch: Vec<f64>,
    transfers: EnergyTransfers,
    momentum: MomentumAccount<D>,
    timing: Timing,
}

/// What a checkpoint keeps of the coupling itself, besides the gas and the parcels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CouplingState<const D: usize> {
    /// See [`CoupledSimulation::depth`] (fixed at t = 0 from the initial porosity).
    pub depth: f64,
    /// See [`CoupledSimulation::transfers`].
    pub transfers: EnergyTransfers,
    /// See [`CoupledSimulation::momentum_account`].
    pub momentum: MomentumAccount<D>,
    /// See [`CoupledSimulation::timing`].
    pub timing: Timing,
}

/// The state of a coupled run at a gas-step boundary, as a checkpoint keeps it: each
/// part's own ([`CoupledSimulation::save`], [`CoupledSimulation::from_checkpoint`]).
/// What is not in it is recomputed deterministically on restore: the deposit (and so the
/// gas's porosity) from the parcels, the DEM's cell grid and pair damping, and the frozen
/// per-parcel state (refrozen at the start of every gas step anyway).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CoupledState<const D: usize> {
    /// The gas solver's.
    pub gas: SolverState<D>,
    /// The DEM's (see [`Simulation`] for what it leaves out).
    pub dem: Simulation<D>,
    /// The coupling's own.
    pub coupling: CouplingState<D>,
}

/// Why a coupled run could not continue from a [`CoupledState`].
#[derive(Debug, Clone)]
pub enum RestoreError {
    /// The saved state does not fit together (or not the grid): what is wrong.
    Invalid(String),
    /// The restored gas is not physical under the parcels' porosity.
    Step(StepError),
}

/// A coupled step failed: the gas went non-physical or the DEM unstable.
#[derive(Debug, Clone)]
pub enum StepError {
    /// The gas went non-physical.
    Gas(NonPhysical),
    /// The DEM went unstable.
    Parcels(Instability),
}

impl<const D: usize> CoupledSimulation<D> {
    /// The two solvers side by side, nothing deposited yet.
    fn unfilled(
        gas: Solver<D>,
        dem: Simulation<D>,
        options: CouplingOptions,
        periodic: [bool; D],
    ) -> Self {
        let len = gas.grid().padded_len();
        let n = dem.parcels.len();
        let frozen_ids = dem.parcels.id.clone();
        Self {
            gas,
            dem,
            options,
            periodic,
            solid: vec![0.0; len],
            parcel_mass: vec![0.0; len],
            parcel_momentum: std::array::from_fn(|_| vec![0.0; len]),
            depth: 1.0,
            frozen: vec![GasForcing::default(); n],
            stencils: vec![Stencil::default(); n],
            frozen_ids,
            gradient: std::array::from_fn(|_| vec![0.0; len]),
            drag_scale: vec![0.0; len],
            smoothed_mass: vec![0.0; len],
            ends_force: [0.0; D],
            pressure_start: vec![0.0; len],
            work_deposit: Vec::new(),
            scratch: Vec::new(),
            transfers: EnergyTransfers::default(),
            momentum: MomentumAccount::default(),
            timing: Timing::default(),
        }
    }

    /// Couples a gas solver and a DEM simulation; deposits the parcels and gives the gas
    /// their porosity, keeping its primitive state (ρ, u, P).
    pub fn new(
        gas: Solver<D>,
        dem: Simulation<D>,
        options: CouplingOptions,
        periodic: [bool; D],
    ) -> Result<Self, StepError> {
        let mut sim = Self::unfilled(gas, dem, options, periodic);
        let eps = sim.deposit();
        sim.gas.set_initial_porosity(eps).map_err(StepError::Gas)?;
        if D == 2 && options.normalise {
            let solid_volume: f64 = sim
                .gas
                .grid()
                .interior_indices()
                .map(|c| 1.0 - sim.gas.porosity().eps[c])
                .sum::<f64>()
                * sim.gas.grid().cell_volume();
            let mass: f64 = sim.dem.parcels.mass.iter().sum();
            if solid_volume > 0.0 {
                sim.depth = mass / (options.particle_density * solid_volume);
            }
        }
        sim.momentum.gas_start = sim.gas_momentum();
        sim.momentum.parcels_start = sim.dem.parcels.momentum();
        Ok(sim)
    }

    /// The coupling options.
    pub fn options(&self) -> &CouplingOptions {
        &self.options
    }

    /// Time (s).
    pub fn time(&self) -> f64 {
        self.gas.time()
    }

    /// Gas depth (m) that converts 2D per-unit-depth gas totals into the parcels' units.
    pub fn depth(&self) -> f64 {
        self.depth
    }

    /// Deposited solid fraction per stored cell, in the run's geometry.
    pub fn solid_fraction(&self) -> &[f64] {
        &self.solid
    }

    /// Σ_i w_ic m_i per stored cell at the current positions (kg).
    pub fn parcel_mass(&self) -> &[f64] {
        &self.parcel_mass
    }

    /// Σ_i w_ic m_i u_i per axis and stored cell at the current positions (kg m/s).
    pub fn parcel_momentum(&self) -> &[Vec<f64>; D] {
        &self.parcel_momentum
    }

    /// Where the wall-clock time went.
    pub fn timing(&self) -> Timing {
        self.timing
    }

    /// Cumulative energy transfers.
    pub fn transfers(&self) -> EnergyTransfers {
        self.transfers
    }

    /// Cumulative momentum transfers and the momenta at t = 0.
    pub fn momentum_account(&self) -> MomentumAccount<D> {
        self.momentum
    }

    /// Where the momentum went since t = 0: gas, parcels, what crossed the boundaries.
    pub fn momentum_budget(&self) -> MomentumBudget<D> {
        let a = &self.momentum;
        let gas = self.gas_momentum();
        let parcels = self.dem.parcels.momentum();
        let outflow = self.gas.boundary_outflow().momentum;
        let mut b = MomentumBudget {
            gas_change: [0.0; D],
            parcel_change: [0.0; D],
            gas_outflow: std::array::from_fn(|k| outflow[k] * self.depth),
            solid_through_ends: a.solid_through_ends,
            walls: a.walls,
            residual: [0.0; D],
            rel_error: [0.0; D],
        };
        for k in 0..D {
            b.gas_change[k] = gas[k] - a.gas_start[k];
            b.parcel_change[k] = parcels[k] - a.parcels_start[k];
            b.residual[k] = b.gas_change[k] + b.parcel_change[k] + b.gas_outflow[k]
                - b.solid_through_ends[k]
                - b.walls[k];
            let crossed = b.gas_outflow[k].abs() + b.solid_through_ends[k].abs() + b.walls[k].abs();
            b.rel_error[k] = if crossed > 0.0 {
                b.residual[k].abs() / crossed
            } else {
                0.0
            };
        }
        b
    }

    /// Total x-momentum of the gas, in the parcels' units (kg m/s).
    pub fn gas_momentum(&self) -> [f64; D] {
        self.gas.totals().momentum.map(|m| m * self.depth)
    }

    /// Deposits the parcels at their current positions: fills `solid`, `parcel_mass`,
    /// `parcel_momentum` and each parcel's stencil; returns the porosity the gas sees.
    fn deposit(&mut self) -> Vec<f64> {
        let grid = self.gas.grid();
        let volume = grid.cell_volume();
        for f in [&mut self.solid, &mut self.parcel_mass]
            .into_iter()
            .chain(self.parcel_momentum.iter_mut())
        {
            f.iter_mut().for_each(|v| *v = 0.0);
        }
        let p = &self.dem.parcels;
        self.frozen_ids.clone_from(&p.id);
        // the stencils in parallel, the sums in parcel order (the same bits on any thread count)
        let periodic = self.periodic;
        p.position
            .par_iter()
            .map(|&x| Stencil::new(grid, periodic, x))
            .collect_into_vec(&mut self.stencils);
        for (i, stencil) in self.stencils.iter().enumerate() {
            stencil.deposit(
                &mut self.solid,
                contact_measure::<D>(p.diameter[i]) / volume,
            );
            stencil.deposit(&mut self.parcel_mass, p.mass[i]);
            for k in 0..D {
                stencil.deposit(&mut self.parcel_momentum[k], p.mass[i] * p.velocity[i][k]);
            }
        }
        self.porosity_from_solid()
    }

    /// The porosity of the parcels at their current positions, leaving the stencils, mass
    /// and momentum of the last deposit as they are (the `"pdv"` nozzling needs ε^{n+1}
    /// before the step's end).
    fn porosity_ahead(&mut self) -> Vec<f64> {
        let grid = self.gas.grid();
        let volume = grid.cell_volume();
        self.solid.iter_mut().for_each(|v| *v = 0.0);
        let p = &self.dem.parcels;
        for i in 0..p.len() {
            Stencil::new(grid, self.periodic, p.position[i]).deposit(
                &mut self.solid,
                contact_measure::<D>(p.diameter[i]) / volume,
            );
        }
        self.porosity_from_solid()
    }

    /// Smooths the deposited solid fraction and maps it to the gas's porosity.
    fn porosity_from_solid(&mut self) -> Vec<f64> {
        let grid = self.gas.grid();
        for _ in 0..self.options.smoothing {
            smooth(grid, self.periodic, &mut self.solid, &mut self.scratch);
        }
        let mut eps = vec![1.0; grid.padded_len()];
        for c in grid.interior_indices() {
            eps[c] = self
                .options
                .map
                .porosity(self.solid[c])
                .max(self.options.min_porosity);
        }
        eps
    }

    /// The per-cell fields the parcels interpolate at tⁿ: −∇P by central differences (the
    /// earlier scheme) or, when conservative, the face-form pressure acceleration and the
    /// drag scale s_c; keeps Pⁿ and the force on the solid through the ends.
    fn cell_fields(&mut self) {
        self.pressure_start.clone_from(&self.gas.primitives().p);
        let ends = self.pressure_fields(Pressure::Start);
        let o = &self.options;
        self.ends_force = if o.pressure_gradient { ends } else { [0.0; D] };
        let grid = self.gas.grid();
        if !o.conservative {
            if o.pressure_gradient {
                let p = &self.gas.primitives().p;
                central_gradient(grid, self.periodic, p, &mut self.gradient);
            }
            return;
        }
        // s_c: (1 − ε_c) ρ_p V_c D / M_c with the 2D normalisation (exchange_densities), else 1
        let normalise = D == 2 && o.normalise;
        let per_mass = o.particle_density * grid.cell_volume() * self.depth;
        let eps = &self.gas.porosity().eps;
        for c in grid.interior_indices() {
            let m = self.parcel_mass[c];
            self.drag_scale[c] = match (normalise, m > 0.0) {
                (false, _) => 1.0,
                (true, true) => (1.0 - eps[c]) * per_mass / m,
                (true, false) => 0.0,
            };
        }
    }

    /// The face form ([`face_force`]) of Pⁿ or of the step's change P̄ − Pⁿ with the gas's
    /// porosity and the parcel mass smoothed as the solid fraction is (M' = S M) into
    /// `gradient`, turned, when conservative, into the acceleration the parcels interpolate:
    /// S[F_c / M'_c] (each 1-2-1 pass is symmetric and the axes commute, so S is its own
    /// transpose and Σ_i m_i a_i = Σ_c F_c). Returns the force on the solid through the ends.
    fn pressure_fields(&mut self, which: Pressure) -> [f64; D] {
        let grid = self.gas.grid();
        let o = &self.options;
        self.smoothed_mass.clone_from(&self.parcel_mass);
        for _ in 0..o.smoothing {
            smooth(
                grid,
                self.periodic,
                &mut self.smoothed_mass,
                &mut self.scratch,
            );
        }
        let p = match which {
            Pressure::Start => &self.gas.primitives().p,
            Pressure::Change => &self.pressure_start,
        };
        let eps = &self.gas.porosity().eps;
        let (mass, force) = (&self.smoothed_mass, &mut self.gradient);
        let ends = face_force(grid, self.periodic, p, eps, mass, self.depth, force);
        if o.conservative {
            for g in force.iter_mut() {
                for c in grid.interior_indices() {
                    g[c] = if mass[c] > 0.0 { g[c] / mass[c] } else { 0.0 };
                }
                for _ in 0..o.smoothing {
                    smooth(grid, self.periodic, g, &mut self.scratch);
                }
            }
        }
        ends
    }

    /// Freezes each parcel's gas state, drag rate, drag scale σ_i and pressure acceleration
    /// at tⁿ and returns the drag time-step limit 0.5 min_c ε_c ρ_f,c / β_c (∞ without parcels).
    fn freeze(&mut self) -> f64 {
        self.cell_fields();
        let grid = self.gas.grid();
        let prim = self.gas.primitives();
        let gas_law = self.gas.gas();
        let eps = &self.gas.porosity().eps;
        let p = &self.dem.parcels;
        let o = &self.options;
        let (stencils, gradient, drag_scale) = (&self.stencils, &self.gradient, &self.drag_scale);
        // each parcel's forcing in parallel (independent), then Σ_i w m D per cell, for β_c,
        // in parcel order
        let freeze_one = |i: usize| {
            let s = &stencils[i];
            let mut f = GasForcing::default();
            let mut slip2 = 0.0;
            for k in 0..D {
                f.gas_velocity[k] = s.interpolate(&prim.u[k]);
                let slip = f.gas_velocity[k] - p.velocity[i][k];
                slip2 += slip * slip;
                f.pressure_acceleration[k] = match (o.pressure_gradient, o.conservative) {
                    (false, _) => 0.0,
                    (true, true) => s.interpolate(&gradient[k]),
                    (true, false) => -s.interpolate(&gradient[k]) / o.particle_density,
                };
            }
            let porosity = s.interpolate(eps);
            let density = s.interpolate(&prim.rho);
            if o.conservative {
                f.scale = s.interpolate(drag_scale);
            }
            if !o.frozen_bed {
                f.added_mass = AddedMass::new(
                    o.added_mass.coefficient(1.0 - porosity),
                    density / o.particle_density,
                    f.scale,
                );
            }
            f.drag_rate = if o.drag {
                o.drag_law.rate(&DragInput {
                    porosity,
                    gas_density: density,
                    slip_speed: slip2.sqrt(),
                    viscosity: o.viscosity,
                    particle_diameter: p.particle_diameter[i],
                    particle_density: o.particle_density,
                    sound_speed: gas_law.sound_speed(density, s.interpolate(&prim.p)),
                })
            } else {
                0.0
            };
            f
        };
        (0..p.len())
            .into_par_iter()
            .map(freeze_one)
            .collect_into_vec(&mut self.frozen);
        let rate_sum = &mut self.scratch;
        rate_sum.clear();
        rate_sum.resize(grid.padded_len(), 0.0);
        for ((s, f), m) in self.stencils.iter().zip(&self.frozen).zip(&p.mass) {
            s.deposit(rate_sum, m * f.drag_rate);
        }
        self.drag_limit()
    }

    /// 0.5 min_c ε_c ρ_f,c / β_c with β_c = (1 − ε_c) ρ_p D̄_c from the Σ w m D in `scratch`.
    fn drag_limit(&self) -> f64 {
        let grid = self.gas.grid();
        let rho = &self.gas.primitives().rho;
        let eps = &self.gas.porosity().eps;
        let mut limit = f64::INFINITY;
        for c in grid.interior_indices() {
            if self.parcel_mass[c] > 0.0 {
                let mean_rate = self.scratch[c] / self.parcel_mass[c];
                let beta = momentum_coefficient(mean_rate, eps[c], self.options.particle_density);
                if beta > 0.0 {
                    limit = limit.min(0.5 * eps[c] * rho[c] / beta);
                }
            }
        }
        limit
    }

    /// Implicit drag: scales each parcel's D by its cells' relaxation factor
    /// (1 − e^{−λΔt})/(λΔt), λ = β/(ερ_f) + D̄, the exact decay of the cell's slip with frozen D.
    fn relax(&mut self, dt: f64) {
        let grid = self.gas.grid();
        let prim = self.gas.primitives();
        let eps = &self.gas.porosity().eps;
        let rate_sum = &mut self.scratch;
        let factor = rate_sum; // reuse in place: Σ w m D → factor
        for c in grid.interior_indices() {
            factor[c] = if self.parcel_mass[c] > 0.0 {
                let mean_rate = factor[c] / self.parcel_mass[c];
                let beta = momentum_coefficient(mean_rate, eps[c], self.options.particle_density);
                // a frozen bed does not take up the slip itself
                let parcel_rate = if self.options.frozen_bed {
                    0.0
                } else {
                    mean_rate
                };
                let lambda = (beta / (eps[c] * prim.rho[c]) + parcel_rate) * dt;
                if lambda > 1e-12 {
                    -(-lambda).exp_m1() / lambda
                } else {
                    1.0
                }
            } else {
                1.0
            };
        }
        for (f, s) in self.frozen.iter_mut().zip(&self.stencils) {
            f.drag_rate *= s.interpolate(factor);
        }
    }

    /// The largest gas step: CFL, and the drag limit unless the drag is implicit.
    /// Call [`CoupledSimulation::step`] with at most this.
    pub fn stable_dt(&mut self) -> f64 {
        let start = Instant::now();
        let limit = self.freeze();
        let frozen = Instant::now();
        let cfl = self.gas.stable_dt();
        self.timing.coupling += (frozen - start).as_secs_f64();
        self.timing.gas += frozen.elapsed().as_secs_f64();
        if self.options.implicit_drag {
            cfl
        } else {
            cfl.min(limit)
        }
    }

    /// One coupled step of length `dt` (≤ [`CoupledSimulation::stable_dt`], which must have
    /// been called since the last step: it freezes the parcels' gas state).
    pub fn step(&mut self, dt: f64) -> Result<(), StepError> {
        let start = Instant::now();
        if self.options.implicit_drag {
            self.relax(dt);
        }
        let dem_start = Instant::now();
        self.advance_parcels(dt)?;
        let exchange_start = Instant::now();
        self.timing.coupling += (dem_start - start).as_secs_f64();
        self.timing.parcels += (exchange_start - dem_start).as_secs_f64();
        self.fill_exchange(dt);
        let gas_start = Instant::now();
        self.gas.step(dt).map_err(StepError::Gas)?;
        let deposit_start = Instant::now();
        self.count_nozzling(dt);
        let hand_back = self.kick_pressure_change(dt);
        // (1) of the next step: deposit at t^{n+1}
        let eps = self.deposit();
        let result = if hand_back {
            self.gas.set_porosity_adding_energy(eps, &self.work_deposit)
        } else {
            self.gas.set_porosity(eps)
        }
        .map_err(StepError::Gas);
        self.timing.gas += (deposit_start - gas_start).as_secs_f64();
        self.timing.coupling +=
            (gas_start - exchange_start).as_secs_f64() + deposit_start.elapsed().as_secs_f64();
        result
    }

    /// (2) DEM sub-cycles against the gas at tⁿ (a frozen bed only takes the drag impulse).
    fn advance_parcels(&mut self, dt: f64) -> Result<(), StepError> {
        if self.options.frozen_bed {
            // what holds the bed takes the drag and the pressure force
            let p = &self.dem.parcels;
            for i in 0..p.len() {
                let f = &mut self.frozen[i];
                for k in 0..D {
                    f.impulse[k] = p.mass[i] * dt * f.drag_rate * f.gas_velocity[k];
                    f.pressure_impulse[k] = p.mass[i] * dt * f.pressure_acceleration[k];
                    f.contact_impulse[k] = -(f.scale * f.impulse[k] + f.pressure_impulse[k]);
                }
            }
            return Ok(());
        }
        let substeps = (dt / self.options.dem_dt).ceil().max(1.0) as u64;
        let h = dt / substeps as f64;
        self.dem.dt = h;
        self.dem.refresh_forces();
        // the forcing follows the parcels through the neighbour rebuilds; the stencils of tⁿ
        // are brought into their new order once, after the sub-cycles
        let mut forcing = Forcing::Gas(std::mem::take(&mut self.frozen));
        let result = self.dem.advance(substeps, &mut forcing);
        if let Forcing::Gas(each) = forcing {
            self.frozen = each;
        }
        if self.dem.parcels.id != self.frozen_ids {
            follow_order(
                &mut self.stencils,
                &mut self.frozen_ids,
                &self.dem.parcels.id,
            );
        }
        result.map_err(StepError::Parcels)
    }

    /// (3) The exchange as a constant source of the gas step, deposited with the stencils
    /// of tⁿ where the drag was evaluated, into the gas's own source arrays (taken out for
    /// the filling, so nothing is allocated per step); the P dε/dt nozzling with ε^{n+1}.
    fn fill_exchange(&mut self, dt: f64) {
        let grid = self.gas.grid().clone();
        let volume = grid.cell_volume();
        let mut sources = std::mem::replace(self.gas.sources_mut(), Sources::zeros(0));
        for field in sources
            .momentum
            .iter_mut()
            .chain(sources.particle_velocity.iter_mut())
            .chain(std::iter::once(&mut sources.energy))
        {
            field.fill(0.0);
        }
        self.deposit_impulses(&mut sources);
        self.exchange_densities(&mut sources, &grid, dt);
        let mut nozzling = 0.0;
        let inv_dt = 1.0 / dt;
        match self.options.nozzling {
            EnergyNozzling::Paper => {}
            EnergyNozzling::Pdv => {
                let eps_new = self.porosity_ahead();
                // the gas still holds εⁿ until set_porosity
                let prim = self.gas.primitives();
                let eps_old = &self.gas.porosity().eps;
                for c in grid.interior_indices() {
                    let source = -prim.p[c] * (eps_new[c] - eps_old[c]) * inv_dt;
                    sources.energy[c] += source;
                    nozzling += source;
                }
            }
            EnergyNozzling::Flux => nozzling += self.solid_flux_source(&mut sources.energy, dt),
        }
        self.transfers.nozzling += nozzling * volume * dt * self.depth;
        for k in 0..D {
            self.momentum.solid_through_ends[k] += self.ends_force[k] * dt;
        }
        *self.gas.sources_mut() = sources;
    }

    /// Clears `work_deposit` for the `"flux"` nozzling and says whether it is on.
    fn start_work_deposit(&mut self) -> bool {
        let flux = self.options.nozzling == EnergyNozzling::Flux;
        if flux {
            self.work_deposit.clear();
            self.work_deposit.resize(self.gas.grid().padded_len(), 0.0);
        }
        flux
    }

    /// Turns `work_deposit` (the parcels' pressure work per cell, J) in place into what the
    /// `"flux"` nozzling hands back to the gas, −W_c · `to_density`, and returns its sum.
    fn hand_back_work(&mut self, to_density: f64) -> f64 {
        let mut returned = 0.0;
        for c in self.gas.grid().interior_indices() {
            self.work_deposit[c] *= -to_density;
            returned += self.work_deposit[c];
        }
        returned
    }

    /// The `"flux"` nozzling's constant source −P∇·((1 − ε)ū_p) added to `energy` (W/m³,
    /// interior cells), returning its sum: −(1 − ε)ū_p·∇P as the pressure work the parcels
    /// took in the sub-cycles (deposited by [`CoupledSimulation::deposit_impulses`] with
    /// their stencils of tⁿ) handed back, less the divergence of
    /// P(1 − ε)ū_p (Pⁿ, εⁿ and ū_p of the tⁿ deposit) from face means, which cancel in the
    /// sum: no solid crosses a non-periodic end, so the pair creates nothing.
    fn solid_flux_source(&mut self, energy: &mut [f64], dt: f64) -> f64 {
        let to_density = 1.0 / (self.gas.grid().cell_volume() * self.depth * dt);
        let returned = self.hand_back_work(to_density);
        let grid = self.gas.grid();
        for c in grid.interior_indices() {
            energy[c] += self.work_deposit[c];
        }
        let (p, eps) = (&self.gas.primitives().p, &self.gas.porosity().eps);
        let (mass, momentum) = (&self.parcel_mass, &self.parcel_momentum);
        for k in 0..D {
            let solid_flux = |c: usize| {
                if mass[c] > 0.0 {
                    p[c] * (1.0 - eps[c]) * momentum[k][c] / mass[c]
                } else {
                    0.0
                }
            };
            for_each_interior(grid, |c, idx| {
                if let Some(a) = cell_above(grid, self.periodic[k], k, c, idx[k]) {
                    let divergence = 0.5 * (solid_flux(c) + solid_flux(a)) / grid.dx[k];
                    energy[c] -= divergence;
                    energy[a] += divergence;
                }
            });
        }
        returned
    }

    /// Deposits each parcel's unscaled drag impulse and work, negated (the gas's share), with
    /// its tⁿ stencil, and adds this step's impulses and work on the parcels to the totals;
    /// for the `"flux"` nozzling, also its pressure work into `work_deposit`.
    fn deposit_impulses(&mut self, sources: &mut Sources<D>) {
        let (mut drag, mut pressure, mut walls) = ([0.0; D], [0.0; D], [0.0; D]);
        let (mut work, mut pressure_work) = (0.0, 0.0);
        let flux = self.start_work_deposit();
        for (f, s) in self.frozen.iter().zip(&self.stencils) {
            for k in 0..D {
                s.deposit(&mut sources.momentum[k], -f.impulse[k]);
                drag[k] += f.scale * f.impulse[k];
                pressure[k] += f.pressure_impulse[k];
                walls[k] += f.contact_impulse[k];
            }
            s.deposit(&mut sources.energy, -f.work);
            work += f.scale * f.work;
            pressure_work += f.pressure_work;
            if flux {
                s.deposit(&mut self.work_deposit, f.pressure_work);
            }
        }
        let m = &mut self.momentum;
        for k in 0..D {
            m.drag_on_parcels[k] += drag[k];
            m.pressure_on_parcels[k] += pressure[k];
            m.walls[k] += walls[k];
        }
        self.transfers.drag_work += work;
        self.transfers.pressure_work += pressure_work;
    }

    /// Turns the deposited impulses and work into rates per unit volume (the 2D
    /// normalisation by (1 − ε)ρ_p/Σm, else 1/V_c), sums what the gas gave up, and sets the
    /// cells' mean parcel velocity ū_p for the paper's nozzling term.
    fn exchange_densities(&mut self, sources: &mut Sources<D>, grid: &Grid<D>, dt: f64) {
        let volume = grid.cell_volume();
        let normalise = D == 2 && self.options.normalise;
        let rho_p = self.options.particle_density;
        let inv_dt = 1.0 / dt;
        let (mut from_gas, mut work_from_gas) = ([0.0; D], 0.0);
        let porosity = self.gas.porosity();
        for c in grid.interior_indices() {
            let mass = self.parcel_mass[c];
            let scale = if normalise {
                if mass > 0.0 {
                    (1.0 - porosity.eps[c]) * rho_p / mass
                } else {
                    0.0
                }
            } else {
                1.0 / volume
            } * inv_dt;
            for k in 0..D {
                sources.momentum[k][c] *= scale;
                from_gas[k] -= sources.momentum[k][c];
            }
            sources.energy[c] *= scale;
            work_from_gas -= sources.energy[c];
            if self.options.nozzling == EnergyNozzling::Paper && mass > 0.0 {
                for k in 0..D {
                    sources.particle_velocity[k][c] = self.parcel_momentum[k][c] / mass;
                }
            }
        }
        let to_total = volume * dt * self.depth;
        self.transfers.drag_work_from_gas += work_from_gas * to_total;
        for k in 0..D {
            self.momentum.drag_from_gas[k] += from_gas[k] * to_total;
        }
    }

    /// After the gas step, before the deposit: the nozzling the step added, exactly (Δt P̄∇ε
    /// and Δt P̄ ū_p·∇ε, P̄ the gas's stage-mean pressure), and the pressure change P̄ − Pⁿ
    /// into `pressure_start`, for [`CoupledSimulation::kick_pressure_change`].
    fn count_nozzling(&mut self, dt: f64) {
        let grid = self.gas.grid();
        let mean = self.gas.mean_pressure();
        let gradient = &self.gas.porosity().gradient;
        let (mut momentum, mut energy) = ([0.0; D], 0.0);
        for c in grid.interior_indices() {
            let mass = self.parcel_mass[c];
            for k in 0..D {
                momentum[k] += mean[c] * gradient[k][c];
                if self.options.nozzling == EnergyNozzling::Paper && mass > 0.0 {
                    energy += mean[c] * (self.parcel_momentum[k][c] / mass) * gradient[k][c];
                }
            }
        }
        let to_total = grid.cell_volume() * dt * self.depth;
        for k in 0..D {
            self.momentum.nozzling_to_gas[k] += momentum[k] * to_total;
        }
        self.transfers.nozzling += energy * to_total;
        for (p, m) in self.pressure_start.iter_mut().zip(mean) {
            *p = m - *p;
        }
    }

    /// The parcels' pressure impulse brought from Pⁿ to the gas's stage mean P̄ at the end of
    /// the step: Δt times the face form of P̄ − Pⁿ (in `pressure_start`) with εⁿ and the
    /// stencils and mass of tⁿ (whose support is εⁿ's, so no face force is lost). The pair
    /// then cancels as the gas took it, stage by stage; conservative only (the end term
    /// counts in either scheme). Returns whether `work_deposit` holds energy for the gas
    /// (the `"flux"` nozzling's pressure work, handed back with the next porosity).
    fn kick_pressure_change(&mut self, dt: f64) -> bool {
        if !self.options.pressure_gradient {
            return false;
        }
        let ends = self.pressure_fields(Pressure::Change);
        for k in 0..D {
            self.momentum.solid_through_ends[k] += ends[k] * dt;
        }
        if !self.options.conservative {
            return false;
        }
        debug_assert!(
            self.frozen_ids == self.dem.parcels.id,
            "stencils follow the parcels"
        );
        let flux = self.start_work_deposit();
        let p = &mut self.dem.parcels;
        let frozen_bed = self.options.frozen_bed;
        let (mut impulse, mut work) = ([0.0; D], 0.0);
        for i in 0..p.len() {
            let s = &self.stencils[i];
            let mut parcel_work = 0.0;
            for k in 0..D {
                let dv = dt * s.interpolate(&self.gradient[k]);
                let j = p.mass[i] * dv;
                impulse[k] += j;
                if !frozen_bed {
                    let before = p.velocity[i][k];
                    p.velocity[i][k] += dv;
                    parcel_work += j * 0.5 * (before + p.velocity[i][k]);
                }
            }
            work += parcel_work;
            if flux {
                s.deposit(&mut self.work_deposit, parcel_work);
            }
        }
        let m = &mut self.momentum;
        for k in 0..D {
            m.pressure_on_parcels[k] += impulse[k];
            if frozen_bed {
                m.walls[k] -= impulse[k];
            }
        }
        self.transfers.pressure_work += work;
        if flux {
            // the "flux" nozzling hands this work back too, with the next porosity (`step`)
            let to_density = 1.0 / (self.gas.grid().cell_volume() * self.depth);
            self.transfers.nozzling += self.hand_back_work(to_density) / to_density;
        }
        flux
    }

    /// The state of the run for a checkpoint, at a gas-step boundary (after
    /// [`CoupledSimulation::step`], before the next [`CoupledSimulation::stable_dt`]).
    pub fn save(&self) -> CoupledState<D> {
        CoupledState {
            gas: self.gas.save(),
            dem: self.dem.clone(),
            coupling: CouplingState {
                depth: self.depth,
                transfers: self.transfers,
                momentum: self.momentum,
                timing: self.timing,
            },
        }
    }

    /// Continues a [`CoupledSimulation::save`]d run: `gas` is a solver set up from the case
    /// (its state is replaced by the saved one), `law`, `options` and `periodic` are the
    /// case's. Deposits the parcels (a deterministic function of them) and gives the gas
    /// that porosity keeping its conserved state, as the end of [`CoupledSimulation::step`]
    /// does; unlike [`CoupledSimulation::new`] it neither rescales the gas nor recomputes
    /// the depth.
    pub fn from_checkpoint(
        mut gas: Solver<D>,
        law: ContactLaw,
        options: CouplingOptions,
        periodic: [bool; D],
        saved: CoupledState<D>,
    ) -> Result<Self, RestoreError> {
        gas.restore(saved.gas).map_err(RestoreError::Invalid)?;
        let dem = Simulation::from_checkpoint(saved.dem, law).map_err(RestoreError::Invalid)?;
        let mut sim = Self::unfilled(gas, dem, options, periodic);
        sim.depth = saved.coupling.depth;
        sim.transfers = saved.coupling.transfers;
        sim.momentum = saved.coupling.momentum;
        sim.timing = saved.coupling.timing;
        let eps = sim.deposit();
        sim.gas
            .set_porosity(eps)
            .map_err(|e| RestoreError::Step(StepError::Gas(e)))?;
        Ok(sim)
    }
}
