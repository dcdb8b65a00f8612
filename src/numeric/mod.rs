//! Numerical algorithms over plain slices and traits, with no dependence on
//! the rest of mech, so each is testable on hand-written systems: ODE
//! integrators (`ode`), small dense solves (`linalg`).

pub mod linalg;
pub mod ode;
