//! Initial value problems y' = f(t, y): the integrators and what a run returns.
//!
//! The entry point is [`integrate`], which runs one of the [`Method`]s on an
//! [`OdeSystem`] from `y0` over `[t0, t_end]` and returns an [`Outcome`]: the
//! sampled [`Trajectory`], why the run stopped ([`StopReason`]), and the work
//! it took. A run that fails part-way (a non-finite state, a step size below
//! the floor, an error from the right-hand side, an interruption) is not an
//! `Err`: it returns the trajectory computed so far, which never contains a
//! non-finite value. Only a run that cannot start (a bad option, `y0` of the
//! wrong length) is an `Err(SetupError)`.
//!
//! The methods are our own and small:
//! - [`Method::Rk4`], classical fourth-order Runge–Kutta with a fixed step;
//! - [`Method::Dopri5`], the adaptive Dormand–Prince 5(4) pair with its
//!   fourth-order dense output (Hairer's DOPRI5);
//! - [`Method::Dop853`], the adaptive Dormand–Prince 8(5,3) pair with its
//!   seventh-order dense output (Hairer's DOP853);
//! - [`Method::Verlet`], the symplectic Störmer–Verlet scheme for
//!   `y = [q; v]` with accelerations that do not depend on `v`;
//! - [`Method::Gauss4`], the symplectic two-stage Gauss–Legendre collocation
//!   method, implicit, of order four;
//! - [`Method::Taylor`], the adaptive Taylor method of high order, for
//!   systems that expand their own solution into a series
//!   ([`OdeSystem::taylor_series`]).
//!
//! Samples are taken on the grid `t0, t0 + dt, …, t_end` when
//! [`Options::dt`] is set, from each method's dense output (steps are never
//! shortened to hit a sample), or after every accepted step otherwise.
//!
//! Nothing in this module allocates per step: every work buffer is allocated
//! once per run, and only the trajectory grows.

mod adaptive;
mod dense;
mod dop853;
mod dop853_tableau;
mod dopri5;
pub mod events;
mod fixed;
mod gauss;
mod rk4;
mod switched;
mod taylor;
mod verlet;

#[cfg(test)]
mod tests;

use std::fmt;

use dense::Recorder;
use events::EventWatch;
pub use events::{Crossing, Direction, EventFunctions, EventSpec, NoEvents};
pub use switched::{SwitchingSurfaces, integrate_switched};
pub use taylor::order as taylor_order;

/// The system `y' = f(t, y)`.
///
/// For second-order mechanics the state is `y = [q (n), q' (n)]` and
/// `dim() = 2n`.
pub trait OdeSystem {
    /// The length of the state vector.
    fn dim(&self) -> usize;

    /// Writes `f(t, y)` into `dy`.
    ///
    /// Both slices have length [`OdeSystem::dim`]. An error (for example a
    /// singular mass matrix met at this state) stops the run with
    /// [`StopReason::RhsFailed`].
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError>;

    /// Drift control: moves the accepted state `y` at time `t` back onto the
    /// manifold the exact solution never leaves (for constrained mechanics,
    /// the constraint manifold), in place, and says whether `y` changed.
    ///
    /// Every integrator calls it after each accepted step, before the step's
    /// samples are recorded and before the next step starts from `y`; when it
    /// changed `y`, the derivative at `y` is evaluated afresh. An error stops
    /// the run with [`StopReason::RhsFailed`]. Samples interpolated inside a
    /// step are projected too (an error there leaves the sample as
    /// interpolated). The default changes nothing.
    fn project(&mut self, t: f64, y: &mut [f64]) -> Result<bool, RhsError> {
        let _ = (t, y);
        Ok(false)
    }

    /// Whether [`OdeSystem::taylor_series`] is available, as
    /// [`Method::Taylor`] requires. The default: it is not.
    fn has_taylor_series(&self) -> bool {
        false
    }

    /// Writes the Taylor series of the solution through `(t, y)` to order
    /// `order`: `series[i * (order + 1) + k]` is (1/k!) dᵏyᵢ/dtᵏ at `t`.
    /// Called only when [`OdeSystem::has_taylor_series`]; an error stops the
    /// run as one from [`OdeSystem::rhs`] does. The default fails.
    fn taylor_series(&mut self, t: f64, y: &[f64], order: usize, series: &mut [f64]) -> Result<(), RhsError> {
        let _ = (t, y, order, series);
        Err(RhsError::new("this system has no Taylor series"))
    }
}

/// A failure of the right-hand side at one state; it stops the run.
///
/// Like every `numeric` error it carries no source span: the caller that
/// knows the model adds one.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct RhsError {
    /// What went wrong, in the house style (lowercase, no trailing period).
    pub message: String,
    /// Set when the equations have no unique solution at the state (rather
    /// than being singular or undefined there); the run then stops with
    /// [`StopReason::Undetermined`].
    pub undetermined: Option<Undetermined>,
}

impl RhsError {
    /// Creates an error with the given message.
    pub fn new(message: impl Into<String>) -> Self {
        Self { message: message.into(), undetermined: None }
    }

    /// An error at a state where the equations have `solutions` solutions
    /// (0, or 2 and more) instead of one.
    pub fn undetermined(message: impl Into<String>, t: f64, state: &[f64], solutions: usize) -> Self {
        Self { message: message.into(), undetermined: Some(Undetermined { t, state: state.to_vec(), solutions }) }
    }
}

/// A state at which the equations of motion have no solution or several
/// for the accelerations (as a system whose forces depend on its
/// constraint forces can: Painlevé's paradox of friction).
#[derive(Debug, Clone, PartialEq)]
pub struct Undetermined {
    /// The time of the state.
    pub t: f64,
    /// The state (q, q').
    pub state: Vec<f64>,
    /// How many solutions there are: 0, or at least 2.
    pub solutions: usize,
}

/// An integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// Classical fourth-order Runge–Kutta with a fixed step.
    Rk4,
    /// Adaptive Dormand–Prince 5(4) with fourth-order dense output.
    Dopri5,
    /// Adaptive Dormand–Prince 8(5,3) with seventh-order dense output.
    Dop853,
    /// Störmer–Verlet (kick–drift–kick), symplectic, order two, fixed step.
    ///
    /// It requires `y = [q; v]` (even dimension, `q' = v`) and accelerations
    /// that do not depend on `v`; only the acceleration half of the
    /// right-hand side is used.
    Verlet,
    /// Two-stage Gauss–Legendre collocation, symplectic, order four, fixed
    /// step; the stage equations are solved by fixed-point iteration.
    Gauss4,
    /// The adaptive Taylor method, its order and step from `rtol` and
    /// `atol` (Jorba and Zou), for systems with
    /// [`OdeSystem::taylor_series`].
    Taylor,
}

impl Method {
    /// Every method, in the order of the enum.
    pub const ALL: [Method; 6] =
        [Method::Rk4, Method::Dopri5, Method::Dop853, Method::Verlet, Method::Gauss4, Method::Taylor];

    /// The name the command language uses for the method (SPEC §4).
    pub fn name(self) -> &'static str {
        match self {
            Method::Rk4 => "rk4",
            Method::Dopri5 => "rk45",
            Method::Dop853 => "dop853",
            Method::Verlet => "verlet",
            Method::Gauss4 => "gauss4",
            Method::Taylor => "taylor",
        }
    }

    /// The method with the given name; `dopri5` is accepted as well as `rk45`.
    pub fn from_name(name: &str) -> Option<Method> {
        match name {
            "dopri5" => Some(Method::Dopri5),
            _ => Method::ALL.into_iter().find(|method| method.name() == name),
        }
    }

    /// Whether the method chooses its own step size from `rtol` and `atol`.
    pub fn is_adaptive(self) -> bool {
        matches!(self, Method::Dopri5 | Method::Dop853 | Method::Taylor)
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What to integrate over and how finely.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The initial time.
    pub t0: f64,
    /// The final time; it must not be less than `t0`.
    pub t_end: f64,
    /// The output sampling interval: samples at `t0, t0 + dt, …` and at
    /// `t_end`, taken from dense output. `None` records every accepted step.
    pub dt: Option<f64>,
    /// The relative tolerance of the adaptive methods.
    pub rtol: f64,
    /// The absolute tolerance of the adaptive methods; Gauss4 also uses it as
    /// the absolute floor of its convergence test.
    pub atol: f64,
    /// The fixed step of Rk4, Verlet and Gauss4 (default: `dt`, else
    /// `(t_end - t0) / 1000`); for Dopri5 and DOP853, the initial step
    /// (default: chosen by Hairer's `hinit`).
    pub step: Option<f64>,
    /// The absolute floor on the step size of the adaptive methods. The floor
    /// used at time `t` is `max(h_min, 1e-14 * |t|)`; a step below it stops
    /// the run with [`StopReason::StepSizeTooSmall`].
    pub h_min: f64,
    /// The most steps (accepted and rejected) a run may take.
    pub max_steps: usize,
    /// The time the `dt` grid counts from (`None`: `t0`): a run that goes on
    /// from another one at a time off its grid keeps that grid.
    pub grid_origin: Option<f64>,
}

impl Default for Options {
    /// Integrates over `[0, 1]` with `rtol = atol = 1e-9`, every step
    /// recorded, at most a million steps.
    fn default() -> Self {
        Self {
            t0: 0.0,
            t_end: 1.0,
            dt: None,
            rtol: 1e-9,
            atol: 1e-9,
            step: None,
            h_min: 0.0,
            max_steps: 1_000_000,
            grid_origin: None,
        }
    }
}

impl Options {
    /// The default options over `[t0, t_end]`.
    pub fn new(t0: f64, t_end: f64) -> Self {
        Self { t0, t_end, ..Self::default() }
    }

    /// Sets the output sampling interval.
    pub fn with_dt(self, dt: f64) -> Self {
        Self { dt: Some(dt), ..self }
    }

    /// Sets the relative and absolute tolerances.
    pub fn with_tolerances(self, rtol: f64, atol: f64) -> Self {
        Self { rtol, atol, ..self }
    }

    /// Sets the fixed step (or the initial step of an adaptive method).
    pub fn with_step(self, step: f64) -> Self {
        Self { step: Some(step), ..self }
    }

    /// Sets the absolute floor on the step size.
    pub fn with_h_min(self, h_min: f64) -> Self {
        Self { h_min, ..self }
    }

    /// Sets the most steps a run may take.
    pub fn with_max_steps(self, max_steps: usize) -> Self {
        Self { max_steps, ..self }
    }
}

/// Sampled states of a run, stored flat: sample `i` is
/// `y[i * dim..(i + 1) * dim]` at time `t[i]`.
///
/// The times increase strictly, and every value is finite.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// The length of each state.
    pub dim: usize,
    /// The sample times.
    pub t: Vec<f64>,
    /// The states, one row of `dim` values per sample.
    pub y: Vec<f64>,
}

impl Trajectory {
    /// An empty trajectory of states of length `dim`.
    pub fn new(dim: usize) -> Self {
        Self { dim, t: Vec::new(), y: Vec::new() }
    }

    /// The number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The state of sample `i`.
    ///
    /// # Panics
    ///
    /// Panics if `i >= self.len()`, like slice indexing.
    pub fn state(&self, i: usize) -> &[f64] {
        &self.y[i * self.dim..(i + 1) * self.dim]
    }

    /// The time and state of the last sample, if any.
    pub fn last(&self) -> Option<(f64, &[f64])> {
        let i = self.len().checked_sub(1)?;
        Some((self.t[i], self.state(i)))
    }

    /// The samples in order, as `(t, state)` pairs.
    pub fn iter(&self) -> impl Iterator<Item = (f64, &[f64])> + '_ {
        (0..self.len()).map(|i| (self.t[i], self.state(i)))
    }

    /// Appends a sample.
    fn push(&mut self, t: f64, y: &[f64]) {
        debug_assert_eq!(y.len(), self.dim, "a sample has the trajectory's dimension");
        debug_assert!(self.t.last().is_none_or(|&last| t > last), "sample times increase");
        debug_assert!(y.iter().all(|v| v.is_finite()), "samples are finite");
        self.t.push(t);
        self.y.extend_from_slice(y);
    }
}

/// Why a run stopped.
///
/// Every `t` is the time of the last good state, which is the last sample of
/// the trajectory.
#[derive(Debug, Clone, PartialEq)]
pub enum StopReason {
    /// The run reached `t_end`.
    Reached,
    /// A step starting at `t` produced a non-finite value in state component
    /// `component`.
    NonFinite {
        /// The time of the last good state.
        t: f64,
        /// The index of the first non-finite component.
        component: usize,
    },
    /// The adaptive step size fell below the floor at `t`.
    StepSizeTooSmall {
        /// The time of the last good state.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
    /// The right-hand side returned an error in the step starting at `t`.
    RhsFailed {
        /// The time of the last good state.
        t: f64,
        /// The right-hand side's message.
        message: String,
    },
    /// The monitor asked to stop at `t`.
    Interrupted {
        /// The time of the last good state.
        t: f64,
    },
    /// The run took [`Options::max_steps`] steps without reaching `t_end`.
    TooManySteps {
        /// The time of the last good state.
        t: f64,
    },
    /// The equations of motion have no unique solution at a state reached in
    /// the step starting at `t`: none, or several (Painlevé's paradox of a
    /// force that depends on the constraint forces, such as friction).
    Undetermined {
        /// The time of the last good state.
        t: f64,
        /// Where the equations fail to determine the motion.
        at: Undetermined,
        /// The right-hand side's explanation.
        message: String,
    },
    /// The implicit stage equations of Gauss4 did not converge in the step
    /// starting at `t` (the step is too large for fixed-point iteration).
    NotConverged {
        /// The time of the last good state.
        t: f64,
        /// The number of iterations tried.
        iterations: usize,
    },
    /// A terminal event occurred at `t`: the last sample is the state there.
    Event {
        /// The time of the crossing.
        t: f64,
        /// The index of the event function.
        event: usize,
    },
}

impl StopReason {
    /// Whether the run reached `t_end`.
    pub fn is_reached(&self) -> bool {
        matches!(self, StopReason::Reached)
    }
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StopReason::Reached => write!(f, "reached the final time"),
            StopReason::NonFinite { t, component } => {
                write!(f, "state component {component} became non-finite in the step after t = {t}")
            }
            StopReason::StepSizeTooSmall { t, h } => {
                write!(f, "step size {h:e} too small at t = {t} (is the solution singular there?)")
            }
            StopReason::RhsFailed { t, message } => {
                write!(f, "right-hand side failed in the step after t = {t}: {message}")
            }
            StopReason::Undetermined { t, at, message } => {
                write!(f, "the motion is not determined at t = {} (in the step after t = {t}): {message}", at.t)
            }
            StopReason::Interrupted { t } => write!(f, "interrupted at t = {t}"),
            StopReason::TooManySteps { t } => write!(f, "too many steps, stopped at t = {t}"),
            StopReason::NotConverged { t, iterations } => write!(
                f,
                "implicit stage equations did not converge in {iterations} iterations \
                 in the step after t = {t} (hint: use a smaller step)"
            ),
            StopReason::Event { t, event } => write!(f, "event {event} occurred at t = {t}"),
        }
    }
}

/// What a run produced and what it cost.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The samples computed before the run stopped.
    pub trajectory: Trajectory,
    /// Why the run stopped.
    pub stop: StopReason,
    /// The number of accepted steps.
    pub steps: usize,
    /// The number of rejected steps (adaptive methods only).
    pub rejected: usize,
    /// The number of calls to [`OdeSystem::rhs`].
    pub rhs_evals: usize,
    /// The crossings of the event functions, in time order (the last one
    /// is the terminal event when the run stopped at one).
    pub crossings: Vec<Crossing>,
}

/// Watches a run: told when it begins and ends, and called after every
/// accepted step. Progress displays and cancellation go through it; the
/// integrators never print and read no global state.
pub trait Monitor {
    /// A run from `t0` to `t_end` begins.
    fn begin(&mut self, _t0: f64, _t_end: f64) {}

    /// Called with the current time after each accepted step; return `false`
    /// to stop the run with [`StopReason::Interrupted`] (Ctrl-C, a progress
    /// display's cancel button, a [`CancelToken`]).
    fn on_step(&mut self, t: f64) -> bool;

    /// The run is over (reached its end, failed or was interrupted).
    fn end(&mut self) {}

    /// A computation over `count` values begins (a sweep): `on_step` is then
    /// told how many are done. By default the same as [`Monitor::begin`]
    /// from 0 to `count`.
    fn begin_values(&mut self, count: usize) {
        self.begin(0.0, count as f64);
    }
}

/// A cancellation flag shared between the code that runs a computation and
/// whoever may want it stopped (another thread, a Ctrl-C handler): clones
/// share one flag. As a [`Monitor`] it stops a run once cancelled; each
/// session or embedder owns its own, so cancelling one stops no other.
#[derive(Clone, Debug, Default)]
pub struct CancelToken(std::sync::Arc<std::sync::atomic::AtomicBool>);

impl CancelToken {
    /// A token that is not cancelled.
    pub fn new() -> CancelToken {
        CancelToken::default()
    }

    /// Asks every computation watching this token (or a clone) to stop.
    pub fn cancel(&self) {
        self.0.store(true, std::sync::atomic::Ordering::SeqCst);
    }

    /// Whether [`CancelToken::cancel`] was called since the last reset.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(std::sync::atomic::Ordering::SeqCst)
    }

    /// Clears the flag before a new computation.
    pub fn reset(&self) {
        self.0.store(false, std::sync::atomic::Ordering::SeqCst);
    }
}

impl Monitor for CancelToken {
    fn on_step(&mut self, _t: f64) -> bool {
        !self.is_cancelled()
    }
}

/// A monitor that never stops the run.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoMonitor;

impl Monitor for NoMonitor {
    fn on_step(&mut self, _t: f64) -> bool {
        true
    }
}

impl<F: FnMut(f64) -> bool> Monitor for F {
    fn on_step(&mut self, t: f64) -> bool {
        self(t)
    }
}

/// A run that cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetupError {
    /// `y0` does not have the system's dimension.
    #[error("initial state has {found} components, expected {expected}")]
    DimensionMismatch {
        /// The system's dimension.
        expected: usize,
        /// The length of `y0`.
        found: usize,
    },
    /// A component of `y0` is NaN or infinite.
    #[error("initial state component {component} is not finite")]
    NonFiniteInitialState {
        /// The index of the first non-finite component.
        component: usize,
    },
    /// An option has a value outside its range.
    #[error("option `{name}` is {value}, expected {expected}")]
    InvalidOption {
        /// The option's field name in [`Options`].
        name: &'static str,
        /// The value given.
        value: f64,
        /// The range expected, in words.
        expected: &'static str,
    },
    /// The Taylor method needs a system that expands its solution into a
    /// series ([`OdeSystem::taylor_series`]).
    #[error("the taylor method needs the series of the solution, which this system does not give")]
    NoTaylorSeries,
    /// Verlet needs a state `[q; v]` of even dimension.
    #[error("verlet needs a state [q; v] of even dimension, found dimension {dim}")]
    OddDimension {
        /// The system's dimension.
        dim: usize,
    },
    /// The sampling grid would hold more samples than memory allows.
    #[error("sampling every {dt} over [{t0}, {t_end}] gives too many samples (hint: use a larger dt)")]
    TooManySamples {
        /// The initial time.
        t0: f64,
        /// The final time.
        t_end: f64,
        /// The sampling interval.
        dt: f64,
    },
}

/// Integrates `system` with `method` from `y0` at `options.t0` to
/// `options.t_end`.
///
/// The monitor is called after every accepted step. The returned
/// trajectory's first sample is `(t0, y0)`; when the run reaches `t_end`, its
/// last sample is the integrator's own state at `t_end` (the last step is
/// shortened to land there). On an early stop the last sample is the last good
/// state, which may lie off the `dt` grid.
///
/// # Errors
///
/// Returns a [`SetupError`] when the run cannot start: `y0` of the wrong
/// length or not finite, `t_end < t0`, a non-positive `dt` or `step`, negative
/// tolerances or a non-positive `atol`, or Verlet on an odd dimension.
pub fn integrate(
    system: &mut dyn OdeSystem,
    method: Method,
    y0: &[f64],
    options: &Options,
    monitor: &mut dyn Monitor,
) -> Result<Outcome, SetupError> {
    integrate_with_events(system, method, y0, options, monitor, &mut NoEvents)
}

/// [`integrate`], watching `events` (see [`events`]): every crossing that
/// counts is in [`Outcome::crossings`], and the first crossing of a terminal
/// event ends the run there with [`StopReason::Event`].
///
/// # Errors
///
/// As [`integrate`].
pub fn integrate_with_events(
    system: &mut dyn OdeSystem,
    method: Method,
    y0: &[f64],
    options: &Options,
    monitor: &mut dyn Monitor,
    events: &mut dyn EventFunctions,
) -> Result<Outcome, SetupError> {
    validate(system, method, y0, options)?;
    let recorder = Recorder::new(y0, options)?;
    monitor.begin(options.t0, options.t_end);
    let events = EventWatch::new(events, options.t0, y0);
    let mut run = Run { rhs: Rhs { system, evals: 0 }, monitor, recorder, options, steps: 0, rejected: 0, events };
    let stop = if options.t_end == options.t0 {
        StopReason::Reached
    } else {
        match method {
            Method::Rk4 => fixed::run(&mut run, &mut rk4::Rk4::new(y0.len()), y0),
            Method::Verlet => fixed::run(&mut run, &mut verlet::Verlet::new(y0.len()), y0),
            Method::Gauss4 => fixed::run(&mut run, &mut gauss::Gauss4::new(y0.len(), options.atol), y0),
            Method::Dopri5 => adaptive::run(&mut run, &mut dopri5::Dopri5::new(y0.len()), y0),
            Method::Taylor => taylor::run(&mut run, y0),
            // Small dimensions get an integrator compiled for their size.
            Method::Dop853 => match y0.len() {
                2 => adaptive::run(&mut run, &mut dop853::Dop853::<2>::new(2), y0),
                4 => adaptive::run(&mut run, &mut dop853::Dop853::<4>::new(4), y0),
                6 => adaptive::run(&mut run, &mut dop853::Dop853::<6>::new(6), y0),
                8 => adaptive::run(&mut run, &mut dop853::Dop853::<8>::new(8), y0),
                10 => adaptive::run(&mut run, &mut dop853::Dop853::<10>::new(10), y0),
                12 => adaptive::run(&mut run, &mut dop853::Dop853::<12>::new(12), y0),
                n => adaptive::run(&mut run, &mut dop853::Dop853::<0>::new(n), y0),
            },
        }
    };
    run.monitor.end();
    Ok(Outcome {
        trajectory: run.recorder.into_trajectory(),
        stop,
        steps: run.steps,
        rejected: run.rejected,
        rhs_evals: run.rhs.evals,
        crossings: run.events.map(EventWatch::into_crossings).unwrap_or_default(),
    })
}

/// Checks everything about a run that can be checked before it starts.
fn validate(system: &dyn OdeSystem, method: Method, y0: &[f64], options: &Options) -> Result<(), SetupError> {
    let (dim, has_taylor_series) = (system.dim(), system.has_taylor_series());
    if y0.len() != dim {
        return Err(SetupError::DimensionMismatch { expected: dim, found: y0.len() });
    }
    if let Some(component) = first_non_finite(y0) {
        return Err(SetupError::NonFiniteInitialState { component });
    }
    let invalid = |name, value, expected| Err(SetupError::InvalidOption { name, value, expected });
    if !options.t0.is_finite() {
        return invalid("t0", options.t0, "a finite time");
    }
    if !options.t_end.is_finite() || options.t_end < options.t0 {
        return invalid("t_end", options.t_end, "a finite time not before t0");
    }
    if let Some(dt) = options.dt.filter(|dt| !(dt.is_finite() && *dt > 0.0)) {
        return invalid("dt", dt, "a positive finite interval");
    }
    if let Some(step) = options.step.filter(|step| !(step.is_finite() && *step > 0.0)) {
        return invalid("step", step, "a positive finite step");
    }
    if !(options.rtol.is_finite() && options.rtol >= 0.0) {
        return invalid("rtol", options.rtol, "a finite tolerance >= 0");
    }
    if !(options.atol.is_finite() && options.atol > 0.0) {
        return invalid("atol", options.atol, "a finite tolerance > 0");
    }
    if !(options.h_min.is_finite() && options.h_min >= 0.0) {
        return invalid("h_min", options.h_min, "a finite step size >= 0");
    }
    if method == Method::Verlet && !dim.is_multiple_of(2) {
        return Err(SetupError::OddDimension { dim });
    }
    if method == Method::Taylor && !has_taylor_series {
        return Err(SetupError::NoTaylorSeries);
    }
    Ok(())
}

/// The index of the first NaN or infinite value, if any.
fn first_non_finite(values: &[f64]) -> Option<usize> {
    values.iter().position(|value| !value.is_finite())
}

/// Fails with [`StepFailure::NonFinite`] if any value is NaN or infinite.
fn check_finite(values: &[f64]) -> Result<(), StepFailure> {
    match first_non_finite(values) {
        Some(component) => Err(StepFailure::NonFinite { component }),
        None => Ok(()),
    }
}

/// Why one step could not be completed; the run maps it to a [`StopReason`]
/// at the time of the last good state.
#[derive(Debug)]
enum StepFailure {
    /// The right-hand side returned an error.
    Rhs(RhsError),
    /// A state or stage value became NaN or infinite.
    NonFinite { component: usize },
    /// The implicit stage equations did not converge.
    NotConverged { iterations: usize },
}

impl StepFailure {
    /// The stop reason for this failure in the step starting at `t`.
    fn stop_at(self, t: f64) -> StopReason {
        match self {
            StepFailure::Rhs(RhsError { message, undetermined: Some(at) }) => {
                StopReason::Undetermined { t, at, message }
            }
            StepFailure::Rhs(error) => StopReason::RhsFailed { t, message: error.message },
            StepFailure::NonFinite { component } => StopReason::NonFinite { t, component },
            StepFailure::NotConverged { iterations } => StopReason::NotConverged { t, iterations },
        }
    }
}

/// The right-hand side with a count of its calls.
struct Rhs<'a> {
    /// The system being integrated.
    system: &'a mut dyn OdeSystem,
    /// The number of calls to `system.rhs` so far.
    evals: usize,
}

impl Rhs<'_> {
    /// Writes `f(t, y)` into `dy`, counting the call.
    fn eval(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), StepFailure> {
        self.evals += 1;
        self.system.rhs(t, y, dy).map_err(StepFailure::Rhs)
    }

    /// The system's Taylor series through `(t, y)` (see
    /// [`OdeSystem::taylor_series`]), counted as one evaluation.
    fn taylor_series(&mut self, t: f64, y: &[f64], order: usize, series: &mut [f64]) -> Result<(), StepFailure> {
        self.evals += 1;
        self.system.taylor_series(t, y, order, series).map_err(StepFailure::Rhs)
    }

    /// Projects an interpolated sample onto the system's manifold, so that
    /// samples inside a step satisfy the same invariants as the steps' ends.
    /// A sample that is not finite, or whose projection fails, is left as
    /// interpolated (the recorder then reports it or keeps it).
    fn project_sample(&mut self, t: f64, y: &mut [f64]) {
        if first_non_finite(y).is_none() {
            let _ = self.system.project(t, y);
        }
    }

    /// Projects an accepted state (see [`OdeSystem::project`]); true when it
    /// changed, and then the state is checked to be finite.
    fn project(&mut self, t: f64, y: &mut [f64]) -> Result<bool, StepFailure> {
        let changed = self.system.project(t, y).map_err(StepFailure::Rhs)?;
        if changed {
            check_finite(y)?;
        }
        Ok(changed)
    }
}

/// Everything a method's driver needs during one run.
struct Run<'a> {
    /// The counted right-hand side.
    rhs: Rhs<'a>,
    /// The caller's monitor.
    monitor: &'a mut dyn Monitor,
    /// Collects the samples.
    recorder: Recorder,
    /// The caller's options (already validated).
    options: &'a Options,
    /// Accepted steps so far.
    steps: usize,
    /// Rejected steps so far.
    rejected: usize,
    /// The events watched, if any.
    events: Option<EventWatch<'a>>,
}

impl Run<'_> {
    /// Ends the run early at the last good state `(t, y)`: records it (if it
    /// is not already the last sample) and returns `stop`.
    fn stop_early(&mut self, t: f64, y: &[f64], stop: StopReason) -> StopReason {
        self.recorder.record_stop(t, y);
        stop
    }

    /// Looks for the events' crossings in the accepted step from `t_a` to
    /// `t_b` and, at a terminal one, records the samples before it and the
    /// state there: then its time and index. `interpolate` is the step's
    /// dense output. Without events, nothing.
    fn watch_events(
        &mut self,
        [t_a, t_b]: [f64; 2],
        y_b: &[f64],
        interpolate: &mut dyn FnMut(f64, &mut [f64]),
    ) -> Result<Option<(f64, usize)>, StepFailure> {
        let Some(watch) = self.events.as_mut() else { return Ok(None) };
        let Some(i) = watch.scan([t_a, t_b], y_b, interpolate, &mut self.rhs)? else { return Ok(None) };
        let crossing = &watch.crossings[i];
        let (t, event) = (crossing.t, crossing.event);
        self.recorder
            .record_inside(t, |t_sample, out| {
                interpolate(t_sample, out);
                self.rhs.project_sample(t_sample, out);
            })
            .map_err(|component| StepFailure::NonFinite { component })?;
        self.recorder.record_stop(t, &crossing.y);
        Ok(Some((t, event)))
    }

    /// Whether the events may cross in the step from `t_a` to `t_b`, judged
    /// on the cubic Hermite interpolant of its ends (see [`EventWatch::may_cross`]).
    fn events_may_cross(&mut self, ends: [f64; 2], y_b: &[f64], h: f64, hermite: dense::HermiteEnds<'_>) -> bool {
        self.events.as_mut().is_some_and(|watch| watch.may_cross(ends, y_b, h, hermite))
    }

    /// Tells the monitor about an accepted step ending at `t`; returns whether
    /// to go on.
    fn keep_going(&mut self, t: f64) -> bool {
        self.monitor.on_step(t)
    }

    /// Counts the accepted step from `(t, y)` to `(t_new, y_new)` whose
    /// events were looked for (`found`, from the method's `finish_step`)
    /// and tells the monitor: `Some(stop)` when the run ends with it (at a
    /// terminal event, a failure, the end time (`last`) or an interruption).
    fn conclude_step(
        &mut self,
        found: Result<Option<(f64, usize)>, StepFailure>,
        (t, y): (f64, &[f64]),
        (t_new, y_new): (f64, &[f64]),
        last: bool,
    ) -> Option<StopReason> {
        match found {
            Ok(None) => {}
            Ok(Some((t_event, event))) => {
                self.steps += 1;
                self.keep_going(t_event);
                return Some(StopReason::Event { t: t_event, event });
            }
            Err(failure) => return Some(self.stop_early(t, y, failure.stop_at(t))),
        }
        self.steps += 1;
        let go_on = self.keep_going(t_new);
        if last {
            return Some(StopReason::Reached);
        }
        (!go_on).then(|| self.stop_early(t_new, y_new, StopReason::Interrupted { t: t_new }))
    }
}

/// `out[i] = y[i] + h * Σ_j a_j k_j[i]` for the stages `k_j = k[j*n..(j+1)*n]`
/// named in `terms` as `(j, a_j)`.
fn stage_state(y: &[f64], h: f64, k: &[f64], terms: &[(usize, f64)], out: &mut [f64]) {
    stage_state_in::<0>(y, h, k, terms, out);
}

/// [`stage_state`] for states of dimension `D` (`0`: any, read from `out`).
#[inline(always)]
fn stage_state_in<const D: usize>(y: &[f64], h: f64, k: &[f64], terms: &[(usize, f64)], out: &mut [f64]) {
    combine_stages_in::<D>(k, terms, out);
    let n = if D == 0 { out.len() } else { D };
    for (out_i, &y_i) in out[..n].iter_mut().zip(&y[..n]) {
        *out_i = y_i + h * *out_i;
    }
}

/// `out[i] = Σ_j a_j k_j[i]` for the stages `k_j = k[j*n..(j+1)*n]` named in
/// `terms` as `(j, a_j)`, summed in the order of `terms` from −0 (as
/// `Iterator::sum` does), a stage at a time so that the loops over `i` run
/// over contiguous slices; for states of dimension `D` (`0`: any, read from
/// `out`).
#[inline(always)]
fn combine_stages_in<const D: usize>(k: &[f64], terms: &[(usize, f64)], out: &mut [f64]) {
    if D != 0 {
        return combine_fixed::<D>(k, terms, out);
    }
    // The dimensions of small mechanical systems (2 per coordinate) get
    // loops of a fixed length, unrolled.
    match out.len() {
        1 => combine_fixed::<1>(k, terms, out),
        2 => combine_fixed::<2>(k, terms, out),
        4 => combine_fixed::<4>(k, terms, out),
        6 => combine_fixed::<6>(k, terms, out),
        8 => combine_fixed::<8>(k, terms, out),
        10 => combine_fixed::<10>(k, terms, out),
        12 => combine_fixed::<12>(k, terms, out),
        14 => combine_fixed::<14>(k, terms, out),
        16 => combine_fixed::<16>(k, terms, out),
        n => {
            out.fill(-0.0);
            for &(j, a) in terms {
                for (out_i, &k_i) in out.iter_mut().zip(&k[j * n..(j + 1) * n]) {
                    *out_i += a * k_i;
                }
            }
        }
    }
}

/// [`combine_stages_in`] for `out.len() == N`.
#[inline(always)]
fn combine_fixed<const N: usize>(k: &[f64], terms: &[(usize, f64)], out: &mut [f64]) {
    let mut sum = [-0.0; N];
    for &(j, a) in terms {
        let stage = &k[j * N..(j + 1) * N];
        for i in 0..N {
            sum[i] += a * stage[i];
        }
    }
    out[..N].copy_from_slice(&sum);
}
