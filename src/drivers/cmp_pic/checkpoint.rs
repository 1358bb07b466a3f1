//! `checkpoint.bin`: the complete state of a cmp-pic run at a gas-step boundary, so that
//! `shockbed run --restart DIR` continues it bit for bit.
//!
//! Layout (little-endian throughout): the magic `SHKBCKPT`, the format version (u32), the
//! dimension (u32), the case's identity (the keys that fix the grid and the parcels, as
//! `key = value` strings) and the parcel count; then the gas (t, steps, boundary outflow,
//! the whole stored-cell arrays of ερ, ερu, ερE), the parcels in their storage order with
//! the neighbour list exactly as it was, the DEM counters and walls, the coupling's depth,
//! energy transfers and timing, and the driver's loop state (next history time, snapshots
//! written, the history records so far, the initial energies, the measured bed); last an
//! FNV-1a 64 checksum of everything before it. Vectors carry their length (u64) first.
//! The file is written to a temporary name and renamed, so a crash never leaves a torn one.
//!
//! What is not stored is recomputed from what is, deterministically: the deposit (and so
//! the porosity) from the parcels, the cell grid and pair damping of the DEM, the frozen
//! per-parcel state (refrozen at the start of every gas step).

use std::io::Write;
use std::path::Path;

use crate::case::CaseError;
use crate::case::cmp_pic::CmpPicCase;
use crate::error::{Error, Result};
use crate::gas::{Fields, Outflow};
use crate::parcels::verlet::smallest_contact_time;
use crate::parcels::{ContactLaw, Domain, NeighbourList, Parcels, SavedDem, Simulation, Wall};

use super::setup;
use crate::coupling::diagnostics::{Front, Record};
use crate::coupling::stepper::{CoupledSimulation, CouplingState, EnergyTransfers, Timing};

/// File name of the checkpoint inside a run's output folder.
pub const FILE: &str = "checkpoint.bin";

const MAGIC: &[u8; 8] = b"SHKBCKPT";
const VERSION: u32 = 1;

/// Measured quantities of the initial bed (fixed at t = 0, kept across restarts).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bed {
    /// φ0 in the run's geometry (2D area fraction in 2D).
    pub phi0: f64,
    /// Its Eq. 21 image (3D-equivalent).
    pub phi0_3d: f64,
    /// The solid fraction the parcels' mass represents (mean 1 − ε over the column).
    pub phi0_eff: f64,
    pub mean_diameter: f64,
}

/// The cmp-pic driver's loop state at a gas-step boundary.
#[derive(Clone, Debug, PartialEq)]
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
    pub bed: Bed,
    /// Energy the settled bed kept relative to the packing.
    pub settle_residual: f64,
}

/// The keys that fix the grid and the parcel set, with their values: a checkpoint only
/// continues a case that agrees on all of them.
fn identity(case: &CmpPicCase) -> Vec<(&'static str, String)> {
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
}

/// One-line JSON of a case table, for [`identity`].
fn json(value: &impl serde::Serialize) -> String {
    serde_json::to_string(value).unwrap_or_default()
}

/// FNV-1a, 64 bit.
fn checksum(data: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in data {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[derive(Default)]
struct Writer(Vec<u8>);

impl Writer {
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn len(&mut self, n: usize) {
        self.u64(n as u64);
    }
    fn f64s(&mut self, v: &[f64]) {
        self.len(v.len());
        v.iter().for_each(|&x| self.f64(x));
    }
    fn u32s(&mut self, v: &[u32]) {
        self.len(v.len());
        v.iter().for_each(|&x| self.u32(x));
    }
    fn vectors<const D: usize>(&mut self, v: &[[f64; D]]) {
        self.len(v.len());
        v.iter().flatten().for_each(|&x| self.f64(x));
    }
    fn str(&mut self, s: &str) {
        self.len(s.len());
        self.0.extend_from_slice(s.as_bytes());
    }
}

struct Reader<'a> {
    data: &'a [u8],
    at: usize,
}

type Read<T> = std::result::Result<T, String>;

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Read<&[u8]> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.data.len());
        let end = end.ok_or_else(|| format!("truncated at byte {}", self.at))?;
        let bytes = &self.data[self.at..end];
        self.at = end;
        Ok(bytes)
    }
    fn array<const N: usize>(&mut self) -> Read<[u8; N]> {
        let mut a = [0; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }
    fn u32(&mut self) -> Read<u32> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    fn u64(&mut self) -> Read<u64> {
        Ok(u64::from_le_bytes(self.array()?))
    }
    fn f64(&mut self) -> Read<f64> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// A length prefix for `item`-byte entries, checked against what is left.
    fn len(&mut self, item: usize) -> Read<usize> {
        let n = self.u64()?;
        let left = (self.data.len() - self.at) as u64;
        if n.saturating_mul(item as u64) > left {
            return Err(format!(
                "a length of {n} at byte {} runs past the end",
                self.at - 8
            ));
        }
        Ok(n as usize)
    }
    fn f64s(&mut self) -> Read<Vec<f64>> {
        let n = self.len(8)?;
        (0..n).map(|_| self.f64()).collect()
    }
    fn u32s(&mut self) -> Read<Vec<u32>> {
        let n = self.len(4)?;
        (0..n).map(|_| self.u32()).collect()
    }
    fn vectors<const D: usize>(&mut self) -> Read<Vec<[f64; D]>> {
        let n = self.len(8 * D)?;
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            let mut x = [0.0; D];
            for c in x.iter_mut() {
                *c = self.f64()?;
            }
            v.push(x);
        }
        Ok(v)
    }
    fn str(&mut self) -> Read<String> {
        let n = self.len(1)?;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|e| e.to_string())
    }
}

fn front_fields(f: &Front) -> [f64; 11] {
    [
        f.x_us,
        f.p_upstream,
        f.u_comp,
        f.x_cf,
        f.x_tail,
        f.x_head,
        f.w_cf,
        f.phi_comp,
        f.theta_plateau,
        f.velocity_spike,
        f.temperature_spike,
    ]
}

/// Writes the checkpoint of `sim` and the driver's `state` to `path` (via a temporary
/// file in the same folder, renamed over the old checkpoint).
pub fn write<const D: usize>(
    path: &Path,
    case: &CmpPicCase,
    sim: &CoupledSimulation<D>,
    state: &DriverState,
) -> Result<()> {
    let mut w = Writer::default();
    w.0.extend_from_slice(MAGIC);
    w.u32(VERSION);
    w.u32(D as u32);
    let id = identity(case);
    w.len(id.len());
    for (key, value) in &id {
        w.str(key);
        w.str(value);
    }
    let p = &sim.dem.parcels;
    w.len(p.len());
    // gas
    let gas = &sim.gas;
    w.f64(gas.time());
    w.u64(gas.steps());
    let outflow = gas.boundary_outflow();
    w.f64(outflow.mass);
    w.f64(outflow.energy);
    let q = gas.conserved();
    w.f64s(&q.mass);
    for m in &q.momentum {
        w.f64s(m);
    }
    w.f64s(&q.energy);
    // parcels, in storage order
    w.u32s(&p.id);
    w.vectors(&p.position);
    w.vectors(&p.velocity);
    w.vectors(&p.acceleration);
    w.f64s(&p.diameter);
    w.f64s(&p.mass);
    w.f64s(&p.particle_diameter);
    let list = sim.dem.neighbours();
    w.f64(list.skin);
    w.u32s(&list.start);
    w.u32s(&list.index);
    let dem = &sim.dem;
    w.f64(dem.travelled());
    w.f64(dem.time);
    w.u64(dem.steps);
    w.u64(dem.rebuilds);
    w.f64(dem.max_overlap_rel);
    w.f64(dem.dt);
    let domain = &dem.domain;
    w.f64s(&domain.low);
    w.f64s(&domain.high);
    w.u32s(&domain.periodic.map(u32::from));
    w.len(domain.walls.len());
    for wall in &domain.walls {
        w.len(wall.axis);
        w.f64(wall.normal_sign);
        w.f64(wall.position);
        w.f64(wall.velocity);
    }
    // coupling
    let c = sim.coupling_state();
    w.f64(c.depth);
    for v in [
        c.transfers.drag_work,
        c.transfers.pressure_work,
        c.transfers.nozzling,
        c.timing.gas,
        c.timing.parcels,
        c.timing.coupling,
    ] {
        w.f64(v);
    }
    // driver
    w.f64(state.next_record);
    w.u64(state.snapshots);
    w.f64(state.initial_energy);
    w.f64(state.initial_parcel_energy);
    let b = &state.bed;
    for v in [b.phi0, b.phi0_3d, b.phi0_eff, b.mean_diameter] {
        w.f64(v);
    }
    w.f64(state.settle_residual);
    w.len(state.records.len());
    for r in &state.records {
        w.f64(r.t);
        front_fields(&r.front).iter().for_each(|&v| w.f64(v));
    }
    let sum = checksum(&w.0);
    w.u64(sum);

    let tmp = path.with_extension("bin.tmp");
    let mut file = std::fs::File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
    file.write_all(&w.0)
        .and_then(|_| file.sync_all())
        .map_err(|e| Error::io(&tmp, e))?;
    drop(file);
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

/// Reads the checkpoint at `path` and continues it under `case` (which must agree on the
/// grid and the parcel set: otherwise a [`CaseError`], exit code 2, naming the key).
///
/// Errors: no file there → [`CaseError`] (exit 2); a file that is not a checkpoint, is
/// truncated or fails its checksum → [`Error::Checkpoint`] (exit 1).
pub fn read<const D: usize>(
    path: &Path,
    case: &CmpPicCase,
) -> Result<(CoupledSimulation<D>, DriverState)> {
    let data = match std::fs::read(path) {
        Ok(d) => d,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(CaseError::Argument(format!(
                "--restart: no checkpoint at {} (every cmp-pic run leaves one in its output \
                 folder; a run that failed before its first checkpoint has none)",
                path.display()
            ))
            .into());
        }
        Err(e) => return Err(Error::io(path, e)),
    };
    let bad = |message: String| Error::Checkpoint {
        path: path.to_path_buf(),
        message,
    };
    if data.len() < MAGIC.len() + 16 || &data[..MAGIC.len()] != MAGIC {
        return Err(bad("no SHKBCKPT header: not a shockbed checkpoint".into()));
    }
    let (body, tail) = data.split_at(data.len() - 8);
    let mut r = Reader { data: body, at: 8 };
    let version = r.u32().map_err(bad)?;
    if version != VERSION {
        return Err(bad(format!(
            "format version {version}; this shockbed reads version {VERSION}"
        )));
    }
    let stored = u64::from_le_bytes(tail.try_into().unwrap_or([0; 8]));
    if stored != checksum(body) {
        return Err(bad(
            "checksum mismatch: the file is corrupt or truncated".into()
        ));
    }
    let dimension = r.u32().map_err(bad)? as usize;
    let mismatch = |key: &str, saved: &str, now: &str| -> Error {
        CaseError::Argument(format!(
            "--restart: {} was written for {key} = {saved}, but the case has {key} = {now}; \
             a checkpoint only continues the case it was written for",
            path.display()
        ))
        .into()
    };
    if dimension != D {
        return Err(mismatch(
            "column.dimension",
            &dimension.to_string(),
            &D.to_string(),
        ));
    }
    let entries = r.len(16).map_err(bad)?;
    let now = identity(case);
    for _ in 0..entries {
        let key = r.str().map_err(bad)?;
        let saved = r.str().map_err(bad)?;
        if let Some((_, value)) = now.iter().find(|(k, _)| *k == key)
            && *value != saved
        {
            return Err(mismatch(&key, &saved, value));
        }
    }
    let count = r.u64().map_err(bad)? as usize;
    let cells: usize = case
        .cells()
        .iter()
        .map(|&n| n + 2 * crate::gas::grid::GHOST)
        .product();
    let law = setup::contact_law(case);
    let (gas, saved, coupling, state) = decode::<D>(&mut r, law).map_err(bad)?;
    if saved.parcels.len() != count {
        return Err(bad(format!(
            "{} parcels stored, {count} announced",
            saved.parcels.len()
        )));
    }
    if gas.0.mass.len() != cells {
        return Err(mismatch(
            "cells (stored, with ghosts)",
            &gas.0.mass.len().to_string(),
            &cells.to_string(),
        ));
    }
    check_parcels(&saved).map_err(bad)?;
    let mut solver = setup::gas_solver::<D>(case)?;
    let (fields, t, steps, outflow) = gas;
    solver.restore(fields, t, steps, outflow).map_err(bad)?;
    let dem_dt = case.numerics.dt_fraction * smallest_contact_time(&saved.parcels.mass, &saved.law);
    let dem = Simulation::from_checkpoint(saved);
    let sim = CoupledSimulation::from_checkpoint(
        solver,
        dem,
        setup::options(case, dem_dt),
        setup::periodic(case),
        coupling,
    )
    .map_err(Error::from)?;
    Ok((sim, state))
}

type Gas<const D: usize> = (Fields<D>, f64, u64, Outflow);

/// Everything after the header, in the order [`write`] puts it.
fn decode<const D: usize>(
    r: &mut Reader<'_>,
    law: ContactLaw,
) -> Read<(Gas<D>, SavedDem<D>, CouplingState, DriverState)> {
    let t = r.f64()?;
    let steps = r.u64()?;
    let outflow = Outflow {
        mass: r.f64()?,
        energy: r.f64()?,
    };
    let mass = r.f64s()?;
    let mut momentum: [Vec<f64>; D] = std::array::from_fn(|_| Vec::new());
    for m in momentum.iter_mut() {
        *m = r.f64s()?;
    }
    let energy = r.f64s()?;
    let fields = Fields {
        mass,
        momentum,
        energy,
    };
    let parcels = Parcels {
        id: r.u32s()?,
        position: r.vectors()?,
        velocity: r.vectors()?,
        acceleration: r.vectors()?,
        diameter: r.f64s()?,
        mass: r.f64s()?,
        particle_diameter: r.f64s()?,
    };
    let neighbours = NeighbourList {
        skin: r.f64()?,
        start: r.u32s()?,
        index: r.u32s()?,
    };
    let travelled = r.f64()?;
    let time = r.f64()?;
    let dem_steps = r.u64()?;
    let rebuilds = r.u64()?;
    let max_overlap_rel = r.f64()?;
    let dt = r.f64()?;
    let low = r.f64s()?;
    let high = r.f64s()?;
    let periodic = r.u32s()?;
    if low.len() != D || high.len() != D || periodic.len() != D {
        return Err("domain of another dimension".into());
    }
    let walls = (0..r.len(32)?)
        .map(|_| {
            Ok(Wall {
                axis: r.u64()? as usize,
                normal_sign: r.f64()?,
                position: r.f64()?,
                velocity: r.f64()?,
            })
        })
        .collect::<Read<Vec<Wall>>>()?;
    if walls.iter().any(|w| w.axis >= D) {
        return Err("a wall on an axis beyond the dimension".into());
    }
    let domain = Domain {
        low: std::array::from_fn(|k| low[k]),
        high: std::array::from_fn(|k| high[k]),
        periodic: std::array::from_fn(|k| periodic[k] != 0),
        walls,
    };
    let depth = r.f64()?;
    let mut v = [0.0; 6];
    for x in v.iter_mut() {
        *x = r.f64()?;
    }
    let coupling = CouplingState {
        depth,
        transfers: EnergyTransfers {
            drag_work: v[0],
            pressure_work: v[1],
            nozzling: v[2],
        },
        timing: Timing {
            gas: v[3],
            parcels: v[4],
            coupling: v[5],
        },
    };
    let next_record = r.f64()?;
    let snapshots = r.u64()?;
    let initial_energy = r.f64()?;
    let initial_parcel_energy = r.f64()?;
    let bed = Bed {
        phi0: r.f64()?,
        phi0_3d: r.f64()?,
        phi0_eff: r.f64()?,
        mean_diameter: r.f64()?,
    };
    let settle_residual = r.f64()?;
    let records = (0..r.len(96)?)
        .map(|_| {
            let t = r.f64()?;
            let mut f = [0.0; 11];
            for x in f.iter_mut() {
                *x = r.f64()?;
            }
            Ok(Record {
                t,
                front: Front {
                    x_us: f[0],
                    p_upstream: f[1],
                    u_comp: f[2],
                    x_cf: f[3],
                    x_tail: f[4],
                    x_head: f[5],
                    w_cf: f[6],
                    phi_comp: f[7],
                    theta_plateau: f[8],
                    velocity_spike: f[9],
                    temperature_spike: f[10],
                },
            })
        })
        .collect::<Read<Vec<Record>>>()?;
    if r.at != r.data.len() {
        return Err(format!("{} unread bytes at the end", r.data.len() - r.at));
    }
    let saved = SavedDem {
        parcels,
        domain,
        law,
        dt,
        time,
        steps: dem_steps,
        rebuilds,
        max_overlap_rel,
        neighbours,
        travelled,
    };
    let state = DriverState {
        next_record,
        snapshots,
        records,
        initial_energy,
        initial_parcel_energy,
        bed,
        settle_residual,
    };
    Ok(((fields, t, steps, outflow), saved, coupling, state))
}

/// The stored parcels are consistent: every field of the same length, ids a permutation
/// of 0..N, a neighbour list over them (the stepper indexes by both and would panic).
fn check_parcels<const D: usize>(saved: &SavedDem<D>) -> Read<()> {
    let p = &saved.parcels;
    let n = p.len();
    let lengths = [
        p.position.len(),
        p.velocity.len(),
        p.acceleration.len(),
        p.diameter.len(),
        p.mass.len(),
        p.particle_diameter.len(),
    ];
    if lengths.iter().any(|&l| l != n) {
        return Err("parcel fields of different lengths".into());
    }
    let mut seen = vec![false; n];
    for &id in &p.id {
        match seen.get_mut(id as usize) {
            Some(s) if !*s => *s = true,
            _ => return Err(format!("parcel id {id} repeated or out of range")),
        }
    }
    let list = &saved.neighbours;
    let ok = list.start.len() == n + 1
        && list.start.first() == Some(&0)
        && list.start.windows(2).all(|w| w[0] <= w[1])
        && list.start.last().map(|&l| l as usize) == Some(list.index.len())
        && list.index.iter().all(|&j| (j as usize) < n);
    if !ok {
        return Err("neighbour list does not fit the parcels".into());
    }
    Ok(())
}
