//! The tables of a bed of DEM parcels, shared by the models that pack one (`dem`,
//! `cmp-pic`): `[column]`, `[parcels]`, `[contact]`, `[packing]` and the DEM keys of
//! `[numerics]`, their checks, and the solver values they give.

use serde::{Deserialize, Serialize};

use super::common::{Numerics, NumericsModel};
use super::keys::{self, Field, Slot, absent};
use super::table::keyword;
use super::{Invalid, num, require_open, require_positive};
use crate::parcels::packing::PackingSpec;
use crate::parcels::{self, ContactLaw};
use crate::theory;

/// Highest 2D area fraction a packing is attempted at: frictionless polydisperse discs jam
/// near 0.84 (SPEC §1); the radius expansion reaches 0.8375 with overlaps below 1 % (so
/// Table 1's φ0 = 0.625 and 0.65, 2D 0.8421 and 0.8561, cannot be packed in 2D).
pub const PHI_MAX_2D: f64 = 0.84;
/// Highest 3D volume fraction a packing is attempted at with overlaps of 1 %: frictionless
/// spheres of diameters uniform in [0.4, 0.75] mm jam near random close packing, the
/// radius expansion stalling at 0.641 (docs/physics.md §3.2).
pub const PHI_MAX_3D: f64 = 0.64;
/// Highest 3D volume fraction at all, packed compressed: above [`PHI_MAX_3D`] the spheres
/// must overlap more, `packing.max_overlap` ≥ [`COMPRESSED_OVERLAP`] (Table 1's densest
/// φ0 = 0.65 packs with overlaps up to 2.4 % at a tolerance of 3 %).
pub const PHI_MAX_3D_COMPRESSED: f64 = 0.65;
/// Smallest `packing.max_overlap` that packs 3D targets above [`PHI_MAX_3D`] (0.65 reaches
/// its target at 2 %, its largest overlap at the limit).
pub const COMPRESSED_OVERLAP: f64 = 0.02;
/// A box must be at least this many largest diameters long on every axis (periodic images
/// must be unambiguous and a column must hold parcels).
pub const MIN_EXTENT_IN_D_MAX: f64 = 3.0;

/// Largest overlap, relative to the smallest diameter, that an impact may reach for the
/// DEM to resolve it: a tenth of the overlap at which a run stops as unstable
/// (`parcels::verlet::UNSTABLE_OVERLAP_REL`, 0.5), so that a contact spans many steps of
/// small overlap as the spring-dashpot law assumes.
pub const IMPACT_OVERLAP_MAX: f64 = 0.05;

/// A model whose `[column]` is a bed of DEM parcels.
pub trait ColumnModel {
    /// `column.upstream` and `column.phi_comp`: `T` in the coupled model, which has a gas
    /// region ahead of the column and Table 1's predictions, [`keys::Absent`] otherwise.
    type Coupled<T: Field>: Slot<T>;
    /// Default column length (m).
    const LENGTH: f64;
    /// Default width across (m) of the default 2D box.
    const SPAN: f64;
}

/// The keys of [`ColumnModel::Coupled`].
const COUPLED_KEYS: &[&str] = &["upstream", "phi_comp"];

/// `[column]`: geometry, target fraction, the parcel size distribution and the material.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields, default, bound = "")]
pub struct Column<M: ColumnModel> {
    /// 2 (discs in the plane) or 3 (spheres).
    pub dimension: usize,
    /// Column length L along x (m).
    pub length: f64,
    /// CMP-PIC: gas region upstream of the column face (m).
    #[serde(skip_serializing_if = "absent::<f64, _>")]
    pub upstream: M::Coupled<f64>,
    /// Width across, periodic: `[y]` in 2D, `[y, z]` in 3D (m).
    pub span: Vec<f64>,
    /// 3D-equivalent solid fraction φ0; in 2D the packing target is Eq. 21's image of it.
    pub phi0: f64,
    /// Explicit 2D area fraction target, instead of the Eq. 21 image of `phi0` (benchmarks).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phi_2d: Option<f64>,
    /// CMP-PIC: Table 1's compacted fraction φc (3D), for the predictions beside the
    /// measured φ_comp.
    #[serde(skip_serializing_if = "absent::<f64, _>")]
    pub phi_comp: M::Coupled<f64>,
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

impl<M: ColumnModel> Default for Column<M> {
    fn default() -> Self {
        Column {
            dimension: 2,
            length: M::LENGTH,
            upstream: Slot::new(0.02),
            span: vec![M::SPAN],
            phi0: 0.5,
            phi_2d: None,
            phi_comp: Slot::new(0.676),
            d_min: 400e-6,
            d_max: 750e-6,
            d_p: 100e-6,
            rho_p: 2500.0,
            knee: theory::DEFAULT_KNEE_2D,
        }
    }
}

keys::model_table!(
    Column<M: ColumnModel>,
    keys::lacking::<f64, M::Coupled<f64>>(COUPLED_KEYS).to_vec()
);

impl<M: ColumnModel> Column<M> {
    /// The packing target in the run's geometry: the 2D area fraction (Eq. 21 of φ0, or
    /// `column.phi_2d`) in 2D, φ0 in 3D.
    pub fn phi_target(&self) -> f64 {
        match (self.dimension, self.phi_2d) {
            (2, Some(phi)) => phi,
            (2, None) => theory::area_fraction_2d(self.phi0, self.knee),
            _ => self.phi0,
        }
    }

    /// The 3D-equivalent of a solid fraction in the run's geometry (Eq. 21 in 2D).
    pub fn phi_3d(&self, phi: f64) -> f64 {
        if self.dimension == 2 {
            1.0 - theory::porosity_3d_from_2d(1.0 - phi, self.knee)
        } else {
            phi
        }
    }

    /// The key that sets the packing target and its value as written: `column.phi_2d`
    /// where given, `column.phi0` otherwise (what a message about the target names).
    pub fn target_key(&self) -> (&'static str, f64) {
        match self.phi_2d {
            Some(phi) => ("column.phi_2d", phi),
            None => ("column.phi0", self.phi0),
        }
    }

    /// The box of the column: length along x, then the span.
    pub fn extent<const D: usize>(&self) -> [f64; D] {
        std::array::from_fn(|k| {
            if k == 0 {
                self.length
            } else {
                self.span[k - 1]
            }
        })
    }

    /// The checks of the keys every parcel model has.
    fn validate(&self) -> Result<(), Invalid> {
        if !(self.dimension == 2 || self.dimension == 3) {
            return Err(Invalid::new(
                "column.dimension",
                self.dimension,
                "must be 2 or 3",
            ));
        }
        if self.span.len() != self.dimension - 1 {
            return Err(Invalid::new(
                "column.span",
                format!("{:?}", self.span),
                format!(
                    "must have {} entries in {}D ([y] in 2D, [y, z] in 3D)",
                    self.dimension - 1,
                    self.dimension
                ),
            ));
        }
        require_positive("column.d_min", self.d_min)?;
        require_positive("column.d_max", self.d_max)?;
        if self.d_min > self.d_max {
            return Err(Invalid::new(
                "column.d_min",
                self.d_min,
                format!("must not exceed column.d_max ({})", self.d_max),
            ));
        }
        self.validate_extent()?;
        require_positive("column.d_p", self.d_p)?;
        require_positive("column.rho_p", self.rho_p)?;
        require_open("column.knee", self.knee, 0.0931, 0.5087)?;
        require_open("column.phi0", self.phi0, 0.0, 1.0)?;
        if let Some(phi) = self.phi_2d {
            require_open("column.phi_2d", phi, 0.0, 1.0)?;
            if self.dimension != 2 {
                return Err(Invalid::new(
                    "column.phi_2d",
                    phi,
                    "applies in 2D only (column.dimension = 2)",
                ));
            }
        }
        Ok(())
    }

    /// Length and span hold a few parcels across.
    fn validate_extent(&self) -> Result<(), Invalid> {
        let min_extent = MIN_EXTENT_IN_D_MAX * self.d_max;
        let check = |key: &str, value: f64| {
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
        check("column.length", self.length)?;
        self.span.iter().try_for_each(|&s| check("column.span", s))
    }

    /// The packing target is one the radius expansion can reach with overlaps up to
    /// `max_overlap` (relative to the smaller diameter).
    fn validate_target(&self, max_overlap: f64) -> Result<(), Invalid> {
        let target = self.phi_target();
        let (key, value) = self.target_key();
        let refuse = |allowed: String| Err(Invalid::new(key, value, allowed));
        if self.dimension == 2 {
            if target > PHI_MAX_2D {
                return refuse(format!(
                    "packing target {target:.4} is above what the packing can reach \
                     ({PHI_MAX_2D}): frictionless polydisperse discs jam near 0.84 (2D area \
                     fraction)"
                ));
            }
        } else if target > PHI_MAX_3D_COMPRESSED {
            return refuse(format!(
                "packing target {target:.4} is above what the packing can reach \
                 ({PHI_MAX_3D_COMPRESSED}): frictionless spheres jam near random close packing"
            ));
        } else if target > PHI_MAX_3D && max_overlap < COMPRESSED_OVERLAP {
            return refuse(format!(
                "packing target {target:.4} is above the {PHI_MAX_3D} where spheres jam with \
                 overlaps of packing.max_overlap = {max_overlap}: set packing.max_overlap to at \
                 least {COMPRESSED_OVERLAP} (a compressed bed) or lower the target"
            ));
        }
        Ok(())
    }
}

keyword! {
    /// How a parcel's mass follows from its diameter (`parcels.mass_model`); the solver's
    /// [`parcels::MassModel`] with the thickness is [`ParcelTable::model`].
    pub enum MassModel {
        /// ρ_p π d³/6 (the paper's parcels are spheres).
        Sphere,
        /// ρ_p π d²/4 · h with h = `parcels.disc_thickness` (2D only).
        Disc,
    }
}

/// `[parcels]`: what a parcel weighs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ParcelTable {
    /// How a parcel's mass follows from its diameter.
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

impl ParcelTable {
    /// The solver's mass model of these keys.
    pub fn model(&self) -> parcels::MassModel {
        match self.mass_model {
            MassModel::Sphere => parcels::MassModel::Sphere,
            MassModel::Disc => parcels::MassModel::Disc {
                thickness: self.disc_thickness,
            },
        }
    }

    /// The checks of `[parcels]` in a column of `dimension`.
    fn validate(&self, dimension: usize) -> Result<(), Invalid> {
        if self.mass_model == MassModel::Disc && dimension != 2 {
            return Err(Invalid::new(
                "parcels.mass_model",
                "\"disc\"",
                "applies in 2D only; use \"sphere\"",
            ));
        }
        require_positive("parcels.disc_thickness", self.disc_thickness)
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

impl Contact {
    /// The solver's contact law of these keys.
    pub fn law(&self) -> ContactLaw {
        if self.no_tension {
            ContactLaw::without_tension(self.k_n, self.restitution)
        } else {
            ContactLaw::new(self.k_n, self.restitution)
        }
    }

    fn validate(&self) -> Result<(), Invalid> {
        require_positive("contact.k_n", self.k_n)?;
        let e = self.restitution;
        if !(e > 0.0 && e <= 1.0) {
            return Err(Invalid::new("contact.restitution", e, "must lie in (0, 1]"));
        }
        Ok(())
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

impl PackingTable {
    fn validate(&self) -> Result<(), Invalid> {
        let overlap = self.max_overlap;
        if !(overlap > 0.0 && overlap <= 0.1) {
            return Err(Invalid::new(
                "packing.max_overlap",
                overlap,
                "must lie in (0, 0.1]",
            ));
        }
        Ok(())
    }
}

/// The tables a bed of parcels is built from, as a DEM or a CMP-PIC case holds them: what
/// the packing set-up and the DEM stepper read.
#[derive(Debug, Clone, Copy)]
pub struct Bed<'a, M: ColumnModel + NumericsModel> {
    /// `[column]`.
    pub column: &'a Column<M>,
    /// `[parcels]`.
    pub parcels: &'a ParcelTable,
    /// `[contact]`.
    pub contact: &'a Contact,
    /// `[numerics]` (its DEM keys).
    pub numerics: &'a Numerics<M>,
    /// `[packing]`.
    pub packing: &'a PackingTable,
    /// Whether the box is periodic along x too (it always is across).
    pub periodic_x: bool,
    /// Seed of diameters, positions and velocities.
    pub seed: u64,
}

impl<M: ColumnModel + NumericsModel> Bed<'_, M> {
    /// The periodic axes of the box.
    pub fn periodic<const D: usize>(&self) -> [bool; D] {
        std::array::from_fn(|k| k > 0 || self.periodic_x)
    }

    /// What the radius-expansion generator packs: the column's box at its target fraction.
    pub fn packing_spec<const D: usize>(&self) -> PackingSpec<D> {
        let c = self.column;
        PackingSpec {
            extent: c.extent(),
            periodic: self.periodic(),
            phi_target: c.phi_target(),
            d_min: c.d_min,
            d_max: c.d_max,
            rho_p: c.rho_p,
            mass_model: self.parcels.model(),
            particle_diameter: c.d_p,
            stiffness: self.contact.k_n,
            max_overlap_rel: self.packing.max_overlap,
            seed: self.seed,
        }
    }

    /// The check that contacts are stiff enough for the two lightest parcels meeting at
    /// `speed` (m/s; `cause` says what sets it): the largest overlap of such an impact,
    /// v sqrt(m*/k_n), stays below [`IMPACT_OVERLAP_MAX`] of `column.d_min`.
    pub(super) fn validate_impact(&self, speed: f64, cause: &str) -> Result<(), Invalid> {
        let c = self.column;
        let reduced_mass = 0.5 * self.parcels.model().mass(c.d_min, c.rho_p);
        let k_n = self.contact.k_n;
        let overlap = speed * (reduced_mass / k_n).sqrt() / c.d_min;
        if overlap <= IMPACT_OVERLAP_MAX {
            return Ok(());
        }
        let needed = reduced_mass * (speed / (IMPACT_OVERLAP_MAX * c.d_min)).powi(2);
        Err(Invalid::new(
            "contact.k_n",
            num(k_n),
            format!(
                "too soft for the DEM to resolve the impacts: parcels meeting at {speed:.1} m/s \
                 ({cause}) would overlap by {overlap:.2} of column.d_min (v sqrt(m*/k_n)), above \
                 the {IMPACT_OVERLAP_MAX} the contact law resolves; contact.k_n must be at least \
                 {needed:.3e} N/m (or the parcels driven less hard)"
            ),
        ))
    }

    /// The checks of the shared tables, in their order; `packed`: the parcels start as a
    /// packing (so its target must be reachable).
    pub(super) fn validate(&self, packed: bool) -> Result<(), Invalid> {
        self.column.validate()?;
        if packed {
            self.column.validate_target(self.packing.max_overlap)?;
        }
        self.parcels.validate(self.column.dimension)?;
        self.contact.validate()?;
        self.numerics.validate_dem(self.column.d_max)?;
        self.packing.validate()
    }
}
