//! A campaign's figures against φ0, one set of points per Mach number, each point the
//! ensemble mean with its standard error as an error bar, beside the theory along Table
//! 1's rows: Figs. 5b, 7, 14, 16 and 17, w_CF and φ_comp.

use std::path::Path;

use crate::drivers::sweep::table1_curve;
use crate::error::Result;
use crate::output::{
    self,
    plot::{self, Chart, Legend, Series, Style},
};
use crate::theory::TheoryRow;

use super::RowResult;
use super::table::statistics;

/// φ0,cr: the initial solid fraction above which the paper finds no velocity spike
/// (Fig. 14).
pub const PHI0_CRITICAL: f64 = 0.6;

/// Writes every figure into `plots`.
pub fn write(plots: &Path, rows: &[RowResult]) -> Result<()> {
    output::create_dir(plots)?;
    velocities(plots, rows)?;
    plateau(plots, rows)?;
    for (key, file, title) in [
        ("velocity_spike", "fig14_velocity_spike.png", "Fig. 14"),
        (
            "temperature_spike",
            "fig16_temperature_spike.png",
            "Fig. 16",
        ),
    ] {
        let mut spikes = chart(&format!("{title}: {key} against phi0"), key);
        measured(&mut spikes, rows, key, 1.0, key);
        let (lo, hi) = y_extent(&spikes);
        spikes.series.push(Series::new(
            "phi0,cr = 0.6",
            vec![(PHI0_CRITICAL, lo), (PHI0_CRITICAL, hi)],
            Style::Dashed,
        ));
        write_with_legend_room(&plots.join(file), spikes)?;
    }
    upstream_pressure(plots, rows)?;
    let mut width = chart("Front width w_CF against phi0", "w_CF (mm)");
    measured(&mut width, rows, "w_cf", 1e3, "w_CF");
    write_with_legend_room(&plots.join("w_cf_vs_phi0.png"), width)?;
    let mut phi = chart("phi_comp against Table 1", "phi_comp (3D)");
    measured(
        &mut phi,
        rows,
        "phi_comp_3d",
        1.0,
        "phi_comp (Eq 21 of the measured)",
    );
    reference(&mut phi, rows, "Table 1", |r| r.table1.phi_comp);
    write_with_legend_room(&plots.join("phi_comp_vs_table1.png"), phi)
}

/// A chart against φ0 (its legend at the upper right; see [`write_with_legend_room`]).
fn chart(title: &str, y_label: &str) -> Chart {
    Chart {
        title: title.into(),
        x_label: "phi0 (Table 1)".into(),
        y_label: y_label.into(),
        legend: Legend::UpperRight,
        ..Chart::default()
    }
}

/// Writes the chart with its y range stretched above the data, so that the legend in the
/// upper right covers no point.
fn write_with_legend_room(path: &Path, mut chart: Chart) -> Result<()> {
    let (lo, hi) = y_extent(&chart);
    if lo.is_finite() && hi > lo {
        let span = hi - lo;
        chart.y_range = Some((lo - 0.04 * span, hi + 0.9 * span));
    }
    plot::write_png(path, &chart)
}

/// The Mach numbers of the rows, in increasing order.
fn machs(rows: &[RowResult]) -> Vec<f64> {
    let mut machs: Vec<f64> = rows.iter().map(|r| r.table1.mach).collect();
    machs.sort_by(f64::total_cmp);
    machs.dedup();
    machs
}

/// The rows of one Mach number.
fn of_mach(rows: &[RowResult], mach: f64) -> impl Iterator<Item = &RowResult> {
    rows.iter().filter(move |r| r.table1.mach == mach)
}

/// The measured `key` × `scale`, mean ± standard error, one series per Mach number.
fn measured(chart: &mut Chart, rows: &[RowResult], key: &str, scale: f64, label: &str) {
    for mach in machs(rows) {
        let (points, errors) = of_mach(rows, mach)
            .map(|r| {
                let s = statistics(r, key);
                ((r.table1.phi0, s.mean * scale), s.stderr * scale)
            })
            .unzip();
        chart.series.push(Series::with_errors(
            format!("{label}, Ms = {mach}"),
            points,
            errors,
        ));
    }
}

/// A value of each row (no error), one marker series per Mach number.
fn reference(chart: &mut Chart, rows: &[RowResult], label: &str, value: fn(&RowResult) -> f64) {
    for mach in machs(rows) {
        chart.series.push(Series::new(
            format!("{label}, Ms = {mach}"),
            of_mach(rows, mach)
                .map(|r| (r.table1.phi0, value(r)))
                .collect(),
            Style::Markers,
        ));
    }
}

/// A closed form along Table 1's rows of each Mach number: a curve over the rows' φ0 range,
/// or a marker where the Mach number has one row.
fn theory_curves(
    chart: &mut Chart,
    rows: &[RowResult],
    label: &str,
    style: Style,
    value: fn(&TheoryRow) -> f64,
) {
    for mach in machs(rows) {
        let phis: Vec<f64> = of_mach(rows, mach).map(|r| r.table1.phi0).collect();
        let lo = phis.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = phis.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (points, style) = if hi > lo {
            (table1_curve(mach, (lo, hi), value), style)
        } else {
            (
                table1_curve(mach, (lo, lo), value)[..1].to_vec(),
                Style::Markers,
            )
        };
        chart
            .series
            .push(Series::new(format!("{label}, Ms = {mach}"), points, style));
    }
}

/// The y extent of the chart's points and error bars.
fn y_extent(chart: &Chart) -> (f64, f64) {
    chart
        .series
        .iter()
        .flat_map(plot::y_values)
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
}

/// Fig. 5b: u_comp and V_CF against Eqs. 14-15 (Table 1's P_r and φc).
fn velocities(plots: &Path, rows: &[RowResult]) -> Result<()> {
    let mut chart = chart(
        "Fig. 5b: u_comp and V_CF against Eqs 14-15",
        "velocity (m/s)",
    );
    measured(&mut chart, rows, "u_comp", 1.0, "u_comp");
    measured(&mut chart, rows, "V_CF", 1.0, "V_CF");
    theory_curves(&mut chart, rows, "Eq 14", Style::Line, |t| t.u_comp);
    theory_curves(&mut chart, rows, "Eq 15", Style::Dashed, |t| t.v_cf);
    write_with_legend_room(&plots.join("fig5b_velocities.png"), chart)
}

/// Fig. 7: θ_plateau against Eq. 24 (isothermal) and Eqs. 24-25 (non-isothermal), and the
/// single-phase model's plateau.
fn plateau(plots: &Path, rows: &[RowResult]) -> Result<()> {
    let mut chart = chart("Fig. 7: theta_plateau against phi0", "theta_plateau");
    measured(&mut chart, rows, "theta_plateau", 1.0, "CMP-PIC");
    theory_curves(&mut chart, rows, "Eq 24 isothermal", Style::Line, |t| {
        t.theta_plateau_iso
    });
    theory_curves(
        &mut chart,
        rows,
        "Eq 24-25 non-isothermal",
        Style::Dashed,
        |t| t.theta_plateau_noniso,
    );
    reference(&mut chart, rows, "single-phase model", |r| {
        r.single_phase_plateau.unwrap_or(f64::NAN)
    });
    write_with_legend_room(&plots.join("fig7_theta_plateau.png"), chart)
}

/// Fig. 17: P_upstream against Table 1's P_r and Eq. 16's P5 (bar).
fn upstream_pressure(plots: &Path, rows: &[RowResult]) -> Result<()> {
    let mut chart = chart(
        "Fig. 17: P_upstream against Table 1's P_r and Eq 16's P5",
        "pressure (bar)",
    );
    measured(&mut chart, rows, "P_upstream_steady", 1e-5, "P_upstream");
    reference(&mut chart, rows, "P_r (Table 1)", |r| r.table1.p_r_bar);
    theory_curves(&mut chart, rows, "P5 (Eq 16)", Style::Dashed, |t| t.p5_bar);
    write_with_legend_room(&plots.join("fig17_p_upstream.png"), chart)
}
