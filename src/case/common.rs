//! Tables that several models share: `[gas]`, `[shock]` and `[numerics]` (the bed of
//! parcels' tables are in [`super::bed`]).

use serde::{Deserialize, Serialize};

use super::keys::{self, Field, Slot, absent};
use super::table::table;
use super::{Invalid, num, require_positive};
use crate::gas::{ReconstructionKind, RiemannKind};

table! {
    /// `[gas]`: the ideal gas and the ambient state ahead of the shock (SI units); the
    /// defaults are air at the paper's ambient state (`data/constants.csv`).
    pub struct GasProperties {
        /// Ratio of specific heats γ.
        pub gamma: f64 = 1.4,
        /// Specific gas constant R (J/(kg K)).
        #[serde(rename = "R")]
        pub r_gas: f64 = 287.05,
        /// Dynamic viscosity μ (Pa s), constant (SPEC: no Sutherland law).
        pub mu: f64 = 1.81e-5,
        /// Ambient pressure P0 (Pa).
        #[serde(rename = "P0")]
        pub p0: f64 = 1.0e5,
        /// Ambient temperature T0 (K).
        #[serde(rename = "T0")]
        pub t0: f64 = 298.0,
    }
}

impl GasProperties {
    /// The checks of `[gas]`.
    pub fn validate(&self) -> Result<(), Invalid> {
        if !(self.gamma > 1.0 && self.gamma.is_finite()) {
            return Err(Invalid::new(
                "gas.gamma",
                num(self.gamma),
                "must be above 1",
            ));
        }
        if self.gamma > GAMMA_MAX {
            return Err(Invalid::new(
                "gas.gamma",
                num(self.gamma),
                "must not exceed 5/3: no ideal gas has more (a monatomic gas has 5/3)",
            ));
        }
        require_positive("gas.R", self.r_gas)?;
        require_positive("gas.mu", self.mu)?;
        require_positive("gas.P0", self.p0)?;
        let t0 = self.t0;
        if !(T_MIN..=T_MAX).contains(&t0) {
            return Err(Invalid::new(
                "gas.T0",
                num(t0),
                format!(
                    "must lie in [{T_MIN}, {T_MAX}] K: air liquefies below about {T_MIN} K, and \
                     above {T_MAX} K vibrational excitation and dissociation change γ"
                ),
            ));
        }
        Ok(())
    }

    /// The checks of a shock of Mach `mach` (named `key`) into this gas: above 1, and weak
    /// enough that the gas behind its reflection (Eq. 26's T_r) stays an ideal gas of
    /// constant γ, below [`T_MAX`].
    pub fn require_mach(&self, key: &str, mach: f64) -> Result<(), Invalid> {
        if !(mach > 1.0 && mach.is_finite()) {
            return Err(Invalid::new(key, num(mach), "must be above 1 (a shock)"));
        }
        let reflected = |m: f64| crate::theory::reflected_temperature(m, self.gamma, self.t0);
        let t_r = reflected(mach);
        if t_r <= T_MAX {
            return Ok(());
        }
        // T_r grows with the Mach number: bisect for the largest one allowed
        let (lo, _) = crate::numerics::bisect(1.0, mach.min(1e3), 100, |m| reflected(m) > T_MAX);
        Err(Invalid::new(
            key,
            num(mach),
            format!(
                "the gas behind the reflected shock would reach T_r = {t_r:.3e} K (Eq 26); an \
                 ideal gas of constant γ = {} holds below {T_MAX} K (vibrational excitation and \
                 dissociation above), so from gas.T0 = {} K the Mach number must be at most \
                 {lo:.2}",
                num(self.gamma),
                num(self.t0)
            ),
        ))
    }
}

/// Largest ratio of specific heats of an ideal gas (monatomic).
pub const GAMMA_MAX: f64 = 5.0 / 3.0;
/// Lowest ambient temperature (K): air liquefies near 80 K at 1 bar.
pub const T_MIN: f64 = 80.0;
/// Highest gas temperature the ideal gas of constant γ stands for (K): above it the
/// vibrational modes of N2 and O2 and the dissociation of O2 change γ.
pub const T_MAX: f64 = 2000.0;

/// The check of a `[time]` that runs `steps` gas steps, or to `t_end` where not given.
pub(super) fn require_steps_or_end(steps: Option<u64>, t_end: f64) -> Result<(), Invalid> {
    match steps {
        Some(0) => Err(Invalid::new("time.steps", 0, "must be at least 1")),
        Some(_) => Ok(()),
        None => require_positive("time.t_end", t_end),
    }
}

/// A model with a `[shock]` table.
pub trait ShockModel {
    /// `shock.offset`: `T` in the coupled model, which starts the shock in its gas,
    /// [`keys::Absent`] in the infiltration model, which is given the face pressure only.
    type Coupled<T: Field>: Slot<T>;
}

/// The keys of [`ShockModel::Coupled`].
const SHOCK_COUPLED_KEYS: &[&str] = &["offset"];

/// `[shock]`: the incident shock and the face pressure it holds at the column.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields, default, bound = "")]
pub struct Shock<M: ShockModel> {
    /// Mach number of the incident shock M_s.
    pub mach: f64,
    /// Table 1's measured pressure at the column face (bar), which scales θ and the Eq
    /// 14/15/24 predictions; Eq. 16's P5 when absent.
    #[serde(rename = "P_r_bar", skip_serializing_if = "Option::is_none")]
    pub p_r_bar: Option<f64>,
    /// CMP-PIC: distance of the initial shock upstream of the column face (m).
    #[serde(skip_serializing_if = "absent::<f64, _>")]
    pub offset: M::Coupled<f64>,
}

impl<M: ShockModel> Default for Shock<M> {
    fn default() -> Self {
        Shock {
            mach: 1.56,
            p_r_bar: Some(6.03),
            offset: Slot::new(5e-3),
        }
    }
}

keys::model_table!(
    Shock<M: ShockModel>,
    keys::lacking::<f64, M::Coupled<f64>>(SHOCK_COUPLED_KEYS).to_vec()
);

impl<M: ShockModel> Shock<M> {
    /// The face pressure P_r (Pa): Table 1's measured value, or Eq. 16's P5.
    pub fn face_pressure(&self, gas: &GasProperties) -> f64 {
        match self.p_r_bar {
            Some(bar) => bar * 1e5,
            None => crate::theory::reflected_pressure(self.mach, gas.gamma, gas.p0),
        }
    }

    /// The checks of the keys both models have, the face pressure against `gas.P0`.
    pub(super) fn validate(&self, gas: &GasProperties) -> Result<(), Invalid> {
        gas.require_mach("shock.mach", self.mach)?;
        if let Some(bar) = self.p_r_bar
            && !(bar * 1e5 > gas.p0 && bar.is_finite())
        {
            return Err(Invalid::new(
                "shock.P_r_bar",
                num(bar),
                format!("must be above gas.P0 ({} bar)", gas.p0 / 1e5),
            ));
        }
        Ok(())
    }
}

/// A model with a `[numerics]` table of the gas solver's or the DEM's keys (or both).
pub trait NumericsModel {
    /// `reconstruction`, `riemann`, `cfl`: `T` in the models with a gas, else
    /// [`keys::Absent`].
    type Gas<T: Field>: Slot<T>;
    /// `dt_fraction`, `skin`: `T` in the models with parcels, else [`keys::Absent`].
    type Dem<T: Field>: Slot<T>;
}

/// The keys of [`NumericsModel::Gas`].
const GAS_KEYS: &[&str] = &["reconstruction", "riemann", "cfl"];
/// The keys of [`NumericsModel::Dem`].
const DEM_KEYS: &[&str] = &["dt_fraction", "skin"];

impl Field for ReconstructionKind {}
impl Field for RiemannKind {}

/// `[numerics]`: the gas solver's and the DEM's choices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields, default, bound = "")]
pub struct Numerics<M: NumericsModel> {
    /// Reconstruction of the gas's face states.
    #[serde(skip_serializing_if = "absent::<ReconstructionKind, _>")]
    pub reconstruction: M::Gas<ReconstructionKind>,
    /// Approximate Riemann solver of the gas's face fluxes.
    #[serde(skip_serializing_if = "absent::<RiemannKind, _>")]
    pub riemann: M::Gas<RiemannKind>,
    /// Courant number of the gas step in (0, 1].
    #[serde(skip_serializing_if = "absent::<f64, _>")]
    pub cfl: M::Gas<f64>,
    /// Δt_DEM = dt_fraction × t_c of the lightest pair present.
    #[serde(skip_serializing_if = "absent::<f64, _>")]
    pub dt_fraction: M::Dem<f64>,
    /// Neighbour-list skin (m): pairs within contact + skin are listed.
    #[serde(skip_serializing_if = "absent::<f64, _>")]
    pub skin: M::Dem<f64>,
}

impl<M: NumericsModel> Default for Numerics<M> {
    fn default() -> Self {
        Numerics {
            reconstruction: Slot::new(ReconstructionKind::Weno5),
            riemann: Slot::new(RiemannKind::Hll),
            cfl: Slot::new(0.5),
            dt_fraction: Slot::new(0.05),
            skin: Slot::new(100e-6),
        }
    }
}

keys::model_table!(Numerics<M: NumericsModel>, {
    let mut lacking = keys::lacking::<f64, M::Gas<f64>>(GAS_KEYS).to_vec();
    lacking.extend(keys::lacking::<f64, M::Dem<f64>>(DEM_KEYS));
    lacking
});

impl<M: NumericsModel> Numerics<M> {
    /// The check of the gas solver's keys.
    pub(super) fn validate_gas(&self) -> Result<(), Invalid> {
        match self.cfl.get() {
            Some(&cfl) if !(cfl > 0.0 && cfl <= 1.0) => {
                Err(Invalid::new("numerics.cfl", num(cfl), "must lie in (0, 1]"))
            }
            _ => Ok(()),
        }
    }

    /// The checks of the DEM's keys, the skin against the largest parcel diameter `d_max`.
    pub(super) fn validate_dem(&self, d_max: f64) -> Result<(), Invalid> {
        if let Some(&fraction) = self.dt_fraction.get()
            && !(fraction > 0.0 && fraction <= 0.2)
        {
            return Err(Invalid::new(
                "numerics.dt_fraction",
                fraction,
                "must lie in (0, 0.2] (Δt as a fraction of the contact time)",
            ));
        }
        if let Some(&skin) = self.skin.get() {
            require_positive("numerics.skin", skin)?;
            if skin > d_max {
                return Err(Invalid::new(
                    "numerics.skin",
                    skin,
                    format!("must not exceed column.d_max ({d_max})"),
                ));
            }
        }
        Ok(())
    }
}
