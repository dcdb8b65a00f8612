//! The units stage: physical dimensions ([`Dimension`]), the table of
//! units with SI prefixes ([`Unit::resolve`]), and the checking of a
//! model's dimensions ([`check()`]) — SPEC §13.
//!
//! Entry points: [`uses_units`] says whether a model writes any unit (only
//! then is it checked: a model without units behaves exactly as before);
//! [`check()`] infers every expression's dimension over the model's
//! statements and returns the dimensions of the coordinates and
//! parameters, or every mismatch found ([`UnitsError`], each with both
//! spans). `model` calls both, and converts values written in units to SI
//! with [`Unit::resolve`]'s [`Scale`].

pub mod check;
pub mod dimension;
pub mod error;
pub mod table;

use crate::syntax::ast::{Energy, Expr, Item, ItemKind};

pub use check::check;
pub use dimension::Dimension;
pub use error::{Expectation, Side, UnitsError};
pub use table::{Scale, Unit};

/// The dimensions of a checked model's coordinates and parameters, in
/// declaration order (a parameter's is `None` when it fits any, as `0` does),
/// with the statements, so that expressions written later (`print`) can be
/// given their dimension too.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Dimensions {
    /// Each coordinate's name, dimension, and whether it is an angle.
    pub coords: Vec<(String, Dimension, bool)>,
    /// Each coordinate declared in a unit that is not SI (`x: cm`, `theta:
    /// deg`): its name, the unit as written, and how many of it make one SI
    /// unit (100 for `cm`, 180/π for `deg`). Outputs show such a coordinate,
    /// and its velocity, in that unit.
    pub declared: Vec<(String, String, f64)>,
    /// Each parameter's name and dimension.
    pub params: Vec<(String, Option<Dimension>)>,
    /// What a velocity `x'` is per: a time, the unit's dimension of
    /// `along x: UNIT`, or `None` along a variable written without a unit
    /// (whose derivatives then have no definite dimension).
    pub rate: Option<Dimension>,
    /// The model's statements (`use`s expanded).
    statements: Vec<Item>,
}

impl Dimensions {
    /// The dimension of an expression written after the model (in a
    /// command: `print`, `plot`, `export`, an event), `None` when it fits
    /// any (as `0` does).
    ///
    /// # Errors
    ///
    /// The first mismatch inside it (terms that disagree, `sin` of a length…).
    pub fn of_expression(&self, e: &Expr) -> Result<Option<Dimension>, UnitsError> {
        check::dimension_of(&self.statements, e)
    }

    /// The unit of the value of ∫L dx in a model `along x: UNIT` (`s` for
    /// the brachistochrone's time), when the integrand has a definite dimension.
    pub fn functional_unit(&self) -> Option<String> {
        check::functional_dimension(&self.statements).map(|d| d.unit_text(false))
    }

    /// The unit of a coordinate (`x`), its velocity (`x'`) or its momentum
    /// (`p_x`), as outputs label it: the unit the coordinate was declared
    /// in (`cm`, `cm/s`, `deg`), or SI base units, `rad` and `rad/s` for
    /// angles; with the number of it in one SI unit (1 for SI).
    pub fn shown(&self, name: &str) -> Option<(String, f64)> {
        let declared = |n: &str| self.declared.iter().find(|(c, _, _)| c == n);
        if let Some((_, unit, per_si)) = declared(name) {
            return Some((unit.clone(), *per_si));
        }
        if let Some((_, unit, per_si)) = name.strip_suffix('\'').and_then(declared) {
            let rate = self.rate?;
            let per = if rate == Dimension::TIME { "s".to_string() } else { rate.unit_text(false) };
            return Some((format!("{unit}/{per}"), *per_si));
        }
        self.unit_of(name).map(|u| (u, 1.0))
    }

    /// The unit a coordinate (`x`) or its velocity (`x'`) was declared in
    /// when that is not SI, with the number of it in one SI unit.
    pub fn declared_unit(&self, name: &str) -> Option<(String, f64)> {
        let base = name.strip_suffix('\'').unwrap_or(name);
        self.declared.iter().any(|(c, _, _)| c == base).then(|| self.shown(name)).flatten()
    }

    /// The SI unit of a coordinate (`x`), its velocity (`x'`) or its
    /// momentum (`p_x`): SI base units, `rad` and `rad/s` for angles.
    pub fn unit_of(&self, name: &str) -> Option<String> {
        let coord = |n: &str| self.coords.iter().find(|(c, _, _)| c == n).map(|&(_, d, angle)| (d, angle));
        if let Some((d, angle)) = coord(name) {
            return Some(d.unit_text(angle));
        }
        if let Some((d, angle)) = name.strip_suffix('\'').and_then(coord) {
            return Some(d.div(self.rate?).unit_text(angle));
        }
        let (d, _) = name.strip_prefix("p_").and_then(coord)?;
        // ∂L/∂q' with L an energy (in time) or the integrand (along x: of no fixed dimension).
        (self.rate? == Dimension::TIME).then(|| Dimension::ENERGY.mul(Dimension::TIME).div(d).unit_text(false))
    }

    /// The dimension of a parameter, coordinate (`x`) or velocity (`x'`),
    /// when it has a definite one.
    pub fn of_name(&self, name: &str) -> Option<Dimension> {
        let coord = |n: &str| self.coords.iter().find(|(c, _, _)| c == n).map(|&(_, d, _)| d);
        coord(name)
            .or_else(|| name.strip_suffix('\'').and_then(coord).and_then(|d| Some(d.div(self.rate?))))
            .or_else(|| self.params.iter().find(|(p, _)| p == name).and_then(|&(_, d)| d))
    }

    /// The units of named quantities, those with one, for a report.
    pub fn units_of(&self, names: impl IntoIterator<Item = String>) -> NamedUnits {
        NamedUnits(
            names
                .into_iter()
                .filter_map(|n| self.shown(&n).map(|(unit, per_si)| NamedUnit { name: n, unit, per_si }))
                .collect(),
        )
    }
}

/// One quantity of a report with the unit outputs show it in.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedUnit {
    /// The quantity (`x`, `x'`, `p_x`, `value`).
    pub name: String,
    /// Its unit as shown (`m`, `cm/s`, `deg`, `kg·m²/s`).
    pub unit: String,
    /// How many of the unit make one SI unit: a value of the report (in SI)
    /// is shown as value × `per_si` (100 for `cm`; 1 for an SI unit).
    pub per_si: f64,
}

/// Quantities of a report with their units as outputs print them
/// (`x` → `m`, `x'` → `m/s`, `theta` → `rad`, `y` → `cm` for `coord y:
/// cm`), in the report's order. Reports hold SI values; outputs show each
/// in its unit with [`NamedUnits::shown`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NamedUnits(pub Vec<NamedUnit>);

impl NamedUnits {
    /// The unit of a name, if it has one.
    pub fn get(&self, name: &str) -> Option<&str> {
        self.0.iter().find(|u| u.name == name).map(|u| u.unit.as_str())
    }

    /// An SI value of `name` in the unit it is shown in.
    pub fn shown(&self, name: &str, si: f64) -> f64 {
        self.0.iter().find(|u| u.name == name).map_or(si, |u| si * u.per_si)
    }

    /// Adds a quantity shown in an SI unit.
    pub fn push_si(&mut self, name: impl Into<String>, unit: impl Into<String>) {
        self.0.push(NamedUnit { name: name.into(), unit: unit.into(), per_si: 1.0 });
    }
}

/// True when a statement writes a unit: a parameter's or an initial value's
/// unit, or a coordinate's unit other than `angle`.
pub fn uses_units(items: &[Item]) -> bool {
    items.iter().any(|item| match &item.kind {
        ItemKind::Param(defs) => defs.iter().any(|d| d.unit.is_some()),
        ItemKind::Coord(defs) => defs.iter().any(|d| d.unit.is_some()),
        ItemKind::Init(assigns) => assigns.iter().any(|a| a.unit.is_some()),
        ItemKind::Along { unit, .. } => unit.is_some(),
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
