//! Span-averaged profiles along the column axis x: solid fraction and mean parcel velocity.

use super::boundary::Domain;
use super::store::{Parcels, contact_measure};
use super::voronoi;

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

/// φ_local per parcel: the radical Voronoi fraction in 2D; in 3D (no tessellation yet)
/// the span-averaged fraction of the parcel's profile bin.
pub fn local_fraction<const D: usize>(
    position: &[[f64; D]],
    diameter: &[f64],
    domain: &Domain<D>,
    profile: &Profile,
) -> Vec<f64> {
    if D == 2 {
        let planar: Vec<[f64; 2]> = position.iter().map(|x| [x[0], x[1]]).collect();
        let plane = Domain::<2> {
            low: [domain.low[0], domain.low[1]],
            high: [domain.high[0], domain.high[1]],
            periodic: [domain.periodic[0], domain.periodic[1]],
            walls: Vec::new(),
        };
        return voronoi::local_volume_fraction(&planar, diameter, &plane);
    }
    let width = profile
        .x
        .get(1)
        .map_or(domain.length(0), |x1| x1 - profile.x[0]);
    position
        .iter()
        .map(|x| {
            let b = ((x[0] - domain.low[0]) / width).floor().max(0.0) as usize;
            profile.phi[b.min(profile.phi.len() - 1)]
        })
        .collect()
}
