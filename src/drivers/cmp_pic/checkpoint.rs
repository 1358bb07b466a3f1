//! `checkpoint.bin`: the complete state of a cmp-pic run at a gas-step boundary, so that
//! `shockbed run --restart DIR` continues it bit for bit.
//!
//! The file is an [`output::checkpoint`] container: a header with the dimension, the case's
//! identity (the keys that fix the grid and the parcels, as `key = value` strings) and the
//! parcel count, then the payload: the coupled stepper's [`CoupledState`] (the gas solver's
//! time, steps, boundary outflow and conserved fields; the DEM simulation with its parcels
//! in storage order and its neighbour list exactly as it was; the coupling's depth, energy
//! transfers and timing) and the driver's [`DriverState`]; last a checksum. It is written
//! to a temporary name and renamed, so a crash never leaves a torn one.
//!
//! What is not stored is recomputed from what is, deterministically: the deposit (and so
//! the porosity) from the parcels, the cell grid and pair damping of the DEM, the frozen
//! per-parcel state (refrozen at the start of every gas step).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::case::cmp_pic::CmpPicCase;
use crate::coupling::diagnostics::Record;
use crate::coupling::stepper::{CoupledSimulation, CoupledState, RestoreError};
use crate::error::{Error, Result};
use crate::output::{self, checkpoint::Header};
use crate::parcels::verlet::smallest_contact_time;

use super::setup;

/// File name of the checkpoint inside a run's output folder.
pub const FILE: &str = "checkpoint.bin";

/// Format version of the payload: bump it whenever a saved state type changes (version 1
/// was the hand-written encoding; 3 added the momentum account and the gas's momentum
/// outflow; 5 the parcels' momentum and the tail's temperature in the history records, and
/// the parcels' mass in the bed; 6 the plug's state in the history records; 7 the bed's
/// interior φ0; 8 the loop's and the output's seconds so far).
const VERSION: u32 = 8;

/// Measured quantities of the initial bed (fixed at t = 0, kept across restarts).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bed {
    /// φ0 in the run's geometry (2D area fraction in 2D).
    pub phi0: f64,
    /// The deposited φ of the bed's interior, run's geometry: the mean over the cells at
    /// least [`SURFACE_CLEARANCE`](crate::coupling::diagnostics::SURFACE_CLEARANCE) mean diameters from both ends of the bed, which
    /// pack looser than its middle. It is the bed a front sweeps up.
    pub phi0_interior: f64,
    /// Its Eq. 21 image (3D-equivalent).
    pub phi0_3d: f64,
    /// The solid fraction the parcels' mass represents (mean 1 − ε over the column).
    pub phi0_eff: f64,
    /// Mean parcel diameter (m).
    pub mean_diameter: f64,
    /// The parcels' total mass Σ m (kg), in the units of their momentum.
    pub mass: f64,
}

/// The cmp-pic driver's loop state at a gas-step boundary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DriverState {
    /// Time of the next `history.csv` record (s).
    pub next_record: f64,
    /// Snapshots written so far (numbers the VTK files).
    pub snapshots: u64,
    /// The history records so far, for the steady-window analysis of the whole run.
    pub records: Vec<Record>,
    /// Gas energy at t = 0 (J), for the energy budget.
    pub initial_energy: f64,
    /// Parcels' kinetic + elastic energy at t = 0 (J).
    pub initial_parcel_energy: f64,
    /// The initial bed as measured at t = 0.
    pub bed: Bed,
    /// Energy the settled bed kept relative to the packing.
    pub settle_residual: f64,
    /// Wall-clock seconds the time loop spent in steps so far, over every invocation that
    /// led here (the summary's `wall_seconds`).
    pub step_seconds: f64,
    /// Wall-clock seconds the time loop spent writing output so far (`seconds.output`).
    pub output_seconds: f64,
}

/// The keys that fix the grid and the parcel set, with their values: a checkpoint only
/// continues a case that agrees on all of them.
fn identity(case: &CmpPicCase) -> Vec<(String, String)> {
    let c = &case.column;
    let num = crate::case::num;
    vec![
        ("column.dimension", c.dimension.to_string()),
        ("column.length", num(c.length)),
        ("column.upstream", num(c.upstream)),
        (
            "column.span",
            format!(
                "[{}]",
                c.span
                    .iter()
                    .map(|&s| num(s))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ),
        ("grid.dx", num(case.grid.dx)),
        ("column.phi0", num(c.phi0)),
        ("column.phi_2d", c.phi_2d.map_or("(none)".into(), num)),
        ("column.d_min", num(c.d_min)),
        ("column.d_max", num(c.d_max)),
        ("column.rho_p", num(c.rho_p)),
        ("initial.parcels", json(&case.initial.parcels)),
        ("initial.gas", json(&case.initial.gas)),
        ("initial.seed", case.initial.seed.to_string()),
        ("parcels", json(&case.parcels)),
        ("packing", json(&case.packing)),
    ]
    .into_iter()
    .map(|(key, value)| (key.to_string(), value))
    .collect()
}

/// One-line JSON of a case table, for [`identity`].
fn json(value: &impl serde::Serialize) -> String {
    serde_json::to_string(value).unwrap_or_default()
}

/// Writes the checkpoint of `sim` and the driver's `state` to `path` (via a temporary
/// file in the same folder, renamed over the old checkpoint).
pub fn write<const D: usize>(
    path: &Path,
    case: &CmpPicCase,
    sim: &CoupledSimulation<D>,
    state: &DriverState,
) -> Result<()> {
    let header = Header {
        dimension: D,
        identity: identity(case),
        parcels: sim.dem.parcels.len(),
    };
    output::checkpoint::write(path, VERSION, &header, &(sim.save(), state))
}

/// Reads the checkpoint at `path` and continues it under `case` (which must agree on the
/// grid and the parcel set: otherwise a [`CaseError`](crate::case::CaseError), exit code
/// 2, naming the key).
///
/// Errors: no file there → `CaseError` (exit 2); a file that is not a checkpoint, is
/// truncated, fails its checksum or holds an inconsistent state → [`Error::Checkpoint`]
/// (exit 1).
pub fn read<const D: usize>(
    path: &Path,
    case: &CmpPicCase,
) -> Result<(CoupledSimulation<D>, DriverState)> {
    let (header, (saved, state)): (Header, (CoupledState<D>, DriverState)) =
        output::checkpoint::read(path, VERSION, D, &identity(case))?;
    let bad = |message: String| Error::Checkpoint {
        path: path.to_path_buf(),
        message,
    };
    let count = saved.dem.parcels.len();
    if count != header.parcels {
        return Err(bad(format!(
            "{count} parcels stored, {} announced",
            header.parcels
        )));
    }
    let law = setup::contact_law(case);
    let dem_dt = case.numerics.dt_fraction * smallest_contact_time(&saved.dem.parcels.mass, &law);
    let sim = CoupledSimulation::from_checkpoint(
        setup::gas_solver::<D>(case)?,
        law,
        setup::options(case, dem_dt),
        setup::periodic(case),
        saved,
    )
    .map_err(|e| match e {
        RestoreError::Invalid(message) => bad(message),
        RestoreError::Step(e) => e.into(),
    })?;
    Ok((sim, state))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coupling::diagnostics::Front;
    use crate::coupling::stepper::{CouplingState, EnergyTransfers, MomentumAccount, Timing};
    use crate::gas::Outflow;
    use crate::gas::state::{Fields, SolverState};
    use crate::parcels::{ContactLaw, Domain, Parcels, Simulation};

    /// [`VERSION`] and the FNV-1a of the payload of [`tiny_payload`] in that version.
    const LAYOUT: (u32, u64) = (8, 0x50e4_630e_777b_d14d);

    /// A payload with every saved type in it, each field a different value.
    fn tiny_payload() -> (CoupledState<2>, DriverState) {
        let mut parcels = Parcels::<2>::new();
        parcels.push([1e-3, 2e-3], [0.5, -0.25], 4e-4, 8e-8, 3e-4);
        parcels.push([1.35e-3, 2e-3], [0.0, 0.125], 3.5e-4, 6e-8, 2.5e-4);
        let domain = Domain::with_walls([1e-2, 5e-3], [false, true]);
        let dem = Simulation::new(parcels, domain, ContactLaw::new(1e3, 0.9), 1e-7, 1e-4);
        let mut conserved = Fields::<2>::zeros(3);
        for (k, f) in conserved.components_mut().enumerate() {
            f[k % 3] = 1.0 + k as f64;
        }
        let gas = SolverState {
            t: 1.5e-5,
            steps: 300,
            outflow: Outflow {
                mass: 1e-6,
                momentum: [3e-4, -5e-5, 0.0],
                energy: -2e-3,
            },
            conserved,
        };
        let coupling = CouplingState {
            depth: 5e-3,
            transfers: EnergyTransfers {
                drag_work: 1.0,
                pressure_work: 2.0,
                nozzling: 3.0,
                drag_work_from_gas: 3.5,
            },
            momentum: MomentumAccount {
                gas_start: [21.0, 22.0],
                parcels_start: [23.0, 24.0],
                drag_on_parcels: [25.0, 26.0],
                drag_from_gas: [27.0, 28.0],
                pressure_on_parcels: [29.0, 30.0],
                nozzling_to_gas: [31.0, 32.0],
                solid_through_ends: [33.0, 34.0],
                walls: [35.0, 36.0],
            },
            timing: Timing {
                gas: 4.0,
                parcels: 5.0,
                coupling: 6.0,
            },
        };
        let front = Front {
            x_us: 1.0,
            p_upstream: 2.0,
            u_comp: 3.0,
            x_cf: 4.0,
            x_tail: 5.0,
            x_head: 6.0,
            w_cf: 7.0,
            w_cf_crossings: 7.5,
            x_cf_phi: 4.5,
            w_cf_phi: 6.5,
            phi_comp: f64::NAN,
            u_plug: 3.5,
            phi_plug: 0.64,
            theta_plateau: 9.0,
            temperature_tail: 345.0,
            velocity_spike: 10.0,
            temperature_spike: 11.0,
        };
        let state = DriverState {
            next_record: 2e-5,
            snapshots: 3,
            records: vec![Record {
                t: 1e-5,
                front,
                parcel_momentum: 2.5e-4,
            }],
            initial_energy: 12.0,
            initial_parcel_energy: 13.0,
            bed: Bed {
                phi0: 0.5,
                phi0_interior: 0.5003,
                phi0_3d: 0.4,
                phi0_eff: 0.45,
                mean_diameter: 3.75e-4,
                mass: 1.5e-3,
            },
            settle_residual: 1e-7,
            step_seconds: 14.0,
            output_seconds: 15.0,
        };
        (CoupledState { gas, dem, coupling }, state)
    }

    /// Guards the format version: a change to any saved state type (a field added,
    /// removed, reordered or retyped) changes the payload's bytes, and must come with a
    /// new [`VERSION`] so that old files are refused rather than misread.
    #[test]
    fn payload_layout_is_pinned_to_the_format_version() {
        let bytes = postcard::to_stdvec(&tiny_payload()).unwrap();
        let layout = (VERSION, output::checkpoint::checksum(&bytes));
        assert_eq!(
            layout,
            LAYOUT,
            "the checkpoint payload's layout changed: bump VERSION and set LAYOUT to \
             ({}, {:#x})",
            VERSION + u32::from(layout.1 != LAYOUT.1 && VERSION == LAYOUT.0),
            layout.1
        );
    }
}
