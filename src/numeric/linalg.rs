//! Small dense linear solves without allocation, for the right-hand side of
//! M q'' = F at every step: Cholesky when M is symmetric positive
//! definite, LU with partial pivoting otherwise.

/// Why a solve failed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The matrix is singular (to working precision).
    #[error("the matrix is singular")]
    Singular,
}

/// Solves `a x = b` in place: on return `b` holds `x` and `a` is
/// overwritten by its factors. `a` is `n×n` row-major; `pivots` has length `n`.
/// Tries Cholesky first (M is symmetric positive definite for any physical
/// kinetic energy), then LU with partial pivoting.
pub fn solve_in_place(
    a: &mut [f64],
    b: &mut [f64],
    n: usize,
    backup: &mut [f64],
    pivots: &mut [usize],
) -> Result<(), SolveError> {
    debug_assert!(a.len() >= n * n && b.len() >= n && backup.len() >= n * n && pivots.len() >= n);
    backup[..n * n].copy_from_slice(&a[..n * n]);
    if cholesky_solve(a, b, n) {
        return Ok(());
    }
    a[..n * n].copy_from_slice(&backup[..n * n]);
    lu_solve(a, b, n, pivots)
}

/// Relative pivot floor of the Cholesky attempt in [`solve_in_place`].
const CHOLESKY_TOLERANCE: f64 = 1e-14;

/// Cholesky factorisation and solve; false when `a` is not positive definite.
fn cholesky_solve(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    if cholesky_factor(a, n, CHOLESKY_TOLERANCE).is_err() {
        return false;
    }
    cholesky_substitute(a, b, n);
    true
}

/// In-place Cholesky factorisation of the symmetric n×n `a` (lower
/// triangle used and overwritten). Fails with the column whose squared
/// pivot is not above `tolerance` times the largest diagonal entry.
pub fn cholesky_factor(a: &mut [f64], n: usize, tolerance: f64) -> Result<(), usize> {
    let scale = (0..n).map(|i| a[i * n + i].abs()).fold(0.0, f64::max);
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d.is_nan() || d <= tolerance * scale {
            return Err(j);
        }
        #[allow(clippy::disallowed_methods)]
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    Ok(())
}

/// Solves L Lᵀ x = b in place with the factor from [`cholesky_factor`].
pub fn cholesky_substitute(l: &[f64], b: &mut [f64], n: usize) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

/// The largest `n` of [`ldlt_solve_fixed`]'s specialisations.
pub const MAX_FIXED: usize = 8;

/// Solves `a x = b` for a symmetric positive definite `a` of a size known
/// at compile time, by the square-root-free factorisation `a = L D Lᵀ`
/// (`L` unit lower triangular) on stack arrays, dividing only to form the
/// `N` reciprocals of `D`: at n = 2 or 5 the generic Cholesky's square roots
/// and divisions, one after the other, are most of the solve. `a` is `N×N`
/// row-major (its lower triangle is read) and left unchanged; on success
/// `b` holds the solution. False, with `b` unchanged, when a pivot of `D`
/// is not above the tolerance of [`solve_in_place`] times the largest
/// diagonal entry (the same test as the Cholesky attempt there, whose
/// squared pivots are the entries of `D`).
///
/// The factor is kept as `L D` (column j scaled by `d_j`) in a copy of `a`,
/// so each entry is one multiply-subtract chain with no separate `L` array
/// to clear, and the pivots are tested together once the factorisation is
/// done, not by a branch in the middle of it (a failed test still leaves
/// `b` unchanged): at n = 5 this is 1.5× faster than testing each pivot as
/// it is formed.
#[inline]
pub fn ldlt_solve_fixed<const N: usize>(a: &[f64], b: &mut [f64; N]) -> bool {
    let a = &a[..N * N];
    // `ld[i][k] = l_ik d_k` for k < i; the diagonal is read once, from `a`.
    let mut ld: [[f64; N]; N] = std::array::from_fn(|i| std::array::from_fn(|k| a[i * N + k]));
    let mut inv = [0.0; N];
    let scale = (0..N).map(|i| a[i * N + i].abs()).fold(0.0, f64::max);
    let mut positive = true;
    for j in 0..N {
        let mut pivot = ld[j][j];
        for k in 0..j {
            pivot -= ld[j][k] * (ld[j][k] * inv[k]);
        }
        // False for a NaN pivot too.
        positive &= pivot > CHOLESKY_TOLERANCE * scale;
        inv[j] = 1.0 / pivot;
        for i in j + 1..N {
            let mut s = ld[i][j];
            for k in 0..j {
                s -= ld[i][k] * (ld[j][k] * inv[k]);
            }
            ld[i][j] = s;
        }
    }
    if !positive {
        return false;
    }
    let mut x = *b;
    for i in 0..N {
        for k in 0..i {
            x[i] -= ld[i][k] * inv[k] * x[k];
        }
    }
    for i in (0..N).rev() {
        x[i] *= inv[i];
        for k in i + 1..N {
            x[i] -= ld[k][i] * inv[i] * x[k];
        }
    }
    *b = x;
    true
}

fn lu_solve(a: &mut [f64], b: &mut [f64], n: usize, pivots: &mut [usize]) -> Result<(), SolveError> {
    let scale = a[..n * n].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for k in 0..n {
        let p = (k..n).max_by(|&i, &j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs())).unwrap_or(k);
        if !(a[p * n + k].abs() > 1e-14 * scale) {
            return Err(SolveError::Singular);
        }
        pivots[k] = p;
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
            b.swap(k, p);
        }
        for i in k + 1..n {
            let f = a[i * n + k] / a[k * n + k];
            a[i * n + k] = f;
            for j in k + 1..n {
                a[i * n + j] -= f * a[k * n + j];
            }
            b[i] -= f * b[k];
        }
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for j in i + 1..n {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s / a[i * n + i];
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_spd_and_indefinite_systems() {
        let n = 3;
        let m = [4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0];
        let x = [1.0, -2.0, 0.5];
        for mat in [m, [0.0, 1.0, 2.0, 1.0, 0.0, 3.0, 2.0, 3.0, 1.0]] {
            let mut b: Vec<f64> = (0..n).map(|i| (0..n).map(|j| mat[i * n + j] * x[j]).sum()).collect();
            let mut a = mat;
            let (mut backup, mut piv) = ([0.0; 9], [0; 3]);
            solve_in_place(&mut a, &mut b, n, &mut backup, &mut piv).expect("regular");
            for i in 0..n {
                assert!((b[i] - x[i]).abs() < 1e-12, "{b:?}");
            }
        }
        let mut a = [1.0, 2.0, 2.0, 4.0];
        let mut b = [1.0, 1.0];
        let (mut backup, mut piv) = ([0.0; 4], [0; 2]);
        assert_eq!(solve_in_place(&mut a, &mut b, 2, &mut backup, &mut piv), Err(SolveError::Singular));
    }

    /// A symmetric positive definite n×n matrix from a seed.
    fn spd(n: usize, seed: u64) -> Vec<f64> {
        let mut state = seed;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let g: Vec<f64> = (0..n * n).map(|_| next()).collect();
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] =
                    (0..n).map(|k| g[i * n + k] * g[j * n + k]).sum::<f64>() + if i == j { 0.5 } else { 0.0 };
            }
        }
        a
    }

    fn fixed_agrees_with_generic<const N: usize>() {
        for seed in 0..20 {
            let a = spd(N, seed);
            let b: Vec<f64> = (0..N).map(|i| (i as f64 + 1.0) * 0.3 - seed as f64 * 0.1).collect();
            let (mut generic_a, mut generic_b) = (a.clone(), b.clone());
            let (mut backup, mut pivots) = (vec![0.0; N * N], vec![0; N]);
            solve_in_place(&mut generic_a, &mut generic_b, N, &mut backup, &mut pivots).expect("positive definite");
            let mut fixed: [f64; N] = std::array::from_fn(|i| b[i]);
            assert!(ldlt_solve_fixed::<N>(&a, &mut fixed));
            for i in 0..N {
                assert!((fixed[i] - generic_b[i]).abs() <= 1e-12 * (1.0 + generic_b[i].abs()), "n = {N}, seed {seed}");
                // The residual of the fixed solve itself.
                let row: f64 = (0..N).map(|j| a[i * N + j] * fixed[j]).sum();
                assert!((row - b[i]).abs() <= 1e-12 * (1.0 + b[i].abs()), "n = {N}, seed {seed}, row {i}");
            }
        }
        // Not positive definite: refused, `b` unchanged.
        let mut indefinite = spd(N, 99);
        indefinite[(N - 1) * N + N - 1] = -1.0;
        let mut b = [1.0; N];
        assert!(!ldlt_solve_fixed::<N>(&indefinite, &mut b));
        assert_eq!(b, [1.0; N]);
    }

    #[test]
    fn fixed_size_ldlt_solves_like_the_generic_cholesky() {
        fixed_agrees_with_generic::<1>();
        fixed_agrees_with_generic::<2>();
        fixed_agrees_with_generic::<3>();
        fixed_agrees_with_generic::<5>();
        fixed_agrees_with_generic::<8>();
    }
}
