//! Span-averaged profiles along the column axis x: solid fraction and mean parcel velocity.

use super::boundary::Domain;
use super::store::{Parcels, contact_measure};
use super::{voronoi, voronoi3d};

/// Profiles in bins of equal width along x, parcels binned by centre (so Σ φ·bin
/// measure is exactly the total solid measure: the profile conserves mass).
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// Bin centres (m).
    pub x: Vec<f64>,
    /// Solid fraction: Σ contact measure of parcels centred in the bin / bin measure.
    pub phi: Vec<f64>,
    /// Mass-weighted mean x-velocity of those parcels (m/s) (0 in an empty bin).
    pub velocity: Vec<f64>,
}

impl Profile {
    /// Profile over `[domain.low[0], domain.high[0]]` with bins about `bin_width` wide.
    pub fn along_x<const D: usize>(
        parcels: &Parcels<D>,
        domain: &Domain<D>,
        bin_width: f64,
    ) -> Self {
        let length = domain.length(0);
        let bins = ((length / bin_width).round() as usize).max(1);
        let width = length / bins as f64;
        let cross: f64 = (1..D).map(|k| domain.length(k)).product();
        let mut solid = vec![0.0; bins];
        let mut momentum = vec![0.0; bins];
        let mut mass = vec![0.0; bins];
        for i in 0..parcels.len() {
            let f = ((parcels.position[i][0] - domain.low[0]) / width).floor();
            let b = (f.max(0.0) as usize).min(bins - 1);
            solid[b] += contact_measure::<D>(parcels.diameter[i]);
            momentum[b] += parcels.mass[i] * parcels.velocity[i][0];
            mass[b] += parcels.mass[i];
        }
        Self {
            x: (0..bins)
                .map(|b| domain.low[0] + (b as f64 + 0.5) * width)
                .collect(),
            phi: solid.iter().map(|s| s / (width * cross)).collect(),
            velocity: momentum
                .iter()
                .zip(&mass)
                .map(|(p, m)| if *m > 0.0 { p / m } else { 0.0 })
                .collect(),
        }
    }
}

/// The radical (Laguerre) Voronoi cell of each parcel: its area in 2D ([`voronoi`]), its
/// volume in 3D ([`voronoi3d`]) (docs/physics.md §3.2). The cells tile the box, walls and
/// periodic axes included.
pub fn laguerre_measures<const D: usize>(
    position: &[[f64; D]],
    diameter: &[f64],
    domain: &Domain<D>,
) -> Vec<f64> {
    const { assert!(D == 2 || D == 3, "parcels are discs (2D) or spheres (3D)") };
    /// The first `N` axes of a `D`-dimensional box (the same box when N = D).
    fn axes<const D: usize, const N: usize>(domain: &Domain<D>) -> Domain<N> {
        Domain::<N> {
            low: std::array::from_fn(|k| domain.low[k]),
            high: std::array::from_fn(|k| domain.high[k]),
            periodic: std::array::from_fn(|k| domain.periodic[k]),
            walls: Vec::new(),
        }
    }
    /// The first `N` coordinates of each position.
    fn leading<const D: usize, const N: usize>(position: &[[f64; D]]) -> Vec<[f64; N]> {
        position
            .iter()
            .map(|x| std::array::from_fn(|k| x[k]))
            .collect()
    }
    if D == 2 {
        voronoi::laguerre_areas(&leading(position), diameter, &axes::<D, 2>(domain))
    } else {
        voronoi3d::laguerre_volumes(&leading(position), diameter, &axes::<D, 3>(domain))
    }
}

/// φ_local per parcel: its solid measure (disc area, sphere volume) over its Laguerre cell
/// ([`laguerre_measures`]), so the cell-measure-weighted mean of φ_local is the box's
/// fraction.
pub fn local_fraction<const D: usize>(
    position: &[[f64; D]],
    diameter: &[f64],
    domain: &Domain<D>,
) -> Vec<f64> {
    laguerre_measures(position, diameter, domain)
        .iter()
        .zip(diameter)
        .map(|(cell, &d)| contact_measure::<D>(d) / cell)
        .collect()
}
