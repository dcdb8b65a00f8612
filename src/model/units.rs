//! The model's side of units (SPEC §13): values written in units converted
//! to SI as they are lowered (`30 cm` is `0.3`, `90 deg` is `π/2`; an SI
//! value is left exactly as written), coordinates in `rad` or `deg` made
//! angles, and the dimensions checked by `units` when the model writes any.

use crate::symbolic::{ExprArena, ExprId, Number};
use crate::syntax::ast::{Item, UnitExpr};
use crate::syntax::diagnostic::{Diagnostic, Diagnostics};
use crate::units::{Dimensions, Unit};

/// `value` (already lowered) in SI: multiplied by its unit's factor when
/// that is not 1. An unknown unit is left for [`check_dimensions`] to report.
pub fn in_si(arena: &mut ExprArena, value: ExprId, unit: Option<&UnitExpr>) -> ExprId {
    let Some(scale) = unit.and_then(|u| Unit::resolve(u).ok()).map(|u| u.scale).filter(|s| !s.is_one()) else {
        return value;
    };
    let mut factors = vec![value, arena.num(scale.ratio)];
    if scale.pi_power != 0 {
        let pi = arena.num(Number::Float(std::f64::consts::PI));
        factors.push(arena.powi(pi, i64::from(scale.pi_power)));
    }
    arena.mul(&factors)
}

/// True when a coordinate's unit is an angle's (`rad`, `deg`).
pub fn is_angle(unit: Option<&UnitExpr>) -> bool {
    unit.and_then(|u| Unit::resolve(u).ok()).is_some_and(|u| u.angle)
}

/// The dimensions of a model that writes units, every mismatch as an
/// error; `None` (and no checking) for a model without units.
pub fn check_dimensions(items: &[Item]) -> Result<Option<Dimensions>, Diagnostics> {
    if !crate::units::uses_units(items) {
        return Ok(None);
    }
    crate::units::check(items)
        .map(Some)
        .map_err(|errors| Diagnostics(errors.iter().map(|e| with_unitless_hint(items, e.to_diagnostic())).collect()))
}

/// Adds a hint naming each parameter written without a unit (so a pure
/// number) that the mismatched expression uses: the most common cause.
fn with_unitless_hint(items: &[Item], diagnostic: Diagnostic) -> Diagnostic {
    let Some(span) = diagnostic.span else { return diagnostic };
    crate::units::check::unitless_parameters_within(items, span).into_iter().fold(diagnostic, |d, name| {
        d.with_hint(format!("`{name}` is written without a unit, so it is a pure number; did it need one?"))
    })
}
