//! The box the parcels live in: periodic axes and plane walls (which may move, as a piston).

use serde::{Deserialize, Serialize};
use serde_with::{As, Same};

/// A plane wall normal to `axis` at `position`; parcels live on the side `normal_sign`
/// points to (+1: above the wall, −1: below). Same contact law as a pair, m* = m_i.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    /// Axis the wall is normal to (0 = x).
    pub axis: usize,
    /// +1 when the parcels are on the high side of the wall, −1 on the low side.
    pub normal_sign: f64,
    /// Wall coordinate along `axis` (m).
    pub position: f64,
    /// Wall velocity along `axis` (m/s) (a piston); the wall moves with it each step.
    pub velocity: f64,
}

impl Wall {
    /// Signed gap from the wall to the parcel centre, positive on the parcel side.
    #[inline(always)]
    pub fn distance(&self, x: f64) -> f64 {
        self.normal_sign * (x - self.position)
    }
}

/// An axis-aligned box [low, high]; each axis either periodic or closed by walls.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Domain<const D: usize> {
    /// Lower corner (m).
    #[serde(with = "As::<[Same; D]>")]
    pub low: [f64; D],
    /// Upper corner (m).
    #[serde(with = "As::<[Same; D]>")]
    pub high: [f64; D],
    /// Periodic axes.
    #[serde(with = "As::<[Same; D]>")]
    pub periodic: [bool; D],
    /// Plane walls (on the non-periodic axes).
    pub walls: Vec<Wall>,
}

impl<const D: usize> Domain<D> {
    /// A box from the origin to `extent`, periodic on `periodic` axes and closed by two
    /// fixed walls at 0 and extent on the others.
    pub fn with_walls(extent: [f64; D], periodic: [bool; D]) -> Self {
        let mut walls = Vec::new();
        for axis in 0..D {
            if !periodic[axis] {
                walls.push(Wall {
                    axis,
                    normal_sign: 1.0,
                    position: 0.0,
                    velocity: 0.0,
                });
                walls.push(Wall {
                    axis,
                    normal_sign: -1.0,
                    position: extent[axis],
                    velocity: 0.0,
                });
            }
        }
        Self {
            low: [0.0; D],
            high: extent,
            periodic,
            walls,
        }
    }

    /// Box length along `axis` (m).
    #[inline(always)]
    pub fn length(&self, axis: usize) -> f64 {
        self.high[axis] - self.low[axis]
    }

    /// Total box measure (area in 2D, volume in 3D).
    pub fn measure(&self) -> f64 {
        (0..D).map(|k| self.length(k)).product()
    }

    /// Shortest periodic image of a separation vector.
    #[inline(always)]
    pub fn minimum_image(&self, separation: &mut [f64; D]) {
        for k in 0..D {
            if self.periodic[k] {
                let length = self.length(k);
                let half = 0.5 * length;
                if separation[k] > half {
                    separation[k] -= length;
                } else if separation[k] < -half {
                    separation[k] += length;
                }
            }
        }
    }

    /// Puts a position back into the box along its periodic axes.
    #[inline]
    pub fn wrap(&self, position: &mut [f64; D]) {
        for k in 0..D {
            if self.periodic[k] {
                let length = self.length(k);
                let offset = (position[k] - self.low[k]).rem_euclid(length);
                position[k] = self.low[k] + offset;
            }
        }
    }

    /// Moves the walls by their velocity over `dt`.
    pub fn move_walls(&mut self, dt: f64) {
        for wall in &mut self.walls {
            wall.position += wall.velocity * dt;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_image_and_wrap() {
        let domain = Domain::<2>::with_walls([1.0, 2.0], [false, true]);
        assert_eq!(domain.walls.len(), 2);
        let mut s = [0.9, 1.7];
        domain.minimum_image(&mut s);
        assert_eq!(s[0], 0.9, "x is walled, not periodic");
        assert!((s[1] + 0.3).abs() < 1e-15);
        let mut p = [0.5, -0.25];
        domain.wrap(&mut p);
        assert!((p[1] - 1.75).abs() < 1e-15);
        assert_eq!(domain.walls[1].distance(0.75), 0.25);
    }
}
