//! The Dormand–Prince 8(5,3) pair with its seventh-order dense output, as in
//! Hairer's DOP853.
//!
//! A trial step costs eleven evaluations (stages 2 to 12; the first is the
//! previous step's `f(t + h, y_new)`), and an accepted step one more for
//! `f(t + h, y_new)`. The error estimate combines the fifth- and third-order
//! embedded solutions as Hairer does,
//! `err = |h| ‖e5‖² / sqrt(n (‖e5‖² + 0.01 ‖e3‖²))` in the scaled norm.
//! The dense output needs three extra stages; they are evaluated only for
//! steps that contain a sample, and counted.

use super::adaptive::{Controller, EmbeddedPair, Tolerance};
use super::dop853_tableau::{A, B, BHH, C, D, ER};
use super::dopri5::first_non_finite_stage;
use super::{Rhs, StepFailure, check_finite, combine_stages_in, stage_state_in};

/// The number of stored stages: twelve per step, `f(t + h, y_new)`, and the
/// three extra stages of the dense output.
const N_STAGES: usize = 16;
/// The index of the stage `f(t + h, y_new)`.
const END_STAGE: usize = 12;

/// The work buffers of DOP853, for states of dimension `DIM` (`0`: any).
///
/// A fixed `DIM` changes nothing in the arithmetic: it lets the compiler
/// unroll the loops over the state, which at dimension 4 or 10 cost more
/// than the arithmetic in them.
pub(super) struct Dop853<const DIM: usize> {
    /// The sixteen stages, flat (see [`super::dop853_tableau`] for the
    /// numbering).
    k: Vec<f64>,
    /// `Σ b_j k_j` of the last trial step.
    increment: Vec<f64>,
    /// `Σ bhh_j k_j` and `Σ er_j k_j` of the last trial step (for the
    /// third- and fifth-order error estimates).
    error_sums: [Vec<f64>; 2],
    /// The state at which a stage is evaluated.
    stage_y: Vec<f64>,
    /// The eight dense-output coefficient vectors of the last accepted step.
    cont: Vec<f64>,
}

impl<const DIM: usize> Dop853<DIM> {
    /// Buffers for a state of dimension `n` (which is `DIM` unless `DIM` is 0).
    pub(super) fn new(n: usize) -> Self {
        debug_assert!(DIM == 0 || DIM == n, "Dop853::<{DIM}> for dimension {n}");
        Self {
            k: vec![0.0; N_STAGES * n],
            increment: vec![0.0; n],
            error_sums: [vec![0.0; n], vec![0.0; n]],
            stage_y: vec![0.0; n],
            cont: vec![0.0; 8 * n],
        }
    }

    /// The dimension of the state.
    fn dim(&self) -> usize {
        if DIM == 0 { self.stage_y.len() } else { DIM }
    }

    /// Evaluates stage `s` of a step of size `h` from `(t, y)`.
    #[inline(always)]
    fn eval_stage(&mut self, rhs: &mut Rhs<'_>, s: usize, [t, h]: [f64; 2], y: &[f64]) -> Result<(), StepFailure> {
        let n = self.dim();
        stage_state_in::<DIM>(y, h, &self.k, A[s], &mut self.stage_y);
        rhs.eval(t + C[s] * h, &self.stage_y, &mut self.k[s * n..(s + 1) * n])
    }

    /// [`Dop853::eval_stage`] for a stage known at compile time, whose
    /// coefficients the compiler then folds into straight-line code.
    fn stage<const S: usize>(&mut self, rhs: &mut Rhs<'_>, t_h: [f64; 2], y: &[f64]) -> Result<(), StepFailure> {
        self.eval_stage(rhs, S, t_h, y)
    }

    /// `Σ_j w_j k_j[i]` over the stages named in `weights`.
    fn combine(&self, weights: &[(usize, f64)], i: usize) -> f64 {
        let n = self.dim();
        weights.iter().map(|&(j, w)| w * self.k[j * n + i]).sum()
    }
}

impl<const DIM: usize> EmbeddedPair for Dop853<DIM> {
    const CONTROLLER: Controller =
        Controller { safety: 0.9, min_factor: 0.333, max_factor: 6.0, beta: 0.0, exponent: 1.0 / 8.0 };
    const ORDER: i32 = 8;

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
        let n = self.dim();
        const { assert!(END_STAGE == 12) };
        self.stage::<1>(rhs, [t, h], y)?;
        self.stage::<2>(rhs, [t, h], y)?;
        self.stage::<3>(rhs, [t, h], y)?;
        self.stage::<4>(rhs, [t, h], y)?;
        self.stage::<5>(rhs, [t, h], y)?;
        self.stage::<6>(rhs, [t, h], y)?;
        self.stage::<7>(rhs, [t, h], y)?;
        self.stage::<8>(rhs, [t, h], y)?;
        self.stage::<9>(rhs, [t, h], y)?;
        self.stage::<10>(rhs, [t, h], y)?;
        self.stage::<11>(rhs, [t, h], y)?;
        let (mut err5, mut err3) = (0.0, 0.0);
        combine_stages_in::<DIM>(&self.k, B, &mut self.increment);
        let [bhh, er] = &mut self.error_sums;
        combine_stages_in::<DIM>(&self.k, BHH, bhh);
        combine_stages_in::<DIM>(&self.k, ER, er);
        for i in 0..n {
            let increment = self.increment[i];
            y_new[i] = y[i] + h * increment;
            let scale = tolerance.scale(y[i], y_new[i]);
            err3 += ((increment - bhh[i]) / scale).powi(2);
            err5 += (er[i] / scale).powi(2);
        }
        check_finite(y_new)?;
        let denominator = err5 + 0.01 * err3;
        let denominator = if denominator > 0.0 { denominator } else { 1.0 };
        // Divided by the root (not times the root of the reciprocal): for a
        // state that barely moves (sticking, err5 and err3 subnormal), the
        // reciprocal overflows.
        let err = h.abs() * err5 / (n as f64 * denominator).sqrt();
        if err.is_finite() { Ok(err) } else { Err(first_non_finite_stage(&self.k[..END_STAGE * n], n)) }
    }

    fn accept(&mut self, rhs: &mut Rhs<'_>, t_new: f64, y_new: &[f64]) -> Result<(), StepFailure> {
        let n = y_new.len();
        rhs.eval(t_new, y_new, &mut self.k[END_STAGE * n..(END_STAGE + 1) * n])
    }

    fn refresh_end(&mut self, _rhs: &mut Rhs<'_>, _t_new: f64, _y_new: &[f64]) -> Result<(), StepFailure> {
        // `accept` evaluates f(t_new, y_new) at the state it is given.
        Ok(())
    }

    fn prepare_dense(
        &mut self,
        rhs: &mut Rhs<'_>,
        [t, h]: [f64; 2],
        y: &[f64],
        y_new: &[f64],
    ) -> Result<(), StepFailure> {
        let n = y.len();
        for s in END_STAGE + 1..N_STAGES {
            self.eval_stage(rhs, s, [t, h], y)?;
        }
        for i in 0..n {
            let y_diff = y_new[i] - y[i];
            let bspl = h * self.k[i] - y_diff;
            self.cont[i] = y[i];
            self.cont[n + i] = y_diff;
            self.cont[2 * n + i] = bspl;
            self.cont[3 * n + i] = y_diff - h * self.k[END_STAGE * n + i] - bspl;
            for (r, weights) in D.iter().enumerate() {
                self.cont[(4 + r) * n + i] = h * self.combine(weights, i);
            }
        }
        Ok(())
    }

    fn dense(&self, theta: f64, out: &mut [f64]) {
        let n = out.len();
        let theta1 = 1.0 - theta;
        let c = |r: usize, i: usize| self.cont[r * n + i];
        for (i, out_i) in out.iter_mut().enumerate() {
            let high = c(4, i) + theta * (c(5, i) + theta1 * (c(6, i) + theta * c(7, i)));
            *out_i = c(0, i) + theta * (c(1, i) + theta1 * (c(2, i) + theta * (c(3, i) + theta1 * high)));
        }
    }

    fn advance(&mut self) {
        let n = self.stage_y.len();
        self.k.copy_within(END_STAGE * n..(END_STAGE + 1) * n, 0);
    }

    fn end_derivatives(&self) -> Option<[&[f64]; 2]> {
        // Dense output costs three more stages; the step's ends are known.
        let n = self.stage_y.len();
        Some([&self.k[..n], &self.k[END_STAGE * n..(END_STAGE + 1) * n]])
    }
}
