//! The results of a cmp-pic run for `summary.json` (SPEC §3.5): what the run was, the
//! steady-window averages beside the theory, and the momentum and energy budgets.

use crate::case::cmp_pic::CmpPicCase;
use crate::coupling::CoupledSimulation;
use crate::coupling::diagnostics::{Front, Record, Steady};
use crate::drivers::results::{
    Check, CmpPicRun, CmpPicSteady, EnergyBudget, MomentumBudget, Predictions,
};
use crate::theory;

use super::STEADY_FRACTION;
use super::checkpoint::{Bed, DriverState};

/// What the run was: sizes, steps, the set-up.
pub(super) fn run_facts<const D: usize>(
    case: &CmpPicCase,
    sim: &CoupledSimulation<D>,
    start: &DriverState,
    setup_seconds: f64,
    stopped_by_front: bool,
) -> CmpPicRun {
    CmpPicRun {
        dimension: D,
        parcels: sim.dem.parcels.len(),
        cells: sim.gas.grid().interior_len(),
        threads: rayon::current_num_threads(),
        t_final: sim.time(),
        stopped_by_front,
        gas_steps: sim.gas.steps(),
        dem_steps: sim.dem.steps,
        neighbour_rebuilds: sim.dem.rebuilds,
        dt_dem_max: sim.options().dem_dt,
        setup_seconds,
        settle_energy_residual: start.settle_residual,
        p_r: case.p_r(),
        t_r: reflected_temperature(case),
    }
}

/// Eq. 26's T_r of the case's shock (K).
fn reflected_temperature(case: &CmpPicCase) -> f64 {
    theory::reflected_temperature(case.shock.mach, case.gas.gamma, case.gas.t0)
}

/// Where the energy went: gas (with what left through the ends), parcels, the exchange.
pub(super) fn energy_budget<const D: usize>(
    sim: &CoupledSimulation<D>,
    start: &DriverState,
) -> EnergyBudget {
    let transfers = sim.transfers();
    let outflow = sim.gas.boundary_outflow().energy * sim.depth();
    let gas_change = sim.gas.totals().energy * sim.depth() - start.initial_energy + outflow;
    let parcel_change = sim.dem.energy() - start.initial_parcel_energy;
    EnergyBudget {
        gas_change_with_outflow: gas_change,
        parcel_mechanical_change: parcel_change,
        drag_work_on_parcels: transfers.drag_work,
        pressure_work_on_parcels: transfers.pressure_work,
        nozzling_energy_to_gas: transfers.nozzling,
        contact_dissipation: transfers.drag_work + transfers.pressure_work - parcel_change,
        gas_residual: gas_change + transfers.drag_work_from_gas - transfers.nozzling,
        gas_outflow: outflow,
        drag_work_from_gas: transfers.drag_work_from_gas,
        nozzling_not_conserved: transfers.nozzling + transfers.pressure_work,
    }
}

/// Where the momentum went along x: gas, parcels, what crossed the boundaries.
pub(super) fn momentum_budget<const D: usize>(sim: &CoupledSimulation<D>) -> MomentumBudget {
    let b = sim.momentum_budget();
    let a = sim.momentum_account();
    MomentumBudget {
        gas_change: b.gas_change[0],
        parcel_change: b.parcel_change[0],
        gas_outflow: b.gas_outflow[0],
        solid_through_ends: b.solid_through_ends[0],
        walls: b.walls[0],
        drag_on_parcels: a.drag_on_parcels[0],
        drag_from_gas: a.drag_from_gas[0],
        pressure_on_parcels: a.pressure_on_parcels[0],
        nozzling_to_gas: a.nozzling_to_gas[0],
        residual: b.residual[0],
        rel_error: b.rel_error[0],
    }
}

/// The steady-window averages beside their Eq 14/15/24 predictions (with Table 1's φ and
/// with the measured ones) and the kinematics and momentum checks.
pub(super) fn steady(
    case: &CmpPicCase,
    bed: &Bed,
    records: &[Record],
    last: &Front,
) -> CmpPicSteady {
    let (p0, rho_p) = (case.gas.p0, case.column.rho_p);
    // the last quarter of the column is left out: the downstream wall stops the bed there
    let head_limit = case.column_start() + STEADY_FRACTION * case.column.length;
    let steady = Steady::of(records, head_limit, bed.phi0_interior);
    let get = |f: fn(&Steady) -> f64| steady.as_ref().map_or(f64::NAN, f);
    let (u_comp, v_cf, w_cf) = (
        get(|s| s.u_comp.mean),
        get(|s| s.v_cf),
        get(|s| s.w_cf.mean),
    );
    let phi_comp = get(|s| s.phi_comp.mean);
    let (u_plug, phi_plug) = (get(|s| s.u_plug.mean), get(|s| s.phi_plug.mean));
    let p_upstream = get(|s| s.p_upstream.mean);
    let phi_comp_3d = if phi_comp.is_finite() {
        case.column.phi_3d(phi_comp)
    } else {
        f64::NAN
    };
    let t_steady = get(|s| s.t_steady);
    let theta_plateau = get(|s| s.theta_plateau.mean);
    let temperature_ratio = get(|s| s.temperature_tail.mean) / case.gas.t0;
    let theta_gas_balance = theory::plateau_of_gas(
        [1.0 - bed.phi0_3d, 1.0 - phi_comp_3d],
        bed.phi0,
        phi_comp,
        temperature_ratio,
        p0,
        case.p_r(),
    );
    // the parcels' mass as φ0_eff ρ_p, with the run's own fractions in the kinematics
    let rho_p_own = rho_p * bed.phi0_eff / bed.phi0;
    // what the pressure difference across the bed gives it, per unit of its mass per length,
    // and what the parcels measurably gained
    let pressure_force = (p_upstream - p0) / (rho_p * bed.phi0_eff);
    // the same over the plug's window, where the plug's checks are made
    let (v_cf_plug, p_upstream_plug) = (get(|s| s.v_cf_plug), get(|s| s.p_upstream_plug.mean));
    let pressure_force_plug = (p_upstream_plug - p0) / (rho_p * bed.phi0_eff);
    let parcel_force = get(|s| s.parcel_momentum_rate) * case.filled_length() / bed.mass;
    CmpPicSteady {
        u_comp,
        u_comp_std: get(|s| s.u_comp.std),
        v_cf,
        v_cf_stderr: get(|s| s.v_cf_stderr),
        w_cf,
        w_cf_std: get(|s| s.w_cf.std),
        w_cf_crossings: get(|s| s.w_cf_crossings.mean),
        w_cf_crossings_std: get(|s| s.w_cf_crossings.std),
        w_cf_phi: get(|s| s.w_cf_phi.mean),
        w_cf_phi_std: get(|s| s.w_cf_phi.std),
        w_cf_over_d_p: w_cf / case.column.d_p,
        w_cf_over_d_parcel: w_cf / bed.mean_diameter,
        theta_plateau,
        theta_plateau_std: get(|s| s.theta_plateau.std),
        temperature_tail_over_t0: temperature_ratio,
        temperature_tail_over_t0_std: get(|s| s.temperature_tail.std) / case.gas.t0,
        theta_plateau_gas_balance: theta_gas_balance,
        p_upstream_steady: p_upstream,
        p_upstream_steady_std: get(|s| s.p_upstream.std),
        velocity_spike: get(|s| s.velocity_spike.mean),
        velocity_spike_std: get(|s| s.velocity_spike.std),
        temperature_spike: get(|s| s.temperature_spike.mean),
        temperature_spike_std: get(|s| s.temperature_spike.std),
        phi0_measured: bed.phi0,
        phi0_interior: bed.phi0_interior,
        phi_comp_measured: phi_comp,
        phi_comp_measured_std: get(|s| s.phi_comp.std),
        u_plug,
        u_plug_std: get(|s| s.u_plug.std),
        phi_plug,
        phi_plug_std: get(|s| s.phi_plug.std),
        plug_records: steady.as_ref().map_or(0, |s| s.u_plug.n),
        t_plug: get(|s| s.t_plug),
        plug_settled: steady.as_ref().is_some_and(|s| s.plug_settled),
        v_cf_plug,
        p_upstream_plug,
        phi0_3d: bed.phi0_3d,
        phi_comp_3d,
        phi0_eff: bed.phi0_eff,
        t_steady,
        t_steady_scaled: t_steady / time_scale(case),
        steady_settled: steady.as_ref().is_some_and(|s| s.settled),
        steady_records: steady.as_ref().map_or(0, |s| s.records),
        t_plateau: get(|s| s.t_plateau),
        plateau_settled: steady.as_ref().is_some_and(|s| s.plateau_settled),
        plateau_records: steady.as_ref().map_or(0, |s| s.plateau_records),
        x_cf_final: last.x_cf,
        predictions_table1: predictions(
            case,
            rho_p,
            case.p_r(),
            case.column.phi0,
            case.column.phi_comp,
        ),
        predictions_measured: predictions(case, rho_p, p_upstream, bed.phi0_3d, phi_comp_3d),
        predictions_own_geometry: predictions(case, rho_p_own, p_upstream, bed.phi0, phi_comp),
        check_kinematics: Check::new(u_comp / v_cf, 1.0 - bed.phi0_interior / phi_comp),
        check_momentum: Check::new(u_comp * v_cf, pressure_force),
        check_kinematics_plug: Check::new(u_plug / v_cf_plug, 1.0 - bed.phi0_interior / phi_plug),
        check_momentum_plug: Check::new(u_plug * v_cf_plug, pressure_force_plug),
        check_plateau: Check::new(theta_plateau, theta_gas_balance),
        parcel_force,
        check_momentum_jump: Check::new(u_comp * v_cf, parcel_force),
        check_momentum_drive: Check::new(parcel_force, pressure_force),
    }
}

/// The paper's time scale L / V_sc (s).
fn time_scale(case: &CmpPicCase) -> f64 {
    let p0 = case.gas.p0;
    let p5 = theory::reflected_pressure(case.shock.mach, case.gas.gamma, p0);
    let c = &case.column;
    let v_sc = theory::velocity_scale(p5, p0, c.length, case.gas.mu, c.phi0, c.d_p);
    c.length / v_sc
}

/// Eqs. 14, 15 and 24 for a driving pressure `p`, the solid fractions φ0, φ_comp and a
/// parcel density `rho_p` (ρ_p φ0 is the bed's mass per volume).
fn predictions(case: &CmpPicCase, rho_p: f64, p: f64, phi0: f64, phi_comp: f64) -> Predictions {
    let (p0, p_r) = (case.gas.p0, case.p_r());
    let t_r = reflected_temperature(case);
    Predictions {
        p,
        phi0,
        phi_comp,
        u_comp_eq14: theory::compacted_velocity(p, p0, rho_p, phi0, phi_comp),
        v_cf_eq15: theory::compaction_front_speed(p, p0, rho_p, phi0, phi_comp),
        theta_plateau_eq24_iso: theory::plateau_isothermal(phi0, phi_comp, p0, p_r),
        theta_plateau_eq24_noniso: theory::plateau_nonisothermal(
            phi0,
            phi_comp,
            p0,
            p_r,
            t_r,
            case.gas.t0,
        ),
    }
}
