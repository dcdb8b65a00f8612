//! Every fixed point λ = Λ(λ) of a map that is affine on each orthant of
//! some of its arguments: the constraint forces of a system whose applied
//! forces depend on them (Coulomb friction μ|N| makes the forcing, and so
//! the multipliers of the saddle-point solve, affine in N on either side of
//! N = 0).
//!
//! **Method.** Let J be the arguments Λ depends on (the *coupled* ones).
//! On each of the 2^|J| orthants (sign patterns s of λ_J) the map is affine,
//! Λ(λ) = Λ(λ_s) + D_s (λ_J − λ_s,J), with λ_s a point of the orthant and D_s
//! the Jacobian ∂Λ/∂λ_J there. The fixed point of that piece solves
//! (I − D_s,JJ) λ_J = Λ_J(λ_s) − D_s,JJ λ_s,J; it counts when it lies in the
//! orthant (s_j λ_j ≥ 0, up to rounding). A few Newton steps on the true map
//! polish each candidate (exact maps need none; a map that is only nearly
//! piecewise affine is still solved), and candidates that coincide (a
//! solution on the boundary of two orthants) are counted once.
//!
//! So the answer is exact for a piecewise-affine map with its kinks where a
//! coupled argument changes sign: no fixed point, one, or several — which
//! for friction is Painlevé's paradox (the forces are inconsistent, or not
//! determined, when μ exceeds a critical value). For other maps the pieces
//! are linearizations and the count is that of their fixed points.
//! The cost is 2^|J| evaluations of Λ with its Jacobian, so |J| is limited
//! to [`MAX_COUPLED`].

use super::linalg::solve_in_place;

/// The most coupled arguments enumerated (2^8 = 256 pieces).
pub const MAX_COUPLED: usize = 8;

/// Newton steps that polish a candidate.
const POLISH_STEPS: usize = 8;

/// A map λ ↦ Λ(λ) of `m` arguments, with its Jacobian in the coupled ones.
pub trait PiecewiseMap {
    /// The error of one evaluation (a singular mass matrix, say).
    type Error;

    /// Writes Λ(λ) into `value` (m entries) and ∂Λ_i/∂λ_{J_j} into
    /// `jacobian[i * |J| + j]` (m × |J|, row-major).
    fn eval(&mut self, lambda: &[f64], value: &mut [f64], jacobian: &mut [f64]) -> Result<(), Self::Error>;
}

/// The fixed points of a [`PiecewiseMap`].
#[derive(Clone, Debug, PartialEq)]
pub enum FixedPoints {
    /// Exactly one.
    Unique(Vec<f64>),
    /// None at all.
    None,
    /// Several (all that were found, at least two).
    Several(Vec<Vec<f64>>),
}

/// All fixed points of `map` over `m` arguments, of which `coupled` (J)
/// are those Λ depends on, each with a typical size `scale[j]` (used for
/// tolerances and to place the points λ_s; any positive size works for an
/// exactly piecewise-affine map).
///
/// # Panics
///
/// If `coupled` has more than [`MAX_COUPLED`] entries, an index ≥ m, or
/// `scale` a length other than `coupled.len()`.
pub fn fixed_points<M: PiecewiseMap>(
    map: &mut M,
    m: usize,
    coupled: &[usize],
    scale: &[f64],
) -> Result<FixedPoints, M::Error> {
    let k = coupled.len();
    assert!(k <= MAX_COUPLED && scale.len() == k && coupled.iter().all(|&j| j < m), "piecewise map dimensions");
    let mut work = Work::new(m, k);
    let mut found: Vec<Vec<f64>> = Vec::new();
    for pattern in 0..(1usize << k) {
        let sign = |j: usize| if pattern & (1 << j) != 0 { -1.0 } else { 1.0 };
        let mut lambda = vec![0.0; m];
        for (j, &c) in coupled.iter().enumerate() {
            lambda[c] = sign(j) * scale[j];
        }
        map.eval(&lambda, &mut work.value, &mut work.jacobian)?;
        // The piece's fixed point: (I − D_JJ) λ_J = Λ_J(λ_s) − D_JJ λ_s,J.
        let mut rhs: Vec<f64> = (0..k)
            .map(|i| {
                let row = coupled[i];
                work.value[row] - (0..k).map(|j| work.jacobian[row * k + j] * lambda[coupled[j]]).sum::<f64>()
            })
            .collect();
        if !work.solve_piece(coupled, &mut rhs) {
            continue;
        }
        let inside = (0..k).all(|j| sign(j) * rhs[j] >= -1e-9 * scale[j]);
        if !inside {
            continue;
        }
        for (j, &c) in coupled.iter().enumerate() {
            lambda[c] = rhs[j];
        }
        let Some(point) = polish(map, &mut work, coupled, scale, lambda)? else { continue };
        let same = |other: &Vec<f64>| {
            coupled.iter().enumerate().all(|(j, &c)| (other[c] - point[c]).abs() <= 1e-8 * scale[j].max(point[c].abs()))
        };
        if !found.iter().any(same) {
            found.push(point);
        }
    }
    Ok(match found.len() {
        0 => FixedPoints::None,
        1 => FixedPoints::Unique(found.swap_remove(0)),
        _ => FixedPoints::Several(found),
    })
}

/// Newton steps on λ_J − Λ_J(λ) = 0 from a candidate; the fixed point
/// (all m entries, the uncoupled ones Λ's values there), or `None` when
/// the steps do not converge.
fn polish<M: PiecewiseMap>(
    map: &mut M,
    work: &mut Work,
    coupled: &[usize],
    scale: &[f64],
    mut lambda: Vec<f64>,
) -> Result<Option<Vec<f64>>, M::Error> {
    let k = coupled.len();
    for _ in 0..POLISH_STEPS {
        map.eval(&lambda, &mut work.value, &mut work.jacobian)?;
        let mut residual: Vec<f64> = coupled.iter().map(|&c| lambda[c] - work.value[c]).collect();
        let converged = (0..k).all(|j| residual[j].abs() <= 1e-12 * scale[j].max(lambda[coupled[j]].abs()));
        if converged {
            return Ok(Some(work.value.clone()));
        }
        if !work.solve_piece(coupled, &mut residual) {
            return Ok(None);
        }
        for (j, &c) in coupled.iter().enumerate() {
            lambda[c] -= residual[j];
        }
    }
    Ok(None)
}

/// Buffers of one enumeration.
struct Work {
    value: Vec<f64>,
    jacobian: Vec<f64>,
    matrix: Vec<f64>,
    backup: Vec<f64>,
    pivots: Vec<usize>,
}

impl Work {
    fn new(m: usize, k: usize) -> Work {
        Work {
            value: vec![0.0; m],
            jacobian: vec![0.0; m * k],
            matrix: vec![0.0; k * k],
            backup: vec![0.0; k * k],
            pivots: vec![0; k],
        }
    }

    /// Solves (I − D_JJ) x = `rhs` in place with the Jacobian last
    /// evaluated; false when the piece is singular (its fixed points, if
    /// any, are not isolated, and are not counted).
    fn solve_piece(&mut self, coupled: &[usize], rhs: &mut [f64]) -> bool {
        let k = coupled.len();
        for (i, &row) in coupled.iter().enumerate() {
            for j in 0..k {
                let identity = if i == j { 1.0 } else { 0.0 };
                self.matrix[i * k + j] = identity - self.jacobian[row * k + j];
            }
        }
        solve_in_place(&mut self.matrix, rhs, k, &mut self.backup, &mut self.pivots).is_ok()
            && rhs.iter().all(|x| x.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Λ(λ) = c + a λ + b |λ| in one argument (a rod's normal force under
    /// friction has this form), with a second, uncoupled output 2 λ.
    struct Scalar {
        a: f64,
        b: f64,
        c: f64,
    }

    impl PiecewiseMap for Scalar {
        type Error = ();
        fn eval(&mut self, lambda: &[f64], value: &mut [f64], jacobian: &mut [f64]) -> Result<(), ()> {
            let l = lambda[0];
            let sign = if l > 0.0 {
                1.0
            } else if l < 0.0 {
                -1.0
            } else {
                0.0
            };
            value[0] = self.c + self.a * l + self.b * l.abs();
            value[1] = 2.0 * l;
            jacobian[0] = self.a + self.b * sign;
            jacobian[1] = 2.0;
            Ok(())
        }
    }

    fn points(a: f64, b: f64, c: f64) -> FixedPoints {
        fixed_points(&mut Scalar { a, b, c }, 2, &[0], &[1.0]).expect("evaluates")
    }

    #[test]
    fn one_fixed_point_when_both_slopes_are_below_one() {
        // λ = 3 + 0.2 λ + 0.5|λ| has λ = 3 / 0.3 = 10 only (the piece λ < 0 gives 3/1.3 > 0).
        match points(0.2, 0.5, 3.0) {
            FixedPoints::Unique(l) => {
                assert!((l[0] - 10.0).abs() < 1e-12 && (l[1] - 20.0).abs() < 1e-11, "{l:?}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn painleve_none_or_two() {
        // Slopes 1.5 (λ > 0) and 0.5 (λ < 0), on either side of 1: the piece
        // λ > 0 has λ = −2c and the piece λ < 0 has λ = 2c, so c > 0 leaves
        // no fixed point and c < 0 gives two.
        assert_eq!(points(1.0, 0.5, 1.0), FixedPoints::None);
        match points(1.0, 0.5, -1.0) {
            FixedPoints::Several(ls) => {
                let mut values: Vec<f64> = ls.iter().map(|l| l[0]).collect();
                values.sort_by(f64::total_cmp);
                assert!((values[0] + 2.0).abs() < 1e-12 && (values[1] - 2.0).abs() < 1e-12, "{values:?}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_fixed_point_on_the_kink_is_counted_once() {
        assert_eq!(points(0.5, 0.25, 0.0), FixedPoints::Unique(vec![0.0, 0.0]));
    }
}
