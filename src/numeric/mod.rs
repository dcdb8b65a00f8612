//! Numerical algorithms over plain slices and traits, with no dependence on
//! the rest of mech, so each is testable on hand-written systems: ODE
//! integrators (`ode`), small dense solves (`linalg`), eigenproblems
//! (`eigen`) and Newton's method (`newton`).

pub mod eigen;
pub mod linalg;
pub mod newton;
pub mod ode;
