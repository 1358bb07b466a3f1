//! docs/physics.md §1: the closed-form relations of the paper (Eqs 13-16, 20, 21, 23-26),
//! pure functions (`#[inline]`, so that loops over arrays in other crates, the Python
//! bindings', inline and vectorise them).

use serde::Serialize;

/// Eq. 13: Kozeny-Carman permeability k = ε³/(150 (1−ε)²) d_p² (m²).
#[inline]
pub fn permeability(porosity: f64, particle_diameter: f64) -> f64 {
    porosity.powi(3) / (150.0 * (1.0 - porosity).powi(2)) * particle_diameter * particle_diameter
}

/// Eq. 14: velocity of the compacted particles, u_comp = sqrt((P_r−P0)/ρ_p · (φc−φ0)/(φ0 φc)) (m/s).
#[inline]
pub fn compacted_velocity(p_r: f64, p0: f64, rho_p: f64, phi0: f64, phi_comp: f64) -> f64 {
    ((p_r - p0) / rho_p * (phi_comp - phi0) / (phi0 * phi_comp)).sqrt()
}

/// Eq. 15: compaction-front speed in the lab frame, V_CF = sqrt((P_r−P0)/ρ_p · φc/(φ0 (φc−φ0))) (m/s).
#[inline]
pub fn compaction_front_speed(p_r: f64, p0: f64, rho_p: f64, phi0: f64, phi_comp: f64) -> f64 {
    ((p_r - p0) / rho_p * phi_comp / (phi0 * (phi_comp - phi0))).sqrt()
}

/// Eq. 16: pressure behind a shock of Mach `mach` reflected normally from a wall, P5 (Pa).
#[inline]
pub fn reflected_pressure(mach: f64, gamma: f64, p0: f64) -> f64 {
    let m2 = mach * mach;
    (2.0 * gamma * m2 - (gamma - 1.0)) * ((3.0 * gamma - 1.0) * m2 - 2.0 * (gamma - 1.0))
        / ((gamma + 1.0) * ((gamma - 1.0) * m2 + 2.0))
        * p0
}

/// Eq. 26: temperature behind the reflected shock, T_r (K).
#[inline]
pub fn reflected_temperature(mach: f64, gamma: f64, t0: f64) -> f64 {
    let m2 = mach * mach;
    (2.0 * (gamma - 1.0) * m2 - (gamma - 3.0)) * ((3.0 * gamma - 1.0) * m2 - 2.0 * (gamma - 1.0))
        / ((gamma + 1.0).powi(2) * m2)
        * t0
}

/// Eq. 20: velocity scale V_sc = (P5−P0)/(150 L μ) · (1−φ0)²/φ0² · d_p² (m/s).
#[inline]
pub fn velocity_scale(p5: f64, p0: f64, length: f64, mu: f64, phi0: f64, d_p: f64) -> f64 {
    (p5 - p0) / (150.0 * length * mu) * (1.0 - phi0).powi(2) / (phi0 * phi0) * d_p * d_p
}

/// Eqs. 23-24: scaled plateau pressure behind the front for a given tail temperature ratio
/// T_tail/T0: θ = [(1−φ0)φc/((1−φc)φ0) · T_tail/T0 − 1] · P0/(P_r−P0).
#[inline]
pub fn plateau(phi0: f64, phi_comp: f64, tail_temperature_ratio: f64, p0: f64, p_r: f64) -> f64 {
    plateau_of_gas(
        [1.0 - phi0, 1.0 - phi_comp],
        phi0,
        phi_comp,
        tail_temperature_ratio,
        p0,
        p_r,
    )
}

/// Eq. 23, the gas's mass balance across the front, with the porosities the gas sees
/// `[ε0, ε_c]` kept apart from the solid fractions φ0, φc of the grains' kinematics
/// (u/V = 1 − φ0/φc): θ = [ε0 φc/(ε_c φ0) · T_tail/T0 − 1] · P0/(P_r−P0). With ε = 1 − φ
/// it is Eq. 24; a 2D run's gas sees the Eq. 21-mapped porosities while its discs
/// conserve area (docs/physics.md §3.5).
#[inline]
pub fn plateau_of_gas(
    porosity: [f64; 2],
    phi0: f64,
    phi_comp: f64,
    tail_temperature_ratio: f64,
    p0: f64,
    p_r: f64,
) -> f64 {
    let [eps0, eps_comp] = porosity;
    (eps0 * phi_comp / (eps_comp * phi0) * tail_temperature_ratio - 1.0) * p0 / (p_r - p0)
}

/// Eq. 24 with T_tail = T0 (isothermal gas).
#[inline]
pub fn plateau_isothermal(phi0: f64, phi_comp: f64, p0: f64, p_r: f64) -> f64 {
    plateau(phi0, phi_comp, 1.0, p0, p_r)
}

/// Eqs. 24-25: non-isothermal plateau, with T_tail = (T_r − T0) θ_iso + T0.
#[inline]
pub fn plateau_nonisothermal(
    phi0: f64,
    phi_comp: f64,
    p0: f64,
    p_r: f64,
    t_r: f64,
    t0: f64,
) -> f64 {
    let theta_iso = plateau_isothermal(phi0, phi_comp, p0, p_r);
    let t_tail = (t_r - t0) * theta_iso + t0;
    plateau(phi0, phi_comp, t_tail / t0, p0, p_r)
}

/// Eq. 21 anchor points: 2D porosities of the densest and loosest monodisperse packings.
const EQ21_2D: (f64, f64) = (0.0931, 0.2146);
/// Eq. 21 anchor points: the matching 3D porosities.
const EQ21_3D: (f64, f64) = (0.2595, 0.4760);

/// The default knee of the Eq. 21 map: the 2D porosity where Eq. 21 gives ε3D = 0.8
/// (docs/physics.md §1).
pub const DEFAULT_KNEE_2D: f64 = 0.39643;

/// Eq. 21 as printed (affine, unbounded).
#[inline]
fn eq21_affine(porosity_2d: f64) -> f64 {
    EQ21_3D.0 + (porosity_2d - EQ21_2D.0) / (EQ21_2D.1 - EQ21_2D.0) * (EQ21_3D.1 - EQ21_3D.0)
}

/// Inverse of [`eq21_affine`].
#[inline]
fn eq21_affine_inverse(porosity_3d: f64) -> f64 {
    EQ21_2D.0 + (porosity_3d - EQ21_3D.0) / (EQ21_3D.1 - EQ21_3D.0) * (EQ21_2D.1 - EQ21_2D.0)
}

/// Eq. 21 with the knee of docs/physics.md §1: affine up to `knee`, then a straight line to
/// (1, 1). The input is clamped to [0, 1]; the map is monotone and continuous.
#[inline]
pub fn porosity_3d_from_2d(porosity_2d: f64, knee: f64) -> f64 {
    let e = porosity_2d.clamp(0.0, 1.0);
    if e <= knee {
        eq21_affine(e)
    } else {
        let at_knee = eq21_affine(knee);
        at_knee + (e - knee) / (1.0 - knee) * (1.0 - at_knee)
    }
}

/// Inverse of [`porosity_3d_from_2d`] (clamped to the map's range).
#[inline]
pub fn porosity_2d_from_3d(porosity_3d: f64, knee: f64) -> f64 {
    let at_knee = eq21_affine(knee);
    let e = porosity_3d.clamp(eq21_affine(0.0), 1.0);
    if e <= at_knee {
        eq21_affine_inverse(e)
    } else {
        knee + (e - at_knee) / (1.0 - at_knee) * (1.0 - knee)
    }
}

/// The 2D area fraction that the map sends to the 3D solid fraction `phi_3d`.
#[inline]
pub fn area_fraction_2d(phi_3d: f64, knee: f64) -> f64 {
    1.0 - porosity_2d_from_3d(1.0 - phi_3d, knee)
}

/// The constants of the paper's cases (`data/constants.csv`), SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperConstants {
    /// Ambient gas pressure P0 (Pa).
    pub p0: f64,
    /// Ambient gas temperature T0 (K).
    pub t0: f64,
    /// Ratio of specific heats γ of the gas (-).
    pub gamma: f64,
    /// Gas dynamic viscosity μ (Pa·s).
    pub mu: f64,
    /// Real particle diameter d_p (m), in Eqs. 13 and 20.
    pub d_p: f64,
    /// Particle material density ρ_p (kg/m³).
    pub rho_p: f64,
    /// Granular column length L (m), in Eq. 20.
    pub length: f64,
}

impl Default for PaperConstants {
    fn default() -> Self {
        PaperConstants {
            p0: 1.0e5,
            t0: 298.0,
            gamma: 1.4,
            mu: 1.81e-5,
            d_p: 100e-6,
            rho_p: 2500.0,
            length: 0.5,
        }
    }
}

/// One row of the paper's Table 1 (`data/table1.csv`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table1Row {
    /// Case name, e.g. `C-1.56-0.5`.
    pub case: String,
    /// Incident shock Mach number M_s (-).
    pub mach: f64,
    /// Measured face pressure P_r (bar).
    pub p_r_bar: f64,
    /// Initial solid volume fraction φ0 (-, 3D-equivalent).
    pub phi0: f64,
    /// Compacted solid volume fraction φc (-, 3D-equivalent).
    pub phi_comp: f64,
    /// Initial permeability as printed, in 1e-12 m².
    pub k0_printed: f64,
}

/// The distinct cases of Table 1, in the paper's order (a case listed in both groups once).
pub fn table1() -> Vec<Table1Row> {
    let mut rows: Vec<Table1Row> = Vec::new();
    for line in include_str!("../data/table1.csv").lines() {
        if line.starts_with('#') || line.starts_with("group") || line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        let num = |i: usize| {
            f[i].trim()
                .parse::<f64>()
                .expect("data/table1.csv is well formed")
        };
        let row = Table1Row {
            case: f[1].to_string(),
            mach: num(2),
            p_r_bar: num(3),
            phi0: num(4),
            phi_comp: num(5),
            k0_printed: num(6),
        };
        if !rows.iter().any(|r| r.case == row.case) {
            rows.push(row);
        }
    }
    rows
}

/// Looks a Table 1 case up by name (`C-1.56-0.5`).
pub fn table1_case(name: &str) -> Option<Table1Row> {
    table1().into_iter().find(|r| r.case == name)
}

/// What the theory needs to know about one case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TheoryInputs {
    /// Incident shock Mach number M_s (-).
    pub mach: f64,
    /// Measured face pressure P_r (Pa); Eq. 16's P5 where the case gives none.
    pub p_r: f64,
    /// Initial solid volume fraction φ0 (-).
    pub phi0: f64,
    /// Compacted solid volume fraction φc (-).
    pub phi_comp: f64,
    /// Gas and particle constants (SI).
    pub constants: PaperConstants,
}

/// Every closed-form quantity of docs/physics.md §1 for one case, SI units unless the name
/// says otherwise.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TheoryRow {
    /// Case name.
    pub case: String,
    /// Incident shock Mach number M_s (-).
    #[serde(rename = "Ms")]
    pub mach: f64,
    /// Face pressure P_r used for Eqs. 14-15 and 23-25 (bar).
    #[serde(rename = "P_r_bar")]
    pub p_r_bar: f64,
    /// Initial solid volume fraction φ0 (-).
    pub phi0: f64,
    /// Compacted solid volume fraction φc (-).
    pub phi_comp: f64,
    /// Wall-reflected pressure P5 (bar), Eq. 16.
    #[serde(rename = "P5_bar")]
    pub p5_bar: f64,
    /// Wall-reflected temperature T_r (K), Eq. 26.
    #[serde(rename = "T_r_K")]
    pub t_r: f64,
    /// Initial permeability k0 at ε0 = 1 − φ0 (m²), Eq. 13.
    #[serde(rename = "k0_m2")]
    pub k0: f64,
    /// Compacted-bed velocity u_comp (m/s), Eq. 14.
    pub u_comp: f64,
    /// Compaction-front speed V_CF in the lab frame (m/s), Eq. 15.
    #[serde(rename = "V_CF")]
    pub v_cf: f64,
    /// Velocity scale V_sc from P5 (m/s), Eq. 20.
    #[serde(rename = "V_sc")]
    pub v_sc: f64,
    /// Time scale t_sc = L / V_sc (s), Eq. 20.
    pub t_sc: f64,
    /// Scaled plateau pressure θ behind the front, isothermal (-), Eqs. 23-24.
    pub theta_plateau_iso: f64,
    /// Scaled plateau pressure θ behind the front, non-isothermal (-), Eqs. 24-25.
    pub theta_plateau_noniso: f64,
    /// Eq. 21 inverse: the 2D area fraction of φ0 (not in the CSV).
    #[serde(skip)]
    pub phi0_2d: f64,
    /// Eq. 21 inverse: the 2D area fraction of φc (not in the CSV).
    #[serde(skip)]
    pub phi_comp_2d: f64,
}

/// The CSV header of [`TheoryRow`], the order of its serialised fields.
pub const THEORY_CSV_HEADER: &str = "case,Ms,P_r_bar,phi0,phi_comp,P5_bar,T_r_K,k0_m2,u_comp,V_CF,V_sc,t_sc,theta_plateau_iso,theta_plateau_noniso";

/// Evaluates docs/physics.md §1 for one case: u_comp, V_CF and θ from the given P_r; V_sc
/// from P5 (Eq. 20).
pub fn evaluate(case: &str, inputs: &TheoryInputs) -> TheoryRow {
    let c = &inputs.constants;
    let p5 = reflected_pressure(inputs.mach, c.gamma, c.p0);
    let t_r = reflected_temperature(inputs.mach, c.gamma, c.t0);
    let v_sc = velocity_scale(p5, c.p0, c.length, c.mu, inputs.phi0, c.d_p);
    TheoryRow {
        case: case.to_string(),
        mach: inputs.mach,
        p_r_bar: inputs.p_r / 1e5,
        phi0: inputs.phi0,
        phi_comp: inputs.phi_comp,
        p5_bar: p5 / 1e5,
        t_r,
        k0: permeability(1.0 - inputs.phi0, c.d_p),
        u_comp: compacted_velocity(inputs.p_r, c.p0, c.rho_p, inputs.phi0, inputs.phi_comp),
        v_cf: compaction_front_speed(inputs.p_r, c.p0, c.rho_p, inputs.phi0, inputs.phi_comp),
        v_sc,
        t_sc: c.length / v_sc,
        theta_plateau_iso: plateau_isothermal(inputs.phi0, inputs.phi_comp, c.p0, inputs.p_r),
        theta_plateau_noniso: plateau_nonisothermal(
            inputs.phi0,
            inputs.phi_comp,
            c.p0,
            inputs.p_r,
            t_r,
            c.t0,
        ),
        phi0_2d: area_fraction_2d(inputs.phi0, DEFAULT_KNEE_2D),
        phi_comp_2d: area_fraction_2d(inputs.phi_comp, DEFAULT_KNEE_2D),
    }
}

/// [`evaluate`] for a Table 1 row with the paper's constants.
pub fn evaluate_table1(row: &Table1Row) -> TheoryRow {
    evaluate(
        &row.case,
        &TheoryInputs {
            mach: row.mach,
            p_r: row.p_r_bar * 1e5,
            phi0: row.phi0,
            phi_comp: row.phi_comp,
            constants: PaperConstants::default(),
        },
    )
}
