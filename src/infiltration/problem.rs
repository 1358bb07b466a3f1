//! The infiltration problem in solver units, derived once from a validated case.

use crate::case::InfiltrationCase;
use crate::case::infiltration::Advection;
use crate::theory;

use super::front::{Front, WIDTH_5_95_PER_ERF_PARAMETER};

/// Everything the schemes need: grid, gas, boundary pressures and the front (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub length: f64,
    /// Number of node intervals; nodes x_i = i Δx, i = 0..=intervals.
    pub intervals: usize,
    pub dx: f64,
    /// Ambient pressure P0, also the downstream boundary value P(L).
    pub p0: f64,
    /// Face pressure P_r, the upstream boundary value P(0).
    pub p_r: f64,
    pub mu: f64,
    /// Real particle diameter d_p for Eq. 13.
    pub d_p: f64,
    pub front: Front,
    /// +1 for the corrected advection sign (SPEC §2), −1 for the paper's printed sign.
    pub advection_sign: f64,
}

impl Problem {
    pub fn from_case(case: &InfiltrationCase) -> Problem {
        let c = &case.column;
        let p_r = case.face_pressure();
        let erf_width = case.front.width / WIDTH_5_95_PER_ERF_PARAMETER;
        let front = if c.rigid {
            Front::rigid(1.0 - c.phi0, erf_width)
        } else {
            let u = theory::compacted_velocity(p_r, case.gas.p0, c.rho_p, c.phi0, c.phi_comp);
            let v = theory::compaction_front_speed(p_r, case.gas.p0, c.rho_p, c.phi0, c.phi_comp);
            Front {
                porosity_compacted: 1.0 - c.phi_comp,
                porosity_initial: 1.0 - c.phi0,
                compacted_velocity: u,
                relative_speed: v - u,
                erf_width,
            }
        };
        Problem {
            length: c.length,
            intervals: case.intervals(),
            dx: c.length / case.intervals() as f64,
            p0: case.gas.p0,
            p_r,
            mu: case.gas.mu,
            d_p: c.d_p,
            front,
            advection_sign: match case.numerics.advection {
                Advection::Corrected => 1.0,
                Advection::AsPrinted => -1.0,
            },
        }
    }

    /// Node positions.
    pub fn x(&self, i: usize) -> f64 {
        i as f64 * self.dx
    }

    /// Eq. 13 at porosity ε.
    pub fn permeability(&self, porosity: f64) -> f64 {
        theory::permeability(porosity, self.d_p)
    }

    /// Scaled pressure θ = (P − P0)/(P_r − P0).
    pub fn theta(&self, p: f64) -> f64 {
        (p - self.p0) / (self.p_r - self.p0)
    }
}
