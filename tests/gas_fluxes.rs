//! Face fluxes and the exact Riemann solver: consistency, asymmetric states, published values.

use shockbed::gas::riemann::{Hll, Hllc, RiemannSolver, hll};
use shockbed::gas::*;

const AIR: IdealGas = IdealGas {
    gamma: 1.4,
    r: 287.05,
};

/// The state (ρ, u, p).
fn prim<const D: usize>(rho: f64, u: [f64; D], p: f64) -> Primitive<D> {
    Primitive { rho, u, p }
}

fn states() -> Vec<Primitive<3>> {
    let mut out = Vec::new();
    for (i, rho) in [0.1, 1.0, 7.3].iter().enumerate() {
        for (j, p) in [1e3, 1e5, 3.3e6].iter().enumerate() {
            let u = [
                -310.0 + 97.0 * i as f64,
                41.0 * j as f64 - 20.0,
                5.5 * (i + j) as f64,
            ];
            out.push(prim(*rho, u, *p));
        }
    }
    out
}

fn close(a: &Conserved<3>, b: &Conserved<3>, tol: f64) -> bool {
    let scale = a
        .energy
        .abs()
        .max(a.mass.abs())
        .max(a.momentum.iter().fold(0.0, |m, v| m.max(v.abs())))
        .max(1.0);
    let d = *a - *b;
    d.mass.abs() < tol * scale
        && d.energy.abs() < tol * scale
        && d.momentum.iter().all(|v| v.abs() < tol * scale)
}

#[test]
fn hll_and_hllc_of_equal_states_are_the_physical_flux() {
    let law = Euler { gas: AIR };
    for w in states() {
        for axis in 0..3 {
            let exact = law.flux(&w, axis);
            assert!(
                close(&hll(&law, &w, &w, axis), &exact, 1e-14),
                "{w:?} axis {axis}"
            );
            assert!(
                close(&Hllc::flux(&law, &w, &w, axis), &exact, 1e-14),
                "{w:?} axis {axis}"
            );
        }
    }
}

#[test]
fn supersonic_states_take_the_upwind_flux() {
    let law = Euler { gas: AIR };
    let wl = prim(1.2, [900.0, 3.0], 1e5);
    let wr = prim(0.3, [800.0, -7.0], 2e4);
    assert!(close3(&Hll::flux(&law, &wl, &wr, 0), &law.flux(&wl, 0)));
    assert!(close3(&Hllc::flux(&law, &wl, &wr, 0), &law.flux(&wl, 0)));
    let (ml, mr) = (mirror(&wl), mirror(&wr));
    // Mirrored: everything moves left, the right state is upwind.
    assert!(close3(&Hll::flux(&law, &mr, &ml, 0), &law.flux(&ml, 0)));
}

/// `w` seen in a mirror normal to x.
fn mirror(w: &Primitive<2>) -> Primitive<2> {
    prim(w.rho, [-w.u[0], w.u[1]], w.p)
}

fn close3(a: &Conserved<2>, b: &Conserved<2>) -> bool {
    let d = *a - *b;
    let s = a.energy.abs().max(1.0);
    d.mass.abs() < 1e-14 * s
        && d.energy.abs() < 1e-14 * s
        && d.momentum.iter().all(|v| v.abs() < 1e-14 * s)
}

/// An isolated contact (equal u and p, unequal ρ): HLLC resolves it exactly, so the flux is
/// the upwind side's, left or right depending on the sign of u, for strongly asymmetric states.
#[test]
fn hllc_resolves_an_isolated_contact_between_asymmetric_states() {
    let law = Euler { gas: AIR };
    for u in [35.0, -35.0] {
        let wl = prim(5.0, [u, 12.0], 2e5);
        let wr = prim(0.2, [u, -40.0], 2e5);
        let upwind = if u > 0.0 { wl } else { wr };
        assert!(
            close3(&Hllc::flux(&law, &wl, &wr, 0), &law.flux(&upwind, 0)),
            "u = {u}"
        );
    }
    // A stationary contact: only the pressure acts.
    let wl = prim(5.0, [0.0], 2e5);
    let wr = prim(0.2, [0.0], 2e5);
    let f = Hllc::flux(&law, &wl, &wr, 0);
    assert!(
        f.mass.abs() < 1e-10 && (f.momentum[0] - 2e5).abs() < 1e-9 && f.energy.abs() < 1e-8,
        "{f:?}"
    );
}

/// An isolated shock between asymmetric states (Rankine-Hugoniot): Roe's averages satisfy
/// the jump condition exactly, so Einfeldt's bound equals the exact shock speed and HLL (and
/// HLLC) return the exact Godunov flux, the upstream or downstream physical flux depending on
/// the frame. A solver that mixes the sides' enthalpies or sound speeds fails this.
#[test]
fn isolated_shocks_between_asymmetric_states_get_the_exact_flux() {
    let law = Euler { gas: AIR };
    let ahead = Slab {
        rho: 1.17,
        u: 0.0,
        p: 1e5,
    };
    for mach in [1.2, 1.56, 2.04, 4.0] {
        let behind = post_shock(&AIR, mach, ahead);
        let speed = mach * AIR.sound_speed(ahead.rho, ahead.p);
        // frames in which the shock moves right (S > 0) or left (S < 0) through the face
        for frame in [-0.5 * speed, 0.0, -1.5 * speed, -0.99 * speed - behind.u] {
            let s = speed + frame;
            let wl = prim(behind.rho, [behind.u + frame, 3.0], behind.p);
            let wr = prim(ahead.rho, [ahead.u + frame, 3.0], ahead.p);
            let exact = if s > 0.0 {
                law.flux(&wl, 0)
            } else {
                law.flux(&wr, 0)
            };
            let (lo, hi) = law.wave_speed_bounds(&wl, &wr, 0);
            assert!(
                (hi - s).abs() < 1e-9 * speed,
                "M {mach}: bound {hi} vs shock {s} ({lo})"
            );
            for f in [Hll::flux(&law, &wl, &wr, 0), Hllc::flux(&law, &wl, &wr, 0)] {
                let d = f - exact;
                let scale = exact.energy.abs()
                    + AIR.total_energy(wl.rho, 0.5 * wl.u[0] * wl.u[0], wl.p) * speed;
                assert!(
                    d.mass.abs() < 1e-12 * scale && d.energy.abs() < 1e-12 * scale,
                    "M {mach} frame {frame}: {d:?}"
                );
                assert!(
                    d.momentum.iter().all(|m| m.abs() < 1e-12 * scale),
                    "M {mach} frame {frame}: {d:?}"
                );
            }
            // the mirror image: a left-moving shock, the states swapped
            let (ml, mr) = (mirror(&wr), mirror(&wl));
            let mirrored = Hll::flux(&law, &ml, &mr, 0);
            assert!((mirrored.mass + exact.mass).abs() < 1e-12 * exact.mass.abs().max(1.0));
            assert!((mirrored.energy + exact.energy).abs() < 1e-12 * exact.energy.abs().max(1.0));
        }
    }
}

/// Toro (2009) Table 4.2: star pressure and velocity of his five test problems.
#[test]
fn exact_solver_reproduces_toros_star_states() {
    let table = [
        ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), 0.30313, 0.92745),
        ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4), 0.00189, 0.0),
        ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), 460.894, 19.5975),
        ((1.0, 0.0, 0.01), (1.0, 0.0, 100.0), 46.0950, -6.19633),
        (
            (5.99924, 19.5975, 460.894),
            (5.99242, -6.19633, 46.0950),
            1691.64,
            8.68975,
        ),
    ];
    for (l, r, p, u) in table {
        let e = ExactRiemann::new(prim(l.0, [l.1], l.2), prim(r.0, [r.1], r.2), 1.4);
        assert!(
            (e.p_star - p).abs() <= 6e-6 * p.max(1.0),
            "p* {} vs {p}",
            e.p_star
        );
        assert!(
            (e.u_star - u).abs() <= 6e-6 * u.abs().max(1.0),
            "u* {} vs {u}",
            e.u_star
        );
    }
}

/// A shock of Mach M reflected from a wall: the exact solver's star state is Eqs 16 and 26
/// (`theory::reflected_pressure` and `theory::reflected_temperature`) to round-off.
#[test]
fn exact_reflection_equals_eqs_16_and_26() {
    let g = 1.4;
    for mach in [1.56, 1.83, 2.04, 3.0] {
        let ahead = Slab {
            rho: AIR.density(1e5, 298.0),
            u: 0.0,
            p: 1e5,
        };
        let behind = post_shock(&AIR, mach, ahead);
        let towards = prim(behind.rho, [behind.u], behind.p);
        let mirrored = prim(behind.rho, [-behind.u], behind.p);
        let e = ExactRiemann::new(towards, mirrored, g);
        let p5 = shockbed::theory::reflected_pressure(mach, g, 1e5);
        let t5 = shockbed::theory::reflected_temperature(mach, g, 298.0);
        assert!(
            (e.p_star - p5).abs() < 1e-10 * p5,
            "M {mach}: {} vs {p5}",
            e.p_star
        );
        assert!(e.u_star.abs() < 1e-9, "{}", e.u_star);
        let t = AIR.temperature(e.rho_star(true), e.p_star);
        assert!((t - t5).abs() < 1e-10 * t5, "M {mach}: {t} vs {t5}");
    }
}

#[test]
fn post_shock_state_satisfies_rankine_hugoniot() {
    let ahead = Slab {
        rho: 1.17,
        u: 0.0,
        p: 1e5,
    };
    let b = post_shock(&AIR, 1.56, ahead);
    let s = 1.56 * AIR.sound_speed(ahead.rho, ahead.p);
    // mass, momentum and energy fluxes through the shock in its own frame
    let (v1, v2) = (-s, b.u - s);
    let e = |w: &Slab, v: f64| (AIR.total_energy(w.rho, 0.5 * v * v, w.p) + w.p) * v;
    assert!((ahead.rho * v1 - b.rho * v2).abs() < 1e-12 * ahead.rho * s);
    assert!((ahead.rho * v1 * v1 + ahead.p - b.rho * v2 * v2 - b.p).abs() < 1e-10 * b.p);
    assert!((e(&ahead, v1) - e(&b, v2)).abs() < 1e-10 * e(&ahead, v1).abs());
    // docs/physics.md §3.1: subsonic behind, M2 = 0.66 at Ms = 1.56.
    let m2 = b.u / AIR.sound_speed(b.rho, b.p);
    assert!((m2 - 0.66).abs() < 0.005, "{m2}");
}
