//! A whole simulation: integrate from the initial state and track the
//! energy function when it is conserved (constrained systems go through
//! `constrained`).

use crate::numeric::ode::{self, EventFunctions, Method, Monitor, NoEvents, Options, Outcome, SetupError};

use super::compiled::CompiledSystem;
use super::rhs::MechanicalRhs;

/// How well the energy function was kept.
#[derive(Clone, Debug, PartialEq)]
pub struct EnergyStats {
    /// h at the start.
    pub initial: f64,
    /// h at the last sample.
    pub final_: f64,
    /// max |h − h₀| / |h₀| over the samples (absolute when h₀ = 0).
    pub max_rel_drift: f64,
    /// Whether h is the Jacobi integral T₂ − T₀ + V, not the energy T + V
    /// (a rotating frame or a prescribed motion).
    pub jacobi: bool,
}

/// The outcome of a run plus energy bookkeeping.
#[derive(Clone, Debug)]
pub struct Simulation {
    /// Trajectory, stop reason and costs.
    pub outcome: Outcome,
    /// Energy statistics, when h is conserved.
    pub energy: Option<EnergyStats>,
    /// The method used.
    pub method: Method,
    /// What the second half of each state holds.
    pub variables: StateVariables,
    /// The constraint multipliers at every sample (constrained systems only).
    pub multipliers: Option<super::constrained::MultiplierTrack>,
}

/// The second half of a state: velocities (a Lagrangian run, y = (q, q'))
/// or momenta (a canonical run, y = (q, p)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StateVariables {
    /// y = (q, q').
    Velocities,
    /// y = (q, p).
    Momenta,
}

/// Integrates `system` from `y0 = (q, q')`.
pub fn simulate(
    system: &CompiledSystem,
    y0: &[f64],
    method: Method,
    options: &Options,
    monitor: &mut dyn Monitor,
) -> Result<Simulation, SetupError> {
    simulate_with_events(system, y0, method, options, monitor, &mut NoEvents)
}

/// [`simulate`], watching `events` (functions of (t, q, q')): their
/// crossings are in the outcome, and a terminal one ends the run there.
pub fn simulate_with_events(
    system: &CompiledSystem,
    y0: &[f64],
    method: Method,
    options: &Options,
    monitor: &mut dyn Monitor,
    events: &mut dyn EventFunctions,
) -> Result<Simulation, SetupError> {
    if method == Method::Taylor {
        // Only a model without constraints or switching has the series.
        let mut rhs = super::taylor::TaylorRhs::new(system).map_err(|_| SetupError::NoTaylorSeries)?;
        rhs.prepare(ode::taylor_order(options.rtol, options.atol));
        return simulate_series(system, &mut rhs, y0, options, monitor, events);
    }
    if let Some(rhs) = super::constrained::ConstrainedRhs::new(system) {
        return super::constrained::simulate(rhs, y0, method, options, monitor, events);
    }
    let mut rhs = MechanicalRhs::new(system);
    let outcome = integrate(system, &mut rhs, method, y0, options, monitor, events)?;
    let energy = system.energy_conserved.then(|| energy_stats(system, &outcome)).flatten();
    Ok(Simulation { outcome, energy, method, variables: StateVariables::Velocities, multipliers: None })
}

/// A run of `method taylor` with a series already built (and prepared:
/// see [`super::TaylorRhs::prepare`]) for `system`.
///
/// # Errors
///
/// [`SetupError`] when the run cannot start.
pub fn simulate_series(
    system: &CompiledSystem,
    rhs: &mut super::taylor::TaylorRhs<'_>,
    y0: &[f64],
    options: &Options,
    monitor: &mut dyn Monitor,
    events: &mut dyn EventFunctions,
) -> Result<Simulation, SetupError> {
    let outcome = ode::integrate_with_events(rhs, Method::Taylor, y0, options, monitor, events)?;
    let energy = system.energy_conserved.then(|| energy_stats(system, &outcome)).flatten();
    Ok(Simulation { outcome, energy, method: Method::Taylor, variables: StateVariables::Velocities, multipliers: None })
}

/// Integrates `rhs`, the right-hand side of `system`, across the
/// switching surfaces of its forces when it has any.
pub(super) fn integrate(
    system: &CompiledSystem,
    rhs: &mut dyn ode::OdeSystem,
    method: Method,
    y0: &[f64],
    options: &Options,
    monitor: &mut dyn Monitor,
    events: &mut dyn EventFunctions,
) -> Result<Outcome, SetupError> {
    match &system.switching {
        None => ode::integrate_with_events(rhs, method, y0, options, monitor, events),
        Some(switching) => {
            let mut surfaces = switching.with_params(&system.params);
            ode::integrate_switched(rhs, method, y0, options, monitor, events, &mut surfaces)
        }
    }
}

/// h over the samples; `None` when it is undefined somewhere on them (a
/// run that blew up), so no non-finite number is ever reported.
pub(super) fn energy_stats(system: &CompiledSystem, outcome: &Outcome) -> Option<EnergyStats> {
    let mut vars = vec![0.0; 1 + 2 * system.n];
    let traj = &outcome.trajectory;
    let initial = system.energy_at(traj.t[0], traj.state(0), &mut vars);
    let mut max_rel_drift: f64 = 0.0;
    let mut last = initial;
    let scale = if initial != 0.0 { initial.abs() } else { 1.0 };
    for (t, y) in traj.iter() {
        let h = system.energy_at(t, y, &mut vars);
        max_rel_drift = max_rel_drift.max((h - initial).abs() / scale);
        last = h;
    }
    [initial, last, max_rel_drift].iter().all(|x| x.is_finite()).then_some(EnergyStats {
        initial,
        final_: last,
        max_rel_drift,
        jacobi: system.energy_is_jacobi,
    })
}

/// The tolerances of the short run that reaches a time between two samples.
pub const REFINE_TOLERANCE: f64 = 1e-12;

/// The state of `sim` at time `t` within it (in its own variables: (q, q'),
/// or (q, p) for a canonical run): the stored sample at `t`, or the state
/// reached by `refine` (a run with the options given: DOP853 at
/// rtol = atol = 10⁻¹² from the last sample before `t`), so that a query
/// between two long steps is as accurate as the run itself; `None` when `t`
/// is outside the run or that short run fails.
pub fn state_at_time(
    sim: &Simulation,
    t: f64,
    refine: impl FnOnce(&[f64], &Options) -> Option<Simulation>,
) -> Option<Vec<f64>> {
    let traj = &sim.outcome.trajectory;
    let (first, (last, _)) = (*traj.t.first()?, traj.last()?);
    if !(first..=last).contains(&t) {
        return None;
    }
    let k = traj.t.partition_point(|&s| s <= t).saturating_sub(1);
    let (t_k, y_k) = (traj.t[k], traj.state(k));
    if t_k == t {
        return Some(y_k.to_vec());
    }
    advance(t_k, y_k, t, refine)
}

/// The state at `t1` reached from `y0` at `t0` by `refine` (a run with the
/// options given: DOP853 at rtol = atol = 10⁻¹²); `None` when that run
/// fails or stops short.
pub fn advance(
    t0: f64,
    y0: &[f64],
    t1: f64,
    refine: impl FnOnce(&[f64], &Options) -> Option<Simulation>,
) -> Option<Vec<f64>> {
    let options = Options { t0, t_end: t1, rtol: REFINE_TOLERANCE, atol: REFINE_TOLERANCE, ..Options::default() };
    let refined = refine(y0, &options)?;
    let (t_end, y) = refined.outcome.trajectory.last()?;
    (t_end == t1).then(|| y.to_vec())
}
