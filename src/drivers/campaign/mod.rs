//! Campaigns: CMP-PIC over Table 1's rows, N packings each (`shockbed sweep --model
//! cmp-pic --over table1 --realizations N`), run as one batch of ensemble members across
//! the cores, or one member per process (`--member K`, a cluster's job array) and
//! aggregated afterwards (`--collect DIR`).
//!
//! The folder: `campaign.json` (the plan and its members by index), one folder per row
//! that is that row's ensemble (`<row>/case.toml`, `<row>/seed-<S>/`, `<row>/ensemble.json`,
//! its `members.csv` and band figures), and the aggregates: `members.csv`, `table1.csv`
//! ([`table`]), `plots/` ([`plots`]) and `single-phase/` (the infiltration model's sweep, for
//! Fig. 7). A finished member (one with a `summary.json`) is never run again; an
//! interrupted one continues from its checkpoint, whichever command meets it next.

pub mod plots;
pub mod table;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::case::{self, Case, CaseError, builtin};
use crate::error::{Error, Result};
use crate::output;
use crate::theory::{self, Table1Row};

use super::ensemble::{self, EnsembleSummary, Member};
use super::{RunContext, sweep};

/// The campaign's plan, in its folder; its presence marks the folder as a campaign's.
pub const MANIFEST: &str = "campaign.json";

/// Which of a row's built-in cases a campaign runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Size {
    /// `cmp-pic/<row>-quick` (`-3d-quick`): the 0.1 m column.
    Quick,
    /// `cmp-pic/<row>` (`-3d`): the paper's column.
    Full,
}

impl Size {
    /// `--size quick|full`.
    pub fn parse(value: &str) -> std::result::Result<Size, CaseError> {
        match value {
            "quick" => Ok(Size::Quick),
            "full" => Ok(Size::Full),
            _ => Err(CaseError::Argument(format!(
                "--size {value}: allowed: quick, full"
            ))),
        }
    }
}

/// What a campaign runs: every member is (row, seed), index row × realizations + k.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The model (`cmp-pic`).
    pub model: String,
    /// The set of cases (`table1`).
    pub over: String,
    /// The size of the built-in cases.
    pub size: Size,
    /// Their dimension, 2 or 3.
    pub dimension: u8,
    /// Packings per row: seeds `initial.seed` … `initial.seed` + N − 1.
    pub realizations: usize,
    /// The Table 1 rows, in Table 1's order.
    pub rows: Vec<String>,
    /// `--set` overrides applied to every member.
    pub set: Vec<String>,
}

/// One member of a campaign.
#[derive(Clone, Debug)]
pub struct CampaignMember {
    /// Its index (`--member K`).
    pub index: usize,
    /// Its Table 1 row.
    pub row: String,
    /// Its packing seed.
    pub seed: u64,
    /// Its case and folder.
    pub member: Member,
}

impl Plan {
    /// A plan over `rows` (comma-separated Table 1 names; `None`: every row), each row's
    /// built-in case of `size` and `dimension` with `set` applied, `realizations` seeds each.
    pub fn new(
        rows: Option<&str>,
        realizations: usize,
        size: Size,
        dimension: u8,
        set: Vec<String>,
    ) -> Result<Plan> {
        if !(2..=3).contains(&dimension) {
            return Err(
                CaseError::Argument(format!("--dimension {dimension}: allowed: 2, 3")).into(),
            );
        }
        let plan = Plan {
            model: "cmp-pic".into(),
            over: "table1".into(),
            size,
            dimension,
            realizations,
            rows: table1_rows(rows)?,
            set,
        };
        plan.row_cases()?;
        Ok(plan)
    }

    /// The built-in case of `row` (`cmp-pic/C-1.56-0.5-3d-quick`).
    pub fn case_name(&self, row: &str) -> String {
        let dimension = if self.dimension == 3 { "-3d" } else { "" };
        let size = if self.size == Size::Quick {
            "-quick"
        } else {
            ""
        };
        format!("cmp-pic/{row}{dimension}{size}")
    }

    /// Each row's case, the overrides applied, and its seeds.
    pub fn row_cases(&self) -> Result<Vec<(String, Case, Vec<u64>)>> {
        self.rows
            .iter()
            .map(|row| {
                let source = builtin::find(&self.case_name(row))?.source();
                let case = case::load(&source, &self.set)?;
                let seeds = ensemble::seeds(&case, self.realizations)?;
                Ok((row.clone(), case, seeds))
            })
            .collect()
    }

    /// Every member, in index order, with its folder under `dir`.
    pub fn members(&self, dir: &Path) -> Result<Vec<CampaignMember>> {
        let mut members = Vec::new();
        for (row, case, seeds) in self.row_cases()? {
            for seed in seeds {
                members.push(CampaignMember {
                    index: members.len(),
                    row: row.clone(),
                    seed,
                    member: Member {
                        case: case.with_seed(seed).expect("a case with a seed"),
                        out_dir: dir.join(&row).join(ensemble::member_folder(seed)),
                    },
                });
            }
        }
        Ok(members)
    }
}

/// `--rows A,B`: those rows in Table 1's order (every row for `None`); an unknown or
/// repeated name is bad input.
fn table1_rows(rows: Option<&str>) -> Result<Vec<String>> {
    let table: Vec<Table1Row> = theory::table1();
    let Some(list) = rows else {
        return Ok(table.into_iter().map(|r| r.case).collect());
    };
    let names: Vec<&str> = list.split(',').map(str::trim).collect();
    for (i, name) in names.iter().enumerate() {
        if !table.iter().any(|r| r.case == *name) {
            let hint = case::nearest(name, table.iter().map(|r| r.case.as_str()))
                .map_or(String::new(), |n| format!("; did you mean `{n}`?"));
            let all: Vec<&str> = table.iter().map(|r| r.case.as_str()).collect();
            return Err(CaseError::Argument(format!(
                "--rows {list}: `{name}` is not a Table 1 row (allowed: {}){hint}",
                all.join(", ")
            ))
            .into());
        }
        if names[..i].contains(name) {
            return Err(
                CaseError::Argument(format!("--rows {list}: `{name}` is listed twice")).into(),
            );
        }
    }
    Ok(table
        .into_iter()
        .map(|r| r.case)
        .filter(|c| names.contains(&c.as_str()))
        .collect())
}

/// `campaign.json`: the plan, the version that wrote it, and the members by index.
#[derive(Serialize, Deserialize)]
struct Manifest {
    version: String,
    #[serde(flatten)]
    plan: Plan,
    members: Vec<ManifestMember>,
}

/// A member as `campaign.json` lists it.
#[derive(Serialize, Deserialize)]
struct ManifestMember {
    index: usize,
    row: String,
    seed: u64,
    folder: String,
}

/// The plan of the campaign in `dir`; `flag` names the option that pointed there.
pub fn read_plan(dir: &Path, flag: &str) -> Result<Plan> {
    let path = dir.join(MANIFEST);
    if !path.is_file() {
        return Err(CaseError::Argument(format!(
            "{flag} {}: no {MANIFEST} there (not a campaign's folder)",
            dir.display()
        ))
        .into());
    }
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let manifest: Manifest = serde_json::from_str(&text).map_err(|e| Error::Checkpoint {
        path: path.clone(),
        message: e.to_string(),
    })?;
    Ok(manifest.plan)
}

/// `--out DIR` of a new campaign command: refused where DIR holds a campaign of another
/// plan. (`--restart DIR` takes the plan from DIR, with `--realizations N` as its new N: a
/// member keeps its seed and folder whatever N is, so growing runs only the new members and
/// shrinking leaves the dropped members' folders outside the plan and its aggregates.)
pub fn check_plan(plan: &Plan, dir: &Path) -> Result<()> {
    if dir.join(MANIFEST).is_file() {
        let old = read_plan(dir, "--out")?;
        if old != *plan {
            let only_n = Plan {
                realizations: plan.realizations,
                ..old.clone()
            };
            let resize = if only_n == *plan {
                format!(
                    ", change its N with `shockbed sweep --restart {} --realizations {}`",
                    dir.display(),
                    plan.realizations
                )
            } else {
                String::new()
            };
            return Err(CaseError::Argument(format!(
                "--out {dir}: holds a campaign of another plan (rows {}, --realizations {}, \
                 --size {:?}, --dimension {}, --set {:?}); continue it with `shockbed sweep \
                 --restart {dir}`{resize} or choose another folder",
                old.rows.join(","),
                old.realizations,
                old.size,
                old.dimension,
                old.set,
                dir = dir.display()
            ))
            .into());
        }
    }
    Ok(())
}

/// Writes the row folders with their `case.toml`, and `campaign.json` with the plan.
fn write_manifest(plan: &Plan, dir: &Path, members: &[CampaignMember]) -> Result<()> {
    output::create_output_dir(dir)?;
    for (row, case, _) in plan.row_cases()? {
        output::create_dir(&dir.join(&row))?;
        output::write_file_atomic(&dir.join(&row).join("case.toml"), case.to_toml().as_bytes())?;
    }
    let manifest = Manifest {
        version: env!("CARGO_PKG_VERSION").into(),
        plan: plan.clone(),
        members: members
            .iter()
            .map(|m| ManifestMember {
                index: m.index,
                row: m.row.clone(),
                seed: m.seed,
                folder: format!("{}/{}", m.row, ensemble::member_folder(m.seed)),
            })
            .collect(),
    };
    let text = serde_json::to_string_pretty(&manifest).map_err(|e| Error::Output(e.to_string()))?;
    output::write_file_atomic(&dir.join(MANIFEST), (text + "\n").as_bytes())
}

/// What a campaign command did.
#[derive(Clone, Debug)]
pub struct CampaignReport {
    /// Members of the campaign.
    pub members: usize,
    /// Members this command was asked to run (all, or the one of `--member`).
    pub chosen: usize,
    /// Of those, the ones that had not finished before it.
    pub pending: usize,
    /// The aggregates, when this command wrote them (not with `--member`).
    pub collected: Option<CollectReport>,
}

/// Runs the campaign `plan` into `ctx.out_dir` (or continues it; a new command checks the
/// folder with [`check_plan`] first): every member not yet finished, or only member
/// `member`; then, for the whole campaign, the aggregates.
pub fn run(plan: &Plan, ctx: &RunContext, member: Option<usize>) -> Result<CampaignReport> {
    let dir = &ctx.out_dir;
    let members = plan.members(dir)?;
    let chosen: Vec<Member> = match member {
        None => members.iter().map(|m| m.member.clone()).collect(),
        Some(k) => match members.get(k) {
            Some(m) => vec![m.member.clone()],
            None => {
                return Err(CaseError::Argument(format!(
                    "--member {k}: the campaign has {} members (indices 0 to {})",
                    members.len(),
                    members.len() - 1
                ))
                .into());
            }
        },
    };
    write_manifest(plan, dir, &members)?;
    let pending = chosen
        .iter()
        .filter(|m| !ensemble::finished(&m.out_dir))
        .count();
    let failures = ensemble::run_members(&chosen, ctx, "campaign").map_err(|e| match e {
        Error::EnsembleInterrupted { dir } => Error::CampaignInterrupted { dir },
        e => e,
    })?;
    let collected = match member {
        None => Some(collect(dir, ctx.threads)?),
        Some(_) => None,
    };
    match failures.into_iter().next() {
        Some(e) => Err(e),
        None => Ok(CampaignReport {
            members: members.len(),
            chosen: chosen.len(),
            pending,
            collected,
        }),
    }
}

/// One row's results: its Table 1 row and its ensemble's statistics.
#[derive(Clone, Debug)]
pub struct RowResult {
    /// The Table 1 row.
    pub table1: Table1Row,
    /// The statistics of its finished members.
    pub ensemble: EnsembleSummary,
    /// The single-phase model's steady plateau for this row (`None` without a valid window).
    pub single_phase_plateau: Option<f64>,
}

/// What `--collect` found.
#[derive(Clone, Debug)]
pub struct CollectReport {
    /// Members of the campaign.
    pub members: usize,
    /// Members that finished (the aggregates are over these).
    pub finished: usize,
    /// The folders of those that did not, relative to the campaign's.
    pub missing: Vec<String>,
}

/// Builds the aggregates of the campaign in `dir` from its members' folders: each row's
/// ensemble statistics, `members.csv`, the single-phase sweep, `table1.csv`, `plots/`.
pub fn collect(dir: &Path, threads: Option<usize>) -> Result<CollectReport> {
    let plan = read_plan(dir, "--collect")?;
    let members = plan.members(dir)?;
    let mut table_rows: Vec<(Vec<String>, _)> = Vec::new();
    for m in &members {
        if let Some(numbers) = ensemble::summary_numbers(&m.member.out_dir)? {
            table_rows.push((vec![m.index.to_string(), m.row.clone()], numbers));
        }
    }
    let missing: Vec<String> = members
        .iter()
        .filter(|m| !ensemble::finished(&m.member.out_dir))
        .map(|m| relative(dir, &m.member.out_dir))
        .collect();
    if table_rows.is_empty() {
        return Err(CaseError::Argument(format!(
            "--collect {}: none of its {} members has finished (no summary.json)",
            dir.display(),
            members.len()
        ))
        .into());
    }
    let borrowed: Vec<_> = table_rows.iter().map(|(l, n)| (l.clone(), n)).collect();
    ensemble::write_numbers_table(&dir.join("members.csv"), &["member", "row"], &borrowed)?;
    let single_phase = sweep::infiltration_table1(
        &dir.join("single-phase"),
        &["output.plots=false".to_string()],
        threads,
    )?;
    let mut rows = Vec::new();
    for (row, case, seeds) in plan.row_cases()? {
        let table1 = theory::table1_case(&row).expect("the plan's rows are Table 1's");
        rows.push(RowResult {
            ensemble: ensemble::write_statistics(&case, &seeds, &dir.join(&row))?,
            single_phase_plateau: single_phase
                .iter()
                .find(|s| s.case == row)
                .and_then(|s| s.theta_plateau),
            table1,
        });
    }
    table::write(&dir.join(table::FILE), &rows)?;
    plots::write(&dir.join("plots"), &rows)?;
    Ok(CollectReport {
        members: members.len(),
        finished: table_rows.len(),
        missing,
    })
}

/// `path` relative to `dir`, with `/` between folders.
fn relative(dir: &Path, path: &Path) -> String {
    let rel: PathBuf = path.strip_prefix(dir).unwrap_or(path).to_path_buf();
    rel.components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}
