//! The `shockbed` command line: parses arguments, calls the library, maps errors to exit codes.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};

use shockbed::Error;
use shockbed::case::size::{self, Limit};
use shockbed::case::{self, CaseError, Source, builtin};
use shockbed::drivers::folder::{self, Claim};
use shockbed::drivers::{RunContext, ensemble, restart_case, run_case, same_folder};
use shockbed::drivers::{campaign, resummarize, sweep};
use shockbed::theory::{self, PaperConstants, TheoryInputs, TheoryRow};

/// Writes a line to standard output; a failed write (a closed pipe) returns from the
/// function with [`Error::Io`] on `standard output`, which `main` ends quietly.
macro_rules! outln {
    ($($arg:tt)*) => {
        writeln!(std::io::stdout().lock(), $($arg)*).map_err(stdout_error)?
    };
}

/// [`outln!`] without the line break.
macro_rules! out {
    ($($arg:tt)*) => {
        write!(std::io::stdout().lock(), $($arg)*).map_err(stdout_error)?
    };
}

/// The name standard output goes by in an [`Error::Io`].
const STDOUT: &str = "standard output";

fn stdout_error(e: std::io::Error) -> Error {
    Error::io(STDOUT, e)
}

/// Whether an error is standard output's reader having gone away (`| head`): a command
/// line tool then stops quietly.
fn closed_pipe(e: &Error) -> bool {
    matches!(e, Error::Io { path, source }
        if path.as_os_str() == STDOUT && source.kind() == std::io::ErrorKind::BrokenPipe)
}

/// Shock waves driving gas through granular media: closed-form theory, the single-phase
/// infiltration model, and CMP-PIC (gas and DEM parcels coupled four-way).
#[derive(Parser)]
#[command(version, about, long_about = None, after_help = "Examples:\n  shockbed run\n  shockbed run --case infiltration/C-1.56-0.65 --set numerics.scheme=implicit --set numerics.dt=1e-5\n  shockbed show-case infiltration/C-1.56-0.5 > my.toml && shockbed run my.toml --out out/my\n  shockbed run --case cmp-pic/C-1.56-0.5-quick --out out/q && shockbed run --restart out/q --set time.t_end=4e-3 --out out/q-longer\n  shockbed run --case cmp-pic/C-1.56-0.5-quick --realizations 5 --out out/q5\n  shockbed theory --all --format csv\n  shockbed sweep --model infiltration --over table1 --out out/sweep\n  shockbed sweep --model cmp-pic --over table1 --realizations 3 --size quick --out out/c3\n  shockbed sweep --collect out/c3")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case file, a built-in case (--case), or the default case.
    Run {
        /// A case file (TOML).
        file: Option<PathBuf>,
        /// A built-in case by name (see `shockbed cases`).
        #[arg(long, conflicts_with = "file")]
        case: Option<String>,
        /// Continue the cmp-pic run (or the ensemble) in this output folder from its
        /// checkpoint.bin (with its case.toml and any --set, e.g. a later time.t_end): in
        /// place, or into --out.
        #[arg(long, value_name = "DIR", conflicts_with_all = ["file", "case"])]
        restart: Option<PathBuf>,
        /// Run N packings (seeds initial.seed … initial.seed + N − 1), each in
        /// OUT/seed-<S>/, and write their statistics (ensemble.json, members.csv, plots/).
        #[arg(long, value_name = "N")]
        realizations: Option<usize>,
        /// Output folder (default out/<case name>/; with --restart, the restarted folder).
        /// A folder that holds another run's results is refused without --overwrite.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace the results of another run in the output folder: its files (and an
        /// ensemble's member folders) are removed before the run starts.
        #[arg(long)]
        overwrite: bool,
        /// Refuse a case whose memory estimate exceeds SIZE (e.g. 8GiB, 500M; default: the
        /// memory the machine has available).
        #[arg(long, value_name = "SIZE", value_parser = size::parse_bytes)]
        max_memory: Option<f64>,
        #[command(flatten)]
        options: RunOptions,
    },
    /// List the built-in cases.
    Cases,
    /// Print a built-in case as a complete TOML file, every default written out.
    ShowCase { name: String },
    /// Validate a case (file or built-in name), print its size estimate (on stderr) and the
    /// resolved case.
    Check {
        case: String,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// The closed-form relations of the theory (Eqs 13-16, 20, 21, 23-26).
    Theory {
        /// A Table 1 case (C-1.56-0.5) or a built-in infiltration case.
        #[arg(long, conflicts_with = "all")]
        case: Option<String>,
        /// Every Table 1 row.
        #[arg(long)]
        all: bool,
        /// Incident shock Mach number (with --phi0, --phi-comp; --pr-bar optional).
        #[arg(long)]
        ms: Option<f64>,
        #[arg(long)]
        phi0: Option<f64>,
        #[arg(long)]
        phi_comp: Option<f64>,
        /// Measured face pressure in bar (default: Eq. 16's P5).
        #[arg(long)]
        pr_bar: Option<f64>,
        /// Map a 2D porosity to 3D by Eq. 21 (with the knee) and exit.
        #[arg(long, value_name = "EPS_2D")]
        porosity_2d: Option<f64>,
        /// Map a 3D porosity to 2D (inverse of Eq. 21) and exit.
        #[arg(long, value_name = "EPS_3D")]
        porosity_3d: Option<f64>,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Run a model over a set of cases in parallel: the infiltration model over Table 1,
    /// or a CMP-PIC campaign (every row × N packings, resumable; --member K runs one).
    Sweep {
        /// The model to run: infiltration or cmp-pic.
        #[arg(long, required_unless_present_any = ["collect", "restart"])]
        model: Option<String>,
        /// The set of cases (table1: every row of the paper's Table 1).
        #[arg(long, default_value = "table1")]
        over: String,
        /// Output folder (default out/sweep; cmp-pic: out/campaign). infiltration: one
        /// sub-folder per case, sweep.csv and plots/; cmp-pic: see docs/campaign.md.
        #[arg(long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        campaign: CampaignArgs,
        #[command(flatten)]
        options: RunOptions,
    },
    /// Recompute the steady-window results in summary.json of the finished cmp-pic runs in
    /// or below DIR (a run, an ensemble or a campaign) from their final checkpoints, with
    /// this build's diagnostics; nothing is run again. Rebuild a campaign's aggregates
    /// afterwards with `sweep --collect DIR`.
    Resummarize {
        dir: PathBuf,
        /// No list of the folders rewritten.
        #[arg(long)]
        quiet: bool,
    },
}

/// The campaign options of `shockbed sweep` (`--model cmp-pic`).
#[derive(Args)]
struct CampaignArgs {
    /// cmp-pic: packings per row (seeds initial.seed … initial.seed + N − 1); with
    /// --restart DIR, the campaign's new N (finished members are kept).
    #[arg(long, value_name = "N")]
    realizations: Option<usize>,
    /// cmp-pic: quick (cmp-pic/<row>-quick, the 0.1 m column) or full (cmp-pic/<row>;
    /// the default).
    #[arg(long, value_name = "quick|full")]
    size: Option<String>,
    /// cmp-pic: 2 (cmp-pic/<row>…, the default) or 3 (cmp-pic/<row>-3d…).
    #[arg(long, value_name = "2|3")]
    dimension: Option<u8>,
    /// cmp-pic: the Table 1 rows, comma-separated (default: every row).
    #[arg(long, value_name = "ROW,…")]
    rows: Option<String>,
    /// cmp-pic: run only member K (0-based; row-major: row index × N + k), e.g. one
    /// per job of a cluster's job array; aggregate afterwards with --collect.
    #[arg(long, value_name = "K")]
    member: Option<usize>,
    /// cmp-pic: continue the campaign in DIR (its campaign.json gives the plan).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["model", "size", "dimension", "rows", "out", "collect"])]
    restart: Option<PathBuf>,
    /// cmp-pic: build the aggregates of the campaign in DIR from its member folders.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["model", "realizations", "size", "dimension", "rows", "out", "member"])]
    collect: Option<PathBuf>,
}

/// Options shared by the commands that run cases.
#[derive(Args)]
struct RunOptions {
    /// Override a key: --set column.phi0=0.55 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar or status lines.
    #[arg(long)]
    quiet: bool,
}

impl RunOptions {
    fn threads(&self) -> Result<Option<usize>, CaseError> {
        match self.threads {
            Some(0) => Err(CaseError::Argument(
                "--threads 0: must be at least 1".into(),
            )),
            t => Ok(t),
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    Text,
    Csv,
    Json,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match execute(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if closed_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

fn execute(command: Command) -> Result<(), Error> {
    match command {
        Command::Run {
            file,
            case,
            restart,
            realizations,
            out,
            overwrite,
            max_memory,
            options,
        } => {
            let target = Target {
                out,
                overwrite,
                max_memory,
            };
            run(file, case, restart, realizations, target, &options)
        }
        Command::Cases => {
            let cases = builtin::all();
            let width = cases.iter().map(|c| c.name.len()).max().unwrap_or(0);
            for c in cases {
                outln!("{:width$}  {}", c.name, c.description());
            }
            Ok(())
        }
        Command::ShowCase { name } => {
            let b = builtin::find(&name)?;
            let case = case::load(&b.source(), &[])?;
            outln!(
                "# {}\n# Every key with its value; edit and run with `shockbed run FILE`.\n",
                b.description()
            );
            out!("{}", case.to_toml());
            Ok(())
        }
        Command::Check { case: name, set } => {
            let case = case::load(&Source::named(&name)?, &set)?;
            eprintln!("{name}: valid {} case `{}`", case.model(), case.name());
            let estimate = size::estimate(&case);
            let fits = size::available_memory()
                .map(|b| estimate.check(1, Limit::Available(b)))
                .unwrap_or(Ok(()));
            match fits {
                Ok(()) => eprintln!("{estimate}"),
                Err(refused) => eprintln!("{estimate}\n`run` would refuse it: {refused}"),
            }
            out!("{}", case.to_toml());
            Ok(())
        }
        Command::Theory {
            case,
            all,
            ms,
            phi0,
            phi_comp,
            pr_bar,
            porosity_2d,
            porosity_3d,
            format,
        } => {
            if let Some(e) = porosity_2d {
                outln!(
                    "{}",
                    theory::porosity_3d_from_2d(e, theory::DEFAULT_KNEE_2D)
                );
                return Ok(());
            }
            if let Some(e) = porosity_3d {
                outln!(
                    "{}",
                    theory::porosity_2d_from_3d(e, theory::DEFAULT_KNEE_2D)
                );
                return Ok(());
            }
            let rows = theory_rows(case, all, ms, phi0, phi_comp, pr_bar)?;
            print_theory(&rows, format)
        }
        Command::Sweep {
            model,
            over,
            out,
            campaign,
            options,
        } => match model.as_deref() {
            Some("infiltration") => sweep_command(&over, out, campaign, &options),
            model => campaign_command(model, &over, out, campaign, &options),
        },
        Command::Resummarize { dir, quiet } => {
            let outcome = resummarize::resummarize(&dir)?;
            if !quiet {
                for run in &outcome.rewritten {
                    eprintln!("rewritten: {}", run.join("summary.json").display());
                }
                for run in &outcome.without_checkpoint {
                    eprintln!("kept (no checkpoint.bin): {}", run.display());
                }
            }
            outln!(
                "{}: {} summaries recomputed, {} without a checkpoint kept as they were",
                dir.display(),
                outcome.rewritten.len(),
                outcome.without_checkpoint.len()
            );
            Ok(())
        }
    }
}

/// Where `shockbed run` writes and what it may replace or allocate there.
struct Target {
    /// `--out`.
    out: Option<PathBuf>,
    /// `--overwrite`.
    overwrite: bool,
    /// `--max-memory` (bytes).
    max_memory: Option<f64>,
}

/// The case `shockbed run` was given: a file, a built-in, the default, or a restarted
/// run's `case.toml`.
fn run_source(
    file: Option<PathBuf>,
    case: Option<String>,
    restart: &Option<PathBuf>,
) -> Result<Source, Error> {
    Ok(match (file, case, restart) {
        (_, _, Some(dir)) => {
            let path = dir.join("case.toml");
            if !path.is_file() {
                return Err(CaseError::Argument(format!(
                    "--restart {}: no case.toml there (not the output folder of a run)",
                    dir.display()
                ))
                .into());
            }
            Source::from_file(&path)?
        }
        (Some(f), _, _) => Source::from_file(&f)?,
        (None, Some(name), _) => builtin::find(&name)?.source(),
        (None, None, None) => builtin::find(builtin::DEFAULT_CASE)?.source(),
    })
}

/// `shockbed run`: a case file, a built-in case, the default case, or a restart.
fn run(
    file: Option<PathBuf>,
    case: Option<String>,
    restart: Option<PathBuf>,
    realizations: Option<usize>,
    target: Target,
    options: &RunOptions,
) -> Result<(), Error> {
    let source = run_source(file, case, &restart)?;
    let case = case::load(&source, &options.set)?;
    let out_dir = target
        .out
        .or_else(|| restart.clone())
        .unwrap_or_else(|| PathBuf::from("out").join(case.name()));
    let ctx = RunContext {
        out_dir: out_dir.clone(),
        quiet: options.quiet,
        threads: options.threads()?,
    };
    let realizations = match (realizations, &restart) {
        (Some(n), _) => Some(n),
        (None, Some(dir)) => ensemble::size(dir)?,
        (None, None) => None,
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let copies = realizations.map_or(1, |n| n.min(ctx.threads.unwrap_or(cores)));
    size::refuse_oversized(&source, &options.set, &case, copies, target.max_memory)?;
    let claim = match &restart {
        Some(dir) if same_folder(dir, &out_dir) => Claim::Continue,
        _ if target.overwrite => Claim::Overwrite,
        _ => Claim::Fresh,
    };
    folder::claim(&out_dir, claim)?;
    shockbed::drivers::interrupt::install();
    if let Some(n) = realizations {
        let summary = ensemble::run(&case, n, &ctx)?;
        if !options.quiet {
            eprintln!(
                "{}: {} of {} packings finished; statistics in {}",
                case.name(),
                summary.finished,
                summary.realizations,
                out_dir.join(ensemble::MANIFEST).display()
            );
        }
        return Ok(());
    }
    let report = match &restart {
        Some(dir) => restart_case(&case, &ctx, dir)?,
        None => run_case(&case, &ctx)?,
    };
    if !options.quiet {
        eprintln!(
            "{}: {} steps in {:.3} s; outputs in {}",
            case.name(),
            report.steps,
            report.wall_seconds,
            out_dir.display()
        );
    }
    Ok(())
}

/// `shockbed sweep --model infiltration`: the model over a set of cases, with a line per
/// case.
fn sweep_command(
    over: &str,
    out: Option<PathBuf>,
    campaign: CampaignArgs,
    options: &RunOptions,
) -> Result<(), Error> {
    let cmp_pic_only = [
        ("--realizations", campaign.realizations.is_some()),
        ("--size", campaign.size.is_some()),
        ("--dimension", campaign.dimension.is_some()),
        ("--rows", campaign.rows.is_some()),
        ("--member", campaign.member.is_some()),
    ];
    if let Some((flag, _)) = cmp_pic_only.iter().find(|(_, given)| *given) {
        return Err(CaseError::Argument(format!(
            "{flag}: only with --model cmp-pic (the infiltration sweep runs every Table 1 row once)"
        ))
        .into());
    }
    sweep::check_model("infiltration", over)?;
    let out = out.unwrap_or_else(|| PathBuf::from("out/sweep"));
    let start = std::time::Instant::now();
    let rows = sweep::infiltration_table1(&out, &options.set, options.threads()?)?;
    if !options.quiet {
        for r in &rows {
            let got = r.theta_plateau.map_or("-".into(), |t| format!("{t:.4}"));
            eprintln!(
                "{:14} theta_plateau {got:>7}  Eq 24 iso {:.4}",
                r.case, r.theta_plateau_iso
            );
        }
        eprintln!(
            "{} cases in {:.2} s; wrote {}",
            rows.len(),
            start.elapsed().as_secs_f64(),
            out.join("sweep.csv").display()
        );
    }
    Ok(())
}

/// `shockbed sweep --model cmp-pic` (a campaign), `--restart DIR` or `--collect DIR`.
fn campaign_command(
    model: Option<&str>,
    over: &str,
    out: Option<PathBuf>,
    args: CampaignArgs,
    options: &RunOptions,
) -> Result<(), Error> {
    let threads = options.threads()?;
    if let Some(dir) = &args.collect {
        let report = campaign::collect(dir, threads)?;
        print_collected(dir, &report, options.quiet);
        return Ok(());
    }
    let (plan, out) = match (&args.restart, model) {
        (Some(dir), _) => {
            if !options.set.is_empty() {
                return Err(CaseError::Argument(format!(
                    "--set with --restart {}: a campaign keeps the overrides it was started \
                     with (campaign.json)",
                    dir.display()
                ))
                .into());
            }
            let mut plan = campaign::read_plan(dir, "--restart")?;
            plan.realizations = args.realizations.unwrap_or(plan.realizations);
            (plan, dir.clone())
        }
        (None, Some(model)) => {
            sweep::check_model(model, over)?;
            let realizations = args.realizations.ok_or_else(|| {
                CaseError::Argument("--model cmp-pic: --realizations N is required".into())
            })?;
            let size = campaign::Size::parse(args.size.as_deref().unwrap_or("full"))?;
            let plan = campaign::Plan::new(
                args.rows.as_deref(),
                realizations,
                size,
                args.dimension.unwrap_or(2),
                options.set.clone(),
            )?;
            let out = out.unwrap_or_else(|| PathBuf::from("out/campaign"));
            campaign::check_plan(&plan, &out)?;
            (plan, out)
        }
        (None, None) => unreachable!("clap requires --model without --restart or --collect"),
    };
    // a campaign continues in its own folder; another run's results there are refused
    if !out.join(campaign::MANIFEST).is_file() {
        let how = "a campaign needs a folder of its own: choose a new one with --out";
        folder::refuse_other_run(&out, &folder::markers(&out), how)?;
    }
    let ctx = RunContext {
        out_dir: out.clone(),
        quiet: options.quiet,
        threads,
    };
    shockbed::drivers::interrupt::install();
    let start = std::time::Instant::now();
    let report = campaign::run(&plan, &ctx, args.member)?;
    if !options.quiet {
        eprintln!(
            "campaign: ran {} of {} chosen members ({} in all) in {:.1} s",
            report.pending,
            report.chosen,
            report.members,
            start.elapsed().as_secs_f64()
        );
        if let Some(collected) = &report.collected {
            print_collected(&out, collected, false);
        }
    }
    Ok(())
}

/// The line `--collect` (and a whole campaign) ends with.
fn print_collected(dir: &Path, report: &campaign::CollectReport, quiet: bool) {
    if !report.missing.is_empty() {
        eprintln!(
            "warning: {} of {} members have not finished: {}",
            report.missing.len(),
            report.members,
            report.missing.join(", ")
        );
    }
    if !quiet {
        eprintln!(
            "campaign: aggregates of {} finished members in {}",
            report.finished,
            dir.join(campaign::table::FILE).display()
        );
    }
}

fn theory_rows(
    case: Option<String>,
    all: bool,
    ms: Option<f64>,
    phi0: Option<f64>,
    phi_comp: Option<f64>,
    pr_bar: Option<f64>,
) -> Result<Vec<TheoryRow>, Error> {
    if all {
        return Ok(theory::table1()
            .iter()
            .map(theory::evaluate_table1)
            .collect());
    }
    if let Some(name) = case {
        let short = name.trim_start_matches("infiltration/");
        if let Some(row) = theory::table1_case(short) {
            return Ok(vec![theory::evaluate_table1(&row)]);
        }
        let case::Case::Infiltration(c) = case::load(&Source::named(&name)?, &[])? else {
            return Err(CaseError::Argument(format!(
                "theory --case {name}: not an infiltration case"
            ))
            .into());
        };
        return Ok(vec![theory::evaluate(&c.name, &c.theory_inputs())]);
    }
    let missing = |flag: &str| {
        CaseError::Argument(format!(
            "theory: {flag} is required (or use --case NAME or --all)"
        ))
    };
    let mach = ms.ok_or_else(|| missing("--ms"))?;
    let phi0 = phi0.ok_or_else(|| missing("--phi0"))?;
    let phi_comp = phi_comp.ok_or_else(|| missing("--phi-comp"))?;
    let bad = |flag: &str, v: f64, allowed: &str| {
        CaseError::Argument(format!("theory: {flag} {v}: {allowed}"))
    };
    if mach.is_nan() || mach <= 1.0 {
        return Err(bad("--ms", mach, "must be above 1").into());
    }
    if phi0.is_nan() || phi0 <= 0.0 || phi0 >= 1.0 {
        return Err(bad("--phi0", phi0, "must lie in (0, 1)").into());
    }
    if phi_comp.is_nan() || phi_comp <= phi0 || phi_comp >= 1.0 {
        return Err(bad("--phi-comp", phi_comp, "must lie in (phi0, 1)").into());
    }
    let constants = PaperConstants::default();
    let p_r = match pr_bar {
        Some(b) if b * 1e5 > constants.p0 => b * 1e5,
        Some(b) => return Err(bad("--pr-bar", b, "must be above P0 = 1 bar").into()),
        None => theory::reflected_pressure(mach, constants.gamma, constants.p0),
    };
    let inputs = TheoryInputs {
        mach,
        p_r,
        phi0,
        phi_comp,
        constants,
    };
    Ok(vec![theory::evaluate("custom", &inputs)])
}

fn print_theory(rows: &[TheoryRow], format: Format) -> Result<(), Error> {
    match format {
        Format::Csv => {
            outln!("{}", theory::THEORY_CSV_HEADER);
            for r in rows {
                let v = [
                    r.mach,
                    r.p_r_bar,
                    r.phi0,
                    r.phi_comp,
                    r.p5_bar,
                    r.t_r,
                    r.k0,
                    r.u_comp,
                    r.v_cf,
                    r.v_sc,
                    r.t_sc,
                    r.theta_plateau_iso,
                    r.theta_plateau_noniso,
                ];
                let cells: Vec<String> = v
                    .iter()
                    .map(|x| shockbed::output::csv::format_number(*x))
                    .collect();
                outln!("{},{}", r.case, cells.join(","));
            }
        }
        Format::Json => {
            let list: Vec<serde_json::Value> = rows
                .iter()
                .map(|r| {
                    let mut v = serde_json::to_value(r).expect("theory rows serialise");
                    v["phi0_2d"] = r.phi0_2d.into();
                    v["phi_comp_2d"] = r.phi_comp_2d.into();
                    v
                })
                .collect();
            outln!(
                "{}",
                serde_json::to_string_pretty(&list).expect("theory rows serialise")
            );
        }
        Format::Text => {
            for r in rows {
                outln!(
                    "{}  (Ms = {}, P_r = {} bar, phi0 = {}, phi_comp = {})",
                    r.case,
                    r.mach,
                    r.p_r_bar,
                    r.phi0,
                    r.phi_comp
                );
                outln!("  P5 (Eq 16)                   {:.4} bar", r.p5_bar);
                outln!("  T_r (Eq 26)                  {:.2} K", r.t_r);
                outln!("  k0 (Eq 13)                   {:.4e} m^2", r.k0);
                outln!("  u_comp (Eq 14)               {:.4} m/s", r.u_comp);
                outln!("  V_CF (Eq 15)                 {:.4} m/s", r.v_cf);
                outln!(
                    "  V_sc, t_sc (Eq 20)           {:.4} m/s, {:.4e} s",
                    r.v_sc,
                    r.t_sc
                );
                outln!("  theta_plateau iso (Eq 24)    {:.4}", r.theta_plateau_iso);
                outln!(
                    "  theta_plateau non-iso (24-25) {:.4}",
                    r.theta_plateau_noniso
                );
                outln!(
                    "  2D area fractions (Eq 21)    phi0 {:.4}, phi_comp {:.4}",
                    r.phi0_2d,
                    r.phi_comp_2d
                );
            }
        }
    }
    Ok(())
}
