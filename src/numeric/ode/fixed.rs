//! The driver shared by the fixed-step methods (RK4, Störmer–Verlet, Gauss4).
//!
//! The step `h` is [`Options::step`](super::Options::step), else `dt`, else
//! a thousandth of the interval. Step `i` ends at `t0 + i h` (computed by
//! multiplication, so times do not drift), and the last step is shortened to
//! end exactly at `t_end`. When `(t_end - t0) / h` is an integer up to
//! rounding, no sliver of a step is left at the end.
//!
//! Samples inside a step come from the cubic Hermite interpolant of the
//! states and derivatives at the step's ends. A method that does not compute
//! the derivative at the end of its step (Gauss4) gets it evaluated here, and
//! only for steps that contain a sample.

use super::dense::{HermiteEnds, hermite};
use super::{Run, StepFailure, StopReason, check_finite};

/// One fixed-step method.
pub(super) trait FixedStepper {
    /// Whether [`FixedStepper::step`] reads `f = f(t, y)` and writes
    /// `f_new = f(t + h, y_new)`. Otherwise `f` may be stale and `f_new` is
    /// left alone.
    fn uses_derivatives(&self) -> bool;

    /// Advances `(t, y)` by `h` into `y_new`.
    ///
    /// A method that evaluates the right-hand side at `y_new` must check that
    /// `y_new` is finite first.
    fn step(&mut self, run: &mut Run<'_>, t: f64, h: f64, io: StepIo<'_>) -> Result<(), StepFailure>;
}

/// The buffers of one fixed step.
pub(super) struct StepIo<'a> {
    /// The state at the start of the step.
    pub(super) y: &'a [f64],
    /// The derivative at the start (valid when the method uses derivatives).
    pub(super) f: &'a [f64],
    /// The state at the end of the step, written by the method.
    pub(super) y_new: &'a mut [f64],
    /// The derivative at the end, written by a method that uses derivatives.
    pub(super) f_new: &'a mut [f64],
}

/// Runs a fixed-step method from `y0` to the end of the interval.
pub(super) fn run(run: &mut Run<'_>, stepper: &mut dyn FixedStepper, y0: &[f64]) -> StopReason {
    let options = run.options;
    let (t0, t_end) = (options.t0, options.t_end);
    let h = options.step.or(options.dt).unwrap_or((t_end - t0) / 1000.0);
    let n_steps = step_count(t_end - t0, h);

    let n = y0.len();
    let mut y = y0.to_vec();
    let mut y_new = vec![0.0; n];
    let mut f = vec![0.0; n];
    let mut f_new = vec![0.0; n];
    let mut f_valid = false;
    if stepper.uses_derivatives() {
        if let Err(failure) = run.rhs.eval(t0, &y, &mut f) {
            return run.stop_early(t0, &y, failure.stop_at(t0));
        }
        f_valid = true;
    }

    let mut t = t0;
    for i in 1..=n_steps {
        if run.steps >= options.max_steps {
            return run.stop_early(t, &y, StopReason::TooManySteps { t });
        }
        // A projected state needs its derivative afresh.
        if stepper.uses_derivatives() && !f_valid {
            if let Err(failure) = run.rhs.eval(t, &y, &mut f) {
                return run.stop_early(t, &y, failure.stop_at(t));
            }
            f_valid = true;
        }
        let at_end = i == n_steps;
        let t_new = if at_end { t_end } else { t0 + i as f64 * h };
        let h_i = t_new - t;
        let io = StepIo { y: &y, f: &f, y_new: &mut y_new, f_new: &mut f_new };
        let mut result = stepper.step(run, t, h_i, io).and_then(|()| check_finite(&y_new));
        let mut f_new_valid = stepper.uses_derivatives();
        if result.is_ok() {
            match run.rhs.project(t_new, &mut y_new) {
                Ok(true) => f_new_valid = false,
                Ok(false) => {}
                Err(failure) => result = Err(failure),
            }
        }
        let mut event = None;
        if result.is_ok() && run.events.is_some() {
            let states = [y.as_slice(), y_new.as_slice()];
            let derivatives = [f.as_mut_slice(), f_new.as_mut_slice()];
            match watch_events(run, [t, t_new], states, derivatives, [&mut f_valid, &mut f_new_valid]) {
                Ok(stop) => event = stop,
                Err(failure) => result = Err(failure),
            }
        }
        if result.is_ok() && event.is_none() && run.recorder.wants_dense(t_new) {
            let states = [y.as_slice(), y_new.as_slice()];
            let derivatives = [f.as_mut_slice(), f_new.as_mut_slice()];
            result = record_inside(run, [t, t_new], states, derivatives, [&mut f_valid, &mut f_new_valid]);
        }
        if let Err(failure) = result {
            return run.stop_early(t, &y, failure.stop_at(t));
        }
        if let Some((t_event, event)) = event {
            run.steps += 1;
            run.keep_going(t_event);
            return StopReason::Event { t: t_event, event };
        }
        run.recorder.record_step_end(t_new, &y_new, at_end);
        std::mem::swap(&mut y, &mut y_new);
        std::mem::swap(&mut f, &mut f_new);
        f_valid = f_new_valid;
        t = t_new;
        run.steps += 1;
        if !run.keep_going(t) && !at_end {
            return run.stop_early(t, &y, StopReason::Interrupted { t });
        }
    }
    StopReason::Reached
}

/// The number of steps of size `h` (the last one possibly shorter) that
/// cover `span`.
fn step_count(span: f64, h: f64) -> usize {
    let ratio = span / h;
    let nearest = ratio.round();
    let count = if (ratio - nearest).abs() <= 1e-9 * nearest.max(1.0) { nearest } else { ratio.ceil() };
    // The float-to-int cast saturates; max_steps bounds the loop anyway.
    (count as usize).max(1)
}

/// Evaluates whichever end derivative of the step from `t` to `t_new` is
/// stale, for the Hermite interpolant.
fn refresh_ends(
    run: &mut Run<'_>,
    [t, t_new]: [f64; 2],
    [y, y_new]: [&[f64]; 2],
    [f, f_new]: [&mut [f64]; 2],
    [f_valid, f_new_valid]: [&mut bool; 2],
) -> Result<(), StepFailure> {
    if !*f_valid {
        run.rhs.eval(t, y, f)?;
        *f_valid = true;
    }
    if !*f_new_valid {
        run.rhs.eval(t_new, y_new, f_new)?;
        *f_new_valid = true;
    }
    Ok(())
}

/// The events' crossings in the step from `t` to `t_new`, on the Hermite
/// interpolant (see [`Run::watch_events`]).
fn watch_events(
    run: &mut Run<'_>,
    [t, t_new]: [f64; 2],
    [y, y_new]: [&[f64]; 2],
    [f, f_new]: [&mut [f64]; 2],
    valid: [&mut bool; 2],
) -> Result<Option<(f64, usize)>, StepFailure> {
    refresh_ends(run, [t, t_new], [y, y_new], [&mut *f, &mut *f_new], valid)?;
    let h = t_new - t;
    let ends = HermiteEnds { y_a: y, y_b: y_new, f_a: f, f_b: f_new };
    run.watch_events([t, t_new], y_new, &mut |t_sample, out| hermite((t_sample - t) / h, h, ends, out))
}

/// Records the samples strictly inside the step from `t` to `t_new` from the
/// Hermite interpolant, first evaluating whichever end derivative is stale.
fn record_inside(
    run: &mut Run<'_>,
    [t, t_new]: [f64; 2],
    [y, y_new]: [&[f64]; 2],
    [f, f_new]: [&mut [f64]; 2],
    valid: [&mut bool; 2],
) -> Result<(), StepFailure> {
    refresh_ends(run, [t, t_new], [y, y_new], [&mut *f, &mut *f_new], valid)?;
    let h = t_new - t;
    let ends = HermiteEnds { y_a: y, y_b: y_new, f_a: f, f_b: f_new };
    run.recorder
        .record_inside(t_new, |t_sample, out| {
            hermite((t_sample - t) / h, h, ends, out);
            run.rhs.project_sample(t_sample, out);
        })
        .map_err(|component| StepFailure::NonFinite { component })
}
