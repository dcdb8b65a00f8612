//! The adaptive Taylor method: each step expands the solution through the
//! current state into its Taylor series to order p, computed exactly (to
//! rounding) by the system ([`OdeSystem::taylor_series`]: automatic
//! differentiation of the right-hand side's expressions, no finite
//! differences), and sums the series over the step.
//!
//! Order and step follow Jorba and Zou (2005), as heyoka does:
//! - the order is p = ⌈−ln(ε)/2⌉ + 1 for the tolerance ε = min(rtol, atol)
//!   (rtol = 0: atol), at least [`MIN_ORDER`] and at most [`MAX_ORDER`];
//! - the step is h = ρ e^(−0.7/(p−1)) / e², where ρ is the smaller of
//!   (s/‖y⁽ᵐ⁾‖∞)^(1/m) for m = p − 1 and p, y⁽ᵐ⁾ the m-th normalised
//!   coefficients and s = ‖y‖∞ when rtol ‖y‖∞ > atol (a relative error),
//!   else s = 1 (an absolute one). The neglected terms are then about
//!   ε s e⁻², so no step is ever rejected.
//!
//! The series itself is the dense output: samples inside a step and the
//! events' crossings are read off the polynomial (Horner's rule). One
//! expansion counts as one right-hand side in the run's statistics.

use super::dense::HermiteEnds;
use super::{Run, StepFailure, StopReason, first_non_finite};

/// The lowest order used, whatever the tolerance.
pub(super) const MIN_ORDER: usize = 4;
/// The highest order used (reached for ε ≈ 1e-33 and below).
pub(super) const MAX_ORDER: usize = 40;

/// The order of [`super::Method::Taylor`] for tolerances `rtol` and `atol`
/// (see the module documentation).
pub fn order(rtol: f64, atol: f64) -> usize {
    let epsilon = if rtol > 0.0 { rtol.min(atol) } else { atol };
    let p = (-epsilon.ln() / 2.0).ceil() + 1.0;
    if p.is_finite() { (p as usize).clamp(MIN_ORDER, MAX_ORDER) } else { MAX_ORDER }
}

/// The series of one step: `coefficients[i * (order + 1) + k]` is the k-th
/// normalised Taylor coefficient of component i at the step's start.
struct Series {
    /// The order p.
    order: usize,
    /// The coefficients, component by component.
    coefficients: Vec<f64>,
}

impl Series {
    /// The coefficients of component `i`, from order 0 to p.
    fn component(&self, i: usize) -> &[f64] {
        let width = self.order + 1;
        &self.coefficients[i * width..(i + 1) * width]
    }

    /// The state at `tau` after the step's start.
    fn state_at(&self, tau: f64, out: &mut [f64]) {
        for (i, out_i) in out.iter_mut().enumerate() {
            *out_i = horner(self.component(i), tau);
        }
    }

    /// The derivative at the step's start.
    fn initial_derivative(&self, out: &mut [f64]) {
        for (i, out_i) in out.iter_mut().enumerate() {
            *out_i = self.component(i)[1];
        }
    }

    /// The derivative at `tau` after the step's start.
    fn derivative_at(&self, tau: f64, out: &mut [f64]) {
        for (i, out_i) in out.iter_mut().enumerate() {
            let (mut sum, mut k) = (0.0, self.order as f64);
            for &c in self.component(i)[1..].iter().rev() {
                sum = sum * tau + k * c;
                k -= 1.0;
            }
            *out_i = sum;
        }
    }

    /// The Jorba–Zou step for a state of size `state_norm` (see the module
    /// documentation); infinite when the series ends below order p − 1 (a
    /// polynomial solution).
    fn step_size(&self, state_norm: f64, relative: bool) -> f64 {
        let p = self.order;
        let n = self.coefficients.len() / (p + 1);
        let scale = if relative { state_norm } else { 1.0 };
        let radius = |m: usize| {
            let norm = (0..n).fold(0.0_f64, |acc, i| acc.max(self.component(i)[m].abs()));
            if norm == 0.0 { f64::INFINITY } else { (scale / norm).powf(1.0 / m as f64) }
        };
        let rho = radius(p - 1).min(radius(p));
        rho * (-0.7 / (p - 1) as f64).exp() / std::f64::consts::E.powi(2)
    }
}

/// Σ c_k τ^k by Horner's rule.
fn horner(c: &[f64], tau: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ck| acc * tau + ck)
}

/// Runs the Taylor method from `y0` to the end of the interval.
pub(super) fn run(run: &mut Run<'_>, y0: &[f64]) -> StopReason {
    let options = run.options;
    let (t0, t_end) = (options.t0, options.t_end);
    let n = y0.len();
    let order = order(options.rtol, options.atol);
    let mut series = Series { order, coefficients: vec![0.0; n * (order + 1)] };
    let mut y = y0.to_vec();
    let mut y_new = vec![0.0; n];
    let mut f_a = vec![0.0; n];
    let mut f_b = vec![0.0; n];
    let mut t = t0;
    loop {
        if run.steps >= options.max_steps {
            return run.stop_early(t, &y, StopReason::TooManySteps { t });
        }
        if let Err(failure) = run.rhs.taylor_series(t, &y, order, &mut series.coefficients) {
            return run.stop_early(t, &y, failure.stop_at(t));
        }
        let state_norm = y.iter().fold(0.0_f64, |acc, &x| acc.max(x.abs()));
        let relative = options.rtol * state_norm > options.atol;
        let mut h = series.step_size(state_norm, relative);
        // A non-finite coefficient of the last two orders makes h NaN; one of
        // a lower order reaches the state at the step's end (checked there).
        if h.is_nan() {
            let component = first_non_finite(&series.coefficients).map_or(0, |index| index / (order + 1));
            return run.stop_early(t, &y, StopReason::NonFinite { t, component });
        }
        let floor = options.h_min.max(1e-14 * t.abs());
        if h <= floor || t + h == t {
            return run.stop_early(t, &y, StopReason::StepSizeTooSmall { t, h });
        }
        let last = t + h >= t_end;
        if last {
            h = t_end - t;
        }
        let t_new = if last { t_end } else { t + h };
        series.state_at(h, &mut y_new);
        let found = finish_step(run, &series, [t, t_new, h], &y, &mut y_new, [&mut f_a, &mut f_b], last);
        if let Some(stop) = run.conclude_step(found, (t, &y), (t_new, &y_new), last) {
            return stop;
        }
        std::mem::swap(&mut y, &mut y_new);
        t = t_new;
    }
}

/// Completes a step: the state at its end checked and projected, the
/// events' crossings in it (screened on the Hermite interpolant of its
/// ends, located on the series), then its samples.
fn finish_step(
    run: &mut Run<'_>,
    series: &Series,
    [t, t_new, h]: [f64; 3],
    y: &[f64],
    y_new: &mut [f64],
    [f_a, f_b]: [&mut [f64]; 2],
    last: bool,
) -> Result<Option<(f64, usize)>, StepFailure> {
    if let Some(component) = first_non_finite(y_new) {
        return Err(StepFailure::NonFinite { component });
    }
    run.rhs.project(t_new, y_new)?;
    let interpolate = |t_sample: f64, out: &mut [f64]| series.state_at(t_sample - t, out);
    if run.events.is_some() {
        series.initial_derivative(f_a);
        series.derivative_at(h, f_b);
        let ends = HermiteEnds { y_a: y, y_b: y_new, f_a, f_b };
        if run.events_may_cross([t, t_new], y_new, h, ends) {
            let mut located = interpolate;
            let stop = run.watch_events([t, t_new], y_new, &mut located)?;
            if stop.is_some() {
                return Ok(stop);
            }
        }
    }
    if run.recorder.wants_dense(t_new) {
        run.recorder
            .record_inside(t_new, |t_sample, out| {
                interpolate(t_sample, out);
                run.rhs.project_sample(t_sample, out);
            })
            .map_err(|component| StepFailure::NonFinite { component })?;
    }
    run.recorder.record_step_end(t_new, y_new, last);
    Ok(None)
}
