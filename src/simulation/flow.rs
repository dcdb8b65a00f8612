//! The flow y' = f(t, y) of a constrained system linearized about a state on
//! its constraints, in state space: what `linearize at` gives for a moving
//! state of a model with constraints (the upright rolling disc), where the
//! constraint forces depend on the velocities and no second-order form
//! M δq'' + … = 0 over allowed directions exists.
//!
//! The Jacobian J = ∂f/∂y of the constrained right-hand side (the saddle
//! solve inside) and the Jacobian C of the constraint functions (the
//! holonomic g_k and every velocity form) are taken by central differences
//! with steps 10⁻⁵·max(1, |y_i|), so their entries are accurate to about
//! 10⁻¹⁰ relative. The state space allowed by the constraints near y is the
//! null space of C, spanned by the orthonormal columns of T (the eigenvectors
//! of CᵀC with eigenvalues below 10⁻¹² of the largest); the flow maps it into
//! itself, so its linearization there is A = Tᵀ J T.

use nalgebra::DMatrix;

use crate::numeric::ode::{OdeSystem, RhsError};

use super::compiled::CompiledSystem;
use super::constrained::ConstrainedRhs;

/// The relative step of the central differences.
const STEP: f64 = 1e-5;
/// Eigenvalues of CᵀC below this times the largest span the null space (singular
/// values of C below 10⁻⁶ of the largest; the eigen solver resolves CᵀC to round-off of its largest).
const NULL: f64 = 1e-12;

/// The linearized flow on the constraint manifold.
#[derive(Clone, Debug, PartialEq)]
pub struct ManifoldFlow {
    /// T: 2n rows (δq, δq'), one orthonormal column per allowed direction a, δy = T a.
    pub basis: DMatrix<f64>,
    /// A = Tᵀ J T: d/dt a = A a.
    pub first_order: DMatrix<f64>,
    /// max |q''| at the state: zero for a steady state.
    pub largest_acceleration: f64,
}

/// The flow of `compiled` (a model with constraints) linearized about `y` =
/// (q, q') at time `t`; `None` for a model without constraints.
///
/// # Errors
///
/// The right-hand side's error where the constrained system cannot be
/// solved near `y`.
pub fn linearized_flow(compiled: &CompiledSystem, t: f64, y: &[f64]) -> Result<Option<ManifoldFlow>, RhsError> {
    let Some(mut rhs) = ConstrainedRhs::new(compiled) else { return Ok(None) };
    let dim = y.len();
    let mut f0 = vec![0.0; dim];
    rhs.rhs(t, y, &mut f0)?;
    let largest_acceleration = f0[dim / 2..].iter().fold(0.0_f64, |m, a| m.max(a.abs()));
    let rows = rhs.constraint_values(t, y).len();
    let (mut jacobian, mut constraints) = (DMatrix::zeros(dim, dim), DMatrix::zeros(rows, dim));
    let (mut plus, mut minus) = (vec![0.0; dim], vec![0.0; dim]);
    let mut probe = y.to_vec();
    for i in 0..dim {
        let h = STEP * y[i].abs().max(1.0);
        probe[i] = y[i] + h;
        rhs.rhs(t, &probe, &mut plus)?;
        let c_plus = rhs.constraint_values(t, &probe);
        probe[i] = y[i] - h;
        rhs.rhs(t, &probe, &mut minus)?;
        let c_minus = rhs.constraint_values(t, &probe);
        probe[i] = y[i];
        for k in 0..dim {
            jacobian[(k, i)] = (plus[k] - minus[k]) / (2.0 * h);
        }
        for k in 0..rows {
            constraints[(k, i)] = (c_plus[k] - c_minus[k]) / (2.0 * h);
        }
    }
    if jacobian.iter().chain(constraints.iter()).any(|x| !x.is_finite()) {
        return Err(RhsError::new("the equations of motion are not finite next to this state"));
    }
    let normal = constraints.transpose() * &constraints;
    let eigen = normal.symmetric_eigen();
    let largest = eigen.eigenvalues.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let allowed: Vec<usize> = (0..dim).filter(|&j| eigen.eigenvalues[j] <= NULL * largest).collect();
    let mut basis = DMatrix::zeros(dim, allowed.len());
    for (column, &j) in allowed.iter().enumerate() {
        basis.set_column(column, &eigen.eigenvectors.column(j));
    }
    let first_order = basis.transpose() * &jacobian * &basis;
    Ok(Some(ManifoldFlow { basis, first_order, largest_acceleration }))
}
