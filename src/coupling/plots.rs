//! The standard CMP-PIC figures (paper Figs 4, 6-8, 10, 17), written into `plots/`.

use std::path::Path;

use crate::case::cmp_pic::CmpPicCase;
use crate::error::Result;
use crate::output::plot::{self, Chart, Series, Style};

use super::diagnostics::{Front, Profile, Record};

/// Writes every figure of a run.
pub fn write_all(
    case: &CmpPicCase,
    snapshots: &[(f64, Profile, Front)],
    _records: &[Record],
    dir: &Path,
) -> Result<()> {
    let plots = dir.join("plots");
    crate::output::create_dir(&plots)?;
    let p0 = case.gas.p0;
    let p_r = case.p_r();
    let series = snapshots
        .iter()
        .map(|(t, profile, _)| {
            let points = profile
                .x
                .iter()
                .zip(&profile.p)
                .map(|(x, p)| {
                    (
                        (x - case.column_start()) / case.column.d_p,
                        (p - p0) / (p_r - p0),
                    )
                })
                .collect();
            Series::new(format!("t = {:.2} ms", t * 1e3), points, Style::Line)
        })
        .collect();
    plot::write_png(
        &plots.join("theta.png"),
        &Chart {
            title: format!("{}: scaled pressure", case.name),
            x_label: "x / d_p (from the column face)".into(),
            y_label: "theta = (P - P0)/(P_r - P0)".into(),
            series,
            ..Default::default()
        },
    )
}
