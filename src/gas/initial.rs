//! Initial conditions: Riemann problem, planar moving shock (Rankine-Hugoniot), smooth density
//! wave, uniform state.

use super::eos::IdealGas;
use super::law::Primitive;

/// A 1D gas state along x (density, velocity, pressure).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slab {
    /// Density (kg/m³).
    pub rho: f64,
    /// Velocity along x (m/s).
    pub u: f64,
    /// Pressure (Pa).
    pub p: f64,
}

impl Slab {
    /// As a `D`-dimensional primitive state moving along x.
    pub fn primitive<const D: usize>(&self) -> Primitive<D> {
        let mut u = [0.0; D];
        u[0] = self.u;
        Primitive {
            rho: self.rho,
            u,
            p: self.p,
        }
    }
}

/// The state behind a normal shock of Mach number `mach` moving towards +x into `ahead` at
/// rest (Rankine-Hugoniot; lab frame).
pub fn post_shock(gas: &IdealGas, mach: f64, ahead: Slab) -> Slab {
    let g = gas.gamma;
    let m2 = mach * mach;
    let c = gas.sound_speed(ahead.rho, ahead.p);
    let p = ahead.p * (1.0 + 2.0 * g / (g + 1.0) * (m2 - 1.0));
    let rho = ahead.rho * (g + 1.0) * m2 / ((g - 1.0) * m2 + 2.0);
    Slab {
        rho,
        u: ahead.u + mach * c * (1.0 - ahead.rho / rho),
        p,
    }
}

/// An initial condition, planar along x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Initial {
    /// `left` for x < position, `right` beyond.
    Riemann {
        /// State for x < position.
        left: Slab,
        /// State for x ≥ position.
        right: Slab,
        /// Initial discontinuity (m).
        position: f64,
    },
    /// `ρ = ρ0 (1 + A sin(2π (x − x0) / λ))` with uniform u and p.
    DensityWave {
        /// Mean state.
        mean: Slab,
        /// Relative amplitude A.
        amplitude: f64,
        /// Wavelength λ (m).
        wavelength: f64,
        /// Phase origin x0 (m).
        origin: f64,
    },
    /// The same state everywhere.
    Uniform(Slab),
}

impl Initial {
    /// State at x (m).
    pub fn at(&self, x: f64) -> Slab {
        match *self {
            Initial::Riemann {
                left,
                right,
                position,
            } => {
                if x < position {
                    left
                } else {
                    right
                }
            }
            Initial::DensityWave {
                mean,
                amplitude,
                wavelength,
                origin,
            } => Slab {
                rho: mean.rho
                    * (1.0
                        + amplitude
                            * (2.0 * std::f64::consts::PI * (x - origin) / wavelength).sin()),
                ..mean
            },
            Initial::Uniform(s) => s,
        }
    }

    /// Exact cell average of the density wave over `[a, b]` (other conditions: midpoint value).
    pub fn cell_average(&self, a: f64, b: f64) -> Slab {
        match *self {
            Initial::DensityWave {
                mean,
                amplitude,
                wavelength,
                origin,
            } => {
                let k = 2.0 * std::f64::consts::PI / wavelength;
                let integral =
                    (b - a) - amplitude / k * ((k * (b - origin)).cos() - (k * (a - origin)).cos());
                Slab {
                    rho: mean.rho * integral / (b - a),
                    ..mean
                }
            }
            _ => self.at(0.5 * (a + b)),
        }
    }
}
