//! The classical fourth-order Runge–Kutta method with a fixed step.
//!
//! Each step costs four right-hand-side evaluations: three inside the step
//! and one at its end, which is the next step's first stage and the end
//! derivative the Hermite dense output needs.

use super::fixed::{FixedStepper, StepIo};
use super::{Run, StepFailure, check_finite, stage_state};

/// The work buffers of RK4.
pub(super) struct Rk4 {
    /// The stages k2, k3, k4, stored flat (k1 is the step's `f`).
    k: Vec<f64>,
    /// The state at which a stage is evaluated.
    stage_y: Vec<f64>,
}

impl Rk4 {
    /// Buffers for a state of dimension `n`.
    pub(super) fn new(n: usize) -> Self {
        Self { k: vec![0.0; 3 * n], stage_y: vec![0.0; n] }
    }
}

impl FixedStepper for Rk4 {
    fn uses_derivatives(&self) -> bool {
        true
    }

    fn step(&mut self, run: &mut Run<'_>, t: f64, h: f64, io: StepIo<'_>) -> Result<(), StepFailure> {
        let StepIo { y, f, y_new, f_new } = io;
        let n = y.len();
        let (k2, rest) = self.k.split_at_mut(n);
        let (k3, k4) = rest.split_at_mut(n);

        stage_state(y, 0.5 * h, f, &[(0, 1.0)], &mut self.stage_y);
        run.rhs.eval(t + 0.5 * h, &self.stage_y, k2)?;
        stage_state(y, 0.5 * h, k2, &[(0, 1.0)], &mut self.stage_y);
        run.rhs.eval(t + 0.5 * h, &self.stage_y, k3)?;
        stage_state(y, h, k3, &[(0, 1.0)], &mut self.stage_y);
        run.rhs.eval(t + h, &self.stage_y, k4)?;

        for i in 0..n {
            y_new[i] = y[i] + h / 6.0 * (f[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        check_finite(y_new)?;
        run.rhs.eval(t + h, y_new, f_new)
    }
}
