//! `parcels.csv` rows and `.vtu` point clouds of a DEM state, every parcel by id.

use std::path::Path;

use crate::error::Result;
use crate::parcels::Simulation;
use crate::parcels::profile::{Profile, local_fraction};

use super::csv::CsvWriter;
use super::vtu;

/// Header of `parcels.csv`.
pub const HEADER: [&str; 10] = ["t", "id", "x", "y", "z", "vx", "vy", "vz", "d", "phi_local"];

/// Writes every parcel by id at time `t` as `parcels.csv` rows and (when given) a `.vtu`
/// file; returns the span-averaged profile (bins of `bin` m) and φ_local by id.
pub fn write<const D: usize>(
    sim: &Simulation<D>,
    t: f64,
    bin: f64,
    csv: Option<&mut CsvWriter>,
    vtu_path: Option<&Path>,
) -> Result<(Profile, Vec<f64>)> {
    let p = &sim.parcels;
    let domain = &sim.domain;
    let order = p.index_of_ids();
    let mut position: Vec<[f64; D]> = order.iter().map(|&k| p.position[k as usize]).collect();
    for x in position.iter_mut() {
        domain.wrap(x);
    }
    let diameter: Vec<f64> = order.iter().map(|&k| p.diameter[k as usize]).collect();
    // Between neighbour rebuilds parcels may sit up to a skin outside a periodic box.
    let mut wrapped = p.clone();
    for x in wrapped.position.iter_mut() {
        domain.wrap(x);
    }
    let profile = Profile::along_x(&wrapped, domain, bin);
    let phi_local = local_fraction(&position, &diameter, domain);
    let point =
        |x: &[f64; D]| -> [f64; 3] { std::array::from_fn(|k| if k < D { x[k] } else { 0.0 }) };
    let velocity: Vec<[f64; 3]> = order
        .iter()
        .map(|&k| point(&p.velocity[k as usize]))
        .collect();
    if let Some(out) = csv {
        for id in 0..position.len() {
            let x = point(&position[id]);
            let v = velocity[id];
            out.row(&[
                t,
                id as f64,
                x[0],
                x[1],
                x[2],
                v[0],
                v[1],
                v[2],
                diameter[id],
                phi_local[id],
            ])?;
        }
    }
    if let Some(path) = vtu_path {
        let points: Vec<[f64; 3]> = position.iter().map(point).collect();
        let ids: Vec<f64> = (0..points.len()).map(|id| id as f64).collect();
        vtu::write_points(
            path,
            &points,
            &[
                ("id", &ids),
                ("diameter", &diameter),
                ("phi_local", &phi_local),
            ],
            &[("velocity", &velocity)],
        )?;
    }
    Ok((profile, phi_local))
}
