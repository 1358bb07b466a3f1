//! `table1.csv`: one row per Table 1 row of a campaign, Table 1's values and the theory
//! beside the ensemble's mean, standard deviation, standard error and member count of
//! each measured quantity.

use std::path::Path;

use crate::error::Result;
use crate::output::csv::CsvWriter;
use crate::theory;

use super::RowResult;
use crate::drivers::ensemble::Statistics;

/// The file's name in the campaign's folder.
pub const FILE: &str = "table1.csv";

/// The reference columns after `case`: Table 1's values, the theory with them (Eqs. 14,
/// 15, 16, 24, 25), the single-phase model's plateau and the finished members.
pub const REFERENCE_COLUMNS: &[&str] = &[
    "Ms",
    "phi0_table1",
    "phi_comp_table1",
    "P_r_table1",
    "P5_eq16",
    "u_comp_eq14_table1",
    "V_CF_eq15_table1",
    "theta_plateau_eq24_iso_table1",
    "theta_plateau_eq24_noniso_table1",
    "theta_plateau_single_phase",
    "members",
];

/// The `summary.json` keys whose statistics follow, each as `<key>_mean`, `<key>_std`,
/// `<key>_stderr` and `<key>_n` (the members where it is finite).
pub const MEASURED: &[&str] = &[
    "phi0_measured",
    "phi0_3d",
    "phi_comp_measured",
    "phi_comp_3d",
    "u_comp",
    "u_plug",
    "phi_plug",
    "V_CF",
    "w_cf",
    "w_cf_over_d_p",
    "theta_plateau",
    "T_tail_over_T0",
    "theta_plateau_gas_balance",
    "P_upstream_steady",
    "velocity_spike",
    "temperature_spike",
    "t_steady",
    "t_plateau",
    "t_plug",
    "check_kinematics.measured",
    "check_kinematics.expected",
    "check_kinematics.rel_error",
    "check_momentum.measured",
    "check_momentum.expected",
    "check_momentum.rel_error",
    "check_kinematics_plug.rel_error",
    "check_momentum_plug.rel_error",
    "check_plateau.rel_error",
    "predictions_measured.P",
    "predictions_measured.u_comp_eq14",
    "predictions_measured.V_CF_eq15",
    "predictions_measured.theta_plateau_eq24_iso",
    "predictions_measured.theta_plateau_eq24_noniso",
    "predictions_own_geometry.u_comp_eq14",
    "predictions_own_geometry.V_CF_eq15",
    "predictions_own_geometry.theta_plateau_eq24_iso",
    "predictions_own_geometry.theta_plateau_eq24_noniso",
];

/// The statistics of `key` over a row's finished members (n = 0 where none has it).
pub fn statistics<'a>(row: &'a RowResult, key: &str) -> std::borrow::Cow<'a, Statistics> {
    match row.ensemble.statistics.get(key) {
        Some(s) => std::borrow::Cow::Borrowed(s),
        None => std::borrow::Cow::Owned(Statistics::of(&[])),
    }
}

/// The header: `case`, the reference columns, then four per measured key.
pub fn header() -> Vec<String> {
    let mut header = vec!["case".to_string()];
    header.extend(REFERENCE_COLUMNS.iter().map(|c| c.to_string()));
    for key in MEASURED {
        for stat in ["mean", "std", "stderr", "n"] {
            header.push(format!("{key}_{stat}"));
        }
    }
    header
}

/// Writes `table1.csv` to `path`; an undefined value (NaN) is an empty field.
pub fn write(path: &Path, rows: &[RowResult]) -> Result<()> {
    let header = header();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut table = CsvWriter::create(path, &header)?;
    for row in rows {
        let t = &row.table1;
        let th = theory::evaluate_table1(t);
        let mut values = vec![
            t.mach,
            t.phi0,
            t.phi_comp,
            t.p_r_bar * 1e5,
            th.p5_bar * 1e5,
            th.u_comp,
            th.v_cf,
            th.theta_plateau_iso,
            th.theta_plateau_noniso,
            row.single_phase_plateau.unwrap_or(f64::NAN),
            row.ensemble.finished as f64,
        ];
        for key in MEASURED {
            let s = statistics(row, key);
            values.extend([s.mean, s.std, s.stderr, s.n as f64]);
        }
        table.labelled_sparse_row(&[&t.case], &values)?;
    }
    table.finish()
}
