//! Riemann problems against Toro's exact solver: Sod and Toro's tests 1-5 at N = 400, L1
//! errors per variable stored with explicit tolerances (measured value × ~1.15 unless the
//! issue names a bound), WENO5 (Jiang-Shu) + HLL, CFL 0.5.

mod gas_common;
use gas_common::*;
use shockbed::gas::*;

fn check(n: usize, numerics: Numerics, bound: [f64; 3]) {
    let err = riemann_l1(n, 400, numerics);
    for (k, name) in ["rho", "u", "p"].iter().enumerate() {
        assert!(
            err[k] <= bound[k],
            "test {n} {name}: L1 {:e} > {:e}",
            err[k],
            bound[k]
        );
    }
}

#[test]
fn sod_weno5_hll_meets_the_issue_bound() {
    // measured 1.343e-3, 2.577e-3, 9.48e-4; PyClaw's WENO5 1.4e-3; issue bound on ρ 2.5e-3.
    check(0, weno_hll(0.5), RIEMANN_L1_BOUNDS[0]);
}

#[test]
fn sod_first_order_is_much_worse_than_weno5() {
    // measured 8.80e-3 (PyClaw's first order 7.6e-3): a fifth of that is the WENO5 error.
    let first = riemann_l1(
        0,
        400,
        numerics(ReconstructionKind::FirstOrder, RiemannKind::Hll, 0.5),
    );
    assert!((first[0] - 8.80e-3).abs() < 0.5e-3, "{first:?}");
    let weno = riemann_l1(0, 400, weno_hll(0.5));
    assert!(weno[0] < 0.2 * first[0], "{weno:?} vs {first:?}");
}

#[test]
fn sod_hllc_and_wenoz_are_at_least_as_good() {
    let hllc = riemann_l1(
        0,
        400,
        numerics(ReconstructionKind::Weno5, RiemannKind::Hllc, 0.5),
    );
    assert!(hllc[0] <= 1.32e-3 * 1.05, "{hllc:?}"); // measured 1.308e-3
    let z = riemann_l1(
        0,
        400,
        numerics(ReconstructionKind::WenoZ, RiemannKind::Hll, 0.5),
    );
    assert!(z[0] <= 1.18e-3 * 1.05, "{z:?}"); // measured 1.179e-3
}

#[test]
fn toro_1_modified_sod_with_sonic_rarefaction() {
    check(1, weno_hll(0.5), RIEMANN_L1_BOUNDS[1]); // measured 1.571e-3, 3.266e-3, 9.95e-4
}

#[test]
fn toro_2_the_123_problem_stays_positive() {
    check(2, weno_hll(0.5), RIEMANN_L1_BOUNDS[2]); // measured 2.013e-3, 1.378e-2, 8.68e-4
}

#[test]
fn toro_3_left_blast_wave_meets_the_issue_bound() {
    // measured 3.25e-2, 9.77e-2, 1.946; issue bounds ρ ≤ 0.06, p ≤ 4.
    check(3, weno_hll(0.5), RIEMANN_L1_BOUNDS[3]);
}

#[test]
fn toro_4_shock_collision() {
    check(4, weno_hll(0.5), RIEMANN_L1_BOUNDS[4]); // measured 0.1220, 3.14e-2, 4.68
}

#[test]
fn toro_5_stationary_contact_in_a_fast_stream() {
    // Needs the troubled-cell fallback: without it Jiang-Shu WENO5 drives p < 0 at t = 4.4e-4.
    check(5, weno_hll(0.5), RIEMANN_L1_BOUNDS[5]); // measured 2.92e-2, 0.139, 3.24
}

#[test]
fn errors_fall_with_resolution_on_sod() {
    let coarse = riemann_l1(0, 100, weno_hll(0.5));
    let fine = riemann_l1(0, 400, weno_hll(0.5));
    // discontinuities limit the rate to about 1 (contacts 1/2 to 5/6).
    assert!(fine[0] < 0.4 * coarse[0], "{coarse:?} -> {fine:?}");
}
