//! Span-averaged profiles along x and their L1 distance to a reference solution.

use super::law::Primitive;
use super::solver::Solver;

/// Fields along x, averaged over the other axes (arithmetic mean of the cell values).
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Cell centres (m).
    pub x: Vec<f64>,
    /// Density (kg/m³).
    pub rho: Vec<f64>,
    /// Velocity along x (m/s).
    pub u: Vec<f64>,
    /// Pressure (Pa).
    pub p: Vec<f64>,
    /// Temperature (K).
    pub temperature: Vec<f64>,
    /// Porosity.
    pub eps: Vec<f64>,
}

impl Profile {
    /// The span-averaged profile of the solver's current state.
    pub fn of<const D: usize>(solver: &Solver<D>) -> Self {
        let grid = solver.grid();
        let nx = grid.cells[0];
        let rows: usize = grid.cells[1..].iter().product();
        let w = solver.primitives();
        let eps = &solver.porosity().eps;
        let gas = solver.gas();
        let mut out = Self {
            x: (0..nx).map(|i| grid.centre(0, i)).collect(),
            rho: vec![0.0; nx],
            u: vec![0.0; nx],
            p: vec![0.0; nx],
            temperature: vec![0.0; nx],
            eps: vec![0.0; nx],
        };
        for start in grid.row_starts() {
            for i in 0..nx {
                let c = start + i;
                out.rho[i] += w.rho[c];
                out.u[i] += w.u[0][c];
                out.p[i] += w.p[c];
                out.temperature[i] += gas.temperature(w.rho[c], w.p[c]);
                out.eps[i] += eps[c];
            }
        }
        let inv = 1.0 / rows as f64;
        for v in [
            &mut out.rho,
            &mut out.u,
            &mut out.p,
            &mut out.temperature,
            &mut out.eps,
        ] {
            v.iter_mut().for_each(|q| *q *= inv);
        }
        out
    }

    /// L1 errors `Σ |q − q_ref(x_i)| Δx` of (ρ, u, p) against `reference`.
    pub fn l1_error(&self, dx: f64, reference: impl Fn(f64) -> Primitive<1>) -> [f64; 3] {
        let mut err = [0.0; 3];
        for (i, &x) in self.x.iter().enumerate() {
            let r = reference(x);
            err[0] += (self.rho[i] - r.rho).abs() * dx;
            err[1] += (self.u[i] - r.u[0]).abs() * dx;
            err[2] += (self.p[i] - r.p).abs() * dx;
        }
        err
    }
}
