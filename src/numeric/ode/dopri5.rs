//! The Dormand–Prince 5(4) pair with Shampine's fourth-order dense output,
//! as in Hairer's DOPRI5.
//!
//! A step has seven stages; the seventh is `f(t + h, y_new)`, which is the
//! next step's first (FSAL), so a step costs six evaluations whether it is
//! accepted or rejected, and the dense output costs none.

use super::adaptive::{Controller, EmbeddedPair, Tolerance};
use super::{Rhs, StepFailure, check_finite, stage_state};

/// The nodes `c_s`.
pub(super) const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];

/// The coefficients `a_sj` of each stage as `(j, a_sj)`; the seventh row is
/// the fifth-order weights.
pub(super) const A: [&[(usize, f64)]; 7] = [
    &[],
    &[(0, 0.2)],
    &[(0, 3.0 / 40.0), (1, 9.0 / 40.0)],
    &[(0, 44.0 / 45.0), (1, -56.0 / 15.0), (2, 32.0 / 9.0)],
    &[(0, 19372.0 / 6561.0), (1, -25360.0 / 2187.0), (2, 64448.0 / 6561.0), (3, -212.0 / 729.0)],
    &[(0, 9017.0 / 3168.0), (1, -355.0 / 33.0), (2, 46732.0 / 5247.0), (3, 49.0 / 176.0), (4, -5103.0 / 18656.0)],
    B,
];

/// The fifth-order weights, `y_new = y + h Σ b_j k_j`.
pub(super) const B: &[(usize, f64)] =
    &[(0, 35.0 / 384.0), (2, 500.0 / 1113.0), (3, 125.0 / 192.0), (4, -2187.0 / 6784.0), (5, 11.0 / 84.0)];

/// The error weights (fifth minus fourth order), `err = h Σ e_j k_j`.
pub(super) const E: &[(usize, f64)] = &[
    (0, 71.0 / 57600.0),
    (2, -71.0 / 16695.0),
    (3, 71.0 / 1920.0),
    (4, -17253.0 / 339200.0),
    (5, 22.0 / 525.0),
    (6, -1.0 / 40.0),
];

/// Shampine's dense-output weights (Hairer's `d1 … d7`).
pub(super) const D: &[(usize, f64)] = &[
    (0, -12715105075.0 / 11282082432.0),
    (2, 87487479700.0 / 32700410799.0),
    (3, -10690763975.0 / 1880347072.0),
    (4, 701980252875.0 / 199316789632.0),
    (5, -1453857185.0 / 822651844.0),
    (6, 69997945.0 / 29380423.0),
];

/// The work buffers of DOPRI5.
pub(super) struct Dopri5 {
    /// The seven stages, flat; stage 0 is `f(t, y)`, stage 6 `f(t + h, y_new)`.
    k: Vec<f64>,
    /// The state at which a stage is evaluated.
    stage_y: Vec<f64>,
    /// The five dense-output coefficient vectors of the last accepted step.
    cont: Vec<f64>,
}

impl Dopri5 {
    /// Buffers for a state of dimension `n`.
    pub(super) fn new(n: usize) -> Self {
        Self { k: vec![0.0; 7 * n], stage_y: vec![0.0; n], cont: vec![0.0; 5 * n] }
    }
}

impl EmbeddedPair for Dopri5 {
    const CONTROLLER: Controller =
        Controller { safety: 0.9, min_factor: 0.2, max_factor: 10.0, beta: 0.04, exponent: 0.2 - 0.04 * 0.75 };
    const ORDER: i32 = 5;

    fn f_start(&mut self) -> &mut [f64] {
        let n = self.stage_y.len();
        &mut self.k[..n]
    }

    fn attempt(
        &mut self,
        rhs: &mut Rhs<'_>,
        [t, h]: [f64; 2],
        y: &[f64],
        y_new: &mut [f64],
        tolerance: Tolerance,
    ) -> Result<f64, StepFailure> {
        let n = y.len();
        for s in 1..6 {
            stage_state(y, h, &self.k, A[s], &mut self.stage_y);
            rhs.eval(t + C[s] * h, &self.stage_y, &mut self.k[s * n..(s + 1) * n])?;
        }
        stage_state(y, h, &self.k, B, y_new);
        check_finite(y_new)?;
        rhs.eval(t + h, y_new, &mut self.k[6 * n..])?;

        let mut sum = 0.0;
        for i in 0..n {
            let error: f64 = h * E.iter().map(|&(j, e)| e * self.k[j * n + i]).sum::<f64>();
            sum += (error / tolerance.scale(y[i], y_new[i])).powi(2);
        }
        let err = (sum / n as f64).sqrt();
        if err.is_finite() { Ok(err) } else { Err(first_non_finite_stage(&self.k, n)) }
    }

    fn accept(&mut self, _rhs: &mut Rhs<'_>, _t_new: f64, _y_new: &[f64]) -> Result<(), StepFailure> {
        // The last stage already is f(t + h, y_new).
        Ok(())
    }

    fn refresh_end(&mut self, rhs: &mut Rhs<'_>, t_new: f64, y_new: &[f64]) -> Result<(), StepFailure> {
        let n = y_new.len();
        rhs.eval(t_new, y_new, &mut self.k[6 * n..])
    }

    fn prepare_dense(
        &mut self,
        _rhs: &mut Rhs<'_>,
        [_t, h]: [f64; 2],
        y: &[f64],
        y_new: &[f64],
    ) -> Result<(), StepFailure> {
        let n = y.len();
        let (k1, k7) = (&self.k[..n], &self.k[6 * n..]);
        for i in 0..n {
            let y_diff = y_new[i] - y[i];
            let bspl = h * k1[i] - y_diff;
            self.cont[i] = y[i];
            self.cont[n + i] = y_diff;
            self.cont[2 * n + i] = bspl;
            self.cont[3 * n + i] = y_diff - h * k7[i] - bspl;
            self.cont[4 * n + i] = h * D.iter().map(|&(j, d)| d * self.k[j * n + i]).sum::<f64>();
        }
        Ok(())
    }

    fn dense(&self, theta: f64, out: &mut [f64]) {
        let n = out.len();
        let theta1 = 1.0 - theta;
        let c = |r: usize, i: usize| self.cont[r * n + i];
        for (i, out_i) in out.iter_mut().enumerate() {
            *out_i = c(0, i) + theta * (c(1, i) + theta1 * (c(2, i) + theta * (c(3, i) + theta1 * c(4, i))));
        }
    }

    fn advance(&mut self) {
        let n = self.stage_y.len();
        self.k.copy_within(6 * n.., 0);
    }
}

/// The non-finite failure for a step whose error estimate is not finite:
/// the first non-finite component among the stages, or 0 if the overflow
/// happened only in the estimate itself.
pub(super) fn first_non_finite_stage(k: &[f64], n: usize) -> StepFailure {
    let position = k.iter().position(|value| !value.is_finite()).unwrap_or(0);
    StepFailure::NonFinite { component: position % n.max(1) }
}
