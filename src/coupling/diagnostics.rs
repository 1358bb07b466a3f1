//! CMP-PIC diagnostics (docs/physics.md §3.5): span-averaged profiles, the upstream surface, the
//! compaction front (tail, centre, head), u_comp, φ_comp, the plug, the plateau and the
//! spikes, and the steady-window averages of a run.

use super::erf_fit::{self, ErfFit};
use super::stepper::CoupledSimulation;
use crate::gas::profile::Profile as GasProfile;
use crate::numerics::Statistics;

/// Span-averaged fields along x at the gas cell centres: the gas solver's profile and the
/// parcels'.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// The gas: centres, ρ, u_f, P, T and the porosity the gas sees (3D-equivalent in 2D).
    pub gas: GasProfile,
    /// Deposited solid fraction in the run's geometry (2D area fraction in 2D).
    pub phi: Vec<f64>,
    /// Mass-weighted parcel velocity along x (m/s), 0 where there are no parcels.
    pub u_p: Vec<f64>,
}

impl Profile {
    /// Span averages of the simulation's current state (cell means across y and z; u_p is
    /// mass-weighted over the span).
    pub fn of<const D: usize>(sim: &CoupledSimulation<D>) -> Self {
        let grid = sim.gas.grid();
        let nx = grid.cells[0];
        let rows: Vec<usize> = grid.row_starts().collect();
        let inv = 1.0 / rows.len() as f64;
        let mass = sim.parcel_mass();
        let momentum = &sim.parcel_momentum()[0];
        let solid = sim.solid_fraction();
        let (mut phi, mut u_p) = (Vec::with_capacity(nx), Vec::with_capacity(nx));
        for i in 0..nx {
            let sum = |f: &[f64]| rows.iter().map(|&r| f[r + i]).sum::<f64>();
            phi.push(sum(solid) * inv);
            let (m, q) = (sum(mass), sum(momentum));
            u_p.push(if m > 0.0 { q / m } else { 0.0 });
        }
        Profile {
            gas: GasProfile::of(&sim.gas),
            phi,
            u_p,
        }
    }

    /// Linear interpolation of `field` at `x` (clamped to the first and last centres).
    pub fn at(&self, field: &[f64], x: f64) -> f64 {
        let n = self.gas.x.len();
        let dx = self.gas.x[1] - self.gas.x[0];
        let s = ((x - self.gas.x[0]) / dx).clamp(0.0, (n - 1) as f64);
        let i = (s.floor() as usize).min(n - 2);
        let f = s - i as f64;
        field[i] * (1.0 - f) + field[i + 1] * f
    }

    /// Whether the shock's gas has reached `x`: the pressure there exceeds P0 by
    /// [`GAS_ARRIVAL`]. The stop rule asks it of the front's head, so that a jammed bed
    /// relaxing at the far end is not the front the run stops on. It guards only the stop:
    /// mid-run a real front's head can lie in a relaxed bed below P0 (3D φ0 = 0.625,
    /// docs/reproduction.md), so the front detector does not use it.
    pub fn gas_has_reached(&self, x: f64, p0: f64) -> bool {
        x.is_finite() && self.at(&self.gas.p, x) > p0 * (1.0 + GAS_ARRIVAL)
    }

    /// Mean of `field` over the centres in [a, b]; NaN when none lies there.
    pub fn mean_over(&self, field: &[f64], a: f64, b: f64) -> f64 {
        let (sum, count) = self
            .gas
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

    /// The plug's u_p and φ: their means over the middle half of [`upstream`, `tail`]
    /// (clear of the upstream surface's ramp and of the front's slow rear),
    /// NaN unless it holds [`PLUG_MIN_CELLS`] centres and its halves' mean u_p agree within
    /// [`PLUG_FLATNESS`].
    fn plug(&self, upstream: f64, tail: f64) -> (f64, f64) {
        let quarter = 0.25 * (tail - upstream);
        let (low, high) = (upstream + quarter, tail - quarter);
        let cells = self
            .gas
            .x
            .iter()
            .filter(|x| **x >= low && **x <= high)
            .count();
        let middle = 0.5 * (low + high);
        let (first, second) = (
            self.mean_over(&self.u_p, low, middle),
            self.mean_over(&self.u_p, middle, high),
        );
        let u = self.mean_over(&self.u_p, low, high);
        let flat = (second - first).abs() <= PLUG_FLATNESS * u.abs();
        if cells < PLUG_MIN_CELLS || !flat {
            return (f64::NAN, f64::NAN);
        }
        (u, self.mean_over(&self.phi, low, high))
    }

    /// Most downstream x where `field` crosses `level` from above (interpolated between
    /// centres), searching only at or beyond `from`; NaN when it never reaches `level`.
    fn last_crossing(&self, field: &[f64], level: f64, from: f64) -> f64 {
        let n = self.gas.x.len();
        let Some(i) = (0..n)
            .rev()
            .find(|&i| field[i] >= level && self.gas.x[i] >= from)
        else {
            return f64::NAN;
        };
        if i + 1 == n {
            return self.gas.x[i];
        }
        let (a, b) = (field[i], field[i + 1]);
        self.gas.x[i] + (a - level) / (a - b) * (self.gas.x[i + 1] - self.gas.x[i])
    }
}

/// What the front analysis needs to know about the case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontSettings {
    /// Initial solid fraction in the run's geometry (the measured φ0).
    pub phi0: f64,
    /// Mean parcel diameter d̄ (m): the compacted bed is measured from 5 d̄ behind the
    /// upstream surface, in a window of [`BEHIND_TAIL`] d̄ behind the front's tail.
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

/// The relative pressure rise over P0 that marks where the shock's gas has arrived
/// ([`Profile::gas_has_reached`]). Far above round-off, far below the rise at a front's
/// head at the stop margin: 1.5e-3 or more in the densest 3D quick runs that reach it
/// (φ0 = 0.6), where a jammed bed relaxing at the far end (φ0 = 0.65) lowers P by 1.5e-2.
pub const GAS_ARRIVAL: f64 = 1e-6;

/// How far clear of the bed's upstream surface the front and the plug are measured, in
/// mean parcel diameters: φ and u_p ramp up from the free gas there. The bed's interior
/// φ0 keeps the same clearance from both ends of the bed.
pub const SURFACE_CLEARANCE: f64 = 5.0;

/// Length of the window behind the front's tail where u_comp and φ_comp are measured, in
/// mean parcel diameters.
pub const BEHIND_TAIL: f64 = 10.0;

/// The plug is flat when the mean u_p of its window's two halves differ by at most this
/// fraction of their mean.
pub const PLUG_FLATNESS: f64 = 0.05;

/// The fewest cell centres the plug's window may hold.
const PLUG_MIN_CELLS: usize = 4;

/// Half-length of the window of the erf fits around the front's centre, in w_erf: erf(8)
/// is 1 to round-off, so the window holds the whole front and about 1.7 w_erf of flat on
/// either side.
const FIT_HALF_WINDOW: f64 = 2.0;

/// The front and the upstream surface at one instant; NaN where not defined yet.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Front {
    /// Upstream surface x_US (m).
    pub x_us: f64,
    /// Span-averaged P at x_US − Δx (Pa).
    pub p_upstream: f64,
    /// Compacted-bed velocity u_comp: mean u_p over [`BEHIND_TAIL`] d̄ behind the tail (m/s).
    pub u_comp: f64,
    /// CF centre x_CF: the centre of Eq. 17's erf fitted to u_p (m).
    pub x_cf: f64,
    /// CF tail, x_CF − 0.2908 w_erf, where the fitted u_p is 95 % of its plug value (m).
    pub x_tail: f64,
    /// CF head, x_CF + 0.2908 w_erf, where it is 5 % (m).
    pub x_head: f64,
    /// w_CF = head − tail = 0.5815 w_erf of the u_p fit (m).
    pub w_cf: f64,
    /// The 5-95 % width from the level crossings of u_p itself (m).
    pub w_cf_crossings: f64,
    /// Centre of Eq. 17's erf fitted to φ (m).
    pub x_cf_phi: f64,
    /// 5-95 % width of the φ fit (m).
    pub w_cf_phi: f64,
    /// φ_comp: mean φ over the window of u_comp, run's geometry.
    pub phi_comp: f64,
    /// The plug's velocity: mean u_p over the middle half of [x_US + 5 d̄, tail] (m/s); NaN
    /// unless that window holds 4 centres or more and is flat (the means of its halves
    /// within [`PLUG_FLATNESS`]).
    pub u_plug: f64,
    /// The plug's solid fraction: mean φ over the same window, run's geometry.
    pub phi_plug: f64,
    /// θ at CF_tail.
    pub theta_plateau: f64,
    /// The gas temperature at CF_tail (K): how much the gas that crossed the front heated.
    pub temperature_tail: f64,
    /// (max u_f over [tail, head] − u_f,tail)/u_f,tail (Fig. 14).
    pub velocity_spike: f64,
    /// (max T over [tail, head] − T_tail)/T_r (Fig. 16).
    pub temperature_spike: f64,
}

impl Front {
    /// No front: every value NaN.
    const NONE: Front = Front {
        x_us: f64::NAN,
        p_upstream: f64::NAN,
        u_comp: f64::NAN,
        x_cf: f64::NAN,
        x_tail: f64::NAN,
        x_head: f64::NAN,
        w_cf: f64::NAN,
        w_cf_crossings: f64::NAN,
        x_cf_phi: f64::NAN,
        w_cf_phi: f64::NAN,
        phi_comp: f64::NAN,
        u_plug: f64::NAN,
        phi_plug: f64::NAN,
        theta_plateau: f64::NAN,
        temperature_tail: f64::NAN,
        velocity_spike: f64::NAN,
        temperature_spike: f64::NAN,
    };

    /// The diagnostics of docs/physics.md §3.5 from a span-averaged profile.
    pub fn of(profile: &Profile, s: &FrontSettings) -> Front {
        let x = &profile.gas.x;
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
            ..Front::NONE
        };
        if x_us.is_nan() {
            return front;
        }
        front.p_upstream = profile.at(&profile.gas.p, x_us - dx);
        let Some(guess) = Crossings::of(profile, x_us, s) else {
            return front;
        };
        front.w_cf_crossings = guess.head - guess.tail;
        // clear of the upstream surface, where φ and u_p ramp up from the free gas
        let clear = x_us + SURFACE_CLEARANCE * s.mean_parcel_diameter;
        let fit_around = |field: &[f64], centre: f64, width: f64| {
            let mut fitted: Option<ErfFit> = None;
            let (mut centre, mut width) = (centre, width);
            // fit, then refit on the window centred on the first fit
            for _ in 0..2 {
                let low = clear.max(centre - FIT_HALF_WINDOW * width);
                let high = centre + FIT_HALF_WINDOW * width;
                let (xs, ys): (Vec<f64>, Vec<f64>) = x
                    .iter()
                    .zip(field)
                    .filter(|(x, _)| **x >= low && **x <= high)
                    .unzip();
                fitted = erf_fit::fit(&xs, &ys, centre, width, dx).or(fitted);
                if let Some(f) = fitted {
                    (centre, width) = (f.centre, f.width);
                }
            }
            fitted
        };
        let w_erf_guess = (guess.head - guess.tail).max(dx) / (2.0 * erf_fit::TAIL_OFFSET);
        let Some(u_fit) = fit_around(&profile.u_p, guess.centre, w_erf_guess) else {
            return front;
        };
        if u_fit.behind.is_nan() || u_fit.behind <= s.velocity_floor || u_fit.centre < clear {
            return front;
        }
        let (tail, head) = (u_fit.tail(), u_fit.head());
        front.x_cf = u_fit.centre;
        front.x_tail = tail;
        front.x_head = head;
        front.w_cf = u_fit.width_5_95();
        let window_start = clear.max(tail - BEHIND_TAIL * s.mean_parcel_diameter);
        front.u_comp = profile.mean_over(&profile.u_p, window_start, tail);
        front.phi_comp = profile.mean_over(&profile.phi, window_start, tail);
        (front.u_plug, front.phi_plug) = profile.plug(clear, tail);
        if let Some(phi_fit) = fit_around(&profile.phi, u_fit.centre, u_fit.width) {
            front.x_cf_phi = phi_fit.centre;
            front.w_cf_phi = phi_fit.width_5_95();
        }
        front.theta_plateau = (profile.at(&profile.gas.p, tail) - s.p0) / (s.p_r - s.p0);
        let u_tail = profile.at(&profile.gas.u, tail);
        let t_tail = profile.at(&profile.gas.temperature, tail);
        let in_front = |field: &[f64]| {
            x.iter()
                .zip(field)
                .filter(|(x, _)| **x >= tail && **x <= head)
                .map(|(_, v)| *v)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let u_peak = in_front(&profile.gas.u).max(u_tail);
        let t_peak = in_front(&profile.gas.temperature).max(t_tail);
        front.temperature_tail = t_tail;
        front.velocity_spike = (u_peak - u_tail) / u_tail;
        front.temperature_spike = (t_peak - t_tail) / s.t_r;
        front
    }
}

/// The front from the level crossings of u_p: the first guess of the fit, and the 5-95 %
/// width reported beside it.
struct Crossings {
    tail: f64,
    centre: f64,
    head: f64,
}

impl Crossings {
    /// The most downstream crossings of 95 / 50 / 5 % of the plug velocity beyond `x_us`,
    /// the plug velocity being the mean u_p from 5 d̄ behind x_US to the 95 % crossing
    /// (iterated from the largest u_p there); None while the bed is not moving.
    fn of(profile: &Profile, x_us: f64, s: &FrontSettings) -> Option<Crossings> {
        let behind = x_us + SURFACE_CLEARANCE * s.mean_parcel_diameter;
        let mut plug = profile
            .gas
            .x
            .iter()
            .zip(&profile.u_p)
            .filter(|(x, _)| **x >= behind)
            .map(|(_, u)| *u)
            .fold(0.0, f64::max);
        if plug <= s.velocity_floor {
            return None;
        }
        for _ in 0..3 {
            let tail = profile.last_crossing(&profile.u_p, 0.95 * plug, behind);
            let mean = profile.mean_over(&profile.u_p, behind, tail);
            if mean.is_nan() {
                break;
            }
            plug = mean;
        }
        let crossing = |level: f64| profile.last_crossing(&profile.u_p, level * plug, x_us);
        let c = Crossings {
            tail: crossing(0.95),
            centre: crossing(0.5),
            head: crossing(0.05),
        };
        (c.tail.is_finite() && c.centre.is_finite() && c.head.is_finite()).then_some(c)
    }
}

/// One `history.csv` record of the front.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Record {
    /// Time (s).
    pub t: f64,
    /// The front then.
    pub front: Front,
    /// The parcels' momentum along the column then, Σ m u_x (N s, in the run's units).
    pub parcel_momentum: f64,
}

/// How much the front's speed may differ between the first and last thirds of the steady window,
/// relative to the window's speed.
pub const STEADY_SPEED_TOLERANCE: f64 = 0.05;

/// How much the plateau's θ may differ between the first and last thirds of its window,
/// relative to the window's mean (or twice the difference's standard error, if larger).
pub const PLATEAU_LEVEL_TOLERANCE: f64 = 0.05;

/// How much the plug's kinematics, u/V = 1 − φ0/φ_plug, may differ between the first and
/// last thirds of the plug's window, relative to the window's mean (or twice the
/// difference's standard error, if larger): a tenth of the jump checks' 10 % tolerance,
/// so the drift the window keeps moves the kinematics check by at most about half a per
/// cent (docs/physics.md §3.5, "Plug window", gives its effect at 0.5 % and 2 %).
pub const PLUG_LEVEL_TOLERANCE: f64 = 0.01;

/// Averages over the steady window of a run (docs/physics.md §3.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Steady {
    /// Start of the window: the first record from which the fitted centre x_CF moves at
    /// constant speed, the least-squares speeds of the window's first and last thirds
    /// agreeing within [`STEADY_SPEED_TOLERANCE`] (s); NaN if no such start leaves a quarter
    /// of the records (the averages then use the last half).
    pub t_steady: f64,
    /// Whether the front reached a constant speed.
    pub settled: bool,
    /// Records in the window.
    pub records: usize,
    /// Start of the plateau's window, where θ and the tail's temperature are averaged: the
    /// first record from which θ holds a level, the means of the window's first and last
    /// thirds agreeing within [`PLATEAU_LEVEL_TOLERANCE`] (s); NaN if no such start leaves a
    /// quarter of the records (the last half then).
    pub t_plateau: f64,
    /// Whether θ reached a level.
    pub plateau_settled: bool,
    /// Records in the plateau's window.
    pub plateau_records: usize,
    /// Least-squares slope of x_CF(t) over the window: V_CF (m/s).
    pub v_cf: f64,
    /// Standard error of that slope from the scatter of x_CF about the line (m/s).
    pub v_cf_stderr: f64,
    /// Least-squares slope of the parcels' momentum over the window: the force the
    /// parcels gain momentum by (N, in the run's units).
    pub parcel_momentum_rate: f64,
    /// u_comp (m/s).
    pub u_comp: Statistics,
    /// w_CF of the u_p fit (m).
    pub w_cf: Statistics,
    /// w_CF from the level crossings (m).
    pub w_cf_crossings: Statistics,
    /// 5-95 % width of the φ fit (m).
    pub w_cf_phi: Statistics,
    /// φ_comp, run's geometry.
    pub phi_comp: Statistics,
    /// Start of the plug's window, where the plug's state and the jump checks made with it
    /// are averaged: the first record from which the plug's kinematics 1 − φ0/φ_plug holds
    /// a level, the means over the window's first and last thirds of its records with a
    /// plug agreeing within [`PLUG_LEVEL_TOLERANCE`] (s); NaN if no such start leaves a
    /// quarter of the records and 9 with a plug (the last half then).
    pub t_plug: f64,
    /// Whether the plug's kinematics reached a level.
    pub plug_settled: bool,
    /// Least-squares slope of x_CF(t) over the plug's window (m/s).
    pub v_cf_plug: f64,
    /// P_upstream over the plug's window (Pa).
    pub p_upstream_plug: Statistics,
    /// The plug's velocity, over the plug window's records where a flat plug exists (m/s).
    pub u_plug: Statistics,
    /// The plug's solid fraction, run's geometry, over the same records.
    pub phi_plug: Statistics,
    /// θ at the CF tail, over the plateau's window.
    pub theta_plateau: Statistics,
    /// T at the CF tail (K), over the plateau's window.
    pub temperature_tail: Statistics,
    /// P_upstream (Pa).
    pub p_upstream: Statistics,
    /// The velocity spike (see [`Front::velocity_spike`]).
    pub velocity_spike: Statistics,
    /// The temperature spike (see [`Front::temperature_spike`]).
    pub temperature_spike: Statistics,
}

/// Least-squares line through (t, x): its slope and the slope's standard error.
fn line_slope(points: &[(f64, f64)]) -> (f64, f64) {
    let n = points.len() as f64;
    let t_mean = points.iter().map(|p| p.0).sum::<f64>() / n;
    let x_mean = points.iter().map(|p| p.1).sum::<f64>() / n;
    let (num, den) = points.iter().fold((0.0, 0.0), |(a, b), &(t, x)| {
        let dt = t - t_mean;
        (a + dt * (x - x_mean), b + dt * dt)
    });
    if den <= 0.0 {
        return (f64::NAN, f64::NAN);
    }
    let slope = num / den;
    let scatter: f64 = points
        .iter()
        .map(|&(t, x)| (x - x_mean - slope * (t - t_mean)).powi(2))
        .sum();
    let stderr = if points.len() > 2 {
        (scatter / (n - 2.0) / den).sqrt()
    } else {
        f64::NAN
    };
    (slope, stderr)
}

/// The fitted centre's (t, x_CF) of `records`.
fn centres(records: &[&Record]) -> Vec<(f64, f64)> {
    records.iter().map(|r| (r.t, r.front.x_cf)).collect()
}

/// Whether x_CF moves at one speed over `window`: the speeds of its first and last thirds
/// within [`STEADY_SPEED_TOLERANCE`] of the whole window's.
fn constant_speed(window: &[&Record]) -> bool {
    let third = window.len() / 3;
    let speed = line_slope(&centres(window)).0;
    let first = line_slope(&centres(&window[..third])).0;
    let last = line_slope(&centres(&window[window.len() - third..])).0;
    (first - last).abs() <= STEADY_SPEED_TOLERANCE * speed.abs()
}

/// Whether `values` hold a level: the means of their first and last thirds within
/// `tolerance` of the mean of all, or within twice their difference's standard error where
/// the scatter is larger than that (non-finite values are left out of each mean). The
/// scatter is the last third's, the level's own: a first third that scatters more than the
/// level (the transient of a front still forming) is not on it, and its spread must not
/// widen the test that lets it in.
fn holds_level(values: &[f64], tolerance: f64) -> bool {
    let third = values.len() / 3;
    let (all, first, last) = (
        Statistics::of(values),
        Statistics::of(&values[..third]),
        Statistics::of(&values[values.len() - third..]),
    );
    let scatter = 2.0 * last.std * (1.0 / first.n as f64 + 1.0 / last.n as f64).sqrt();
    (first.mean - last.mean).abs() <= (tolerance * all.mean.abs()).max(scatter)
}

/// Whether θ holds a level over `window` within [`PLATEAU_LEVEL_TOLERANCE`].
fn level_theta(window: &[&Record]) -> bool {
    let theta: Vec<f64> = window.iter().map(|r| r.front.theta_plateau).collect();
    holds_level(&theta, PLATEAU_LEVEL_TOLERANCE)
}

/// Whether the plug's kinematics 1 − φ0/φ_plug holds a level over the records of `window`
/// that have a plug (at least 9 of them) within [`PLUG_LEVEL_TOLERANCE`].
fn level_plug(window: &[&Record], phi0: f64) -> bool {
    let kinematics: Vec<f64> = window
        .iter()
        .filter(|r| r.front.phi_plug.is_finite())
        .map(|r| 1.0 - phi0 / r.front.phi_plug)
        .collect();
    kinematics.len() >= 9 && holds_level(&kinematics, PLUG_LEVEL_TOLERANCE)
}

impl Steady {
    /// The steady-window statistics of the records where the front is defined and its
    /// head has not passed `head_limit` (m: the wall that holds the parcels stops the bed
    /// ahead of it), for a bed packed at `phi0` (run's geometry); None with fewer than 9
    /// such records.
    pub fn of(history: &[Record], head_limit: f64, phi0: f64) -> Option<Steady> {
        let valid: Vec<&Record> = history
            .iter()
            .filter(|r| {
                r.front.w_cf.is_finite() && r.front.x_cf.is_finite() && r.front.x_head <= head_limit
            })
            .collect();
        if valid.len() < 9 {
            return None;
        }
        // A window keeps at least a quarter of the records, and each third at least 3.
        let last_start = valid.len() - valid.len().div_ceil(4).max(9);
        let first_from =
            |holds: &dyn Fn(&[&Record]) -> bool| (0..=last_start).find(|&i| holds(&valid[i..]));
        let settled_at = first_from(&constant_speed);
        let plateau_at = first_from(&level_theta);
        let plug_at = first_from(&|window| level_plug(window, phi0));
        let window = &valid[settled_at.unwrap_or(valid.len() / 2)..];
        let plateau = &valid[plateau_at.unwrap_or(valid.len() / 2)..];
        let plug = &valid[plug_at.unwrap_or(valid.len() / 2)..];
        let stat = |records: &[&Record], f: fn(&Front) -> f64| {
            Statistics::of(&records.iter().map(|r| f(&r.front)).collect::<Vec<_>>())
        };
        let (v_cf, v_cf_stderr) = line_slope(&centres(window));
        let momentum: Vec<(f64, f64)> = window.iter().map(|r| (r.t, r.parcel_momentum)).collect();
        Some(Steady {
            t_steady: settled_at.map_or(f64::NAN, |i| valid[i].t),
            settled: settled_at.is_some(),
            records: window.len(),
            t_plateau: plateau_at.map_or(f64::NAN, |i| valid[i].t),
            plateau_settled: plateau_at.is_some(),
            plateau_records: plateau.len(),
            t_plug: plug_at.map_or(f64::NAN, |i| valid[i].t),
            plug_settled: plug_at.is_some(),
            v_cf_plug: line_slope(&centres(plug)).0,
            p_upstream_plug: stat(plug, |f| f.p_upstream),
            v_cf,
            v_cf_stderr,
            parcel_momentum_rate: line_slope(&momentum).0,
            u_comp: stat(window, |f| f.u_comp),
            w_cf: stat(window, |f| f.w_cf),
            w_cf_crossings: stat(window, |f| f.w_cf_crossings),
            w_cf_phi: stat(window, |f| f.w_cf_phi),
            phi_comp: stat(window, |f| f.phi_comp),
            u_plug: stat(plug, |f| f.u_plug),
            phi_plug: stat(plug, |f| f.phi_plug),
            theta_plateau: stat(plateau, |f| f.theta_plateau),
            temperature_tail: stat(plateau, |f| f.temperature_tail),
            p_upstream: stat(window, |f| f.p_upstream),
            velocity_spike: stat(window, |f| f.velocity_spike),
            temperature_spike: stat(window, |f| f.temperature_spike),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SETTINGS: FrontSettings = FrontSettings {
        phi0: 0.5,
        mean_parcel_diameter: 0.8e-3,
        p0: 1e5,
        p_r: 3e5,
        t_r: 400.0,
        velocity_floor: 0.1,
    };

    /// A bed from x_us on, compacted to `phi_comp` and moving at `u_comp` behind an Eq. 17
    /// front at `centre` of erf width `w_erf`, with a ±`noise` ripple of a few cells.
    fn bed(centre: f64, w_erf: f64, u_comp: f64, phi_comp: f64, noise: f64) -> Profile {
        let x: Vec<f64> = (0..100).map(|i| 0.5e-3 + 1e-3 * i as f64).collect();
        let x_us = 0.02;
        let shape = |x: f64| libm::erf(4.0 * (x - centre) / w_erf);
        let ripple = |x: f64| noise * (2.0 * std::f64::consts::PI * x / 3.7e-3).sin();
        let in_bed = |x: f64, v: f64| if x >= x_us { v } else { 0.0 };
        let n = x.len();
        Profile {
            phi: x
                .iter()
                .map(|&x| {
                    let mid = 0.5 * (phi_comp + SETTINGS.phi0);
                    let half = 0.5 * (SETTINGS.phi0 - phi_comp);
                    in_bed(x, mid + half * shape(x) + ripple(x) * 0.1)
                })
                .collect(),
            u_p: x
                .iter()
                .map(|&x| in_bed(x, 0.5 * u_comp * (1.0 - shape(x)) + ripple(x) * u_comp))
                .collect(),
            gas: GasProfile {
                rho: vec![1.2; n],
                u: vec![50.0; n],
                p: vec![2e5; n],
                // a linear ramp, so that a value at a point shows where it was taken
                temperature: x.iter().map(|x| 300.0 + 1e3 * x).collect(),
                eps: vec![0.5; n],
                x,
            },
        }
    }

    /// 120 records 0.1 ms apart of a 4 mm front whose centre moves at `v` from 30 mm, with
    /// the fields `more` sets from the record's index and time.
    fn front_at_speed(v: f64, more: impl Fn(usize, f64, Front) -> Front) -> Vec<Record> {
        (0..120)
            .map(|k| {
                let t = 1e-4 * k as f64;
                let x_cf = 0.03 + v * t;
                let front = Front {
                    x_cf,
                    w_cf: 4e-3,
                    x_head: x_cf + 2e-3,
                    ..Front::NONE
                };
                Record {
                    t,
                    front: more(k, t, front),
                    parcel_momentum: 0.0,
                }
            })
            .collect()
    }

    /// `records`, each with the front `change` makes of it.
    fn changed(records: &[Record], change: impl Fn(&Record) -> Front) -> Vec<Record> {
        records
            .iter()
            .map(|r| Record {
                front: change(r),
                ..*r
            })
            .collect()
    }

    /// A stretch's φ, as the bed's interior takes it: the loose bed ahead of the front
    /// where it is φ0, the plug's φ_comp behind it, NaN for a range without a cell centre.
    #[test]
    fn mean_over_is_the_bed_between_the_bounds() {
        let profile = bed(0.05, 7e-3, 9.0, 0.62, 0.0);
        let phi = |a, b| profile.mean_over(&profile.phi, a, b);
        assert!((phi(0.08, 0.0999) - SETTINGS.phi0).abs() < 1e-9);
        assert!((phi(0.021, 0.03) - 0.62).abs() < 1e-6);
        assert!(phi(0.0301, 0.0302).is_nan());
    }

    /// The gas has reached a point where P exceeds P0 by more than GAS_ARRIVAL, not where
    /// it is at or below P0 (a bed relaxing ahead of the gas lowers it), nor at no point.
    #[test]
    fn gas_arrival_needs_a_pressure_rise() {
        let mut profile = bed(0.05, 7e-3, 9.0, 0.62, 0.0);
        let p0 = SETTINGS.p0;
        // the shock's gas up to 60 mm, P0 beyond it, a dip below P0 at the far end
        for (p, &x) in profile.gas.p.iter_mut().zip(&profile.gas.x) {
            *p = if x < 0.06 {
                2.0 * p0
            } else if x < 0.09 {
                p0 * (1.0 + 0.5 * GAS_ARRIVAL)
            } else {
                0.98 * p0
            };
        }
        assert!(profile.gas_has_reached(0.04, p0));
        assert!(!profile.gas_has_reached(0.07, p0));
        assert!(!profile.gas_has_reached(0.095, p0));
        assert!(!profile.gas_has_reached(f64::NAN, p0));
    }

    /// The fit recovers the front of Eq. 17 where it was put, and u_comp and φ_comp are
    /// the plug's just behind it.
    #[test]
    fn front_of_an_erf_bed_is_where_it_was_put() {
        let (centre, w_erf) = (0.0513, 7e-3);
        let f = Front::of(&bed(centre, w_erf, 9.0, 0.62, 0.0), &SETTINGS);
        assert!((f.x_us - 0.02).abs() < 1e-3, "{f:?}");
        assert!((f.x_cf - centre).abs() < 1e-6, "{f:?}");
        assert!((f.w_cf - 0.5815 * w_erf).abs() < 1e-3 * w_erf, "{f:?}");
        assert!((f.x_cf_phi - centre).abs() < 1e-6, "{f:?}");
        assert!((f.w_cf_phi - f.w_cf).abs() < 1e-3 * w_erf, "{f:?}");
        // the window behind the tail sees the plug but for the last few % of the front
        assert!(f.u_comp < 9.0 && f.u_comp > 0.97 * 9.0, "{f:?}");
        assert!(f.phi_comp > 0.617 && f.phi_comp <= 0.62, "{f:?}");
        // the crossings of a smooth profile agree with the fit
        // the crossings of a smooth profile, interpolated between centres a quarter of the
        // width apart, agree with the fit to a few %
        assert!((f.w_cf_crossings - f.w_cf).abs() < 0.1 * f.w_cf, "{f:?}");
        assert!((f.theta_plateau - 0.5).abs() < 1e-12, "{f:?}");
        assert!(
            (f.temperature_tail - (300.0 + 1e3 * f.x_tail)).abs() < 1e-9,
            "{f:?}"
        );
    }

    /// The plug's state is the plug's, where a slow rear behind the front's tail pulls
    /// u_comp down; a bed without a flat stretch has no plug.
    #[test]
    fn the_plug_is_measured_clear_of_the_front_rear() {
        let (centre, w_erf, u) = (0.0513, 7e-3, 9.0);
        let tail = centre - erf_fit::TAIL_OFFSET * w_erf;
        let mut slow_rear = bed(centre, w_erf, u, 0.62, 0.0);
        // u_p falls linearly by up to 20 % over the last 5 mm before the tail
        for (x, u_p) in slow_rear.gas.x.iter().zip(slow_rear.u_p.iter_mut()) {
            if *x > tail - 5e-3 && *x <= tail {
                *u_p *= 1.0 - 0.2 * (x - (tail - 5e-3)) / 5e-3;
            }
        }
        let f = Front::of(&slow_rear, &SETTINGS);
        assert!(f.u_comp < 0.96 * u, "the rear is in u_comp's window: {f:?}");
        assert!((f.u_plug - u).abs() < 1e-9 * u, "{f:?}");
        assert!((f.phi_plug - 0.62).abs() < 1e-9, "{f:?}");
        // on the clean bed the plug and the window behind the tail agree
        let clean = Front::of(&bed(centre, w_erf, u, 0.62, 0.0), &SETTINGS);
        assert!((clean.u_plug - u).abs() < 1e-9 * u, "{clean:?}");
        assert!(clean.u_comp > 0.97 * clean.u_plug, "{clean:?}");
        // u_p rising through the whole compacted bed: its halves differ by far more than 5 %
        let mut ramp = bed(centre, w_erf, u, 0.62, 0.0);
        let x_us = 0.02;
        for (x, u_p) in ramp.gas.x.iter().zip(ramp.u_p.iter_mut()) {
            if *x >= x_us && *x < tail {
                *u_p *= 0.2 + 0.8 * (x - x_us) / (tail - x_us);
            }
        }
        let f = Front::of(&ramp, &SETTINGS);
        assert!(
            f.x_cf.is_finite() && f.u_plug.is_nan() && f.phi_plug.is_nan(),
            "{f:?}"
        );
    }

    /// A ripple of ±5 % of u_comp on the plug moves the fitted centre by a fraction of a
    /// cell, where the 95 % crossing jumps from ripple to ripple.
    #[test]
    fn the_fit_rides_over_a_ripple() {
        let (centre, w_erf) = (0.0513, 7e-3);
        let f = Front::of(&bed(centre, w_erf, 9.0, 0.62, 0.05), &SETTINGS);
        assert!((f.x_cf - centre).abs() < 0.3e-3, "{f:?}");
        assert!((f.w_cf - 0.5815 * w_erf).abs() < 0.1 * w_erf, "{f:?}");
        assert!((f.u_comp - 9.0).abs() < 0.05 * 9.0, "{f:?}");
    }

    #[test]
    fn a_bed_at_rest_has_no_front() {
        let f = Front::of(&bed(0.05, 7e-3, 0.0, 0.62, 0.0), &SETTINGS);
        assert!(
            f.x_us.is_finite() && f.x_cf.is_nan() && f.u_comp.is_nan(),
            "{f:?}"
        );
    }

    /// A front that accelerates until t1, then moves at V: the window starts near t1, its
    /// slope is V, and the parcels' momentum rate is the force they gain it by.
    #[test]
    fn the_steady_window_starts_when_the_speed_is_constant() {
        let (v, t1, acceleration, force) = (60.0, 2e-3, 1e4, 3.0);
        let records: Vec<Record> = (0..80)
            .map(|k| {
                let t = 1e-4 * k as f64;
                let lag = if t < t1 {
                    acceleration * (t1 - t).powi(2)
                } else {
                    0.0
                };
                let x_cf = 0.03 + v * t - lag;
                let front = Front {
                    x_cf,
                    w_cf: 4e-3,
                    x_head: x_cf + 2e-3,
                    u_comp: 9.0 + if k % 2 == 0 { 0.1 } else { -0.1 },
                    ..Front::NONE
                };
                // the parcels gain momentum at a constant force, with alternating noise
                let parcel_momentum = 0.2 + force * t + if k % 2 == 0 { 1e-6 } else { -1e-6 };
                Record {
                    t,
                    front,
                    parcel_momentum,
                }
            })
            .collect();
        let s = Steady::of(&records, 1.0, SETTINGS.phi0).unwrap();
        assert!(s.settled, "{s:?}");
        assert!(s.t_steady >= 1.0e-3 && s.t_steady <= 2.2e-3, "{s:?}");
        assert!((s.v_cf - v).abs() < 1e-2 * v, "{s:?}");
        assert!(s.v_cf_stderr < 1e-2 * v, "{s:?}");
        // the window's speed is at least four times closer to V than the speed from t = 0
        let all: Vec<(f64, f64)> = records.iter().map(|r| (r.t, r.front.x_cf)).collect();
        let from_start = line_slope(&all).0;
        assert!(
            (s.v_cf - v).abs() < 0.25 * (from_start - v),
            "{from_start} vs {s:?}"
        );
        assert!((s.u_comp.mean - 9.0).abs() < 0.01, "{s:?}");
        assert!((s.u_comp.std - 0.1).abs() < 0.01, "{s:?}");
        assert!(
            (s.parcel_momentum_rate - force).abs() < 1e-3 * force,
            "{s:?}"
        );
        // records whose head has passed the wall are left out
        let cut = Steady::of(&records, 0.03 + v * 6e-3, SETTINGS.phi0).unwrap();
        assert!(cut.records < s.records, "{cut:?}");
        // an ever-accelerating front never settles
        let accelerating = changed(&records, |r| Front {
            x_cf: 0.03 + acceleration * r.t * r.t,
            ..r.front
        });
        assert!(
            !Steady::of(&accelerating, 1.0, SETTINGS.phi0)
                .unwrap()
                .settled
        );
    }

    /// θ that relaxes to a level long after the front's speed is constant (the 3D
    /// full-size run): its window starts where θ settles, not where the speed does, and its
    /// mean is the level; a θ that keeps falling never settles.
    #[test]
    fn the_plateau_window_starts_when_theta_holds_a_level() {
        let (v, level, relax) = (40.0, 0.27, 8e-4);
        let theta = |t: f64| level + 0.6 * (-t / relax).exp();
        let records = front_at_speed(v, |k, t, front| Front {
            theta_plateau: theta(t) + if k % 2 == 0 { 0.004 } else { -0.004 },
            temperature_tail: 300.0 * (1.0 + theta(t)),
            ..front
        });
        let s = Steady::of(&records, 1.0, SETTINGS.phi0).unwrap();
        assert!(s.settled && s.t_steady < 1e-4, "{s:?}");
        // 0.6 e^(−t/relax) is 5 % of the level at 2.0 ms and 1 % at 3.3 ms
        assert!(s.plateau_settled, "{s:?}");
        assert!(s.t_plateau > 1.0e-3 && s.t_plateau < 3.3e-3, "{s:?}");
        assert!((s.theta_plateau.mean - level).abs() < 0.02 * level, "{s:?}");
        // the speed's window from t = 0 would have averaged the relaxation in
        let from_start = Statistics::of(
            &records
                .iter()
                .map(|r| r.front.theta_plateau)
                .collect::<Vec<_>>(),
        );
        assert!(from_start.mean > 1.15 * level, "{from_start:?}");
        assert_eq!(s.plateau_records, s.temperature_tail.n, "{s:?}");
        let falling = changed(&records, |r| Front {
            theta_plateau: 0.9 - 60.0 * r.t,
            ..r.front
        });
        assert!(
            !Steady::of(&falling, 1.0, SETTINGS.phi0)
                .unwrap()
                .plateau_settled
        );
    }

    /// A plug still compacting after the front's speed is constant (the 3D columns): its
    /// window starts where 1 − φ0/φ_plug levels off, its means are the level's, and the
    /// plug's V_CF and P_upstream are taken over that window; a plug that keeps compacting
    /// never settles.
    #[test]
    fn the_plug_window_starts_when_the_plug_stops_compacting() {
        let (v, level, relax) = (40.0, 0.644, 1e-3);
        let phi_plug = |t: f64| level - 0.03 * (-t / relax).exp();
        let records = front_at_speed(v, |k, t, front| Front {
            // every fifth record has no flat plug
            u_plug: if k % 5 == 4 { f64::NAN } else { 9.0 },
            phi_plug: if k % 5 == 4 { f64::NAN } else { phi_plug(t) },
            p_upstream: 5.9e5 + if t < 1e-3 { 1e4 } else { 0.0 },
            ..front
        });
        let phi0 = SETTINGS.phi0;
        let s = Steady::of(&records, 1.0, phi0).unwrap();
        assert!(s.settled && s.t_steady < 1e-4, "{s:?}");
        // the thirds of the window from 1.7 ms on are the first whose 1 − φ0/φ_plug agree
        // within 1 % (worked out by hand from the rule)
        assert!(s.plug_settled, "{s:?}");
        assert!(s.t_plug > 1.2e-3 && s.t_plug < 2.5e-3, "{s:?}");
        assert!((s.phi_plug.mean - level).abs() < 1e-3, "{s:?}");
        // the steady window would have averaged the compaction in
        let steady_mean =
            Statistics::of(&records.iter().map(|r| r.front.phi_plug).collect::<Vec<_>>()).mean;
        assert!(level - steady_mean > 2e-3, "{steady_mean}");
        assert!((s.v_cf_plug - v).abs() < 1e-9 * v, "{s:?}");
        assert_eq!(s.p_upstream_plug.mean, 5.9e5, "{s:?}");
        assert!(s.p_upstream.mean > 5.9e5, "{s:?}");
        assert_eq!(s.u_plug.n, s.phi_plug.n);
        let compacting = changed(&records, |r| Front {
            phi_plug: if r.front.phi_plug.is_finite() {
                0.62 + 2.0 * r.t
            } else {
                f64::NAN
            },
            ..r.front
        });
        let c = Steady::of(&compacting, 1.0, phi0).unwrap();
        assert!(!c.plug_settled && c.t_plug.is_nan(), "{c:?}");
        // the last half: 60 records, 48 of them with a plug
        assert_eq!(c.phi_plug.n, 48, "{c:?}");
    }

    /// θ whose first records are the transient of a front still forming (θ near 1 at the
    /// tail, as in the full-size 2D runs at Ms 2.04), then a level with a ripple of ±20 %:
    /// the transient's spread must not let the window start on it. Testing the thirds
    /// against their own standard errors, the window started at t = 0, on the transient,
    /// and its mean was 2.0 times the level.
    #[test]
    fn a_transient_before_the_plateau_is_not_taken_for_its_scatter() {
        let level = 0.02;
        let ripple = [0.004, -0.002, -0.002, 0.003, -0.003];
        let records = front_at_speed(40.0, |k, _, front| Front {
            theta_plateau: match k {
                0 | 1 => 1.0,
                2 => 0.56,
                _ => level + ripple[k % 5],
            },
            ..front
        });
        let s = Steady::of(&records, 1.0, SETTINGS.phi0).unwrap();
        assert!(s.plateau_settled, "{s:?}");
        assert!(s.t_plateau > 2.5e-4, "{s:?}");
        assert!((s.theta_plateau.mean - level).abs() < 0.02 * level, "{s:?}");
    }
}
