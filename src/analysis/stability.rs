//! Linearization about an equilibrium and its linear stability.
//!
//! At an equilibrium q* (q' = 0) the linearized equations are
//! M δq'' + C δq' + K δq = 0 with M = M(q*), K = −∂F/∂q and C = −∂F/∂q'
//! (both at (q*, 0)); in first-order form δx' = A δx with
//! A = [[0, I], [M⁻¹ ∂F/∂q, M⁻¹ ∂F/∂q']].
//!
//! # Two routes
//! - **Natural** (C ≈ 0 and K symmetric; see [`Linearization::is_natural`]):
//!   the generalized symmetric problem K a = λ M a is solved, and each λ gives
//!   the eigenvalue pair ±√(−λ) of A: ±iω with ω = √λ when λ > 0, a real pair
//!   ±√(−λ) when λ < 0, and a double zero when λ ≈ 0. This route is exact in
//!   structure (imaginary eigenvalues have real part exactly 0) and its
//!   repeated frequencies are always semisimple.
//! - **First order** (gyroscopic, damped or circulatory forces): the
//!   eigenvalues of A come from a real Schur decomposition.
//!
//! # The stability rule
//! Natural route, with Λ = max |λₖ| and zero tolerance ε = [`NATURAL_ZERO`]·Λ:
//! **Unstable** if some λₖ < −ε; else **Marginal** if some |λₖ| ≤ ε (free
//! translation, flat potential); else **Stable** (K positive definite).
//!
//! First-order route, with s = max |λ| over the eigenvalues of A and
//! τ = [`AXIS_TOLERANCE`]·s:
//! 1. **Unstable** if some Re λ > τ.
//! 2. Else **Marginal** if some |λ| ≤ τ (a zero eigenvalue).
//! 3. Else **Stable** if every Re λ < −τ (asymptotically stable).
//! 4. Else the eigenvalues with |Re λ| ≤ τ lie on the imaginary axis. They
//!    are grouped into clusters (imaginary parts within
//!    [`CLUSTER_TOLERANCE`]·s). A cluster of m > 1 is semisimple when A − μI
//!    (μ its mean) has m singular values below [`SEMISIMPLE_TOLERANCE`]·‖A‖_F.
//!    **Stable** if every cluster is simple or semisimple (this includes a
//!    gyroscopically stabilized equilibrium with K indefinite), else
//!    **Marginal** (a Jordan block cannot be excluded).
//!
//! # Members of a family of equilibria
//! Moving along a d-dimensional family of equilibria costs nothing, so its
//! members have zero eigenvalues: d along the family and, in a conservative
//! system, d more for a slow drift along it (a free cart under a pendulum,
//! the sleeping top turned about the vertical). [`analyze_in_family`] sets
//! up to 2d of them aside and judges the member on the rest by the rules
//! above: **Stable** when what is left is stable (the hanging pendulum on a
//! free cart, the fast sleeping top), **Marginal** when more zeros remain
//! or nothing else is left (a free particle).
//!
//! The tolerances are relative to the eigenvalue scale, so the rule does not
//! depend on units. The first-order tolerance is looser than round-off
//! because a defective eigenvalue perturbed by ε moves by about √ε.
//!
//! # Reported eigenvalues and frequencies
//! Eigenvalues are (re, im) pairs sorted by |im| ascending, then im, then re
//! (real eigenvalues first, then each oscillatory pair −iω, +iω in order of
//! ω). In the first-order route, parts smaller than [`CLEANUP_TOLERANCE`]·s
//! are set to 0 and complex pairs are made exact conjugates. Frequencies are
//! the imaginary parts ω > 0 of the pairs that do not grow (Re λ ≤ τ, or λₖ > ε
//! in the natural route), ascending, one per pair.

use nalgebra::{Complex, DMatrix};

use super::AnalysisError;
use super::system::{MechanicalSystem, eval_mass_matrix, eval_static_jacobians};
use crate::numeric::eigen::{self, EigenError};

/// The linear stability of an equilibrium (see the module documentation for the exact rule).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Stability {
    /// Small disturbances stay small: all eigenvalues decay, or lie simply
    /// (or semisimply) on the imaginary axis away from zero.
    Stable,
    /// Neither provably stable nor unstable at linear order: a zero eigenvalue
    /// (free translation, flat potential) or a possibly defective repeated
    /// imaginary eigenvalue.
    Marginal,
    /// Some eigenvalue has a positive real part.
    Unstable,
}

/// Which eigenproblem the analysis solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LinearMethod {
    /// The generalized symmetric problem K a = ω² M a (no velocity terms, K symmetric).
    Natural,
    /// The first-order problem δx' = A δx (gyroscopic, damped or circulatory systems).
    FirstOrder,
}

/// The linearized equations M δq'' + C δq' + K δq = 0 about a configuration.
///
/// On a constraint manifold the motion is confined to the span of `basis`
/// (δq = Z a); the equations that are analyzed are then those of a:
/// Zᵀ M Z a'' + Zᵀ C Z a' + Zᵀ K Z a = 0 (see [`Linearization::restricted`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// The configuration q*.
    pub q: Vec<f64>,
    /// M(q*).
    pub mass: DMatrix<f64>,
    /// K = −∂F/∂q at (q*, 0).
    pub stiffness: DMatrix<f64>,
    /// C = −∂F/∂q' at (q*, 0).
    pub damping: DMatrix<f64>,
    /// Z: orthonormal columns spanning the allowed directions, when the
    /// system is constrained; `None` when every direction is allowed.
    pub basis: Option<DMatrix<f64>>,
}

/// Eigenvalues, stability and frequencies of a linearization.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityAnalysis {
    /// The stability class.
    pub stability: Stability,
    /// The 2n eigenvalues of A as (re, im), sorted as the module documentation says.
    pub eigenvalues: Vec<(f64, f64)>,
    /// Angular frequencies ω > 0 of the non-growing oscillatory pairs, ascending (rad/s).
    pub frequencies: Vec<f64>,
    /// The route taken.
    pub method: LinearMethod,
    /// How many eigenvalues of A count as zero.
    pub zero_eigenvalues: usize,
}

/// Relative tolerance on λ = ω² below which a natural eigenvalue counts as zero
/// (that is, ω below 10⁻⁵ of the largest √|λ|).
pub const NATURAL_ZERO: f64 = 1e-10;
/// Relative tolerance (to the largest |λ| of A) for a real part or a whole eigenvalue to count as zero.
pub const AXIS_TOLERANCE: f64 = 1e-6;
/// Relative distance (to the largest |λ| of A) within which imaginary eigenvalues form one cluster.
pub const CLUSTER_TOLERANCE: f64 = 1e-6;
/// Singular values of A − μI below this times ‖A‖_F count towards the geometric multiplicity of μ.
pub const SEMISIMPLE_TOLERANCE: f64 = 1e-5;
/// Parts of first-order eigenvalues below this times the largest |λ| are reported as exactly 0.
pub const CLEANUP_TOLERANCE: f64 = 1e-12;
/// max |C| ≤ this · √(max |K| · max |M|) counts as "no velocity terms".
pub const DAMPING_TOLERANCE: f64 = 1e-12;
/// max |K − Kᵀ| ≤ this · max |K| counts as symmetric.
pub const SYMMETRY_TOLERANCE: f64 = 1e-9;

impl Linearization {
    /// The linearization in the allowed directions: Zᵀ M Z, Zᵀ K Z (K
    /// symmetrized when it is symmetric to round-off) and Zᵀ C Z, with no
    /// basis; the linearization itself when there is no basis.
    pub fn restricted(&self) -> Linearization {
        let Some(z) = &self.basis else { return self.clone() };
        let project = |a: &DMatrix<f64>| z.transpose() * a * z;
        let symmetric = |a: DMatrix<f64>| (&a + a.transpose()) * 0.5;
        let stiffness = project(&self.stiffness);
        let symmetric_stiffness = (&stiffness - stiffness.transpose()).amax() <= SYMMETRY_TOLERANCE * stiffness.amax();
        Linearization {
            q: self.q.clone(),
            mass: symmetric(project(&self.mass)),
            stiffness: if symmetric_stiffness { symmetric(stiffness) } else { stiffness },
            damping: project(&self.damping),
            basis: None,
        }
    }

    /// Whether the natural route applies: C ≈ 0 (relative to √(‖K‖‖M‖), which has
    /// the units of C) and K symmetric to [`SYMMETRY_TOLERANCE`].
    pub fn is_natural(&self) -> bool {
        let k_max = self.stiffness.amax();
        let m_max = self.mass.amax();
        let c_max = self.damping.amax();
        let no_velocity_terms = c_max <= DAMPING_TOLERANCE * (k_max * m_max).sqrt();
        let asymmetry = (&self.stiffness - self.stiffness.transpose()).amax();
        no_velocity_terms && asymmetry <= SYMMETRY_TOLERANCE * k_max
    }

    /// The first-order matrix A = [[0, I], [−M⁻¹K, −M⁻¹C]] (2n × 2n).
    pub fn first_order_matrix(&self) -> Result<DMatrix<f64>, AnalysisError> {
        let n = self.mass.nrows();
        let cholesky = eigen::checked_cholesky(&self.mass).map_err(|e| self.mass_error(e))?;
        let lower_left = cholesky.solve(&(-&self.stiffness));
        let lower_right = cholesky.solve(&(-&self.damping));
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n)).copy_from(&lower_left);
        a.view_mut((n, n), (n, n)).copy_from(&lower_right);
        Ok(a)
    }

    /// Maps an eigen error, naming a non-positive-definite mass matrix as such.
    pub(crate) fn mass_error(&self, error: EigenError) -> AnalysisError {
        match error {
            EigenError::NotPositiveDefinite { .. } => {
                AnalysisError::MassMatrixNotPositiveDefinite { q: self.q.clone() }
            }
            other => AnalysisError::Eigen(other),
        }
    }
}

/// Evaluates M, K = −∂F/∂q and C = −∂F/∂q' at (q, 0).
pub fn linearize<S: MechanicalSystem + ?Sized>(system: &mut S, q: &[f64]) -> Result<Linearization, AnalysisError> {
    let n = system.n_coords();
    if n == 0 {
        return Err(AnalysisError::NoCoordinates);
    }
    if q.len() != n {
        return Err(AnalysisError::WrongLength { expected: n, found: q.len() });
    }
    if q.iter().any(|x| !x.is_finite()) {
        return Err(AnalysisError::NonFiniteConfiguration { q: q.to_vec() });
    }
    let mass = eval_mass_matrix(system, q)?;
    let (dfdq, dfdqd) = eval_static_jacobians(system, q)?;
    let basis = system.allowed_directions(q)?;
    Ok(Linearization { q: q.to_vec(), mass, stiffness: -dfdq, damping: -dfdqd, basis })
}

/// Computes the eigenvalues, the stability class and the frequencies of a
/// linearization (restricted to its allowed directions, if it has a basis).
pub fn analyze(linearization: &Linearization) -> Result<StabilityAnalysis, AnalysisError> {
    analyze_in_family(linearization, 0)
}

/// As [`analyze`], at a member of a family of equilibria of the given
/// dimension d (see the module documentation): up to 2d zero eigenvalues
/// are the drift along the family, and the member is judged on the rest.
pub fn analyze_in_family(linearization: &Linearization, dimension: usize) -> Result<StabilityAnalysis, AnalysisError> {
    let linearization = &linearization.restricted();
    let drift = Drift { allowed: 2 * dimension };
    if linearization.is_natural() {
        analyze_natural(linearization, drift)
    } else {
        flow_stability(&linearization.first_order_matrix()?, drift)
    }
}

/// How many zero eigenvalues are a family's drift rather than marginality.
#[derive(Clone, Copy)]
struct Drift {
    allowed: usize,
}

impl Drift {
    /// Whether `zeros` zero eigenvalues out of `total` make the point
    /// marginal: more than the family accounts for, or nothing else to judge.
    fn marginal(self, zeros: usize, total: usize) -> bool {
        zeros > self.allowed || (zeros > 0 && zeros == total)
    }
}

/// The natural route: K a = λ M a.
fn analyze_natural(linearization: &Linearization, drift: Drift) -> Result<StabilityAnalysis, AnalysisError> {
    let lambdas = &eigen::generalized_symmetric_eigenvalues(&linearization.stiffness, &linearization.mass)
        .map_err(|e| linearization.mass_error(e))?;
    let zero = natural_zero_threshold(lambdas);
    let mut eigenvalues = Vec::with_capacity(2 * lambdas.len());
    let mut frequencies = Vec::new();
    let mut zero_eigenvalues = 0;
    let mut any_negative = false;
    for &lambda in lambdas {
        if lambda.abs() <= zero {
            eigenvalues.push((0.0, 0.0));
            eigenvalues.push((0.0, 0.0));
            zero_eigenvalues += 2;
        } else if lambda > 0.0 {
            let omega = lambda.sqrt();
            eigenvalues.push((0.0, -omega));
            eigenvalues.push((0.0, omega));
            frequencies.push(omega);
        } else {
            let rate = (-lambda).sqrt();
            eigenvalues.push((-rate, 0.0));
            eigenvalues.push((rate, 0.0));
            any_negative = true;
        }
    }
    sort_eigenvalues(&mut eigenvalues);
    frequencies.sort_by(f64::total_cmp);
    let stability = if any_negative {
        Stability::Unstable
    } else if drift.marginal(zero_eigenvalues, eigenvalues.len()) {
        Stability::Marginal
    } else {
        Stability::Stable
    };
    Ok(StabilityAnalysis { stability, eigenvalues, frequencies, method: LinearMethod::Natural, zero_eigenvalues })
}

/// The threshold below which a natural eigenvalue λ counts as zero.
pub(crate) fn natural_zero_threshold(lambdas: &[f64]) -> f64 {
    NATURAL_ZERO * lambdas.iter().fold(0.0_f64, |acc, l| acc.max(l.abs()))
}

/// The eigenvalues, stability class and frequencies of a linear flow
/// d/dt y = A y (any square A, such as a constrained flow in state space).
///
/// # Errors
///
/// [`AnalysisError`] when the eigenvalues cannot be computed.
pub fn analyze_flow(a: &DMatrix<f64>) -> Result<StabilityAnalysis, AnalysisError> {
    flow_stability(a, Drift { allowed: 0 })
}

/// [`analyze_flow`], with the zero eigenvalues a family's drift accounts for set aside.
fn flow_stability(a: &DMatrix<f64>, drift: Drift) -> Result<StabilityAnalysis, AnalysisError> {
    let a = a.clone();
    let spectrum = FirstOrderSpectrum::new(&a)?;
    let tau = spectrum.axis_tolerance();
    let values = &spectrum.values;

    let zero_eigenvalues = values.iter().filter(|z| z.norm() <= tau).count();
    let nonzero = |z: &&Complex<f64>| z.norm() > tau;
    let stability = if values.iter().any(|z| z.re > tau) {
        Stability::Unstable
    } else if drift.marginal(zero_eigenvalues, values.len()) {
        Stability::Marginal
    } else if values.iter().filter(nonzero).all(|z| z.re < -tau) || imaginary_clusters_are_semisimple(&a, &spectrum)? {
        // Asymptotically stable, or Lyapunov stable with simple or semisimple imaginary eigenvalues.
        Stability::Stable
    } else {
        Stability::Marginal
    };
    let mut frequencies: Vec<f64> = values.iter().filter(|z| z.im > tau && z.re <= tau).map(|z| z.im).collect();
    frequencies.sort_by(f64::total_cmp);
    let mut eigenvalues: Vec<(f64, f64)> = values.iter().map(|z| (z.re, z.im)).collect();
    sort_eigenvalues(&mut eigenvalues);
    Ok(StabilityAnalysis { stability, eigenvalues, frequencies, method: LinearMethod::FirstOrder, zero_eigenvalues })
}

/// The cleaned-up eigenvalues of a first-order matrix and their scale.
pub(crate) struct FirstOrderSpectrum {
    /// The eigenvalues, with negligible parts zeroed and conjugate pairs exact.
    pub(crate) values: Vec<Complex<f64>>,
    /// The largest |λ|.
    pub(crate) scale: f64,
}

impl FirstOrderSpectrum {
    /// Computes and cleans the eigenvalues of `a`.
    pub(crate) fn new(a: &DMatrix<f64>) -> Result<Self, AnalysisError> {
        let mut values = eigen::eigenvalues(a)?;
        let scale = values.iter().fold(0.0_f64, |acc, z| acc.max(z.norm()));
        let cleanup = CLEANUP_TOLERANCE * scale;
        for z in &mut values {
            if z.re.abs() <= cleanup {
                z.re = 0.0;
            }
            if z.im.abs() <= cleanup {
                z.im = 0.0;
            }
        }
        // Complex eigenvalues come from 2×2 Schur blocks as adjacent conjugate pairs; make the
        // pairs exact after the clean-up above.
        let mut i = 0;
        while i + 1 < values.len() {
            if values[i].im > 0.0 && values[i + 1].im < 0.0 {
                values[i + 1] = values[i].conj();
                i += 2;
            } else {
                i += 1;
            }
        }
        Ok(FirstOrderSpectrum { values, scale })
    }

    /// τ = [`AXIS_TOLERANCE`] · s.
    pub(crate) fn axis_tolerance(&self) -> f64 {
        AXIS_TOLERANCE * self.scale
    }

    /// Groups the eigenvalues with Im λ ≥ 0 into clusters of nearly equal values
    /// (within [`CLUSTER_TOLERANCE`] · s), each cluster a list of indices into `values`.
    pub(crate) fn upper_clusters(&self) -> Vec<Vec<usize>> {
        let mut upper: Vec<usize> = (0..self.values.len()).filter(|&i| self.values[i].im >= 0.0).collect();
        upper.sort_by(|&a, &b| {
            let (za, zb) = (self.values[a], self.values[b]);
            za.im.total_cmp(&zb.im).then(za.re.total_cmp(&zb.re))
        });
        let width = CLUSTER_TOLERANCE * self.scale;
        let mut clusters: Vec<Vec<usize>> = Vec::new();
        for i in upper {
            let joins = clusters
                .last()
                .and_then(|cluster| cluster.last())
                .is_some_and(|&j| (self.values[i] - self.values[j]).norm() <= width);
            match clusters.last_mut() {
                Some(cluster) if joins => cluster.push(i),
                _ => clusters.push(vec![i]),
            }
        }
        clusters
    }
}

/// The number of singular values of A − μI below [`SEMISIMPLE_TOLERANCE`] · ‖A‖_F,
/// looking at the smallest `multiplicity` of them.
pub(crate) fn geometric_multiplicity(
    a: &DMatrix<f64>,
    mu: Complex<f64>,
    multiplicity: usize,
) -> Result<usize, AnalysisError> {
    let null = eigen::near_null_space(a, mu, multiplicity)?;
    let threshold = SEMISIMPLE_TOLERANCE * a.norm();
    Ok(null.singular_values.iter().filter(|&&s| s <= threshold).count())
}

/// The mean of the eigenvalues with the given indices.
pub(crate) fn cluster_mean(values: &[Complex<f64>], cluster: &[usize]) -> Complex<f64> {
    let sum: Complex<f64> = cluster.iter().map(|&i| values[i]).sum();
    sum / cluster.len().max(1) as f64
}

/// Whether every repeated eigenvalue on the imaginary axis is semisimple.
fn imaginary_clusters_are_semisimple(a: &DMatrix<f64>, spectrum: &FirstOrderSpectrum) -> Result<bool, AnalysisError> {
    let tau = spectrum.axis_tolerance();
    for cluster in spectrum.upper_clusters() {
        let on_axis = cluster.iter().all(|&i| spectrum.values[i].re.abs() <= tau);
        // The zero cluster is a family's drift when it gets here (otherwise the point is marginal already).
        let at_zero = cluster.iter().all(|&i| spectrum.values[i].norm() <= tau);
        if cluster.len() < 2 || !on_axis || at_zero {
            continue;
        }
        let mu = cluster_mean(&spectrum.values, &cluster);
        if geometric_multiplicity(a, mu, cluster.len())? < cluster.len() {
            return Ok(false);
        }
    }
    Ok(true)
}

/// Sorts (re, im) pairs by |im|, then im, then re, all ascending.
pub(crate) fn sort_eigenvalues(eigenvalues: &mut [(f64, f64)]) {
    eigenvalues.sort_by(|a, b| a.1.abs().total_cmp(&b.1.abs()).then(a.1.total_cmp(&b.1)).then(a.0.total_cmp(&b.0)));
}
