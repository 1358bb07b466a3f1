//! A progress bar with ETA on stderr; a periodic status line where stderr is not a terminal.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// Progress of one run, in steps of simulated time.
pub struct Progress {
    bar: Option<ProgressBar>,
    log: Option<(String, Instant)>,
    total: u64,
}

/// How often the plain status line is printed when stderr is not a terminal.
const LOG_INTERVAL: Duration = Duration::from_secs(10);

impl Progress {
    /// A bar over `total` units, hidden entirely when `quiet`.
    pub fn new(total: u64, label: &str, quiet: bool) -> Progress {
        if quiet {
            return Progress {
                bar: None,
                log: None,
                total,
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
                log: None,
                total,
            }
        } else {
            Progress {
                bar: None,
                log: Some((label.to_string(), Instant::now())),
                total,
            }
        }
    }

    /// Sets the position (cheap: call it every step if you like).
    pub fn set(&mut self, position: u64) {
        if let Some(bar) = &self.bar {
            bar.set_position(position);
        } else if let Some((label, last)) = &mut self.log {
            if last.elapsed() >= LOG_INTERVAL {
                *last = Instant::now();
                eprintln!(
                    "{label}: {:.0}%",
                    100.0 * position as f64 / self.total.max(1) as f64
                );
            }
        }
    }

    /// Clears the bar from the terminal (nothing to do for the plain status line).
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
