//! Lyapunov exponents (`lyapunov [T] [spectrum]`): the motion from the
//! initial state with its tangent equations, compiled from the symbolic
//! derivatives of the equations of motion, integrated by Benettin's method
//! with the settings of the last `simulate`.

use std::time::Instant;

use crate::Error;
use crate::numeric::lyapunov::{benettin, benettin_from, initial_tangents, orthonormalise};
use crate::numeric::ode::{Method, Monitor, Options};
use crate::simulation::CompiledTangent;
use crate::simulation::constrained::ConstrainedRhs;
use crate::simulation::constrained_tangent::ConstrainedTangentFlow;

use super::Engine;
use super::error::EngineError;
use super::report::{LyapunovReport, RunSummary};
use super::section::replay;
use super::settings::RunSettings;

/// The time of `lyapunov` when none is given.
pub const DEFAULT_LYAPUNOV_TIME: f64 = 1000.0;
/// The tangent vectors are re-orthonormalised this many times over the run.
pub const LYAPUNOV_INTERVALS: f64 = 1000.0;

impl Engine {
    /// The largest Lyapunov exponent (or, with `spectrum`, all 2n, or as
    /// many as a constraint manifold has dimensions) of the motion from the
    /// initial state over `[0, t_end]` (default
    /// [`DEFAULT_LYAPUNOV_TIME`]), in 1/time: the tangent vectors are
    /// re-orthonormalised every `t_end / 1000`, and the estimate after each
    /// interval is the report's history. The method, tolerances and inputs
    /// are the last `simulate`'s (DOP853 at 10⁻⁹ before any, and DOP853 at
    /// its tolerances after `method taylor`), in (q, q').
    /// An interrupted run keeps the estimate of the intervals it finished.
    ///
    /// # Errors
    ///
    /// [`EngineError::LyapunovTime`] for a time that is not positive,
    /// [`EngineError::CannotStart`] for settings the integrator refuses,
    /// and as [`Engine::compiled`].
    pub fn lyapunov(
        &mut self,
        t_end: Option<f64>,
        spectrum: bool,
        monitor: &mut dyn Monitor,
    ) -> Result<LyapunovReport, Error> {
        let t_end = t_end.unwrap_or(DEFAULT_LYAPUNOV_TIME);
        if !(t_end.is_finite() && t_end > 0.0) {
            return Err(EngineError::LyapunovTime { t: t_end }.into());
        }
        let base = self.last_settings.clone().unwrap_or_else(|| RunSettings::new(t_end));
        let settings = replay(&base, Some(t_end));
        self.drive(&settings.inputs)?;
        let (y0, _) = self.consistent_initial_state()?;
        let start = Instant::now();
        let k = if spectrum { self.phase_dimension()? } else { 1 };
        self.compiled()?;
        let loaded = self.loaded()?;
        let compiled = loaded.derived.compiled.as_ref().ok_or(EngineError::NoModel)?;
        let n = compiled.n;
        // The tangent equations have no Taylor series here: after a run of
        // `method taylor` they are integrated by DOP853 at its tolerances
        // (the report names the method used).
        let method = match settings.method {
            None | Some(Method::Taylor) => Method::Dop853,
            Some(method) => method,
        };
        let mut options = Options::new(0.0, t_end).with_tolerances(settings.rtol, settings.atol);
        if !method.is_adaptive() {
            options = options.with_step(settings.dt.unwrap_or(base.t_end / 1000.0));
        }
        let interval = t_end / LYAPUNOV_INTERVALS;
        let (found, compile, integrate) = match ConstrainedRhs::new(compiled) {
            // On a constraint manifold: the starting vectors in its tangent space.
            Some(rhs) => {
                let mut flow = ConstrainedTangentFlow::new(rhs, k);
                let mut tangents = initial_tangents(2 * n, 2 * n);
                flow.project_tangents(0.0, &y0, &mut tangents);
                orthonormalise(&mut tangents, 2 * n, 2 * n);
                tangents.truncate(2 * n * k);
                let compile = start.elapsed().as_secs_f64();
                let begun = Instant::now();
                let found = benettin_from(&mut flow, (2 * n, k), method, (&y0, &tangents), &options, interval, monitor);
                (found, compile, begun.elapsed().as_secs_f64())
            }
            None => {
                let tangent = CompiledTangent::compile(&loaded.system, compiled)?;
                let compile = start.elapsed().as_secs_f64();
                let mut flow = tangent.flow(compiled, k);
                let begun = Instant::now();
                let found = benettin(&mut flow, (2 * n, k), method, &y0, &options, interval, monitor);
                (found, compile, begun.elapsed().as_secs_f64())
            }
        };
        let found = found.map_err(EngineError::CannotStart)?;
        let mut timing = self.timing.clone();
        timing.compile = compile;
        timing.integrate = integrate;
        let report = LyapunovReport {
            exponents: found.exponents,
            history: found.history,
            state: found.y.iter().enumerate().map(|(i, &v)| (compiled.state_name(i), v)).collect(),
            interval,
            conservative: compiled.energy_conserved,
            run: RunSummary {
                t_end,
                t: found.t,
                stop: found.stop,
                method,
                rtol: settings.rtol,
                atol: settings.atol,
                steps: found.steps,
                rhs_evals: found.rhs_evals,
                timing,
            },
        };
        self.last_lyapunov = Some(report.clone());
        Ok(report)
    }

    /// The number of exponents of a whole spectrum: 2n, or on a constraint
    /// manifold its dimension at the initial state.
    ///
    /// # Errors
    ///
    /// As [`Engine::compiled`] and the consistent initial state.
    pub(super) fn phase_dimension(&mut self) -> Result<usize, Error> {
        let (y0, _) = self.consistent_initial_state()?;
        let compiled = self.compiled()?;
        Ok(match ConstrainedRhs::new(compiled) {
            Some(rhs) => ConstrainedTangentFlow::new(rhs, 1).manifold_dimension(0.0, &y0),
            None => 2 * compiled.n,
        })
    }

    /// The report of the last [`Engine::lyapunov`], if any.
    pub fn last_lyapunov(&self) -> Option<&LyapunovReport> {
        self.last_lyapunov.as_ref()
    }
}
