//! Diagnostics of the infiltration model (docs/physics.md §2): gas velocity, the plateau
//! behind the front, and the window in which the front is still inside the column.

use super::Problem;

/// Distance from the downstream end at which the valid window closes (docs/physics.md §2).
pub const END_MARGIN: f64 = 20e-3;

/// Pressure at depth x by linear interpolation between nodes.
pub fn pressure_at(problem: &Problem, pressure: &[f64], x: f64) -> f64 {
    let u = (x / problem.dx).clamp(0.0, problem.intervals as f64);
    let i = (u.floor() as usize).min(problem.intervals - 1);
    let w = u - i as f64;
    (1.0 - w) * pressure[i] + w * pressure[i + 1]
}

/// θ at the front tail x_CF − 0.2908 w_erf, where u_p = 0.95 u_comp; None before the tail
/// has entered the column.
pub fn plateau(problem: &Problem, pressure: &[f64], t: f64) -> Option<f64> {
    let x = problem.front.tail(t);
    (x > 0.0 && x < problem.length).then(|| problem.theta(pressure_at(problem, pressure, x)))
}

/// Lab-frame gas velocity u_f = u_p − (k/(εμ)) ∂P/∂x at every node (central differences,
/// one-sided at the ends).
pub fn gas_velocity(problem: &Problem, pressure: &[f64], t: f64) -> Vec<f64> {
    let n = problem.intervals;
    (0..=n)
        .map(|i| {
            let gradient = match i {
                0 => (pressure[1] - pressure[0]) / problem.dx,
                _ if i == n => (pressure[n] - pressure[n - 1]) / problem.dx,
                _ => (pressure[i + 1] - pressure[i - 1]) / (2.0 * problem.dx),
            };
            let x = problem.x(i);
            let eps = problem.front.porosity(x, t);
            problem.front.particle_velocity(x, t)
                - problem.permeability(eps) / (eps * problem.mu) * gradient
        })
        .collect()
}

/// End of the valid window: the front's leading edge x_CF + w_erf reaches L − 20 mm, or
/// `t_end` if that comes first (always `t_end` for a rigid column).
pub fn valid_window_end(problem: &Problem, t_end: f64) -> f64 {
    let f = &problem.front;
    if f.relative_speed <= 0.0 {
        return t_end;
    }
    ((problem.length - END_MARGIN - f.erf_width) / f.relative_speed).clamp(0.0, t_end)
}

/// Steady plateau: the mean of θ_plateau(t) over the last third of the valid window.
pub fn steady_plateau(history: &[(f64, f64)], window_end: f64) -> Option<f64> {
    let from = 2.0 / 3.0 * window_end;
    let samples: Vec<f64> = history
        .iter()
        .filter(|(t, _)| *t >= from && *t <= window_end)
        .map(|&(_, theta)| theta)
        .collect();
    (!samples.is_empty()).then(|| samples.iter().sum::<f64>() / samples.len() as f64)
}
