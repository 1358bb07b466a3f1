//! Node and face coefficients of the discrete Eq. 12 (Eqs. A3-A7), kept current as the front
//! moves by re-evaluating only the nodes it is crossing.
//!
//! Conventions (docs/conventions.md): nodes i = 0..=n at x_i = iΔx, face f = i + ½ between
//! nodes i and i+1 (index f = i, f = 0..n). The discrete flux through face f, times Δt/Δx, is
//! Φ_f = D_f P̄_f (P_{i+1} − P_i) + C_f P̄_f with P̄_f the arithmetic mean (A3),
//! D_f = Δt k_f/(μΔx²) and C_f = −s Δt ε_f (ū_p,f − u_comp)/Δx (s = advection sign; ε_f, k_f
//! harmonic means A5-A6, ū_p,f arithmetic mean A4). The column stores D_f/2 and C_f/2, so
//! that Φ_f = (D_f/2)(P_i + P_{i+1})(P_{i+1} − P_i) + (C_f/2)(P_i + P_{i+1}).

use super::Problem;

/// When the face coefficients are evaluated: at the start of the step (explicit scheme) or
/// at its end (implicit scheme).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaceTime {
    /// At `t_old`, the start of the step (explicit scheme).
    Old,
    /// At `t_new`, the end of the step (implicit scheme).
    New,
}

/// Coefficients for one step from `t_old` to `t_new`, faces evaluated at [`FaceTime`].
#[derive(Debug, Clone)]
pub struct Column {
    /// ε at the nodes at `t_old`.
    pub porosity_old: Vec<f64>,
    /// ε at the nodes at `t_new`.
    pub porosity_new: Vec<f64>,
    /// ε_old / ε_new per node (1 where the front has not been).
    pub ratio: Vec<f64>,
    /// 1 / ε_new per node.
    pub inv_porosity_new: Vec<f64>,
    /// 1 / ε_old per node (for the stability number).
    pub inv_porosity_old: Vec<f64>,
    /// Half the diffusion coefficient, D_f/2, per face.
    pub half_diffusion: Vec<f64>,
    /// Half the advection coefficient, C_f/2, per face.
    pub half_advection: Vec<f64>,
    /// erf(4 (x_i − x_CF)/w) at `t_old` and `t_new`: ε and u_p both follow from it.
    shape_old: Vec<f64>,
    shape_new: Vec<f64>,
    dt: f64,
    faces_at: FaceTime,
    t_old: f64,
    t_new: f64,
}

impl Column {
    /// Coefficients of the first step, evaluated at every node.
    pub fn new(problem: &Problem, dt: f64, t_old: f64, t_new: f64, faces_at: FaceTime) -> Column {
        let nodes = problem.intervals + 1;
        let mut c = Column {
            porosity_old: vec![0.0; nodes],
            porosity_new: vec![0.0; nodes],
            ratio: vec![0.0; nodes],
            inv_porosity_new: vec![0.0; nodes],
            inv_porosity_old: vec![0.0; nodes],
            half_diffusion: vec![0.0; nodes - 1],
            half_advection: vec![0.0; nodes - 1],
            shape_old: vec![0.0; nodes],
            shape_new: vec![0.0; nodes],
            dt,
            faces_at,
            t_old,
            t_new,
        };
        c.evaluate(problem, 0, nodes, false);
        c
    }

    /// The last node whose update the front can affect at this step: beyond it ε, u_p and
    /// the faces all take their far-ahead values.
    pub fn front_reach(&self, problem: &Problem) -> usize {
        let front = &problem.front;
        let x = front.position(self.t_new) + front.active_half_width();
        (((x / problem.dx).floor().max(0.0) as usize) + 2).min(self.porosity_old.len() - 1)
    }

    /// Moves the coefficients to a step of length `dt` from `t_old` to `t_new`,
    /// re-evaluating only where the front changes ε or u_p. Bit-identical to a full
    /// re-evaluation (tested), because erf saturates to exactly ±1 outside that window.
    pub fn advance(&mut self, problem: &Problem, dt: f64, t_old: f64, t_new: f64) {
        let continues = t_old == self.t_new && dt == self.dt;
        let prev_old = self.t_old;
        self.dt = dt;
        self.t_old = t_old;
        self.t_new = t_new;
        let nodes = self.porosity_old.len();
        if !continues {
            self.evaluate(problem, 0, nodes, false);
            return;
        }
        let front = &problem.front;
        if front.relative_speed == 0.0 {
            return;
        }
        // A node outside this window is saturated at the previous and the current times.
        let moved = front.position(t_new) - front.position(prev_old);
        let reach = front.active_half_width() + 2.0 * moved.abs() + 1e-12;
        // Continuing: the previous step spanned prev_old..t_old, this one t_old..t_new.
        let lo = front.position(prev_old) - reach;
        let hi = front.position(t_new) + reach;
        let first = ((lo / problem.dx).ceil().max(0.0) as usize).min(nodes);
        let last = (((hi / problem.dx).floor() as usize) + 1).min(nodes);
        if first < last {
            self.evaluate(problem, first, last, true);
        }
    }

    /// Evaluates nodes `first..last` and the faces that touch them; `shift` reuses the
    /// previous step's new shape as this step's old one.
    fn evaluate(&mut self, problem: &Problem, first: usize, last: usize, shift: bool) {
        let front = &problem.front;
        let shape = |x: f64, t: f64| front.shape(x, t);
        for i in first..last {
            let x = problem.x(i);
            if shift {
                // The previous step's new values are this step's old ones, bit for bit.
                self.shape_old[i] = self.shape_new[i];
                self.porosity_old[i] = self.porosity_new[i];
                self.inv_porosity_old[i] = self.inv_porosity_new[i];
            } else {
                self.shape_old[i] = shape(x, self.t_old);
                self.porosity_old[i] = front.porosity_from_shape(self.shape_old[i]);
                self.inv_porosity_old[i] = 1.0 / self.porosity_old[i];
            }
            self.shape_new[i] = shape(x, self.t_new);
            let new = front.porosity_from_shape(self.shape_new[i]);
            self.porosity_new[i] = new;
            self.inv_porosity_new[i] = 1.0 / new;
            // A division, not old × (1/new): equal porosities must give exactly 1.
            self.ratio[i] = self.porosity_old[i] / new;
        }
        let faces = self.half_diffusion.len();
        let face_first = first.saturating_sub(1);
        let face_last = last.min(faces);
        if face_first >= face_last {
            return;
        }
        let (dt, dx) = (self.dt, problem.dx);
        let at_face = if self.faces_at == FaceTime::Old {
            &self.shape_old
        } else {
            &self.shape_new
        };
        let node = |i: usize| {
            let s = at_face[i];
            let eps = front.porosity_from_shape(s);
            (eps, problem.permeability(eps), front.velocity_from_shape(s))
        };
        let mut left = node(face_first);
        for f in face_first..face_last {
            let right = node(f + 1);
            let eps_face = 2.0 * left.0 * right.0 / (left.0 + right.0);
            let k_face = 2.0 * left.1 * right.1 / (left.1 + right.1);
            let up_face = 0.5 * (left.2 + right.2);
            self.half_diffusion[f] = 0.5 * dt * k_face / (problem.mu * dx * dx);
            self.half_advection[f] = -0.5
                * problem.advection_sign
                * dt
                * eps_face
                * (up_face - front.compacted_velocity)
                / dx;
            left = right;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::InfiltrationCase;

    fn problem() -> Problem {
        let case: InfiltrationCase =
            toml::from_str("name = \"t\"\nmodel = \"infiltration\"\n").unwrap();
        crate::drivers::infiltration::problem(&case)
    }

    #[test]
    fn windowed_update_equals_full_evaluation() {
        let p = problem();
        let dt = 1e-7;
        let mut c = Column::new(&p, dt, 0.0, dt, FaceTime::Old);
        for j in 1..20_000 {
            let (t, t_next) = (j as f64 * dt, (j + 1) as f64 * dt);
            c.advance(&p, dt, t, t_next);
        }
        let (t, t_next) = (19_999.0 * dt, 20_000.0 * dt);
        let full = Column::new(&p, dt, t, t_next, FaceTime::Old);
        assert_eq!(c.inv_porosity_old, full.inv_porosity_old);
        assert_eq!(c.inv_porosity_new, full.inv_porosity_new);
        assert_eq!(c.porosity_old, full.porosity_old);
        assert_eq!(c.porosity_new, full.porosity_new);
        assert_eq!(c.ratio, full.ratio);
        assert_eq!(c.half_diffusion, full.half_diffusion);
        assert_eq!(c.half_advection, full.half_advection);
    }
}
