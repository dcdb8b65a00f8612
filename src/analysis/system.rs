//! The view of a mechanical system that the analyses need, and checked
//! evaluation helpers on top of it.
//!
//! [`MechanicalSystem`] is implemented by the JIT-compiled kernels and, in
//! tests, by hand-written systems. The helpers here evaluate it into nalgebra
//! matrices and turn non-finite kernel output into
//! [`AnalysisError::NonFinite`], so the algorithms above never see NaN.

use std::f64::consts::PI;

use nalgebra::DMatrix;

use super::AnalysisError;

/// A mechanical system M(q) q'' = F(q, q') (time-independent; parameters baked in).
pub trait MechanicalSystem {
    /// The number of generalized coordinates n.
    fn n_coords(&self) -> usize;
    /// Which coordinates are angles (2π-periodic).
    fn is_angle(&self, a: usize) -> bool;
    /// Writes the mass matrix M(q), n×n row-major, into `out`.
    fn mass_matrix(&mut self, q: &[f64], out: &mut [f64]);
    /// Writes the forcing F(q, q') (length n) into `out`.
    fn forcing(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]);
    /// Writes ∂F_a/∂q_b and ∂F_a/∂q'_b, row-major n×n each, at (q, q').
    fn forcing_jacobians(&mut self, q: &[f64], qd: &[f64], dfdq: &mut [f64], dfdqd: &mut [f64]);
    /// A natural length/scale for non-angle coordinate a (from the parameters), used for the default search range.
    fn scale(&self, a: usize) -> f64;
    /// The number of inputs u (parameters declared with `input`); 0 by default.
    fn n_inputs(&self) -> usize {
        0
    }
    /// Writes ∂F_a/∂u_j at (q, q') into `out` (n × r, row-major) and returns
    /// true, or returns false (the default) when the system cannot.
    fn input_jacobian(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) -> bool {
        let _ = (q, qd, out);
        false
    }
    /// Writes ∂M_ab/∂q_c at `q` into `out` (n³, index (a n + b) n + c) and
    /// returns true, or returns false (the default) when the system cannot.
    fn mass_matrix_derivatives(&mut self, q: &[f64], out: &mut [f64]) -> bool {
        let _ = (q, out);
        false
    }
    /// An independent copy for another thread (the same compiled kernels,
    /// its own scratch) that answers every query at rest (q' = 0) as this
    /// system does, or `None` (the default) when the system cannot be
    /// copied; the equilibrium search then refines its starts one by one.
    fn fork_at_rest(&self) -> Option<Box<dyn MechanicalSystem + Send>> {
        None
    }
    /// Moves a start of the equilibrium search to a configuration the system
    /// can take (onto a constraint manifold), so that the starts cover it
    /// evenly; the default leaves `q` as it is.
    fn place_start(&mut self, q: &mut [f64]) {
        let _ = q;
    }
    /// The directions in which the system may move at rest at `q`: an n×k
    /// matrix with orthonormal columns spanning the tangent space of a
    /// constraint manifold, or `None` (the default) when every direction is
    /// allowed. The linearization is restricted to these directions.
    ///
    /// # Errors
    ///
    /// [`AnalysisError::DependentConstraints`] when the constraints are
    /// singular at `q`.
    fn allowed_directions(&mut self, q: &[f64]) -> Result<Option<DMatrix<f64>>, AnalysisError> {
        let _ = q;
        Ok(None)
    }
}

/// The natural size of coordinate `a`: 1 (radian) for an angle, otherwise
/// the system's scale, falling back to 1 when that is not a positive finite number.
pub(crate) fn coordinate_scale<S: MechanicalSystem + ?Sized>(system: &S, a: usize) -> f64 {
    if system.is_angle(a) {
        return 1.0;
    }
    let s = system.scale(a);
    if s.is_finite() && s > 0.0 { s } else { 1.0 }
}

/// Evaluates M(q) as a matrix, rejecting non-finite entries.
pub(crate) fn eval_mass_matrix<S: MechanicalSystem + ?Sized>(
    system: &mut S,
    q: &[f64],
) -> Result<DMatrix<f64>, AnalysisError> {
    let n = q.len();
    let mut buffer = vec![0.0; n * n];
    system.mass_matrix(q, &mut buffer);
    if buffer.iter().any(|x| !x.is_finite()) {
        return Err(AnalysisError::NonFinite { kernel: "mass matrix", q: q.to_vec() });
    }
    Ok(DMatrix::from_row_slice(n, n, &buffer))
}

/// Evaluates (∂F/∂q, ∂F/∂q') at (q, 0) as matrices, rejecting non-finite entries.
pub(crate) fn eval_static_jacobians<S: MechanicalSystem + ?Sized>(
    system: &mut S,
    q: &[f64],
) -> Result<(DMatrix<f64>, DMatrix<f64>), AnalysisError> {
    let n = q.len();
    let zero_velocity = vec![0.0; n];
    let mut dfdq = vec![0.0; n * n];
    let mut dfdqd = vec![0.0; n * n];
    system.forcing_jacobians(q, &zero_velocity, &mut dfdq, &mut dfdqd);
    if dfdq.iter().chain(&dfdqd).any(|x| !x.is_finite()) {
        return Err(AnalysisError::NonFinite { kernel: "forcing Jacobians", q: q.to_vec() });
    }
    Ok((DMatrix::from_row_slice(n, n, &dfdq), DMatrix::from_row_slice(n, n, &dfdqd)))
}

/// Maps an angle into (−π, π].
pub(crate) fn normalize_angle(theta: f64) -> f64 {
    // Most angles are already in range: they are returned as they are,
    // without the division of `rem_euclid`.
    if theta > -PI && theta <= PI {
        return theta;
    }
    let r = theta.rem_euclid(2.0 * PI);
    if r > PI { r - 2.0 * PI } else { r }
}

/// The difference a − b, wrapped into (−π, π] for an angle.
pub(crate) fn coordinate_difference(a: f64, b: f64, is_angle: bool) -> f64 {
    if is_angle { normalize_angle(a - b) } else { a - b }
}
