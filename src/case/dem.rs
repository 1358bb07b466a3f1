//! The schema of `model = "dem"` (SPEC §3.2): DEM parcels on their own (packing, collisions, benchmarks).

use serde::{Deserialize, Serialize};

use super::bed::{Bed, Column, ColumnModel, Contact, PackingTable, ParcelTable};
use super::common::{Numerics, NumericsModel};
use super::keys::{Absent, Field};
use super::table::{keyword, table};
use super::{Invalid, Validate, require_name, require_positive, require_zero_or_positive};

/// A complete DEM case; every table has the documented defaults (the paper's C-1.56-0.5 bed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemCase {
    /// The case's name (the output folder's, by default).
    pub name: String,
    /// `"dem"`.
    pub model: String,
    /// `[column]`.
    #[serde(default)]
    pub column: Column<DemCase>,
    /// `[parcels]`.
    #[serde(default)]
    pub parcels: ParcelTable,
    /// `[contact]`.
    #[serde(default)]
    pub contact: Contact,
    /// `[numerics]`: the DEM's keys.
    #[serde(default)]
    pub numerics: Numerics<DemCase>,
    /// `[packing]`: the radius-expansion packing's tolerances.
    #[serde(default)]
    pub packing: PackingTable,
    /// `[boundary]`: walls or periodic ends along x, and a piston.
    #[serde(default)]
    pub boundary: Boundary,
    /// `[initial]`: a packing or a binary collision, and the seed.
    #[serde(default)]
    pub initial: Initial,
    /// `[time]`: how long after the setup.
    #[serde(default)]
    pub time: Time,
    /// `[output]`: snapshot times, profile bins and plots.
    #[serde(default)]
    pub output: Output,
}

impl ColumnModel for DemCase {
    type Coupled<T: Field> = Absent;
    const LENGTH: f64 = 0.5;
    const SPAN: f64 = 0.02;
}

impl NumericsModel for DemCase {
    type Gas<T: Field> = Absent;
    type Dem<T: Field> = T;
}

keyword! {
    /// Ends of the column along x.
    pub enum XBoundary {
        /// Plane walls at x = 0 and x = length.
        Walls,
        /// Periodic along x too (a fully periodic box).
        Periodic,
    }
}

table! {
    /// `[boundary]`.
    pub struct Boundary {
        /// The ends along x.
        pub x: XBoundary = XBoundary::Walls,
        /// Speed (m/s, towards +x) of the wall at x = 0 after packing: a piston.
        pub piston_speed: f64 = 0.0,
    }
}

keyword! {
    /// How the parcels start.
    pub enum Setup {
        /// A packing by radius expansion at the column's target fraction.
        Packing,
        /// Two parcels (d_min and d_max) head-on at the column centre, and a d_min parcel
        /// against the wall at x = 0, each approaching at `initial.speed`.
        Collision,
    }
}

table! {
    /// `[initial]`.
    pub struct Initial {
        /// How the parcels start.
        pub setup: Setup = Setup::Packing,
        /// Packing: random velocities of this magnitude (m/s), zero total momentum.
        /// Collision: the approach speed.
        pub speed: f64 = 0.0,
        /// Seed of diameters, positions and velocities.
        pub seed: u64 = 1,
    }
}

table! {
    /// `[time]`.
    pub struct Time {
        /// Simulated time after the setup (s); 0 writes the packing only.
        pub t_end: f64 = 0.0,
    }
}

table! {
    /// `[output]`.
    pub struct Output {
        /// Times (s) at which parcels, profiles and VTK are written (besides t = 0 and the end).
        pub times: Vec<f64> = Vec::new(),
        /// Bin width of the span-averaged profiles (m).
        pub profile_dx: f64 = 1e-3,
        /// Write `parcels.csv` (a large file for big packings).
        pub parcels: bool = true,
        /// Write `vtk/*.vtu` and `vtk/series.pvd`.
        pub vtk: bool = true,
        /// Write the PNG figures.
        pub plots: bool = true,
    }
}

impl DemCase {
    /// The tables of the bed: packed in a box periodic across (and along x where
    /// `boundary.x = "periodic"`), seeded by `initial.seed`.
    pub fn bed(&self) -> Bed<'_, DemCase> {
        Bed {
            column: &self.column,
            parcels: &self.parcels,
            contact: &self.contact,
            numerics: &self.numerics,
            packing: &self.packing,
            periodic_x: self.boundary.x == XBoundary::Periodic,
            seed: self.initial.seed,
        }
    }
}

impl Boundary {
    fn validate(&self) -> Result<(), Invalid> {
        let piston = self.piston_speed;
        if !(piston >= 0.0 && piston.is_finite()) {
            return Err(Invalid::new(
                "boundary.piston_speed",
                piston,
                "must be zero or positive (towards +x)",
            ));
        }
        if piston > 0.0 && self.x != XBoundary::Walls {
            return Err(Invalid::new(
                "boundary.piston_speed",
                piston,
                "needs boundary.x = \"walls\"",
            ));
        }
        Ok(())
    }
}

impl Initial {
    /// The checks of `[initial]` with the ends of `boundary`.
    fn validate(&self, boundary: &Boundary) -> Result<(), Invalid> {
        if self.setup == Setup::Collision && boundary.x != XBoundary::Walls {
            return Err(Invalid::new(
                "initial.setup",
                "\"collision\"",
                "needs boundary.x = \"walls\"",
            ));
        }
        let speed = self.speed;
        require_zero_or_positive("initial.speed", speed)?;
        if self.setup == Setup::Collision && speed <= 0.0 {
            return Err(Invalid::new(
                "initial.speed",
                speed,
                "must be positive for initial.setup = \"collision\"",
            ));
        }
        Ok(())
    }
}

impl Output {
    /// The checks of `[output]` in a run to `t_end`.
    fn validate(&self, t_end: f64) -> Result<(), Invalid> {
        for &t in &self.times {
            if !(t > 0.0 && t <= t_end) {
                return Err(Invalid::new(
                    "output.times",
                    t,
                    format!("each time must lie in (0, time.t_end = {t_end}]"),
                ));
            }
        }
        require_positive("output.profile_dx", self.profile_dx)
    }
}

impl Validate for DemCase {
    fn validate(&self) -> Result<(), Invalid> {
        require_name(&self.name)?;
        self.bed().validate(self.initial.setup == Setup::Packing)?;
        self.boundary.validate()?;
        self.initial.validate(&self.boundary)?;
        // two parcels at the initial speed (or one and the piston) meet at twice it
        let speed = 2.0 * self.initial.speed.max(self.boundary.piston_speed);
        self.bed()
            .validate_impact(speed, "twice initial.speed or boundary.piston_speed")?;
        let t_end = self.time.t_end;
        require_zero_or_positive("time.t_end", t_end)?;
        self.output.validate(t_end)
    }
}
