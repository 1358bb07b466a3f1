//! Backward Euler for Eq. 12 with Newton iterations on the nonlinearity: stable at any Δt.
//!
//! Residual at interior node i, faces at t^{n+1} (see column.rs for Φ):
//! R_i = ε_i^{n+1} P_i − ε_i^n P_i^n − (Φ_{i+½}(P) − Φ_{i−½}(P)); the Jacobian is tridiagonal
//! and each Newton update is one Thomas solve.

use super::column::Column;

/// Scratch space of the Newton-Thomas solve, allocated once per run.
#[derive(Debug, Clone)]
pub struct Workspace {
    lower: Vec<f64>,
    diag: Vec<f64>,
    upper: Vec<f64>,
    rhs: Vec<f64>,
}

impl Workspace {
    /// Scratch space for a column of `nodes` nodes.
    pub fn new(nodes: usize) -> Workspace {
        Workspace {
            lower: vec![0.0; nodes],
            diag: vec![0.0; nodes],
            upper: vec![0.0; nodes],
            rhs: vec![0.0; nodes],
        }
    }
}

/// Outcome of one implicit step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonOutcome {
    /// Newton iterations done (`MAX_ITERATIONS` when not converged).
    pub iterations: usize,
    /// Last max |δP| / P_scale.
    pub update: f64,
    /// Whether max |δP| / P_scale fell to the tolerance.
    pub converged: bool,
}

/// Newton iterations allowed per step.
pub const MAX_ITERATIONS: usize = 50;

/// One backward-Euler step: `p_old` at t^n, `p` holds the initial guess and returns P^{n+1}
/// (boundary nodes left as given). Converged when max|δP| ≤ `tolerance` · `p_scale`.
pub fn step(
    column: &Column,
    p_old: &[f64],
    p: &mut [f64],
    work: &mut Workspace,
    tolerance: f64,
    p_scale: f64,
) -> NewtonOutcome {
    let faces = column.half_diffusion.len();
    // Half coefficients D/2 and C/2 (column.rs).
    let (d, c) = (&column.half_diffusion, &column.half_advection);
    let mut update = f64::INFINITY;
    for iteration in 1..=MAX_ITERATIONS {
        for i in 1..faces {
            let (pl, pm, pr) = (p[i - 1], p[i], p[i + 1]);
            let flux_right = d[i] * (pr * pr - pm * pm) + c[i] * (pm + pr);
            let flux_left = d[i - 1] * (pm * pm - pl * pl) + c[i - 1] * (pl + pm);
            work.rhs[i] = -(column.porosity_new[i] * pm
                - column.porosity_old[i] * p_old[i]
                - (flux_right - flux_left));
            work.diag[i] = column.porosity_new[i] + 2.0 * (d[i] + d[i - 1]) * pm - c[i] + c[i - 1];
            work.upper[i] = -(2.0 * d[i] * pr + c[i]);
            work.lower[i] = -2.0 * d[i - 1] * pl + c[i - 1];
        }
        // Dirichlet nodes 0 and `faces` do not move: drop their couplings.
        work.lower[1] = 0.0;
        work.upper[faces - 1] = 0.0;
        thomas(
            &mut work.lower[1..faces],
            &mut work.diag[1..faces],
            &mut work.upper[1..faces],
            &mut work.rhs[1..faces],
        );
        update = 0.0;
        for (pressure, delta) in p[1..faces].iter_mut().zip(&work.rhs[1..faces]) {
            *pressure += delta;
            update = update.max(delta.abs());
        }
        update /= p_scale;
        if update <= tolerance {
            return NewtonOutcome {
                iterations: iteration,
                update,
                converged: true,
            };
        }
    }
    NewtonOutcome {
        iterations: MAX_ITERATIONS,
        update,
        converged: false,
    }
}

/// Solves a tridiagonal system in place (Thomas algorithm); the solution replaces `rhs` and
/// `diag` is left holding the reciprocals of the eliminated pivots. `lower[0]` and
/// `upper[n−1]` are ignored. One division per row, on the forward sweep only.
pub fn thomas(lower: &mut [f64], diag: &mut [f64], upper: &mut [f64], rhs: &mut [f64]) {
    let n = diag.len();
    diag[0] = 1.0 / diag[0];
    for i in 1..n {
        let m = lower[i] * diag[i - 1];
        diag[i] = 1.0 / (diag[i] - m * upper[i - 1]);
        rhs[i] -= m * rhs[i - 1];
    }
    rhs[n - 1] *= diag[n - 1];
    for i in (0..n - 1).rev() {
        rhs[i] = (rhs[i] - upper[i] * rhs[i + 1]) * diag[i];
    }
}

#[cfg(test)]
mod tests {
    use super::thomas;

    #[test]
    fn thomas_solves_a_tridiagonal_system() {
        // A = tridiag(-1, 4, -2), x = (1, 2, 3, 4); b = A x.
        let x = [1.0, 2.0, 3.0, 4.0];
        let mut b = [
            4.0 * 1.0 - 2.0 * 2.0,
            -1.0 + 8.0 - 6.0,
            -2.0 + 12.0 - 8.0,
            -3.0 + 16.0,
        ];
        let (mut lo, mut di, mut up) = ([-1.0; 4], [4.0; 4], [-2.0; 4]);
        thomas(&mut lo, &mut di, &mut up, &mut b);
        for (a, e) in b.iter().zip(x) {
            assert!((a - e).abs() < 1e-14);
        }
    }
}
