//! The commands about events: `events` (recorded by the next `simulate`),
//! the `until` of `simulate`, and `period`.

use crate::Error;
use crate::engine::{EngineError, EventSetting};
use crate::numeric::ode::Direction;
use crate::syntax::ast::{CrossingDirection, EventCondition, Ident};
use crate::syntax::diagnostic::Diagnostics;
use crate::syntax::span::Span;

use super::Session;
use super::commands::at;
use super::report::Report;

impl Session {
    /// `events y = 0 [rising|falling], …`: checked now, watched by the next `simulate`.
    pub(super) fn events(&mut self, conditions: &[EventCondition]) -> Result<Report, Diagnostics> {
        let mut events = Vec::with_capacity(conditions.len());
        for condition in conditions {
            events.push(self.event_setting(condition, false)?);
        }
        let labels = events.iter().map(|e| (e.label.clone(), e.direction)).collect();
        self.pending_events = events;
        Ok(Report::EventsArmed(labels))
    }

    /// An event as the engine takes it: its level evaluated, its expression
    /// checked to be a scalar of the model.
    pub(super) fn event_setting(
        &self,
        condition: &EventCondition,
        terminal: bool,
    ) -> Result<EventSetting, Diagnostics> {
        let level = self.constant(&condition.level, "the level of an event")?;
        let lowered = self.engine.expressions(&[&condition.expr]).map_err(|e| at(e, condition.expr.span))?;
        if lowered.scalar(0).is_none() {
            let e = Error::from(EngineError::NotANumber { what: "an event's expression".into() });
            return Err(at(e, condition.expr.span));
        }
        let direction = match condition.direction {
            CrossingDirection::Rising => Direction::Rising,
            CrossingDirection::Falling => Direction::Falling,
            CrossingDirection::Either => Direction::Either,
        };
        let label = format!("{} = {}", self.source_text(&condition.expr), self.source_text(&condition.level));
        Ok(EventSetting { expr: condition.expr.clone(), level, direction, terminal, label })
    }

    /// `period [q]`.
    pub(super) fn period(&mut self, coordinate: Option<&Ident>, span: Span) -> Result<Report, Diagnostics> {
        let name = coordinate.map(|c| c.name.clone());
        let (engine, mut watch) = self.engine_and_watch();
        engine.period(name.as_deref(), &mut watch).map(Report::Period).map_err(|e| match (e, coordinate) {
            (e @ Error::Engine(EngineError::UnknownCoordinate { .. }), Some(c)) => at(e, c.span),
            (e, _) => at(e, span),
        })
    }
}
