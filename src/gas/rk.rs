//! SSP-RK3 (Shu & Osher 1988) in the convex-combination form the stepper applies stage by stage.

/// One stage `U^(k) = a U^n + b (U^(k−1) + Δt L(U^(k−1)))`; `U^(0) = U^n`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stage {
    /// Weight of the step's initial state U^n.
    pub a: f64,
    /// Weight of the forward-Euler update of the previous stage.
    pub b: f64,
    /// Weight of this stage's right-hand side in the whole step, `U^{n+1} = U^n + Δt Σ w_k L_k`
    /// (1/6, 1/6, 2/3): what the boundary fluxes are integrated with.
    pub flux_weight: f64,
}

/// The three stages of SSP-RK3: `U1 = U + ΔtL(U)`, `U2 = ¾U + ¼(U1 + ΔtL(U1))`,
/// `U^{n+1} = ⅓U + ⅔(U2 + ΔtL(U2))`.
pub const SSP_RK3: [Stage; 3] = [
    Stage {
        a: 0.0,
        b: 1.0,
        flux_weight: 1.0 / 6.0,
    },
    Stage {
        a: 0.75,
        b: 0.25,
        flux_weight: 1.0 / 6.0,
    },
    Stage {
        a: 1.0 / 3.0,
        b: 2.0 / 3.0,
        flux_weight: 2.0 / 3.0,
    },
];
