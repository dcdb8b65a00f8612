//! Normal modes about an equilibrium.
//!
//! # Natural systems (no velocity terms, K symmetric)
//! The generalized symmetric problem K a = ω² M a is solved (Cholesky of M).
//! Each eigenvalue λ = ω² gives:
//! - λ > ε: an oscillation [`Mode`] with ω = √λ;
//! - |λ| ≤ ε: a [`ModeKind::ZeroFrequency`] mode (free translation or a flat
//!   potential), ω = 0 and no period;
//! - λ < −ε: an unstable direction, reported as a [`RealMode`] with exponent
//!   √(−λ) (motion ∝ e^{√(−λ) t}), never as a frequency;
//!
//! where ε = [`NATURAL_ZERO`](super::stability::NATURAL_ZERO) · max |λ|.
//! Frequencies whose relative gap is below [`DEGENERACY_TOLERANCE`] form a
//! degenerate family: every member carries the same `family` index, and the
//! family's basis is made canonical and M-orthonormal by M-Gram–Schmidt of the
//! projections of the coordinate unit vectors e₁, e₂, … onto the family's
//! eigenspace (so an isotropic oscillator gets the shapes e₁ and e₂).
//! Distinct frequencies, however close, come straight from the symmetric
//! eigensolver and keep their own shapes.
//!
//! # Other systems (gyroscopic, damped, circulatory)
//! The eigenvalues λ of the first-order matrix A are grouped as in
//! [`stability`](super::stability); each group with Im λ > τ gives oscillation
//! modes with ω = Im λ and damping rate −Re λ, groups at zero give
//! zero-frequency modes, and real groups give [`RealMode`]s. Eigenvectors are
//! the right singular vectors of A − λI with negligible singular values; a
//! group with several is a degenerate family, made canonical by reduced row
//! echelon form of the position parts.
//!
//! # Shapes
//! A mode's motion is q(t) = q* + Re[(shape + i·quadrature) e^{(−γ + iω) t}].
//! The complex position vector is scaled so that its first largest-magnitude
//! component is exactly 1; `shape` is its real part (max-abs normalized, the
//! largest component positive) and `quadrature` its imaginary part (zero for
//! natural systems; (1, ∓i) for a circular mode in a magnetic field).
//! `mass_normalized` is `shape` scaled to unit modal mass shapeᵀ M shape = 1.

use std::f64::consts::PI;

use nalgebra::{Complex, DMatrix, DVector};

use super::AnalysisError;
use super::stability::{
    FirstOrderSpectrum, LinearMethod, Linearization, SEMISIMPLE_TOLERANCE, cluster_mean, linearize,
    natural_zero_threshold,
};
use super::system::MechanicalSystem;
use crate::numeric::eigen;

/// The normal modes about an equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct NormalModes {
    /// The equilibrium q*.
    pub equilibrium: Vec<f64>,
    /// Which eigenproblem was solved.
    pub method: LinearMethod,
    /// Oscillation and zero-frequency modes, by ascending ω (then damping rate).
    pub modes: Vec<Mode>,
    /// Non-oscillating motions e^{exponent·t}, most unstable first.
    pub real_modes: Vec<RealMode>,
}

/// Whether a mode oscillates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ModeKind {
    /// An oscillation with ω > 0.
    Oscillation,
    /// A zero-frequency mode (free translation, flat potential): ω = 0, no period.
    ZeroFrequency,
}

/// One normal mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// The angular frequency ω (rad/s); 0 for a zero-frequency mode.
    pub omega: f64,
    /// ω / 2π (Hz).
    pub frequency: f64,
    /// 2π / ω (s); `None` for a zero-frequency mode.
    pub period: Option<f64>,
    /// The decay rate γ = −Re λ (1/s); 0 for natural systems, negative when the mode grows.
    pub damping_rate: f64,
    /// Oscillation or zero frequency.
    pub kind: ModeKind,
    /// The index of the degenerate family this mode belongs to, if its frequency is repeated.
    pub family: Option<usize>,
    /// The in-phase part of the mode shape, max-abs normalized with the largest component +1.
    pub shape: Vec<f64>,
    /// The quadrature part of the mode shape (all zero for natural systems).
    pub quadrature: Vec<f64>,
    /// `shape` scaled so that shapeᵀ M shape = 1.
    pub mass_normalized: Vec<f64>,
}

/// A non-oscillating motion δq ∝ shape · e^{exponent·t}: exponent > 0 is an
/// unstable direction, exponent < 0 an overdamped one.
#[derive(Debug, Clone, PartialEq)]
pub struct RealMode {
    /// The real eigenvalue (1/s).
    pub exponent: f64,
    /// The direction, max-abs normalized with the largest component +1.
    pub shape: Vec<f64>,
}

/// Relative gap of frequencies below which they count as one repeated frequency.
pub const DEGENERACY_TOLERANCE: f64 = 1e-8;
/// The largest residual max |F(q, 0)| accepted by [`normal_modes`], relative to
/// the largest force found one coordinate scale away from q.
pub const EQUILIBRIUM_TOLERANCE: f64 = 1e-6;

/// Linearizes the system at `q`, checks that `q` is an equilibrium, and computes its normal modes.
pub fn normal_modes<S: MechanicalSystem + ?Sized>(system: &mut S, q: &[f64]) -> Result<NormalModes, AnalysisError> {
    let linearization = linearize(system, q)?;
    check_equilibrium(system, q)?;
    normal_modes_of(&linearization)
}

/// Computes the normal modes of a linearization (which is assumed to be
/// taken at an equilibrium). With a basis of allowed directions Z, the modes
/// are those of the restricted problem, and their shapes Z a are given in the
/// full coordinates.
pub fn normal_modes_of(linearization: &Linearization) -> Result<NormalModes, AnalysisError> {
    let restricted = linearization.restricted();
    let (mut modes, mut real_modes, method) = if restricted.is_natural() {
        let (modes, real_modes) = natural_modes(&restricted)?;
        (modes, real_modes, LinearMethod::Natural)
    } else {
        let (modes, real_modes) = first_order_modes(&restricted)?;
        (modes, real_modes, LinearMethod::FirstOrder)
    };
    if let Some(basis) = &linearization.basis {
        for mode in &mut modes {
            *mode = lifted(mode, basis, &linearization.mass);
        }
        for mode in &mut real_modes {
            mode.shape = max_abs_normalized((basis * DVector::from_column_slice(&mode.shape)).as_slice());
        }
    }
    modes.sort_by(|a, b| a.omega.total_cmp(&b.omega).then(a.damping_rate.total_cmp(&b.damping_rate)));
    renumber_families(&mut modes);
    real_modes.sort_by(|a, b| b.exponent.total_cmp(&a.exponent));
    Ok(NormalModes { equilibrium: linearization.q.clone(), method, modes, real_modes })
}

/// Rejects a configuration whose static forcing is not negligible (see
/// [`super::linear::state_residual`], at q' = 0).
fn check_equilibrium<S: MechanicalSystem + ?Sized>(system: &mut S, q: &[f64]) -> Result<(), AnalysisError> {
    let residual = super::linear::state_residual(system, q, &vec![0.0; q.len()])?;
    if !residual.balanced() {
        let (residual, tolerance) = (residual.largest, residual.tolerance);
        return Err(AnalysisError::NotAnEquilibrium { q: q.to_vec(), residual, tolerance });
    }
    Ok(())
}

/// The natural route: K a = ω² M a.
fn natural_modes(linearization: &Linearization) -> Result<(Vec<Mode>, Vec<RealMode>), AnalysisError> {
    let mass = &linearization.mass;
    let generalized =
        eigen::generalized_symmetric_eigen(&linearization.stiffness, mass).map_err(|e| linearization.mass_error(e))?;
    let lambdas = &generalized.eigenvalues;
    let vectors = &generalized.eigenvectors;
    let zero = natural_zero_threshold(lambdas);
    let n = lambdas.len();

    let mut real_modes = Vec::new();
    let mut modes = Vec::new();
    let mut k = 0;
    while k < n {
        let lambda = lambdas[k];
        if lambda < -zero {
            real_modes
                .push(RealMode { exponent: (-lambda).sqrt(), shape: max_abs_normalized(vectors.column(k).as_slice()) });
            k += 1;
            continue;
        }
        // Collect the group of eigenvalues equal to this one: all zero ones together, or
        // frequencies within the degeneracy tolerance of the group's first.
        let is_zero = lambda.abs() <= zero;
        let omega = if is_zero { 0.0 } else { lambda.sqrt() };
        let mut end = k + 1;
        while end < n {
            let next = lambdas[end];
            let same = if is_zero {
                next.abs() <= zero
            } else {
                next > zero && next.sqrt() - omega <= DEGENERACY_TOLERANCE * next.sqrt()
            };
            if !same {
                break;
            }
            end += 1;
        }
        let group: Vec<DVector<f64>> = (k..end).map(|j| vectors.column(j).into_owned()).collect();
        let basis = if group.len() > 1 { canonical_m_orthonormal_basis(&group, mass) } else { group };
        let family = (basis.len() > 1).then_some(k);
        for vector in &basis {
            let shape = max_abs_normalized(vector.as_slice());
            modes.push(make_mode(omega, 0.0, family, shape, vec![0.0; vector.len()], mass));
        }
        k = end;
    }
    Ok((modes, real_modes))
}

/// The first-order route: eigenvectors of A from the null space of A − λI.
fn first_order_modes(linearization: &Linearization) -> Result<(Vec<Mode>, Vec<RealMode>), AnalysisError> {
    let n = linearization.mass.nrows();
    let a = linearization.first_order_matrix()?;
    let spectrum = FirstOrderSpectrum::new(&a)?;
    let tau = spectrum.axis_tolerance();
    let null_threshold = SEMISIMPLE_TOLERANCE * a.norm();
    let zero_count = spectrum.values.iter().filter(|z| z.norm() <= tau).count();

    let mut modes = Vec::new();
    let mut real_modes = Vec::new();
    let mut zero_done = false;
    for (cluster_index, cluster) in spectrum.upper_clusters().into_iter().enumerate() {
        let mu = cluster_mean(&spectrum.values, &cluster);
        let is_zero = mu.norm() <= tau;
        if is_zero && zero_done {
            continue;
        }
        let multiplicity = if is_zero { zero_count } else { cluster.len() };
        let null = eigen::near_null_space(&a, if is_zero { Complex::new(0.0, 0.0) } else { mu }, multiplicity)?;
        let mut vectors: Vec<DVector<Complex<f64>>> = null
            .singular_values
            .iter()
            .zip(null.vectors)
            .enumerate()
            .filter(|(j, (s, _))| *j == 0 || **s <= null_threshold)
            .map(|(_, (_, v))| v.rows(0, n).into_owned())
            .filter(|p| p.camax() > 0.0)
            .collect();
        if vectors.len() > 1 {
            vectors = reduced_row_echelon_basis(&vectors);
        }
        let family = (vectors.len() > 1).then_some(cluster_index);
        for p in &vectors {
            let (shape, quadrature) = phase_normalized(p);
            if is_zero {
                modes.push(make_mode(0.0, 0.0, family, shape, quadrature, &linearization.mass));
            } else if mu.im > tau {
                modes.push(make_mode(mu.im, -mu.re, family, shape, quadrature, &linearization.mass));
            } else {
                real_modes.push(RealMode { exponent: mu.re, shape });
            }
        }
        zero_done |= is_zero;
    }
    Ok((modes, real_modes))
}

/// Builds a [`Mode`] from its frequency, decay rate and normalized shape.
fn make_mode(
    omega: f64,
    damping_rate: f64,
    family: Option<usize>,
    shape: Vec<f64>,
    quadrature: Vec<f64>,
    mass: &DMatrix<f64>,
) -> Mode {
    let kind = if omega > 0.0 { ModeKind::Oscillation } else { ModeKind::ZeroFrequency };
    let shape = cleaned(shape);
    let quadrature = cleaned(quadrature);
    // Adding 0.0 turns a −0.0 into +0.0.
    let damping_rate = damping_rate + 0.0;
    let shape_vector = DVector::from_column_slice(&shape);
    let modal_mass = shape_vector.dot(&(mass * &shape_vector));
    let mass_normalized =
        if modal_mass > 0.0 { shape.iter().map(|s| s / modal_mass.sqrt()).collect() } else { shape.clone() };
    Mode {
        omega,
        frequency: omega / (2.0 * PI),
        period: (omega > 0.0).then(|| 2.0 * PI / omega),
        damping_rate,
        kind,
        family,
        shape,
        quadrature,
        mass_normalized,
    }
}

/// A mode of the restricted problem (shape a) with its shape Z a in the
/// full coordinates, normalized again, and its modal mass from the full M.
fn lifted(mode: &Mode, basis: &DMatrix<f64>, mass: &DMatrix<f64>) -> Mode {
    let complex = |v: &[f64]| basis * DVector::from_column_slice(v);
    let (re, im) = (complex(&mode.shape), complex(&mode.quadrature));
    let p = DVector::from_fn(re.len(), |a, _| Complex::new(re[a], im[a]));
    let (shape, quadrature) = phase_normalized(&p);
    make_mode(mode.omega, mode.damping_rate, mode.family, shape, quadrature, mass)
}

/// Renumbers family indices 0, 1, 2, … in order of first appearance.
fn renumber_families(modes: &mut [Mode]) {
    let mut seen: Vec<usize> = Vec::new();
    for mode in modes.iter_mut() {
        if let Some(old) = mode.family {
            let new = match seen.iter().position(|&s| s == old) {
                Some(position) => position,
                None => {
                    seen.push(old);
                    seen.len() - 1
                }
            };
            mode.family = Some(new);
        }
    }
}

/// A canonical M-orthonormal basis of the span of the M-orthonormal `group`:
/// M-Gram–Schmidt of the projections of e₁, e₂, … onto the span.
fn canonical_m_orthonormal_basis(group: &[DVector<f64>], mass: &DMatrix<f64>) -> Vec<DVector<f64>> {
    let n = mass.nrows();
    let mut basis: Vec<DVector<f64>> = Vec::with_capacity(group.len());
    for a in 0..n {
        if basis.len() == group.len() {
            break;
        }
        // The M-orthogonal projection of e_a is Σ_j v_j (v_jᵀ M e_a).
        let mass_column = mass.column(a);
        let mut p = DVector::zeros(n);
        for v in group {
            p += v * v.dot(&mass_column);
        }
        let reference = mass[(a, a)].abs().sqrt();
        for b in &basis {
            let overlap = b.dot(&(mass * &p));
            p -= b * overlap;
        }
        let norm = p.dot(&(mass * &p)).max(0.0).sqrt();
        if norm > 1e-3 * reference {
            basis.push(p / norm);
        }
    }
    if basis.len() == group.len() { basis } else { group.to_vec() }
}

/// A canonical basis of the span of complex vectors: the rows of the reduced
/// row echelon form (with partial pivoting) of the matrix whose rows they are.
fn reduced_row_echelon_basis(vectors: &[DVector<Complex<f64>>]) -> Vec<DVector<Complex<f64>>> {
    let d = vectors.len();
    let n = vectors.first().map_or(0, |v| v.len());
    let mut rows: Vec<DVector<Complex<f64>>> = vectors.to_vec();
    let overall = rows.iter().fold(0.0_f64, |acc, r| acc.max(r.camax()));
    let mut pivot_row = 0;
    for column in 0..n {
        if pivot_row == d {
            break;
        }
        let best = (pivot_row..d).max_by(|&i, &j| rows[i][column].norm().total_cmp(&rows[j][column].norm()));
        let Some(best) = best else { break };
        if rows[best][column].norm() <= 1e-8 * overall {
            continue;
        }
        rows.swap(pivot_row, best);
        let pivot = rows[pivot_row][column];
        rows[pivot_row] /= pivot;
        for i in 0..d {
            if i != pivot_row {
                let factor = rows[i][column];
                let scaled = &rows[pivot_row] * factor;
                rows[i] -= scaled;
            }
        }
        pivot_row += 1;
    }
    if pivot_row == d { rows } else { vectors.to_vec() }
}

/// The index of the first component whose magnitude is within 10⁻⁹ of the largest.
fn leading_index(magnitudes: impl Iterator<Item = f64> + Clone) -> usize {
    let largest = magnitudes.clone().fold(0.0_f64, f64::max);
    magnitudes.enumerate().find(|(_, m)| *m >= (1.0 - 1e-9) * largest).map_or(0, |(i, _)| i)
}

/// Components of normalized shapes below this are round-off and reported as exactly 0
/// (an eigenvector of the first-order problem is accurate to about ε‖A‖ over the gap
/// to the next eigenvalue, which reaches 10⁻¹³ for the gyroscopic top).
const SHAPE_ROUND_OFF: f64 = 1e-11;

/// Replaces round-off-sized components (and −0.0) of a normalized vector by 0.
fn cleaned(v: Vec<f64>) -> Vec<f64> {
    v.into_iter().map(|x| if x.abs() < SHAPE_ROUND_OFF { 0.0 } else { x }).collect()
}

/// Scales a real vector so that its leading component is exactly +1.
fn max_abs_normalized(v: &[f64]) -> Vec<f64> {
    let lead = leading_index(v.iter().map(|x| x.abs()));
    match v.get(lead) {
        Some(&pivot) if pivot != 0.0 => cleaned(v.iter().map(|x| x / pivot).collect()),
        _ => v.to_vec(),
    }
}

/// Scales a complex vector so that its leading component is exactly 1, and splits it
/// into real (shape) and imaginary (quadrature) parts.
fn phase_normalized(p: &DVector<Complex<f64>>) -> (Vec<f64>, Vec<f64>) {
    let lead = leading_index(p.iter().map(|z| z.norm()));
    let pivot = p.get(lead).copied().unwrap_or(Complex::new(0.0, 0.0));
    let scaled: Vec<Complex<f64>> =
        if pivot.norm() > 0.0 { p.iter().map(|z| z / pivot).collect() } else { p.iter().copied().collect() };
    (scaled.iter().map(|z| z.re).collect(), scaled.iter().map(|z| z.im).collect())
}
