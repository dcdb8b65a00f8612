//! Banded LU factorisation with partial pivoting: the linear systems of
//! collocation, whose matrices have nonzeros only within a few diagonals
//! of the main one, solved in time and memory linear in their size.

use super::linalg::SolveError;

/// An `n × n` matrix with `kl` diagonals below the main one and `ku` above
/// it, and, once factored, its LU factors with partial pivoting.
///
/// Row `r` is stored over the columns `r − kl ..= r + ku + kl`: the pivoting
/// swaps of the factorisation move nonzeros up to `kl` columns further
/// right than the matrix has them (the fill-in of a banded LU), and those
/// columns are kept from the start.
#[derive(Clone, Debug)]
pub struct BandedLu {
    n: usize,
    kl: usize,
    ku: usize,
    /// Width of a stored row: `2 kl + ku + 1`.
    width: usize,
    /// The rows, `width` values each; U after [`BandedLu::factor`].
    a: Vec<f64>,
    /// The multipliers of L, `kl` per column.
    lower: Vec<f64>,
    /// The row swapped with row `j` at step `j`.
    pivots: Vec<usize>,
}

impl BandedLu {
    /// A zero matrix of size `n` with `kl` sub- and `ku` superdiagonals.
    pub fn new(n: usize, kl: usize, ku: usize) -> BandedLu {
        let width = 2 * kl + ku + 1;
        BandedLu { n, kl, ku, width, a: vec![0.0; n * width], lower: vec![0.0; n * kl], pivots: vec![0; n] }
    }

    /// The size.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Sets every entry to zero (keeping the storage).
    pub fn clear(&mut self) {
        self.a.fill(0.0);
    }

    fn index(&self, r: usize, c: usize) -> usize {
        debug_assert!(c + self.kl >= r && c <= r + self.ku + self.kl, "entry ({r}, {c}) outside the band");
        r * self.width + (c + self.kl - r)
    }

    /// Sets entry (r, c), which must lie within the band (`r − kl ≤ c ≤ r + ku`).
    pub fn set(&mut self, r: usize, c: usize, value: f64) {
        let i = self.index(r, c);
        self.a[i] = value;
    }

    /// Entry (r, c) (of the factors, after [`BandedLu::factor`]).
    pub fn get(&self, r: usize, c: usize) -> f64 {
        self.a[self.index(r, c)]
    }

    /// Factors the matrix in place, P A = L U.
    ///
    /// # Errors
    ///
    /// [`SolveError::Singular`] when a pivot column is zero (or not finite).
    pub fn factor(&mut self) -> Result<(), SolveError> {
        let (n, kl) = (self.n, self.kl);
        let reach = self.ku + kl;
        for j in 0..n {
            let last = (j + kl).min(n - 1);
            let mut p = j;
            let mut best = self.get(j, j).abs();
            for r in j + 1..=last {
                let v = self.get(r, j).abs();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            if !(best > 0.0 && best.is_finite()) {
                return Err(SolveError::Singular);
            }
            self.pivots[j] = p;
            let end = (j + reach).min(n - 1);
            if p != j {
                for c in j..=end {
                    let (i, k) = (self.index(j, c), self.index(p, c));
                    self.a.swap(i, k);
                }
            }
            let pivot = self.get(j, j);
            for r in j + 1..=last {
                let l = self.get(r, j) / pivot;
                self.lower[j * kl + (r - j - 1)] = l;
                let i = self.index(r, j);
                self.a[i] = 0.0;
                if l != 0.0 {
                    for c in j + 1..=end {
                        let u = self.get(j, c);
                        let i = self.index(r, c);
                        self.a[i] -= l * u;
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves A x = b with the factors; on return `b` holds x.
    pub fn solve(&self, b: &mut [f64]) {
        let (n, kl) = (self.n, self.kl);
        let reach = self.ku + kl;
        for j in 0..n {
            b.swap(j, self.pivots[j]);
            let last = (j + kl).min(n - 1);
            for r in j + 1..=last {
                b[r] -= self.lower[j * kl + (r - j - 1)] * b[j];
            }
        }
        for j in (0..n).rev() {
            let end = (j + reach).min(n - 1);
            let mut s = b[j];
            for c in j + 1..=end {
                s -= self.get(j, c) * b[c];
            }
            b[j] = s / self.get(j, j);
        }
    }
}

/// LU factorisation with partial pivoting of a small dense `n × n`
/// row-major matrix, in place, for several right-hand sides.
///
/// # Errors
///
/// [`SolveError::Singular`] when a pivot is zero or not finite.
pub fn dense_lu_factor(a: &mut [f64], n: usize, pivots: &mut [usize]) -> Result<(), SolveError> {
    for k in 0..n {
        let mut p = k;
        for i in k + 1..n {
            if a[i * n + k].abs() > a[p * n + k].abs() {
                p = i;
            }
        }
        let best = a[p * n + k].abs();
        if !(best > 0.0 && best.is_finite()) {
            return Err(SolveError::Singular);
        }
        pivots[k] = p;
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
        }
        let pivot = a[k * n + k];
        for i in k + 1..n {
            let f = a[i * n + k] / pivot;
            a[i * n + k] = f;
            if f != 0.0 {
                for j in k + 1..n {
                    a[i * n + j] -= f * a[k * n + j];
                }
            }
        }
    }
    Ok(())
}

/// Solves with the factors of [`dense_lu_factor`]; on return `b` holds x.
pub fn dense_lu_solve(lu: &[f64], n: usize, pivots: &[usize], b: &mut [f64]) {
    // The factors hold L with every later row swap applied: all the swaps
    // first, then the unit lower triangle.
    for k in 0..n {
        b.swap(k, pivots[k]);
    }
    for k in 0..n {
        for i in k + 1..n {
            b[i] -= lu[i * n + k] * b[k];
        }
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for j in i + 1..n {
            s -= lu[i * n + j] * b[j];
        }
        b[i] = s / lu[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random banded matrix with its dense copy.
    fn banded(n: usize, kl: usize, ku: usize, seed: u64) -> (BandedLu, Vec<f64>) {
        let mut state = seed;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut m = BandedLu::new(n, kl, ku);
        let mut dense = vec![0.0; n * n];
        for r in 0..n {
            for c in r.saturating_sub(kl)..=(r + ku).min(n - 1) {
                // Small diagonal entries, so that pivoting is needed.
                let v = if r == c { 0.01 * next() } else { next() };
                m.set(r, c, v);
                dense[r * n + c] = v;
            }
        }
        (m, dense)
    }

    #[test]
    fn banded_solve_matches_the_dense_product() {
        for (n, kl, ku) in [(1, 0, 0), (5, 1, 1), (40, 3, 2), (37, 4, 5)] {
            let (mut m, dense) = banded(n, kl, ku, n as u64 + 7);
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin() + 1.0).collect();
            let mut b: Vec<f64> = (0..n).map(|r| (0..n).map(|c| dense[r * n + c] * x[c]).sum()).collect();
            m.factor().expect("regular");
            m.solve(&mut b);
            for (got, want) in b.iter().zip(&x) {
                assert!((got - want).abs() < 1e-9, "n = {n}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn a_singular_band_is_refused() {
        let mut m = BandedLu::new(3, 1, 1);
        m.set(0, 0, 1.0);
        m.set(2, 2, 1.0);
        assert_eq!(m.factor(), Err(SolveError::Singular));
    }

    #[test]
    fn dense_lu_solves_with_pivoting() {
        let n = 3;
        let a = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let x = [1.0, -1.0, 2.0];
        let mut b: Vec<f64> = (0..n).map(|i| (0..n).map(|j| a[i * n + j] * x[j]).sum()).collect();
        let mut lu = a;
        let mut pivots = [0; 3];
        dense_lu_factor(&mut lu, n, &mut pivots).expect("regular");
        dense_lu_solve(&lu, n, &pivots, &mut b);
        for (got, want) in b.iter().zip(&x) {
            assert!((got - want).abs() < 1e-14);
        }
    }
}
