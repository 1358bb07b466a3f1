//! What `summary.json` holds: the common header and one result struct per model, each
//! field documented with its meaning and unit. `docs/summary.md` lists the same keys
//! (`tests/summary_docs.rs` checks that it lists every one).
//!
//! Keys are written in field order, the header first. A number that is NaN or infinite is
//! written as `null` (serde_json does so for every `f64`, as JSON has neither); an
//! `Option` that is `None` is `null` as well, unless the field is marked as left out when
//! absent (`skip_serializing_if`). Units are SI; a gas case in a unit gas (`gas.R = 1`,
//! the Sod and Toro tests) gives its densities, speeds and pressures in the case's units.

use serde::Serialize;
use serde_json::{Map, Value};

use crate::error::{Error, Result};
use crate::gas::{ReconstructionKind, RiemannKind};

/// The fields every `summary.json` opens with.
#[derive(Debug, Clone, Serialize)]
pub struct Header<'a> {
    /// The case's `name`.
    pub name: &'a str,
    /// The case's `model`: `infiltration`, `gas`, `dem` or `cmp-pic`.
    pub model: &'a str,
    /// The shockbed version that ran it.
    pub version: &'static str,
    /// The random seed of the parcels (`initial.seed`); null for models without one.
    pub seed: Option<u64>,
    /// Wall-clock time of the time loop alone, without set-up and output (s).
    pub wall_seconds: f64,
    /// Time steps taken (gas steps for `cmp-pic`).
    pub steps: u64,
}

/// A result struct as the JSON object `summary.json` writes after the header.
pub fn to_map<T: Serialize>(results: &T) -> Result<Map<String, Value>> {
    match serde_json::to_value(results) {
        Ok(Value::Object(map)) => Ok(map),
        Ok(other) => Err(Error::Output(format!(
            "summary results must be a JSON object, not {other}"
        ))),
        Err(e) => Err(Error::Output(format!("cannot serialise the summary: {e}"))),
    }
}

/// `model = "infiltration"`: the single-phase column of SPEC §2.
#[derive(Debug, Clone, Default, Serialize)]
pub struct InfiltrationResults {
    /// Steady θ_plateau = (P − P0)/(P_r − P0) at the front tail, the mean over the last
    /// third of the valid window (–); null for a rigid column or without a plateau.
    pub theta_plateau: Option<f64>,
    /// Eq. 24's isothermal plateau for the case's φ0, φ_comp and P_r (–).
    pub theta_plateau_eq24_iso: f64,
    /// Eqs. 24-25's non-isothermal plateau, gas at T_r behind the front (–).
    pub theta_plateau_eq24_noniso: f64,
    /// Compaction-front centre x_CF at the end, from the column face (m).
    pub x_cf_final: f64,
    /// Time step (s).
    pub dt: f64,
    /// Grid spacing (m).
    pub dx: f64,
    /// `numerics.scheme`: `explicit` or `implicit`.
    pub scheme: &'static str,
    /// Reflected-shock pressure held at the column face (Pa).
    #[serde(rename = "P_r")]
    pub p_r: f64,
    /// Eq. 14's compacted-bed velocity (m/s; 0 for a rigid column).
    pub u_comp: f64,
    /// Eq. 15's compaction-front speed in the lab frame (m/s).
    #[serde(rename = "V_CF")]
    pub v_cf: f64,
    /// End of the valid window: the front's leading edge reaches L − 20 mm, or t_end (s).
    pub t_valid_end: f64,
    /// Whether the front reached the end of the column before t_end.
    pub front_reached_end: bool,
    /// Explicit scheme only: largest stability number met (–; sampled every 64 steps).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_stability_number: Option<f64>,
    /// Implicit scheme only: most Newton iterations one step needed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_newton_iterations: Option<usize>,
    /// Implicit scheme only: Newton iterations per step, on average.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_newton_iterations: Option<f64>,
    /// Rigid column only: largest |θ − θ_similarity| over the output times before the
    /// disturbance reaches the far end (–); null when no output time is before it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub similarity_max_abs_error: Option<Option<f64>>,
}

/// `model = "gas"`: the compressible gas alone.
#[derive(Debug, Clone, Default, Serialize)]
pub struct GasResults {
    /// Interior cells.
    pub cells: usize,
    /// Dimension of the grid (1, 2 or 3).
    pub dimension: usize,
    /// Simulated time at the end (s).
    pub t_end: f64,
    /// Cells × steps / wall_seconds: one update is one cell through one full time step (1/s).
    pub cell_updates_per_second: f64,
    /// |M(t) + outflow − M(0)| / M(0): mass conservation error, with what left the ends (–).
    pub mass_rel_error: f64,
    /// |E(t) + outflow − E(0)| / E(0): total-energy conservation error (–).
    pub energy_rel_error: f64,
    /// Largest flow speed |u| of any cell at the end (m/s).
    pub max_speed: f64,
    /// 2D and 3D only: largest |ρ − ρ̄_row| / ρ̄_row against the x-row's span average at the
    /// end (–; 0 for planar flow).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub span_variation: Option<f64>,
    /// Smallest density of any cell at the end (kg/m³).
    pub min_rho: f64,
    /// Smallest pressure of any cell at the end (Pa).
    pub min_p: f64,
    /// L1 error of the final span-averaged profile against the case's exact solution;
    /// null for a case without one.
    pub l1_error: Option<L1Error>,
    /// `initial.kind = "reflection"` only: the reflected shock against Eqs. 16 and 26.
    #[serde(flatten)]
    pub reflection: Option<Reflection>,
    /// `numerics.reconstruction`: `weno5`, `wenoz` or `first-order`.
    pub reconstruction: ReconstructionKind,
    /// `numerics.riemann`: `hll` or `hllc`.
    pub riemann: RiemannKind,
}

/// Σ |q − q_exact| Δx over the cells, per variable, against the cell averages of the
/// exact solution.
#[derive(Debug, Clone, Default, Serialize)]
pub struct L1Error {
    /// Density (kg/m²).
    pub rho: f64,
    /// x-velocity (m²/s).
    pub u: f64,
    /// Pressure (Pa m).
    pub p: f64,
}

/// The gas behind a shock reflected from the closed end.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Reflection {
    /// Eq. 16's reflected pressure P5 (Pa).
    pub reflected_p_eq16: f64,
    /// Eq. 26's reflected temperature T5 (K).
    #[serde(rename = "reflected_T_eq26")]
    pub reflected_t_eq26: f64,
    /// The exact Riemann solution's pressure between the reflected shock and the wall (Pa).
    pub reflected_p_exact: f64,
    /// The exact Riemann solution's temperature there (K).
    #[serde(rename = "reflected_T_exact")]
    pub reflected_t_exact: f64,
    /// Measured: mean pressure over the middle 40 % between the reflected shock and the
    /// wall at the end (Pa); null when no cell lies there.
    pub reflected_p: Option<f64>,
    /// Measured: mean temperature over the same cells (K); null when none.
    #[serde(rename = "reflected_T")]
    pub reflected_t: Option<f64>,
}

/// `model = "dem"`: the parcels alone (packings and collision tests).
#[derive(Debug, Clone, Default, Serialize)]
pub struct DemResults {
    /// Parcels.
    pub parcels: usize,
    /// Dimension (2 or 3).
    pub dimension: usize,
    /// Worker threads of the run.
    pub threads: usize,
    /// Time step: `numerics.dt_fraction` × contact_time_min (s).
    pub dt: f64,
    /// Contact time of the lightest contact present, t_c(m*_min) (s).
    pub contact_time_min: f64,
    /// `initial.setup = "packing"` only: what the packing generator reached.
    #[serde(flatten)]
    pub packing: Option<PackingResults>,
    /// 2D only: mean of the parcels' radical-Voronoi solid fraction at t = 0 (–).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phi_local_mean: Option<f64>,
    /// Parcels × steps / wall_seconds (1/s); null for a run of no steps.
    pub parcel_steps_per_second: Option<f64>,
    /// Neighbour-list rebuilds during the run.
    pub neighbour_rebuilds: u64,
    /// `initial.setup = "collision"` only: the restitution coefficients the run measured.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub restitution_measured: Option<Restitution>,
}

/// The packing generator's result.
#[derive(Debug, Clone, Default, Serialize)]
pub struct PackingResults {
    /// Target solid fraction in the run's geometry (2D area fraction in 2D) (–).
    pub phi_target: f64,
    /// Its 3D equivalent (Eq. 21 in 2D; the same in 3D) (–).
    pub phi_target_3d: f64,
    /// Solid fraction reached: Σ contact measure / box measure, run's geometry (–).
    pub phi_achieved: f64,
    /// Its 3D equivalent (Eq. 21 in 2D) (–).
    pub phi_achieved_3d: f64,
    /// Largest overlap relative to the smaller diameter of its pair (or to d at a wall) (–).
    pub max_overlap_rel: f64,
    /// Relaxation steps the generator took.
    pub packing_steps: u64,
    /// Wall-clock time of the packing (s).
    pub packing_seconds: f64,
}

/// Restitution measured in the binary-collision test.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Restitution {
    /// −(relative velocity after) / (relative velocity before) of the pair (–).
    pub pair: f64,
    /// −(velocity after) / (velocity before) of the parcel thrown at the wall (–).
    pub wall: f64,
}

/// `model = "cmp-pic"`: gas and parcels coupled (SPEC §3.5).
#[derive(Debug, Clone, Default, Serialize)]
pub struct CmpPicResults {
    /// Sizes, steps and the set-up.
    #[serde(flatten)]
    pub run: CmpPicRun,
    /// A run continued with `--restart` only.
    #[serde(flatten)]
    pub restart: Option<Restart>,
    /// The steady-window results beside the theory.
    #[serde(flatten)]
    pub steady: CmpPicSteady,
    /// Where the momentum went (N s, x components; 2D gas totals converted with the
    /// equivalent depth).
    pub momentum_budget: MomentumBudget,
    /// Where the energy went (J; 2D gas totals converted with the equivalent depth).
    pub energy_budget: EnergyBudget,
    /// Wall-clock time of the time loop by part (s).
    pub seconds: Seconds,
}

/// What a cmp-pic run was: sizes, steps, the set-up.
#[derive(Debug, Clone, Default, Serialize)]
pub struct CmpPicRun {
    /// Dimension (2 or 3).
    pub dimension: usize,
    /// Parcels.
    pub parcels: usize,
    /// Interior gas cells.
    pub cells: usize,
    /// Worker threads of the run.
    pub threads: usize,
    /// Simulated time at the end (s).
    pub t_final: f64,
    /// Whether the run stopped because the front head came within `time.stop_margin` of
    /// the downstream end.
    pub stopped_by_front: bool,
    /// Gas steps.
    pub gas_steps: u64,
    /// DEM sub-steps.
    pub dem_steps: u64,
    /// Neighbour-list rebuilds.
    pub neighbour_rebuilds: u64,
    /// Largest DEM step: a gas step is split into ⌈Δt_gas / this⌉ equal sub-steps (s).
    pub dt_dem_max: f64,
    /// Wall-clock time of the set-up: packing and settling, or reading the checkpoint (s).
    pub setup_seconds: f64,
    /// Parcel energy the settled bed kept, relative to the packing's (–; 0 for a lattice).
    pub settle_energy_residual: f64,
    /// Reflected-shock pressure P_r the theory uses (Pa).
    pub p_r: f64,
    /// Eq. 26's reflected temperature T_r (K).
    #[serde(rename = "T_r")]
    pub t_r: f64,
}

/// Where a restarted run continued from.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Restart {
    /// The output folder whose checkpoint the run continued.
    pub restarted_from: String,
    /// Simulated time of that checkpoint (s).
    pub restart_time: f64,
}

/// Steady-window averages (null without a steady window: fewer than 4 records with the
/// front inside the first 75 % of the column) beside their Eq. 14/15/24 predictions.
#[derive(Debug, Clone, Default, Serialize)]
pub struct CmpPicSteady {
    /// Compacted-bed velocity u_comp: mean u_p just behind the front's tail (m/s).
    pub u_comp: f64,
    /// Its standard deviation over the steady window (m/s).
    pub u_comp_std: f64,
    /// Compaction-front speed: least-squares slope of the fitted x_CF(t) (m/s).
    #[serde(rename = "V_CF")]
    pub v_cf: f64,
    /// Standard error of that slope (m/s).
    #[serde(rename = "V_CF_stderr")]
    pub v_cf_stderr: f64,
    /// Front width w_CF = head (5 %) − tail (95 %) of the erf fitted to u_p, 0.5815 w_erf (m).
    pub w_cf: f64,
    /// Its standard deviation over the steady window (m).
    pub w_cf_std: f64,
    /// The 5-95 % width from the level crossings of u_p (m).
    pub w_cf_crossings: f64,
    /// Its standard deviation over the steady window (m).
    pub w_cf_crossings_std: f64,
    /// The 5-95 % width of the erf fitted to φ (m).
    pub w_cf_phi: f64,
    /// Its standard deviation over the steady window (m).
    pub w_cf_phi_std: f64,
    /// w_CF / the case's d_p (–).
    pub w_cf_over_d_p: f64,
    /// w_CF / the parcels' mean diameter (–).
    pub w_cf_over_d_parcel: f64,
    /// θ = (P − P0)/(P_r − P0) at the front tail, over the plateau's window (–).
    pub theta_plateau: f64,
    /// Its standard deviation over the plateau's window (–).
    pub theta_plateau_std: f64,
    /// The gas temperature at the front tail over T0, over the plateau's window (–): the
    /// heating of the gas that crossed the front (1 for an isothermal crossing).
    #[serde(rename = "T_tail_over_T0")]
    pub temperature_tail_over_t0: f64,
    /// Its standard deviation over the plateau's window (–).
    #[serde(rename = "T_tail_over_T0_std")]
    pub temperature_tail_over_t0_std: f64,
    /// Eq. 23, the gas's mass balance across the front, with the porosities the gas sees
    /// at φ0 and φ_comp, the run's own fractions in u/V and the measured T_tail/T0: the
    /// plateau that the measured compaction and heating imply (–).
    pub theta_plateau_gas_balance: f64,
    /// Span-averaged pressure just upstream of the bed's surface (Pa).
    #[serde(rename = "P_upstream_steady")]
    pub p_upstream_steady: f64,
    /// Its standard deviation over the steady window (Pa).
    #[serde(rename = "P_upstream_steady_std")]
    pub p_upstream_steady_std: f64,
    /// (max u_f over the front − u_f at its tail) / u_f at its tail (–; Fig. 14).
    pub velocity_spike: f64,
    /// Its standard deviation over the steady window (–).
    pub velocity_spike_std: f64,
    /// (max T over the front − T at its tail) / T_r (–; Fig. 16).
    pub temperature_spike: f64,
    /// Its standard deviation over the steady window (–).
    pub temperature_spike_std: f64,
    /// φ0 of the bed at t = 0 in the run's geometry (2D area fraction in 2D) (–).
    pub phi0_measured: f64,
    /// φ of the bed's interior at t = 0, run's geometry: the deposited φ at least 5 mean
    /// parcel diameters from both ends of the bed, the bed a front sweeps up (–; used by
    /// the kinematics checks).
    pub phi0_interior: f64,
    /// φ_comp: mean φ of the compacted bed just behind the front's tail, run's geometry (–).
    pub phi_comp_measured: f64,
    /// Its standard deviation over the steady window (–).
    pub phi_comp_measured_std: f64,
    /// The plug's velocity: mean u_p over the middle half of the compacted bed, over the
    /// plug window's records where that plug is flat (m/s; null where none is).
    pub u_plug: f64,
    /// Its standard deviation over those records (m/s).
    pub u_plug_std: f64,
    /// The plug's solid fraction over the same cells and records, run's geometry (–).
    pub phi_plug: f64,
    /// Its standard deviation over those records (–).
    pub phi_plug_std: f64,
    /// Records of the plug's window with a flat plug.
    pub plug_records: usize,
    /// Start of the plug's window, where u_plug, phi_plug and the plug's checks are
    /// averaged: the first record from which 1 − φ0/φ_plug holds a level (the means over
    /// the window's first and last thirds of its records with a plug within 1 %, or within
    /// twice their standard error) (s); null if it never does (the last half then).
    pub t_plug: f64,
    /// Whether the plug's kinematics reached a level.
    pub plug_settled: bool,
    /// V_CF over the plug's window (m/s).
    #[serde(rename = "V_CF_plug")]
    pub v_cf_plug: f64,
    /// P_upstream over the plug's window (Pa).
    #[serde(rename = "P_upstream_plug")]
    pub p_upstream_plug: f64,
    /// phi0_measured mapped to 3D by Eq. 21 (–).
    pub phi0_3d: f64,
    /// phi_comp_measured mapped to 3D by Eq. 21 (–).
    pub phi_comp_3d: f64,
    /// The solid fraction the parcels' mass represents: mean 1 − ε over the column at
    /// t = 0 (–; used by check_momentum).
    pub phi0_eff: f64,
    /// Start of the window: the first record from which the fitted x_CF moves at constant
    /// speed (the speeds of the window's first and last thirds within 5 %) (s); null if it
    /// never does (the averages then use the last half).
    pub t_steady: f64,
    /// t_steady / (L / V_sc), the paper's time scale (–).
    pub t_steady_scaled: f64,
    /// Whether the front reached a constant speed.
    pub steady_settled: bool,
    /// History records in the window.
    pub steady_records: usize,
    /// Start of the plateau's window, where theta_plateau and T_tail_over_T0 are averaged:
    /// the first record from which θ holds a level (the means of the window's first and
    /// last thirds within 5 %, or within twice their standard error) (s); null if it never
    /// does (the last half then).
    pub t_plateau: f64,
    /// Whether θ reached a level.
    pub plateau_settled: bool,
    /// History records in the plateau's window.
    pub plateau_records: usize,
    /// Compaction-front centre x_CF at the end (m, lab frame).
    pub x_cf_final: f64,
    /// Eqs. 14, 15, 24 with Table 1's P_r, φ0 and φ_comp.
    pub predictions_table1: Predictions,
    /// The same with the measured P_upstream_steady, phi0_3d and phi_comp_3d: the paper's
    /// way (3D-equivalent fractions whatever the run's geometry).
    pub predictions_measured: Predictions,
    /// The same in the run's own geometry: P_upstream_steady, phi0_measured and
    /// phi_comp_measured in the kinematics (u/V = 1 − φ0/φ_comp, also in Eq. 24's jump
    /// condition), the parcels' mass as phi0_eff ρ_p in the momentum (equal to
    /// predictions_measured in 3D).
    pub predictions_own_geometry: Predictions,
    /// Kinematics: u_comp / V_CF against 1 − φ0_interior/φ_comp (run's geometry).
    pub check_kinematics: Check,
    /// Momentum: u_comp V_CF against (P_upstream − P0) / (ρ_p φ0_eff) (m²/s²).
    pub check_momentum: Check,
    /// Kinematics with the plug's state: u_plug / V_CF_plug against 1 − φ0_interior/φ_plug.
    pub check_kinematics_plug: Check,
    /// Momentum with the plug's state: u_plug V_CF_plug against (P_upstream_plug − P0) /
    /// (ρ_p φ0_eff) (m²/s²).
    pub check_momentum_plug: Check,
    /// The plateau: theta_plateau against theta_plateau_gas_balance.
    pub check_plateau: Check,
    /// The parcels' momentum gain over the steady window, per unit of their mass per
    /// length: L dΣm u_x/dt / Σ m, the force per cross-section that accelerates them over
    /// ρ_p φ0_eff (m²/s²).
    pub parcel_force: f64,
    /// The jump's part of check_momentum: u_comp V_CF against parcel_force (m²/s²), the
    /// share of the parcels' momentum gain that the front's jump accounts for.
    pub check_momentum_jump: Check,
    /// The drive's part of check_momentum: parcel_force against (P_upstream − P0) / (ρ_p
    /// φ0_eff) (m²/s²), the share of the driving pressure that reaches the parcels.
    /// (1 + jump.rel_error)(1 + drive.rel_error) = 1 + check_momentum.rel_error.
    pub check_momentum_drive: Check,
}

/// The theory's front for a given pressure and pair of solid fractions.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Predictions {
    /// Driving pressure (Pa).
    #[serde(rename = "P")]
    pub p: f64,
    /// Initial solid fraction (–; 3D but in predictions_own_geometry).
    pub phi0: f64,
    /// Compacted solid fraction (–; 3D but in predictions_own_geometry).
    pub phi_comp: f64,
    /// Eq. 14's compacted-bed velocity (m/s).
    pub u_comp_eq14: f64,
    /// Eq. 15's compaction-front speed (m/s).
    #[serde(rename = "V_CF_eq15")]
    pub v_cf_eq15: f64,
    /// Eq. 24's isothermal plateau (–).
    pub theta_plateau_eq24_iso: f64,
    /// Eqs. 24-25's non-isothermal plateau, gas at T_r (–).
    pub theta_plateau_eq24_noniso: f64,
}

/// A measured quantity against what the theory expects of it.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Check {
    /// Measured value (unit of the check).
    pub measured: f64,
    /// Expected value (unit of the check).
    pub expected: f64,
    /// (measured − expected) / expected (–).
    pub rel_error: f64,
}

impl Check {
    /// `measured` against `expected`, with their relative difference.
    pub fn new(measured: f64, expected: f64) -> Check {
        Check {
            measured,
            expected,
            rel_error: (measured - expected) / expected,
        }
    }
}

/// Momentum changes since t = 0 and what crossed the boundaries, x components (N s).
#[derive(Debug, Clone, Default, Serialize)]
pub struct MomentumBudget {
    /// Change of the gas's momentum (N s).
    pub gas_change: f64,
    /// Change of the parcels' momentum (N s).
    pub parcel_change: f64,
    /// Momentum the gas carried out through its boundary faces, pressure included (N s).
    pub gas_outflow: f64,
    /// Pressure impulse on the solid through the ends, ∓A(1 − ε_f)P at the end faces (N s).
    pub solid_through_ends: f64,
    /// Impulse of the parcels' walls on the parcels (of what holds a frozen bed) (N s).
    pub walls: f64,
    /// Drag impulse the parcels received (N s).
    pub drag_on_parcels: f64,
    /// Drag impulse the gas gave up (N s).
    pub drag_from_gas: f64,
    /// Pressure impulse on the parcels (N s).
    pub pressure_on_parcels: f64,
    /// Impulse of the nozzling P∇ε on the gas (N s).
    pub nozzling_to_gas: f64,
    /// gas change + parcel change + gas outflow − solid through ends − walls (N s).
    pub residual: f64,
    /// |residual| / (|gas outflow| + |solid through ends| + |walls|) (–).
    pub rel_error: f64,
}

/// Energy changes since t = 0 and the transfers between gas and parcels (J).
#[derive(Debug, Clone, Default, Serialize)]
pub struct EnergyBudget {
    /// Change of gas energy, plus what left through the ends (J).
    pub gas_change_with_outflow: f64,
    /// Change of the parcels' kinetic + elastic energy (J).
    pub parcel_mechanical_change: f64,
    /// Work of the drag on the parcels (J).
    pub drag_work_on_parcels: f64,
    /// Work of the pressure force on the parcels (J).
    pub pressure_work_on_parcels: f64,
    /// Energy the nozzling term added to the gas (J).
    pub nozzling_energy_to_gas: f64,
    /// Drag work + pressure work − parcel change: what the contacts dissipated (J).
    pub contact_dissipation: f64,
    /// ΔE_gas + outflow + drag work from the gas − nozzling: the gas's own residual (J).
    pub gas_residual: f64,
    /// Energy the gas carried out through its boundary faces (J).
    pub gas_outflow: f64,
    /// Drag work the gas gave up (J).
    pub drag_work_from_gas: f64,
    /// Nozzling energy + pressure work on the parcels: the energy the pressure coupling
    /// creates, which a conserving form keeps near zero (J).
    pub nozzling_not_conserved: f64,
}

/// Wall-clock time of the time loop by part (s).
#[derive(Debug, Clone, Default, Serialize)]
pub struct Seconds {
    /// Gas: CFL and SSP-RK3 (s).
    pub gas: f64,
    /// DEM sub-cycles: contacts, Verlet, the drag kicks (s).
    pub parcels: f64,
    /// Deposition, interpolation, drag rates, exchange sources (s).
    pub coupling: f64,
    /// Output: profiles, history, parcels, VTK, checkpoints (s).
    pub output: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_numbers_are_written_as_null() {
        let map = to_map(&Restitution {
            pair: f64::NAN,
            wall: f64::INFINITY,
        })
        .unwrap();
        assert_eq!(map["pair"], Value::Null);
        assert_eq!(map["wall"], Value::Null);
    }

    #[test]
    fn absent_groups_leave_no_keys_and_null_options_stay() {
        let map = to_map(&DemResults::default()).unwrap();
        assert!(!map.contains_key("phi_target"));
        assert!(!map.contains_key("restitution_measured"));
        assert_eq!(map["parcel_steps_per_second"], Value::Null);
        let keys: Vec<&str> = map.keys().map(String::as_str).collect();
        assert_eq!(keys[..3], ["parcels", "dimension", "threads"]);
    }
}
