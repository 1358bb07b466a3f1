//! docs/physics.md §1: the closed forms against Table 1, an independent Rankine-Hugoniot computation
//! and the jump conditions they come from.

use shockbed::theory::{self, PaperConstants};

/// Table 1's printed k0 (column 7, in 1e-12 m²) with its number of decimals.
fn printed_k0() -> Vec<(String, f64, f64, usize)> {
    include_str!("../data/table1.csv")
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("group"))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let decimals = f[6].split('.').nth(1).map_or(0, str::len);
            (
                f[1].to_string(),
                f[4].parse().unwrap(),
                f[6].parse().unwrap(),
                decimals,
            )
        })
        .collect()
}

#[test]
fn permeability_reproduces_table1_k0_to_its_printed_rounding() {
    let rows = printed_k0();
    assert_eq!(rows.len(), 17);
    for (case, phi0, k0, decimals) in rows {
        let k = theory::permeability(1.0 - phi0, 100e-6) * 1e12;
        let half_unit = 0.5 * 10f64.powi(-(decimals as i32));
        assert!(
            (k - k0).abs() <= half_unit + 1e-9,
            "{case}: Eq 13 gives {k}, Table 1 prints {k0}"
        );
    }
}

#[test]
fn velocity_ratio_follows_solid_mass_conservation() {
    for row in theory::table1() {
        let t = theory::evaluate_table1(&row);
        let expected = (row.phi_comp - row.phi0) / row.phi_comp;
        assert!((t.u_comp / t.v_cf - expected).abs() < 1e-12, "{}", row.case);
        // Momentum jump: P_r − P0 = ρ_p φ0 V u.
        let momentum = 2500.0 * row.phi0 * t.v_cf * t.u_comp;
        assert!(
            (momentum - (row.p_r_bar * 1e5 - 1e5)).abs() < 1e-6 * momentum,
            "{}",
            row.case
        );
    }
}

/// The wall-reflected state by the jump conditions alone: the incident shock's state 2, then
/// the reflected shock speed W that brings the gas to rest, by bisection.
fn reflected_state(mach: f64, gamma: f64, p1: f64, t1: f64) -> (f64, f64) {
    let r = 287.05;
    let rho1 = p1 / (r * t1);
    let c1 = (gamma * p1 / rho1).sqrt();
    // Jump across a normal shock with upstream Mach m (shock frame): density and pressure ratios.
    let jump = |m: f64| {
        let m2 = m * m;
        let density = (gamma + 1.0) * m2 / ((gamma - 1.0) * m2 + 2.0);
        let pressure = 1.0 + 2.0 * gamma / (gamma + 1.0) * (m2 - 1.0);
        (density, pressure)
    };
    let (d21, p21) = jump(mach);
    let (rho2, p2) = (rho1 * d21, p1 * p21);
    let shock_speed = mach * c1;
    let u2 = shock_speed * (1.0 - 1.0 / d21);
    let c2 = (gamma * p2 / rho2).sqrt();
    // Reflected shock moving at −W: upstream velocity u2 + W in its frame, downstream W.
    let mismatch = |w: f64| {
        let (d52, _) = jump((u2 + w) / c2);
        (u2 + w) / d52 - w
    };
    let (mut lo, mut hi) = (1e-6, 10.0 * c2);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mismatch(mid) > 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    let w = 0.5 * (lo + hi);
    let (d52, p52) = jump((u2 + w) / c2);
    let p5 = p2 * p52;
    let rho5 = rho2 * d52;
    (p5, p5 / (r * rho5))
}

#[test]
fn reflected_pressure_and_temperature_equal_the_rankine_hugoniot_state() {
    for mach in [1.2, 1.56, 1.83, 2.04, 3.0] {
        let (p5, t5) = reflected_state(mach, 1.4, 1e5, 298.0);
        let eq16 = theory::reflected_pressure(mach, 1.4, 1e5);
        let eq26 = theory::reflected_temperature(mach, 1.4, 298.0);
        assert!(
            (eq16 - p5).abs() < 1e-9 * p5,
            "M = {mach}: Eq 16 {eq16}, jump conditions {p5}"
        );
        assert!(
            (eq26 - t5).abs() < 1e-9 * t5,
            "M = {mach}: Eq 26 {eq26}, jump conditions {t5}"
        );
    }
    // docs/physics.md §1 quotes P5 = 6.28, 11.11, 16.01 bar.
    for (mach, pascal) in [(1.56, 6.28e5), (1.83, 11.11e5), (2.04, 16.01e5)] {
        assert!((theory::reflected_pressure(mach, 1.4, 1e5) - pascal).abs() < 500.0);
    }
}

#[test]
fn isothermal_plateau_is_the_gas_mass_jump_across_the_front() {
    // Eq 22 with u_f,tail = u_comp and ρ ∝ P: ε_c P_tail (V − u) = ε0 P0 V.
    for row in theory::table1() {
        let t = theory::evaluate_table1(&row);
        let (e0, ec) = (1.0 - row.phi0, 1.0 - row.phi_comp);
        let p_tail = e0 * 1e5 * t.v_cf / (ec * (t.v_cf - t.u_comp));
        let theta = (p_tail - 1e5) / (row.p_r_bar * 1e5 - 1e5);
        assert!((theta - t.theta_plateau_iso).abs() < 1e-12, "{}", row.case);
        assert!(
            t.theta_plateau_noniso > t.theta_plateau_iso,
            "{}: T_tail > T0 raises the plateau",
            row.case
        );
    }
}

/// The gas's mass balance with its own porosities, apart from the grains' fractions (a 2D
/// run's gas sees the Eq 21-mapped porosity; its discs conserve area): with the grains'
/// u/V = 1 − φ0/φc and ρ ∝ P/T, ε_c (P_tail/T_tail) (V − u) = ε0 (P0/T0) V.
#[test]
fn plateau_of_the_gas_is_its_mass_jump_with_its_own_porosities() {
    let (phi0, phi_comp, p0, p_r) = (0.772, 0.833, 1e5, 6.03e5);
    let (eps0, eps_comp, heating) = (0.393, 0.329, 1.08);
    let v = 70.0;
    let u = v * (1.0 - phi0 / phi_comp);
    let p_tail = eps0 * p0 * heating * v / (eps_comp * (v - u));
    let theta = (p_tail - p0) / (p_r - p0);
    let gas = theory::plateau_of_gas([eps0, eps_comp], phi0, phi_comp, heating, p0, p_r);
    assert!((gas - theta).abs() < 1e-12, "{gas} against {theta}");
    // with the grains' porosities it is Eq 24, which differs by far more than round-off here
    let eq24 = theory::plateau(phi0, phi_comp, heating, p0, p_r);
    assert!((eq24 - gas).abs() > 0.01, "{eq24} against {gas}");
}

#[test]
fn velocity_scale_is_the_interstitial_darcy_velocity() {
    let c = PaperConstants::default();
    for phi0 in [0.4, 0.5, 0.65] {
        let p5 = theory::reflected_pressure(1.56, c.gamma, c.p0);
        let k0 = theory::permeability(1.0 - phi0, c.d_p);
        let darcy = k0 * (p5 - c.p0) / (c.mu * c.length * (1.0 - phi0));
        let v = theory::velocity_scale(p5, c.p0, c.length, c.mu, phi0, c.d_p);
        assert!((v - darcy).abs() < 1e-12 * darcy);
    }
}

#[test]
fn eq21_map_gives_the_2d_packing_targets_and_inverts() {
    let targets = [
        (0.40, 0.7158),
        (0.45, 0.7439),
        (0.50, 0.7719),
        (0.55, 0.8000),
        (0.575, 0.8140),
        (0.60, 0.8281),
        (0.625, 0.8421),
        (0.65, 0.8561),
    ];
    for (phi3, phi2) in targets {
        let a = theory::area_fraction_2d(phi3, theory::DEFAULT_KNEE_2D);
        assert!((a - phi2).abs() < 5e-5, "phi0 {phi3}: {a} vs {phi2}");
        let back = 1.0 - theory::porosity_3d_from_2d(1.0 - a, theory::DEFAULT_KNEE_2D);
        assert!((back - phi3).abs() < 1e-12);
    }
    let k = theory::DEFAULT_KNEE_2D;
    assert!(
        (theory::porosity_3d_from_2d(k, k) - 0.8).abs() < 1e-4,
        "the knee is where Eq 21 gives 0.8"
    );
    assert_eq!(theory::porosity_3d_from_2d(1.0, k), 1.0);
    assert_eq!(theory::porosity_3d_from_2d(1.5, k), 1.0, "clamped");
    let mut last = f64::NEG_INFINITY;
    for i in 0..=1000 {
        let e = theory::porosity_3d_from_2d(i as f64 / 1000.0, k);
        assert!(e > last, "monotone");
        last = e;
    }
    let below = theory::porosity_3d_from_2d(k - 1e-9, k);
    let above = theory::porosity_3d_from_2d(k + 1e-9, k);
    assert!((above - below).abs() < 1e-8, "continuous at the knee");
}
