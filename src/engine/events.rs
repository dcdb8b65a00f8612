//! Events of runs (`simulate … until`, `events`) lowered and compiled, and
//! `period`, which runs the last run again watching a coordinate's maxima.

use crate::Error;
use crate::numeric::ode::{Direction, EventSpec, Monitor};
use crate::simulation::{CompiledEvents, EventCondition};
use crate::symbolic::{ExprArena, Func, Number};

use super::Engine;
use super::error::{EngineError, TrajectoryUse};
use super::report::{PeriodKind, PeriodReport};
use super::settings::EventSetting;

/// The event functions of a run, in the arena they are written in.
pub(super) struct EventPlan {
    /// A scratch layer over the system's arena.
    arena: ExprArena,
    /// g = expression − level, one per event.
    pub(super) conditions: Vec<EventCondition>,
}

impl EventPlan {
    /// Adds an event; returns its index.
    fn push(&mut self, g: crate::symbolic::ExprId, direction: Direction) -> usize {
        self.conditions.push(EventCondition { g, spec: EventSpec::recorded(direction) });
        self.conditions.len() - 1
    }
}

impl Engine {
    /// The events of a run's settings, lowered in the model's scope.
    ///
    /// # Errors
    ///
    /// As [`Engine::expressions`]; [`EngineError::NotANumber`] for a vector.
    pub(super) fn event_plan(&self, events: &[EventSetting]) -> Result<EventPlan, Error> {
        let exprs: Vec<_> = events.iter().map(|e| &e.expr).collect();
        let lowered = self.expressions(&exprs)?;
        let mut arena = lowered.arena.clone();
        let mut conditions = Vec::with_capacity(events.len());
        for (i, event) in events.iter().enumerate() {
            let Some(e) = lowered.scalar(i) else {
                return Err(EngineError::NotANumber { what: "an event's expression".into() }.into());
            };
            let level = arena.num(Number::float(event.level));
            let g = arena.sub(e, level);
            let spec = if event.terminal {
                EventSpec::terminal(event.direction)
            } else {
                EventSpec::recorded(event.direction)
            };
            conditions.push(EventCondition { g, spec });
        }
        Ok(EventPlan { arena, conditions })
    }

    /// The plan's event functions compiled; `None` when it has none.
    ///
    /// # Errors
    ///
    /// [`Error::Jit`] (a bug in mech, or an unsupported machine).
    pub(super) fn compile_events(&self, plan: &EventPlan) -> Result<Option<CompiledEvents>, Error> {
        if plan.conditions.is_empty() {
            return Ok(None);
        }
        let system = &self.loaded()?.system;
        Ok(Some(CompiledEvents::compile(system, &plan.arena, &plan.conditions)?))
    }

    /// The period of `coordinate` (default: the first) along the last run:
    /// the run is taken again with the same settings, watching the
    /// coordinate's maxima (q' falling through 0); the period is the mean
    /// time between them. An angle that turns over without a maximum gets
    /// the time of a full turn instead (q − q(0) crossing a multiple of 2π).
    ///
    /// # Errors
    ///
    /// [`EngineError::NoTrajectory`] before any run,
    /// [`EngineError::UnknownCoordinate`], [`EngineError::NotPeriodic`] when
    /// fewer than two maxima (or full turns) lie in the run, and as
    /// [`Engine::simulate`].
    pub fn period(&mut self, coordinate: Option<&str>, monitor: &mut dyn Monitor) -> Result<PeriodReport, Error> {
        let Some(settings) = self.last_settings.clone() else {
            return Err(EngineError::NoTrajectory(TrajectoryUse::Query).into());
        };
        let model = &self.loaded()?.system.model;
        let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
        let c = match coordinate {
            None => 0,
            Some(name) => names
                .iter()
                .position(|n| n == name)
                .ok_or_else(|| EngineError::UnknownCoordinate { name: name.to_string(), coordinates: names.clone() })?,
        };
        let Some(coord) = model.coords.get(c) else {
            return Err(EngineError::UnknownCoordinate { name: String::new(), coordinates: names }.into());
        };
        let (q, velocity, angle) = (coord.q, coord.velocity, coord.angle);
        let name = coord.name.clone();
        // The run ends where the last one did: its terminal events stay.
        let terminal: Vec<EventSetting> = settings.events.iter().filter(|e| e.terminal).cloned().collect();
        let mut plan = self.event_plan(&terminal)?;
        let v = plan.arena.sym(velocity);
        let maxima = plan.push(v, Direction::Falling);
        let turns = if angle {
            let (q0, _) = self.initial_state()?;
            let q0 = q0.get(c).copied().unwrap_or(0.0);
            let arena = &mut plan.arena;
            let (q, q0) = (arena.sym(q), arena.num(Number::float(q0)));
            let half = arena.num(Number::ratio(1, 2));
            let offset = arena.sub(q, q0);
            let argument = arena.mul2(half, offset);
            // sin((q − q0)/2) = 0 exactly when q − q0 is a multiple of 2π.
            let g = arena.call(Func::Sin, &[argument]);
            Some(plan.push(g, Direction::Either))
        } else {
            None
        };
        let run = self.integrate(&settings, &plan, monitor)?;
        let times = |event: usize| -> Vec<f64> {
            run.sim.outcome.crossings.iter().filter(|x| x.event == event).map(|x| x.t).collect()
        };
        let at_maxima = times(maxima);
        let (kind, crossings) = match turns.map(times) {
            Some(at_turns) if at_maxima.len() < 2 && at_turns.len() >= 2 => (PeriodKind::Rotation, at_turns),
            _ => (PeriodKind::Oscillation, at_maxima),
        };
        let (Some(&from), Some(&to)) = (crossings.first(), crossings.last()) else {
            return Err(EngineError::NotPeriodic { coordinate: name, turning_points: 0 }.into());
        };
        if crossings.len() < 2 {
            return Err(EngineError::NotPeriodic { coordinate: name, turning_points: crossings.len() }.into());
        }
        let cycles = crossings.len() - 1;
        let period = (to - from) / cycles as f64;
        let spread = crossings.windows(2).map(|w| ((w[1] - w[0]) - period).abs()).fold(0.0, f64::max);
        Ok(PeriodReport { coordinate: name, kind, period, cycles, from, to, spread })
    }
}
