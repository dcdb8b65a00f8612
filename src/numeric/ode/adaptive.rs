//! The driver shared by the adaptive embedded pairs (DOPRI5 and DOP853),
//! following Hairer's codes: the initial step from `hinit`, the scaled error
//! norm with `sk = atol + rtol max(|y|, |y_new|)`, and the step-size
//! controller with a safety factor, bounds on the step ratio, Lund
//! stabilisation (`beta`, used by DOPRI5 only) and no step growth right after
//! a rejection.
//!
//! A trial step that produces a non-finite value is rejected like one with a
//! large error and retried with the smallest allowed step ratio; after
//! [`NON_FINITE_RETRIES`] such trials in a row (or when the retry would fall
//! below the step floor) the run stops with
//! [`StopReason::NonFinite`]. A trial that fails in the right-hand side stops
//! the run at once.

use super::dense::HermiteEnds;
use super::{Rhs, Run, StepFailure, StopReason};

/// Consecutive non-finite trial steps after which the run gives up.
const NON_FINITE_RETRIES: usize = 8;
/// Hairer's step-floor factor: the step must exceed `1e-14 |t|` (his test is
/// `0.1 |h| <= uround |t|`, about `2.2e-15 |t|`; ours is a little stricter).
const RELATIVE_FLOOR: f64 = 1e-14;

/// The constants of Hairer's step-size controller.
pub(super) struct Controller {
    /// The safety factor applied to the optimal step ratio.
    pub(super) safety: f64,
    /// The smallest ratio `h_new / h` (Hairer's `fac1`).
    pub(super) min_factor: f64,
    /// The largest ratio `h_new / h` (Hairer's `fac2`).
    pub(super) max_factor: f64,
    /// The Lund stabilisation exponent on the previous error (`beta`).
    pub(super) beta: f64,
    /// The exponent on the current error (`expo1 = 1/q - beta * …`).
    pub(super) exponent: f64,
}

/// The mixed tolerance of the error norm.
#[derive(Clone, Copy)]
pub(super) struct Tolerance {
    /// The relative tolerance.
    rtol: f64,
    /// The absolute tolerance.
    atol: f64,
}

impl Tolerance {
    /// The scale `atol + rtol max(|y|, |y_new|)` of one component's error.
    pub(super) fn scale(self, y: f64, y_new: f64) -> f64 {
        self.atol + self.rtol * y.abs().max(y_new.abs())
    }
}

/// An explicit embedded Runge–Kutta pair with dense output.
///
/// The driver calls, for each step: [`EmbeddedPair::attempt`] until one is
/// accepted, then [`EmbeddedPair::accept`], then (only if the step contains a
/// sample) [`EmbeddedPair::prepare_dense`] and [`EmbeddedPair::dense`], and
/// finally [`EmbeddedPair::advance`].
pub(super) trait EmbeddedPair {
    /// The controller's constants.
    const CONTROLLER: Controller;
    /// The order used by `hinit` to size the first step.
    const ORDER: i32;

    /// The buffer of `f(t, y)` at the start of the current step (the first
    /// stage); the driver fills it at `t0`.
    fn f_start(&mut self) -> &mut [f64];

    /// Computes a trial step of size `h` from `(t, y)` into `y_new` and
    /// returns its scaled error (accepted when `<= 1`).
    ///
    /// Fails with [`StepFailure::NonFinite`] when a value is not finite.
    fn attempt(
        &mut self,
        rhs: &mut Rhs<'_>,
        t_h: [f64; 2],
        y: &[f64],
        y_new: &mut [f64],
        tolerance: Tolerance,
    ) -> Result<f64, StepFailure>;

    /// Makes `f(t_new, y_new)` available as the next step's first stage.
    fn accept(&mut self, rhs: &mut Rhs<'_>, t_new: f64, y_new: &[f64]) -> Result<(), StepFailure>;

    /// Called before [`EmbeddedPair::accept`] when the system's projection
    /// moved `y_new` after the trial step: re-evaluates whatever stage was
    /// taken at the old `y_new` and is reused as the next first stage.
    fn refresh_end(&mut self, rhs: &mut Rhs<'_>, t_new: f64, y_new: &[f64]) -> Result<(), StepFailure>;

    /// Prepares the dense output of the accepted step of size `h` from
    /// `(t, y)` to `y_new`.
    fn prepare_dense(&mut self, rhs: &mut Rhs<'_>, t_h: [f64; 2], y: &[f64], y_new: &[f64]) -> Result<(), StepFailure>;

    /// The derivatives at both ends of the accepted step (after
    /// [`EmbeddedPair::accept`]), when preparing the dense output costs
    /// evaluations: events then screen the step on the Hermite interpolant
    /// first. `None`: the dense output is cheap, use it directly.
    fn end_derivatives(&self) -> Option<[&[f64]; 2]> {
        None
    }

    /// Writes the dense output at `theta = (t - t_step) / h` into `out`.
    fn dense(&self, theta: f64, out: &mut [f64]);

    /// Moves `f(t_new, y_new)` into the first stage for the next step.
    fn advance(&mut self);
}

/// Runs an embedded pair from `y0` to the end of the interval.
pub(super) fn run<P: EmbeddedPair>(run: &mut Run<'_>, pair: &mut P, y0: &[f64]) -> StopReason {
    let options = run.options;
    let (t0, t_end) = (options.t0, options.t_end);
    let tolerance = Tolerance { rtol: options.rtol, atol: options.atol };
    let control = P::CONTROLLER;
    let h_max = t_end - t0;

    let n = y0.len();
    let mut y = y0.to_vec();
    let mut y_new = vec![0.0; n];
    if let Err(failure) = run.rhs.eval(t0, &y, pair.f_start()) {
        return run.stop_early(t0, &y, failure.stop_at(t0));
    }
    let mut h = match options.step {
        Some(step) => step.min(h_max),
        None => {
            let f0 = pair.f_start().to_vec();
            match initial_step(&mut run.rhs, [t0, h_max], &y, &f0, P::ORDER, tolerance, &mut y_new) {
                Ok(h) => h,
                Err(failure) => return run.stop_early(t0, &y, failure.stop_at(t0)),
            }
        }
    };

    let mut t = t0;
    let mut previous_err: f64 = 1e-4;
    let mut rejected_last = false;
    let mut non_finite_streak = 0;
    loop {
        if run.steps + run.rejected >= options.max_steps {
            return run.stop_early(t, &y, StopReason::TooManySteps { t });
        }
        let floor = options.h_min.max(RELATIVE_FLOOR * t.abs());
        if h < floor || t + h == t {
            return run.stop_early(t, &y, StopReason::StepSizeTooSmall { t, h });
        }
        // Like Hairer, end the step exactly at t_end when it would end past it
        // or within 1% of a step before it.
        let last = t + 1.01 * h >= t_end;
        if last {
            h = t_end - t;
        }

        let err = match pair.attempt(&mut run.rhs, [t, h], &y, &mut y_new, tolerance) {
            Ok(err) => err,
            Err(StepFailure::NonFinite { component }) => {
                non_finite_streak += 1;
                run.rejected += 1;
                rejected_last = true;
                h *= control.min_factor;
                if non_finite_streak >= NON_FINITE_RETRIES || h < floor {
                    return run.stop_early(t, &y, StopReason::NonFinite { t, component });
                }
                continue;
            }
            Err(failure) => return run.stop_early(t, &y, failure.stop_at(t)),
        };
        non_finite_streak = 0;

        // Hairer: fac = clamp((err^expo1 / err_old^beta) / safe, 1/fac2, 1/fac1), h_new = h / fac.
        let err_factor = err.powf(control.exponent);
        // x^0 is 1 for every x, so DOP853 (beta = 0) skips the power.
        let stabilisation = if control.beta == 0.0 { 1.0 } else { previous_err.powf(control.beta) };
        let fac =
            (err_factor / stabilisation / control.safety).clamp(1.0 / control.max_factor, 1.0 / control.min_factor);
        if err > 1.0 {
            run.rejected += 1;
            rejected_last = true;
            h /= (1.0 / control.min_factor).min(err_factor / control.safety);
            continue;
        }

        let t_new = if last { t_end } else { t + h };
        let projected = run
            .rhs
            .project(t_new, &mut y_new)
            .and_then(|changed| if changed { pair.refresh_end(&mut run.rhs, t_new, &y_new) } else { Ok(()) });
        if let Err(failure) = projected {
            return run.stop_early(t, &y, failure.stop_at(t));
        }
        let found = finish_step(run, pair, [t, t_new, h], &y, &y_new, last);
        if let Some(stop) = run.conclude_step(found, (t, &y), (t_new, &y_new), last) {
            return stop;
        }
        std::mem::swap(&mut y, &mut y_new);
        pair.advance();
        t = t_new;

        previous_err = err.max(1e-4);
        let mut h_new = (h / fac).min(h_max);
        if rejected_last {
            h_new = h_new.min(h);
        }
        rejected_last = false;
        h = h_new;
    }
}

/// Completes an accepted step: the first stage of the next step, the
/// events' crossings in the step, then the samples inside the step and at
/// its end; at a terminal event, its time and index (the samples end there).
fn finish_step<P: EmbeddedPair>(
    run: &mut Run<'_>,
    pair: &mut P,
    [t, t_new, h]: [f64; 3],
    y: &[f64],
    y_new: &[f64],
    last: bool,
) -> Result<Option<(f64, usize)>, StepFailure> {
    pair.accept(&mut run.rhs, t_new, y_new)?;
    let wants_dense = run.recorder.wants_dense(t_new);
    let may_cross = run.events.is_some()
        && match pair.end_derivatives() {
            Some([f_a, f_b]) => {
                let ends = HermiteEnds { y_a: y, y_b: y_new, f_a, f_b };
                run.events_may_cross([t, t_new], y_new, h, ends)
            }
            None => true,
        };
    if wants_dense || may_cross {
        pair.prepare_dense(&mut run.rhs, [t, h], y, y_new)?;
    }
    if may_cross {
        let stop = run.watch_events([t, t_new], y_new, &mut |t_sample, out| pair.dense((t_sample - t) / h, out))?;
        if stop.is_some() {
            return Ok(stop);
        }
    }
    if wants_dense {
        run.recorder
            .record_inside(t_new, |t_sample, out| {
                pair.dense((t_sample - t) / h, out);
                run.rhs.project_sample(t_sample, out);
            })
            .map_err(|component| StepFailure::NonFinite { component })?;
    }
    run.recorder.record_step_end(t_new, y_new, last);
    Ok(None)
}

/// Hairer's `hinit`: a first step size from an explicit Euler step, such that
/// `h^order * max(‖f0‖, ‖f'‖) = 0.01` in the scaled norm, at most `100 h` of
/// the Euler guess and at most `h_max`. Costs one evaluation; `scratch` holds
/// the Euler state.
fn initial_step(
    rhs: &mut Rhs<'_>,
    [t0, h_max]: [f64; 2],
    y0: &[f64],
    f0: &[f64],
    order: i32,
    tolerance: Tolerance,
    scratch: &mut [f64],
) -> Result<f64, StepFailure> {
    let scale = |i: usize| tolerance.atol + tolerance.rtol * y0[i].abs();
    let (mut norm_f, mut norm_y) = (0.0, 0.0);
    for i in 0..y0.len() {
        norm_f += (f0[i] / scale(i)).powi(2);
        norm_y += (y0[i] / scale(i)).powi(2);
    }
    let euler_h = if norm_f <= 1e-10 || norm_y <= 1e-10 { 1e-6 } else { (norm_y / norm_f).sqrt() * 0.01 };
    let euler_h = euler_h.min(h_max);

    let mut f1 = vec![0.0; y0.len()];
    for i in 0..y0.len() {
        scratch[i] = y0[i] + euler_h * f0[i];
    }
    rhs.eval(t0 + euler_h, scratch, &mut f1)?;
    let mut second = 0.0;
    for i in 0..y0.len() {
        second += ((f1[i] - f0[i]) / scale(i)).powi(2);
    }
    let second = second.sqrt() / euler_h;
    // f64::max ignores a NaN estimate, falling back on ‖f0‖.
    let larger = second.abs().max(norm_f.sqrt());
    let h = if larger <= 1e-15 { 1e-6_f64.max(euler_h * 1e-3) } else { (0.01 / larger).powf(1.0 / f64::from(order)) };
    let h = (100.0 * euler_h).min(h).min(h_max);
    Ok(if h.is_finite() && h > 0.0 { h } else { h_max.min(1e-6) })
}
