//! The time loop of the infiltration model: state, scheme choice, stability control.

use serde::{Deserialize, Serialize};

use super::Problem;
use super::column::{Column, FaceTime};
use super::{explicit, implicit};

/// Why an infiltration step failed.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// The explicit scheme's stability number exceeded 1 with a fixed Δt (Appendix A).
    StabilityLimit {
        /// Time of the step (s).
        t: f64,
        /// Where the number is largest (m).
        x: f64,
        /// The stability number r.
        number: f64,
        /// The step Δt (s).
        dt: f64,
        /// The largest stable Δt there (s).
        dt_limit: f64,
    },
    /// The implicit step's Newton iteration did not converge.
    Newton {
        /// Time of the step (s).
        t: f64,
        /// Iterations taken.
        iterations: usize,
        /// The last update, relative to P_r.
        update: f64,
    },
    /// A non-finite or non-positive pressure.
    NonPhysical {
        /// Time (s).
        t: f64,
        /// The node.
        node: usize,
        /// Its position (m).
        x: f64,
        /// The pressure found (Pa).
        pressure: f64,
    },
}

/// A step's outcome.
pub type Result<T> = std::result::Result<T, Failure>;

/// Steps between samples of the stability number for `max_stability` (every step is still
/// checked against the limit).
const STABILITY_SAMPLE: u64 = 64;

/// Time integration scheme of the infiltration equation (`numerics.scheme` in case files).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// Appendix A: forward Euler, central differences; Δt limited by stability.
    Explicit,
    /// Backward Euler with Newton iterations: stable at any Δt.
    Implicit,
}

/// Pressure on the nodes at time `t`, and what it takes to advance it.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The problem in solver units.
    pub problem: Problem,
    /// Explicit (Appendix A) or implicit.
    pub scheme: Scheme,
    /// Current time step (the explicit scheme may halve it when adaptive).
    pub dt: f64,
    /// Halve Δt where the explicit scheme's stability number exceeds 1 (else stop).
    pub adaptive: bool,
    /// Newton's convergence tolerance of the implicit step, relative to P_r.
    pub newton_tolerance: f64,
    /// Pressure P at the nodes (Pa).
    pub pressure: Vec<f64>,
    /// Steps taken.
    pub steps: u64,
    /// Largest explicit stability number met so far (sampled every 64 steps).
    pub max_stability: f64,
    /// Most Newton iterations one implicit step needed.
    pub max_newton_iterations: usize,
    /// Newton iterations of all implicit steps together.
    pub newton_iterations: u64,
    /// Highest node where P ≠ P0 (the disturbance only grows).
    disturbed: usize,
    /// t = time_base + steps_since_base · dt, exact multiples between Δt changes.
    time_base: f64,
    steps_since_base: u64,
    column: Column,
    scratch: Vec<f64>,
    workspace: implicit::Workspace,
}

/// How the solver steps: the scheme, Δt and its control.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Explicit (Appendix A) or implicit.
    pub scheme: Scheme,
    /// Time step Δt (s).
    pub dt: f64,
    /// Explicit scheme: halve Δt where the stability number exceeds 1, instead of stopping.
    pub adaptive: bool,
    /// Implicit scheme: Newton stops when the update is below this fraction of P_r.
    pub newton_tolerance: f64,
}

impl Simulation {
    /// The initial state: P = P0 inside, P_r at the face (Eqs. A10-A12).
    pub fn new(problem: &Problem, numerics: &Settings) -> Simulation {
        let nodes = problem.intervals + 1;
        let mut pressure = vec![problem.p0; nodes];
        pressure[0] = problem.p_r;
        let dt = numerics.dt;
        // Faces at t^n for the explicit scheme, at t^{n+1} for the implicit one.
        let faces_at = match numerics.scheme {
            Scheme::Explicit => FaceTime::Old,
            Scheme::Implicit => FaceTime::New,
        };
        let column = Column::new(problem, dt, 0.0, dt, faces_at);
        Simulation {
            problem: problem.clone(),
            scheme: numerics.scheme,
            dt,
            adaptive: numerics.adaptive,
            newton_tolerance: numerics.newton_tolerance,
            scratch: pressure.clone(),
            pressure,
            steps: 0,
            disturbed: 0,
            max_stability: 0.0,
            max_newton_iterations: 0,
            newton_iterations: 0,
            time_base: 0.0,
            steps_since_base: 0,
            column,
            workspace: implicit::Workspace::new(nodes),
        }
    }

    /// Current time (s).
    pub fn time(&self) -> f64 {
        self.time_base + self.steps_since_base as f64 * self.dt
    }

    /// End of the step about to be taken, computed as [`Simulation::time`] will compute it
    /// then, so that consecutive steps share their boundary times bit for bit.
    fn next_time(&self) -> f64 {
        self.time_base + (self.steps_since_base + 1) as f64 * self.dt
    }

    /// Advances while a step does not overshoot `t_target` by more than half a step.
    pub fn run_until(&mut self, t_target: f64) -> Result<()> {
        while self.time() < t_target - 0.5 * self.dt {
            self.step()?;
        }
        Ok(())
    }

    /// One step of the case's scheme.
    pub fn step(&mut self) -> Result<()> {
        match self.scheme {
            Scheme::Explicit => self.step_explicit(),
            Scheme::Implicit => self.step_implicit(),
        }?;
        self.steps += 1;
        self.steps_since_base += 1;
        let (t, t_next) = (self.time(), self.next_time());
        self.column.advance(&self.problem, self.dt, t, t_next);
        Ok(())
    }

    /// Faces the explicit step must visit: up to the node after the last disturbed one, or
    /// past the front's reach, whichever is further; the update is exactly the identity
    /// beyond (P = P0 there and the coefficients are uniform).
    fn active_faces(&self) -> usize {
        let reach = (self.disturbed + 1).max(self.column.front_reach(&self.problem));
        (reach + 1).min(self.problem.intervals)
    }

    /// Moves `disturbed` to the last node below `faces` (the nodes just updated) where P ≠ P0.
    fn track_disturbance(&mut self, faces: usize) {
        let mut i = faces - 1;
        while i > self.disturbed && self.pressure[i] == self.problem.p0 {
            i -= 1;
        }
        self.disturbed = self.disturbed.max(i);
    }

    fn step_explicit(&mut self) -> Result<()> {
        loop {
            let faces = self.active_faces();
            let sample = self
                .steps
                .is_multiple_of(STABILITY_SAMPLE)
                .then(|| explicit::stability(&self.column, &self.pressure, faces).number);
            let exceeded = explicit::step(&self.column, &self.pressure, &mut self.scratch, faces);
            if !exceeded {
                self.max_stability = self.max_stability.max(sample.unwrap_or(0.0));
                std::mem::swap(&mut self.pressure, &mut self.scratch);
                self.track_disturbance(faces);
                return Ok(());
            }
            let check = explicit::stability(&self.column, &self.pressure, faces);
            let t = self.time();
            if !self.adaptive {
                return Err(Failure::StabilityLimit {
                    t,
                    x: self.problem.x(check.node),
                    number: check.number,
                    dt: self.dt,
                    dt_limit: self.dt / check.number,
                });
            }
            // Halve Δt and redo the step from the same state.
            self.time_base = t;
            self.steps_since_base = 0;
            self.dt *= 0.5;
            let t_next = self.next_time();
            self.column.advance(&self.problem, self.dt, t, t_next);
        }
    }

    fn step_implicit(&mut self) -> Result<()> {
        // Initial guess: linear extrapolation 2Pⁿ − Pⁿ⁻¹ (scratch holds Pⁿ⁻¹, or Pⁿ at the
        // start); it saves Newton iterations where the front moves steadily.
        for (guess, &p) in self.scratch.iter_mut().zip(&self.pressure) {
            *guess = 2.0 * p - *guess;
        }
        let outcome = implicit::step(
            &self.column,
            &self.pressure,
            &mut self.scratch,
            &mut self.workspace,
            self.newton_tolerance,
            self.problem.p_r,
        );
        if !outcome.converged {
            return Err(Failure::Newton {
                t: self.time(),
                iterations: outcome.iterations,
                update: outcome.update,
            });
        }
        self.max_newton_iterations = self.max_newton_iterations.max(outcome.iterations);
        self.newton_iterations += outcome.iterations as u64;
        std::mem::swap(&mut self.pressure, &mut self.scratch);
        Ok(())
    }

    /// Stops the run if any pressure is non-finite or not positive, naming where and when.
    pub fn check_physical(&self) -> Result<()> {
        match self
            .pressure
            .iter()
            .position(|p| !(p.is_finite() && *p > 0.0))
        {
            None => Ok(()),
            Some(i) => Err(Failure::NonPhysical {
                t: self.time(),
                node: i,
                x: self.problem.x(i),
                pressure: self.pressure[i],
            }),
        }
    }
}
