//! The standard CMP-PIC figures (paper Figs 4, 6, 8, 10, 17), written into `plots/`.
//!
//! Scaled variables as in SPEC §1: θ = (P − P0)/(P_r − P0), x̃ = (x − x_col)/d_p from the
//! column's initial face, t̃ = t/t_sc and ũ_f = u_f/V_sc with V_sc from Eq 20 (with P5 of
//! Eq 16 and Table 1's φ0) and t_sc = L/V_sc.

use std::path::{Path, PathBuf};

use crate::case::cmp_pic::CmpPicCase;
use crate::error::Result;
use crate::output::csv::format_number;
use crate::output::plot::{self, Chart, DiscPicture, Legend, Series, Style};
use crate::parcels::Parcels;
use crate::theory;

use crate::coupling::diagnostics::{Front, Profile, Record};

/// Half-width of the window of the parcel picture around the CF centre (m).
const PICTURE_HALF_WIDTH: f64 = 15e-3;

/// Bar (Pa).
const BAR: f64 = 1e5;

/// The scales of the figures' axes (SPEC §1).
struct Scales {
    /// x of the column's initial face (m).
    x0: f64,
    d_p: f64,
    /// V_sc of Eq 20 (m/s).
    v_sc: f64,
    /// t_sc = L/V_sc (s).
    t_sc: f64,
    p0: f64,
    /// Table 1's (or Eq 16's) P_r (Pa).
    p_r: f64,
    /// Eq 16's P5 (Pa).
    p5: f64,
}

impl Scales {
    fn of(case: &CmpPicCase) -> Scales {
        let p0 = case.gas.p0;
        let p5 = theory::reflected_pressure(case.shock.mach, case.gas.gamma, p0);
        let c = &case.column;
        let v_sc = theory::velocity_scale(p5, p0, c.length, case.gas.mu, c.phi0, c.d_p);
        Scales {
            x0: case.column_start(),
            d_p: c.d_p,
            v_sc,
            t_sc: c.length / v_sc,
            p0,
            p_r: case.p_r(),
            p5,
        }
    }

    /// x̃ of a lab-frame x.
    fn x(&self, x: f64) -> f64 {
        (x - self.x0) / self.d_p
    }

    /// A snapshot's legend: t̃ and t in ms.
    fn time_label(&self, t: f64) -> String {
        format!("t/t_sc = {:.3} ({:.2} ms)", t / self.t_sc, t * 1e3)
    }
}

/// Writes every figure of a run into `dir/plots/`. `probe_pressures` holds one Vec per
/// record (in `records` order), one pressure (Pa) per probe in `case.output.probes` order.
pub fn write_all(
    case: &CmpPicCase,
    snapshots: &[(f64, Profile, Front)],
    records: &[Record],
    probe_pressures: &[Vec<f64>],
    dir: &Path,
) -> Result<()> {
    let plots = dir.join("plots");
    crate::output::create_dir(&plots)?;
    let figures = Figures {
        case,
        scales: Scales::of(case),
        plots,
    };
    figures.theta(snapshots)?;
    figures.gas_velocity(snapshots)?;
    figures.front(snapshots)?;
    figures.width(records)?;
    figures.probes(records, probe_pressures)?;
    figures.upstream(records)
}

// Combining tildes do not render in the charts' font: the labels spell the scales out.
const X_LABEL: &str = "(x − x_col)/d_p";
const T_LABEL: &str = "t/t_sc";

/// What every figure of a run needs.
struct Figures<'a> {
    case: &'a CmpPicCase,
    scales: Scales,
    plots: PathBuf,
}

impl Figures<'_> {
    /// A chart titled "<case>: `title`" with the axes' labels and `series`; the ranges and
    /// the legend at their defaults.
    fn chart(&self, title: &str, x_label: &str, y_label: &str, series: Vec<Series>) -> Chart {
        Chart {
            title: format!("{}: {title}", self.case.name),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series,
            ..Default::default()
        }
    }

    /// Fig. 6a: θ(x̃) at every snapshot.
    fn theta(&self, snapshots: &[(f64, Profile, Front)]) -> Result<()> {
        let (s, plots) = (&self.scales, &self.plots);
        let theta = snapshots
            .iter()
            .map(|(t, profile, _)| {
                let theta = |p: f64| (p - s.p0) / (s.p_r - s.p0);
                profile_series(s, s.time_label(*t), profile, &profile.gas.p, theta)
            })
            .collect();
        let chart = self.chart("scaled pressure", X_LABEL, "θ = (P − P0)/(P_r − P0)", theta);
        write_chart(&plots.join("theta.png"), chart, Vec::new())
    }

    /// Fig. 8a: ũ_f(x̃) in the column at every snapshot (upstream, the gas behind the
    /// incident shock is an order of magnitude faster).
    fn gas_velocity(&self, snapshots: &[(f64, Profile, Front)]) -> Result<()> {
        let (s, plots) = (&self.scales, &self.plots);
        let in_column = (0.0, self.case.column.length / s.d_p);
        let u_f = snapshots
            .iter()
            .map(|(t, profile, _)| {
                let mut series =
                    profile_series(s, s.time_label(*t), profile, &profile.gas.u, |u| u / s.v_sc);
                series
                    .points
                    .retain(|p| (in_column.0..=in_column.1).contains(&p.0));
                series
            })
            .collect();
        let title = format!("gas velocity in the column (V_sc = {:.3} m/s)", s.v_sc);
        let chart = Chart {
            x_range: Some(in_column),
            ..self.chart(&title, X_LABEL, "ũ_f = u_f/V_sc", u_f)
        };
        write_chart(&plots.join("u_f.png"), chart, Vec::new())
    }

    /// Figs 4c-d: u_p(x̃) and φ(x̃) at the last snapshot, with its CF tail, centre and head.
    fn front(&self, snapshots: &[(f64, Profile, Front)]) -> Result<()> {
        let (s, plots) = (&self.scales, &self.plots);
        if let Some((t, profile, front)) = snapshots.last() {
            let markers = [
                ("CF tail (95 %)", front.x_tail),
                ("CF centre (50 %)", front.x_cf),
                ("CF head (5 %)", front.x_head),
            ];
            for (file, field, y_label) in [
                ("u_p_profile.png", &profile.u_p, "u_p (m/s)"),
                ("phi_profile.png", &profile.phi, "φ (run's geometry)"),
            ] {
                let data = profile_series(s, s.time_label(*t), profile, field, |v| v);
                let (lo, hi) = finite_extent(data.points.iter().map(|p| p.1));
                let lines = markers
                    .iter()
                    .filter(|(_, x)| x.is_finite())
                    .map(|&(label, x)| {
                        let x = s.x(x);
                        Series::new(label, vec![(x, lo), (x, hi)], Style::Dashed)
                    })
                    .collect();
                let title = format!("compaction front at t = {:.2} ms", t * 1e3);
                let chart = Chart {
                    legend: Legend::LowerLeft,
                    ..self.chart(&title, X_LABEL, y_label, vec![data])
                };
                write_chart(&plots.join(file), chart, lines)?;
            }
        }
        Ok(())
    }

    /// Fig. 4e: w_CF/d_p(t̃).
    fn width(&self, records: &[Record]) -> Result<()> {
        let (s, plots) = (&self.scales, &self.plots);
        let w_cf = records
            .iter()
            .map(|r| (r.t / s.t_sc, r.front.w_cf / s.d_p))
            .collect();
        let series = vec![Series::new("w_CF = x_head − x_tail", w_cf, Style::Line)];
        let chart = Chart {
            legend: Legend::UpperLeft,
            ..self.chart("compaction-front width", T_LABEL, "w_CF / d_p", series)
        };
        write_chart(&plots.join("w_cf.png"), chart, Vec::new())
    }

    /// Fig. 10b: P(t) at the probes.
    fn probes(&self, records: &[Record], probe_pressures: &[Vec<f64>]) -> Result<()> {
        let probes = self
            .case
            .output
            .probes
            .iter()
            .enumerate()
            .map(|(j, distance)| {
                let points = records
                    .iter()
                    .zip(probe_pressures)
                    .filter_map(|(r, p)| Some((r.t * 1e3, p.get(j)? / BAR)))
                    .collect();
                let mm = format_number((distance * 1e3 * 1e6).round() / 1e6);
                Series::new(format!("{mm} mm from the face"), points, Style::Line)
            })
            .collect();
        let chart = Chart {
            legend: Legend::LowerRight,
            ..self.chart("pressure at the probes", "t (ms)", "P (bar)", probes)
        };
        write_chart(&self.plots.join("probes.png"), chart, Vec::new())
    }

    /// Fig. 17a: P_upstream(t) against Table 1's P_r and Eq 16's P5.
    fn upstream(&self, records: &[Record]) -> Result<()> {
        let s = &self.scales;
        let upstream: Vec<(f64, f64)> = records
            .iter()
            .map(|r| (r.t * 1e3, r.front.p_upstream / BAR))
            .collect();
        let (t_lo, t_hi) = finite_extent(upstream.iter().filter(|p| p.1.is_finite()).map(|p| p.0));
        let level = |label: String, p: f64| {
            Series::new(label, vec![(t_lo, p / BAR), (t_hi, p / BAR)], Style::Dashed)
        };
        let references = if self.case.shock.p_r_bar.is_some() {
            vec![
                level(format!("P_r (Table 1) = {:.2} bar", s.p_r / BAR), s.p_r),
                level(format!("P5 (Eq 16) = {:.2} bar", s.p5 / BAR), s.p5),
            ]
        } else {
            vec![level(
                format!("P_r = P5 (Eq 16) = {:.2} bar", s.p5 / BAR),
                s.p5,
            )]
        };
        let series = vec![Series::new("P at x_US − Δx", upstream, Style::Line)];
        let title = "pressure at the upstream surface";
        let chart = Chart {
            legend: Legend::LowerRight,
            ..self.chart(title, "t (ms)", "P_upstream (bar)", series)
        };
        write_chart(&self.plots.join("p_upstream.png"), chart, references)
    }
}

/// Fig. 4a: the 2D parcels within ±15 mm of the CF centre at time `t`, coloured by their
/// x-velocity from 0 (dark) to u_comp (yellow), into `dir/plots/parcels_velocity.png`.
/// Writes nothing in 3D or before the front has formed.
pub fn write_parcels_picture<const D: usize>(
    case: &CmpPicCase,
    parcels: &Parcels<D>,
    front: &Front,
    t: f64,
    dir: &Path,
) -> Result<()> {
    if D != 2 || !front.x_cf.is_finite() {
        return Ok(());
    }
    let span = case.column.span[0];
    let (lo, hi) = (
        front.x_cf - PICTURE_HALF_WIDTH,
        front.x_cf + PICTURE_HALF_WIDTH,
    );
    let x0 = case.column_start();
    let mm = |x: f64| x * 1e3;
    let discs: Vec<(f64, f64, f64, f64)> = (0..parcels.len())
        .filter_map(|k| {
            let [x, y] = [parcels.position[k][0], parcels.position[k][1]];
            (lo..=hi).contains(&x).then(|| {
                (
                    mm(x - x0),
                    mm(y.rem_euclid(span)),
                    mm(0.5 * parcels.diameter[k]),
                    parcels.velocity[k][0],
                )
            })
        })
        .collect();
    if discs.is_empty() {
        return Ok(());
    }
    // A defined CF centre implies u_comp above the velocity floor (> 0).
    let u_max = front.u_comp;
    let plots = dir.join("plots");
    crate::output::create_dir(&plots)?;
    plot::write_discs_png(
        &plots.join("parcels_velocity.png"),
        &DiscPicture {
            title: format!(
                "{}: parcel u_x at t = {:.2} ms (0 dark → {u_max:.1} m/s = u_comp yellow); \
                 mm from the column face, CF centre at {:.1}",
                case.name,
                t * 1e3,
                mm(front.x_cf - x0),
            ),
            discs,
            x_range: (mm(lo - x0), mm(hi - x0)),
            y_range: (0.0, mm(span)),
            value_range: (0.0, u_max),
        },
        1600,
    )
}

/// A profile field against x̃, mapped by `scale`.
fn profile_series(
    s: &Scales,
    label: String,
    profile: &Profile,
    field: &[f64],
    scale: impl Fn(f64) -> f64,
) -> Series {
    let points = profile
        .gas
        .x
        .iter()
        .zip(field)
        .map(|(&x, &v)| (s.x(x), scale(v)))
        .collect();
    Series::new(label, points, Style::Line)
}

/// The finite (min, max) of `values`; (0, 1) when there is none.
fn finite_extent(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) }
}

/// Writes `chart` with its data series that hold a finite point, followed by the reference
/// `lines` (markers, levels); writes nothing when no data series is left.
fn write_chart(path: &Path, mut chart: Chart, lines: Vec<Series>) -> Result<()> {
    chart
        .series
        .retain(|s| s.points.iter().any(|p| p.0.is_finite() && p.1.is_finite()));
    if chart.series.is_empty() {
        return Ok(());
    }
    chart.series.extend(lines);
    plot::write_png(path, &chart)
}
