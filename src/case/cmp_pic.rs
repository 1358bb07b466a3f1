//! The schema of `model = "cmp-pic"` (SPEC §3): the gas and the parcels coupled four-way.
//!
//! The bed's tables are the DEM model's ([`super::bed`]) with two more column keys, checked
//! the same way; `[shock]` and `[numerics]` are the shared tables with this model's keys
//! (the shock's offset; the gas solver's and the DEM's numerics); `[coupling]` holds the
//! choices of SPEC §3.3.

use serde::{Deserialize, Serialize};

use super::bed::{Bed, Column, ColumnModel, Contact, PackingTable, ParcelTable};
use super::common::{
    GasProperties, Numerics, NumericsModel, Shock, ShockModel, require_steps_or_end,
};
use super::keys::Field;
use super::table::keyword;
use super::{Invalid, Validate, num, require_open, require_positive};
use crate::coupling::added_mass::AddedMassKind;
use crate::coupling::{DragKind, EnergyNozzling};
use crate::gas::min_cells;

/// A complete CMP-PIC case; every table has the documented defaults (C-1.56-0.5-quick).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CmpPicCase {
    /// The case's name (the output folder's, by default).
    pub name: String,
    /// `"cmp-pic"`.
    pub model: String,
    /// `[gas]`.
    #[serde(default)]
    pub gas: GasProperties,
    /// `[shock]`.
    #[serde(default)]
    pub shock: Shock<CmpPicCase>,
    /// `[column]`: the granular column and the gas region upstream of it.
    #[serde(default)]
    pub column: Column<CmpPicCase>,
    /// `[parcels]`.
    #[serde(default)]
    pub parcels: ParcelTable,
    /// `[contact]`.
    #[serde(default)]
    pub contact: Contact,
    /// `[packing]`.
    #[serde(default)]
    pub packing: PackingTable,
    /// `[grid]`.
    #[serde(default)]
    pub grid: GridTable,
    /// `[numerics]`: the gas solver's and the DEM's keys.
    #[serde(default)]
    pub numerics: Numerics<CmpPicCase>,
    /// `[coupling]`.
    #[serde(default)]
    pub coupling: Coupling,
    /// `[boundary]`: the gas ends along x.
    #[serde(default)]
    pub boundary: Boundary,
    /// `[initial]`: the shock tube or the closed box, how the column is filled, the seed.
    #[serde(default)]
    pub initial: Initial,
    /// `[time]`: the end time and the stop at the column's end.
    #[serde(default)]
    pub time: Time,
    /// `[output]`: snapshots, history, checkpoints and plots.
    #[serde(default)]
    pub output: Output,
}

impl ShockModel for CmpPicCase {
    type Coupled<T: Field> = T;
}

impl ColumnModel for CmpPicCase {
    type Coupled<T: Field> = T;
    const LENGTH: f64 = 0.1;
    const SPAN: f64 = 10e-3;
}

impl NumericsModel for CmpPicCase {
    type Gas<T: Field> = T;
    type Dem<T: Field> = T;
}

/// `[grid]`: square (cubic) gas cells.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GridTable {
    /// Cell width Δx = Δy (= Δz) (m); must divide the upstream region, the column and the span.
    pub dx: f64,
}

impl Default for GridTable {
    fn default() -> Self {
        GridTable { dx: 1e-3 }
    }
}

keyword! {
    /// `coupling.drag`: how the exchange is integrated over a gas step.
    pub enum DragIntegration {
        /// Explicit, with the drag time-step limit Δt ≤ 0.5 ε ρ_f / β.
        Explicit,
        /// Per-cell exact relaxation of the slip with frozen D (no drag limit).
        Implicit,
        /// No drag at all (tests of the porosity coupling alone).
        Off,
    }
}

keyword! {
    /// `coupling.porosity_map`: how the deposited 2D porosity becomes the gas's ε.
    pub enum PorosityMap {
        /// Eq. 21 with the knee (2D), identity in 3D.
        Eq21,
        /// ε = 1 − φ in any dimension.
        Identity,
    }
}

/// `[coupling]`: SPEC §3.3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Coupling {
    /// `coupling.drag_law`: the drag coefficient's law.
    pub drag_law: DragKind,
    /// `coupling.added_mass`: the added-mass coefficient C_M (`"off"`, `"isolated"` ½,
    /// `"zuber"` ½(1 + 2φ)/(1 − φ)), integrated in the parcels' effective inertia.
    pub added_mass: AddedMassKind,
    /// `coupling.drag`: how the exchange is integrated over a gas step.
    pub drag: DragIntegration,
    /// `coupling.energy_nozzling`: the energy source of the porosity field.
    pub energy_nozzling: EnergyNozzling,
    /// `coupling.porosity_map`: how the deposited 2D porosity becomes the gas's ε.
    pub porosity_map: PorosityMap,
    /// Conservative 1-2-1 smoothing passes of the deposited solid fraction.
    pub smoothing: usize,
    /// The pressure-gradient force −∇P/ρ_p on the parcels.
    pub pressure_gradient: bool,
    /// Smallest ε the gas is given (deposits denser than 1 − this are clipped).
    pub min_porosity: f64,
    /// Hold the parcels fixed (a rigid bed): no DEM, the gas still feels their drag.
    pub frozen_bed: bool,
    /// `coupling.conservative`: the parcels take exactly what the gas gives up, cell by
    /// cell (drag scaled per parcel, the face form of the pressure force, docs/physics.md
    /// §3.3); `false` is the earlier, non-conservative exchange, kept for comparison.
    pub conservative: bool,
}

impl Default for Coupling {
    fn default() -> Self {
        Coupling {
            drag_law: DragKind::DiFeliceErgun,
            added_mass: AddedMassKind::Off,
            drag: DragIntegration::Explicit,
            energy_nozzling: EnergyNozzling::Flux,
            porosity_map: PorosityMap::Eq21,
            smoothing: 0,
            pressure_gradient: true,
            min_porosity: 0.1,
            frozen_bed: false,
            conservative: true,
        }
    }
}

keyword! {
    /// Gas boundary at an end of the tube.
    pub enum EndKind {
        /// Zero gradient, non-reflective (SPEC §3.4).
        Transmissive,
        /// Holds the gas that starts next to it: the post-shock state behind a shock, the
        /// uniform state otherwise (upstream end only).
        Inflow,
        /// Wraps along x (both ends; the closed box).
        Periodic,
    }
}

/// `[boundary]`: the gas ends along x; the span is periodic. The parcels are held at the
/// downstream end (and the upstream end of the domain) by walls the gas passes through.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Boundary {
    /// The gas end at x = 0.
    pub upstream: EndKind,
    /// The gas end behind the column.
    pub downstream: EndKind,
}

impl Default for Boundary {
    fn default() -> Self {
        Boundary {
            upstream: EndKind::Transmissive,
            downstream: EndKind::Transmissive,
        }
    }
}

keyword! {
    /// `initial.parcels`: how the column is filled.
    pub enum Arrangement {
        /// A packing by radius expansion at the column's target fraction, let settle.
        Packing,
        /// One parcel of diameter d_min at every cell centre of the column (uniform ε across
        /// the span; with periodic ends, the closed box of SPEC §3.3's conservation test).
        Lattice,
        /// The particle curtain: real particles (each parcel one particle, dragged at its
        /// own diameter), diameters uniform in [d_min, d_max], placed at random without
        /// overlap at `column.phi0` in a layer `initial.layer` thick from the column face;
        /// gas fills the rest of the column.
        Curtain,
    }
}

keyword! {
    /// `initial.gas`: what the gas does at t = 0.
    pub enum GasStart {
        /// A shock of Mach `shock.mach` at `shock.offset` upstream of the column face, moving
        /// into gas at P0, T0 at rest (the paper's case).
        Shock,
        /// P0, T0 everywhere, moving at `initial.gas_velocity` along x.
        Uniform,
    }
}

/// `[initial]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Initial {
    /// How the column is filled.
    pub parcels: Arrangement,
    /// What the gas does at t = 0.
    pub gas: GasStart,
    /// Seed of the packing.
    pub seed: u64,
    /// Uniform gas: velocity along x (m/s).
    pub gas_velocity: f64,
    /// Lattice: parcel velocity along x (m/s).
    pub parcel_velocity: f64,
    /// Curtain: thickness of the particle layer along x from the column face (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layer: Option<f64>,
}

impl Default for Initial {
    fn default() -> Self {
        Initial {
            parcels: Arrangement::Packing,
            gas: GasStart::Shock,
            seed: 1,
            gas_velocity: 0.0,
            parcel_velocity: 0.0,
            layer: None,
        }
    }
}

/// `[time]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Time {
    /// End of the run (s).
    pub t_end: f64,
    /// Shock tube: also stop when the compaction front's head is this close to the
    /// downstream wall (m), once the shock's gas has reached the head; 0 disables.
    pub stop_margin: f64,
    /// Exactly this many gas steps instead of `t_end` (tests, benchmarks).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps: Option<u64>,
}

impl Default for Time {
    fn default() -> Self {
        Time {
            t_end: 3e-3,
            stop_margin: 10e-3,
            steps: None,
        }
    }
}

/// `[output]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Output {
    /// Times (s) of profiles, parcels and VTK (besides t = 0 and the end).
    pub times: Vec<f64>,
    /// Interval between `history.csv` records (s).
    pub history_interval: f64,
    /// Pressure probes: distances from the column's initial face (m, negative upstream),
    /// `p_probe_<mm>`.
    pub probes: Vec<f64>,
    /// Interval between checkpoints (s of simulated time); 0 keeps the final one only.
    pub checkpoint_interval: f64,
    /// Write `parcels.csv`.
    pub parcels: bool,
    /// Write `vtk/`.
    pub vtk: bool,
    /// Write the PNG figures.
    pub plots: bool,
}

impl Default for Output {
    fn default() -> Self {
        Output {
            times: vec![0.5e-3, 1e-3, 2e-3, 3e-3],
            history_interval: 2e-5,
            probes: vec![0.0, 10e-3, 20e-3, 40e-3],
            checkpoint_interval: 0.0,
            parcels: true,
            vtk: true,
            plots: true,
        }
    }
}

impl CmpPicCase {
    /// Table 1's (or Eq 16's) face pressure P_r (Pa).
    pub fn p_r(&self) -> f64 {
        self.shock.face_pressure(&self.gas)
    }

    /// x of the column's initial face (m).
    pub fn column_start(&self) -> f64 {
        self.column.upstream
    }

    /// Length of the whole tube along x (m).
    pub fn tube_length(&self) -> f64 {
        self.column.upstream + self.column.length
    }

    /// Whether the parcels start as the particle curtain.
    pub fn is_curtain(&self) -> bool {
        self.initial.parcels == Arrangement::Curtain
    }

    /// Length along x the parcels fill at t = 0 (m): the curtain's layer, else the column.
    pub fn filled_length(&self) -> f64 {
        match (self.initial.parcels, self.initial.layer) {
            (Arrangement::Curtain, Some(layer)) => layer,
            _ => self.column.length,
        }
    }

    /// Whether the x ends are periodic (the closed box).
    pub fn periodic_x(&self) -> bool {
        self.boundary.upstream == EndKind::Periodic
    }

    /// The tables of the bed: packed in the column's own box (x from 0 to
    /// `column.length`, periodic along x in the closed box), seeded by `initial.seed`.
    pub fn bed(&self) -> Bed<'_, CmpPicCase> {
        Bed {
            column: &self.column,
            parcels: &self.parcels,
            contact: &self.contact,
            numerics: &self.numerics,
            packing: &self.packing,
            periodic_x: self.periodic_x(),
            seed: self.initial.seed,
        }
    }

    /// Cells along each axis.
    pub fn cells(&self) -> Vec<usize> {
        let dx = self.grid.dx;
        let mut n = vec![(self.tube_length() / dx).round() as usize];
        n.extend(self.column.span.iter().map(|s| (s / dx).round() as usize));
        n
    }

    /// The checks of `[grid]` against the column it divides.
    fn validate_grid(&self) -> Result<(), Invalid> {
        let c = &self.column;
        let dx = self.grid.dx;
        require_positive("grid.dx", dx)?;
        if dx < c.d_max {
            return Err(Invalid::new(
                "grid.dx",
                num(dx),
                format!(
                    "must be at least the largest parcel diameter column.d_max = {} m \
                     (cloud-in-cell deposition spreads a parcel over neighbouring cells only)",
                    num(c.d_max)
                ),
            ));
        }
        for (key, length) in [("column.length", c.length), ("column.upstream", c.upstream)]
            .into_iter()
            .chain(c.span.iter().map(|&s| ("column.span", s)))
        {
            if length > 0.0 && !divides(length, dx) {
                return Err(Invalid::new(
                    key,
                    num(length),
                    format!("must be a whole number of cells of grid.dx = {} m", num(dx)),
                ));
            }
        }
        self.validate_cell_counts()
    }

    /// Each axis holds [`min_cells`] cells: 5 along x (open ends; 3 in the closed box, which
    /// wraps), 3 across the periodic span.
    fn validate_cell_counts(&self) -> Result<(), Invalid> {
        let dx = self.grid.dx;
        let periodic = [self.periodic_x(), true, true];
        for (k, &n) in self.cells().iter().enumerate() {
            let needed = min_cells(periodic[k]);
            if n < needed {
                let (key, length) = if k == 0 {
                    ("column.length + column.upstream", self.tube_length())
                } else {
                    ("column.span", self.column.span[k - 1])
                };
                let why = if periodic[k] {
                    format!("a periodic axis needs at least {needed} (its ghost layers wrap)")
                } else {
                    format!("an open axis needs at least {needed} (the WENO5 stencil)")
                };
                return Err(Invalid::new(
                    "grid.dx",
                    num(dx),
                    format!("leaves {n} cells across {key} = {} m; {why}", num(length)),
                ));
            }
        }
        Ok(())
    }

    /// The checks of how the gas starts: a shock in an open tube, ahead of the column; or
    /// finite uniform velocities.
    fn validate_start(&self) -> Result<(), Invalid> {
        if self.initial.gas == GasStart::Shock {
            if self.periodic_x() {
                return Err(Invalid::new(
                    "boundary.upstream",
                    "\"periodic\"",
                    "a shock tube needs open ends (\"transmissive\" or \"inflow\")",
                ));
            }
            let (offset, upstream) = (self.shock.offset, self.column.upstream);
            if !(offset > 0.0 && offset < upstream) {
                return Err(Invalid::new(
                    "shock.offset",
                    num(offset),
                    format!(
                        "must lie in (0, column.upstream = {} m): the shock starts in the gas \
                         region upstream of the column",
                        num(upstream)
                    ),
                ));
            }
            return Ok(());
        }
        for (key, v) in [
            ("initial.gas_velocity", self.initial.gas_velocity),
            ("initial.parcel_velocity", self.initial.parcel_velocity),
        ] {
            if !v.is_finite() {
                return Err(Invalid::new(key, num(v), "must be finite"));
            }
        }
        Ok(())
    }
}

/// Highest solid fraction a curtain is placed at: random sequential addition jams at 0.38
/// for spheres (0.547 for discs) and slows long before ([`crate::parcels::random_layer`]).
pub const CURTAIN_PHI_MAX: f64 = 0.3;

impl CmpPicCase {
    /// `initial.layer` is given with, and only with, the curtain, lies within the column and
    /// holds a few particles across; the curtain's fraction is placeable at random.
    fn validate_curtain(&self) -> Result<(), Invalid> {
        let curtain = self.initial.parcels == Arrangement::Curtain;
        let c = &self.column;
        match (curtain, self.initial.layer) {
            (false, None) => Ok(()),
            (false, Some(layer)) => Err(Invalid::new(
                "initial.layer",
                num(layer),
                "applies to initial.parcels = \"curtain\" only",
            )),
            (true, None) => Err(Invalid::new(
                "initial.layer",
                "(absent)",
                "the curtain needs its thickness along x (m), e.g. initial.layer = 2e-3",
            )),
            (true, Some(layer)) => {
                if !(layer >= c.d_max && layer <= c.length) {
                    return Err(Invalid::new(
                        "initial.layer",
                        num(layer),
                        format!(
                            "must lie in [column.d_max = {}, column.length = {}] m",
                            num(c.d_max),
                            num(c.length)
                        ),
                    ));
                }
                let limit = if c.dimension == 3 {
                    CURTAIN_PHI_MAX
                } else {
                    0.45
                };
                if c.phi0 > limit {
                    return Err(Invalid::new(
                        "column.phi0",
                        num(c.phi0),
                        format!(
                            "a curtain is placed by random sequential addition, which jams \
                             near 0.38 (spheres) or 0.55 (discs): at most {limit} in {}D",
                            c.dimension
                        ),
                    ));
                }
                Ok(())
            }
        }
    }

    /// The contacts resolve the parcels' impacts: behind the compaction front they move at
    /// u_comp (Eq 14), a lattice at `initial.parcel_velocity`.
    fn validate_impact(&self) -> Result<(), Invalid> {
        let c = &self.column;
        let (speed, cause) = match self.initial.parcels {
            Arrangement::Packing if self.initial.gas == GasStart::Shock => (
                crate::theory::compacted_velocity(
                    self.p_r(),
                    self.gas.p0,
                    c.rho_p,
                    c.phi0,
                    c.phi_comp,
                ),
                "u_comp of Eq 14, from the face pressure and column.rho_p",
            ),
            _ => (
                self.initial.parcel_velocity.abs(),
                "initial.parcel_velocity",
            ),
        };
        self.bed().validate_impact(speed, cause)
    }
}

impl Column<CmpPicCase> {
    /// The checks of the keys only this model's column has.
    fn validate_coupled(&self) -> Result<(), Invalid> {
        require_open("column.phi_comp", self.phi_comp, self.phi0, 1.0).map_err(|_| {
            Invalid::new(
                "column.phi_comp",
                num(self.phi_comp),
                format!("must lie between column.phi0 ({}) and 1", num(self.phi0)),
            )
        })?;
        if !(self.upstream >= 0.0 && self.upstream.is_finite()) {
            return Err(Invalid::new(
                "column.upstream",
                num(self.upstream),
                "must be zero or positive",
            ));
        }
        Ok(())
    }
}

/// Whether `length` is a whole number of cells of width `dx` (to 1e-9 relative).
fn divides(length: f64, dx: f64) -> bool {
    let n = (length / dx).round();
    n >= 1.0 && (n * dx - length).abs() <= 1e-9 * length
}

impl Boundary {
    fn validate(&self) -> Result<(), Invalid> {
        if (self.upstream == EndKind::Periodic) != (self.downstream == EndKind::Periodic) {
            return Err(Invalid::new(
                "boundary.upstream",
                format!("{:?}", self.upstream).to_lowercase(),
                "periodic must be set on both boundary.upstream and boundary.downstream",
            ));
        }
        if self.downstream == EndKind::Inflow {
            return Err(Invalid::new(
                "boundary.downstream",
                "\"inflow\"",
                "must be \"transmissive\" or \"periodic\" (inflow is for the upstream end)",
            ));
        }
        Ok(())
    }
}

impl Coupling {
    fn validate(&self) -> Result<(), Invalid> {
        require_open("coupling.min_porosity", self.min_porosity, 0.0, 1.0)?;
        if self.smoothing > 16 {
            return Err(Invalid::new(
                "coupling.smoothing",
                self.smoothing,
                "must be at most 16 passes",
            ));
        }
        Ok(())
    }
}

impl Time {
    /// The checks of `[time]` in a column of `length`.
    fn validate(&self, length: f64) -> Result<(), Invalid> {
        require_steps_or_end(self.steps, self.t_end)?;
        if !(self.stop_margin >= 0.0 && self.stop_margin < length) {
            return Err(Invalid::new(
                "time.stop_margin",
                num(self.stop_margin),
                format!("must lie in [0, column.length = {} m)", num(length)),
            ));
        }
        Ok(())
    }
}

impl Output {
    /// The checks of `[output]` in a run to `t_end` of a column of `length` behind a gas
    /// region `upstream` long.
    fn validate(&self, t_end: f64, length: f64, upstream: f64) -> Result<(), Invalid> {
        for &time in &self.times {
            if !(time > 0.0 && time <= t_end) {
                return Err(Invalid::new(
                    "output.times",
                    num(time),
                    format!("each time must lie in (0, time.t_end = {}]", num(t_end)),
                ));
            }
        }
        require_positive("output.history_interval", self.history_interval)?;
        for &probe in &self.probes {
            if !(probe >= -upstream && probe <= length) {
                return Err(Invalid::new(
                    "output.probes",
                    num(probe),
                    format!(
                        "each probe must lie in [−column.upstream, column.length] = [{}, {}] m \
                         (distance from the column's initial face, negative upstream)",
                        num(-upstream),
                        num(length)
                    ),
                ));
            }
        }
        let interval = self.checkpoint_interval;
        if !(interval >= 0.0 && interval.is_finite()) {
            return Err(Invalid::new(
                "output.checkpoint_interval",
                num(interval),
                "must be zero (final checkpoint only) or positive",
            ));
        }
        Ok(())
    }
}

impl Validate for CmpPicCase {
    fn validate(&self) -> Result<(), Invalid> {
        if self.name.trim().is_empty() {
            return Err(Invalid::new("name", "\"\"", "must not be empty"));
        }
        self.gas.validate()?;
        self.shock.validate(&self.gas)?;
        self.boundary.validate()?;
        self.bed()
            .validate(self.initial.parcels == Arrangement::Packing)?;
        self.validate_curtain()?;
        self.column.validate_coupled()?;
        self.validate_grid()?;
        self.validate_start()?;
        self.numerics.validate_gas()?;
        self.validate_impact()?;
        self.coupling.validate()?;
        self.time.validate(self.column.length)?;
        self.output
            .validate(self.time.t_end, self.column.length, self.column.upstream)
    }
}
