//! A progress bar with ETA on stderr; a periodic status line where stderr is not a terminal.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// Progress of one run, in steps of simulated time.
pub struct Progress {
    bar: Option<ProgressBar>,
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
                log: None,
                total,
                start: Instant::now(),
            }
        } else {
            Progress {
                bar: None,
                log: Some((label.to_string(), Instant::now())),
                total,
                start: Instant::now(),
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
                let done = position as f64 / self.total.max(1) as f64;
                eprintln!("{label}: {:.0}%{}", 100.0 * done, eta(self.start, done));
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
