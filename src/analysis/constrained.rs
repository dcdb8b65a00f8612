//! Equilibria and small oscillations on a constraint manifold, by
//! projection onto its tangent space, over plain matrices.
//!
//! A constrained system M q'' = F + Gᵀλ, G q'' = γ is at rest at q when
//! F(q, 0) + Gᵀλ = 0 for some λ, i.e. when the projected force Zᵀ F(q, 0)
//! vanishes, Z being an orthonormal basis of the null space of G (the
//! directions the constraints allow). Near such a point the allowed motions
//! are q = q* + Z a + O(a²), and
//!
//! ```text
//! Zᵀ M Z a'' = −Zᵀ (K − Σ_k λ_k H_k) Z a,      K = −∂F/∂q,  H_k = ∂²g_k/∂q²
//! ```
//!
//! The curvature of a holonomic constraint enters through the multiplier
//! (the pendulum's restoring force in Cartesian coordinates comes entirely
//! from λ H). Velocity constraints contribute rows to G with H_k = 0; for an
//! integrable one that is exact, and for a non-holonomic one it gives the
//! linearized motion in the allowed directions.
//!
//! [`reduce_to_manifold`] builds the reduced problem at a point and
//! [`constrained_modes`] solves it. Wiring them to models (the equilibrium
//! search over the manifold, `equilibria` and `modes` for constrained
//! models) is left to the session layer.

use nalgebra::{DMatrix, DVector};

use crate::numeric::eigen::{EigenError, generalized_symmetric_eigen};

/// Why the tangent-space reduction fails at a point.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ManifoldError {
    /// The inputs do not have the shapes `n` and `m` imply.
    #[error("expected {expected} entries for {what}, found {found}")]
    Dimensions {
        /// Which input.
        what: &'static str,
        /// Entries expected.
        expected: usize,
        /// Entries given.
        found: usize,
    },
    /// A value is NaN or infinite.
    #[error("the {what} is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// The rows of G are dependent at the point (the constraints are singular there).
    #[error("the constraint rows are dependent here (rank {rank} of {rows})")]
    DependentRows {
        /// The numerical rank of G.
        rank: usize,
        /// The number of rows.
        rows: usize,
    },
    /// The reduced mass matrix is singular: the coordinates are degenerate
    /// at this point (Euler angles at θ = 0, polar coordinates at r = 0).
    #[error("the mass matrix is singular on the constraint manifold here (the coordinates are degenerate)")]
    SingularCoordinates,
    /// An eigenvalue computation failed for another reason.
    #[error("eigenvalue computation failed: {0}")]
    Eigen(EigenError),
}

/// The data of a constrained system at one configuration (q' = 0), all
/// row-major.
#[derive(Clone, Copy, Debug)]
pub struct ManifoldPoint<'a> {
    /// The number of coordinates n.
    pub n: usize,
    /// M(q), n×n.
    pub mass: &'a [f64],
    /// F(q, 0), n entries.
    pub forcing: &'a [f64],
    /// K = −∂F/∂q at (q, 0), n×n.
    pub stiffness: &'a [f64],
    /// G(q), m×n.
    pub rows: &'a [f64],
    /// ∂²g_k/∂q², m blocks of n×n (zero blocks for velocity constraints).
    pub row_hessians: &'a [f64],
}

/// The reduced problem on the tangent space at one configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct ReducedSystem {
    /// Z: n×(n − m), orthonormal columns spanning the null space of G.
    pub basis: DMatrix<f64>,
    /// λ with F + Gᵀλ as small as possible (least squares); at an
    /// equilibrium, the constraint forces that hold the system at rest.
    pub multipliers: Vec<f64>,
    /// Zᵀ F(q, 0): zero exactly at an equilibrium on the manifold.
    pub projected_force: Vec<f64>,
    /// Zᵀ M Z.
    pub mass: DMatrix<f64>,
    /// Zᵀ (K − Σ λ_k H_k) Z, symmetrized.
    pub stiffness: DMatrix<f64>,
}

impl ReducedSystem {
    /// max |Zᵀ F|: how far the point is from an equilibrium on the manifold.
    pub fn equilibrium_residual(&self) -> f64 {
        self.projected_force.iter().fold(0.0, |a, x| a.max(x.abs()))
    }
}

/// Normal modes on the manifold: Zᵀ K Z a = ω² Zᵀ M Z a.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstrainedModes {
    /// The eigenvalues ω² ascending (negative: an unstable direction).
    pub omega_squared: Vec<f64>,
    /// The shapes in the full coordinates (Z a), one per eigenvalue, each
    /// normalized to a largest absolute entry of 1.
    pub shapes: Vec<Vec<f64>>,
}

/// Builds the reduced problem at a configuration.
pub fn reduce_to_manifold(point: &ManifoldPoint<'_>) -> Result<ReducedSystem, ManifoldError> {
    let n = point.n;
    let m = point.rows.len().checked_div(n).unwrap_or(0);
    check(point.mass, n * n, "mass matrix")?;
    check(point.forcing, n, "forcing")?;
    check(point.stiffness, n * n, "stiffness")?;
    check(point.rows, m * n, "constraint rows")?;
    check(point.row_hessians, m * n * n, "constraint Hessians")?;
    let g = DMatrix::from_row_slice(m, n, point.rows);
    let basis = null_space(&g)?;
    let mass = DMatrix::from_row_slice(n, n, point.mass);
    let forcing = DVector::from_column_slice(point.forcing);
    // λ minimising |F + Gᵀλ|: (G Gᵀ) λ = −G F.
    let multipliers = if m == 0 {
        DVector::zeros(0)
    } else {
        let ggt = &g * g.transpose();
        ggt.lu().solve(&(-(&g * &forcing))).ok_or(ManifoldError::DependentRows { rank: m - 1, rows: m })?
    };
    let mut stiffness = DMatrix::from_row_slice(n, n, point.stiffness);
    for k in 0..m {
        let h = DMatrix::from_row_slice(n, n, &point.row_hessians[k * n * n..(k + 1) * n * n]);
        stiffness -= h * multipliers[k];
    }
    let reduced_mass = basis.transpose() * &mass * &basis;
    let reduced_stiffness = basis.transpose() * &stiffness * &basis;
    let symmetric = |a: DMatrix<f64>| (&a + a.transpose()) * 0.5;
    Ok(ReducedSystem {
        projected_force: (basis.transpose() * &forcing).iter().copied().collect(),
        multipliers: multipliers.iter().copied().collect(),
        mass: symmetric(reduced_mass),
        stiffness: symmetric(reduced_stiffness),
        basis,
    })
}

/// The normal modes of a reduced system (meaningful at an equilibrium).
pub fn constrained_modes(reduced: &ReducedSystem) -> Result<ConstrainedModes, ManifoldError> {
    let eigen = generalized_symmetric_eigen(&reduced.stiffness, &reduced.mass).map_err(|e| match e {
        EigenError::NotPositiveDefinite { .. } => ManifoldError::SingularCoordinates,
        other => ManifoldError::Eigen(other),
    })?;
    let shapes = (0..eigen.eigenvalues.len())
        .map(|j| {
            let shape = &reduced.basis * eigen.eigenvectors.column(j);
            let largest = shape.iter().fold(0.0f64, |a, x| if x.abs() > a.abs() { *x } else { a });
            shape.iter().map(|x| if largest != 0.0 { x / largest } else { *x }).collect()
        })
        .collect();
    Ok(ConstrainedModes { omega_squared: eigen.eigenvalues, shapes })
}

fn check(values: &[f64], expected: usize, what: &'static str) -> Result<(), ManifoldError> {
    if values.len() != expected {
        return Err(ManifoldError::Dimensions { what, expected, found: values.len() });
    }
    if values.iter().any(|x| !x.is_finite()) {
        return Err(ManifoldError::NonFinite { what });
    }
    Ok(())
}

/// An orthonormal basis of the null space of the m×n matrix `g` (m < n), from
/// the SVD of `g` padded with zero rows to n×n; fails when `g` has rank below m.
fn null_space(g: &DMatrix<f64>) -> Result<DMatrix<f64>, ManifoldError> {
    let (m, n) = g.shape();
    if m == 0 {
        return Ok(DMatrix::identity(n, n));
    }
    let mut padded = DMatrix::zeros(n.max(m), n);
    padded.view_mut((0, 0), (m, n)).copy_from(g);
    let svd = padded.svd(false, true);
    let v_t = svd.v_t.ok_or(ManifoldError::Eigen(EigenError::NoConvergence { decomposition: "SVD" }))?;
    let largest = svd.singular_values.iter().fold(0.0f64, |a, &x| a.max(x));
    let tolerance = 1e-10 * largest.max(f64::MIN_POSITIVE);
    let independent: Vec<usize> = (0..n).filter(|&i| svd.singular_values[i] > tolerance).collect();
    if independent.len() < m {
        return Err(ManifoldError::DependentRows { rank: independent.len(), rows: m });
    }
    let free: Vec<usize> = (0..n).filter(|&i| svd.singular_values[i] <= tolerance).collect();
    let mut basis = DMatrix::zeros(n, free.len());
    for (j, &i) in free.iter().enumerate() {
        basis.set_column(j, &v_t.row(i).transpose());
    }
    Ok(basis)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Mass matrix, forcing, stiffness, rows and row Hessians at one point.
    type PointData = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

    /// The Cartesian pendulum x² + y² = l² (mass m, gravity g) at (x, y).
    fn pendulum(x: f64, y: f64) -> PointData {
        let (m, g) = (1.5, 9.81);
        let mass = vec![m, 0.0, 0.0, m];
        let forcing = vec![0.0, -m * g];
        let stiffness = vec![0.0; 4];
        let rows = vec![2.0 * x, 2.0 * y];
        let hessians = vec![2.0, 0.0, 0.0, 2.0];
        (mass, forcing, stiffness, rows, hessians)
    }

    fn reduced(x: f64, y: f64) -> ReducedSystem {
        let (mass, forcing, stiffness, rows, hessians) = pendulum(x, y);
        let point = ManifoldPoint {
            n: 2,
            mass: &mass,
            forcing: &forcing,
            stiffness: &stiffness,
            rows: &rows,
            row_hessians: &hessians,
        };
        reduce_to_manifold(&point).expect("regular")
    }

    #[test]
    fn a_cartesian_pendulum_rests_at_the_bottom_and_swings_with_g_over_l() {
        let (l, g) = (0.8, 9.81);
        let bottom = reduced(0.0, -l);
        assert!(bottom.equilibrium_residual() < 1e-14);
        // The rod holds the weight: 2λ(x, y) = −(0, −m g) at (0, −l), so λ = −m g/(2l).
        assert!((bottom.multipliers[0] + 1.5 * g / (2.0 * l)).abs() < 1e-12, "{:?}", bottom.multipliers);
        let modes = constrained_modes(&bottom).expect("modes");
        assert_eq!(modes.omega_squared.len(), 1);
        assert!((modes.omega_squared[0] - g / l).abs() < 1e-12, "{:?}", modes.omega_squared);
        assert!((modes.shapes[0][0].abs() - 1.0).abs() < 1e-12 && modes.shapes[0][1].abs() < 1e-12);
        // At the top the same frequency is imaginary: unstable.
        let top = constrained_modes(&reduced(0.0, l)).expect("modes");
        assert!((top.omega_squared[0] + g / l).abs() < 1e-12, "{:?}", top.omega_squared);
        // Off the vertical the projected weight is not zero: not an equilibrium.
        let side = reduced(l * 0.3f64.sin(), -l * 0.3f64.cos());
        assert!((side.equilibrium_residual() - 1.5 * g * 0.3f64.sin()).abs() < 1e-12);
    }

    #[test]
    fn dependent_rows_and_degenerate_coordinates_are_errors() {
        let (mass, forcing, stiffness, _, hessians) = pendulum(0.0, -1.0);
        let rows = [0.0, 0.0];
        let point = ManifoldPoint {
            n: 2,
            mass: &mass,
            forcing: &forcing,
            stiffness: &stiffness,
            rows: &rows,
            row_hessians: &hessians,
        };
        assert_eq!(reduce_to_manifold(&point), Err(ManifoldError::DependentRows { rank: 0, rows: 1 }));
        // A mass matrix that vanishes along the allowed direction (x) is degenerate.
        let degenerate = [0.0, 0.0, 0.0, 1.0];
        let rows = [0.0, -2.0];
        let point = ManifoldPoint { mass: &degenerate, rows: &rows, ..point };
        let reduced = reduce_to_manifold(&point).expect("reduces");
        assert_eq!(constrained_modes(&reduced), Err(ManifoldError::SingularCoordinates));
    }

    #[test]
    fn without_constraints_the_reduction_is_the_identity() {
        let mass = [2.0, 0.0, 0.0, 1.0];
        let forcing = [0.0, 0.0];
        let stiffness = [8.0, 0.0, 0.0, 4.0];
        let point =
            ManifoldPoint { n: 2, mass: &mass, forcing: &forcing, stiffness: &stiffness, rows: &[], row_hessians: &[] };
        let modes = constrained_modes(&reduce_to_manifold(&point).expect("reduces")).expect("modes");
        assert!((modes.omega_squared[0] - 4.0).abs() < 1e-12 && (modes.omega_squared[1] - 4.0).abs() < 1e-12);
    }
}
