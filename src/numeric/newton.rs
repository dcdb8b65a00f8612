//! Newton's method with a backtracking line search for square systems G(x) = 0.
//!
//! Each iteration solves J dx = −G for the Newton direction: by LU with
//! partial pivoting when the pivots show J to be well conditioned, otherwise
//! by the minimum-norm least-squares solution from an SVD (so a rank-deficient
//! Jacobian, as on a continuum of solutions, still gives a sensible step). The
//! step is capped in length, then shortened by halving until the merit
//! function ½|G|² decreases sufficiently (Armijo). When no Newton step is
//! accepted, Levenberg–Marquardt steps (JᵀJ + μ D) dx = −Jᵀ G with growing μ
//! are tried before the solver gives up.
//!
//! The solver never panics and never returns a non-finite point: every
//! outcome is either a [`NewtonSolution`] or a typed [`NewtonError`].

use nalgebra::{DMatrix, DVector, SVD};

/// A square system of equations G(x) = 0 with its Jacobian.
pub trait NonlinearEquations {
    /// The number of unknowns, which is also the number of equations.
    fn dim(&self) -> usize;
    /// Writes G(x) into `out` (length [`dim`](Self::dim)).
    fn residual(&mut self, x: &[f64], out: &mut [f64]);
    /// Writes ∂Gᵢ/∂xⱼ into `out`, row-major (length dim²).
    fn jacobian(&mut self, x: &[f64], out: &mut [f64]);
}

/// Settings for [`solve`].
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonOptions {
    /// Convergence is declared when max |Gᵢ| ≤ this.
    pub residual_tolerance: f64,
    /// The largest number of Jacobian evaluations (iterations).
    pub max_iterations: usize,
    /// A natural size for each unknown; empty means 1 for every unknown.
    pub step_scale: Vec<f64>,
    /// The largest step, measured as max |dxᵢ| / step_scaleᵢ.
    pub max_step: f64,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        NewtonOptions { residual_tolerance: 1e-12, max_iterations: 50, step_scale: Vec::new(), max_step: 1.0 }
    }
}

/// A converged solution of G(x) = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonSolution {
    /// The solution.
    pub x: Vec<f64>,
    /// max |Gᵢ(x)|.
    pub residual_norm: f64,
    /// The number of iterations taken.
    pub iterations: usize,
}

/// Why Newton's method did not reach a solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NewtonError {
    /// The starting point or the step scale does not have `dim` entries.
    #[error("expected {expected} unknowns, found {found}")]
    DimensionMismatch {
        /// The dimension of the system.
        expected: usize,
        /// The length that was given.
        found: usize,
    },
    /// The residual or the Jacobian was NaN or infinite at an iterate.
    #[error("residual or Jacobian is not finite at iteration {iteration}")]
    NonFinite {
        /// The iteration at which it happened.
        iteration: usize,
    },
    /// The Jacobian is zero (or numerically so) while the residual is not.
    #[error("singular Jacobian at iteration {iteration} (residual {residual_norm:e})")]
    SingularJacobian {
        /// The iteration at which it happened.
        iteration: usize,
        /// max |Gᵢ| there.
        residual_norm: f64,
    },
    /// No step reduces the residual: a local minimum of |G| that is not a root.
    #[error("no step reduces the residual at iteration {iteration} (residual {residual_norm:e})")]
    Stalled {
        /// The iteration at which it happened.
        iteration: usize,
        /// max |Gᵢ| there.
        residual_norm: f64,
    },
    /// The iteration limit was reached before convergence.
    #[error("no convergence after {iterations} iterations (residual {residual_norm:e})")]
    NoConvergence {
        /// The number of iterations taken.
        iterations: usize,
        /// max |Gᵢ| at the last iterate.
        residual_norm: f64,
    },
}

/// A pivot ratio of the LU factors below which the least-squares (SVD) step is used instead.
const LU_PIVOT_RATIO: f64 = 1e-12;
/// Relative cutoff for singular values in the least-squares step.
const SVD_CUTOFF: f64 = 1e-12;
/// The sufficient-decrease constant of the Armijo test.
const ARMIJO: f64 = 1e-4;
/// The number of step halvings before the line search gives up.
const MAX_HALVINGS: usize = 30;
/// A residual within this factor of the tolerance counts as converged when no
/// step can reduce it further (the round-off floor of the residual).
const ROUND_OFF_FACTOR: f64 = 100.0;

/// Solves G(x) = 0 from `x0` by damped Newton iteration.
pub fn solve<E: NonlinearEquations + ?Sized>(
    equations: &mut E,
    x0: &[f64],
    options: &NewtonOptions,
) -> Result<NewtonSolution, NewtonError> {
    let n = equations.dim();
    if x0.len() != n {
        return Err(NewtonError::DimensionMismatch { expected: n, found: x0.len() });
    }
    if !options.step_scale.is_empty() && options.step_scale.len() != n {
        return Err(NewtonError::DimensionMismatch { expected: n, found: options.step_scale.len() });
    }
    let step_scale: Vec<f64> = (0..n)
        .map(|i| match options.step_scale.get(i) {
            Some(&s) if s.is_finite() && s > 0.0 => s,
            _ => 1.0,
        })
        .collect();
    if x0.iter().any(|x| !x.is_finite()) {
        return Err(NewtonError::NonFinite { iteration: 0 });
    }

    let mut x = x0.to_vec();
    let mut residual = vec![0.0; n];
    equations.residual(&x, &mut residual);
    if residual.iter().any(|r| !r.is_finite()) {
        return Err(NewtonError::NonFinite { iteration: 0 });
    }
    let mut jacobian_buffer = vec![0.0; n * n];
    let mut lu_scratch = vec![0.0; n * n];
    let mut trial = Trial { x: vec![0.0; n], residual: vec![0.0; n] };

    for iteration in 0..=options.max_iterations {
        let residual_norm = max_abs(&residual);
        if residual_norm <= options.residual_tolerance {
            return Ok(NewtonSolution { x, residual_norm, iterations: iteration });
        }
        if iteration == options.max_iterations {
            return Err(NewtonError::NoConvergence { iterations: iteration, residual_norm });
        }
        equations.jacobian(&x, &mut jacobian_buffer);
        if jacobian_buffer.iter().any(|j| !j.is_finite()) {
            return Err(NewtonError::NonFinite { iteration });
        }
        let merit = half_norm_squared(&residual);

        let mut accepted = false;
        if let Some(mut direction) = newton_direction(&jacobian_buffer, &residual, &mut lu_scratch) {
            cap_step(&mut direction, &step_scale, options.max_step);
            accepted = line_search(equations, &x, &direction, merit, &mut trial);
        }
        if !accepted {
            let jacobian = DMatrix::from_row_slice(n, n, &jacobian_buffer);
            let rhs = DVector::from_iterator(n, residual.iter().map(|r| -r));
            accepted =
                levenberg_marquardt(equations, &x, &jacobian, &rhs, merit, &step_scale, options.max_step, &mut trial);
            if !accepted {
                if residual_norm <= ROUND_OFF_FACTOR * options.residual_tolerance {
                    return Ok(NewtonSolution { x, residual_norm, iterations: iteration });
                }
                if jacobian.amax() == 0.0 {
                    return Err(NewtonError::SingularJacobian { iteration, residual_norm });
                }
                return Err(NewtonError::Stalled { iteration, residual_norm });
            }
        }
        std::mem::swap(&mut x, &mut trial.x);
        std::mem::swap(&mut residual, &mut trial.residual);
    }
    // The loop always returns at `iteration == max_iterations`; this is for the type checker.
    let residual_norm = max_abs(&residual);
    Err(NewtonError::NoConvergence { iterations: options.max_iterations, residual_norm })
}

/// Scratch space for a trial point and its residual.
struct Trial {
    /// The trial point.
    x: Vec<f64>,
    /// G at the trial point.
    residual: Vec<f64>,
}

/// Solves J dx = −G: by LU when well conditioned, else by minimum-norm least squares.
///
/// `jacobian` is row-major; `scratch` (n² entries) receives the LU factors.
fn newton_direction(jacobian: &[f64], residual: &[f64], scratch: &mut [f64]) -> Option<DVector<f64>> {
    let n = residual.len();
    scratch.copy_from_slice(jacobian);
    let mut dx = DVector::from_iterator(n, residual.iter().map(|r| -r));
    if lu_solve_in_place(scratch, n, dx.as_mut_slice()) && dx.iter().all(|v| v.is_finite()) {
        return Some(dx);
    }
    let matrix = DMatrix::from_row_slice(n, n, jacobian);
    let rhs = DVector::from_iterator(n, residual.iter().map(|r| -r));
    let svd = SVD::try_new(matrix, true, true, f64::EPSILON, 200 + 60 * n)?;
    let largest = svd.singular_values.iter().fold(0.0_f64, |acc, &s| acc.max(s));
    if largest == 0.0 {
        return None;
    }
    let dx = svd.solve(&rhs, SVD_CUTOFF * largest).ok()?;
    if dx.iter().all(|v| v.is_finite()) && dx.amax() > 0.0 { Some(dx) } else { None }
}

/// Solves A x = b in place by Gaussian elimination with partial pivoting (A row-major n×n,
/// overwritten; b overwritten by x). Returns false, leaving garbage, when a pivot falls
/// below [`LU_PIVOT_RATIO`] times the largest pivot or the matrix is zero.
fn lu_solve_in_place(a: &mut [f64], n: usize, b: &mut [f64]) -> bool {
    let scale = a.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
    if scale == 0.0 {
        return false;
    }
    let mut max_pivot = 0.0_f64;
    let mut min_pivot = f64::INFINITY;
    for k in 0..n {
        let pivot_row = (k..n).max_by(|&i, &j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs())).unwrap_or(k);
        if pivot_row != k {
            for j in 0..n {
                a.swap(k * n + j, pivot_row * n + j);
            }
            b.swap(k, pivot_row);
        }
        let pivot = a[k * n + k];
        max_pivot = max_pivot.max(pivot.abs());
        min_pivot = min_pivot.min(pivot.abs());
        if pivot == 0.0 {
            return false;
        }
        for i in k + 1..n {
            let factor = a[i * n + k] / pivot;
            if factor != 0.0 {
                for j in k + 1..n {
                    a[i * n + j] -= factor * a[k * n + j];
                }
                b[i] -= factor * b[k];
            }
        }
    }
    if min_pivot <= LU_PIVOT_RATIO * max_pivot {
        return false;
    }
    for k in (0..n).rev() {
        let mut sum = b[k];
        for j in k + 1..n {
            sum -= a[k * n + j] * b[j];
        }
        b[k] = sum / a[k * n + k];
    }
    true
}

/// Shrinks `direction` so that max |dxᵢ| / scaleᵢ ≤ `max_step`.
fn cap_step(direction: &mut DVector<f64>, step_scale: &[f64], max_step: f64) {
    let length = direction.iter().zip(step_scale).fold(0.0_f64, |acc, (d, s)| acc.max(d.abs() / s));
    if max_step.is_finite() && max_step > 0.0 && length > max_step {
        *direction *= max_step / length;
    }
}

/// Backtracks along `direction` until ½|G|² drops by the Armijo factor; fills `trial` on success.
fn line_search<E: NonlinearEquations + ?Sized>(
    equations: &mut E,
    x: &[f64],
    direction: &DVector<f64>,
    merit: f64,
    trial: &mut Trial,
) -> bool {
    let mut alpha = 1.0;
    for _ in 0..MAX_HALVINGS {
        if evaluate_trial(equations, x, direction, alpha, trial)
            && half_norm_squared(&trial.residual) <= (1.0 - ARMIJO * alpha) * merit
        {
            return true;
        }
        alpha *= 0.5;
    }
    false
}

/// Tries Levenberg–Marquardt steps with growing damping; fills `trial` on success.
#[allow(clippy::too_many_arguments)]
fn levenberg_marquardt<E: NonlinearEquations + ?Sized>(
    equations: &mut E,
    x: &[f64],
    jacobian: &DMatrix<f64>,
    rhs: &DVector<f64>,
    merit: f64,
    step_scale: &[f64],
    max_step: f64,
    trial: &mut Trial,
) -> bool {
    let normal = jacobian.transpose() * jacobian;
    let gradient = jacobian.transpose() * rhs;
    let largest_diagonal = normal.diagonal().iter().fold(0.0_f64, |acc, &d| acc.max(d));
    if largest_diagonal == 0.0 || gradient.amax() == 0.0 {
        return false;
    }
    let mut mu = 1e-6;
    while mu <= 1e8 {
        let mut damped = normal.clone();
        for i in 0..damped.nrows() {
            damped[(i, i)] += mu * normal[(i, i)].max(1e-12 * largest_diagonal);
        }
        if let Some(cholesky) = damped.cholesky() {
            let mut direction = cholesky.solve(&gradient);
            if direction.iter().all(|v| v.is_finite()) {
                cap_step(&mut direction, step_scale, max_step);
                if evaluate_trial(equations, x, &direction, 1.0, trial) && half_norm_squared(&trial.residual) < merit {
                    return true;
                }
            }
        }
        mu *= 10.0;
    }
    false
}

/// Sets `trial.x = x + alpha·direction` and evaluates G there; false if anything is non-finite.
fn evaluate_trial<E: NonlinearEquations + ?Sized>(
    equations: &mut E,
    x: &[f64],
    direction: &DVector<f64>,
    alpha: f64,
    trial: &mut Trial,
) -> bool {
    for (i, t) in trial.x.iter_mut().enumerate() {
        *t = x[i] + alpha * direction[i];
    }
    if trial.x.iter().any(|t| !t.is_finite()) {
        return false;
    }
    equations.residual(&trial.x, &mut trial.residual);
    trial.residual.iter().all(|r| r.is_finite())
}

/// max |vᵢ|.
fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()))
}

/// ½ Σ vᵢ².
fn half_norm_squared(v: &[f64]) -> f64 {
    0.5 * v.iter().map(|x| x * x).sum::<f64>()
}

#[cfg(test)]
mod unit_tests {
    use super::*;

    /// G(x) = (x² − 2, x y − 1): a root at (√2, 1/√2).
    struct Quadratic;

    impl NonlinearEquations for Quadratic {
        fn dim(&self) -> usize {
            2
        }
        fn residual(&mut self, x: &[f64], out: &mut [f64]) {
            out[0] = x[0] * x[0] - 2.0;
            out[1] = x[0] * x[1] - 1.0;
        }
        fn jacobian(&mut self, x: &[f64], out: &mut [f64]) {
            out.copy_from_slice(&[2.0 * x[0], 0.0, x[1], x[0]]);
        }
    }

    /// G(x) = (x − y, y − x): a line of solutions, singular Jacobian everywhere.
    struct Line;

    impl NonlinearEquations for Line {
        fn dim(&self) -> usize {
            2
        }
        fn residual(&mut self, x: &[f64], out: &mut [f64]) {
            out[0] = x[0] - x[1];
            out[1] = x[1] - x[0];
        }
        fn jacobian(&mut self, _x: &[f64], out: &mut [f64]) {
            out.copy_from_slice(&[1.0, -1.0, -1.0, 1.0]);
        }
    }

    /// G(x) = x² + 1: no real root; Newton stalls at the minimum of |G|.
    struct NoRoot;

    impl NonlinearEquations for NoRoot {
        fn dim(&self) -> usize {
            1
        }
        fn residual(&mut self, x: &[f64], out: &mut [f64]) {
            out[0] = x[0] * x[0] + 1.0;
        }
        fn jacobian(&mut self, x: &[f64], out: &mut [f64]) {
            out[0] = 2.0 * x[0];
        }
    }

    /// G(x) = 1 with a zero Jacobian.
    struct Constant;

    impl NonlinearEquations for Constant {
        fn dim(&self) -> usize {
            1
        }
        fn residual(&mut self, _x: &[f64], out: &mut [f64]) {
            out[0] = 1.0;
        }
        fn jacobian(&mut self, _x: &[f64], out: &mut [f64]) {
            out[0] = 0.0;
        }
    }

    #[test]
    fn converges_quadratically_to_a_regular_root() {
        let solution = solve(&mut Quadratic, &[1.0, 1.0], &NewtonOptions::default()).expect("converges");
        assert!((solution.x[0] - 2.0_f64.sqrt()).abs() < 1e-12);
        assert!((solution.x[1] - 0.5_f64.sqrt()).abs() < 1e-12);
        assert!(solution.iterations < 10);
    }

    #[test]
    fn rank_deficient_jacobian_gives_the_nearest_point_of_the_line() {
        let solution = solve(&mut Line, &[1.0, 0.0], &NewtonOptions::default()).expect("converges");
        assert!((solution.x[0] - 0.5).abs() < 1e-12 && (solution.x[1] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn failures_are_typed() {
        // Newton creeps towards the minimum of |G| at x = 0, where no step can help.
        let stalled = solve(&mut NoRoot, &[0.7], &NewtonOptions::default());
        assert!(matches!(stalled, Err(NewtonError::Stalled { .. } | NewtonError::NoConvergence { .. })), "{stalled:?}");
        let singular = solve(&mut Constant, &[0.0], &NewtonOptions::default());
        assert!(matches!(singular, Err(NewtonError::SingularJacobian { .. })), "{singular:?}");
        let wrong = solve(&mut Constant, &[0.0, 1.0], &NewtonOptions::default());
        assert!(matches!(wrong, Err(NewtonError::DimensionMismatch { expected: 1, found: 2 })));
        let nan = solve(&mut Quadratic, &[f64::NAN, 1.0], &NewtonOptions::default());
        assert!(matches!(nan, Err(NewtonError::NonFinite { iteration: 0 })));
    }
}
