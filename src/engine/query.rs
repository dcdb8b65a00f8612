//! Questions asked of a state or of the last run: `print EXPR [at start |
//! at end | at t = T | at equilibrium N]` and `integral EXPR`. The state is
//! the initial one, a time of the last run (the stored sample there, or the
//! state reached from the sample before it by a short, tight run; the
//! accelerations and multipliers solved for at it), or an equilibrium (at
//! rest, or a steady motion with its cyclic velocities).

use crate::Error;
use crate::numeric::ode::{Method, NoMonitor, Options};
use crate::numeric::quadrature::gauss_legendre_5;
use crate::simulation::{
    CanonicalRhs, CompiledHamiltonian, CompiledSystem, ConstrainedRhs, MechanicalRhs, Simulation, StateVariables,
    advance, simulate, simulate_canonical, state_at_time,
};
use crate::syntax::ast::{Expr, ExprKind};

use super::Engine;
use super::error::{EngineError, TrajectoryUse};
use super::report::{IntegralReport, PrintReport, PrintedAt};
use super::run::Start;
use super::settings::SearchSettings;

/// Where `print` evaluates.
#[derive(Clone, Debug, PartialEq)]
pub enum PrintPlace {
    /// The initial state (on the constraints).
    Start,
    /// The last state of the last run.
    End,
    /// A time within the last run.
    Time(f64),
    /// Equilibrium (or steady motion) `number` (1-based) of the search with `search`.
    Equilibrium {
        /// Its number in the `equilibria` list.
        number: usize,
        /// The search it belongs to.
        search: SearchSettings,
    },
}

impl Engine {
    /// An expression and its value at `place`; without a place, at the end
    /// of the last run if there is one, else at the initial state (the
    /// report says which). The value is `None` where it is not finite.
    ///
    /// # Errors
    ///
    /// As [`Engine::expressions`]; [`EngineError::NoTrajectory`] for a time
    /// or the end before any run, [`EngineError::TimeOutsideRun`]; as
    /// [`Engine::equilibria`] for an equilibrium.
    pub fn print(&mut self, e: &Expr, place: Option<&PrintPlace>) -> Result<PrintReport, Error> {
        let implicit = place.is_none();
        let mut place = match place {
            Some(p) => p.clone(),
            // The last run counts only while it belongs to this model (same coordinates).
            None if self.last_run().is_some_and(|sim| {
                let n = self.system().map_or(0, |s| s.n_coords());
                !sim.outcome.trajectory.is_empty() && sim.outcome.trajectory.dim == 2 * n
            }) =>
            {
                PrintPlace::End
            }
            None => PrintPlace::Start,
        };
        // An equilibrium is a state of the model itself, its inputs constant.
        let lowered = match place {
            PrintPlace::Equilibrium { .. } => self.model_expressions(&[e])?,
            _ => self.expressions(&[e])?,
        };
        let components = &lowered.values[0];
        // Constants and parameters (not inputs) have one value in every
        // state: the last run plays no part, and the report names no place.
        let constant = self.system().is_some_and(|s| {
            let fixed: Vec<_> = s.model.params.iter().filter(|p| !p.input).map(|p| p.symbol).collect();
            components.iter().all(|&c| lowered.arena.free_symbols(c).iter().all(|x| fixed.contains(x)))
        });
        if implicit && constant {
            place = PrintPlace::Start;
        }
        let mut arena = lowered.arena.clone();
        let expr: Vec<String> = components
            .iter()
            .map(|&c| {
                let s = arena.simplify(c);
                arena.to_text(s)
            })
            .collect();
        let (state, t, at) = self.state_for_print(&place)?;
        // A coordinate (or its velocity) by itself is shown in the unit it
        // was declared in (`x: cm`); any other expression in SI.
        let dimensions = self.system().and_then(|s| s.model.dimensions.as_ref());
        let declared = match &e.kind {
            ExprKind::Name(name) => Some(name.clone()),
            ExprKind::Prime(inner, 1) => match &inner.kind {
                ExprKind::Name(name) => Some(format!("{name}'")),
                _ => None,
            },
            _ => None,
        }
        .and_then(|name| dimensions?.declared_unit(&name));
        let per_si = declared.as_ref().map_or(1.0, |(_, per_si)| *per_si);
        let value = state.and_then(|state| {
            let loaded = self.loaded().ok()?;
            let params = self.parameter_values();
            let values: Vec<f64> = loaded.valuation.eval_many(&lowered.arena, components, &state.values(t, &params));
            let values: Vec<f64> = values.into_iter().map(|v| v * per_si).collect();
            values.iter().all(|x| x.is_finite()).then_some(values)
        });
        // Checked as it was lowered: a mismatch never gets here.
        let unit = match declared {
            Some((unit, _)) => Some(unit),
            None => dimensions.and_then(|d| d.of_expression(e).ok()?).map(|u| u.unit_text(false)),
        };
        let columns = lowered.columns[0];
        Ok(PrintReport { expr, value, at, unit, columns, independent: self.independent() })
    }

    /// The state at `place`, its time, and what to call it; the state is
    /// `None` where nothing of the motion is known (constraint forces that
    /// cannot be solved for).
    fn state_for_print(&mut self, place: &PrintPlace) -> Result<(Option<Start>, f64, PrintedAt), Error> {
        match place {
            PrintPlace::Start => Ok((self.state_at_start()?, 0.0, PrintedAt::Start)),
            PrintPlace::End | PrintPlace::Time(_) => {
                let (sim, compiled) = self.run_and_kernels(TrajectoryUse::Query)?;
                let traj = &sim.outcome.trajectory;
                let (start, end) = (traj.t[0], traj.t[traj.len() - 1]);
                let (t, at) = match *place {
                    PrintPlace::Time(t) if !(start..=end).contains(&t) => {
                        return Err(EngineError::TimeOutsideRun { t, start, end }.into());
                    }
                    PrintPlace::Time(t) => (t, PrintedAt::Time(t)),
                    _ => (end, PrintedAt::End(end)),
                };
                let states = self.run_states(sim, compiled)?;
                let Some(state) = states.at(t) else {
                    return Err(EngineError::TimeOutsideRun { t, start, end }.into());
                };
                Ok((Some(state), t, at))
            }
            PrintPlace::Equilibrium { number, search } => {
                let (q, v, multipliers) = self.equilibrium_state(search, *number)?;
                let n = q.len();
                let state = Start { q, v, acc: Some(vec![0.0; n]), multipliers };
                Ok((Some(state), 0.0, PrintedAt::Equilibrium(*number)))
            }
        }
    }

    /// ∫ EXPR dt along the last trajectory (the action ∫L dt, a travel time
    /// ∫1 dt, the work of a force): the five-point Gauss–Legendre rule on
    /// every interval between stored samples, at states reached by one short
    /// tight run through the interval's nodes (as [`Engine::print`] reaches
    /// a time), so the quadrature adds nothing to the run's own error for
    /// smooth integrands.
    ///
    /// # Errors
    ///
    /// As [`Engine::expressions`]; [`EngineError::NotANumber`] for a vector,
    /// [`EngineError::NoTrajectory`] before any run, and
    /// [`EngineError::UndefinedOnTrajectory`] where the integrand is not finite.
    pub fn integral(&mut self, e: &Expr) -> Result<IntegralReport, Error> {
        let lowered = self.expressions(&[e])?;
        let Some(integrand) = lowered.scalar(0) else {
            return Err(EngineError::NotANumber { what: "the integrand".into() }.into());
        };
        let mut arena = lowered.arena.clone();
        let simplified = arena.simplify(integrand);
        let expr = arena.to_text(simplified);
        let (sim, compiled) = self.run_and_kernels(TrajectoryUse::Query)?;
        let times = sim.outcome.trajectory.t.clone();
        let states = self.run_states(sim, compiled)?;
        let params = self.parameter_values();
        let loaded = self.loaded()?;
        let mut value = 0.0;
        for (k, interval) in times.windows(2).enumerate() {
            // One short run through the interval's nodes, from its first sample.
            let (mut t_prev, mut y_prev) = (interval[0], states.sim.outcome.trajectory.state(k).to_vec());
            for (t, weight) in gauss_legendre_5(interval[0], interval[1]) {
                let undefined = || Error::from(EngineError::UndefinedOnTrajectory { index: 0, t });
                let y = states.advance(t_prev, &y_prev, t).ok_or_else(undefined)?;
                let state = states.complete(t, &y).ok_or_else(undefined)?;
                let f = loaded.valuation.eval(&lowered.arena, integrand, &state.values(t, &params));
                if !f.is_finite() {
                    return Err(undefined());
                }
                value += weight * f;
                (t_prev, y_prev) = (t, y);
            }
        }
        let (from, to) = (times[0], times[times.len() - 1]);
        Ok(IntegralReport { expr, value, from, to, independent: self.independent() })
    }

    /// The last run with what reading its states needs.
    fn run_states(&mut self, sim: Simulation, compiled: CompiledSystem) -> Result<RunStates, Error> {
        let hamiltonian = match sim.variables {
            StateVariables::Momenta => Some(self.compiled_hamiltonian()?.clone()),
            StateVariables::Velocities => None,
        };
        Ok(RunStates { sim, compiled, hamiltonian })
    }
}

/// A run and its kernels, to read states (q, q', q'', λ) at any time of it.
struct RunStates {
    /// The run.
    sim: Simulation,
    /// Its kernels.
    compiled: CompiledSystem,
    /// For a canonical run, the Hamiltonian's kernels (its states hold momenta).
    hamiltonian: Option<CompiledHamiltonian>,
}

impl RunStates {
    /// The state at time `t` of the run (see [`state_at_time`]), with the
    /// velocities of a canonical run's momenta and the accelerations and
    /// multipliers solved for; `None` outside the run or where the short run
    /// to `t` fails.
    fn at(&self, t: f64) -> Option<Start> {
        let y = state_at_time(&self.sim, t, |y, options| self.refine(y, options))?;
        self.complete(t, &y)
    }

    /// The state (in the run's own variables) at `t1`, reached from `y0` at `t0`.
    fn advance(&self, t0: f64, y0: &[f64], t1: f64) -> Option<Vec<f64>> {
        advance(t0, y0, t1, |y, options| self.refine(y, options))
    }

    /// A short run of the same equations from `y` with `options`.
    fn refine(&self, y: &[f64], options: &Options) -> Option<Simulation> {
        match &self.hamiltonian {
            None => simulate(&self.compiled, y, Method::Dop853, options, &mut NoMonitor).ok(),
            Some(hamiltonian) => simulate_canonical(hamiltonian, y, Method::Dop853, options, &mut NoMonitor).ok(),
        }
    }

    /// A state of the run (q, q') or (q, p) at `t` with what is known there:
    /// the velocities of a canonical run's momenta, the accelerations and
    /// multipliers solved for (`None` in the state where they cannot be).
    fn complete(&self, t: f64, state: &[f64]) -> Option<Start> {
        let n = self.compiled.n;
        let mut y = state.to_vec();
        if let Some(hamiltonian) = &self.hamiltonian {
            CanonicalRhs::new(hamiltonian).velocities(t, state, &mut y[n..]).ok()?;
        }
        let (mut acc, mut lambda) = (vec![0.0; n], Vec::new());
        let solved = match ConstrainedRhs::new(&self.compiled) {
            Some(mut rhs) => {
                lambda = vec![0.0; self.compiled.constraints.as_ref().map_or(0, |c| c.len())];
                rhs.solve(t, &y, &mut acc, &mut lambda).is_ok()
            }
            None => MechanicalRhs::new(&self.compiled).accelerations(t, &y, &mut acc).is_ok(),
        };
        let constrained = !lambda.is_empty();
        Some(Start {
            q: y[..n].to_vec(),
            v: y[n..].to_vec(),
            acc: solved.then_some(acc),
            multipliers: (solved && constrained).then_some(lambda),
        })
    }
}
