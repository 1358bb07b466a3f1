//! Radical Voronoi tessellation of a real packing: the cells tile the box exactly (walls in
//! x, periodic in y), and each disc lies inside its own cell (φ_local ≤ 1).

use shockbed::parcels::PackingSpec;
use shockbed::parcels::packing::pack;
use shockbed::parcels::voronoi::{laguerre_areas, local_volume_fraction};

#[test]
fn laguerre_cells_tile_the_column() {
    let spec = PackingSpec::<2>::paper_parcels([12e-3, 6e-3], [false, true], 0.7719, 5);
    let packing = pack(&spec).expect("packs");
    let p = &packing.parcels;
    let areas = laguerre_areas(&p.position, &p.diameter, &packing.domain);
    let total: f64 = areas.iter().sum();
    let box_area = packing.domain.measure();
    assert!(
        (total - box_area).abs() < 1e-9 * box_area,
        "Σ A = {total:e} vs {box_area:e}"
    );
    let phi = local_volume_fraction(&p.position, &p.diameter, &packing.domain);
    // Overlaps are below 1 %, so a disc can poke out of its cell only by that much.
    assert!(
        phi.iter().all(|&f| f > 0.3 && f < 1.0),
        "{:?}",
        phi.iter().fold(0.0f64, |a, &b| a.max(b))
    );
    // The area-weighted mean of φ_local is the packing fraction.
    let solid: f64 = phi.iter().zip(&areas).map(|(f, a)| f * a).sum();
    assert!((solid / total - packing.phi_achieved).abs() < 1e-12);
}
