//! The schema of `model = "infiltration"` (SPEC §2): the single-phase gas infiltration model.

use serde::{Deserialize, Serialize};

use super::common::{GasProperties, Shock, ShockModel};
use super::keys::{Absent, Field};
use super::table::{keyword, table};
use super::{Invalid, Validate, num, require_name, require_open, require_positive};
use crate::infiltration::Scheme;

/// A complete infiltration case; every table has the documented defaults (Appendix A, C-1.56-0.5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InfiltrationCase {
    /// The case's name (the output folder's, by default).
    pub name: String,
    /// `"infiltration"`.
    pub model: String,
    /// `[gas]`.
    #[serde(default)]
    pub gas: GasProperties,
    /// `[shock]`: the shock's Mach number and the face pressure.
    #[serde(default)]
    pub shock: Shock<InfiltrationCase>,
    /// `[column]`.
    #[serde(default)]
    pub column: Column,
    /// `[front]`.
    #[serde(default)]
    pub front: Front,
    /// `[numerics]`.
    #[serde(default)]
    pub numerics: Numerics,
    /// `[time]`.
    #[serde(default)]
    pub time: Time,
    /// `[output]`.
    #[serde(default)]
    pub output: Output,
}

impl ShockModel for InfiltrationCase {
    type Coupled<T: Field> = Absent;
}

table! {
    /// `[column]`: the granular column (3D-equivalent volume fractions).
    pub struct Column {
        /// Column length L (m).
        pub length: f64 = 0.5,
        /// Initial solid volume fraction φ0.
        pub phi0: f64 = 0.5,
        /// Solid volume fraction behind the compaction front φc.
        pub phi_comp: f64 = 0.676,
        /// Real particle diameter d_p (m), for Eq. 13.
        pub d_p: f64 = 100e-6,
        /// Particle material density ρ_p (kg/m³).
        pub rho_p: f64 = 2500.0,
        /// A rigid skeleton: no compaction, ε = 1 − φ0 everywhere, u_p = 0.
        pub rigid: bool = false,
    }
}

table! {
    /// `[front]`: the compaction front's profile (Eqs. A7-A8).
    pub struct Front {
        /// The 5-95 % width of the front (m); the erf parameter is width / 0.5815.
        pub width: f64 = 1.53e-3,
    }
}

keyword! {
    /// Sign of the particle-advection term of Eq. 12.
    pub enum Advection {
        /// `−∂x[εP(u_p − u_comp)]`, derived in docs/physics.md (SPEC §2).
        Corrected,
        /// `+∂x[εP(u_p − u_comp)]` as the paper prints it (Eqs 12, A1, A2, A9): gives no plateau.
        AsPrinted,
    }
}

table! {
    /// `[numerics]`.
    pub struct Numerics {
        /// Time integration scheme.
        pub scheme: Scheme = Scheme::Explicit,
        /// Node spacing Δx (m); must divide the column length.
        pub dx: f64 = 1e-3,
        /// Time step Δt (s).
        pub dt: f64 = 1e-7,
        /// Explicit scheme: halve Δt when the stability limit is exceeded instead of refusing.
        pub adaptive: bool = false,
        /// Sign of the particle-advection term.
        pub advection: Advection = Advection::Corrected,
        /// Implicit scheme: Newton stops when the update is below this fraction of P_r.
        pub newton_tolerance: f64 = 1e-10,
    }
}

table! {
    /// `[time]`.
    pub struct Time {
        /// End time (s).
        pub t_end: f64 = 12e-3,
    }
}

table! {
    /// `[output]`.
    pub struct Output {
        /// Times (s) at which `profiles.csv` records the whole column.
        pub times: Vec<f64> = vec![1e-3, 2e-3, 4e-3, 8e-3, 12e-3],
        /// Interval (s) between rows of `history.csv`.
        pub history_interval: f64 = 1e-5,
        /// Write the PNG figures.
        pub plots: bool = true,
    }
}

impl InfiltrationCase {
    /// The face pressure P_r (Pa): Table 1's measured value, or Eq. 16's P5.
    pub fn face_pressure(&self) -> f64 {
        self.shock.face_pressure(&self.gas)
    }

    /// What the closed-form theory needs, with this case's gas and column.
    pub fn theory_inputs(&self) -> crate::theory::TheoryInputs {
        crate::theory::TheoryInputs {
            mach: self.shock.mach,
            p_r: self.face_pressure(),
            phi0: self.column.phi0,
            phi_comp: self.column.phi_comp,
            constants: crate::theory::PaperConstants {
                p0: self.gas.p0,
                t0: self.gas.t0,
                gamma: self.gas.gamma,
                mu: self.gas.mu,
                d_p: self.column.d_p,
                rho_p: self.column.rho_p,
                length: self.column.length,
            },
        }
    }

    /// Number of node intervals L/Δx.
    pub fn intervals(&self) -> usize {
        (self.column.length / self.numerics.dx).round() as usize
    }
}

impl Column {
    fn validate(&self) -> Result<(), Invalid> {
        require_positive("column.length", self.length)?;
        require_open("column.phi0", self.phi0, 0.0, 1.0)?;
        require_open("column.phi_comp", self.phi_comp, 0.0, 1.0)?;
        if !self.rigid && self.phi0 >= self.phi_comp {
            return Err(Invalid::new(
                "column.phi0",
                self.phi0,
                format!("must be below column.phi_comp ({})", self.phi_comp),
            ));
        }
        require_positive("column.d_p", self.d_p)?;
        require_positive("column.rho_p", self.rho_p)
    }
}

impl Numerics {
    /// The checks of `[numerics]` on `column` with its `front`.
    fn validate(&self, column: &Column, front: &Front) -> Result<(), Invalid> {
        require_positive("numerics.dx", self.dx)?;
        require_positive("numerics.dt", self.dt)?;
        let dx = self.dx;
        let intervals = column.length / dx;
        if intervals < 4.0 {
            return Err(Invalid::new(
                "numerics.dx",
                num(dx),
                format!(
                    "must give at least 4 intervals over column.length ({})",
                    column.length
                ),
            ));
        }
        if (intervals - intervals.round()).abs() > 1e-6 * intervals {
            return Err(Invalid::new(
                "numerics.dx",
                num(dx),
                format!(
                    "must divide column.length ({}) into whole intervals",
                    column.length
                ),
            ));
        }
        if !column.rigid && dx > front.width {
            return Err(Invalid::new(
                "numerics.dx",
                num(dx),
                format!(
                    "too coarse to resolve the front: must not exceed front.width ({})",
                    front.width
                ),
            ));
        }
        require_positive("numerics.newton_tolerance", self.newton_tolerance)
    }
}

impl Validate for InfiltrationCase {
    fn validate(&self) -> Result<(), Invalid> {
        require_name(&self.name)?;
        self.gas.validate()?;
        self.shock.validate(&self.gas)?;
        self.column.validate()?;
        require_positive("front.width", self.front.width)?;
        self.numerics.validate(&self.column, &self.front)?;
        let t_end = self.time.t_end;
        require_positive("time.t_end", t_end)?;
        for &t in &self.output.times {
            if !(t > 0.0 && t <= t_end) {
                return Err(Invalid::new(
                    "output.times",
                    num(t),
                    format!("each time must lie in (0, time.t_end = {t_end}]"),
                ));
            }
        }
        require_positive("output.history_interval", self.output.history_interval)
    }
}
