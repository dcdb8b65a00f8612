//! Störmer–Verlet in kick–drift–kick form: symplectic, time-reversible,
//! order two.
//!
//! It integrates `y = [q; v]` with `q' = v` and `v' = a(t, q)`, taking `a`
//! from the second half of the right-hand side; the accelerations must not
//! depend on `v` (the right-hand side is called with the half-step velocity).
//! One step is
//!
//! ```text
//! v½ = v + h/2 a(t, q);   q₁ = q + h v½;   v₁ = v½ + h/2 a(t + h, q₁)
//! ```
//!
//! and costs one evaluation, since `a(t + h, q₁)` is the next step's first
//! kick.

use super::fixed::{FixedStepper, StepIo};
use super::{Run, StepFailure, check_finite};

/// Störmer–Verlet needs no buffers beyond the driver's.
pub(super) struct Verlet {
    /// The number of coordinates (half the state dimension).
    n_coords: usize,
}

impl Verlet {
    /// The method for a state of (even) dimension `dim`.
    pub(super) fn new(dim: usize) -> Self {
        debug_assert!(dim.is_multiple_of(2), "validated by integrate");
        Self { n_coords: dim / 2 }
    }
}

impl FixedStepper for Verlet {
    fn uses_derivatives(&self) -> bool {
        true
    }

    fn step(&mut self, run: &mut Run<'_>, t: f64, h: f64, io: StepIo<'_>) -> Result<(), StepFailure> {
        let StepIo { y, f, y_new, f_new } = io;
        let n = self.n_coords;
        let (q, v) = y.split_at(n);
        let accel = &f[n..];
        {
            let (q_new, v_half) = y_new.split_at_mut(n);
            for i in 0..n {
                v_half[i] = v[i] + 0.5 * h * accel[i];
                q_new[i] = q[i] + h * v_half[i];
            }
        }
        check_finite(y_new)?;
        run.rhs.eval(t + h, y_new, f_new)?;
        let (q_rate, accel_new) = f_new.split_at_mut(n);
        let v_new = &mut y_new[n..];
        for (v, a) in v_new.iter_mut().zip(accel_new.iter()) {
            *v += 0.5 * h * a;
        }
        q_rate.copy_from_slice(v_new);
        Ok(())
    }
}
