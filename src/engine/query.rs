//! Questions asked of a state: `print EXPR [at start | at end | at t = T |
//! at equilibrium N]`. The state is the initial one, a time of the last run
//! (the stored sample there, or the state reached from the sample before
//! it by a short, tight run; the accelerations and multipliers solved for
//! at it), or an
//! equilibrium (at rest, or a steady motion with its cyclic velocities).

use crate::Error;
use crate::derive::StateValues;
use crate::numeric::ode::{Method, NoMonitor};
use crate::simulation::{
    CanonicalRhs, ConstrainedRhs, MechanicalRhs, StateVariables, simulate, simulate_canonical, state_at_time,
};
use crate::syntax::ast::Expr;

use super::Engine;
use super::error::{EngineError, TrajectoryUse};
use super::report::{PrintReport, PrintedAt};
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
        let lowered = self.expressions(&[e])?;
        let components = &lowered.values[0];
        let mut arena = lowered.arena.clone();
        let expr: Vec<String> = components
            .iter()
            .map(|&c| {
                let s = arena.simplify(c);
                arena.to_text(s)
            })
            .collect();
        let place = match place {
            Some(p) => p.clone(),
            None if self.last_run().is_some_and(|sim| !sim.outcome.trajectory.is_empty()) => PrintPlace::End,
            None => PrintPlace::Start,
        };
        let (state, t, at) = self.state_for_print(&place)?;
        let value = state.and_then(|state| {
            let loaded = self.loaded().ok()?;
            let params = self.parameter_values();
            let values = StateValues {
                t,
                params: &params,
                q: &state.q,
                v: &state.v,
                acc: state.acc.as_deref(),
                multipliers: state.multipliers.as_deref(),
            };
            let values: Vec<f64> = loaded.valuation.eval_many(&lowered.arena, components, &values);
            values.iter().all(|x| x.is_finite()).then_some(values)
        });
        Ok(PrintReport { expr, value, at })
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
                let y = match sim.variables {
                    StateVariables::Velocities => state_at_time(&sim, t, |y, options| {
                        simulate(&compiled, y, Method::Dop853, options, &mut NoMonitor).ok()
                    }),
                    StateVariables::Momenta => {
                        let hamiltonian = self.compiled_hamiltonian()?.clone();
                        let phase = state_at_time(&sim, t, |y, options| {
                            simulate_canonical(&hamiltonian, y, Method::Dop853, options, &mut NoMonitor).ok()
                        });
                        phase.and_then(|mut y| {
                            let n = compiled.n;
                            let p = y[n..].to_vec();
                            CanonicalRhs::new(&hamiltonian).velocities(t, &[&y[..n], &p].concat(), &mut y[n..]).ok()?;
                            Some(y)
                        })
                    }
                };
                let Some(y) = y else {
                    return Err(EngineError::TimeOutsideRun { t, start, end }.into());
                };
                let n = compiled.n;
                let (mut acc, mut lambda) = (vec![0.0; n], Vec::new());
                let solved = match ConstrainedRhs::new(&compiled) {
                    Some(mut rhs) => {
                        lambda = vec![0.0; compiled.constraints.as_ref().map_or(0, |c| c.len())];
                        rhs.solve(t, &y, &mut acc, &mut lambda).is_ok()
                    }
                    None => MechanicalRhs::new(&compiled).accelerations(t, &y, &mut acc).is_ok(),
                };
                let constrained = !lambda.is_empty();
                let state = Start {
                    q: y[..n].to_vec(),
                    v: y[n..].to_vec(),
                    acc: solved.then_some(acc),
                    multipliers: (solved && constrained).then_some(lambda),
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
}
