//! SPEC §2: the single-phase infiltration model (Eq. 12, Appendix A).
//!
//! Isothermal gas filtering through a column whose skeleton compacts behind a front of
//! prescribed erf shape; the frame moves with the column's upstream face:
//! ∂(εP)/∂t = (1/μ) ∂x(k P ∂x P) − ∂x[ε P (u_p − u_comp)] (the sign derived in docs/physics.md).

pub mod column;
pub mod diagnostics;
pub mod explicit;
pub mod front;
pub mod implicit;
pub mod problem;
pub mod similarity;
pub mod simulation;

pub use problem::Problem;
pub use simulation::{Failure, Scheme, Settings, Simulation};
