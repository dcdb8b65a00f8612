//! The linearized equations of motion about a state, for `linearize`, `modes
//! full`, and the modal amplitudes of an initial state.
//!
//! # The linearization
//! About a state (q*, q'*) the equations M(q) q'' = F(q, q') become, for
//! small deviations δq,
//!
//! ```text
//! M δq'' + (C + G) δq' + K δq = 0,     K = −∂F/∂q,   C + G = −∂F/∂q',
//! ```
//!
//! all at (q*, q'*) and computed from the symbolic derivatives of F (the
//! compiled forcing Jacobians). C = (D + Dᵀ)/2 is the symmetric part of
//! D = −∂F/∂q' (damping: a Rayleigh function, velocity-dependent forces) and
//! G = (D − Dᵀ)/2 the antisymmetric part (gyroscopic: Coriolis and magnetic
//! terms, the coupling of a spinning or rotating system). The first-order
//! form is δx' = A δx with x = (q, q') and A = [[0, I], [−M⁻¹K, −M⁻¹(C + G)]].
//!
//! A state that is not a steady state (F(q*, q'*) ≠ 0, so q''* = M⁻¹F ≠ 0)
//! is still linearized, with the residual reported ([`StateResidual`]); K
//! then also holds the term Σ_b ∂M_ab/∂q_c q_b''* of the accelerating mass
//! matrix, so that A is the exact Jacobian of the first-order equations
//! there (on a constraint manifold it is left out: constrained states are
//! linearized at rest only, where the multipliers balance the forces).
//!
//! On a constraint manifold ([`OnManifold`](super::OnManifold)) the motion is
//! confined to the allowed directions δq = Z a; the matrices reported are
//! those of a: Zᵀ M Z, Zᵀ K Z (with the constraint forces' curvature), Zᵀ C Z
//! and Zᵀ G Z, and `basis` holds Z.
//!
//! # ω² and λ
//! For a natural linearization (C = G = 0, K symmetric) ω² are the
//! eigenvalues of K a = ω² M a, ascending, negative for an unstable
//! direction. Otherwise they are the squares of the frequencies of the
//! non-growing oscillatory eigenvalue pairs of A.
//!
//! λ = ω²/s is the dimensionless form of ω² when one scale s carries every
//! parameter's influence (see [`FrequencyScale`]): s = Π p^(d_K(p) − d_M(p))
//! where K and M are homogeneous of integer degree d_K(p), d_M(p) in each
//! parameter p at the same state (for masses m on springs k: s = k/m; for a
//! pendulum: s = g/l). When some parameter enters K or M otherwise (two
//! different lengths, two masses), or scaling it moves the state off
//! balance, or the linearization is not natural, there is no such scale and
//! λ is not reported.
//!
//! # Modal amplitudes
//! For natural modes with M-orthonormal shapes u_k (shapeᵀ M shape = 1), the
//! normal coordinates of a deviation (δq, δq') are η_k = u_kᵀ M δq and
//! η_k' = u_kᵀ M δq'; then δq(t) = Σ u_k η_k(t) with η_k(t) = A_k cos(ω_k t − φ_k),
//! A_k = √(η_k² + (η_k'/ω_k)²) and φ_k = atan2(η_k'/ω_k, η_k) (the complex
//! amplitude η_k − i η_k'/ω_k = A_k e^{−iφ_k}), or η_k(t) = η_k + η_k' t for a
//! zero mode.
//!
//! Gyroscopic and damped modes are not M-orthogonal: the deviation is
//! written in the eigenvectors of A instead, x₀ = Σ_k 2 Re(c_k v_k) (plus the
//! non-oscillating motions), with v_k = (u_k, λ_k u_k) and u_k the complex
//! shape, largest component 1. On that component mode k moves as
//! A_k e^{−γ_k t} cos(ω_k t − φ_k) with A_k = 2|c_k|, φ_k = −arg c_k, and
//! η_k, η_k' are that motion's value and rate at t = 0.

use nalgebra::{DMatrix, DVector};

use super::AnalysisError;
use super::modes::{ModeKind, NormalModes};
use super::stability::{LinearMethod, Linearization, Stability, analyze};
use super::system::{MechanicalSystem, coordinate_scale, eval_mass_matrix};
use crate::numeric::eigen;

/// The linearized equations about a state (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct StateLinearization {
    /// The configuration q*.
    pub q: Vec<f64>,
    /// The velocities q'*.
    pub v: Vec<f64>,
    /// M at the state (restricted to the allowed directions when `basis` is given).
    pub mass: DMatrix<f64>,
    /// K = −∂F/∂q (restricted likewise).
    pub stiffness: DMatrix<f64>,
    /// C, the symmetric part of −∂F/∂q' (restricted likewise).
    pub damping: DMatrix<f64>,
    /// G, the antisymmetric part of −∂F/∂q' (restricted likewise).
    pub gyroscopic: DMatrix<f64>,
    /// Z: the allowed directions (orthonormal columns, n × k) of a constrained system.
    pub basis: Option<DMatrix<f64>>,
    /// The first-order matrix A (2k × 2k over (a, a') with a the coordinates, or Zᵀ δq).
    pub first_order: DMatrix<f64>,
    /// The eigenvalues of A as (re, im), sorted as [`StabilityAnalysis`](super::StabilityAnalysis) sorts them.
    pub eigenvalues: Vec<(f64, f64)>,
    /// The stability class of the state.
    pub stability: Stability,
    /// Which eigenproblem gave ω².
    pub method: LinearMethod,
    /// ω² ascending (see the module documentation).
    pub omega_squared: Vec<f64>,
    /// How far the state is from balance.
    pub residual: StateResidual,
    /// F_u = ∂F/∂u, the generalized force per unit of each input (n × r,
    /// restricted likewise: M δq'' + (C + G) δq' + K δq = F_u δu); `None`
    /// without inputs.
    pub input: Option<DMatrix<f64>>,
    /// B = `[[0], [M⁻¹ F_u]]` (2k × r) of d/dt (δq, δq') = A (δq, δq') + B δu.
    pub input_first_order: Option<DMatrix<f64>>,
}

/// How far a state is from a steady state: max |F(q*, q'*)| (on a constraint
/// manifold, of the force the constraints do not balance) against the
/// largest force one coordinate scale away.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateResidual {
    /// max |Fₐ| at the state.
    pub largest: f64,
    /// The largest residual accepted as round-off ([`EQUILIBRIUM_TOLERANCE`](super::modes::EQUILIBRIUM_TOLERANCE) times the characteristic force).
    pub tolerance: f64,
}

impl StateResidual {
    /// Whether the forces balance (to the tolerance): the state is an equilibrium or a steady motion.
    pub fn balanced(&self) -> bool {
        self.largest <= self.tolerance
    }
}

/// The scale s of λ = ω²/s: each parameter with its exponent (non-zero
/// exponents only, in parameter order), and the value of s.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyScale {
    /// (parameter index, exponent).
    pub powers: Vec<(usize, i32)>,
    /// s at the current parameter values.
    pub value: f64,
}

/// A mode's normal coordinate and amplitude for a given deviation from the
/// equilibrium. For natural modes η is the M-orthonormal normal
/// coordinate; for gyroscopic or damped ones, the mode's motion on its
/// largest component (where the shape is 1): η(t) = A e^{−γt} cos(ωt − φ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalAmplitude {
    /// η = uᵀ M δq at t = 0.
    pub coordinate: f64,
    /// η' = uᵀ M δq' at t = 0.
    pub velocity: f64,
    /// A = √(η² + (η'/ω)²) for a natural mode; `None` for a zero mode (η = η₀ + η₀' t).
    pub amplitude: Option<f64>,
    /// φ in (−π, π] with η(t) = A cos(ωt − φ); `None` for a zero mode.
    pub phase: Option<f64>,
}

/// The projection of an initial deviation onto the modes.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalDecomposition {
    /// The deviation δq = q(0) − q* (angles wrapped into (−π, π]).
    pub deviation: Vec<f64>,
    /// The deviation δq' = q'(0) − q'*.
    pub velocity_deviation: Vec<f64>,
    /// One entry per mode of [`NormalModes::modes`], in order.
    pub amplitudes: Vec<ModalAmplitude>,
    /// For gyroscopic or damped modes, the coefficient d_r of each
    /// non-oscillating motion d_r · shape · e^{exponent·t} of
    /// [`NormalModes::real_modes`], in order; empty for natural modes.
    pub non_oscillating: Vec<f64>,
    /// max |δq − Σ u_k η_k| and max |δq' − Σ u_k η_k'|: the part of the
    /// deviation the modes listed do not carry (non-oscillating directions,
    /// or directions a constraint forbids).
    pub unexplained: (f64, f64),
}

impl ModalDecomposition {
    /// Whether the modes carry the whole deviation, to 10⁻⁹ of its size.
    pub fn complete(&self) -> bool {
        let size = self.deviation.iter().chain(&self.velocity_deviation).fold(0.0_f64, |a, x| a.max(x.abs()));
        self.unexplained.0.max(self.unexplained.1) <= 1e-9 * size
    }
}

/// Parameters whose homogeneity degree is searched in −MAX_DEGREE..=MAX_DEGREE.
const MAX_DEGREE: i32 = 6;
/// K(2p) = 2^d K(p) must hold to this relative tolerance (to the largest entry) for degree d.
const HOMOGENEITY_TOLERANCE: f64 = 1e-9;

/// Linearizes `system` about (q, v) (see the module documentation).
///
/// # Errors
///
/// [`AnalysisError::WrongLength`], [`AnalysisError::NonFiniteConfiguration`],
/// [`AnalysisError::NonFinite`] where the kernels are not finite there,
/// [`AnalysisError::MassMatrixNotPositiveDefinite`], and the errors of
/// [`MechanicalSystem::allowed_directions`].
pub fn linearize_state<S: MechanicalSystem + ?Sized>(
    system: &mut S,
    q: &[f64],
    v: &[f64],
) -> Result<StateLinearization, AnalysisError> {
    let (full, residual) = jacobians_at(system, q, v)?;
    let restricted = full.restricted();
    let d = &restricted.damping;
    let damping = (d + d.transpose()) * 0.5;
    let gyroscopic = (d - d.transpose()) * 0.5;
    let analysis = analyze(&restricted)?;
    let first_order = restricted.first_order_matrix()?;
    let (input, input_first_order) = input_matrices(system, q, v, full.basis.as_ref(), &restricted.mass)?;
    let omega_squared = match analysis.method {
        LinearMethod::Natural => natural_omega_squared(&restricted)?,
        LinearMethod::FirstOrder => analysis.frequencies.iter().map(|w| w * w).collect(),
    };
    Ok(StateLinearization {
        q: q.to_vec(),
        v: v.to_vec(),
        mass: restricted.mass.clone(),
        stiffness: restricted.stiffness.clone(),
        damping,
        gyroscopic,
        basis: full.basis,
        first_order,
        eigenvalues: analysis.eigenvalues,
        stability: analysis.stability,
        method: analysis.method,
        omega_squared,
        residual,
        input,
        input_first_order,
    })
}

/// F_u and B of a linearization, or neither.
type InputMatrices = (Option<DMatrix<f64>>, Option<DMatrix<f64>>);

/// F_u = ∂F/∂u (Zᵀ F_u on a constraint manifold) and B = `[[0], [M⁻¹ F_u]]`,
/// or `None` for a system without inputs.
fn input_matrices<S: MechanicalSystem + ?Sized>(
    system: &mut S,
    q: &[f64],
    v: &[f64],
    basis: Option<&DMatrix<f64>>,
    mass: &DMatrix<f64>,
) -> Result<InputMatrices, AnalysisError> {
    let (n, r) = (q.len(), system.n_inputs());
    let mut buffer = vec![0.0; n * r];
    if r == 0 || !system.input_jacobian(q, v, &mut buffer) {
        return Ok((None, None));
    }
    if buffer.iter().any(|x| !x.is_finite()) {
        return Err(AnalysisError::NonFinite { kernel: "input Jacobian", q: q.to_vec() });
    }
    let forces = DMatrix::from_row_slice(n, r, &buffer);
    let forces = match basis {
        Some(z) => z.transpose() * forces,
        None => forces,
    };
    let k = mass.nrows();
    let cholesky =
        eigen::checked_cholesky(mass).map_err(|_| AnalysisError::MassMatrixNotPositiveDefinite { q: q.to_vec() })?;
    let mut b = DMatrix::zeros(2 * k, r);
    b.view_mut((k, 0), (k, r)).copy_from(&cholesky.solve(&forces));
    Ok((Some(forces), Some(b)))
}

/// The linearization about (q, v) as the mode analysis takes it (full
/// coordinates, D = C + G as `damping`, the basis of allowed directions),
/// with the residual of the state.
///
/// # Errors
///
/// As [`linearize_state`].
pub fn jacobians_at<S: MechanicalSystem + ?Sized>(
    system: &mut S,
    q: &[f64],
    v: &[f64],
) -> Result<(Linearization, StateResidual), AnalysisError> {
    let n = system.n_coords();
    if n == 0 {
        return Err(AnalysisError::NoCoordinates);
    }
    for given in [q.len(), v.len()] {
        if given != n {
            return Err(AnalysisError::WrongLength { expected: n, found: given });
        }
    }
    if q.iter().chain(v).any(|x| !x.is_finite()) {
        return Err(AnalysisError::NonFiniteConfiguration { q: q.to_vec() });
    }
    let mass = eval_mass_matrix(system, q)?;
    let mut dfdq = vec![0.0; n * n];
    let mut dfdqd = vec![0.0; n * n];
    system.forcing_jacobians(q, v, &mut dfdq, &mut dfdqd);
    if dfdq.iter().chain(&dfdqd).any(|x| !x.is_finite()) {
        return Err(AnalysisError::NonFinite { kernel: "forcing Jacobians", q: q.to_vec() });
    }
    let residual = state_residual(system, q, v)?;
    let basis = system.allowed_directions(q)?;
    let mut stiffness = -DMatrix::from_row_slice(n, n, &dfdq);
    if basis.is_none() && residual.largest > 0.0 {
        stiffness += accelerating_mass(system, q, v, &mass)?;
    }
    let linearization =
        Linearization { q: q.to_vec(), mass, stiffness, damping: -DMatrix::from_row_slice(n, n, &dfdqd), basis };
    Ok((linearization, residual))
}

/// The term (∂M/∂q · q'') of K at a state that accelerates (q'' = M⁻¹F ≠ 0):
/// entry (a, c) is Σ_b ∂M_ab/∂q_c q_b''. Zero when the system cannot give ∂M/∂q.
fn accelerating_mass<S: MechanicalSystem + ?Sized>(
    system: &mut S,
    q: &[f64],
    v: &[f64],
    mass: &DMatrix<f64>,
) -> Result<DMatrix<f64>, AnalysisError> {
    let n = q.len();
    let mut forcing = vec![0.0; n];
    system.forcing(q, v, &mut forcing);
    let cholesky =
        eigen::checked_cholesky(mass).map_err(|_| AnalysisError::MassMatrixNotPositiveDefinite { q: q.to_vec() })?;
    let acceleration = cholesky.solve(&DVector::from_column_slice(&forcing));
    let mut derivatives = vec![0.0; n * n * n];
    if !system.mass_matrix_derivatives(q, &mut derivatives) {
        return Ok(DMatrix::zeros(n, n));
    }
    if derivatives.iter().chain(acceleration.iter()).any(|x| !x.is_finite()) {
        return Err(AnalysisError::NonFinite { kernel: "mass matrix derivatives", q: q.to_vec() });
    }
    Ok(DMatrix::from_fn(n, n, |a, c| (0..n).map(|b| derivatives[(a * n + b) * n + c] * acceleration[b]).sum()))
}

/// max |F(q, v)| and the tolerance for it: [`EQUILIBRIUM_TOLERANCE`](super::modes::EQUILIBRIUM_TOLERANCE)
/// times the largest force found one coordinate scale away from q in any
/// direction (or nearer, halving the distance, where the model is undefined that far).
///
/// # Errors
///
/// [`AnalysisError::NonFinite`] when F is not finite at the state.
pub fn state_residual<S: MechanicalSystem + ?Sized>(
    system: &mut S,
    q: &[f64],
    v: &[f64],
) -> Result<StateResidual, AnalysisError> {
    let n = q.len();
    let mut forcing = vec![0.0; n];
    system.forcing(q, v, &mut forcing);
    if forcing.iter().any(|x| !x.is_finite()) {
        return Err(AnalysisError::NonFinite { kernel: "forcing", q: q.to_vec() });
    }
    let largest = forcing.iter().fold(0.0_f64, |acc, f| acc.max(f.abs()));
    let mut characteristic = 0.0_f64;
    let mut probe = q.to_vec();
    for b in 0..n {
        for sign in [-1.0, 1.0] {
            let mut distance = coordinate_scale(system, b);
            for _ in 0..PROBE_HALVINGS {
                probe[b] = q[b] + sign * distance;
                system.forcing(&probe, v, &mut forcing);
                if forcing.iter().all(|x| x.is_finite()) {
                    characteristic = forcing.iter().fold(characteristic, |acc, f| acc.max(f.abs()));
                    break;
                }
                distance *= 0.5;
            }
        }
        probe[b] = q[b];
    }
    Ok(StateResidual { largest, tolerance: super::modes::EQUILIBRIUM_TOLERANCE * characteristic })
}

/// How many times a probe of [`state_residual`] moves halfway back towards q
/// when the model is undefined where it is.
const PROBE_HALVINGS: usize = 20;

/// The eigenvalues of K a = ω² M a, ascending, with those within the zero
/// threshold of the mode analysis set to exactly 0.
fn natural_omega_squared(linearization: &Linearization) -> Result<Vec<f64>, AnalysisError> {
    let generalized = eigen::generalized_symmetric_eigen(&linearization.stiffness, &linearization.mass)
        .map_err(|e| linearization.mass_error(e))?;
    let zero = super::stability::natural_zero_threshold(&generalized.eigenvalues);
    let mut values: Vec<f64> = generalized.eigenvalues.iter().map(|&l| if l.abs() <= zero { 0.0 } else { l }).collect();
    values.sort_by(f64::total_cmp);
    Ok(values)
}

/// The scale s of λ = ω²/s, found by scaling each parameter in turn by 2
/// (see the module documentation); `None` when there is none.
///
/// `evaluate(params)` returns M, K and the residual max |F| at the state for
/// those parameter values (or an error where they cannot be evaluated);
/// `params` are the current values and `balance` the residual tolerance at
/// the state.
pub fn frequency_scale(
    params: &[f64],
    tolerance: f64,
    mut evaluate: impl FnMut(&[f64]) -> Option<(DMatrix<f64>, DMatrix<f64>, f64)>,
) -> Option<FrequencyScale> {
    let (mass, stiffness, _) = evaluate(params)?;
    if mass.amax() == 0.0 || stiffness.amax() == 0.0 {
        return None;
    }
    let mut powers = Vec::new();
    let mut value = 1.0;
    for (i, &p) in params.iter().enumerate() {
        let mut scaled = params.to_vec();
        scaled[i] = 2.0 * p;
        let (m2, k2, residual) = evaluate(&scaled)?;
        if p == 0.0 {
            // A parameter at 0 cannot be scaled; it must not matter at all.
            if (&m2 - &mass).amax() > HOMOGENEITY_TOLERANCE * mass.amax()
                || (&k2 - &stiffness).amax() > HOMOGENEITY_TOLERANCE * stiffness.amax()
            {
                return None;
            }
            continue;
        }
        // Scaling a parameter must leave the state balanced (twice the tolerance allows for round-off).
        if residual.is_nan() || residual > 2.0 * tolerance.max(0.0) {
            return None;
        }
        let d_m = homogeneity_degree(&mass, &m2)?;
        let d_k = homogeneity_degree(&stiffness, &k2)?;
        let power = d_k - d_m;
        if power != 0 {
            powers.push((i, power));
            value *= p.powi(power);
        }
    }
    (!powers.is_empty() && value.is_finite() && value > 0.0).then_some(FrequencyScale { powers, value })
}

/// The integer d with `scaled` = 2^d `original` entrywise, if there is one.
fn homogeneity_degree(original: &DMatrix<f64>, scaled: &DMatrix<f64>) -> Option<i32> {
    let size = original.amax();
    let ratio = scaled.amax() / size;
    if !(ratio.is_finite() && ratio > 0.0) {
        return None;
    }
    let d = ratio.log2().round();
    if d.abs() > f64::from(MAX_DEGREE) {
        return None;
    }
    let factor = 2.0_f64.powi(d as i32);
    let mismatch = (scaled - original * factor).amax();
    (mismatch <= HOMOGENEITY_TOLERANCE * size * factor).then_some(d as i32)
}

/// The normal coordinates and amplitudes of the deviation (δq, δq') in the
/// modes (see the module documentation), with the mass matrix of the system
/// at the equilibrium for natural modes.
///
/// # Errors
///
/// [`AnalysisError::NonFinite`] when the mass matrix is not finite there.
pub fn modal_decomposition<S: MechanicalSystem + ?Sized>(
    system: &mut S,
    modes: &NormalModes,
    deviation: Vec<f64>,
    velocity_deviation: Vec<f64>,
) -> Result<ModalDecomposition, AnalysisError> {
    if modes.method != LinearMethod::Natural {
        return state_space_decomposition(modes, deviation, velocity_deviation);
    }
    let mass = eval_mass_matrix(system, &modes.equilibrium)?;
    let n = mass.nrows();
    if deviation.len() != n || velocity_deviation.len() != n {
        return Err(AnalysisError::WrongLength { expected: n, found: deviation.len() });
    }
    let dq = DVector::from_column_slice(&deviation);
    let dv = DVector::from_column_slice(&velocity_deviation);
    let (mdq, mdv) = (&mass * &dq, &mass * &dv);
    let (mut rebuilt_q, mut rebuilt_v) = (DVector::zeros(n), DVector::zeros(n));
    let mut amplitudes = Vec::with_capacity(modes.modes.len());
    for mode in &modes.modes {
        let u = DVector::from_column_slice(&mode.mass_normalized);
        let (eta, rate) = (u.dot(&mdq), u.dot(&mdv));
        rebuilt_q += &u * eta;
        rebuilt_v += &u * rate;
        let (amplitude, phase) = match mode.kind {
            ModeKind::Oscillation => {
                let quadrature = rate / mode.omega;
                (Some(eta.hypot(quadrature)), Some(quadrature.atan2(eta)))
            }
            ModeKind::ZeroFrequency => (None, None),
        };
        amplitudes.push(ModalAmplitude { coordinate: eta, velocity: rate, amplitude, phase });
    }
    let unexplained = ((dq - rebuilt_q).amax(), (dv - rebuilt_v).amax());
    Ok(ModalDecomposition { deviation, velocity_deviation, amplitudes, non_oscillating: Vec::new(), unexplained })
}

/// The deviation (δq, δq') as a sum of the modes' motions when they are not
/// natural (gyroscopic or damped; see the module documentation): the real
/// coefficients of x₀ = Σ_k 2 Re(c_k v_k) + Σ_r d_r w_r over the state-space
/// eigenvectors v_k = (u_k, λ_k u_k), u_k = shape + i·quadrature, of the
/// oscillating modes (a zero mode: (u, 0) and (0, u)) and w_r = (r, μ_r r)
/// of the non-oscillating ones, by least squares.
///
/// # Errors
///
/// [`AnalysisError::WrongLength`] for a deviation of the wrong length.
fn state_space_decomposition(
    modes: &NormalModes,
    deviation: Vec<f64>,
    velocity_deviation: Vec<f64>,
) -> Result<ModalDecomposition, AnalysisError> {
    let n = modes.equilibrium.len();
    if deviation.len() != n || velocity_deviation.len() != n {
        return Err(AnalysisError::WrongLength { expected: n, found: deviation.len() });
    }
    // Columns: two per mode, one per non-oscillating motion.
    let mut columns: Vec<DVector<f64>> = Vec::new();
    for mode in &modes.modes {
        let (lambda_re, lambda_im) = (-mode.damping_rate, mode.omega);
        let column = |f: &dyn Fn(f64, f64) -> (f64, f64)| {
            let mut c = DVector::zeros(2 * n);
            for a in 0..n {
                let (q, v) = f(mode.shape[a], mode.quadrature[a]);
                c[a] = q;
                c[n + a] = v;
            }
            c
        };
        match mode.kind {
            ModeKind::Oscillation => {
                // 2 Re(c v) = 2 Re c · Re v − 2 Im c · Im v, with λu = (λr ur − λi ui) + i(λr ui + λi ur).
                columns.push(column(&|ur, ui| (2.0 * ur, 2.0 * (lambda_re * ur - lambda_im * ui))));
                columns.push(column(&|ur, ui| (-2.0 * ui, -2.0 * (lambda_re * ui + lambda_im * ur))));
            }
            ModeKind::ZeroFrequency => {
                columns.push(column(&|ur, _| (ur, 0.0)));
                columns.push(column(&|ur, _| (0.0, ur)));
            }
        }
    }
    for real in &modes.real_modes {
        let mut c = DVector::zeros(2 * n);
        for a in 0..n {
            c[a] = real.shape[a];
            c[n + a] = real.exponent * real.shape[a];
        }
        columns.push(c);
    }
    let x0 = DVector::from_iterator(2 * n, deviation.iter().chain(&velocity_deviation).copied());
    let coefficients = if columns.is_empty() {
        DVector::zeros(0)
    } else {
        let basis = DMatrix::from_columns(&columns);
        basis.svd(true, true).solve(&x0, 1e-12).unwrap_or_else(|_| DVector::zeros(columns.len()))
    };
    let rebuilt = columns.iter().zip(coefficients.iter()).fold(DVector::zeros(2 * n), |acc, (c, &k)| acc + c * k);
    let left = &x0 - rebuilt;
    let unexplained = (left.rows(0, n).amax(), left.rows(n, n).amax());
    let mut amplitudes = Vec::with_capacity(modes.modes.len());
    for (k, mode) in modes.modes.iter().enumerate() {
        let (a, b) = (coefficients[2 * k], coefficients[2 * k + 1]);
        amplitudes.push(match mode.kind {
            // On the largest component (u = 1 there): 2 Re(c e^{λt}) = A e^{−γt} cos(ωt − φ).
            ModeKind::Oscillation => ModalAmplitude {
                coordinate: 2.0 * a,
                velocity: 2.0 * (-mode.damping_rate * a - mode.omega * b),
                amplitude: Some(2.0 * a.hypot(b)),
                phase: Some(-b.atan2(a)),
            },
            ModeKind::ZeroFrequency => ModalAmplitude { coordinate: a, velocity: b, amplitude: None, phase: None },
        });
    }
    let non_oscillating = coefficients.iter().skip(2 * modes.modes.len()).copied().collect();
    Ok(ModalDecomposition { deviation, velocity_deviation, amplitudes, non_oscillating, unexplained })
}
