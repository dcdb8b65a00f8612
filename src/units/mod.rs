//! The units stage: physical dimensions ([`Dimension`]), the table of
//! units with SI prefixes ([`Unit::resolve`]), and the checking of a
//! model's dimensions ([`check`]) — SPEC §13.
//!
//! Entry points: [`uses_units`] says whether a model writes any unit (only
//! then is it checked: a model without units behaves exactly as before);
//! [`check`] infers every expression's dimension over the model's
//! statements and returns the dimensions of the coordinates and
//! parameters, or every mismatch found ([`UnitsError`], each with both
//! spans). `model` calls both, and converts values written in units to SI
//! with [`Unit::resolve`]'s [`Scale`].

pub mod check;
pub mod dimension;
pub mod error;
pub mod table;

use crate::syntax::ast::{Energy, Item, ItemKind};

pub use check::check;
pub use dimension::Dimension;
pub use error::{Expectation, Side, UnitsError};
pub use table::{Scale, Unit};

/// The dimensions of a checked model's coordinates and parameters, in
/// declaration order (a parameter's is `None` when it fits any, as `0` does).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Dimensions {
    /// Each coordinate's name and dimension.
    pub coords: Vec<(String, Dimension)>,
    /// Each parameter's name and dimension.
    pub params: Vec<(String, Option<Dimension>)>,
}

/// True when a statement writes a unit: a parameter's or an initial value's
/// unit, or a coordinate's unit other than `angle`.
pub fn uses_units(items: &[Item]) -> bool {
    items.iter().any(|item| match &item.kind {
        ItemKind::Param(defs) => defs.iter().any(|d| d.unit.is_some()),
        ItemKind::Coord(defs) => defs.iter().any(|d| d.unit.is_some()),
        ItemKind::Init(assigns) => assigns.iter().any(|a| a.unit.is_some()),
        _ => false,
    })
}

/// What an energy statement must give.
fn energy_expectation(which: Energy) -> Expectation {
    match which {
        Energy::Kinetic => Expectation::Kinetic,
        Energy::Potential => Expectation::Potential,
        Energy::Lagrangian => Expectation::Lagrangian,
    }
}
