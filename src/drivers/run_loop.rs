//! The one time loop every model runs under. It owns the schedule (end time or step count,
//! output times, history times, checkpoint times), Ctrl-C and the progress display, and
//! calls the model's [`Observer`] at each event. A model says how it steps ([`Model`]), its
//! driver what it writes.
//!
//! Two kinds of model meet the scheduled times differently (docs/conventions.md, Time):
//! an adaptive one (gas, CMP-PIC) shortens the step before an output time or the end so as
//! to land on it, and takes history and checkpoint records at the first step at or past
//! their time; a fixed-step one (infiltration, DEM) reaches every scheduled time at the
//! step nearest to it.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::error::{Error, Result};
use crate::output::progress::Progress;

use super::interrupt;

/// Relative tolerance of an adaptive model reaching a scheduled time t: within
/// `LANDING · t` of it counts as there.
pub const LANDING: f64 = 1e-12;

/// Where the next [`Model::advance`] should stop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Targets {
    /// The next scheduled time of any kind: a fixed-step model steps until it has reached
    /// it (or for a block of steps, so that Ctrl-C stays responsive).
    pub event: f64,
    /// The next time a step must end on (an output time or the end; +∞ when the run is
    /// counted in steps): an adaptive model takes one step, shortened to end on it when the
    /// full step would reach it.
    pub landing: f64,
}

impl Targets {
    /// An adaptive model's step from `t`: its stable `dt`, shortened to end on the landing
    /// time when it would reach it (within [`LANDING`]).
    pub fn step_from(&self, t: f64, dt: f64) -> f64 {
        if t + dt >= self.landing * (1.0 - LANDING) {
            self.landing - t
        } else {
            dt
        }
    }
}

/// How a model's steps meet the scheduled times.
pub trait Model {
    /// Simulated time (s).
    fn time(&self) -> f64;
    /// Steps taken so far.
    fn steps(&self) -> u64;
    /// Whether the model has reached time `t`: an adaptive model within [`LANDING`], a
    /// fixed-step one at the step nearest to `t`.
    fn reached(&self, t: f64) -> bool {
        self.time() >= t * (1.0 - LANDING)
    }
    /// Steps towards the targets; an error leaves the model at its last good state.
    fn advance(&mut self, targets: Targets) -> Result<()>;
}

/// Whether the loop goes on after an observer's record.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    /// Keep stepping.
    Continue,
    /// End the run here, as a finished run (the front reached the end of the column).
    Stop,
}

/// How the loop ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ending {
    /// The schedule's end (time or step count) was reached.
    Finished,
    /// An observer's record asked to stop.
    Stopped,
    /// Ctrl-C.
    Interrupted,
    /// A step failed; the model is at its last good state.
    Failed,
}

/// What the observers' `finish` is told.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Finish {
    /// How the loop ended.
    pub ending: Ending,
    /// Output times were reached by the last step without a snapshot: they fall on the end
    /// (a snapshot there is the observer's final one).
    pub output_due: bool,
    /// Steps the loop took.
    pub steps: u64,
}

/// The loop's position in the schedule, as a checkpoint keeps it, and its clock so far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cursor {
    /// Time of the next history record (s); +∞ with no regular history.
    pub next_history: f64,
    /// Seconds this loop has spent in the model's steps so far.
    pub step_seconds: f64,
    /// Seconds this loop has spent in the observers' calls so far.
    pub observer_seconds: f64,
}

/// The loop's wall clock: when it started and the seconds spent in the model's steps.
struct Clock {
    start: Instant,
    step_seconds: f64,
}

impl Clock {
    /// (step seconds, observer seconds) so far.
    fn split(&self) -> (f64, f64) {
        let total = self.start.elapsed().as_secs_f64();
        (self.step_seconds, total - self.step_seconds)
    }
}

/// What a model's driver writes, called by the loop at the scheduled events.
pub trait Observer<M> {
    /// At an output time strictly before the end.
    fn snapshot(&mut self, _model: &M) -> Result<()> {
        Ok(())
    }
    /// At a history time; may end the run.
    fn record(&mut self, _model: &M) -> Result<Control> {
        Ok(Control::Continue)
    }
    /// At a checkpoint time, with the loop's position to keep.
    fn checkpoint(&mut self, _model: &M, _cursor: Cursor) -> Result<()> {
        Ok(())
    }
    /// Once, after the last step, however the loop ended; before the loop returns a failed
    /// step's error.
    fn finish(&mut self, _model: &M, _finish: Finish, _cursor: Cursor) -> Result<()> {
        Ok(())
    }
}

/// When the loop ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum End {
    /// At this simulated time (s).
    Time(f64),
    /// After this many steps in all (benchmarks).
    Steps(u64),
}

/// When history is recorded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum History {
    /// Never (by the loop).
    Never,
    /// At every multiple of this interval (s), the first one at `first` (s).
    Every {
        /// The interval (s).
        interval: f64,
        /// The first record's time (s): `interval` for a fresh run, the checkpoint's
        /// [`Cursor::next_history`] for a restarted one.
        first: f64,
    },
    /// At n evenly spaced fractions of the run (of the end time, or of the step count);
    /// several fractions passed in one step give one record.
    Rows(u64),
}

impl History {
    /// Every `interval` s from a fresh start (none for a non-positive interval).
    pub fn every(interval: f64) -> Self {
        if interval > 0.0 {
            History::Every {
                interval,
                first: interval,
            }
        } else {
            History::Never
        }
    }
}

/// The run's schedule.
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    /// When the run ends.
    pub end: End,
    /// Output times (s), sorted, without repeats; those on the end are left to `finish`.
    /// Not used when the run is counted in steps.
    pub outputs: Vec<f64>,
    /// When to record history.
    pub history: History,
    /// Interval of periodic checkpoints (s), if any.
    pub checkpoint_interval: Option<f64>,
}

impl Schedule {
    /// A schedule with the output times sorted and deduplicated, no history, no checkpoints.
    pub fn new(end: End, mut outputs: Vec<f64>) -> Self {
        outputs.sort_by(f64::total_cmp);
        outputs.dedup();
        Schedule {
            end,
            outputs,
            history: History::Never,
            checkpoint_interval: None,
        }
    }

    /// With history records.
    pub fn with_history(self, history: History) -> Self {
        Schedule { history, ..self }
    }

    /// With checkpoints every `interval` s (none for a non-positive interval).
    pub fn with_checkpoints(self, interval: f64) -> Self {
        Schedule {
            checkpoint_interval: (interval > 0.0).then_some(interval),
            ..self
        }
    }

    fn finished(&self, model: &impl Model) -> bool {
        match self.end {
            End::Time(t_end) => model.reached(t_end),
            End::Steps(n) => model.steps() >= n,
        }
    }

    /// Fraction of the run done, 0 to 1.
    fn fraction(&self, model: &impl Model) -> f64 {
        match self.end {
            End::Time(t_end) => model.time() / t_end,
            End::Steps(n) => model.steps() as f64 / n as f64,
        }
    }
}

/// What the loop reports back.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopReport {
    /// How it ended; `Failed` never (a failed step returns its error).
    pub ending: Ending,
    /// Simulated time at the end (s).
    pub time: f64,
    /// Seconds spent in the model's steps (the observers' time is not in it).
    pub step_seconds: f64,
    /// Seconds spent in the observers' calls.
    pub observer_seconds: f64,
}

impl LoopReport {
    /// [`Error::Interrupted`] if Ctrl-C ended the loop (exit code 130), naming the output
    /// folder and the checkpoint, if the model left one.
    pub fn check_interrupted(&self, dir: &Path, checkpoint: Option<PathBuf>) -> Result<()> {
        if self.ending == Ending::Interrupted {
            return Err(Error::Interrupted {
                t: self.time,
                checkpoint,
                dir: dir.to_path_buf(),
            });
        }
        Ok(())
    }
}

/// The loop's own state between steps.
struct Position {
    next_output: usize,
    /// Next history record: its index k (time k·interval) for `Every`, its row for `Rows`.
    next_history: u64,
    next_checkpoint: f64,
}

impl Position {
    fn start(model: &impl Model, schedule: &Schedule) -> Self {
        let t = model.time();
        let next_output = schedule
            .outputs
            .iter()
            .filter(|&&ts| model.reached(ts))
            .count();
        let next_history = match schedule.history {
            History::Every { interval, first } => (first / interval).round() as u64,
            _ => 1,
        };
        let next_checkpoint = schedule
            .checkpoint_interval
            .map_or(f64::INFINITY, |ci| ((t / ci).floor() + 1.0) * ci);
        Position {
            next_output,
            next_history,
            next_checkpoint,
        }
    }

    fn history_time(&self, schedule: &Schedule) -> f64 {
        match schedule.history {
            History::Every { interval, .. } => self.next_history as f64 * interval,
            _ => f64::INFINITY,
        }
    }

    fn cursor(&self, schedule: &Schedule, clock: &Clock) -> Cursor {
        let (step_seconds, observer_seconds) = clock.split();
        Cursor {
            next_history: self.history_time(schedule),
            step_seconds,
            observer_seconds,
        }
    }

    fn targets(&self, schedule: &Schedule) -> Targets {
        let landing = match schedule.end {
            End::Time(t_end) => schedule
                .outputs
                .get(self.next_output)
                .map_or(t_end, |&ts| ts.min(t_end)),
            End::Steps(_) => f64::INFINITY,
        };
        Targets {
            event: landing
                .min(self.history_time(schedule))
                .min(self.next_checkpoint),
            landing,
        }
    }

    /// The snapshot and history events the last step reached.
    fn events<M: Model>(
        &mut self,
        model: &M,
        schedule: &Schedule,
        observer: &mut impl Observer<M>,
        at_end: bool,
    ) -> Result<Control> {
        if matches!(schedule.end, End::Time(_))
            && self.next_output < schedule.outputs.len()
            && model.reached(schedule.outputs[self.next_output])
        {
            while self.next_output < schedule.outputs.len()
                && model.reached(schedule.outputs[self.next_output])
            {
                self.next_output += 1;
            }
            if !at_end {
                observer.snapshot(model)?;
            }
        }
        match schedule.history {
            History::Never => Ok(Control::Continue),
            History::Every { .. } => {
                if !model.reached(self.history_time(schedule)) {
                    return Ok(Control::Continue);
                }
                while model.reached(self.history_time(schedule)) {
                    self.next_history += 1;
                }
                observer.record(model)
            }
            History::Rows(rows) => {
                let fraction = schedule.fraction(model);
                if fraction < self.next_history as f64 / rows as f64 {
                    return Ok(Control::Continue);
                }
                self.next_history = (fraction * rows as f64).floor() as u64 + 1;
                observer.record(model)
            }
        }
    }

    /// A checkpoint, if its time has come.
    fn checkpoint<M: Model>(
        &mut self,
        model: &M,
        schedule: &Schedule,
        observer: &mut impl Observer<M>,
        clock: &Clock,
    ) -> Result<()> {
        let (Some(interval), t) = (schedule.checkpoint_interval, model.time()) else {
            return Ok(());
        };
        if t < self.next_checkpoint * (1.0 - LANDING) {
            return Ok(());
        }
        while self.next_checkpoint <= t * (1.0 + LANDING) {
            self.next_checkpoint += interval;
        }
        observer.checkpoint(model, self.cursor(schedule, clock))
    }
}

/// Runs `model` to the end of `schedule`, calling `observer` at each event, polling Ctrl-C
/// and updating `progress` (in thousandths of the run) after every advance. A failed step
/// calls `finish` with [`Ending::Failed`] and returns the step's error; Ctrl-C ends the loop
/// as [`Ending::Interrupted`] (the driver turns it into the exit code 130 once its
/// outputs are written).
pub fn run<M: Model>(
    model: &mut M,
    schedule: &Schedule,
    observer: &mut impl Observer<M>,
    progress: &mut Progress,
) -> Result<LoopReport> {
    let mut clock = Clock {
        start: Instant::now(),
        step_seconds: 0.0,
    };
    let first_step = model.steps();
    let mut position = Position::start(model, schedule);
    let mut output_due = false;
    let ending = loop {
        if schedule.finished(model) {
            break Ending::Finished;
        }
        let start = Instant::now();
        let stepped = model.advance(position.targets(schedule));
        clock.step_seconds += start.elapsed().as_secs_f64();
        if let Err(e) = stepped {
            let finish = Finish {
                ending: Ending::Failed,
                output_due: false,
                steps: model.steps() - first_step,
            };
            observer.finish(model, finish, position.cursor(schedule, &clock))?;
            return Err(e);
        }
        let at_end = schedule.finished(model);
        let before = position.next_output;
        let control = position.events(model, schedule, observer, at_end)?;
        output_due = at_end && position.next_output > before;
        if control == Control::Stop {
            break Ending::Stopped;
        }
        progress.set((1000.0 * schedule.fraction(model)) as u64);
        if interrupt::requested() {
            break Ending::Interrupted;
        }
        position.checkpoint(model, schedule, observer, &clock)?;
    };
    progress.finish();
    let finish = Finish {
        ending,
        output_due,
        steps: model.steps() - first_step,
    };
    observer.finish(model, finish, position.cursor(schedule, &clock))?;
    let (step_seconds, observer_seconds) = clock.split();
    Ok(LoopReport {
        ending,
        time: model.time(),
        step_seconds,
        observer_seconds,
    })
}
