//! Tests of the integrators on systems with known answers: observed orders of
//! convergence, tolerance proportionality, dense-output accuracy, energy
//! behaviour, a reference double-pendulum state, and every way a run stops.

use super::events::{Direction, EventFunctions, EventSpec};
use super::*;

/// The harmonic oscillator `x'' = -x`, `y = [x, v]`, with exact solution
/// `x = cos t, v = -sin t` from `[1, 0]`.
struct Oscillator;

impl OdeSystem for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = y[1];
        dy[1] = -y[0];
        Ok(())
    }
}

/// The methods that need only the right-hand side (every one but
/// [`Method::Taylor`], tested with systems that give their series below).
const STEPPED: [Method; 5] = [Method::Rk4, Method::Dopri5, Method::Dop853, Method::Verlet, Method::Gauss4];

/// The harmonic oscillator with its Taylor series: x_{k+1} = v_k/(k+1),
/// v_{k+1} = −x_k/(k+1).
struct SeriesOscillator;

impl OdeSystem for SeriesOscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        Oscillator.rhs(t, y, dy)
    }
    fn has_taylor_series(&self) -> bool {
        true
    }
    fn taylor_series(&mut self, _t: f64, y: &[f64], order: usize, series: &mut [f64]) -> Result<(), RhsError> {
        let width = order + 1;
        let (x, v) = series.split_at_mut(width);
        (x[0], v[0]) = (y[0], y[1]);
        for k in 0..order {
            x[k + 1] = v[k] / (k + 1) as f64;
            v[k + 1] = -x[k] / (k + 1) as f64;
        }
        Ok(())
    }
}

/// `y' = y²` (see [`BlowUp`]) with its series: c_{k+1} = Σ_j c_j c_{k−j} / (k+1).
struct SeriesBlowUp;

impl OdeSystem for SeriesBlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        BlowUp.rhs(t, y, dy)
    }
    fn has_taylor_series(&self) -> bool {
        true
    }
    fn taylor_series(&mut self, _t: f64, y: &[f64], order: usize, c: &mut [f64]) -> Result<(), RhsError> {
        c[0] = y[0];
        for k in 0..order {
            c[k + 1] = (0..=k).map(|j| c[j] * c[k - j]).sum::<f64>() / (k + 1) as f64;
        }
        Ok(())
    }
}

fn oscillator_exact(t: f64) -> [f64; 2] {
    [t.cos(), -t.sin()]
}

const G: f64 = 9.81;

/// The simple pendulum `θ'' = -g sin θ`, `y = [θ, θ']`.
struct Pendulum;

impl OdeSystem for Pendulum {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = y[1];
        dy[1] = -G * y[0].sin();
        Ok(())
    }
}

fn pendulum_energy(y: &[f64]) -> f64 {
    0.5 * y[1] * y[1] - G * y[0].cos()
}

/// The exact period `4 K(sin(θ0 / 2)) / sqrt(g)` of the pendulum released at
/// rest from `theta0`, with `K(k) = π / (2 AGM(1, sqrt(1 - k²)))`.
fn pendulum_period(theta0: f64) -> f64 {
    let k = (0.5 * theta0).sin();
    let (mut a, mut b) = (1.0_f64, (1.0 - k * k).sqrt());
    for _ in 0..20 {
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    4.0 * (std::f64::consts::PI / (2.0 * a)) / G.sqrt()
}

/// The planar double pendulum with m = l = 1, written out by hand:
/// `M(q) q'' = F(q, q')` with `M = [[2, cos Δ], [cos Δ, 1]]`, `Δ = q1 - q2`,
/// `F1 = -sin Δ q2'² - 2 g sin q1`, `F2 = sin Δ q1'² - g sin q2`, solved by
/// Cramer's rule (det M = 2 - cos² Δ ≥ 1).
struct DoublePendulum;

impl OdeSystem for DoublePendulum {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let [q1, q2, w1, w2] = [y[0], y[1], y[2], y[3]];
        let (sin_d, cos_d) = (q1 - q2).sin_cos();
        let f1 = -sin_d * w2 * w2 - 2.0 * G * q1.sin();
        let f2 = sin_d * w1 * w1 - G * q2.sin();
        let det = 2.0 - cos_d * cos_d;
        dy[0] = w1;
        dy[1] = w2;
        dy[2] = (f1 - cos_d * f2) / det;
        dy[3] = (2.0 * f2 - cos_d * f1) / det;
        Ok(())
    }
}

fn double_pendulum_energy(y: &[f64]) -> f64 {
    let [q1, q2, w1, w2] = [y[0], y[1], y[2], y[3]];
    let kinetic = w1 * w1 + 0.5 * w2 * w2 + w1 * w2 * (q1 - q2).cos();
    kinetic - 2.0 * G * q1.cos() - G * q2.cos()
}

/// `y' = y²` from `y(0) = 1`: `y = 1 / (1 - t)` blows up at `t = 1`.
struct BlowUp;

impl OdeSystem for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = y[0] * y[0];
        Ok(())
    }
}

/// `q'' = 2 q³` from `q = v = 1`: the second-order form of the blow-up,
/// `q = 1 / (1 - t)`, for Verlet.
struct BlowUpSecondOrder;

impl OdeSystem for BlowUpSecondOrder {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = y[1];
        dy[1] = 2.0 * y[0] * y[0] * y[0];
        Ok(())
    }
}

/// The oscillator, failing at any time after `fail_after`.
struct FailsAfter {
    fail_after: f64,
}

impl OdeSystem for FailsAfter {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        if t > self.fail_after {
            return Err(RhsError::new("singular mass matrix"));
        }
        Oscillator.rhs(t, y, dy)
    }
}

/// Counts the calls to the wrapped system, independently of the integrator.
struct Counting<S> {
    inner: S,
    calls: usize,
}

impl<S: OdeSystem> OdeSystem for Counting<S> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        self.calls += 1;
        self.inner.rhs(t, y, dy)
    }
}

fn run(system: &mut dyn OdeSystem, method: Method, y0: &[f64], options: &Options) -> Outcome {
    match integrate(system, method, y0, options, &mut NoMonitor) {
        Ok(outcome) => outcome,
        Err(error) => panic!("setup failed: {error}"),
    }
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// The error of the final state against the exact oscillator solution.
fn oscillator_final_error(outcome: &Outcome) -> f64 {
    assert_eq!(outcome.stop, StopReason::Reached);
    let Some((t, y)) = outcome.trajectory.last() else { panic!("empty trajectory") };
    max_abs_diff(y, &oscillator_exact(t))
}

fn assert_all_finite(trajectory: &Trajectory) {
    assert!(trajectory.t.iter().chain(&trajectory.y).all(|v| v.is_finite()), "trajectory has a non-finite value");
    assert_eq!(trajectory.y.len(), trajectory.dim * trajectory.len());
}

// Tableaux.

fn row_sum(row: &[(usize, f64)]) -> f64 {
    row.iter().map(|&(_, a)| a).sum()
}

#[test]
fn dop853_tableau_rows_sum_to_nodes() {
    use super::dop853_tableau::{A, B, BHH, C, ER};
    for (s, row) in A.iter().enumerate() {
        assert!((row_sum(row) - C[s]).abs() < 1e-14, "stage {s}: Σ a = {} but c = {}", row_sum(row), C[s]);
        assert!(row.iter().all(|&(j, _)| j < s), "stage {s} is explicit");
    }
    assert!((row_sum(B) - 1.0).abs() < 1e-14);
    assert!((row_sum(BHH) - 1.0).abs() < 1e-14);
    assert!(row_sum(ER).abs() < 1e-14);
}

#[test]
fn dop853_weights_satisfy_quadrature_conditions_to_order_8() {
    use super::dop853_tableau::{B, C};
    for order in 1..=8 {
        let integral: f64 = B.iter().map(|&(j, b)| b * C[j].powi(order - 1)).sum();
        assert!((integral - 1.0 / f64::from(order)).abs() < 1e-14, "Σ b c^{} = {integral}", order - 1);
    }
}

#[test]
fn dopri5_tableau_rows_sum_to_nodes_and_weights_are_order_5() {
    use super::dopri5::{A, B, C, D, E};
    for (s, row) in A.iter().enumerate() {
        assert!((row_sum(row) - C[s]).abs() < 1e-15, "stage {s}");
    }
    for order in 1..=5 {
        let integral: f64 = B.iter().map(|&(j, b)| b * C[j].powi(order - 1)).sum();
        assert!((integral - 1.0 / f64::from(order)).abs() < 1e-15);
    }
    assert!(row_sum(E).abs() < 1e-16);
    // Shampine's dense output does not change the endpoints: Σ d = 0.
    assert!(row_sum(D).abs() < 1e-14);
}

// Orders of convergence of the fixed-step methods.

/// log2 of the final-error ratio on the oscillator over [0, 10] for steps h
/// and h / 2.
fn observed_order(method: Method, h: f64) -> f64 {
    let options = |step| Options::new(0.0, 10.0).with_step(step);
    let coarse = oscillator_final_error(&run(&mut Oscillator, method, &[1.0, 0.0], &options(h)));
    let fine = oscillator_final_error(&run(&mut Oscillator, method, &[1.0, 0.0], &options(0.5 * h)));
    (coarse / fine).log2()
}

#[test]
fn rk4_observed_order_is_4() {
    let order = observed_order(Method::Rk4, 0.1);
    assert!((order - 4.0).abs() < 0.3, "observed order {order}");
}

#[test]
fn verlet_observed_order_is_2() {
    let order = observed_order(Method::Verlet, 0.1);
    assert!((order - 2.0).abs() < 0.3, "observed order {order}");
}

#[test]
fn gauss4_observed_order_is_4() {
    let order = observed_order(Method::Gauss4, 0.2);
    assert!((order - 4.0).abs() < 0.3, "observed order {order}");
}

#[test]
fn fixed_step_hermite_samples_are_as_accurate_as_the_steps() {
    // Samples every 0.03 fall strictly inside steps of 0.1, except where they
    // coincide with a step end.
    for method in [Method::Rk4, Method::Gauss4] {
        let options = Options::new(0.0, 10.0).with_step(0.1).with_dt(0.03);
        let outcome = run(&mut Oscillator, method, &[1.0, 0.0], &options);
        let end_error = oscillator_final_error(&outcome);
        let sample_error =
            outcome.trajectory.iter().map(|(t, y)| max_abs_diff(y, &oscillator_exact(t))).fold(0.0, f64::max);
        assert!(sample_error < 3.0 * end_error.max(1e-7), "{method}: samples {sample_error:e}, end {end_error:e}");
    }
}

#[test]
fn fixed_step_last_step_is_shortened_to_land_on_t_end() {
    let options = Options::new(0.0, 1.05).with_step(0.1);
    let outcome = run(&mut Oscillator, Method::Rk4, &[1.0, 0.0], &options);
    assert_eq!(outcome.steps, 11);
    assert_eq!(outcome.trajectory.t.last().copied(), Some(1.05));
    assert!(outcome.trajectory.t.windows(2).all(|w| w[1] > w[0]));
    // A span that is a whole number of steps up to rounding leaves no sliver.
    let options = Options::new(0.0, 1.0).with_step(0.1);
    assert_eq!(run(&mut Oscillator, Method::Rk4, &[1.0, 0.0], &options).steps, 10);
}

// Adaptive methods: tolerance proportionality and dense output.

/// The final errors on the oscillator over [0, 10] at each tolerance.
fn final_errors(method: Method, tolerances: &[f64]) -> Vec<f64> {
    tolerances
        .iter()
        .map(|&tol| {
            let options = Options::new(0.0, 10.0).with_tolerances(tol, tol);
            oscillator_final_error(&run(&mut Oscillator, method, &[1.0, 0.0], &options))
        })
        .collect()
}

/// Checks that the error is within a modest factor of the tolerance and
/// shrinks in proportion to it (log-log slope near 1).
fn assert_tolerance_proportional(method: Method, tolerances: &[f64], slack: f64) {
    let errors = final_errors(method, tolerances);
    for (tol, err) in tolerances.iter().zip(&errors) {
        assert!(*err < slack * tol && *err > tol / 100.0, "{method}: error {err:e} at tolerance {tol:e}");
    }
    let n = tolerances.len();
    let slope = (errors[0] / errors[n - 1]).log10() / (tolerances[0] / tolerances[n - 1]).log10();
    assert!((slope - 1.0).abs() < 0.2, "{method}: error/tolerance slope {slope}, errors {errors:?}");
}

#[test]
fn dopri5_error_is_proportional_to_tolerance() {
    assert_tolerance_proportional(Method::Dopri5, &[1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10], 10.0);
}

#[test]
fn dop853_error_is_proportional_to_tolerance() {
    assert_tolerance_proportional(Method::Dop853, &[1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12], 10.0);
}

/// The largest error of the dense-output samples on the oscillator.
fn dense_sample_error(method: Method, tol: f64, dt: f64) -> (f64, Outcome) {
    let options = Options::new(0.0, 10.0).with_tolerances(tol, tol).with_dt(dt);
    let outcome = run(&mut Oscillator, method, &[1.0, 0.0], &options);
    assert_eq!(outcome.stop, StopReason::Reached);
    let error = outcome.trajectory.iter().map(|(t, y)| max_abs_diff(y, &oscillator_exact(t))).fold(0.0, f64::max);
    (error, outcome)
}

#[test]
fn dop853_dense_output_matches_exact_solution() {
    let (error, outcome) = dense_sample_error(Method::Dop853, 1e-12, 0.01);
    assert_eq!(outcome.trajectory.len(), 1001);
    // The steps are far longer than dt, so nearly every sample is interpolated.
    assert!(outcome.steps < 200, "{} steps", outcome.steps);
    assert!(error < 1e-10, "dense error {error:e}");
}

#[test]
fn dopri5_dense_output_matches_exact_solution() {
    for tol in [1e-6, 1e-9] {
        let (error, outcome) = dense_sample_error(Method::Dopri5, tol, 0.01);
        let end_error = oscillator_final_error(&outcome);
        assert!(
            error < 10.0 * tol && error < 3.0 * end_error.max(tol),
            "tol {tol:e}: dense {error:e}, end {end_error:e}"
        );
    }
}

#[test]
fn sampling_never_changes_the_steps() {
    for method in [Method::Dopri5, Method::Dop853, Method::Rk4, Method::Gauss4, Method::Verlet] {
        let options = Options::new(0.0, 7.3).with_tolerances(1e-8, 1e-8).with_step(0.05);
        let every_step = run(&mut Pendulum, method, &[0.5, 0.0], &options);
        let sampled = run(&mut Pendulum, method, &[0.5, 0.0], &options.clone().with_dt(0.1));
        assert_eq!(every_step.steps, sampled.steps, "{method}");
        assert_eq!(
            every_step.trajectory.last(),
            sampled.trajectory.last(),
            "{method}: the final state is the integrator's own"
        );
        let t = &sampled.trajectory.t;
        assert_eq!(t.len(), 74, "{method}: t0, 0.1, …, 7.2 and t_end");
        assert_eq!(t.last().copied(), Some(7.3));
        for (k, &tk) in t[..73].iter().enumerate() {
            assert_eq!(tk, k as f64 * 0.1, "{method}: grid time {k}");
        }
    }
}

#[test]
fn adaptive_grid_time_merged_with_t_end_within_rounding() {
    // 0.1 * 3 rounds above 0.3: the grid ends with t_end, with no extra sample.
    let options = Options::new(0.0, 0.3).with_dt(0.1);
    let outcome = run(&mut Oscillator, Method::Dop853, &[1.0, 0.0], &options);
    assert_eq!(outcome.trajectory.t, vec![0.0, 0.1, 0.2, 0.3]);
}

// Pendulums.

#[test]
fn dop853_pendulum_returns_after_ten_periods_and_conserves_energy() {
    let theta0 = 0.5;
    let period = pendulum_period(theta0);
    let options = Options::new(0.0, 10.0 * period).with_tolerances(1e-12, 1e-12).with_dt(0.01);
    let outcome = run(&mut Pendulum, Method::Dop853, &[theta0, 0.0], &options);
    assert_eq!(outcome.stop, StopReason::Reached);
    let Some((_, y_end)) = outcome.trajectory.last() else { panic!("empty trajectory") };
    assert!(max_abs_diff(y_end, &[theta0, 0.0]) < 1e-10, "state after ten periods {y_end:?}");
    let e0 = pendulum_energy(&[theta0, 0.0]);
    let drift = outcome.trajectory.iter().map(|(_, y)| ((pendulum_energy(y) - e0) / e0).abs()).fold(0.0, f64::max);
    assert!(drift < 1e-10, "relative energy drift {drift:e}");
}

#[test]
fn dop853_double_pendulum_matches_reference_at_t10() {
    // /work/shared/reference/reference_states.json, case n = 2, T = 10,
    // `y_final_tight` (SciPy DOP853 at rtol = atol = 1e-13); state [q1, q2, q1', q2'].
    let reference = [0.03051655980200102, 0.021063353582368625, 0.5606020771099446, 2.060217799483738];
    let options = Options::new(0.0, 10.0).with_tolerances(1e-12, 1e-12);
    let outcome = run(&mut DoublePendulum, Method::Dop853, &[0.5, 0.5, 0.0, 0.0], &options);
    assert_eq!(outcome.stop, StopReason::Reached);
    let Some((t, y)) = outcome.trajectory.last() else { panic!("empty trajectory") };
    assert_eq!(t, 10.0);
    let diff = max_abs_diff(y, &reference);
    assert!(diff < 1e-8, "difference from the reference {diff:e}: {y:?}");
    // Same file: energy0 = -25.82725479643367.
    assert!((double_pendulum_energy(&[0.5, 0.5, 0.0, 0.0]) + 25.82725479643367).abs() < 1e-12);
    let e_end = double_pendulum_energy(y);
    assert!(((e_end + 25.82725479643367) / 25.82725479643367).abs() < 1e-11);
}

#[test]
fn dop853_double_pendulum_to_t100_costs_about_what_scipy_does() {
    // The same reference file: case n = 2, T = 100 at rtol = atol = 1e-10 took
    // SciPy's DOP853 26 270 evaluations and ended 2.9e-9 from `y_final_tight`.
    let tight = [-0.35428902761311987, -0.5654422054789745, 0.258814043803118, 1.029385366165103];
    let options = Options::new(0.0, 100.0).with_tolerances(1e-10, 1e-10);
    let mut system = Counting { inner: DoublePendulum, calls: 0 };
    let started = std::time::Instant::now();
    let outcome = run(&mut system, Method::Dop853, &[0.5, 0.5, 0.0, 0.0], &options);
    let elapsed = started.elapsed();
    println!(
        "dop853 double pendulum to t = 100 at 1e-10: {} rhs evals, {} steps, {} rejected, {elapsed:?}",
        outcome.rhs_evals, outcome.steps, outcome.rejected
    );
    assert_eq!(outcome.stop, StopReason::Reached);
    assert_eq!(outcome.rhs_evals, system.calls);
    let ratio = outcome.rhs_evals as f64 / 26270.0;
    assert!((0.8..1.25).contains(&ratio), "{} evaluations", outcome.rhs_evals);
    let Some((_, y)) = outcome.trajectory.last() else { panic!("empty trajectory") };
    let diff = max_abs_diff(y, &tight);
    assert!(diff < 1e-6, "difference from the tight reference {diff:e}");
}

#[test]
fn gauss4_pendulum_energy_bounded_without_drift_over_ten_thousand_periods() {
    let theta0 = 1.0;
    let period = pendulum_period(theta0);
    let options = Options::new(0.0, 1e4 * period).with_step(period / 50.0);
    let outcome = run(&mut Pendulum, Method::Gauss4, &[theta0, 0.0], &options);
    assert_eq!(outcome.stop, StopReason::Reached);
    assert_eq!(outcome.steps, 500_000);
    let e0 = pendulum_energy(&[theta0, 0.0]);
    let errors: Vec<f64> = outcome.trajectory.iter().map(|(_, y)| ((pendulum_energy(y) - e0) / e0).abs()).collect();
    let (first, second) = errors.split_at(errors.len() / 2);
    let max_first = first.iter().copied().fold(0.0, f64::max);
    let max_second = second.iter().copied().fold(0.0, f64::max);
    println!(
        "gauss4 pendulum: max |dE/E| {max_first:e} (first half), {max_second:e} (second half), {} rhs evals",
        outcome.rhs_evals
    );
    assert!(max_first.max(max_second) < 1e-5, "energy error {:e}", max_first.max(max_second));
    assert!(max_second < 2.0 * max_first, "secular drift: {max_first:e} then {max_second:e}");
}

#[test]
fn verlet_pendulum_energy_bounded() {
    let theta0 = 1.0;
    let period = pendulum_period(theta0);
    let options = Options::new(0.0, 1e3 * period).with_step(period / 100.0);
    let outcome = run(&mut Pendulum, Method::Verlet, &[theta0, 0.0], &options);
    let e0 = pendulum_energy(&[theta0, 0.0]);
    let errors: Vec<f64> = outcome.trajectory.iter().map(|(_, y)| ((pendulum_energy(y) - e0) / e0).abs()).collect();
    let (first, second) = errors.split_at(errors.len() / 2);
    let max_first = first.iter().copied().fold(0.0, f64::max);
    let max_second = second.iter().copied().fold(0.0, f64::max);
    assert!(max_first < 1e-2 && max_second < 1.5 * max_first, "{max_first:e} then {max_second:e}");
}

// Stopping.

#[test]
fn blow_up_stops_near_the_singularity_with_a_finite_trajectory() {
    for method in STEPPED {
        let (outcome, system_name) = if method == Method::Verlet {
            (run(&mut BlowUpSecondOrder, method, &[1.0, 1.0], &Options::new(0.0, 2.0)), "q'' = 2q³")
        } else {
            (run(&mut BlowUp, method, &[1.0], &Options::new(0.0, 2.0)), "y' = y²")
        };
        let t_stop = match outcome.stop {
            StopReason::NonFinite { t, .. } | StopReason::StepSizeTooSmall { t, .. } => t,
            // Functional iteration cannot follow the blow-up either.
            StopReason::NotConverged { t, .. } if method == Method::Gauss4 => t,
            ref other => panic!("{method} on {system_name}: stopped with {other:?}"),
        };
        assert!((0.95..1.1).contains(&t_stop), "{method}: stopped at {t_stop}");
        assert!(!outcome.trajectory.is_empty());
        assert_all_finite(&outcome.trajectory);
        assert_eq!(
            outcome.trajectory.t.last().copied(),
            Some(t_stop),
            "{method}: the last sample is the last good state"
        );
    }
}

#[test]
fn adaptive_blow_up_keeps_dense_samples_finite() {
    let options = Options::new(0.0, 2.0).with_dt(0.01);
    for method in [Method::Dopri5, Method::Dop853] {
        let outcome = run(&mut BlowUp, method, &[1.0], &options);
        assert!(matches!(outcome.stop, StopReason::StepSizeTooSmall { .. } | StopReason::NonFinite { .. }));
        assert_all_finite(&outcome.trajectory);
        assert!(outcome.trajectory.len() >= 100, "the grid samples before t = 1 are kept");
    }
}

#[test]
fn non_finite_rhs_stops_with_non_finite() {
    struct NanAfter;
    impl OdeSystem for NanAfter {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
            dy[0] = y[1];
            dy[1] = if t > 0.5 { f64::NAN } else { -y[0] };
            Ok(())
        }
    }
    for method in STEPPED {
        let outcome = run(&mut NanAfter, method, &[1.0, 0.0], &Options::new(0.0, 1.0).with_dt(0.1));
        let StopReason::NonFinite { t, component } = outcome.stop else {
            panic!("{method}: stopped with {:?}", outcome.stop)
        };
        assert!(t <= 0.5 && t > 0.4, "{method}: stopped at {t}");
        assert!(component < 2);
        assert_all_finite(&outcome.trajectory);
    }
}

#[test]
fn failing_rhs_stops_with_rhs_failed() {
    for method in STEPPED {
        let mut system = FailsAfter { fail_after: 0.5 };
        let outcome = run(&mut system, method, &[1.0, 0.0], &Options::new(0.0, 1.0).with_dt(0.1));
        let StopReason::RhsFailed { t, message } = &outcome.stop else {
            panic!("{method}: stopped with {:?}", outcome.stop)
        };
        assert_eq!(message, "singular mass matrix");
        // The failing evaluation lies in the step after t, which may be long.
        assert!(*t <= 0.5 && *t > 0.0, "{method}: failed at {t}");
        assert_eq!(outcome.trajectory.t.last(), Some(t));
        assert_all_finite(&outcome.trajectory);
    }
}

#[test]
fn failing_rhs_at_t0_keeps_the_initial_state() {
    let mut system = FailsAfter { fail_after: -1.0 };
    for method in STEPPED {
        let outcome = run(&mut system, method, &[1.0, 0.0], &Options::new(0.0, 1.0));
        assert!(matches!(outcome.stop, StopReason::RhsFailed { t: 0.0, .. }), "{method}: {:?}", outcome.stop);
        assert_eq!(outcome.trajectory.t, vec![0.0]);
    }
}

#[test]
fn monitor_returning_false_interrupts_and_keeps_samples() {
    for method in STEPPED {
        let mut calls = 0;
        let mut monitor = |_t: f64| {
            calls += 1;
            calls < 10
        };
        let options = Options::new(0.0, 100.0).with_tolerances(1e-8, 1e-8).with_step(0.01);
        let outcome = match integrate(&mut Oscillator, method, &[1.0, 0.0], &options, &mut monitor) {
            Ok(outcome) => outcome,
            Err(error) => panic!("{error}"),
        };
        let StopReason::Interrupted { t } = outcome.stop else { panic!("{method}: {:?}", outcome.stop) };
        assert_eq!(outcome.steps, 10);
        assert_eq!(outcome.trajectory.len(), 11, "{method}: t0 and one sample per step");
        assert_eq!(outcome.trajectory.t.last().copied(), Some(t));
    }
}

#[test]
fn too_many_steps_stops_the_run() {
    for method in STEPPED {
        let options = Options::new(0.0, 100.0).with_max_steps(5).with_step(0.01);
        let outcome = run(&mut Oscillator, method, &[1.0, 0.0], &options);
        assert!(matches!(outcome.stop, StopReason::TooManySteps { .. }), "{method}: {:?}", outcome.stop);
        assert!(outcome.steps + outcome.rejected <= 5);
    }
}

#[test]
fn step_floor_stops_adaptive_methods() {
    for method in [Method::Dopri5, Method::Dop853] {
        let options = Options::new(0.0, 1.0).with_h_min(0.5).with_tolerances(1e-10, 1e-10);
        let outcome = run(&mut Oscillator, method, &[1.0, 0.0], &options);
        let StopReason::StepSizeTooSmall { t, h } = outcome.stop else { panic!("{method}: {:?}", outcome.stop) };
        assert_eq!(t, 0.0);
        assert!(h < 0.5);
    }
}

#[test]
fn gauss4_too_large_step_does_not_converge() {
    // The fixed-point map Z -> h (A ⊗ J) Z on x'' = -x has spectral radius
    // h ρ(A) = h / sqrt(12), so with h = 5 it is not a contraction.
    let options = Options::new(0.0, 10.0).with_step(5.0);
    let outcome = run(&mut Oscillator, Method::Gauss4, &[1.0, 0.0], &options);
    assert!(matches!(outcome.stop, StopReason::NotConverged { t: 0.0, .. }), "{:?}", outcome.stop);
    assert_eq!(outcome.trajectory.t, vec![0.0]);
}

// Work counts.

#[test]
fn rhs_evals_match_calls_to_rhs() {
    for method in STEPPED {
        for dt in [None, Some(0.07)] {
            let mut system = Counting { inner: Pendulum, calls: 0 };
            let options = Options { dt, ..Options::new(0.0, 5.0) };
            let outcome = run(&mut system, method, &[1.0, 0.0], &options);
            assert_eq!(outcome.stop, StopReason::Reached);
            assert_eq!(outcome.rhs_evals, system.calls, "{method} with dt {dt:?}");
        }
    }
}

#[test]
fn explicit_methods_cost_what_their_tableaux_say() {
    let options = Options::new(0.0, 5.0).with_step(0.01);
    let rk4 = run(&mut Pendulum, Method::Rk4, &[1.0, 0.0], &options);
    assert_eq!(rk4.rhs_evals, 1 + 4 * rk4.steps);
    let verlet = run(&mut Pendulum, Method::Verlet, &[1.0, 0.0], &options);
    assert_eq!(verlet.rhs_evals, 1 + verlet.steps);
    let tolerances = Options::new(0.0, 5.0);
    let dopri5 = run(&mut Pendulum, Method::Dopri5, &[1.0, 0.0], &tolerances);
    assert_eq!(dopri5.rhs_evals, 2 + 6 * (dopri5.steps + dopri5.rejected));
    let dop853 = run(&mut Pendulum, Method::Dop853, &[1.0, 0.0], &tolerances);
    assert_eq!(dop853.rhs_evals, 2 + 12 * dop853.steps + 11 * dop853.rejected);
    // Dense output adds three evaluations per DOP853 step holding a sample.
    let sampled = run(&mut Pendulum, Method::Dop853, &[1.0, 0.0], &tolerances.with_dt(1e-3));
    assert_eq!(sampled.rhs_evals, dop853.rhs_evals + 3 * dop853.steps);
}

// Setup errors.

#[test]
fn bad_setups_are_errors() {
    let check = |method, y0: &[f64], options: Options| integrate(&mut Oscillator, method, y0, &options, &mut NoMonitor);
    assert_eq!(
        check(Method::Rk4, &[1.0], Options::default()).err(),
        Some(SetupError::DimensionMismatch { expected: 2, found: 1 })
    );
    assert_eq!(
        check(Method::Rk4, &[1.0, f64::NAN], Options::default()).err(),
        Some(SetupError::NonFiniteInitialState { component: 1 })
    );
    assert!(matches!(
        check(Method::Dop853, &[1.0, 0.0], Options::new(1.0, 0.0)),
        Err(SetupError::InvalidOption { name: "t_end", .. })
    ));
    assert!(matches!(
        check(Method::Dop853, &[1.0, 0.0], Options::default().with_dt(0.0)),
        Err(SetupError::InvalidOption { name: "dt", .. })
    ));
    assert!(matches!(
        check(Method::Rk4, &[1.0, 0.0], Options::default().with_step(-1.0)),
        Err(SetupError::InvalidOption { name: "step", .. })
    ));
    assert!(matches!(
        check(Method::Dopri5, &[1.0, 0.0], Options::default().with_tolerances(1e-6, 0.0)),
        Err(SetupError::InvalidOption { name: "atol", .. })
    ));
    assert!(matches!(
        check(Method::Rk4, &[1.0, 0.0], Options::new(0.0, 1e9).with_dt(1e-3)),
        Err(SetupError::TooManySamples { .. })
    ));
    let verlet_odd = integrate(&mut BlowUp, Method::Verlet, &[1.0], &Options::default(), &mut NoMonitor);
    assert_eq!(verlet_odd.err(), Some(SetupError::OddDimension { dim: 1 }));
    assert_eq!(
        SetupError::DimensionMismatch { expected: 2, found: 1 }.to_string(),
        "initial state has 1 components, expected 2"
    );
}

#[test]
fn empty_interval_returns_the_initial_state() {
    for method in STEPPED {
        let outcome = run(&mut Oscillator, method, &[1.0, 0.0], &Options::new(3.0, 3.0).with_dt(0.1));
        assert_eq!(outcome.stop, StopReason::Reached);
        assert_eq!(outcome.trajectory.t, vec![3.0]);
        assert_eq!(outcome.rhs_evals, 0);
    }
}

#[test]
fn method_names_round_trip() {
    for method in Method::ALL {
        assert_eq!(Method::from_name(method.name()), Some(method));
    }
    assert_eq!(Method::from_name("dopri5"), Some(Method::Dopri5));
    assert_eq!(Method::from_name("euler"), None);
}

/// The oscillator with its energy x² + v² projected back to 1 after each step.
struct ProjectedOscillator {
    projections: usize,
}

impl OdeSystem for ProjectedOscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        Oscillator.rhs(t, y, dy)
    }
    fn project(&mut self, _t: f64, y: &mut [f64]) -> Result<bool, RhsError> {
        self.projections += 1;
        let norm = (y[0] * y[0] + y[1] * y[1]).sqrt();
        y[0] /= norm;
        y[1] /= norm;
        Ok(true)
    }
}

#[test]
fn every_method_projects_steps_and_samples_and_stays_accurate() {
    for method in [Method::Rk4, Method::Dopri5, Method::Dop853, Method::Gauss4, Method::Verlet] {
        let mut system = ProjectedOscillator { projections: 0 };
        let options = Options::new(0.0, 20.0).with_dt(0.1).with_step(0.01).with_tolerances(1e-10, 1e-10);
        let options = if method.is_adaptive() { Options { step: None, ..options } } else { options };
        let outcome = integrate(&mut system, method, &[1.0, 0.0], &options, &mut NoMonitor).expect("starts");
        assert!(outcome.stop.is_reached(), "{method}: {:?}", outcome.stop);
        assert!(system.projections >= outcome.steps, "{method}: every accepted step is projected");
        for (t, y) in outcome.trajectory.iter() {
            let radius = (y[0] * y[0] + y[1] * y[1]).sqrt();
            assert!((radius - 1.0).abs() < 1e-15, "{method}: sample at t = {t} off the circle by {:e}", radius - 1.0);
            let exact = oscillator_exact(t);
            let tolerance = if method == Method::Verlet { 1e-3 } else { 1e-6 };
            assert!((y[0] - exact[0]).abs() < tolerance, "{method}: x({t}) = {} vs {}", y[0], exact[0]);
        }
    }
}

/// g_0 = y_0 − level, counting the crossings in `direction`.
struct Level {
    specs: Vec<EventSpec>,
    level: f64,
}

impl Level {
    fn new(level: f64, direction: Direction, terminal: bool) -> Level {
        Level { specs: vec![EventSpec { direction, stop_after: terminal.then_some(1) }], level }
    }
}

impl EventFunctions for Level {
    fn specs(&self) -> &[EventSpec] {
        &self.specs
    }

    fn eval(&mut self, _t: f64, y: &[f64], out: &mut [f64]) {
        out[0] = y[0] - self.level;
    }
}

/// x'' = −2: x = x0 + v0 t − t², which every method and interpolant here
/// reproduces exactly.
struct Parabola;

impl OdeSystem for Parabola {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = y[1];
        dy[1] = -2.0;
        Ok(())
    }
}

#[test]
fn two_crossings_closer_than_the_samples_of_a_step_are_both_found() {
    // x = 10⁻⁴ − (t − 3.45)² is above 0 only for |t − 3.45| < 0.01: with
    // steps of 1 the pair lies between the step's samples at 3.375 and 3.5,
    // so only the dip between them shows it.
    let (peak, top) = (3.45, 1e-4);
    let y0 = [top - peak * peak, 2.0 * peak];
    for method in [Method::Rk4, Method::Gauss4, Method::Dop853] {
        let options = Options::new(0.0, 6.0).with_step(1.0).with_tolerances(1e-3, 1e-3);
        let mut events = Level::new(0.0, Direction::Either, false);
        let outcome = integrate_with_events(&mut Parabola, method, &y0, &options, &mut NoMonitor, &mut events).unwrap();
        let times: Vec<f64> = outcome.crossings.iter().map(|x| x.t).collect();
        assert_eq!(times.len(), 2, "{method}: {times:?}");
        let inside =
            |t: f64| outcome.trajectory.t.iter().filter(|&&s| s > times[0] && s < times[1]).count() == 0 && t > 0.0;
        assert!(inside(times[0]), "{method}: the pair lies inside one step");
        // g has slope ±0.02 at the crossings and values of size 10 in the
        // state: rounding alone moves the root by ~10⁻¹².
        for (t, want) in times.iter().zip([peak - 0.01, peak + 0.01]) {
            assert!((t - want).abs() < 1e-11, "{method}: {t} vs {want}");
        }
        let rising: Vec<bool> = outcome.crossings.iter().map(|x| x.rising).collect();
        assert_eq!(rising, [true, false], "{method}");
    }
}

#[test]
fn a_terminal_event_ends_the_run_at_the_crossing_to_the_tolerance() {
    let options = Options::new(0.0, 10.0).with_tolerances(1e-13, 1e-13).with_dt(0.25);
    let mut events = Level::new(0.0, Direction::Rising, true);
    let outcome =
        integrate_with_events(&mut Oscillator, Method::Dop853, &[1.0, 0.0], &options, &mut NoMonitor, &mut events)
            .unwrap();
    // cos t rises through 0 at 3π/2 (the fall at π/2 does not count).
    let t_event = 1.5 * std::f64::consts::PI;
    assert_eq!(outcome.stop, StopReason::Event { t: outcome.crossings[0].t, event: 0 });
    assert!((outcome.crossings[0].t - t_event).abs() < 1e-12, "{:?}", outcome.crossings);
    let (t_last, y_last) = outcome.trajectory.last().unwrap();
    assert_eq!(t_last, outcome.crossings[0].t, "the last sample is the event");
    assert!(y_last[0].abs() < 1e-13);
    // The grid samples before the event are all there, none after it.
    let grid = outcome.trajectory.t.iter().filter(|&&t| t < t_event).count();
    assert_eq!(grid, (t_event / 0.25).floor() as usize + 1);
}

/// y' = t/4 − sign(y): the switching surface y = 0, which attracts while
/// |t/4| < 1.
struct RampAgainstFriction;

impl OdeSystem for RampAgainstFriction {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = 0.25 * t
            - if y[0] > 0.0 {
                1.0
            } else if y[0] < 0.0 {
                -1.0
            } else {
                0.0
            };
        Ok(())
    }
}

/// s = y.
struct ZeroOfY;

impl SwitchingSurfaces for ZeroOfY {
    fn count(&self) -> usize {
        1
    }
    fn eval(&mut self, _k: usize, _t: f64, y: &[f64], gradient: &mut [f64]) -> (f64, f64) {
        gradient[0] = 1.0;
        (y[0], 0.0)
    }
}

#[test]
fn a_switched_run_slides_on_an_attracting_surface_and_leaves_where_it_stops_attracting() {
    // From y = 1: y = 1 − t + t²/8 reaches 0 at t = 4 − 2√2; then y = 0
    // while the ramp is weaker than the friction (t < 4); then it leaves
    // upwards: y = (t − 4)²/8.
    let reach = 4.0 - 2.0 * 2f64.sqrt();
    for method in [Method::Dop853, Method::Dopri5, Method::Rk4, Method::Gauss4] {
        let options = Options::new(0.0, 6.0).with_dt(0.5).with_step(0.01).with_tolerances(1e-12, 1e-12);
        let options = if method.is_adaptive() { Options { step: None, ..options } } else { options };
        let outcome = integrate_switched(
            &mut RampAgainstFriction,
            method,
            &[1.0],
            &options,
            &mut NoMonitor,
            &mut NoEvents,
            &mut ZeroOfY,
        )
        .expect("starts");
        assert!(outcome.stop.is_reached(), "{method}: {:?}", outcome.stop);
        assert_eq!(outcome.trajectory.len(), 13, "{method}: the grid only");
        for (t, y) in outcome.trajectory.iter() {
            let exact = if t < reach {
                1.0 - t + t * t / 8.0
            } else if t <= 4.0 {
                0.0
            } else {
                (t - 4.0) * (t - 4.0) / 8.0
            };
            assert!((y[0] - exact).abs() < 1e-9, "{method}: y({t}) = {} vs {exact}", y[0]);
        }
    }
}

#[test]
fn without_surfaces_a_switched_run_is_a_plain_one() {
    struct None_;
    impl SwitchingSurfaces for None_ {
        fn count(&self) -> usize {
            0
        }
        fn eval(&mut self, _k: usize, _t: f64, _y: &[f64], _gradient: &mut [f64]) -> (f64, f64) {
            (1.0, 0.0)
        }
    }
    let options = Options::new(0.0, 5.0).with_tolerances(1e-10, 1e-10);
    let plain = integrate(&mut Oscillator, Method::Dop853, &[1.0, 0.0], &options, &mut NoMonitor).expect("starts");
    let switched = integrate_switched(
        &mut Oscillator,
        Method::Dop853,
        &[1.0, 0.0],
        &options,
        &mut NoMonitor,
        &mut NoEvents,
        &mut None_,
    )
    .expect("starts");
    assert_eq!(plain, switched);
}

#[test]
fn an_event_that_stops_after_n_crossings_ends_the_run_at_the_nth() {
    // cos t rises through 0 at 3π/2 + 2πk: the fifth is at 3π/2 + 8π.
    let options = Options::new(0.0, 100.0).with_tolerances(1e-13, 1e-13);
    let mut events = Level::new(0.0, Direction::Rising, false);
    events.specs[0].stop_after = Some(5);
    let outcome =
        integrate_with_events(&mut Oscillator, Method::Dop853, &[1.0, 0.0], &options, &mut NoMonitor, &mut events)
            .unwrap();
    assert_eq!(outcome.crossings.len(), 5);
    let t_fifth = 1.5 * std::f64::consts::PI + 8.0 * std::f64::consts::PI;
    assert_eq!(outcome.stop, StopReason::Event { t: outcome.crossings[4].t, event: 0 });
    assert!((outcome.crossings[4].t - t_fifth).abs() < 1e-11, "{:?}", outcome.crossings[4]);
    let (t_last, _) = outcome.trajectory.last().unwrap();
    assert_eq!(t_last, outcome.crossings[4].t, "the run ends at the fifth crossing");
}

/// [`Level`], telling the watch that g is y_0 − level (so the screen reads y_0's cubic).
struct ComponentLevel(Level);

impl EventFunctions for ComponentLevel {
    fn specs(&self) -> &[EventSpec] {
        &self.0.specs
    }

    fn eval(&mut self, t: f64, y: &[f64], out: &mut [f64]) {
        self.0.eval(t, y, out);
    }

    fn component(&self, _event: usize) -> Option<(usize, f64)> {
        Some((0, -self.0.level))
    }
}

#[test]
fn screening_a_component_event_on_its_own_cubic_finds_the_same_crossings() {
    let cases: [(&mut dyn OdeSystem, [f64; 2], f64, Options); 2] = [
        (&mut Oscillator, [1.0, 0.0], 0.3, Options::new(0.0, 100.0).with_tolerances(1e-10, 1e-10)),
        // The pair of crossings 0.02 apart inside one step (the dip case).
        (
            &mut Parabola,
            [1e-4 - 3.45 * 3.45, 6.9],
            0.0,
            Options::new(0.0, 6.0).with_step(1.0).with_tolerances(1e-3, 1e-3),
        ),
    ];
    for (system, y0, level, options) in cases {
        for method in [Method::Dop853, Method::Dopri5] {
            let mut plain = Level::new(level, Direction::Either, false);
            let mut component = ComponentLevel(Level::new(level, Direction::Either, false));
            let a = integrate_with_events(system, method, &y0, &options, &mut NoMonitor, &mut plain).unwrap();
            let b = integrate_with_events(system, method, &y0, &options, &mut NoMonitor, &mut component).unwrap();
            assert!(!a.crossings.is_empty());
            assert_eq!(a.crossings, b.crossings, "{method}");
            assert_eq!(a.steps, b.steps, "{method}");
        }
    }
}

#[test]
fn taylor_follows_the_oscillator_to_its_tolerance_with_steps_of_jorba_and_zou() {
    for (tol, bound) in [(1e-9, 1e-7), (1e-13, 1e-11), (1e-16, 1e-13)] {
        let options = Options::new(0.0, 100.0).with_tolerances(tol, tol);
        let outcome = run(&mut SeriesOscillator, Method::Taylor, &[1.0, 0.0], &options);
        assert_eq!(outcome.stop, StopReason::Reached);
        let (t, y) = outcome.trajectory.last().expect("a sample");
        assert_eq!(t, 100.0);
        let error = max_abs_diff(y, &oscillator_exact(100.0));
        assert!(error < bound, "tol {tol}: error {error:e}");
        // The step is ρ e^(−0.7/(p−1))/e² with ρ = (1/‖y⁽ᵖ⁾‖)^(1/p) ≈ (p!)^(1/p):
        // the same number of steps whatever the phase, about 100/h.
        let p = taylor::order(tol, tol) as f64;
        let factorial = (1..=p as usize).fold(1.0, |acc, k| acc * k as f64);
        let h = factorial.powf(1.0 / p) * (-0.7 / (p - 1.0)).exp() / std::f64::consts::E.powi(2);
        let expected = 100.0 / h;
        assert!((outcome.steps as f64 - expected).abs() <= 0.1 * expected, "{} steps for {expected}", outcome.steps);
    }
}

#[test]
fn taylor_samples_and_events_read_the_series() {
    let options = Options::new(0.0, 20.0).with_tolerances(1e-15, 1e-15).with_dt(0.37);
    let mut events = Level::new(0.0, Direction::Rising, false);
    let outcome = integrate_with_events(
        &mut SeriesOscillator,
        Method::Taylor,
        &[1.0, 0.0],
        &options,
        &mut NoMonitor,
        &mut events,
    )
    .expect("starts");
    for (t, y) in outcome.trajectory.iter() {
        assert!(max_abs_diff(y, &oscillator_exact(t)) < 1e-13, "sample at {t}");
    }
    // cos t rises through 0 at 3π/2 + 2πk.
    let times: Vec<f64> = outcome.crossings.iter().map(|c| c.t).collect();
    let expected: Vec<f64> =
        (0..3).map(|k| 1.5 * std::f64::consts::PI + 2.0 * std::f64::consts::PI * k as f64).collect();
    assert_eq!(times.len(), expected.len(), "{times:?}");
    for (t, e) in times.iter().zip(&expected) {
        assert!((t - e).abs() < 1e-12, "crossing at {t} for {e}");
    }
}

#[test]
fn taylor_stops_at_a_blow_up_and_needs_a_series() {
    let outcome = run(&mut SeriesBlowUp, Method::Taylor, &[1.0], &Options::new(0.0, 2.0));
    let t_stop = match outcome.stop {
        StopReason::StepSizeTooSmall { t, .. } | StopReason::NonFinite { t, .. } | StopReason::TooManySteps { t } => t,
        other => panic!("stopped with {other:?}"),
    };
    assert!((t_stop - 1.0).abs() < 1e-9, "stopped at {t_stop}");
    let (t, y) = outcome.trajectory.last().expect("a sample");
    // The pole is where the steps shrink to nothing, to about the tolerance.
    assert!(y[0].is_finite() && y[0] > 1e8 && (t - 1.0).abs() < 1e-9, "last sample {t}: {y:?}");
    // 1/(1 − t) to the tolerance along the way.
    for (t, y) in outcome.trajectory.iter().filter(|(t, _)| *t < 0.9) {
        assert!((y[0] - 1.0 / (1.0 - t)).abs() < 1e-7 * y[0], "at {t}: {}", y[0]);
    }
    let refused = integrate(&mut Oscillator, Method::Taylor, &[1.0, 0.0], &Options::new(0.0, 1.0), &mut NoMonitor);
    assert!(matches!(refused, Err(SetupError::NoTaylorSeries)), "{refused:?}");
}
