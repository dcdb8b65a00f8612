//! Two-stage Gauss–Legendre collocation: implicit, symplectic, A-stable,
//! order four.
//!
//! The stage increments `Z_i = h Σ_j a_ij f(t + c_j h, y + Z_j)` are solved
//! by fixed-point iteration until they stop changing to machine precision.
//! The starting guess extrapolates the previous step's collocation polynomial
//! to the new stage times; each iteration gains about `-log10(h ω / √12)`
//! digits, so at `h ω ≈ 0.1` a step takes about ten iterations (twenty
//! evaluations). An iteration whose change grows well past its smallest
//! value, or that has not converged after [`MAX_ITERATIONS`], stops the run
//! with [`StopReason::NotConverged`](super::StopReason::NotConverged): the
//! step is then too large for functional iteration (the spectral radius of
//! `h A ⊗ ∂f/∂y` reaches one) or the problem too stiff, and continuing would
//! silently lose the method's symplecticity.

use super::fixed::{FixedStepper, StepIo};
use super::{Run, StepFailure, first_non_finite};

/// `√3 / 6`.
const SQRT3_6: f64 = 0.288_675_134_594_812_9;
/// The nodes `c_i = 1/2 ∓ √3/6`.
const C: [f64; 2] = [0.5 - SQRT3_6, 0.5 + SQRT3_6];
/// The collocation matrix `a_ij = ∫_0^{c_i} ℓ_j`.
const A: [[f64; 2]; 2] = [[0.25, 0.25 - SQRT3_6], [0.25 + SQRT3_6, 0.25]];
/// The weights `b_j = ∫_0^1 ℓ_j`.
const B: [f64; 2] = [0.5, 0.5];

/// The most fixed-point iterations per step.
pub(super) const MAX_ITERATIONS: usize = 100;
/// The change in the stage increments, relative to the state, below which
/// the iteration has converged.
const CONVERGED: f64 = f64::EPSILON;
/// A change this small that no longer decreases is rounding noise: the
/// iteration has converged as far as floating point allows.
const ROUNDING_NOISE: f64 = 100.0 * f64::EPSILON;
/// Iterations after which a growing change means divergence.
const DIVERGENCE_GRACE: usize = 3;
/// How far the change may grow above the smallest change so far before the
/// iteration counts as diverging. The change is not monotone even when the
/// iteration converges: for `q'' = -q` it updates positions and velocities
/// on alternate iterations, and when one of them is near zero (a momentum
/// starting at rest) its relative change alone can jump by more than this
/// factor, so divergence needs two consecutive iterations above the bound.
const DIVERGENCE_GROWTH: f64 = 10.0;

/// The work buffers and the previous step's stages.
pub(super) struct Gauss4 {
    /// The stage derivatives `K_j = f(t + c_j h, y + Z_j)`, flat; after a step
    /// they hold that step's converged stages.
    k: Vec<f64>,
    /// The stage increments `Z_i`, flat.
    z: Vec<f64>,
    /// The state at which a stage is evaluated.
    stage_y: Vec<f64>,
    /// The size of the previous step, or `None` before the first step.
    previous_h: Option<f64>,
    /// The absolute floor of the convergence test (the run's `atol`).
    atol: f64,
}

impl Gauss4 {
    /// Buffers for a state of dimension `n`.
    pub(super) fn new(n: usize, atol: f64) -> Self {
        Self { k: vec![0.0; 2 * n], z: vec![0.0; 2 * n], stage_y: vec![0.0; n], previous_h: None, atol }
    }

    /// Sets `z` to the starting guess for a step of size `h`.
    fn initial_guess(&mut self, h: f64) {
        let n = self.stage_y.len();
        let Some(h_prev) = self.previous_h else {
            self.z.fill(0.0);
            return;
        };
        // The previous collocation polynomial is u(θ) = y_prev + h_prev Σ_j L_j(θ) K_j
        // with L_j(θ) = ∫_0^θ ℓ_j; the new stage times are θ_i = 1 + c_i h / h_prev.
        let ratio = h / h_prev;
        for (i, c_i) in C.iter().enumerate() {
            let theta = 1.0 + c_i * ratio;
            let weights = [lagrange_integral(0, theta) - B[0], lagrange_integral(1, theta) - B[1]];
            for m in 0..n {
                self.z[i * n + m] = h_prev * (weights[0] * self.k[m] + weights[1] * self.k[n + m]);
            }
        }
    }
}

/// `L_j(θ) = ∫_0^θ ℓ_j(s) ds` for the Lagrange basis `ℓ_j` on the nodes `C`.
fn lagrange_integral(j: usize, theta: f64) -> f64 {
    let other = C[1 - j];
    (0.5 * theta * theta - other * theta) / (C[j] - other)
}

impl FixedStepper for Gauss4 {
    fn uses_derivatives(&self) -> bool {
        false
    }

    fn step(&mut self, run: &mut Run<'_>, t: f64, h: f64, io: StepIo<'_>) -> Result<(), StepFailure> {
        let StepIo { y, y_new, .. } = io;
        let n = y.len();
        self.initial_guess(h);
        let mut smallest_change = f64::INFINITY;
        let mut growing = 0;
        let mut converged = false;
        for iteration in 1..=MAX_ITERATIONS {
            for (s, c_s) in C.iter().enumerate() {
                let z_s = &self.z[s * n..(s + 1) * n];
                for ((stage_y, y_m), z_m) in self.stage_y.iter_mut().zip(y).zip(z_s) {
                    *stage_y = y_m + z_m;
                }
                let k_s = &mut self.k[s * n..(s + 1) * n];
                run.rhs.eval(t + c_s * h, &self.stage_y, k_s)?;
                if let Some(component) = first_non_finite(k_s) {
                    return Err(StepFailure::NonFinite { component });
                }
            }
            let mut change: f64 = 0.0;
            for (s, a_s) in A.iter().enumerate() {
                let z_s = &mut self.z[s * n..(s + 1) * n];
                for (m, (z_m, y_m)) in z_s.iter_mut().zip(y).enumerate() {
                    let z_new = h * (a_s[0] * self.k[m] + a_s[1] * self.k[n + m]);
                    let scale = y_m.abs().max((y_m + z_new).abs()) + self.atol;
                    change = change.max((z_new - *z_m).abs() / scale);
                    *z_m = z_new;
                }
            }
            if change <= CONVERGED || (change <= ROUNDING_NOISE && change >= smallest_change) {
                converged = true;
                break;
            }
            growing = if change > DIVERGENCE_GROWTH * smallest_change { growing + 1 } else { 0 };
            let diverging = iteration > DIVERGENCE_GRACE && growing >= 2;
            if diverging || !change.is_finite() {
                return Err(StepFailure::NotConverged { iterations: iteration });
            }
            smallest_change = smallest_change.min(change);
        }
        if !converged {
            return Err(StepFailure::NotConverged { iterations: MAX_ITERATIONS });
        }
        for m in 0..n {
            y_new[m] = y[m] + h * (B[0] * self.k[m] + B[1] * self.k[n + m]);
        }
        self.previous_h = Some(h);
        Ok(())
    }
}
