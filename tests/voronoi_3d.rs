//! The 3D radical Voronoi tessellation behind φ_local (docs/physics.md §3.2): exact cells of
//! two unequal spheres and of the cubic lattices (real packings: `tests/parcels_voronoi.rs`).

use std::f64::consts::PI;

use shockbed::parcels::Domain;
use shockbed::parcels::profile::local_fraction;
use shockbed::parcels::voronoi3d::laguerre_volumes;

/// Two spheres in a periodic 2 × 1 × 1 box: the cells are slabs bounded by radical planes
/// at t = (d² + r_1² − r_2²)/(2d) from sphere 1 on both sides (d = 1), so
/// V_1 = 2t = 1 + r_1² − r_2². An ordinary Voronoi diagram would give 1.
#[test]
fn radical_planes_of_two_unequal_spheres() {
    let domain = Domain::<3>::with_walls([2.0, 1.0, 1.0], [true; 3]);
    let (r1, r2) = (0.45, 0.2);
    let v = laguerre_volumes(
        &[[0.5, 0.5, 0.5], [1.5, 0.3, 0.7]],
        &[2.0 * r1, 2.0 * r2],
        &domain,
    );
    let expected = 1.0 + r1 * r1 - r2 * r2;
    assert!((v[0] - expected).abs() < 1e-12, "{v:?}");
    assert!((v[1] - (2.0 - expected)).abs() < 1e-12, "{v:?}");
}

/// Sites of `n³` cubic unit cells of side `a` with the given basis (fractions of a),
/// shifted off the grid by `offset`.
fn lattice(basis: &[[f64; 3]], n: usize, a: f64, offset: [f64; 3]) -> Vec<[f64; 3]> {
    let mut sites = Vec::new();
    for i in 0..n * n * n {
        let cell = [i % n, (i / n) % n, i / (n * n)];
        for b in basis {
            sites.push(std::array::from_fn(|k| {
                (cell[k] as f64 + b[k]) * a + offset[k]
            }));
        }
    }
    sites
}

/// Touching monodisperse spheres on the simple cubic, body-centred and face-centred cubic
/// lattices: every cell is the cube, the truncated octahedron and the rhombic dodecahedron,
/// and φ_local is π/6, π√3/8 and π/(3√2).
#[test]
fn cubic_lattices_give_their_packing_fractions() {
    let (a, n) = (1.0, 4);
    let box_ = [n as f64 * a; 3];
    let periodic = Domain::<3>::with_walls(box_, [true; 3]);
    let cases: [(&str, Vec<[f64; 3]>, f64, f64); 3] = [
        ("sc", vec![[0.0; 3]], a, PI / 6.0),
        (
            "bcc",
            vec![[0.0; 3], [0.5; 3]],
            a * 3f64.sqrt() / 2.0,
            PI * 3f64.sqrt() / 8.0,
        ),
        (
            "fcc",
            vec![[0.0; 3], [0.5, 0.5, 0.0], [0.5, 0.0, 0.5], [0.0, 0.5, 0.5]],
            a / 2f64.sqrt(),
            PI / (3.0 * 2f64.sqrt()),
        ),
    ];
    for (name, basis, d, expected) in cases {
        let sites = lattice(&basis, n, a, [0.13, 0.29, 0.41]);
        let phi = local_fraction(&sites, &vec![d; sites.len()], &periodic);
        for p in phi {
            assert!((p - expected).abs() < 1e-12, "{name}: {p} vs {expected}");
        }
    }
    // walls along x cut the simple cubic cells exactly at the cube faces
    let walled = Domain::<3>::with_walls(box_, [false, true, true]);
    let sites = lattice(&[[0.5, 0.0, 0.0]], n, a, [0.0, 0.29, 0.41]);
    for p in local_fraction(&sites, &vec![a; sites.len()], &walled) {
        assert!((p - PI / 6.0).abs() < 1e-12, "{p}");
    }
}
