//! Constraint forces inside applied forces: M q'' = F(q, q', t, λ) + Gᵀλ
//! with G q'' = γ, as for a box pushed along the ground with Coulomb
//! friction −μ|N| sign(x'), N the ground's multiplier.
//!
//! **Method.** For a given λ the saddle-point solve of `numeric::saddle`
//! gives the multipliers Λ(λ) that the forces F(λ) call for, so the motion's
//! multipliers are the fixed points λ = Λ(λ). Λ is affine in F and, for
//! friction, F is affine in λ on either side of each λ_k = 0 (|N| has its
//! kink at N = 0), so Λ is piecewise affine and
//! [`crate::numeric::piecewise::fixed_points`] finds every fixed point
//! exactly: one orthant of the coupled multipliers at a time, its Jacobian
//! ∂Λ/∂λ = −S⁻¹ G M⁻¹ ∂F/∂λ from the compiled ∂F/∂λ and one more saddle
//! solve per coupled multiplier (with γ = 0). This is direct rather than
//! iterative: a fixed-point iteration λ ← Λ(λ) diverges exactly when the
//! friction is strong, and Newton's method cycles between the pieces of a
//! map without a fixed point, where the enumeration says so.
//!
//! **No solution, or several.** With friction above a critical value the
//! map can have no fixed point or two (Painlevé's paradox: a rod sliding on
//! its end). The right-hand side then fails with
//! [`RhsError::undetermined`], and the run stops with
//! `StopReason::Undetermined` naming the time, the state and the number of
//! solutions, instead of choosing one or producing NaN.
//!
//! **Cost.** A plain system (no multiplier in F) never comes here: its
//! right-hand side is one saddle solve, as before. A coupled one costs, per
//! right-hand side, 2^k pieces of (1 + k) saddle solves for k coupled
//! multipliers, plus the polishing of the candidates.

use crate::jit::Kernel;
use crate::numeric::ode::RhsError;
use crate::numeric::piecewise::{self, FixedPoints, PiecewiseMap};
use crate::numeric::saddle::{SaddleError, SaddleSolver};

/// How the forcing of a compiled system depends on the multipliers.
#[derive(Clone, Debug)]
pub struct Coupling {
    /// The constraints whose multipliers F depends on (indices, in order).
    pub multipliers: Vec<usize>,
    /// ∂F_a/∂λ_k for k = `multipliers[j]` at output `a * multipliers.len() + j`, over
    /// the dynamics kernel's `vars = [t, q, q', λ]`.
    pub jacobian: Kernel,
}

/// Why the coupled multipliers could not be found at a state.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum CoupledFailure {
    /// The saddle-point system itself is singular.
    Saddle(SaddleError),
    /// The fixed points are not one: `solutions` of them (0 or ≥ 2).
    Undetermined {
        /// How many fixed points there are.
        solutions: usize,
    },
    /// More coupled multipliers than are enumerated.
    TooMany,
}

/// Λ(λ) for one state: the buffers the saddle solves of one right-hand
/// side work in, borrowed from the constrained right-hand side.
pub(super) struct MultiplierMap<'a> {
    /// The dynamics kernel (M then F) over `vars`.
    pub(super) dynamics: &'a Kernel,
    /// The coupling: which multipliers, and ∂F/∂λ.
    pub(super) coupling: &'a Coupling,
    /// The parameter buffer.
    pub(super) params: &'a [f64],
    /// `[t, q, q', λ]`, the state loaded; λ is written by each evaluation.
    pub(super) vars: &'a mut [f64],
    /// M then F, as the dynamics kernel writes them.
    pub(super) terms: &'a mut [f64],
    /// G (m×n) then γ (m) at the state.
    pub(super) rows: &'a [f64],
    /// ∂F/∂λ_J (n×k).
    pub(super) force_jacobian: &'a mut [f64],
    /// One column of ∂F/∂λ_J (n).
    pub(super) column: &'a mut [f64],
    /// The accelerations of the last evaluation (n).
    pub(super) acc: &'a mut [f64],
    /// Scratch accelerations of the Jacobian solves (n).
    pub(super) scratch_acc: &'a mut [f64],
    /// Scratch multipliers of the Jacobian solves (m).
    pub(super) scratch_lambda: &'a mut [f64],
    /// Zeros: γ of the Jacobian solves (m).
    pub(super) zeros: &'a [f64],
    /// The saddle-point solver.
    pub(super) solver: &'a mut SaddleSolver,
    /// Number of coordinates.
    pub(super) n: usize,
}

impl PiecewiseMap for MultiplierMap<'_> {
    type Error = SaddleError;

    fn eval(&mut self, lambda: &[f64], value: &mut [f64], jacobian: &mut [f64]) -> Result<(), SaddleError> {
        let (n, m, k) = (self.n, lambda.len(), self.coupling.multipliers.len());
        let nn = n * n;
        self.vars[1 + 2 * n..].copy_from_slice(lambda);
        self.dynamics.call(self.vars, self.params, self.terms);
        let (g, gamma) = self.rows.split_at(m * n);
        self.solver.solve(&self.terms[..nn], g, &self.terms[nn..], gamma, self.acc, value)?;
        self.coupling.jacobian.call(self.vars, self.params, self.force_jacobian);
        for j in 0..k {
            for a in 0..n {
                self.column[a] = self.force_jacobian[a * k + j];
            }
            // Λ is affine in F: its derivative along ∂F/∂λ_j is the solve with γ = 0.
            self.solver.solve(&self.terms[..nn], g, self.column, self.zeros, self.scratch_acc, self.scratch_lambda)?;
            for i in 0..m {
                jacobian[i * k + j] = self.scratch_lambda[i];
            }
        }
        Ok(())
    }
}

impl MultiplierMap<'_> {
    /// The multipliers of the motion at the loaded state into `lambda`, and
    /// its accelerations into the map's `acc`.
    pub(super) fn solve(&mut self, lambda: &mut [f64]) -> Result<(), CoupledFailure> {
        let (m, k) = (lambda.len(), self.coupling.multipliers.len());
        if k > piecewise::MAX_COUPLED {
            return Err(CoupledFailure::TooMany);
        }
        // The multipliers without the coupled forces set the scale of each.
        let zeros = vec![0.0; m];
        let mut free = vec![0.0; m];
        let mut jacobian = vec![0.0; m * k];
        self.eval(&zeros, &mut free, &mut jacobian).map_err(CoupledFailure::Saddle)?;
        let scale: Vec<f64> = self
            .coupling
            .multipliers
            .iter()
            .map(|&c| if free[c].is_finite() && free[c] != 0.0 { free[c].abs() } else { 1.0 })
            .collect();
        let coupled = self.coupling.multipliers.clone();
        match piecewise::fixed_points(self, m, &coupled, &scale).map_err(CoupledFailure::Saddle)? {
            FixedPoints::Unique(solution) => {
                // Evaluate once more at the solution, for its accelerations.
                self.eval(&solution, lambda, &mut jacobian).map_err(CoupledFailure::Saddle)?;
                lambda.copy_from_slice(&solution);
                Ok(())
            }
            FixedPoints::None => Err(CoupledFailure::Undetermined { solutions: 0 }),
            FixedPoints::Several(all) => Err(CoupledFailure::Undetermined { solutions: all.len() }),
        }
    }
}

/// The error of a right-hand side whose coupled multipliers `names` are
/// not one at `(t, y)`.
pub(super) fn undetermined_error(names: &[String], t: f64, y: &[f64], solutions: usize) -> RhsError {
    let names: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    let which = names.join(", ");
    let message = if solutions == 0 {
        format!(
            "no constraint force {which} is consistent with the forces that depend on it: \
             the equations of motion have no solution (Painlevé's paradox: the friction \
             coefficient is above its critical value for this configuration)"
        )
    } else {
        format!(
            "the constraint force {which} is not determined: the equations of motion hold for \
             {solutions} different values (Painlevé's paradox: the friction coefficient is above \
             its critical value for this configuration)"
        )
    };
    RhsError::undetermined(message, t, y, solutions)
}
