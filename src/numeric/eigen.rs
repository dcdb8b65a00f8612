//! Eigenvalue problems on dense real matrices, built on nalgebra.
//!
//! Three services, each a plain function over `DMatrix<f64>`:
//! - [`generalized_symmetric_eigen`] solves K a = λ M a for symmetric K and
//!   symmetric positive definite M by Cholesky (M = L Lᵀ), the symmetric
//!   eigenproblem of L⁻¹ K L⁻ᵀ, and back-substitution a = L⁻ᵀ v. Eigenvalues
//!   come out ascending and eigenvectors M-orthonormal (aᵢᵀ M aⱼ = δᵢⱼ);
//!   [`generalized_symmetric_eigenvalues`] gives the eigenvalues alone.
//! - [`eigenvalues`] returns all (complex) eigenvalues of a general real
//!   matrix from its real Schur form, after diagonal balancing.
//! - [`near_null_space`] returns the smallest singular values of A − μI and
//!   their right singular vectors: the eigenvectors of A for an eigenvalue μ
//!   (complex arithmetic), and a numerical test of its geometric multiplicity.
//!
//! No function here panics on finite input; non-finite input is rejected with
//! [`EigenError::NonFinite`], and every iterative decomposition is run with an
//! iteration limit so that it reports [`EigenError::NoConvergence`] instead of
//! looping.

use nalgebra::{Cholesky, Complex, DMatrix, DVector, Dyn, SVD, Schur, SymmetricEigen};

/// Why an eigenvalue computation could not be carried out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EigenError {
    /// The metric matrix M of a generalized problem is not (numerically) positive definite.
    #[error("matrix is not positive definite (smallest Cholesky pivot ratio {pivot_ratio:e})")]
    NotPositiveDefinite {
        /// The ratio of the smallest to the largest squared Cholesky pivot, or 0 when
        /// the factorization broke down altogether.
        pivot_ratio: f64,
    },
    /// The matrices do not have the shapes the problem needs.
    #[error("expected a {expected}×{expected} matrix, found {rows}×{cols}")]
    DimensionMismatch {
        /// The required number of rows and columns.
        expected: usize,
        /// The rows of the offending matrix.
        rows: usize,
        /// The columns of the offending matrix.
        cols: usize,
    },
    /// An input entry is NaN or infinite.
    #[error("matrix has a non-finite entry")]
    NonFinite,
    /// An iterative decomposition did not converge within its iteration limit.
    #[error("{decomposition} did not converge")]
    NoConvergence {
        /// Which decomposition failed ("Schur", "symmetric eigen", "SVD").
        decomposition: &'static str,
    },
}

/// Solution of the generalized symmetric eigenproblem K a = λ M a.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralizedEigen {
    /// The eigenvalues λ, ascending.
    pub eigenvalues: Vec<f64>,
    /// The eigenvectors as columns, column j belonging to `eigenvalues[j]`,
    /// normalized so that Aᵀ M A = I.
    pub eigenvectors: DMatrix<f64>,
}

/// The smallest singular triplets of A − μI, as computed by [`near_null_space`].
#[derive(Debug, Clone, PartialEq)]
pub struct NearNullSpace {
    /// The smallest singular values, ascending.
    pub singular_values: Vec<f64>,
    /// The matching right singular vectors (unit 2-norm), in the same order.
    pub vectors: Vec<DVector<Complex<f64>>>,
}

/// The smallest squared Cholesky pivot of M, relative to the largest diagonal
/// entry, below which M counts as singular rather than positive definite.
pub const PIVOT_RATIO_TOLERANCE: f64 = 1e-14;

/// Solves K a = λ M a for symmetric K and symmetric positive definite M.
///
/// Both inputs are symmetrized ((A + Aᵀ)/2) before use, so a round-off
/// asymmetry is harmless. M is rejected as not positive definite when its
/// Cholesky factorization fails or when a squared pivot falls below
/// [`PIVOT_RATIO_TOLERANCE`] times the largest diagonal entry of M.
pub fn generalized_symmetric_eigen(k: &DMatrix<f64>, m: &DMatrix<f64>) -> Result<GeneralizedEigen, EigenError> {
    let n = m.nrows();
    let Some((l, reduced)) = reduced_problem(k, m)? else {
        return Ok(GeneralizedEigen { eigenvalues: Vec::new(), eigenvectors: DMatrix::zeros(0, 0) });
    };
    let eigen = SymmetricEigen::try_new(reduced, f64::EPSILON, iteration_limit(n))
        .ok_or(EigenError::NoConvergence { decomposition: "symmetric eigen" })?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
    let eigenvalues: Vec<f64> = order.iter().map(|&j| eigen.eigenvalues[j]).collect();
    // The vectors v of the reduced problem map back to a = L⁻ᵀ v, which are M-orthonormal.
    let back = l
        .transpose()
        .solve_upper_triangular(&eigen.eigenvectors)
        .ok_or(EigenError::NotPositiveDefinite { pivot_ratio: 0.0 })?;
    let mut eigenvectors = DMatrix::zeros(n, n);
    for (dest, &src) in order.iter().enumerate() {
        eigenvectors.set_column(dest, &back.column(src));
    }
    Ok(GeneralizedEigen { eigenvalues, eigenvectors })
}

/// The eigenvalues λ of K a = λ M a, ascending, as
/// [`generalized_symmetric_eigen`] computes them, without the eigenvectors
/// (the stability of an equilibrium needs only these; skipping the
/// accumulation of the rotations halves the cost of the decomposition).
///
/// The symmetric tridiagonal QR iteration with Wilkinson shifts converges
/// for every finite symmetric matrix, and both inputs are checked finite,
/// so no iteration limit is needed here.
pub fn generalized_symmetric_eigenvalues(k: &DMatrix<f64>, m: &DMatrix<f64>) -> Result<Vec<f64>, EigenError> {
    let Some((_, reduced)) = reduced_problem(k, m)? else { return Ok(Vec::new()) };
    let mut eigenvalues: Vec<f64> = reduced.symmetric_eigenvalues().iter().copied().collect();
    eigenvalues.sort_by(f64::total_cmp);
    Ok(eigenvalues)
}

/// L and the symmetric L⁻¹ K L⁻ᵀ, with M = L Lᵀ, after the checks of
/// [`generalized_symmetric_eigen`]; `None` for 0 × 0 matrices.
fn reduced_problem(k: &DMatrix<f64>, m: &DMatrix<f64>) -> Result<Option<(DMatrix<f64>, DMatrix<f64>)>, EigenError> {
    let n = m.nrows();
    check_square(m, n)?;
    check_square(k, n)?;
    check_finite(m)?;
    check_finite(k)?;
    if n == 0 {
        return Ok(None);
    }
    let k_sym = symmetrized(k);
    let l = checked_cholesky(m)?.unpack();
    // L⁻¹ K L⁻ᵀ by two forward substitutions, no inverse formed: X = L⁻¹ K,
    // then L⁻¹ Xᵀ, as K is symmetric.
    let singular = EigenError::NotPositiveDefinite { pivot_ratio: 0.0 };
    let x = l.solve_lower_triangular(&k_sym).ok_or(singular.clone())?;
    let reduced = symmetrized(&l.solve_lower_triangular(&x.transpose()).ok_or(singular)?);
    Ok(Some((l, reduced)))
}

/// Cholesky factorization M = L Lᵀ of the symmetrized (M + Mᵀ)/2, rejecting
/// a matrix that is not positive definite or whose squared pivots fall below
/// [`PIVOT_RATIO_TOLERANCE`] times its largest diagonal entry (numerically singular).
pub fn checked_cholesky(m: &DMatrix<f64>) -> Result<Cholesky<f64, Dyn>, EigenError> {
    let n = m.nrows();
    check_square(m, n)?;
    check_finite(m)?;
    let m_sym = symmetrized(m);
    let max_diagonal = m_sym.diagonal().iter().fold(0.0_f64, |acc, &x| acc.max(x.abs()));
    let cholesky = m_sym.cholesky().ok_or(EigenError::NotPositiveDefinite { pivot_ratio: 0.0 })?;
    let min_pivot = cholesky.l_dirty().diagonal().iter().fold(f64::INFINITY, |acc, &x| acc.min(x * x));
    let pivot_ratio = if max_diagonal > 0.0 { min_pivot / max_diagonal } else { 0.0 };
    if pivot_ratio.is_nan() || pivot_ratio < PIVOT_RATIO_TOLERANCE {
        return Err(EigenError::NotPositiveDefinite { pivot_ratio });
    }
    Ok(cholesky)
}

/// Computes all eigenvalues of a general square real matrix.
///
/// The matrix is balanced (diagonal similarity by powers of two, which does
/// not change eigenvalues), reduced to real Schur form by nalgebra's
/// double-shift QR with an iteration limit, and the eigenvalues are read off
/// the 1×1 and 2×2 diagonal blocks. Should the QR iteration fail to converge,
/// it is retried on an orthogonally similar matrix (a fixed Householder
/// reflection), which changes the iteration path but not the spectrum.
///
/// The eigenvalues are returned in Schur order, complex ones as exact
/// conjugate pairs (positive imaginary part first).
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, EigenError> {
    let n = a.nrows();
    check_square(a, n)?;
    check_finite(a)?;
    if n == 0 {
        return Ok(Vec::new());
    }
    let mut balanced = a.clone();
    balance(&mut balanced);
    for attempt in 0..4 {
        let candidate = if attempt == 0 {
            balanced.clone()
        } else {
            let reflector = fixed_reflector(n, attempt);
            &reflector * &balanced * &reflector
        };
        if let Some(schur) = Schur::try_new(candidate, f64::EPSILON, iteration_limit(n)) {
            let values = quasi_triangular_eigenvalues(&schur.unpack().1);
            if values.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
                return Ok(values);
            }
        }
    }
    Err(EigenError::NoConvergence { decomposition: "Schur" })
}

/// Returns the `count` smallest singular values of A − μI with their right
/// singular vectors, computed in complex arithmetic.
///
/// For an eigenvalue μ of A the vectors are its eigenvectors; the number of
/// singular values that are negligible (relative to the size of A) is the
/// geometric multiplicity of μ, which tells a semisimple repeated eigenvalue
/// from a Jordan block.
pub fn near_null_space(a: &DMatrix<f64>, shift: Complex<f64>, count: usize) -> Result<NearNullSpace, EigenError> {
    let n = a.nrows();
    check_square(a, n)?;
    check_finite(a)?;
    if !(shift.re.is_finite() && shift.im.is_finite()) {
        return Err(EigenError::NonFinite);
    }
    if n == 0 || count == 0 {
        return Ok(NearNullSpace { singular_values: Vec::new(), vectors: Vec::new() });
    }
    let mut shifted: DMatrix<Complex<f64>> = a.map(|x| Complex::new(x, 0.0));
    for i in 0..n {
        shifted[(i, i)] -= shift;
    }
    let svd = SVD::try_new(shifted, false, true, f64::EPSILON, iteration_limit(n))
        .ok_or(EigenError::NoConvergence { decomposition: "SVD" })?;
    let v_t = svd.v_t.ok_or(EigenError::NoConvergence { decomposition: "SVD" })?;
    // The singular values are sorted in descending order; the rows of Vᴴ are the conjugated
    // right singular vectors.
    let take = count.min(n);
    let mut singular_values = Vec::with_capacity(take);
    let mut vectors = Vec::with_capacity(take);
    for j in (n - take..n).rev() {
        singular_values.push(svd.singular_values[j]);
        vectors.push(DVector::from_iterator(n, v_t.row(j).iter().map(|z| z.conj())));
    }
    Ok(NearNullSpace { singular_values, vectors })
}

/// Checks that `a` is `n`×`n`.
fn check_square(a: &DMatrix<f64>, n: usize) -> Result<(), EigenError> {
    if a.nrows() != n || a.ncols() != n {
        return Err(EigenError::DimensionMismatch { expected: n, rows: a.nrows(), cols: a.ncols() });
    }
    Ok(())
}

/// Checks that every entry of `a` is finite.
fn check_finite(a: &DMatrix<f64>) -> Result<(), EigenError> {
    if a.iter().all(|x| x.is_finite()) { Ok(()) } else { Err(EigenError::NonFinite) }
}

/// Returns (A + Aᵀ)/2.
fn symmetrized(a: &DMatrix<f64>) -> DMatrix<f64> {
    (a + a.transpose()) * 0.5
}

/// An iteration limit generous for any well-posed problem of size `n`.
fn iteration_limit(n: usize) -> usize {
    100 + 60 * n
}

/// The largest factor (a power of two) by which balancing rescales a row or column.
const MAX_BALANCE_FACTOR: f64 = 1.2676506002282294e30; // 2^100

/// Balances `a` in place by a diagonal similarity D⁻¹ A D with powers of two
/// (Parlett and Reinsch), so that rows and columns have comparable norms.
fn balance(a: &mut DMatrix<f64>) {
    const RADIX: f64 = 2.0;
    let n = a.nrows();
    for _sweep in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let mut column_norm = 0.0;
            let mut row_norm = 0.0;
            for j in 0..n {
                if j != i {
                    column_norm += a[(j, i)].abs();
                    row_norm += a[(i, j)].abs();
                }
            }
            if column_norm == 0.0 || row_norm == 0.0 {
                continue;
            }
            let total = column_norm + row_norm;
            let mut factor = 1.0;
            let mut c = column_norm;
            // The factor is bounded so that extreme ratios cannot overflow it.
            while c < row_norm / RADIX && factor < MAX_BALANCE_FACTOR {
                factor *= RADIX;
                c *= RADIX * RADIX;
            }
            while c > row_norm * RADIX && factor > 1.0 / MAX_BALANCE_FACTOR {
                factor /= RADIX;
                c /= RADIX * RADIX;
            }
            if (c + row_norm) / factor < 0.95 * total {
                converged = false;
                for j in 0..n {
                    a[(i, j)] /= factor;
                    a[(j, i)] *= factor;
                }
            }
        }
        if converged {
            break;
        }
    }
}

/// A fixed Householder reflection I − 2 v vᵀ / (vᵀ v), different for each `attempt`.
fn fixed_reflector(n: usize, attempt: usize) -> DMatrix<f64> {
    // A deterministic, irregular vector: fractional parts of multiples of the golden ratio.
    let golden = 0.618_033_988_749_894_9;
    let v = DVector::from_iterator(
        n,
        (0..n).map(|i| {
            let x = ((i + 1 + 7 * attempt) as f64 * golden).fract();
            x - 0.3
        }),
    );
    let norm_sq = v.norm_squared();
    if norm_sq == 0.0 {
        return DMatrix::identity(n, n);
    }
    DMatrix::identity(n, n) - (&v * v.transpose()) * (2.0 / norm_sq)
}

/// Reads the eigenvalues off a real quasi-upper-triangular Schur factor T.
fn quasi_triangular_eigenvalues(t: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let n = t.nrows();
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1, i)] != 0.0 {
            let (first, second) = block_eigenvalues(t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]);
            out.push(first);
            out.push(second);
            i += 2;
        } else {
            out.push(Complex::new(t[(i, i)], 0.0));
            i += 1;
        }
    }
    out
}

/// Eigenvalues of the 2×2 block [[a, b], [c, d]]: a real pair or a conjugate pair.
fn block_eigenvalues(a: f64, b: f64, c: f64, d: f64) -> (Complex<f64>, Complex<f64>) {
    let half_trace = 0.5 * (a + d);
    let half_difference = 0.5 * (a - d);
    let discriminant = half_difference * half_difference + b * c;
    if discriminant >= 0.0 {
        // Real pair; the larger-magnitude root first, the other from the determinant when
        // that avoids cancellation.
        let root = discriminant.sqrt();
        let big = if half_trace >= 0.0 { half_trace + root } else { half_trace - root };
        let determinant = a * d - b * c;
        let small = if big != 0.0 { determinant / big } else { half_trace - root };
        (Complex::new(big, 0.0), Complex::new(small, 0.0))
    } else {
        let imaginary = (-discriminant).sqrt();
        (Complex::new(half_trace, imaginary), Complex::new(half_trace, -imaginary))
    }
}

/// The eigenvalues of a symmetric 3 × 3 matrix, ascending, with unit
/// eigenvectors (`vectors[k]` belongs to `values[k]`), by nalgebra's
/// symmetric QR iteration on the symmetric part of `a`.
///
/// # Errors
///
/// [`EigenError::NonFinite`] for an entry that is NaN or infinite, and
/// [`EigenError::NoConvergence`] if the iteration does not converge.
pub fn symmetric_eigen3(a: &[[f64; 3]; 3]) -> Result<([f64; 3], [[f64; 3]; 3]), EigenError> {
    if a.iter().flatten().any(|x| !x.is_finite()) {
        return Err(EigenError::NonFinite);
    }
    let m = nalgebra::Matrix3::from_fn(|i, j| 0.5 * (a[i][j] + a[j][i]));
    let eigen = SymmetricEigen::try_new(m, f64::EPSILON, 1000)
        .ok_or(EigenError::NoConvergence { decomposition: "symmetric eigen" })?;
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eigen.eigenvalues[i].total_cmp(&eigen.eigenvalues[j]));
    let values = order.map(|k| eigen.eigenvalues[k]);
    let vectors = order.map(|k| {
        let v = eigen.eigenvectors.column(k);
        [v[0], v[1], v[2]]
    });
    Ok((values, vectors))
}

#[cfg(test)]
mod unit_tests {
    use super::*;

    #[test]
    fn double_pendulum_generalized_problem() {
        let g = 9.81;
        let m = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 1.0]);
        let k = DMatrix::from_row_slice(2, 2, &[2.0 * g, 0.0, 0.0, g]);
        let eigen = generalized_symmetric_eigen(&k, &m).expect("positive definite");
        let sqrt2 = 2.0_f64.sqrt();
        assert!((eigen.eigenvalues[0] - g * (2.0 - sqrt2)).abs() < 1e-12);
        assert!((eigen.eigenvalues[1] - g * (2.0 + sqrt2)).abs() < 1e-12);
        let gram = eigen.eigenvectors.transpose() * &m * &eigen.eigenvectors;
        assert!((gram - DMatrix::identity(2, 2)).amax() < 1e-13);
    }

    #[test]
    fn singular_metric_is_rejected() {
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        let k = DMatrix::identity(2, 2);
        assert!(matches!(generalized_symmetric_eigen(&k, &m), Err(EigenError::NotPositiveDefinite { .. })));
        let indefinite = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        assert!(matches!(generalized_symmetric_eigen(&k, &indefinite), Err(EigenError::NotPositiveDefinite { .. })));
    }

    #[test]
    fn general_eigenvalues_of_a_rotation_generator_and_a_companion_matrix() {
        // [[0, 1], [-4, 0]] has eigenvalues ±2i.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, 0.0]);
        let values = eigenvalues(&a).expect("converges");
        assert!(values.iter().any(|z| (z - Complex::new(0.0, 2.0)).norm() < 1e-12));
        assert!(values.iter().any(|z| (z - Complex::new(0.0, -2.0)).norm() < 1e-12));
        // Companion matrix of (x − 1)(x − 2)(x − 3) = x³ − 6x² + 11x − 6.
        let c = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 6.0, -11.0, 6.0]);
        let mut roots: Vec<f64> = eigenvalues(&c).expect("converges").iter().map(|z| z.re).collect();
        roots.sort_by(f64::total_cmp);
        for (root, expected) in roots.iter().zip([1.0, 2.0, 3.0]) {
            assert!((root - expected).abs() < 1e-10, "{roots:?}");
        }
    }

    #[test]
    fn null_space_distinguishes_semisimple_from_jordan() {
        let identity = DMatrix::<f64>::identity(2, 2);
        let semisimple = near_null_space(&identity, Complex::new(1.0, 0.0), 2).expect("svd");
        assert!(semisimple.singular_values.iter().all(|&s| s < 1e-14));
        let jordan = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]);
        let defective = near_null_space(&jordan, Complex::new(1.0, 0.0), 2).expect("svd");
        assert!(defective.singular_values[0] < 1e-14 && defective.singular_values[1] > 0.5);
    }

    #[test]
    fn eigenvalues_alone_are_those_of_the_full_decomposition() {
        for (n, seed) in [(1, 1), (3, 2), (10, 3)] {
            let (k, m) = (spd(n, seed), spd(n, seed + 100));
            let full = generalized_symmetric_eigen(&k, &m).expect("positive definite");
            let alone = generalized_symmetric_eigenvalues(&k, &m).expect("positive definite");
            assert_eq!(alone.len(), n);
            for (a, b) in alone.iter().zip(&full.eigenvalues) {
                assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "n = {n}: {alone:?} vs {:?}", full.eigenvalues);
            }
        }
        let singular = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        let k = DMatrix::identity(2, 2);
        assert!(matches!(
            generalized_symmetric_eigenvalues(&k, &singular),
            Err(EigenError::NotPositiveDefinite { .. })
        ));
    }

    /// A deterministic pseudo-random symmetric positive definite n×n matrix.
    fn spd(n: usize, seed: u64) -> DMatrix<f64> {
        let mut state = seed;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let b = DMatrix::from_fn(n, n, |_, _| next());
        &b * b.transpose() + DMatrix::identity(n, n) * 0.1
    }

    #[test]
    fn first_order_spectrum_of_conservative_systems_matches_the_symmetric_route() {
        // A = [[0, I], [−M⁻¹K, 0]] has eigenvalues ±i√λ for the λ of K a = λ M a; these
        // purely imaginary, Hamiltonian spectra are a hard case for unshifted QR.
        for n in 1..=12 {
            let (m, k) = (spd(n, 2 * n as u64), spd(n, 2 * n as u64 + 1));
            let generalized = generalized_symmetric_eigen(&k, &m).expect("positive definite");
            let m_inv_k = m.clone().cholesky().expect("spd").solve(&k);
            let mut a = DMatrix::zeros(2 * n, 2 * n);
            a.view_mut((0, n), (n, n)).fill_with_identity();
            a.view_mut((n, 0), (n, n)).copy_from(&(-m_inv_k));
            let values = eigenvalues(&a).expect("converges");
            let mut omegas: Vec<f64> = values.iter().filter(|z| z.im > 0.0).map(|z| z.im).collect();
            omegas.sort_by(f64::total_cmp);
            assert_eq!(omegas.len(), n, "n = {n}: {values:?}");
            let scale = generalized.eigenvalues[n - 1].sqrt();
            for (omega, lambda) in omegas.iter().zip(&generalized.eigenvalues) {
                assert!((omega - lambda.sqrt()).abs() < 1e-9 * scale, "n = {n}");
            }
            assert!(values.iter().all(|z| z.re.abs() < 1e-9 * scale), "n = {n}");
        }
    }

    #[test]
    fn non_finite_input_is_an_error() {
        let a = DMatrix::from_row_slice(2, 2, &[f64::NAN, 0.0, 0.0, 1.0]);
        assert_eq!(eigenvalues(&a), Err(EigenError::NonFinite));
    }
}
