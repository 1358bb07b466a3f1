//! Radical Voronoi tessellation of real packings of the paper's parcels (walls in x,
//! periodic across), in 2D and 3D: the cells tile the box exactly, each parcel lies nearly
//! inside its own cell, and the cell-weighted mean of φ_local is the packing fraction. The
//! exact cells of lattices are in the unit tests of `parcels::voronoi` and in
//! `tests/voronoi_3d.rs`.

use shockbed::parcels::packing::pack;
use shockbed::parcels::profile::{laguerre_measures, local_fraction};
use shockbed::parcels::{Domain, PackingSpec};

/// Packs `spec`, then checks the tiling, the bounds of φ_local (`smallest` below the
/// loosest parcel, `largest` above 1 by what the overlaps let a parcel poke out) and the
/// weighted mean.
fn check_packed_column<const D: usize>(spec: &PackingSpec<D>, smallest: f64, largest: f64) {
    let packing = pack(spec).expect("packs");
    let p = &packing.parcels;
    let cells = laguerre_measures(&p.position, &p.diameter, &packing.domain);
    let total: f64 = cells.iter().sum();
    let box_measure = packing.domain.measure();
    assert!(
        (total - box_measure).abs() < 1e-9 * box_measure,
        "{D}D: Σ cells = {total:e} vs {box_measure:e}"
    );
    let phi = local_fraction(&p.position, &p.diameter, &packing.domain);
    let low = phi.iter().fold(f64::INFINITY, |a, &b| a.min(b));
    let high = phi.iter().fold(0.0f64, |a, &b| a.max(b));
    assert!(
        low > smallest && high < largest,
        "{D}D: φ_local in [{low}, {high}]"
    );
    let solid: f64 = phi.iter().zip(&cells).map(|(f, c)| f * c).sum();
    assert!((solid / total - packing.phi_achieved).abs() < 1e-12);
}

#[test]
fn laguerre_cells_tile_a_packed_column_in_2d() {
    let spec = PackingSpec::<2>::paper_parcels([12e-3, 6e-3], [false, true], 0.7719, 5);
    // Overlaps are below 1 %, so a disc can poke out of its cell only by that much.
    check_packed_column(&spec, 0.3, 1.0);
}

/// In 3D the loosest cell, a rattler or a sphere by a wall, is near 0.27. The same spheres
/// in a box twice as long leave an empty half that the cells at the free surface fill.
#[test]
fn laguerre_cells_tile_a_packed_column_in_3d() {
    let spec = PackingSpec::<3>::paper_parcels([6e-3, 3e-3, 3e-3], [false, true, true], 0.55, 5);
    check_packed_column(&spec, 0.2, 1.03);

    let p = pack(&spec).expect("packs").parcels;
    let longer = Domain::<3>::with_walls([12e-3, 3e-3, 3e-3], [false, true, true]);
    let total: f64 = laguerre_measures(&p.position, &p.diameter, &longer)
        .iter()
        .sum();
    assert!(
        (total - longer.measure()).abs() < 1e-9 * longer.measure(),
        "Σ V = {total:e} vs {:e}",
        longer.measure()
    );
}
