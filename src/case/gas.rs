//! The schema of `model = "gas"` (SPEC §3.1 alone): the volume-averaged gas solver's cases.

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};

use super::common::{GasProperties, Numerics, NumericsModel, require_steps_or_end};
use super::keys::{Absent, Field};
use super::table::{keyword, table};
use super::{Invalid, Validate, require_positive};
use crate::gas::{MIN_CELLS, MIN_CELLS_PERIODIC, min_cells};

/// A complete gas case; every table has the documented defaults (Sod's shock tube in air).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GasCase {
    /// The case's name (the output folder's, by default).
    pub name: String,
    /// `"gas"`.
    pub model: String,
    /// `[gas]`.
    #[serde(default)]
    pub gas: GasProperties,
    /// `[grid]`.
    #[serde(default)]
    pub grid: GridSpec,
    /// `[initial]`.
    #[serde(default)]
    pub initial: InitialSpec,
    /// `[porosity]`.
    #[serde(default)]
    pub porosity: PorositySpec,
    /// `[boundary]`.
    #[serde(default)]
    pub boundary: BoundarySpec,
    /// `[numerics]`: the gas solver's keys.
    #[serde(default)]
    pub numerics: Numerics<GasCase>,
    /// `[time]`.
    #[serde(default)]
    pub time: TimeSpec,
    /// `[output]`.
    #[serde(default)]
    pub output: OutputSpec,
}

/// One number, or an array of one per axis (`cells = 400` or `cells = [400, 8]`).
#[derive(Debug, Clone, PartialEq)]
pub struct PerAxis<T>(pub Vec<T>);

impl<T: Serialize> Serialize for PerAxis<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0.as_slice() {
            [one] => one.serialize(s),
            many => many.serialize(s),
        }
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for PerAxis<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = PerAxis<T>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or an array of 1 to 3 numbers")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
                T::deserialize(de::value::I64Deserializer::new(v)).map(|t| PerAxis(vec![t]))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
                T::deserialize(de::value::U64Deserializer::new(v)).map(|t| PerAxis(vec![t]))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
                T::deserialize(de::value::F64Deserializer::new(v)).map(|t| PerAxis(vec![t]))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some(v) = seq.next_element()? {
                    out.push(v);
                }
                Ok(PerAxis(out))
            }
        }
        d.deserialize_any(V(std::marker::PhantomData))
    }
}

table! {
    /// `[grid]`: the box `[origin, origin + length]` split into `cells`.
    pub struct GridSpec {
        /// Cells per axis: an integer in 1D, `[nx, ny]` or `[nx, ny, nz]` otherwise.
        pub cells: PerAxis<usize> = PerAxis(vec![400]),
        /// Domain length per axis (m); one number in 2D/3D gives square cells of Δx = length/nx.
        pub length: PerAxis<f64> = PerAxis(vec![1.0]),
        /// Lower corner (m); one number sets x only.
        pub origin: PerAxis<f64> = PerAxis(vec![0.0]),
    }
}

/// A gas state: density (kg/m³), velocity along x (m/s), pressure (Pa).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateSpec {
    /// Density ρ (kg/m³).
    pub rho: f64,
    /// Velocity along x (m/s).
    pub u: f64,
    /// Pressure p (Pa).
    pub p: f64,
}

keyword! {
    /// What fills the domain at t = 0 (planar along x).
    pub enum InitialKind {
        /// `left` for x < position, `right` beyond.
        Riemann,
        /// A shock of Mach `mach` at `position` moving towards +x into gas at P0, T0 at rest; the
        /// state behind it from Rankine-Hugoniot.
        Shock,
        /// `ρ = state.rho (1 + amplitude sin(2π (x − origin) / wavelength))`, uniform u and p.
        DensityWave,
        /// `state` everywhere.
        Uniform,
    }
}

table! {
    /// `[initial]`; the defaults are Sod's problem.
    pub struct InitialSpec {
        /// What fills the domain.
        pub kind: InitialKind = InitialKind::Riemann,
        /// Riemann problem: state for x < position.
        pub left: StateSpec = StateSpec {
            rho: 1.0,
            u: 0.0,
            p: 1.0,
        },
        /// Riemann problem: state for x ≥ position.
        pub right: StateSpec = StateSpec {
            rho: 0.125,
            u: 0.0,
            p: 0.1,
        },
        /// Riemann problem and shock: initial discontinuity (m).
        pub position: f64 = 0.5,
        /// Shock: Mach number.
        pub mach: f64 = 1.56,
        /// Uniform state, or the density wave's mean state.
        pub state: StateSpec = StateSpec {
            rho: 1.0,
            u: 0.0,
            p: 1.0,
        },
        /// Density wave: relative amplitude.
        pub amplitude: f64 = 0.2,
        /// Density wave: wavelength (m); the domain's x length when absent.
        #[serde(skip_serializing_if = "Option::is_none")]
        pub wavelength: Option<f64> = None,
    }
}

keyword! {
    /// Shape of the porosity field ε(x).
    pub enum PorosityProfile {
        /// ε = value.
        Uniform,
        /// ε = left for x < position, right beyond.
        Step,
        /// `left + (right − left)(1 + tanh((x − position)/width))/2`.
        Smooth,
    }
}

table! {
    /// `[porosity]`: the fixed porosity field (CMP-PIC supplies it from the parcels instead).
    pub struct PorositySpec {
        /// Shape of ε(x).
        pub profile: PorosityProfile = PorosityProfile::Uniform,
        /// Uniform profile: ε.
        pub value: f64 = 1.0,
        /// Step and smooth profiles: ε for x below `position`.
        pub left: f64 = 1.0,
        /// Step and smooth profiles: ε for x above `position`.
        pub right: f64 = 0.5,
        /// Step or centre of the smooth profile (m).
        pub position: f64 = 0.5,
        /// Smooth profile: tanh width (m).
        pub width: f64 = 0.05,
    }
}

keyword! {
    /// What one face of the box does.
    pub enum BoundaryKind {
        /// Zero gradient, non-reflective.
        Transmissive,
        /// A slip wall: mirrored state, normal velocity reversed.
        Reflective,
        /// Wraps to the opposite face (set on both faces of the axis).
        Periodic,
        /// Holds the state `boundary.inflow` (or the initial state next to the face).
        Inflow,
    }
}

table! {
    /// `[boundary]`: one kind per face; `inflow` is the state an `"inflow"` face holds.
    pub struct BoundarySpec {
        /// The face at the lower end of x.
        pub x_low: BoundaryKind = BoundaryKind::Transmissive,
        /// The face at the upper end of x.
        pub x_high: BoundaryKind = BoundaryKind::Transmissive,
        /// The face at the lower end of y (2D and 3D).
        pub y_low: BoundaryKind = BoundaryKind::Periodic,
        /// The face at the upper end of y (2D and 3D).
        pub y_high: BoundaryKind = BoundaryKind::Periodic,
        /// The face at the lower end of z (3D).
        pub z_low: BoundaryKind = BoundaryKind::Periodic,
        /// The face at the upper end of z (3D).
        pub z_high: BoundaryKind = BoundaryKind::Periodic,
        /// The state of inflow faces (u along the face's axis); when absent, the initial state
        /// next to that face (the post-shock state for a shock at x_low).
        #[serde(skip_serializing_if = "Option::is_none")]
        pub inflow: Option<StateSpec> = None,
    }
}

impl BoundarySpec {
    /// The (low, high) kinds of axis k.
    pub fn axis(&self, k: usize) -> (BoundaryKind, BoundaryKind) {
        match k {
            0 => (self.x_low, self.x_high),
            1 => (self.y_low, self.y_high),
            _ => (self.z_low, self.z_high),
        }
    }
}

impl NumericsModel for GasCase {
    type Gas<T: Field> = T;
    type Dem<T: Field> = Absent;
}

table! {
    /// `[time]`: run to `t_end`, or take exactly `steps` CFL steps (benchmarks) when given.
    pub struct TimeSpec {
        /// End time (s).
        pub t_end: f64 = 0.2,
        /// A fixed number of steps; `t_end` is then ignored.
        #[serde(skip_serializing_if = "Option::is_none")]
        pub steps: Option<u64> = None,
    }
}

table! {
    /// `[output]`.
    pub struct OutputSpec {
        /// Times (s) at which `profiles.csv` (and, in 2D/3D, VTK) record the fields; the end is
        /// always recorded.
        pub times: Vec<f64> = Vec::new(),
        /// Rows of `history.csv` over the run.
        pub history_rows: u64 = 100,
        /// Write the PNG figures.
        pub plots: bool = true,
        /// Write VTK image data (2D/3D).
        pub vtk: bool = true,
    }
}

fn positive_state(key: &str, s: &StateSpec) -> Result<(), Invalid> {
    require_positive(&format!("{key}.rho"), s.rho)?;
    require_positive(&format!("{key}.p"), s.p)?;
    if !s.u.is_finite() {
        return Err(Invalid::new(format!("{key}.u"), s.u, "must be finite"));
    }
    Ok(())
}

fn porosity_value(key: &str, v: f64) -> Result<(), Invalid> {
    if v > 0.0 && v <= 1.0 {
        Ok(())
    } else {
        Err(Invalid::new(key, v, "must lie in (0, 1]"))
    }
}

impl GasCase {
    /// Number of dimensions (the length of `grid.cells`).
    pub fn dimension(&self) -> usize {
        self.grid.cells.0.len()
    }
}

impl GridSpec {
    fn validate(&self) -> Result<(), Invalid> {
        let cells = &self.cells.0;
        if cells.is_empty() || cells.len() > 3 {
            return Err(Invalid::new(
                "grid.cells",
                format!("{cells:?}"),
                "must be an integer (1D) or an array of 2 or 3 integers",
            ));
        }
        let d = cells.len();
        for (key, values) in [
            ("grid.length", &self.length.0),
            ("grid.origin", &self.origin.0),
        ] {
            if values.is_empty() || values.len() > d {
                return Err(Invalid::new(
                    key,
                    format!("{values:?}"),
                    format!("must be a number or an array of at most {d} numbers"),
                ));
            }
            if let Some(v) = values.iter().find(|v| !v.is_finite()) {
                return Err(Invalid::new(key, v, "must be finite"));
            }
        }
        if let Some(v) = self.length.0.iter().find(|&&v| v <= 0.0) {
            return Err(Invalid::new("grid.length", v, "must be positive"));
        }
        Ok(())
    }
}

impl InitialSpec {
    fn validate(&self) -> Result<(), Invalid> {
        match self.kind {
            InitialKind::Riemann => {
                positive_state("initial.left", &self.left)?;
                positive_state("initial.right", &self.right)?;
            }
            InitialKind::Shock => {}
            InitialKind::DensityWave => {
                positive_state("initial.state", &self.state)?;
                if !(0.0..1.0).contains(&self.amplitude) {
                    return Err(Invalid::new(
                        "initial.amplitude",
                        self.amplitude,
                        "must lie in [0, 1) so the density stays positive",
                    ));
                }
                if let Some(w) = self.wavelength {
                    require_positive("initial.wavelength", w)?;
                }
            }
            InitialKind::Uniform => positive_state("initial.state", &self.state)?,
        }
        if !self.position.is_finite() {
            return Err(Invalid::new(
                "initial.position",
                self.position,
                "must be finite",
            ));
        }
        Ok(())
    }
}

impl PorositySpec {
    fn validate(&self) -> Result<(), Invalid> {
        match self.profile {
            PorosityProfile::Uniform => porosity_value("porosity.value", self.value),
            PorosityProfile::Step | PorosityProfile::Smooth => {
                porosity_value("porosity.left", self.left)?;
                porosity_value("porosity.right", self.right)?;
                if self.profile == PorosityProfile::Smooth {
                    require_positive("porosity.width", self.width)?;
                }
                Ok(())
            }
        }
    }
}

impl GasCase {
    /// Each axis holds [`min_cells`] cells: [`MIN_CELLS_PERIODIC`] where periodic, else
    /// [`MIN_CELLS`].
    fn validate_cell_counts(&self) -> Result<(), Invalid> {
        for (k, &n) in self.grid.cells.0.iter().enumerate() {
            let periodic = self.boundary.axis(k).0 == BoundaryKind::Periodic;
            if n < min_cells(periodic) {
                return Err(Invalid::new(
                    "grid.cells",
                    n,
                    format!(
                        "each axis needs at least {MIN_CELLS} cells (the WENO5 stencil), a \
                         periodic one {MIN_CELLS_PERIODIC} (its ghost layers wrap)"
                    ),
                ));
            }
        }
        Ok(())
    }
}

impl BoundarySpec {
    /// The checks of the faces of the first `d` axes.
    fn validate(&self, d: usize) -> Result<(), Invalid> {
        for (k, axis) in ["x", "y", "z"].iter().enumerate().take(d) {
            let (lo, hi) = self.axis(k);
            if (lo == BoundaryKind::Periodic) != (hi == BoundaryKind::Periodic) {
                return Err(Invalid::new(
                    format!("boundary.{axis}_low"),
                    format!("\"{}\"", kind_name(lo)),
                    format!(
                        "periodic must be set on both boundary.{axis}_low and boundary.{axis}_high"
                    ),
                ));
            }
        }
        match &self.inflow {
            Some(s) => positive_state("boundary.inflow", s),
            None => Ok(()),
        }
    }
}

impl Validate for GasCase {
    fn validate(&self) -> Result<(), Invalid> {
        super::require_name(&self.name)?;
        self.gas.validate()?;
        self.grid.validate()?;
        self.initial.validate()?;
        if self.initial.kind == InitialKind::Shock {
            self.gas.require_mach("initial.mach", self.initial.mach)?;
        }
        self.porosity.validate()?;
        self.boundary.validate(self.dimension())?;
        self.validate_cell_counts()?;
        self.numerics.validate_gas()?;
        require_steps_or_end(self.time.steps, self.time.t_end)?;
        let t_end = self.time.t_end;
        for &t in &self.output.times {
            if !(t > 0.0 && t <= t_end) {
                return Err(Invalid::new(
                    "output.times",
                    t,
                    format!("each time must lie in (0, time.t_end = {t_end}]"),
                ));
            }
        }
        Ok(())
    }
}

/// The case-file spelling of a boundary kind.
pub fn kind_name(k: BoundaryKind) -> &'static str {
    match k {
        BoundaryKind::Transmissive => "transmissive",
        BoundaryKind::Reflective => "reflective",
        BoundaryKind::Periodic => "periodic",
        BoundaryKind::Inflow => "inflow",
    }
}
