//! Numerical algorithms over plain slices and traits, with no dependence on
//! the rest of mech, so each is testable on hand-written systems: ODE
//! integrators (`ode`), small dense solves (`linalg`), eigenproblems
//! (`eigen`), banded LU factorisation (`banded`), two-point boundary-value
//! problems by Gauss collocation with error control (`bvp`), Newton's method (`newton`), roots and extrema on a bracket
//! (`roots`), Gauss–Legendre quadrature (`quadrature`), and the saddle-point systems of constrained mechanics
//! (`saddle`), with the fixed points of piecewise-affine maps that
//! constraint forces inside friction forces need (`piecewise`), and
//! Lyapunov exponents by Benettin's re-orthonormalisation (`lyapunov`), and
//! states of one energy and the window of a plane where it is reached
//! (`shell`).

pub mod banded;
pub mod bvp;
pub mod eigen;
pub mod linalg;
pub mod lyapunov;
pub mod newton;
pub mod ode;
pub mod piecewise;
pub mod quadrature;
pub mod roots;
pub mod saddle;
pub mod shell;
