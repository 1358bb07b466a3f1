//! A progress bar with ETA on stderr; a periodic status line where stderr is not a terminal.
//! Every long phase has one: packing, settling, the time loop, writing the figures.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

use crate::parcels::packing::Stage;

/// Progress of one run, in steps of simulated time.
pub struct Progress {
    bar: Option<ProgressBar>,
    label: String,
    log: Option<(String, Instant)>,
    total: u64,
    start: Instant,
}

/// How often the plain status line is printed when stderr is not a terminal.
const LOG_INTERVAL: Duration = Duration::from_secs(10);

impl Progress {
    /// A bar over `total` units, hidden entirely when `quiet`.
    pub fn new(total: u64, label: &str, quiet: bool) -> Progress {
        if quiet {
            return Progress {
                bar: None,
                label: label.to_string(),
                log: None,
                total,
                start: Instant::now(),
            };
        }
        if std::io::stderr().is_terminal() {
            let bar = ProgressBar::new(total);
            bar.set_style(
                ProgressStyle::with_template(
                    "{msg} [{bar:40}] {percent:>3}% elapsed {elapsed_precise} eta {eta_precise}",
                )
                .expect("static template")
                .progress_chars("=> "),
            );
            bar.set_message(label.to_string());
            Progress {
                bar: Some(bar),
                label: label.to_string(),
                log: None,
                total,
                start: Instant::now(),
            }
        } else {
            Progress {
                bar: None,
                label: label.to_string(),
                // the first update of a phase prints at once, then every LOG_INTERVAL
                log: Some((
                    label.to_string(),
                    Instant::now()
                        .checked_sub(LOG_INTERVAL)
                        .unwrap_or_else(Instant::now),
                )),
                total,
                start: Instant::now(),
            }
        }
    }

    /// Sets the position (cheap: call it every step if you like).
    pub fn set(&mut self, position: u64) {
        if let Some(bar) = &self.bar {
            bar.set_position(position);
        } else if let Some((label, last)) = &mut self.log
            && last.elapsed() >= LOG_INTERVAL
        {
            *last = Instant::now();
            let done = position as f64 / self.total.max(1) as f64;
            eprintln!("{label}: {:.0}%{}", 100.0 * done, eta(self.start, done));
        }
    }

    /// Sets the position with a word on where the phase stands (`1200 of 2884 parcels
    /// placed`), shown beside the bar or in the status line.
    pub fn set_detail(&mut self, position: u64, detail: &str) {
        if let Some(bar) = &self.bar {
            bar.set_position(position);
            bar.set_message(format!("{} {detail}", self.label));
        } else if let Some((label, last)) = &mut self.log
            && last.elapsed() >= LOG_INTERVAL
        {
            *last = Instant::now();
            eprintln!("{label}: {detail}");
        }
    }

    /// Clears the bar from the terminal (nothing to do for the plain status line).
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// ", eta 1m 05s" from the time since `start` and the fraction `done`, at the rate so far;
/// empty before anything is done.
fn eta(start: Instant, done: f64) -> String {
    if done <= 0.0 || done >= 1.0 {
        return String::new();
    }
    let left = (start.elapsed().as_secs_f64() * (1.0 - done) / done).round() as u64;
    match left {
        0..60 => format!(", eta {left} s"),
        60..3600 => format!(", eta {}m {:02}s", left / 60, left % 60),
        _ => format!(", eta {}h {:02}m", left / 3600, left % 3600 / 60),
    }
}

/// Positions of a phase's bar (its total).
pub const PHASE: u64 = 1000;

impl Progress {
    /// A packing's stage: placement is the first fifth of the bar, growth to the target
    /// fraction the rest.
    pub fn packing(&mut self, stage: Stage) {
        match stage {
            Stage::Placing { placed, total } => self.set_detail(
                PHASE / 5 * placed as u64 / total.max(1) as u64,
                &format!("{placed} of {total} parcels placed"),
            ),
            Stage::Growing { fraction, target } => self.set_detail(
                PHASE / 5 + (0.8 * PHASE as f64 * (fraction / target).clamp(0.0, 1.0)) as u64,
                &format!("solid fraction {fraction:.4} of {target:.4}"),
            ),
        }
    }

    /// A settling bed's energy, relative to where it started, on its way down to
    /// `tolerance` (a logarithmic bar).
    pub fn settling(&mut self, energy: f64, tolerance: f64) {
        let done = (energy.max(tolerance).ln() / tolerance.ln()).clamp(0.0, 1.0);
        self.set_detail(
            (done * PHASE as f64) as u64,
            &format!("energy {energy:.1e} of the packing's, settled below {tolerance:.0e}"),
        );
    }
}
