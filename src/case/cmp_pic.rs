//! The schema of `model = "cmp-pic"` (SPEC §3): the gas and the parcels coupled four-way.
//!
//! The column, parcel, contact and packing tables are the DEM model's, with the same keys
//! and the same checks (a CMP-PIC case validates the DEM case it packs); the numerics add
//! the gas solver's choices to the DEM's; `[coupling]` holds the choices of SPEC §3.3.

use serde::{Deserialize, Serialize};

use super::common::GasProperties;
use super::dem::{self, Contact, DemCase, PackingTable, ParcelTable};
use super::gas::{ReconstructionName, RiemannName};
use super::{Invalid, Validate, num, require_open, require_positive};
use crate::coupling::DragKind;
use crate::gas::MIN_CELLS;
use crate::theory;

/// A complete CMP-PIC case; every table has the documented defaults (C-1.56-0.5-quick).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CmpPicCase {
    pub name: String,
    pub model: String,
    #[serde(default)]
    pub gas: GasProperties,
    #[serde(default)]
    pub shock: Shock,
    #[serde(default)]
    pub column: Column,
    #[serde(default)]
    pub parcels: ParcelTable,
    #[serde(default)]
    pub contact: Contact,
    #[serde(default)]
    pub packing: PackingTable,
    #[serde(default)]
    pub grid: GridTable,
    #[serde(default)]
    pub numerics: Numerics,
    #[serde(default)]
    pub coupling: Coupling,
    #[serde(default)]
    pub boundary: Boundary,
    #[serde(default)]
    pub initial: Initial,
    #[serde(default)]
    pub time: Time,
    #[serde(default)]
    pub output: Output,
}

/// `[shock]`: the incident shock and the measured face pressure that scales θ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Shock {
    /// Mach number of the incident shock M_s.
    pub mach: f64,
    /// Table 1's measured pressure at the column face (bar), for θ and the Eq 14/15/24
    /// predictions; Eq 16's P5 when absent.
    #[serde(rename = "P_r_bar", skip_serializing_if = "Option::is_none")]
    pub p_r_bar: Option<f64>,
    /// Distance of the initial shock upstream of the column face (m).
    pub offset: f64,
}

impl Default for Shock {
    fn default() -> Self {
        Shock {
            mach: 1.56,
            p_r_bar: Some(6.03),
            offset: 5e-3,
        }
    }
}

/// `[column]`: the granular column and the gas region upstream of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Column {
    /// 2 (discs in the plane) or 3 (spheres).
    pub dimension: usize,
    /// Column length L along x (m).
    pub length: f64,
    /// Gas region upstream of the column face (m).
    pub upstream: f64,
    /// Width across, periodic: `[y]` in 2D, `[y, z]` in 3D (m).
    pub span: Vec<f64>,
    /// 3D-equivalent solid fraction φ0; in 2D the packing target is Eq. 21's image of it.
    pub phi0: f64,
    /// Explicit 2D area fraction target instead of the Eq. 21 image of `phi0`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phi_2d: Option<f64>,
    /// Table 1's compacted fraction φc (3D), for the predictions beside the measured φ_comp.
    pub phi_comp: f64,
    /// Smallest parcel diameter (m).
    pub d_min: f64,
    /// Largest parcel diameter (m); diameters are uniform in [d_min, d_max].
    pub d_max: f64,
    /// Real particle diameter d_p (m), used by drag.
    pub d_p: f64,
    /// Material density ρ_p (kg/m³).
    pub rho_p: f64,
    /// Knee ε_k of the 2D → 3D porosity map (SPEC §1).
    pub knee: f64,
}

impl Default for Column {
    fn default() -> Self {
        Column {
            dimension: 2,
            length: 0.1,
            upstream: 0.02,
            span: vec![10e-3],
            phi0: 0.5,
            phi_2d: None,
            phi_comp: 0.676,
            d_min: 400e-6,
            d_max: 750e-6,
            d_p: 100e-6,
            rho_p: 2500.0,
            knee: theory::DEFAULT_KNEE_2D,
        }
    }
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

/// `[numerics]`: the gas solver's and the DEM's choices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Numerics {
    pub reconstruction: ReconstructionName,
    pub riemann: RiemannName,
    /// Courant number of the gas step in (0, 1].
    pub cfl: f64,
    /// Δt_DEM = dt_fraction × t_c of the lightest pair present.
    pub dt_fraction: f64,
    /// Neighbour-list skin (m).
    pub skin: f64,
}

impl Default for Numerics {
    fn default() -> Self {
        Numerics {
            reconstruction: ReconstructionName::Weno5,
            riemann: RiemannName::Hll,
            cfl: 0.5,
            dt_fraction: 0.05,
            skin: 100e-6,
        }
    }
}

/// `coupling.drag`: how the exchange is integrated over a gas step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DragIntegration {
    /// Explicit, with the drag time-step limit Δt ≤ 0.5 ε ρ_f / β.
    Explicit,
    /// Per-cell exact relaxation of the slip with frozen D (no drag limit).
    Implicit,
    /// No drag at all (tests of the porosity coupling alone).
    Off,
}

/// `coupling.energy_nozzling`: the energy source of the porosity field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EnergyNozzling {
    /// The paper's Eq 3: P ū_p·∇ε.
    Paper,
    /// Energy-conserving −P (ε^{n+1} − ε^n)/Δt.
    Pdv,
}

/// `coupling.porosity_map`: how the deposited 2D porosity becomes the gas's ε.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PorosityMap {
    /// Eq. 21 with the knee (2D), identity in 3D.
    Eq21,
    /// ε = 1 − φ in any dimension.
    Identity,
}

/// `[coupling]`: SPEC §3.3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Coupling {
    /// `coupling.drag_law`: the drag coefficient's law.
    pub drag_law: DragKind,
    pub drag: DragIntegration,
    pub energy_nozzling: EnergyNozzling,
    pub porosity_map: PorosityMap,
    /// Conservative 1-2-1 smoothing passes of the deposited solid fraction.
    pub smoothing: usize,
    /// The pressure-gradient force −∇P/ρ_p on the parcels.
    pub pressure_gradient: bool,
    /// Smallest ε the gas is given (deposits denser than 1 − this are clipped).
    pub min_porosity: f64,
    /// Hold the parcels fixed (a rigid bed): no DEM, the gas still feels their drag.
    pub frozen_bed: bool,
}

impl Default for Coupling {
    fn default() -> Self {
        Coupling {
            drag_law: DragKind::DiFeliceErgun,
            drag: DragIntegration::Explicit,
            energy_nozzling: EnergyNozzling::Paper,
            porosity_map: PorosityMap::Eq21,
            smoothing: 0,
            pressure_gradient: true,
            min_porosity: 0.1,
            frozen_bed: false,
        }
    }
}

/// Gas boundary at an end of the tube.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EndKind {
    /// Zero gradient, non-reflective (SPEC §3.4).
    Transmissive,
    /// Holds the gas that starts next to it: the post-shock state behind a shock, the
    /// uniform state otherwise (upstream end only).
    Inflow,
    /// Wraps along x (both ends; the closed box).
    Periodic,
}

/// `[boundary]`: the gas ends along x; the span is periodic. The parcels are held at the
/// downstream end (and the upstream end of the domain) by walls the gas passes through.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Boundary {
    pub upstream: EndKind,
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

/// `initial.parcels`: how the column is filled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Arrangement {
    /// A packing by radius expansion at the column's target fraction, let settle.
    Packing,
    /// One parcel of diameter d_min at every cell centre of the column (uniform ε across
    /// the span; with periodic ends, the closed box of SPEC §3.3's conservation test).
    Lattice,
}

/// `initial.gas`: what the gas does at t = 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GasStart {
    /// A shock of Mach `shock.mach` at `shock.offset` upstream of the column face, moving
    /// into gas at P0, T0 at rest (the paper's case).
    Shock,
    /// P0, T0 everywhere, moving at `initial.gas_velocity` along x.
    Uniform,
}

/// `[initial]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Initial {
    pub parcels: Arrangement,
    pub gas: GasStart,
    /// Seed of the packing.
    pub seed: u64,
    /// Uniform gas: velocity along x (m/s).
    pub gas_velocity: f64,
    /// Lattice: parcel velocity along x (m/s).
    pub parcel_velocity: f64,
}

impl Default for Initial {
    fn default() -> Self {
        Initial {
            parcels: Arrangement::Packing,
            gas: GasStart::Shock,
            seed: 1,
            gas_velocity: 0.0,
            parcel_velocity: 0.0,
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
    /// downstream wall (m); 0 disables.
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
    /// Pressure probes: distances from the column's initial face (m), `p_probe_<mm>`.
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
        self.shock.p_r_bar.map_or_else(
            || theory::reflected_pressure(self.shock.mach, self.gas.gamma, self.gas.p0),
            |bar| bar * 1e5,
        )
    }

    /// x of the column's initial face (m).
    pub fn column_start(&self) -> f64 {
        self.column.upstream
    }

    /// Length of the whole tube along x (m).
    pub fn tube_length(&self) -> f64 {
        self.column.upstream + self.column.length
    }

    /// Whether the x ends are periodic (the closed box).
    pub fn periodic_x(&self) -> bool {
        self.boundary.upstream == EndKind::Periodic
    }

    /// The DEM case that packs this column (same keys, same checks).
    pub fn dem_case(&self) -> DemCase {
        let c = &self.column;
        DemCase {
            name: self.name.clone(),
            model: "dem".into(),
            column: dem::Column {
                dimension: c.dimension,
                length: c.length,
                span: c.span.clone(),
                phi0: c.phi0,
                phi_2d: c.phi_2d,
                d_min: c.d_min,
                d_max: c.d_max,
                d_p: c.d_p,
                rho_p: c.rho_p,
                knee: c.knee,
            },
            parcels: self.parcels.clone(),
            contact: self.contact.clone(),
            numerics: dem::Numerics {
                dt_fraction: self.numerics.dt_fraction,
                skin: self.numerics.skin,
            },
            packing: self.packing.clone(),
            boundary: dem::Boundary {
                x: if self.periodic_x() {
                    dem::XBoundary::Periodic
                } else {
                    dem::XBoundary::Walls
                },
                piston_speed: 0.0,
            },
            initial: dem::Initial {
                setup: dem::Setup::Packing,
                speed: 0.0,
                seed: self.initial.seed,
            },
            time: dem::Time::default(),
            output: dem::Output::default(),
        }
    }

    /// Cells along each axis.
    pub fn cells(&self) -> Vec<usize> {
        let dx = self.grid.dx;
        let mut n = vec![(self.tube_length() / dx).round() as usize];
        n.extend(self.column.span.iter().map(|s| (s / dx).round() as usize));
        n
    }
}

/// Whether `length` is a whole number of cells of width `dx` (to 1e-9 relative).
fn divides(length: f64, dx: f64) -> bool {
    let n = (length / dx).round();
    n >= 1.0 && (n * dx - length).abs() <= 1e-9 * length
}

impl Validate for CmpPicCase {
    fn validate(&self) -> Result<(), Invalid> {
        if self.name.trim().is_empty() {
            return Err(Invalid::new("name", "\"\"", "must not be empty"));
        }
        self.gas.validate()?;
        let s = &self.shock;
        if !(s.mach > 1.0 && s.mach.is_finite()) {
            return Err(Invalid::new(
                "shock.mach",
                num(s.mach),
                "must be above 1 (a shock)",
            ));
        }
        if let Some(bar) = s.p_r_bar {
            let p0_bar = self.gas.p0 / 1e5;
            if !(bar > p0_bar && bar.is_finite()) {
                return Err(Invalid::new(
                    "shock.P_r_bar",
                    num(bar),
                    format!("must be above gas.P0 = {} bar", num(p0_bar)),
                ));
            }
        }
        let periodic = self.periodic_x();
        if periodic != (self.boundary.downstream == EndKind::Periodic) {
            return Err(Invalid::new(
                "boundary.upstream",
                format!("{:?}", self.boundary.upstream).to_lowercase(),
                "periodic must be set on both boundary.upstream and boundary.downstream",
            ));
        }
        if self.boundary.downstream == EndKind::Inflow {
            return Err(Invalid::new(
                "boundary.downstream",
                "\"inflow\"",
                "must be \"transmissive\" or \"periodic\" (inflow is for the upstream end)",
            ));
        }
        let mut dem = self.dem_case();
        if self.initial.parcels == Arrangement::Lattice {
            dem.initial.setup = dem::Setup::Collision;
            dem.initial.speed = 1.0;
            dem.boundary.x = dem::XBoundary::Walls;
        }
        dem.validate()?;
        let c = &self.column;
        require_open("column.phi_comp", c.phi_comp, c.phi0, 1.0).map_err(|_| {
            Invalid::new(
                "column.phi_comp",
                num(c.phi_comp),
                format!("must lie between column.phi0 ({}) and 1", num(c.phi0)),
            )
        })?;
        if !(c.upstream >= 0.0 && c.upstream.is_finite()) {
            return Err(Invalid::new(
                "column.upstream",
                num(c.upstream),
                "must be zero or positive",
            ));
        }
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
        if let Some(n) = self.cells().iter().find(|&&n| n < MIN_CELLS) {
            return Err(Invalid::new(
                "grid.dx",
                num(dx),
                format!(
                    "leaves {n} cells on an axis; each needs at least {MIN_CELLS} (the WENO5 stencil)"
                ),
            ));
        }
        if self.initial.gas == GasStart::Shock {
            if periodic {
                return Err(Invalid::new(
                    "boundary.upstream",
                    "\"periodic\"",
                    "a shock tube needs open ends (\"transmissive\" or \"inflow\")",
                ));
            }
            if !(s.offset > 0.0 && s.offset < c.upstream) {
                return Err(Invalid::new(
                    "shock.offset",
                    num(s.offset),
                    format!(
                        "must lie in (0, column.upstream = {} m): the shock starts in the gas \
                         region upstream of the column",
                        num(c.upstream)
                    ),
                ));
            }
        } else {
            for (key, v) in [
                ("initial.gas_velocity", self.initial.gas_velocity),
                ("initial.parcel_velocity", self.initial.parcel_velocity),
            ] {
                if !v.is_finite() {
                    return Err(Invalid::new(key, num(v), "must be finite"));
                }
            }
        }
        let n = &self.numerics;
        if !(n.cfl > 0.0 && n.cfl <= 1.0) {
            return Err(Invalid::new(
                "numerics.cfl",
                num(n.cfl),
                "must lie in (0, 1]",
            ));
        }
        let k = &self.coupling;
        require_open("coupling.min_porosity", k.min_porosity, 0.0, 1.0)?;
        if k.smoothing > 16 {
            return Err(Invalid::new(
                "coupling.smoothing",
                k.smoothing,
                "must be at most 16 passes",
            ));
        }
        let t = &self.time;
        match t.steps {
            Some(0) => return Err(Invalid::new("time.steps", 0, "must be at least 1")),
            Some(_) => {}
            None => require_positive("time.t_end", t.t_end)?,
        }
        if !(t.stop_margin >= 0.0 && t.stop_margin < c.length) {
            return Err(Invalid::new(
                "time.stop_margin",
                num(t.stop_margin),
                format!("must lie in [0, column.length = {} m)", num(c.length)),
            ));
        }
        let o = &self.output;
        for &time in &o.times {
            if !(time > 0.0 && time <= t.t_end) {
                return Err(Invalid::new(
                    "output.times",
                    num(time),
                    format!("each time must lie in (0, time.t_end = {}]", num(t.t_end)),
                ));
            }
        }
        require_positive("output.history_interval", o.history_interval)?;
        for &probe in &o.probes {
            if !(probe >= 0.0 && probe <= c.length) {
                return Err(Invalid::new(
                    "output.probes",
                    num(probe),
                    format!(
                        "each probe must lie in [0, column.length = {} m] (distance from the \
                         column's initial face)",
                        num(c.length)
                    ),
                ));
            }
        }
        if !(o.checkpoint_interval >= 0.0 && o.checkpoint_interval.is_finite()) {
            return Err(Invalid::new(
                "output.checkpoint_interval",
                num(o.checkpoint_interval),
                "must be zero (final checkpoint only) or positive",
            ));
        }
        Ok(())
    }
}
