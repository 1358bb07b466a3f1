//! The schema of `model = "dem"` (SPEC §3.2): DEM parcels on their own (packing, collisions, benchmarks).

use serde::{Deserialize, Serialize};

use super::{Invalid, Validate, require_open, require_positive};
use crate::theory;

/// Highest 2D area fraction a packing is attempted at: frictionless polydisperse discs jam
/// near 0.84 (SPEC §1); the radius expansion reaches 0.8375 with overlaps below 1 % (so
/// Table 1's φ0 = 0.625 and 0.65, 2D 0.8421 and 0.8561, cannot be packed in 2D).
pub const PHI_MAX_2D: f64 = 0.84;
/// Highest 3D volume fraction a packing is attempted at (random close packing ≈ 0.64).
pub const PHI_MAX_3D: f64 = 0.64;
/// A box must be at least this many largest diameters long on every axis (periodic images
/// must be unambiguous and a column must hold parcels).
pub const MIN_EXTENT_IN_D_MAX: f64 = 3.0;

/// A complete DEM case; every table has the documented defaults (the paper's C-1.56-0.5 bed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemCase {
    pub name: String,
    pub model: String,
    #[serde(default)]
    pub column: Column,
    #[serde(default)]
    pub parcels: ParcelTable,
    #[serde(default)]
    pub contact: Contact,
    #[serde(default)]
    pub numerics: Numerics,
    #[serde(default)]
    pub packing: PackingTable,
    #[serde(default)]
    pub boundary: Boundary,
    #[serde(default)]
    pub initial: Initial,
    #[serde(default)]
    pub time: Time,
    #[serde(default)]
    pub output: Output,
}

/// `[column]`: geometry, target fraction and the parcel size distribution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Column {
    /// 2 (discs in the plane) or 3 (spheres).
    pub dimension: usize,
    /// Length along x (m).
    pub length: f64,
    /// Width across, periodic: `[y]` in 2D, `[y, z]` in 3D (m).
    pub span: Vec<f64>,
    /// 3D-equivalent solid fraction φ0; in 2D the packing target is Eq. 21's image of it.
    pub phi0: f64,
    /// Explicit 2D area fraction target, instead of the Eq. 21 image of `phi0` (benchmarks).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phi_2d: Option<f64>,
    /// Smallest parcel diameter (m).
    pub d_min: f64,
    /// Largest parcel diameter (m); diameters are uniform in [d_min, d_max].
    pub d_max: f64,
    /// Real particle diameter d_p (m), carried for drag.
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
            length: 0.5,
            span: vec![0.02],
            phi0: 0.5,
            phi_2d: None,
            d_min: 400e-6,
            d_max: 750e-6,
            d_p: 100e-6,
            rho_p: 2500.0,
            knee: theory::DEFAULT_KNEE_2D,
        }
    }
}

/// How a parcel's mass follows from its diameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MassModel {
    /// ρ_p π d³/6 (the paper's parcels are spheres).
    Sphere,
    /// ρ_p π d²/4 · h with h = `parcels.disc_thickness` (2D only).
    Disc,
}

/// `[parcels]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ParcelTable {
    pub mass_model: MassModel,
    /// Disc thickness h (m) for `mass_model = "disc"`.
    pub disc_thickness: f64,
}

impl Default for ParcelTable {
    fn default() -> Self {
        ParcelTable {
            mass_model: MassModel::Sphere,
            disc_thickness: 750e-6,
        }
    }
}

/// `[contact]`: the normal spring-dashpot law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Contact {
    /// Normal stiffness k_n (N/m).
    pub k_n: f64,
    /// Coefficient of restitution e_p in (0, 1].
    pub restitution: f64,
    /// Clip the normal force at F ≥ 0 (no tension), with γ_n recalibrated so that a
    /// collision still rebounds with e_p (SPEC §3.2). Off by default.
    pub no_tension: bool,
}

impl Default for Contact {
    fn default() -> Self {
        Contact {
            k_n: 2.25e7,
            restitution: 0.6,
            no_tension: false,
        }
    }
}

/// `[numerics]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Numerics {
    /// Δt_DEM = dt_fraction × t_c of the lightest pair present.
    pub dt_fraction: f64,
    /// Neighbour-list skin (m): pairs within contact + skin are listed.
    pub skin: f64,
}

impl Default for Numerics {
    fn default() -> Self {
        Numerics {
            dt_fraction: 0.05,
            skin: 100e-6,
        }
    }
}

/// `[packing]`: the radius-expansion generator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PackingTable {
    /// Largest accepted overlap, relative to the smaller diameter of a pair.
    pub max_overlap: f64,
}

impl Default for PackingTable {
    fn default() -> Self {
        PackingTable { max_overlap: 0.01 }
    }
}

/// Ends of the column along x.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum XBoundary {
    /// Plane walls at x = 0 and x = length.
    Walls,
    /// Periodic along x too (a fully periodic box).
    Periodic,
}

/// `[boundary]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Boundary {
    pub x: XBoundary,
    /// Speed (m/s, towards +x) of the wall at x = 0 after packing: a piston.
    pub piston_speed: f64,
}

impl Default for Boundary {
    fn default() -> Self {
        Boundary {
            x: XBoundary::Walls,
            piston_speed: 0.0,
        }
    }
}

/// How the parcels start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Setup {
    /// A packing by radius expansion at the column's target fraction.
    Packing,
    /// Two parcels (d_min and d_max) head-on at the column centre, and a d_min parcel
    /// against the wall at x = 0, each approaching at `initial.speed`.
    Collision,
}

/// `[initial]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Initial {
    pub setup: Setup,
    /// Packing: random velocities of this magnitude (m/s), zero total momentum.
    /// Collision: the approach speed.
    pub speed: f64,
    /// Seed of diameters, positions and velocities.
    pub seed: u64,
}

impl Default for Initial {
    fn default() -> Self {
        Initial {
            setup: Setup::Packing,
            speed: 0.0,
            seed: 1,
        }
    }
}

/// `[time]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Time {
    /// Simulated time after the setup (s); 0 writes the packing only.
    pub t_end: f64,
}

impl Default for Time {
    fn default() -> Self {
        Time { t_end: 0.0 }
    }
}

/// `[output]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Output {
    /// Times (s) at which parcels, profiles and VTK are written (besides t = 0 and the end).
    pub times: Vec<f64>,
    /// Bin width of the span-averaged profiles (m).
    pub profile_dx: f64,
    /// Write `parcels.csv` (a large file for big packings).
    pub parcels: bool,
    /// Write `vtk/*.vtu` and `vtk/series.pvd`.
    pub vtk: bool,
    /// Write the PNG figures.
    pub plots: bool,
}

impl Default for Output {
    fn default() -> Self {
        Output {
            times: Vec::new(),
            profile_dx: 1e-3,
            parcels: true,
            vtk: true,
            plots: true,
        }
    }
}

impl DemCase {
    /// The packing target in the run's geometry: the 2D area fraction (Eq. 21 of φ0, or
    /// `column.phi_2d`) in 2D, φ0 in 3D.
    pub fn phi_target(&self) -> f64 {
        match (self.column.dimension, self.column.phi_2d) {
            (2, Some(phi)) => phi,
            (2, None) => theory::area_fraction_2d(self.column.phi0, self.column.knee),
            _ => self.column.phi0,
        }
    }

    /// The 3D-equivalent of a solid fraction in the run's geometry (Eq. 21 in 2D).
    pub fn phi_3d(&self, phi: f64) -> f64 {
        if self.column.dimension == 2 {
            1.0 - theory::porosity_3d_from_2d(1.0 - phi, self.column.knee)
        } else {
            phi
        }
    }
}

impl Validate for DemCase {
    fn validate(&self) -> Result<(), Invalid> {
        if self.name.trim().is_empty() {
            return Err(Invalid::new("name", "\"\"", "must not be empty"));
        }
        let c = &self.column;
        if !(c.dimension == 2 || c.dimension == 3) {
            return Err(Invalid::new(
                "column.dimension",
                c.dimension,
                "must be 2 or 3",
            ));
        }
        if c.span.len() != c.dimension - 1 {
            return Err(Invalid::new(
                "column.span",
                format!("{:?}", c.span),
                format!(
                    "must have {} entries in {}D ([y] in 2D, [y, z] in 3D)",
                    c.dimension - 1,
                    c.dimension
                ),
            ));
        }
        require_positive("column.d_min", c.d_min)?;
        require_positive("column.d_max", c.d_max)?;
        if c.d_min > c.d_max {
            return Err(Invalid::new(
                "column.d_min",
                c.d_min,
                format!("must not exceed column.d_max ({})", c.d_max),
            ));
        }
        let min_extent = MIN_EXTENT_IN_D_MAX * c.d_max;
        let extent_check = |key: &str, value: f64| {
            if value >= min_extent && value.is_finite() {
                Ok(())
            } else {
                Err(Invalid::new(
                    key,
                    value,
                    format!(
                        "must be at least {MIN_EXTENT_IN_D_MAX} column.d_max = {min_extent:e} m: \
                         the box must hold a few parcels across"
                    ),
                ))
            }
        };
        extent_check("column.length", c.length)?;
        for &s in &c.span {
            extent_check("column.span", s)?;
        }
        require_positive("column.d_p", c.d_p)?;
        require_positive("column.rho_p", c.rho_p)?;
        require_open("column.knee", c.knee, 0.0931, 0.5087)?;
        require_open("column.phi0", c.phi0, 0.0, 1.0)?;
        if let Some(phi) = c.phi_2d {
            require_open("column.phi_2d", phi, 0.0, 1.0)?;
            if c.dimension != 2 {
                return Err(Invalid::new(
                    "column.phi_2d",
                    phi,
                    "applies in 2D only (column.dimension = 2)",
                ));
            }
        }
        if self.initial.setup == Setup::Packing {
            let (limit, what) = if c.dimension == 2 {
                (
                    PHI_MAX_2D,
                    "frictionless polydisperse discs jam near 0.84 (2D area fraction)",
                )
            } else {
                (PHI_MAX_3D, "random close packing of spheres is about 0.64")
            };
            let target = self.phi_target();
            if target > limit {
                let key = if c.phi_2d.is_some() {
                    "column.phi_2d"
                } else {
                    "column.phi0"
                };
                let value = if c.phi_2d.is_some() { target } else { c.phi0 };
                return Err(Invalid::new(
                    key,
                    value,
                    format!(
                        "packing target {target:.4} is above what the packing can reach \
                         ({limit}): {what}"
                    ),
                ));
            }
        }
        if self.parcels.mass_model == MassModel::Disc && c.dimension != 2 {
            return Err(Invalid::new(
                "parcels.mass_model",
                "\"disc\"",
                "applies in 2D only; use \"sphere\"",
            ));
        }
        require_positive("parcels.disc_thickness", self.parcels.disc_thickness)?;
        require_positive("contact.k_n", self.contact.k_n)?;
        let e = self.contact.restitution;
        if !(e > 0.0 && e <= 1.0) {
            return Err(Invalid::new("contact.restitution", e, "must lie in (0, 1]"));
        }
        let n = &self.numerics;
        if !(n.dt_fraction > 0.0 && n.dt_fraction <= 0.2) {
            return Err(Invalid::new(
                "numerics.dt_fraction",
                n.dt_fraction,
                "must lie in (0, 0.2] (Δt as a fraction of the contact time)",
            ));
        }
        require_positive("numerics.skin", n.skin)?;
        if n.skin > c.d_max {
            return Err(Invalid::new(
                "numerics.skin",
                n.skin,
                format!("must not exceed column.d_max ({})", c.d_max),
            ));
        }
        let overlap = self.packing.max_overlap;
        if !(overlap > 0.0 && overlap <= 0.1) {
            return Err(Invalid::new(
                "packing.max_overlap",
                overlap,
                "must lie in (0, 0.1]",
            ));
        }
        let piston = self.boundary.piston_speed;
        if !(piston >= 0.0 && piston.is_finite()) {
            return Err(Invalid::new(
                "boundary.piston_speed",
                piston,
                "must be zero or positive (towards +x)",
            ));
        }
        if piston > 0.0 && self.boundary.x != XBoundary::Walls {
            return Err(Invalid::new(
                "boundary.piston_speed",
                piston,
                "needs boundary.x = \"walls\"",
            ));
        }
        if self.initial.setup == Setup::Collision && self.boundary.x != XBoundary::Walls {
            return Err(Invalid::new(
                "initial.setup",
                "\"collision\"",
                "needs boundary.x = \"walls\"",
            ));
        }
        let speed = self.initial.speed;
        if !(speed >= 0.0 && speed.is_finite()) {
            return Err(Invalid::new(
                "initial.speed",
                speed,
                "must be zero or positive",
            ));
        }
        if self.initial.setup == Setup::Collision && speed <= 0.0 {
            return Err(Invalid::new(
                "initial.speed",
                speed,
                "must be positive for initial.setup = \"collision\"",
            ));
        }
        let t_end = self.time.t_end;
        if !(t_end >= 0.0 && t_end.is_finite()) {
            return Err(Invalid::new(
                "time.t_end",
                t_end,
                "must be zero or positive",
            ));
        }
        for &t in &self.output.times {
            if !(t > 0.0 && t <= t_end) {
                return Err(Invalid::new(
                    "output.times",
                    t,
                    format!("each time must lie in (0, time.t_end = {t_end}]"),
                ));
            }
        }
        require_positive("output.profile_dx", self.output.profile_dx)
    }
}
