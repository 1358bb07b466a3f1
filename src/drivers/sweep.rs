//! `shockbed sweep`: runs a model over every Table 1 row in parallel and collects the results.

use std::path::Path;

use rayon::prelude::*;

use crate::case::{self, CaseError, builtin};
use crate::drivers::{RunContext, run_case};
use crate::error::{Error, Result};
use crate::output::csv::CsvWriter;
use crate::output::plot::{self, Chart, Series, Style};
use crate::theory;

/// One row of `sweep.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// The Table 1 case name (C-1.56-0.5).
    pub case: String,
    /// Incident shock Mach number M_s.
    pub mach: f64,
    /// Initial solid fraction φ0 (3D-equivalent).
    pub phi0: f64,
    /// The run's steady plateau (None if the run had no valid window).
    pub theta_plateau: Option<f64>,
    /// Eq 24's isothermal plateau.
    pub theta_plateau_iso: f64,
    /// Eq 25's non-isothermal plateau.
    pub theta_plateau_noniso: f64,
}

/// Runs `infiltration/<case>` for every Table 1 row into `out/<case>/`, in parallel on
/// `threads` threads; writes `out/sweep.csv` and `out/plots/theta_plateau_vs_phi0.png`.
/// `overrides` (`--set`) apply to every case.
pub fn infiltration_table1(
    out: &Path,
    overrides: &[String],
    threads: Option<usize>,
) -> Result<Vec<SweepRow>> {
    let rows = theory::table1();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| Error::Output(format!("cannot start the thread pool: {e}")))?;
    let runs: Vec<Result<SweepRow>> = pool.install(|| {
        rows.par_iter()
            .map(|row| {
                let source = builtin::find(&format!("infiltration/{}", row.case))?.source();
                let case = case::load(&source, overrides)?;
                let ctx = RunContext {
                    out_dir: out.join(&row.case),
                    quiet: true,
                    threads: Some(1),
                };
                let report = run_case(&case, &ctx)?;
                let theory = theory::evaluate_table1(row);
                Ok(SweepRow {
                    case: row.case.clone(),
                    mach: row.mach,
                    phi0: row.phi0,
                    theta_plateau: report.results.get("theta_plateau").and_then(|v| v.as_f64()),
                    theta_plateau_iso: theory.theta_plateau_iso,
                    theta_plateau_noniso: theory.theta_plateau_noniso,
                })
            })
            .collect()
    });
    let results: Vec<SweepRow> = runs.into_iter().collect::<Result<_>>()?;
    write_outputs(out, &results)?;
    Ok(results)
}

fn write_outputs(out: &Path, rows: &[SweepRow]) -> Result<()> {
    let mut csv = CsvWriter::create(
        &out.join("sweep.csv"),
        &[
            "case",
            "Ms",
            "phi0",
            "theta_plateau",
            "theta_plateau_iso",
            "theta_plateau_noniso",
        ],
    )?;
    for r in rows.iter().filter(|r| r.theta_plateau.is_some()) {
        csv.labelled_row(
            &[&r.case],
            &[
                r.mach,
                r.phi0,
                r.theta_plateau.unwrap_or_default(),
                r.theta_plateau_iso,
                r.theta_plateau_noniso,
            ],
        )?;
    }
    csv.finish()?;
    let plots = out.join("plots");
    crate::output::create_dir(&plots)?;
    let mut chart = Chart {
        title: "Plateau pressure behind the compaction front (Fig. 7)".into(),
        x_label: "phi0".into(),
        y_label: "theta_plateau".into(),
        ..Chart::default()
    };
    let mut machs: Vec<f64> = rows.iter().map(|r| r.mach).collect();
    machs.sort_by(f64::total_cmp);
    machs.dedup();
    for mach in machs {
        add_mach_series(&mut chart, rows, mach);
    }
    plot::write_png(&plots.join("theta_plateau_vs_phi0.png"), &chart)
}

/// Fig. 7's curves of one Mach number: Eq 24 and Eqs 24-25 over the rows' φ0 range
/// (Table 1's P_r and φc interpolated in φ0), and the solver's plateaus.
fn add_mach_series(chart: &mut Chart, rows: &[SweepRow], mach: f64) {
    let phis: Vec<f64> = rows
        .iter()
        .filter(|r| r.mach == mach)
        .map(|r| r.phi0)
        .collect();
    let (lo, hi) = phis
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &p| {
            (a.min(p), b.max(p))
        });
    if hi > lo {
        chart.series.push(Series::new(
            format!("Eq 24 isothermal, Ms = {mach}"),
            table1_curve(mach, (lo, hi), |t| t.theta_plateau_iso),
            Style::Line,
        ));
        chart.series.push(Series::new(
            format!("Eq 24-25 non-isothermal, Ms = {mach}"),
            table1_curve(mach, (lo, hi), |t| t.theta_plateau_noniso),
            Style::Dashed,
        ));
    }
    chart.series.push(Series::new(
        format!("single-phase solver, Ms = {mach}"),
        rows.iter()
            .filter(|r| r.mach == mach)
            .filter_map(|r| r.theta_plateau.map(|t| (r.phi0, t)))
            .collect(),
        Style::Markers,
    ));
}

/// A closed form along Table 1's rows of Mach number `mach`: `value` of
/// [`theory::evaluate`] at 51 φ0 from `lo` to `hi`, with Table 1's measured P_r and φc of
/// those rows interpolated in φ0 (the curves of Figs. 5b, 7 and 17).
pub fn table1_curve(
    mach: f64,
    (lo, hi): (f64, f64),
    value: impl Fn(&theory::TheoryRow) -> f64,
) -> Vec<(f64, f64)> {
    let table: Vec<theory::Table1Row> = theory::table1()
        .into_iter()
        .filter(|r| r.mach == mach)
        .collect();
    (0..=50)
        .map(|k| {
            let phi0 = lo + (hi - lo) * k as f64 / 50.0;
            let inputs = theory::TheoryInputs {
                mach,
                p_r: interpolate(&table, phi0, |r| r.p_r_bar * 1e5),
                phi0,
                phi_comp: interpolate(&table, phi0, |r| r.phi_comp),
                constants: theory::PaperConstants::default(),
            };
            (phi0, value(&theory::evaluate("", &inputs)))
        })
        .collect()
}

/// Piecewise-linear interpolation of `value` over rows sorted by φ0.
fn interpolate(
    rows: &[theory::Table1Row],
    phi0: f64,
    value: impl Fn(&theory::Table1Row) -> f64,
) -> f64 {
    let mut pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.phi0, value(r))).collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    match pts.windows(2).find(|w| phi0 <= w[1].0) {
        Some(w) if w[1].0 > w[0].0 => {
            w[0].1 + (phi0 - w[0].0) / (w[1].0 - w[0].0) * (w[1].1 - w[0].1)
        }
        _ => pts.last().map_or(0.0, |p| p.1),
    }
}

/// The models `sweep` can run, for its error message.
pub fn check_model(model: &str, over: &str) -> std::result::Result<(), CaseError> {
    if model != "infiltration" && model != "cmp-pic" {
        return Err(CaseError::Argument(format!(
            "--model {model}: allowed: infiltration, cmp-pic"
        )));
    }
    if over != "table1" {
        return Err(CaseError::Argument(format!(
            "--over {over}: allowed: table1"
        )));
    }
    Ok(())
}
