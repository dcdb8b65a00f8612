//! Runs: `simulate` (compiled on first use, from the initial state moved
//! onto the constraints first when the model has them), `simulate …
//! canonical` (Hamilton's equations in phase space), and what is read off
//! the last trajectory: its samples with accelerations (for plots), and
//! tables of the state, multipliers and any expressions (for export).

use std::time::Instant;

use crate::Error;
use crate::derive::StateValues;
use crate::numeric::ode::{Method, Monitor, NoEvents, Options, taylor_order};
use crate::simulation::{
    CanonicalRhs, CompiledHamiltonian, CompiledSystem, ConstrainedRhs, MechanicalRhs, NoSeries, Samples, Simulation,
    StateVariables, TaylorRhs, simulate, simulate_canonical, simulate_canonical_with_events, simulate_series,
    simulate_with_events,
};

use super::Engine;
use super::domains::coordinate_domains;
use super::error::{ConstrainedFeature, EngineError, TrajectoryUse};
use super::events::EventPlan;
use super::expression::Expressions;
use super::report::{CrossingReport, EventReport, SimReport, Timing, Warning};
use super::settings::RunSettings;

/// The initial state, on the constraints, with what is known there.
pub(super) struct Start {
    /// The coordinates.
    pub q: Vec<f64>,
    /// The velocities.
    pub v: Vec<f64>,
    /// The accelerations (`None` where M is singular).
    pub acc: Option<Vec<f64>>,
    /// The multipliers of a constrained model.
    pub multipliers: Option<Vec<f64>>,
}

impl Start {
    /// The values of this state at time `t` with `params`, for the valuation.
    pub fn values<'a>(&'a self, t: f64, params: &'a [f64]) -> StateValues<'a> {
        StateValues {
            t,
            params,
            q: &self.q,
            v: &self.v,
            acc: self.acc.as_deref(),
            multipliers: self.multipliers.as_deref(),
        }
    }
}

/// What one run gave, before it becomes a report.
pub(super) struct Integrated {
    /// The run.
    pub sim: Simulation,
    /// Its initial state.
    pub y0: Vec<f64>,
    /// What was changed to make it possible.
    pub warnings: Vec<Warning>,
    /// Seconds per stage.
    pub timing: Timing,
    /// Whether its states are (q, p).
    pub canonical: bool,
    /// The name of state component `i`.
    pub state_name: Box<dyn Fn(usize) -> String>,
}

/// A table of values along a trajectory: one row per sample.
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectoryTable {
    /// The column names: `t`, every `q`, every `q'` (or `p_q` in phase
    /// space), every multiplier, then one per expression (named by the caller).
    pub header: Vec<String>,
    /// The rows, each as long as the header.
    pub rows: Vec<Vec<f64>>,
}

impl Engine {
    /// The compiled kernels of the model, compiled on first use, with the
    /// current parameter values.
    ///
    /// # Errors
    ///
    /// [`EngineError::NoModel`], or [`Error::Jit`] (a bug in mech, or an
    /// unsupported machine).
    pub fn compiled(&mut self) -> Result<&CompiledSystem, Error> {
        let params = self.parameter_values();
        let loaded = self.loaded.as_mut().ok_or(EngineError::NoModel)?;
        if loaded.derived.compiled.is_none() {
            let start = Instant::now();
            let compiled = CompiledSystem::compile(&loaded.system, params.clone())?;
            self.timing.compile = start.elapsed().as_secs_f64();
            loaded.derived.compiled = Some(compiled);
        }
        let compiled = loaded.derived.compiled.as_mut().ok_or(EngineError::NoModel)?;
        compiled.params = params;
        Ok(compiled)
    }

    /// The canonical kernels, compiled on first use, with the current parameter values.
    ///
    /// # Errors
    ///
    /// As [`Engine::hamiltonian`], and [`Error::Jit`].
    pub fn compiled_hamiltonian(&mut self) -> Result<&CompiledHamiltonian, Error> {
        let h = self.hamiltonian_of_model(ConstrainedFeature::Canonical)?;
        let params = self.parameter_values();
        let loaded = self.loaded.as_mut().ok_or(EngineError::NoModel)?;
        if loaded.derived.compiled_hamiltonian.is_none() {
            let start = Instant::now();
            let compiled = CompiledHamiltonian::compile(&loaded.system, &h, params.clone())?;
            self.timing.compile = start.elapsed().as_secs_f64();
            loaded.derived.compiled_hamiltonian = Some(compiled);
        }
        let compiled = loaded.derived.compiled_hamiltonian.as_mut().ok_or(EngineError::NoModel)?;
        compiled.params = params;
        Ok(compiled)
    }

    /// The initial state y0 = (q, q') with the values set applied and, when
    /// the model has constraints, moved onto them (with a warning naming
    /// what moved).
    ///
    /// # Errors
    ///
    /// [`EngineError::InconsistentInitialState`] when the constraints cannot
    /// hold near it, and as [`Engine::compiled`].
    pub fn consistent_initial_state(&mut self) -> Result<(Vec<f64>, Vec<Warning>), Error> {
        let (q, v) = self.initial_state()?;
        let mut y0 = q;
        y0.extend(v);
        if self.loaded()?.system.constraints.is_empty() {
            return Ok((y0, Vec::new()));
        }
        self.compiled()?;
        let loaded = self.loaded()?;
        let Some(compiled) = loaded.derived.compiled.as_ref() else { return Err(EngineError::NoModel.into()) };
        let Some(mut rhs) = ConstrainedRhs::new(compiled) else { return Ok((y0, Vec::new())) };
        let projection = rhs.consistent_initial_state(0.0, &y0).map_err(|error| {
            let span = loaded
                .system
                .constraints
                .get(error.constraint())
                .map_or(loaded.system.model.lagrangian_span, |c| c.span);
            EngineError::InconsistentInitialState { error, span }
        })?;
        let mut warnings = Vec::new();
        if !projection.changes.is_empty() {
            let moved = projection.changes.iter().map(|&(i, old, new)| (compiled.state_name(i), old, new)).collect();
            warnings.push(Warning::MovedOntoConstraints(moved));
        }
        Ok((projection.state, warnings))
    }

    /// The initial state as `print` sees it: on the constraints, with the
    /// accelerations and multipliers there; `None` for a constrained model
    /// whose constraint forces cannot be solved for there (then nothing is
    /// known of its motion).
    pub(super) fn state_at_start(&mut self) -> Result<Option<Start>, Error> {
        if self.loaded()?.system.constraints.is_empty() {
            let (q, v) = self.initial_state()?;
            let acc = self.accelerations_at(&q, &v);
            return Ok(Some(Start { q, v, acc, multipliers: None }));
        }
        let (y, _) = self.consistent_initial_state()?;
        let n = y.len() / 2;
        let compiled = self.compiled()?;
        let m = compiled.constraints.as_ref().map_or(0, |c| c.len());
        let (mut acc, mut lambda) = (vec![0.0; n], vec![0.0; m]);
        let solved =
            ConstrainedRhs::new(compiled).is_some_and(|mut rhs| rhs.solve(0.0, &y, &mut acc, &mut lambda).is_ok());
        Ok(solved.then(|| Start { q: y[..n].to_vec(), v: y[n..].to_vec(), acc: Some(acc), multipliers: Some(lambda) }))
    }

    /// q'' at (q, q') and t = 0 of an unconstrained model, from M and F
    /// evaluated symbolically (nothing compiled); `None` where M is singular.
    fn accelerations_at(&self, q: &[f64], v: &[f64]) -> Option<Vec<f64>> {
        let loaded = self.loaded().ok()?;
        let system = &loaded.system;
        let params = self.parameter_values();
        let at = StateValues { t: 0.0, params: &params, q, v, acc: None, multipliers: None };
        let arena = &system.model.arena;
        let n = q.len();
        let mut m = loaded.valuation.eval_many(arena, &system.mass_matrix, &at);
        let mut f = loaded.valuation.eval_many(arena, &system.forcing, &at);
        let (mut backup, mut pivots) = (vec![0.0; n * n], vec![0; n]);
        crate::numeric::linalg::solve_in_place(&mut m, &mut f, n, &mut backup, &mut pivots).ok()?;
        Some(f)
    }

    /// Integrates from the initial state and keeps the trajectory (also when
    /// the run stops early: the report's `stop` says why). The monitor sees
    /// the run's progress and can stop it. Events in the settings are
    /// watched: their crossings are in the report, and a terminal one ends
    /// the run there.
    ///
    /// # Errors
    ///
    /// [`EngineError::TaylorNotApplicable`], [`EngineError::VerletWithConstraints`], [`EngineError::VerletNotSeparable`]
    /// and the canonical ones (see [`RunSettings::canonical`]) for a method
    /// that does not apply, [`EngineError::CannotStart`] for settings the
    /// integrator refuses, as [`Engine::expressions`] for an event's
    /// expression, and as [`Engine::consistent_initial_state`].
    pub fn simulate(&mut self, settings: &RunSettings, monitor: &mut dyn Monitor) -> Result<SimReport, Error> {
        if settings.canonical && !settings.inputs.is_empty() {
            return Err(EngineError::CanonicalInputs.into());
        }
        self.drive(&settings.inputs)?;
        let plan = self.event_plan(&settings.events)?;
        let run = self.integrate(settings, &plan, monitor)?;
        let mut report = report_of(&*run.state_name, &run.sim, &run.y0, settings, run.timing, run.canonical);
        report.warnings = run.warnings;
        report.warnings.extend(self.domain_warnings(&run.sim));
        report.units = self.units_of(report.state.iter().map(|(name, _)| name.clone()));
        report.along = self.system().and_then(|s| s.model.is_path().then(|| s.model.independent().to_string()));
        self.last_run = Some(run.sim);
        self.last_settings = Some(settings.clone());
        Ok(report)
    }

    /// One run with the settings' method and options, watching the events
    /// of `plan`, from the initial state; the last run is not changed.
    pub(super) fn integrate(
        &mut self,
        settings: &RunSettings,
        plan: &EventPlan,
        monitor: &mut dyn Monitor,
    ) -> Result<Integrated, Error> {
        if settings.canonical {
            return self.integrate_in_phase_space(settings, plan, monitor);
        }
        let method = settings.method.unwrap_or(Method::Dop853);
        let system = &self.loaded()?.system;
        if method == Method::Verlet {
            if !system.constraints.is_empty() {
                return Err(EngineError::VerletWithConstraints.into());
            }
            if !crate::derive::conservation::separable(system) {
                return Err(EngineError::VerletNotSeparable.into());
            }
        }
        let (y0, warnings) = self.consistent_initial_state()?;
        let options = options_of(settings);
        let reused = self.loaded()?.derived.compiled.is_some();
        self.compiled()?;
        let events = self.compile_events(plan)?;
        let mut timing = self.timing.clone();
        if reused {
            // No time went into compiling for this run.
            timing.compile = 0.0;
        }
        let derived = &self.loaded()?.derived;
        let compiled = derived.compiled.as_ref().ok_or(EngineError::NoModel)?;
        // The series of `method taylor`, compiled before the run (its time is
        // compile time) or kept from a run with the same parameters and order.
        let mut series = None;
        let mut fresh = None;
        if method == Method::Taylor {
            let start = Instant::now();
            let mut rhs = TaylorRhs::new(compiled).map_err(EngineError::TaylorNotApplicable)?;
            let order = taylor_order(options.rtol, options.atol);
            let key: Vec<u64> = compiled.params.iter().map(|p| p.to_bits()).collect();
            match &derived.series {
                Some((params, o, kernel)) if *params == key && *o == order => rhs.use_compiled(order, kernel.clone()),
                _ => {
                    rhs.prepare(order);
                    fresh = rhs.compiled().map(|kernel| (key, order, kernel.clone()));
                }
            }
            timing.compile += start.elapsed().as_secs_f64();
            series = Some(rhs);
        }
        let start = Instant::now();
        let sim = match (&events, &mut series) {
            (None, Some(rhs)) => simulate_series(compiled, rhs, &y0, &options, monitor, &mut NoEvents),
            (Some(events), Some(rhs)) => {
                simulate_series(compiled, rhs, &y0, &options, monitor, &mut events.at(compiled))
            }
            (None, None) => simulate(compiled, &y0, method, &options, monitor),
            (Some(events), None) => {
                simulate_with_events(compiled, &y0, method, &options, monitor, &mut events.at(compiled))
            }
        }
        .map_err(EngineError::CannotStart)?;
        timing.integrate = start.elapsed().as_secs_f64();
        let names: Vec<String> = (0..2 * compiled.n).map(|i| compiled.state_name(i)).collect();
        drop(series);
        if let Some(fresh) = fresh {
            self.loaded_mut()?.derived.series = Some(fresh);
        }
        self.timing.integrate = timing.integrate;
        Ok(Integrated {
            sim,
            y0,
            warnings,
            timing,
            canonical: false,
            state_name: Box::new(move |i| names.get(i).cloned().unwrap_or_default()),
        })
    }

    /// Makes the compiled system the model driven by `inputs` (each input,
    /// declared with `input`, replaced by its expression of t: the model is
    /// derived again with the substitution and compiled), or the model
    /// itself when there are none; kept until the inputs change, so that
    /// queries of the run (`print … at t = …`) follow the same equations.
    ///
    /// # Errors
    ///
    /// [`EngineError::NotAnInput`], [`EngineError::NotANumber`] and
    /// [`EngineError::InputNotOfTime`] for a bad input, [`Error::Invalid`]
    /// for an expression that does not lower, [`Error::Derive`] and
    /// [`Error::Jit`] when the driven model cannot be derived or compiled.
    pub(super) fn drive(&mut self, inputs: &[(String, crate::syntax::ast::Expr)]) -> Result<(), Error> {
        let loaded = self.loaded()?;
        let mut model = loaded.system.model.clone();
        let declared: Vec<String> = model.params.iter().filter(|p| p.input).map(|p| p.name.clone()).collect();
        let mut substitution = std::collections::HashMap::new();
        let mut key = Vec::new();
        for (name, e) in inputs {
            let Some(symbol) = model.params.iter().find(|p| p.input && p.name == *name).map(|p| p.symbol) else {
                return Err(EngineError::NotAnInput { name: name.clone(), inputs: declared }.into());
            };
            let value = model.lower_expression(e).map_err(|err| self.invalid(err.to_diagnostic().into()))?;
            let crate::model::Value::Scalar(s) = value else {
                return Err(EngineError::NotANumber { what: format!("the input `{name}`") }.into());
            };
            let mut state: Vec<crate::symbolic::SymbolId> =
                model.coords.iter().flat_map(|c| [c.q, c.velocity, c.acceleration]).collect();
            state.extend(model.constraints.iter().map(|c| c.multiplier));
            if model.arena.depends_on_any(s, &state) {
                return Err(EngineError::InputNotOfTime { name: name.clone() }.into());
            }
            key.push((name.clone(), model.arena.to_text(s)));
            substitution.insert(symbol, s);
        }
        if key == loaded.derived.compiled_inputs {
            return Ok(());
        }
        let driven = if key.is_empty() {
            None
        } else {
            let arena = &mut model.arena;
            let mut put = |e: &mut crate::symbolic::ExprId| *e = arena.substitute(*e, &substitution);
            put(&mut model.lagrangian);
            model.kinetic.as_mut().map(&mut put);
            model.potential.as_mut().map(&mut put);
            model.forces.iter_mut().for_each(&mut put);
            put(&mut model.dissipation);
            model.constraints.iter_mut().for_each(|c| put(&mut c.function));
            for point in &mut model.points {
                put(&mut point.mass);
                point.position.iter_mut().for_each(&mut put);
            }
            let system = crate::derive::System::derive(model)?;
            let start = Instant::now();
            let compiled = CompiledSystem::compile(&system, self.parameter_values())?;
            self.timing.compile = start.elapsed().as_secs_f64();
            Some(compiled)
        };
        let loaded = self.loaded.as_mut().ok_or(EngineError::NoModel)?;
        loaded.derived.compiled = driven;
        loaded.derived.series = None;
        loaded.derived.compiled_inputs = key;
        loaded.derived.driven_by = inputs.to_vec();
        Ok(())
    }

    /// Integrates Hamilton's equations from the initial state (its momenta
    /// from `init`'s q and q').
    fn integrate_in_phase_space(
        &mut self,
        settings: &RunSettings,
        plan: &EventPlan,
        monitor: &mut dyn Monitor,
    ) -> Result<Integrated, Error> {
        if settings.method == Some(Method::Taylor) {
            return Err(EngineError::TaylorNotApplicable(NoSeries::Canonical).into());
        }
        let h = self.hamiltonian_of_model(ConstrainedFeature::Canonical)?;
        let method = match settings.method {
            Some(Method::Verlet) if !h.verlet_applies() => {
                return Err(EngineError::VerletHamiltonianNotSeparable { separable: h.separable }.into());
            }
            Some(method) => method,
            None if h.energy_conserved && settings.dt.is_some() => {
                if h.verlet_applies() {
                    Method::Verlet
                } else {
                    Method::Gauss4
                }
            }
            None => Method::Dop853,
        };
        let (q, v) = self.initial_state()?;
        let options = options_of(settings);
        let compiled = self.compiled_hamiltonian()?.clone();
        let y0 = compiled.phase_point(0.0, &q, &v);
        if let Some(i) = y0.iter().position(|x| !x.is_finite()) {
            return Err(EngineError::SingularInitialMomentum { name: compiled.state_name(i) }.into());
        }
        let events = self.compile_events(plan)?;
        let lagrangian = match events {
            Some(_) => Some(self.compiled()?.clone()),
            None => None,
        };
        let start = Instant::now();
        let sim = match (&events, &lagrangian) {
            (Some(events), Some(lagrangian)) => {
                simulate_canonical_with_events(&compiled, &y0, method, &options, monitor, &mut events.at(lagrangian))
            }
            _ => simulate_canonical(&compiled, &y0, method, &options, monitor),
        }
        .map_err(|e| match e {
            crate::simulation::canonical::CanonicalError::Singular(e) => EngineError::SingularPhaseSpace(e),
            crate::simulation::canonical::CanonicalError::Setup(e) => EngineError::CannotStart(e),
            crate::simulation::canonical::CanonicalError::NotSeparable => {
                EngineError::VerletHamiltonianNotSeparable { separable: h.separable }
            }
        })?;
        self.timing.integrate = start.elapsed().as_secs_f64();
        let names: Vec<String> = (0..2 * compiled.n).map(|i| compiled.state_name(i)).collect();
        Ok(Integrated {
            sim,
            y0,
            warnings: Vec::new(),
            timing: self.timing.clone(),
            canonical: true,
            state_name: Box::new(move |i| names.get(i).cloned().unwrap_or_default()),
        })
    }

    /// A warning for each coordinate the run took outside its declared
    /// domain, at the first sample outside (q is the first half of every
    /// state, of canonical runs too).
    fn domain_warnings(&self, sim: &Simulation) -> Vec<Warning> {
        let Ok(loaded) = self.loaded() else { return Vec::new() };
        let coords = &loaded.system.model.coords;
        let Ok(domains) = coordinate_domains(&loaded.system, &self.parameter_values()) else { return Vec::new() };
        let mut warnings = Vec::new();
        for (c, (coord, domain)) in coords.iter().zip(domains).enumerate() {
            let Some(domain) = domain else { continue };
            let size = [domain.lo, domain.hi].iter().filter(|x| x.is_finite()).fold(1.0_f64, |acc, x| acc.max(x.abs()));
            let slack = 1e-9 * size;
            let outside = sim.outcome.trajectory.iter().find(|(_, y)| !domain.contains(y[c], coord.angle, slack));
            if let Some((t, y)) = outside {
                warnings.push(Warning::LeftDomain { coordinate: coord.name.clone(), domain, t, value: y[c] });
            }
        }
        warnings
    }

    /// The last run and the compiled kernels, checked to belong together.
    ///
    /// # Errors
    ///
    /// [`EngineError::NoTrajectory`] before any run, [`EngineError::EmptyTrajectory`],
    /// [`EngineError::TrajectoryOutdated`] when the model changed its
    /// number of coordinates since.
    pub(super) fn run_and_kernels(&mut self, purpose: TrajectoryUse) -> Result<(Simulation, CompiledSystem), Error> {
        self.loaded()?;
        let Some(sim) = self.last_run.clone() else { return Err(EngineError::NoTrajectory(purpose).into()) };
        if sim.outcome.trajectory.is_empty() {
            return Err(EngineError::EmptyTrajectory.into());
        }
        let compiled = self.compiled()?.clone();
        if sim.outcome.trajectory.dim != 2 * compiled.n {
            return Err(EngineError::TrajectoryOutdated.into());
        }
        Ok((sim, compiled))
    }

    /// The samples of the last run with their accelerations, refined by
    /// Hermite interpolation to at least `min_points`, or thinned to at
    /// most `max_points`.
    ///
    /// # Errors
    ///
    /// [`EngineError::NoTrajectory`] before any run, [`EngineError::EmptyTrajectory`],
    /// [`EngineError::TrajectoryOutdated`] when the model changed its number of
    /// coordinates since.
    pub fn samples(&mut self, min_points: usize, max_points: usize) -> Result<Samples, Error> {
        let (sim, compiled) = self.run_and_kernels(TrajectoryUse::Plot)?;
        Ok(Samples::from_run(&sim, &compiled, min_points, max_points))
    }

    /// The values of scalar expressions at every sample (t, q, q', q'' and
    /// the parameters known there), one column per expression.
    ///
    /// # Errors
    ///
    /// [`EngineError::UndefinedOnTrajectory`] at the first sample where one is not finite.
    pub fn columns(&self, exprs: &Expressions, scalars: &[usize], samples: &Samples) -> Result<Vec<Vec<f64>>, Error> {
        let loaded = self.loaded()?;
        let params = self.parameter_values();
        let n = samples.n;
        let mut out = Vec::with_capacity(scalars.len());
        for &i in scalars {
            let Some(e) = exprs.scalar(i) else { continue };
            let mut column = Vec::with_capacity(samples.len());
            for k in 0..samples.len() {
                let y = samples.state(k);
                let at = StateValues {
                    t: samples.t[k],
                    params: &params,
                    q: &y[..n],
                    v: &y[n..],
                    acc: Some(samples.acc(k)),
                    multipliers: None,
                };
                let value = loaded.valuation.eval(&exprs.arena, e, &at);
                if !value.is_finite() {
                    return Err(EngineError::UndefinedOnTrajectory { index: i, t: samples.t[k] }.into());
                }
                column.push(value);
            }
            out.push(column);
        }
        Ok(out)
    }

    /// The last trajectory as a table: t, every q, every q' (every p_q for a
    /// canonical run), every multiplier (constrained runs), then the scalar
    /// expressions `exprs` (which may use q, q', q'', the multipliers and the
    /// momenta `p_q`).
    ///
    /// # Errors
    ///
    /// [`EngineError::NoTrajectory`], [`EngineError::UndefinedOnTrajectory`],
    /// and as [`Engine::compiled`].
    pub fn trajectory_table(&mut self, exprs: &Expressions) -> Result<TrajectoryTable, Error> {
        let Some(sim) = self.last_run.clone() else {
            return Err(EngineError::NoTrajectory(TrajectoryUse::Export).into());
        };
        let compiled = self.compiled()?.clone();
        let canonical = match sim.variables {
            StateVariables::Momenta => Some(self.compiled_hamiltonian()?.clone()),
            StateVariables::Velocities => None,
        };
        let loaded = self.loaded()?;
        let n = compiled.n;
        let mut header: Vec<String> = vec![self.independent()];
        header
            .extend((0..2 * n).map(|i| canonical.as_ref().map_or_else(|| compiled.state_name(i), |c| c.state_name(i))));
        let multipliers = sim.multipliers.as_ref();
        if let Some(track) = multipliers {
            header.extend(track.names.iter().cloned());
        }
        let mut rhs = MechanicalRhs::new(&compiled);
        let mut canonical_rhs = canonical.as_ref().map(CanonicalRhs::new);
        let mut constrained = if canonical.is_none() { ConstrainedRhs::new(&compiled) } else { None };
        let mut acc = vec![0.0; n];
        let mut lambda = vec![0.0; loaded.system.constraints.len()];
        let mut lagrangian = vec![0.0; 2 * n];
        let mut rows = Vec::with_capacity(sim.outcome.trajectory.len());
        for (i, (t, y)) in sim.outcome.trajectory.iter().enumerate() {
            let mut row: Vec<f64> = vec![t];
            row.extend_from_slice(y);
            if let Some(track) = multipliers {
                row.extend_from_slice(track.at(i));
            }
            if !exprs.values.is_empty() {
                lagrangian[..n].copy_from_slice(&y[..n]);
                let have_velocities = match canonical_rhs.as_mut() {
                    Some(c) => c.velocities(t, y, &mut lagrangian[n..]).is_ok(),
                    None => {
                        lagrangian[n..].copy_from_slice(&y[n..]);
                        true
                    }
                };
                let have_acc = have_velocities
                    && match constrained.as_mut() {
                        Some(c) => c.solve(t, &lagrangian, &mut acc, &mut lambda).is_ok(),
                        None => rhs.accelerations(t, &lagrangian, &mut acc).is_ok(),
                    };
                let nan = vec![f64::NAN; n];
                let at = StateValues {
                    t,
                    params: &compiled.params,
                    q: &lagrangian[..n],
                    v: if have_velocities { &lagrangian[n..] } else { &nan },
                    acc: have_acc.then_some(acc.as_slice()),
                    multipliers: have_acc.then_some(lambda.as_slice()),
                };
                for (index, components) in exprs.values.iter().enumerate() {
                    let Some(&e) = components.first() else { continue };
                    let value = loaded.valuation.eval(&exprs.arena, e, &at);
                    if !value.is_finite() {
                        return Err(EngineError::UndefinedOnTrajectory { index, t }.into());
                    }
                    row.push(value);
                }
            }
            rows.push(row);
        }
        Ok(TrajectoryTable { header, rows })
    }
}

/// The integrator options of a run.
fn options_of(settings: &RunSettings) -> Options {
    let options = Options::new(0.0, settings.t_end).with_tolerances(settings.rtol, settings.atol);
    match settings.dt {
        Some(dt) => options.with_dt(dt),
        None => options,
    }
}

/// The report of a run, with `state_name(i)` naming state component `i`.
fn report_of(
    state_name: &dyn Fn(usize) -> String,
    sim: &Simulation,
    y0: &[f64],
    settings: &RunSettings,
    timing: Timing,
    canonical: bool,
) -> SimReport {
    let traj = &sim.outcome.trajectory;
    let (t, y) = traj.last().map_or((0.0, &[][..]), |(t, y)| (t, y));
    SimReport {
        t_end: settings.t_end,
        t,
        method: sim.method,
        rtol: settings.rtol,
        atol: settings.atol,
        state: y.iter().enumerate().map(|(i, &v)| (state_name(i), v)).collect(),
        initial_state: y0.to_vec(),
        steps: sim.outcome.steps,
        rhs_evals: sim.outcome.rhs_evals,
        samples: traj.len(),
        energy: sim.energy.clone(),
        timing,
        stop: sim.outcome.stop.clone(),
        multipliers: sim
            .multipliers
            .as_ref()
            .filter(|m| !traj.is_empty() && m.values.len() == traj.len() * m.names.len())
            .map(|m| m.names.iter().cloned().zip(m.at(traj.len() - 1).iter().copied()).collect())
            .unwrap_or_default(),
        constraint_residual: sim.multipliers.as_ref().map(|m| (m.max_position_residual, m.max_velocity_residual)),
        warnings: Vec::new(),
        canonical,
        events: settings
            .events
            .iter()
            .map(|e| EventReport { label: e.label.clone(), direction: e.direction, terminal: e.terminal })
            .collect(),
        crossings: sim
            .outcome
            .crossings
            .iter()
            .filter(|c| c.event < settings.events.len())
            .map(|c| CrossingReport { event: c.event, t: c.t, rising: c.rising, state: c.y.clone() })
            .collect(),
        units: None,
        along: None,
    }
}
