//! CMP-PIC diagnostics (docs/physics.md §3.5): span-averaged profiles, the upstream surface, the
//! compaction front (tail, centre, head), u_comp, φ_comp, the plateau and the spikes, and
//! the steady-window averages of a run.

use super::stepper::CoupledSimulation;

/// Span-averaged fields along x at the gas cell centres.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Profile {
    /// Cell centres (m).
    pub x: Vec<f64>,
    /// Pressure (Pa).
    pub p: Vec<f64>,
    /// Pure-gas density (kg/m³).
    pub rho: Vec<f64>,
    /// Gas velocity along x (m/s).
    pub u_f: Vec<f64>,
    /// Gas temperature (K).
    pub temperature: Vec<f64>,
    /// Deposited solid fraction in the run's geometry (2D area fraction in 2D).
    pub phi: Vec<f64>,
    /// The porosity the gas sees (3D-equivalent in 2D).
    pub eps: Vec<f64>,
    /// Mass-weighted parcel velocity along x (m/s), 0 where there are no parcels.
    pub u_p: Vec<f64>,
}

impl Profile {
    /// Span averages of the simulation's current state (cell means across y and z; u_p is
    /// mass-weighted over the span).
    pub fn of<const D: usize>(sim: &CoupledSimulation<D>) -> Self {
        let grid = sim.gas.grid();
        let prim = sim.gas.primitives();
        let gas = sim.gas.gas();
        let eps = &sim.gas.porosity().eps;
        let nx = grid.cells[0];
        let rows: Vec<usize> = grid.row_starts().collect();
        let inv = 1.0 / rows.len() as f64;
        let mut out = Profile {
            x: (0..nx).map(|i| grid.centre(0, i)).collect(),
            ..Default::default()
        };
        let mass = sim.parcel_mass();
        let momentum = &sim.parcel_momentum()[0];
        for i in 0..nx {
            let mean = |f: &dyn Fn(usize) -> f64| rows.iter().map(|&r| f(r + i)).sum::<f64>() * inv;
            out.p.push(mean(&|c| prim.p[c]));
            out.rho.push(mean(&|c| prim.rho[c]));
            out.u_f.push(mean(&|c| prim.u[0][c]));
            out.temperature
                .push(mean(&|c| gas.temperature(prim.rho[c], prim.p[c])));
            out.phi.push(mean(&|c| sim.solid_fraction()[c]));
            out.eps.push(mean(&|c| eps[c]));
            let m: f64 = rows.iter().map(|&r| mass[r + i]).sum();
            let q: f64 = rows.iter().map(|&r| momentum[r + i]).sum();
            out.u_p.push(if m > 0.0 { q / m } else { 0.0 });
        }
        out
    }

    /// Linear interpolation of `field` at `x` (clamped to the first and last centres).
    pub fn at(&self, field: &[f64], x: f64) -> f64 {
        let n = self.x.len();
        let dx = self.x[1] - self.x[0];
        let s = ((x - self.x[0]) / dx).clamp(0.0, (n - 1) as f64);
        let i = (s.floor() as usize).min(n - 2);
        let f = s - i as f64;
        field[i] * (1.0 - f) + field[i + 1] * f
    }

    /// Mean of `field` over the centres in [a, b]; NaN when none lies there.
    fn mean_over(&self, field: &[f64], a: f64, b: f64) -> f64 {
        let (sum, count) = self
            .x
            .iter()
            .zip(field)
            .filter(|(x, _)| **x >= a && **x <= b)
            .fold((0.0, 0usize), |(s, n), (_, v)| (s + v, n + 1));
        if count == 0 {
            f64::NAN
        } else {
            sum / count as f64
        }
    }

    /// Most downstream x where `field` crosses `level` from above (interpolated between
    /// centres), searching only at or beyond `from`; NaN when it never reaches `level`.
    fn last_crossing(&self, field: &[f64], level: f64, from: f64) -> f64 {
        let n = self.x.len();
        let Some(i) = (0..n)
            .rev()
            .find(|&i| field[i] >= level && self.x[i] >= from)
        else {
            return f64::NAN;
        };
        if i + 1 == n {
            return self.x[i];
        }
        let (a, b) = (field[i], field[i + 1]);
        self.x[i] + (a - level) / (a - b) * (self.x[i + 1] - self.x[i])
    }
}

/// What the front analysis needs to know about the case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontSettings {
    /// Initial solid fraction in the run's geometry (the measured φ0).
    pub phi0: f64,
    /// Mean parcel diameter d̄ (m): u_comp is averaged from 5 d̄ behind the upstream surface.
    pub mean_parcel_diameter: f64,
    /// P0 (Pa).
    pub p0: f64,
    /// P_r (Pa) of θ.
    pub p_r: f64,
    /// T_r (K) of the temperature spike.
    pub t_r: f64,
    /// A parcel velocity below this (m/s) means no compaction yet (the packing rattles).
    pub velocity_floor: f64,
}

/// The front and the upstream surface at one instant; NaN where not defined yet.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Front {
    /// Upstream surface x_US (m).
    pub x_us: f64,
    /// Span-averaged P at x_US − Δx (Pa).
    pub p_upstream: f64,
    /// Compacted-bed velocity u_comp (m/s).
    pub u_comp: f64,
    /// CF centre, where u_p falls to half of u_comp (m).
    pub x_cf: f64,
    /// CF tail, where u_p is 95 % of u_comp (m).
    pub x_tail: f64,
    /// CF head, where u_p is 5 % of u_comp (m).
    pub x_head: f64,
    /// w_CF = head − tail (m).
    pub w_cf: f64,
    /// Mean φ over [x_US + 5 d̄, x_tail], run's geometry.
    pub phi_comp: f64,
    /// θ at CF_tail.
    pub theta_plateau: f64,
    /// (max u_f over [tail, head] − u_f,tail)/u_f,tail (Fig. 14).
    pub velocity_spike: f64,
    /// (max T over [tail, head] − T_tail)/T_r (Fig. 16).
    pub temperature_spike: f64,
}

impl Front {
    /// The diagnostics of docs/physics.md §3.5 from a span-averaged profile.
    pub fn of(profile: &Profile, s: &FrontSettings) -> Front {
        let x = &profile.x;
        let dx = x[1] - x[0];
        let threshold = 0.5 * s.phi0;
        let x_us = match profile.phi.iter().position(|&phi| phi >= threshold) {
            None => f64::NAN,
            Some(0) => x[0],
            Some(i) => {
                let (a, b) = (profile.phi[i - 1], profile.phi[i]);
                x[i - 1] + (threshold - a) / (b - a) * dx
            }
        };
        let mut front = Front {
            x_us,
            p_upstream: f64::NAN,
            u_comp: f64::NAN,
            x_cf: f64::NAN,
            x_tail: f64::NAN,
            x_head: f64::NAN,
            w_cf: f64::NAN,
            phi_comp: f64::NAN,
            theta_plateau: f64::NAN,
            velocity_spike: f64::NAN,
            temperature_spike: f64::NAN,
        };
        if x_us.is_nan() {
            return front;
        }
        front.p_upstream = profile.at(&profile.p, x_us - dx);
        let behind = x_us + 5.0 * s.mean_parcel_diameter;
        let mut u_comp = x
            .iter()
            .zip(&profile.u_p)
            .filter(|(x, _)| **x >= behind)
            .map(|(_, u)| *u)
            .fold(0.0, f64::max);
        if u_comp <= s.velocity_floor {
            return front;
        }
        // u_comp and the CF definition depend on each other: iterate (docs/physics.md §3.5)
        for _ in 0..3 {
            let tail = profile.last_crossing(&profile.u_p, 0.95 * u_comp, behind);
            let mean = profile.mean_over(&profile.u_p, behind, tail);
            if mean.is_nan() {
                break;
            }
            u_comp = mean;
        }
        let tail = profile.last_crossing(&profile.u_p, 0.95 * u_comp, x_us);
        let centre = profile.last_crossing(&profile.u_p, 0.5 * u_comp, x_us);
        let head = profile.last_crossing(&profile.u_p, 0.05 * u_comp, x_us);
        front.u_comp = u_comp;
        front.x_tail = tail;
        front.x_cf = centre;
        front.x_head = head;
        front.w_cf = head - tail;
        front.phi_comp = profile.mean_over(&profile.phi, behind, tail);
        front.theta_plateau = (profile.at(&profile.p, tail) - s.p0) / (s.p_r - s.p0);
        let u_tail = profile.at(&profile.u_f, tail);
        let t_tail = profile.at(&profile.temperature, tail);
        let in_front = |field: &[f64]| {
            x.iter()
                .zip(field)
                .filter(|(x, _)| **x >= tail && **x <= head)
                .map(|(_, v)| *v)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let u_peak = in_front(&profile.u_f).max(u_tail);
        let t_peak = in_front(&profile.temperature).max(t_tail);
        front.velocity_spike = (u_peak - u_tail) / u_tail;
        front.temperature_spike = (t_peak - t_tail) / s.t_r;
        front
    }
}

/// One `history.csv` record of the front.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Record {
    /// Time (s).
    pub t: f64,
    /// The front then.
    pub front: Front,
}

/// Averages over the steady window of a run (docs/physics.md §3.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Steady {
    /// Start of the window: the first time after which w_CF stays within ±10 % of its
    /// later mean (s); NaN if w_CF never settles (the averages then use the last half).
    pub t_steady: f64,
    /// Whether w_CF settled.
    pub settled: bool,
    /// Records in the window.
    pub records: usize,
    /// Mean u_comp (m/s).
    pub u_comp: f64,
    /// Least-squares slope of x_CF(t) over the window: V_CF (m/s).
    pub v_cf: f64,
    /// Mean w_CF (m).
    pub w_cf: f64,
    /// Mean φ_comp, run's geometry.
    pub phi_comp: f64,
    /// Mean θ at the CF tail.
    pub theta_plateau: f64,
    /// Mean P_upstream (Pa).
    pub p_upstream: f64,
    /// Mean velocity spike (see [`Front::velocity_spike`]).
    pub velocity_spike: f64,
    /// Mean temperature spike (see [`Front::temperature_spike`]).
    pub temperature_spike: f64,
}

impl Steady {
    /// The steady-window averages of the records where the front is defined and its head
    /// has not passed `head_limit` (m: the wall that holds the parcels stops the bed ahead
    /// of it); None with fewer than 4 such records.
    pub fn of(history: &[Record], head_limit: f64) -> Option<Steady> {
        let valid: Vec<&Record> = history
            .iter()
            .filter(|r| {
                r.front.w_cf.is_finite() && r.front.x_cf.is_finite() && r.front.x_head <= head_limit
            })
            .collect();
        if valid.len() < 4 {
            return None;
        }
        // The window must keep at least a quarter of the records.
        let last_start = valid.len() - valid.len().div_ceil(4);
        let settled_at = (0..=last_start).find(|&i| {
            let tail = &valid[i..];
            let mean = tail.iter().map(|r| r.front.w_cf).sum::<f64>() / tail.len() as f64;
            tail.iter()
                .all(|r| (r.front.w_cf - mean).abs() <= 0.1 * mean.abs())
        });
        let start = settled_at.unwrap_or(valid.len() / 2);
        let window = &valid[start..];
        let mean = |f: &dyn Fn(&Front) -> f64| {
            let values: Vec<f64> = window
                .iter()
                .map(|r| f(&r.front))
                .filter(|v| v.is_finite())
                .collect();
            if values.is_empty() {
                f64::NAN
            } else {
                values.iter().sum::<f64>() / values.len() as f64
            }
        };
        let n = window.len() as f64;
        let t_mean = window.iter().map(|r| r.t).sum::<f64>() / n;
        let x_mean = window.iter().map(|r| r.front.x_cf).sum::<f64>() / n;
        let (num, den) = window.iter().fold((0.0, 0.0), |(a, b), r| {
            let dt = r.t - t_mean;
            (a + dt * (r.front.x_cf - x_mean), b + dt * dt)
        });
        Some(Steady {
            t_steady: settled_at.map_or(f64::NAN, |i| valid[i].t),
            settled: settled_at.is_some(),
            records: window.len(),
            u_comp: mean(&|f| f.u_comp),
            v_cf: if den > 0.0 { num / den } else { f64::NAN },
            w_cf: mean(&|f| f.w_cf),
            phi_comp: mean(&|f| f.phi_comp),
            theta_plateau: mean(&|f| f.theta_plateau),
            p_upstream: mean(&|f| f.p_upstream),
            velocity_spike: mean(&|f| f.velocity_spike),
            temperature_spike: mean(&|f| f.temperature_spike),
        })
    }
}
