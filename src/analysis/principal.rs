//! Principal axes of an inertia tensor (SPEC §9): the eigenvalues of a
//! symmetric 3 × 3 tensor, ascending, with their axes, equal moments grouped
//! (an axially symmetric body, a spherical top), and the conditions a
//! physical tensor meets (no negative moment, the triangle inequalities
//! I₁ + I₂ ≥ I₃).

use crate::numeric::eigen::{EigenError, symmetric_eigen3};

/// Moments closer than this, relative to the largest, are one moment.
pub const DEGENERACY_TOLERANCE: f64 = 1e-9;

/// Entries (i, j) and (j, i) closer than this, relative to the largest
/// entry, are equal.
pub const SYMMETRY_TOLERANCE: f64 = 1e-12;

/// The principal moments and axes of a tensor.
#[derive(Clone, Debug, PartialEq)]
pub struct PrincipalAxes {
    /// The principal moments, ascending.
    pub moments: [f64; 3],
    /// The unit axis of each moment (its largest component positive).
    pub axes: [[f64; 3]; 3],
    /// Which moments are equal.
    pub symmetry: Symmetry,
}

/// Which principal moments coincide.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Symmetry {
    /// Three distinct moments.
    Asymmetric,
    /// Two equal moments: the other one's axis (its index in
    /// [`PrincipalAxes::moments`]) is the symmetry axis, and any axis
    /// perpendicular to it is principal.
    Axial {
        /// The index of the distinct moment.
        axis: usize,
    },
    /// All three equal: every axis is principal.
    Spherical,
}

/// Why a tensor cannot be the inertia of a body.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TensorError {
    /// Entry (i, j) differs from entry (j, i) (indices from 1).
    #[error("the tensor is not symmetric: entry ({i}, {j}) is {a}, entry ({j}, {i}) is {b}")]
    NotSymmetric {
        /// The row, from 1.
        i: usize,
        /// The column, from 1.
        j: usize,
        /// Entry (i, j).
        a: f64,
        /// Entry (j, i).
        b: f64,
    },
    /// A principal moment is negative.
    #[error("a principal moment is negative ({moment})")]
    NegativeMoment {
        /// The moment.
        moment: f64,
    },
    /// The largest moment exceeds the sum of the other two.
    #[error("the principal moments {moments:?} violate the triangle inequality I1 + I2 >= I3")]
    Triangle {
        /// The moments, ascending.
        moments: [f64; 3],
    },
    /// The eigenproblem failed (a NaN or infinite entry).
    #[error("{0}")]
    Eigen(#[from] EigenError),
}

/// The principal moments and axes of a symmetric tensor.
///
/// # Errors
///
/// [`TensorError::NotSymmetric`] when the tensor is not symmetric to
/// [`SYMMETRY_TOLERANCE`], [`TensorError::Eigen`] for a non-finite entry.
pub fn principal_axes(tensor: &[[f64; 3]; 3]) -> Result<PrincipalAxes, TensorError> {
    check_symmetric(tensor)?;
    let (moments, mut axes) = symmetric_eigen3(tensor)?;
    let scale = moments.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let close = |a: f64, b: f64| (a - b).abs() <= DEGENERACY_TOLERANCE * scale;
    let symmetry = match (close(moments[0], moments[1]), close(moments[1], moments[2])) {
        (true, true) => Symmetry::Spherical,
        (true, false) => Symmetry::Axial { axis: 2 },
        (false, true) => Symmetry::Axial { axis: 0 },
        (false, false) => Symmetry::Asymmetric,
    };
    match symmetry {
        // Every axis is principal: the body's own axes.
        Symmetry::Spherical => axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        Symmetry::Axial { axis } => {
            let (first, second) = if axis == 0 { (1, 2) } else { (0, 1) };
            let [a, b] = plane_basis(canonical(axes[axis]));
            axes[axis] = canonical(axes[axis]);
            (axes[first], axes[second]) = (a, b);
        }
        Symmetry::Asymmetric => {}
    }
    Ok(PrincipalAxes { moments, axes: axes.map(canonical), symmetry })
}

/// Checks that a tensor is symmetric and its principal moments those of a
/// body: none negative, and each at most the sum of the other two (to
/// [`DEGENERACY_TOLERANCE`] of the largest).
///
/// # Errors
///
/// The first [`TensorError`] found.
pub fn check_physical(tensor: &[[f64; 3]; 3]) -> Result<PrincipalAxes, TensorError> {
    let principal = principal_axes(tensor)?;
    let [a, b, c] = principal.moments;
    let tolerance = DEGENERACY_TOLERANCE * c.abs().max(f64::MIN_POSITIVE);
    if a < -tolerance {
        return Err(TensorError::NegativeMoment { moment: a });
    }
    if a + b < c - tolerance {
        return Err(TensorError::Triangle { moments: principal.moments });
    }
    Ok(principal)
}

/// Refuses a tensor whose entry (i, j) differs from entry (j, i).
fn check_symmetric(t: &[[f64; 3]; 3]) -> Result<(), TensorError> {
    let scale = t.iter().flatten().fold(0.0_f64, |m, x| m.max(x.abs()));
    for i in 0..3 {
        for j in i + 1..3 {
            if (t[i][j] - t[j][i]).abs() > SYMMETRY_TOLERANCE * scale {
                return Err(TensorError::NotSymmetric { i: i + 1, j: j + 1, a: t[i][j], b: t[j][i] });
            }
        }
    }
    Ok(())
}

/// A unit vector with its largest component positive (a sign convention;
/// of components equal to rounding, the first), components at rounding
/// level set to zero.
fn canonical(v: [f64; 3]) -> [f64; 3] {
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let largest = v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let lead = v.iter().copied().find(|x| x.abs() >= largest * (1.0 - 1e-9)).unwrap_or(1.0);
    let s = if lead < 0.0 { -1.0 } else { 1.0 } / norm;
    v.map(|x| if x.abs() <= 1e-15 * norm { 0.0 } else { s * x })
}

/// An orthonormal pair perpendicular to the unit vector `n`, chosen from
/// the coordinate axes so that it does not depend on the eigensolver: the
/// coordinate axis most perpendicular to `n`, projected, then `n` × it.
fn plane_basis(n: [f64; 3]) -> [[f64; 3]; 2] {
    let k = (0..3).min_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs())).unwrap_or(0);
    let mut e = [0.0; 3];
    e[k] = 1.0;
    let along = n[k];
    let a = canonical([e[0] - along * n[0], e[1] - along * n[1], e[2] - along * n[2]]);
    let b = [n[1] * a[2] - n[2] * a[1], n[2] * a[0] - n[0] * a[2], n[0] * a[1] - n[1] * a[0]];
    [a, canonical(b)]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
        a.iter().zip(&b).map(|(x, y)| x * y).sum()
    }

    #[test]
    fn a_cube_about_a_corner_is_axially_symmetric_about_its_diagonal() {
        // M = a = 1: 2/3 on the diagonal, −1/4 off it; principal 1/6, 11/12, 11/12.
        let (d, o) = (2.0 / 3.0, -0.25);
        let p = principal_axes(&[[d, o, o], [o, d, o], [o, o, d]]).expect("symmetric");
        let expected = [1.0 / 6.0, 11.0 / 12.0, 11.0 / 12.0];
        for (m, e) in p.moments.iter().zip(expected) {
            assert!((m - e).abs() < 1e-14, "{m} vs {e}");
        }
        assert_eq!(p.symmetry, Symmetry::Axial { axis: 0 });
        let diagonal = [1.0 / 3.0_f64.sqrt(); 3];
        assert!((dot(p.axes[0], diagonal) - 1.0).abs() < 1e-14);
        // The other two are perpendicular to it and to each other, and unit.
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            assert!(dot(p.axes[i], p.axes[j]).abs() < 1e-14);
        }
        for k in 0..3 {
            assert!((dot(p.axes[k], p.axes[k]) - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn a_sphere_is_a_spherical_top_and_a_box_is_asymmetric() {
        let s = principal_axes(&[[0.4, 0.0, 0.0], [0.0, 0.4, 0.0], [0.0, 0.0, 0.4]]).expect("symmetric");
        assert_eq!(s.symmetry, Symmetry::Spherical);
        let b = principal_axes(&[[3.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]]).expect("symmetric");
        assert_eq!(b.symmetry, Symmetry::Asymmetric);
        assert_eq!(b.moments, [1.0, 2.0, 3.0]);
        assert_eq!(b.axes, [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]);
    }

    #[test]
    fn unphysical_tensors_are_refused() {
        let not_symmetric = [[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(matches!(principal_axes(&not_symmetric), Err(TensorError::NotSymmetric { i: 1, j: 2, .. })));
        let negative = [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(matches!(check_physical(&negative), Err(TensorError::NegativeMoment { .. })));
        let triangle = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.0]];
        assert!(matches!(check_physical(&triangle), Err(TensorError::Triangle { .. })));
        // A rod (0, I, I) is on the boundary and allowed.
        assert!(check_physical(&[[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]).is_ok());
    }
}
