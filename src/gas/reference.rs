//! Exact solutions a gas run is compared with: Riemann problems (Toro), a planar shock
//! and its reflection from a wall (Eqs 16 and 26), an advected density wave.

use super::exact_riemann::ExactRiemann;
use super::initial::{Initial, Slab};
use super::law::Primitive;

/// An exact solution the run is compared with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reference {
    /// A Riemann problem with its discontinuity at `position` at t = 0.
    Riemann {
        /// The exact solution of the left and right states.
        exact: ExactRiemann,
        /// Position of the initial discontinuity (m).
        position: f64,
    },
    /// A shock from `position` towards a wall at `wall`, and its reflection (`reflected` is the
    /// Riemann problem of the post-shock gas against its mirror image).
    Reflection {
        /// Post-shock state, from Rankine-Hugoniot.
        behind: Slab,
        /// Gas at rest ahead of the shock.
        ahead: Slab,
        /// Incident shock speed M_s c0 in the lab frame, towards the wall (m/s).
        speed: f64,
        /// Shock position at t = 0 (m).
        position: f64,
        /// Position of the reflecting wall (m).
        wall: f64,
        /// Post-shock gas against its mirror image; its star state is Eqs. 16 and 26.
        reflected: ExactRiemann,
    },
    /// A density wave advected with the uniform velocity.
    Wave(Initial),
}

impl Reference {
    /// Exact average over the cell `[a, b]` at time t (the midpoint value for discontinuous
    /// solutions).
    pub fn cell_value(&self, a: f64, b: f64, t: f64) -> Primitive<1> {
        let x = 0.5 * (a + b);
        match self {
            Reference::Riemann { exact, position } => {
                if t > 0.0 {
                    exact.sample((x - position) / t)
                } else if x < *position {
                    exact.left
                } else {
                    exact.right
                }
            }
            Reference::Reflection {
                behind,
                ahead,
                speed,
                position,
                wall,
                reflected,
            } => {
                if t <= self.wall_time().unwrap_or(f64::INFINITY) {
                    let front = position + speed * t;
                    if x < front { behind } else { ahead }.primitive()
                } else if x < self.reflected_shock(t).unwrap_or(*wall) {
                    behind.primitive()
                } else {
                    Primitive {
                        rho: reflected.rho_star(true),
                        u: [0.0],
                        p: reflected.p_star,
                    }
                }
            }
            Reference::Wave(initial) => {
                let Initial::DensityWave { mean, .. } = initial else {
                    return initial.at(x).primitive();
                };
                initial
                    .cell_average(a - mean.u * t, b - mean.u * t)
                    .primitive()
            }
        }
    }

    /// When the incident shock of a reflection reaches the wall.
    pub fn wall_time(&self) -> Option<f64> {
        match self {
            Reference::Reflection {
                speed,
                position,
                wall,
                ..
            } => Some((wall - position) / speed),
            _ => None,
        }
    }

    /// Position of the reflected shock at t, once the incident one has hit the wall.
    pub fn reflected_shock(&self, t: f64) -> Option<f64> {
        match (self, self.wall_time()) {
            (
                Reference::Reflection {
                    wall, reflected, ..
                },
                Some(t_hit),
            ) => (t > t_hit).then(|| wall + reflected.wave_speeds().0 * (t - t_hit)),
            _ => None,
        }
    }
}
