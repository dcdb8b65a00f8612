//! The saddle-point (KKT) system of constrained mechanics,
//!
//! ```text
//! [M Gᵀ] [ a ]   [F]
//! [G 0 ] [−λ ] = [γ]      i.e.  M a = F + Gᵀλ,  G a = γ,
//! ```
//!
//! solved without allocation by the Schur complement: with M = LLᵀ
//! (Cholesky), S = G M⁻¹ Gᵀ, λ = S⁻¹(γ − G M⁻¹F) and a = M⁻¹(F + Gᵀλ).
//! S is positive definite exactly when the rows of G are independent, so a
//! failed factorisation of S names a row that depends on the rows before
//! it. When M itself is not positive definite the whole (n+m)×(n+m) system
//! is solved by LU with partial pivoting instead.
//!
//! The same solve with F = 0 gives the correction Δ of least kinetic norm
//! ΔᵀMΔ with G Δ = r ([`SaddleSolver::min_norm_correction`]), the step of
//! projecting a state onto the constraint manifold.

use super::linalg::{cholesky_factor, cholesky_substitute, solve_in_place};

/// Relative size below which a pivot counts as zero.
const PIVOT_TOLERANCE: f64 = 1e-12;

/// Why a saddle-point system has no unique solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum SaddleError {
    /// Row `row` of G is (to working precision) a combination of the rows
    /// before it.
    #[error("constraint row {row} depends on the rows before it")]
    DependentRow {
        /// The index of the dependent row.
        row: usize,
    },
    /// M is not positive definite and the whole system is singular.
    #[error("the constrained system is singular")]
    Singular,
}

/// Work space for saddle-point solves with `n` coordinates and at most
/// `max_rows` constraint rows; allocated once, reused for every solve.
#[derive(Clone, Debug)]
pub struct SaddleSolver {
    n: usize,
    max_rows: usize,
    /// The Cholesky factor of M (lower triangle), n×n.
    factor: Vec<f64>,
    /// Column k holds M⁻¹ G_kᵀ (stored as row k, n entries each).
    scaled_rows: Vec<f64>,
    /// The Schur complement S = G M⁻¹ Gᵀ, then its factor.
    schur: Vec<f64>,
    /// The Schur right-hand side, then λ.
    schur_rhs: Vec<f64>,
    /// The full KKT matrix for the LU fallback.
    full: Vec<f64>,
    /// Its right-hand side and solution.
    full_rhs: Vec<f64>,
    /// LU work space.
    backup: Vec<f64>,
    /// LU pivots.
    pivots: Vec<usize>,
    /// Zeros (the forcing of a correction).
    zeros: Vec<f64>,
    /// Multipliers of a correction (discarded).
    scratch_lambda: Vec<f64>,
}

impl SaddleSolver {
    /// Work space for `n` coordinates and up to `max_rows` rows.
    pub fn new(n: usize, max_rows: usize) -> SaddleSolver {
        let size = n + max_rows;
        SaddleSolver {
            n,
            max_rows,
            factor: vec![0.0; n * n],
            scaled_rows: vec![0.0; max_rows * n],
            schur: vec![0.0; max_rows * max_rows],
            schur_rhs: vec![0.0; max_rows],
            full: vec![0.0; size * size],
            full_rhs: vec![0.0; size],
            backup: vec![0.0; size * size],
            pivots: vec![0; size],
            zeros: vec![0.0; n],
            scratch_lambda: vec![0.0; max_rows],
        }
    }

    /// Solves M a = F + Gᵀλ, G a = γ for `a` (into `acc`) and λ (into
    /// `lambda`). `mass` is n×n and `rows` m×n, both row-major, with
    /// m = `gamma.len()` ≤ `max_rows`; `lambda` has length m.
    ///
    /// # Panics
    ///
    /// If a slice has the wrong length.
    pub fn solve(
        &mut self,
        mass: &[f64],
        rows: &[f64],
        forcing: &[f64],
        gamma: &[f64],
        acc: &mut [f64],
        lambda: &mut [f64],
    ) -> Result<(), SaddleError> {
        let (n, m) = (self.n, gamma.len());
        assert!(m <= self.max_rows && rows.len() == m * n && lambda.len() == m, "saddle system dimensions");
        assert!(mass.len() == n * n && forcing.len() == n && acc.len() == n, "saddle system dimensions");
        self.factor.copy_from_slice(mass);
        if cholesky_factor(&mut self.factor, n, PIVOT_TOLERANCE).is_err() {
            return self.solve_full(mass, rows, forcing, gamma, acc, lambda);
        }
        acc.copy_from_slice(forcing);
        cholesky_substitute(&self.factor, acc, n);
        for k in 0..m {
            let column = &mut self.scaled_rows[k * n..(k + 1) * n];
            column.copy_from_slice(&rows[k * n..(k + 1) * n]);
            cholesky_substitute(&self.factor, column, n);
        }
        for k in 0..m {
            let row_k = &rows[k * n..(k + 1) * n];
            for l in 0..=k {
                let s = dot(row_k, &self.scaled_rows[l * n..(l + 1) * n]);
                self.schur[k * m + l] = s;
                self.schur[l * m + k] = s;
            }
            self.schur_rhs[k] = gamma[k] - dot(row_k, acc);
        }
        let schur = &mut self.schur[..m * m];
        cholesky_factor(schur, m, PIVOT_TOLERANCE).map_err(|row| SaddleError::DependentRow { row })?;
        let multipliers = &mut self.schur_rhs[..m];
        cholesky_substitute(schur, multipliers, m);
        lambda.copy_from_slice(multipliers);
        for (column, &l) in self.scaled_rows.chunks_exact(n.max(1)).zip(lambda.iter()) {
            for (a, &c) in acc.iter_mut().zip(column) {
                *a += c * l;
            }
        }
        Ok(())
    }

    /// The correction Δ of least kinetic norm ΔᵀMΔ with G Δ = `residual`,
    /// written into `delta` (subtract it from a state to cancel a residual to
    /// first order).
    pub fn min_norm_correction(
        &mut self,
        mass: &[f64],
        rows: &[f64],
        residual: &[f64],
        delta: &mut [f64],
    ) -> Result<(), SaddleError> {
        let m = residual.len();
        let zeros = std::mem::take(&mut self.zeros);
        let mut lambda = std::mem::take(&mut self.scratch_lambda);
        let result = self.solve(mass, rows, &zeros, residual, delta, &mut lambda[..m]);
        self.zeros = zeros;
        self.scratch_lambda = lambda;
        result
    }

    /// The fallback when M is not positive definite: LU of the whole system.
    fn solve_full(
        &mut self,
        mass: &[f64],
        rows: &[f64],
        forcing: &[f64],
        gamma: &[f64],
        acc: &mut [f64],
        lambda: &mut [f64],
    ) -> Result<(), SaddleError> {
        let (n, m) = (self.n, gamma.len());
        let size = n + m;
        let full = &mut self.full[..size * size];
        full.fill(0.0);
        for a in 0..n {
            full[a * size..a * size + n].copy_from_slice(&mass[a * n..(a + 1) * n]);
        }
        for k in 0..m {
            for a in 0..n {
                full[(n + k) * size + a] = rows[k * n + a];
                full[a * size + n + k] = rows[k * n + a];
            }
        }
        let rhs = &mut self.full_rhs[..size];
        rhs[..n].copy_from_slice(forcing);
        rhs[n..].copy_from_slice(gamma);
        solve_in_place(full, rhs, size, &mut self.backup, &mut self.pivots).map_err(|_| SaddleError::Singular)?;
        acc.copy_from_slice(&rhs[..n]);
        for (l, &x) in lambda.iter_mut().zip(&rhs[n..]) {
            *l = -x;
        }
        Ok(())
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// M a = F + Gᵀλ and G a = γ hold for the solution.
    fn check(mass: &[f64], rows: &[f64], forcing: &[f64], gamma: &[f64], acc: &[f64], lambda: &[f64]) {
        let (n, m) = (forcing.len(), gamma.len());
        for a in 0..n {
            let lhs: f64 = (0..n).map(|b| mass[a * n + b] * acc[b]).sum();
            let rhs = forcing[a] + (0..m).map(|k| rows[k * n + a] * lambda[k]).sum::<f64>();
            assert!((lhs - rhs).abs() < 1e-12, "row {a}: {lhs} vs {rhs}");
        }
        for k in 0..m {
            let g: f64 = (0..n).map(|a| rows[k * n + a] * acc[a]).sum();
            assert!((g - gamma[k]).abs() < 1e-12, "constraint {k}: {g} vs {}", gamma[k]);
        }
    }

    #[test]
    fn solves_with_positive_definite_and_indefinite_mass() {
        let rows = [1.0, 2.0, 0.0, 0.0, 1.0, -1.0];
        let forcing = [0.3, -1.0, 2.0];
        let gamma = [0.5, -0.25];
        for mass in [[3.0, 0.5, 0.0, 0.5, 2.0, 0.1, 0.0, 0.1, 1.0], [0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]] {
            let mut solver = SaddleSolver::new(3, 2);
            let (mut acc, mut lambda) = ([0.0; 3], [0.0; 2]);
            solver.solve(&mass, &rows, &forcing, &gamma, &mut acc, &mut lambda).expect("regular");
            check(&mass, &rows, &forcing, &gamma, &acc, &lambda);
        }
    }

    #[test]
    fn a_pendulum_rod_pulls_with_the_centripetal_force() {
        // Unit mass at (x, y) = (0, -1) moving at speed 2 on x² + y² = 1
        // under gravity 9.81: G = (2x, 2y), γ = −2(x'² + y'²); the tension
        // m g + m v²/l = 13.81 acts along −(x, y), so 2λ(x, y) = 13.81 (0, 1).
        let mass = [1.0, 0.0, 0.0, 1.0];
        let rows = [0.0, -2.0];
        let forcing = [0.0, -9.81];
        let gamma = [-2.0 * 4.0];
        let mut solver = SaddleSolver::new(2, 1);
        let (mut acc, mut lambda) = ([0.0; 2], [0.0; 1]);
        solver.solve(&mass, &rows, &forcing, &gamma, &mut acc, &mut lambda).expect("regular");
        assert!((-2.0 * lambda[0] - 13.81).abs() < 1e-12, "{lambda:?}");
        assert!((acc[1] - 4.0).abs() < 1e-12 && acc[0].abs() < 1e-15, "{acc:?}");
    }

    #[test]
    fn dependent_rows_are_named() {
        let mass = [1.0, 0.0, 0.0, 1.0];
        let rows = [1.0, 1.0, 2.0, 2.0];
        let mut solver = SaddleSolver::new(2, 2);
        let (mut acc, mut lambda) = ([0.0; 2], [0.0; 2]);
        let result = solver.solve(&mass, &rows, &[0.0, 0.0], &[1.0, 2.0], &mut acc, &mut lambda);
        assert_eq!(result, Err(SaddleError::DependentRow { row: 1 }));
    }

    #[test]
    fn the_correction_is_the_nearest_point_in_the_kinetic_norm() {
        // With M = diag(1, 4) the correction of G = (1, 1), r = 1 is M⁻¹Gᵀ/S = (0.8, 0.2).
        let mass = [1.0, 0.0, 0.0, 4.0];
        let mut solver = SaddleSolver::new(2, 1);
        let mut delta = [0.0; 2];
        solver.min_norm_correction(&mass, &[1.0, 1.0], &[1.0], &mut delta).expect("regular");
        assert!((delta[0] - 0.8).abs() < 1e-14 && (delta[1] - 0.2).abs() < 1e-14, "{delta:?}");
    }
}
