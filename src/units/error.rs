//! [`UnitsError`]: every dimensional mistake, typed, each with the spans of
//! both sides and their dimensions; each becomes a [`Diagnostic`] with both
//! spans labelled (dimension in SI base units and its familiar name) and a
//! hint when one factor would fix it.

use crate::syntax::diagnostic::{Code, Diagnostic};
use crate::syntax::span::Span;

use super::dimension::Dimension;

/// One side of a mismatch: where it is and what dimension it has.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Side {
    /// The expression (or name) in the source.
    pub span: Span,
    /// Its dimension.
    pub dimension: Dimension,
}

/// Which statement must give a quantity of one dimension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Expectation {
    /// `T = …`: an energy.
    Kinetic,
    /// `V = …`: an energy.
    Potential,
    /// `L = …`: an energy.
    Lagrangian,
    /// `dissipation …`: a power (energy per time).
    Dissipation,
    /// `frame … rotating w`: an angular velocity (1/s).
    FrameRate,
    /// `frame … rotating w about AXIS at P` or `frame … accelerating R`:
    /// a position (a length).
    FrameOrigin,
}

impl Expectation {
    /// What the statement gives, in words.
    fn words(self) -> &'static str {
        match self {
            Expectation::Kinetic => "the kinetic energy `T`",
            Expectation::Potential => "the potential energy `V`",
            Expectation::Lagrangian => "the Lagrangian `L`",
            Expectation::Dissipation => "the dissipation function",
            Expectation::FrameRate => "a frame's rate of turning",
            Expectation::FrameOrigin => "a frame's origin",
        }
    }

    /// The dimension it must have.
    pub fn dimension(self) -> Dimension {
        match self {
            Expectation::Dissipation => Dimension::ENERGY.div(Dimension::TIME),
            Expectation::FrameRate => Dimension::NONE.div(Dimension::TIME),
            Expectation::FrameOrigin => Dimension::LENGTH,
            Expectation::Kinetic | Expectation::Potential | Expectation::Lagrangian => Dimension::ENERGY,
        }
    }
}

/// A dimensional mistake in a model with units.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum UnitsError {
    /// A name after a value or a coordinate that is no unit.
    #[error("unknown unit `{name}`")]
    UnknownUnit {
        /// The name as written.
        name: String,
        /// Where.
        span: Span,
        /// A unit spelled similarly.
        suggestion: Option<String>,
    },
    /// Terms of a sum (or difference) with different dimensions.
    #[error("the terms of this sum have different dimensions: {} and {}", .first.dimension.describe(), .other.dimension.describe())]
    Terms {
        /// The first term with a dimension.
        first: Side,
        /// A term that disagrees with it.
        other: Side,
    },
    /// Components of a vector with different dimensions.
    #[error("the components of this vector have different dimensions: {} and {}", .first.dimension.describe(), .other.dimension.describe())]
    Components {
        /// The first component with a dimension.
        first: Side,
        /// A component that disagrees with it.
        other: Side,
    },
    /// Arguments of `atan2`, `min` or `max` with different dimensions.
    #[error("the arguments of `{function}` have different dimensions: {} and {}", .first.dimension.describe(), .other.dimension.describe())]
    Arguments {
        /// The function.
        function: String,
        /// The first argument.
        first: Side,
        /// The second argument.
        other: Side,
    },
    /// `T`, `V`, `L` or a dissipation function of the wrong dimension.
    #[error("{} must be {}, but this is {}", .what.words(), .what.dimension().describe(), .found.dimension.describe())]
    Expected {
        /// Which statement.
        what: Expectation,
        /// Where `T`, `V`, `L` or `dissipation` is written.
        target: Span,
        /// The expression given.
        found: Side,
    },
    /// A function of a quantity that must be a pure number (`sin`, `exp`, `log`).
    #[error("the argument of `{function}` must be dimensionless, but it is {}", .argument.dimension.describe())]
    NotDimensionless {
        /// The function.
        function: String,
        /// The function's name in the call.
        function_span: Span,
        /// The argument.
        argument: Side,
    },
    /// An exponent with a dimension (`x^t`).
    #[error("an exponent must be dimensionless, but this one is {}", .exponent.dimension.describe())]
    Exponent {
        /// The base.
        base: Side,
        /// The exponent.
        exponent: Side,
    },
    /// A quantity with a dimension raised to a power that is not a constant number.
    #[error("{} can only be raised to a constant power", .base.dimension.describe())]
    VariablePower {
        /// The base.
        base: Side,
        /// The exponent (dimensionless, but not a number).
        exponent: Span,
    },
    /// The two sides of a constraint with different dimensions.
    #[error("the two sides of this constraint have different dimensions: {} and {}", .lhs.dimension.describe(), .rhs.dimension.describe())]
    ConstraintSides {
        /// The left-hand side.
        lhs: Side,
        /// The right-hand side.
        rhs: Side,
    },
    /// An `init` value whose dimension is not its coordinate's (or velocity's).
    #[error("`{name}` is {}, but its initial value is {}", .coord.dimension.describe(), .value.dimension.describe())]
    Init {
        /// The coordinate (or velocity, `x'`) as written in `init`.
        name: String,
        /// The coordinate's declaration, with the dimension the value must have.
        coord: Side,
        /// The value with its unit.
        value: Side,
        /// The value is a plain number with no unit.
        bare: bool,
    },
    /// A value given with `set` in a unit of another dimension than its target's.
    #[error("`{name}` is {}, but the value given is {}", .target.dimension.describe(), .value.dimension.describe())]
    Set {
        /// The parameter, coordinate or velocity set.
        name: String,
        /// Its name in `set`, with its dimension.
        target: Side,
        /// The value with its unit.
        value: Side,
    },
    /// A coordinate's domain whose end is not in the coordinate's dimension.
    #[error("`{name}` is {}, but this end of its domain is {}", .coord.dimension.describe(), .end.dimension.describe())]
    Domain {
        /// The coordinate.
        name: String,
        /// The coordinate's name, with its dimension.
        coord: Side,
        /// The end.
        end: Side,
    },
    /// `force on q Q` where Q is not energy per unit of q.
    #[error("the generalized force on `{name}` must be {}, but this is {}", .coord.dimension.describe(), .force.dimension.describe())]
    GeneralizedForce {
        /// The coordinate.
        name: String,
        /// The coordinate in `force on`, with the dimension its force must have.
        coord: Side,
        /// The force.
        force: Side,
    },
    /// `force at r F` where F·r is not an energy.
    #[error("a force times its point's displacement must be an energy, but this force is {} at a point that is {}", .force.dimension.describe(), .point.dimension.describe())]
    PointForce {
        /// The point.
        point: Side,
        /// The force.
        force: Side,
    },
    /// A particle or body whose mass and position do not make an energy ½m|r'|².
    #[error("the kinetic energy 1/2*m*|r'|^2 of `{name}` is {}, not an energy", .mass.dimension.mul(.position.dimension.div(Dimension::TIME).powi(2)).describe())]
    Particle {
        /// The particle or body.
        name: String,
        /// Its mass.
        mass: Side,
        /// Its position.
        position: Side,
    },
    /// A body whose inertia and angle do not make an energy ½I φ'².
    #[error("the rotational energy 1/2*I*phi'^2 of `{name}` is {}, not an energy", .inertia.dimension.mul(.angle.dimension.div(Dimension::TIME).powi(2)).describe())]
    Rotation {
        /// The body.
        name: String,
        /// Its inertia.
        inertia: Side,
        /// Its angle.
        angle: Side,
    },
    /// A gravity field that does not make an energy −m g·r with a particle or body.
    #[error("gravity on `{name}` gives a potential energy of {}, not an energy", .field.dimension.mul(.mass.dimension).mul(.position.dimension).describe())]
    Gravity {
        /// The particle or body.
        name: String,
        /// The field.
        field: Side,
        /// Its mass.
        mass: Side,
        /// Its position.
        position: Side,
    },
}

impl UnitsError {
    /// Every code a dimension error may have.
    pub const CODES: &'static [Code] = &[
        Code("unknown-unit"),
        Code("mixed-dimensions"),
        Code("not-an-energy"),
        Code("wrong-force-dimension"),
        Code("not-dimensionless"),
        Code("variable-power"),
        Code("wrong-initial-unit"),
        Code("wrong-unit"),
    ];

    /// The stable code of this kind of error.
    pub fn code(&self) -> Code {
        Code(match self {
            UnitsError::UnknownUnit { .. } => "unknown-unit",
            UnitsError::Terms { .. }
            | UnitsError::Components { .. }
            | UnitsError::Arguments { .. }
            | UnitsError::ConstraintSides { .. }
            | UnitsError::Domain { .. } => "mixed-dimensions",
            UnitsError::Expected { what: Expectation::FrameRate | Expectation::FrameOrigin, .. } => "wrong-unit",
            UnitsError::Expected { .. }
            | UnitsError::Particle { .. }
            | UnitsError::Rotation { .. }
            | UnitsError::Gravity { .. }
            | UnitsError::PointForce { .. } => "not-an-energy",
            UnitsError::GeneralizedForce { .. } => "wrong-force-dimension",
            UnitsError::NotDimensionless { .. } | UnitsError::Exponent { .. } => "not-dimensionless",
            UnitsError::VariablePower { .. } => "variable-power",
            UnitsError::Init { .. } => "wrong-initial-unit",
            UnitsError::Set { .. } => "wrong-unit",
        })
    }

    /// The diagnostic: the second side is the primary span; both sides are labelled.
    pub fn to_diagnostic(&self) -> Diagnostic {
        let message = self.to_string();
        let is = |side: &Side, what: &str| format!("{what} is {}", side.dimension.describe());
        let pair = |first: (&Side, String), other: (&Side, String)| {
            let d = Diagnostic::error(other.0.span, message.clone())
                .with_label(other.0.span, other.1)
                .with_label(first.0.span, first.1);
            match other.0.dimension.fix_towards(first.0.dimension) {
                Some(hint) => d.with_hint(hint),
                None => d,
            }
        };
        let d = match self {
            UnitsError::UnknownUnit { span, suggestion, .. } => {
                let d = Diagnostic::error(*span, message.clone());
                match suggestion {
                    Some(s) => d.with_hint(format!("did you mean `{s}`?")),
                    None => d.with_hint(
                        "units are SI with prefixes (kg, g, m, cm, mm, km, s, ms, N, J, W, Pa, Hz), rad and deg",
                    ),
                }
            }
            UnitsError::Terms { first, other } | UnitsError::Components { first, other } => {
                pair((first, is(first, "this")), (other, is(other, "this")))
            }
            UnitsError::Arguments { first, other, .. } => {
                pair((first, is(first, "this argument")), (other, is(other, "this argument")))
            }
            UnitsError::ConstraintSides { lhs, rhs } => pair((lhs, is(lhs, "this side")), (rhs, is(rhs, "this side"))),
            UnitsError::Expected { what, target, found } => {
                let wanted = Side { span: *target, dimension: what.dimension() };
                pair(
                    (&wanted, format!("{} must be {}", what.words(), wanted.dimension.describe())),
                    (found, is(found, "this")),
                )
            }
            UnitsError::NotDimensionless { function, function_span, argument } => {
                let wanted = Side { span: *function_span, dimension: Dimension::NONE };
                pair(
                    (&wanted, format!("`{function}` takes a dimensionless argument")),
                    (argument, is(argument, "this")),
                )
            }
            UnitsError::Exponent { base, exponent } => {
                let wanted = Side { span: base.span, dimension: Dimension::NONE };
                pair((&wanted, is(base, "the base")), (exponent, is(exponent, "this exponent")))
            }
            UnitsError::VariablePower { base, exponent } => Diagnostic::error(*exponent, message.clone())
                .with_label(*exponent, "this exponent is dimensionless but not a constant number")
                .with_label(base.span, is(base, "the base"))
                .with_hint("write the power as a number (`x^2`, `x^(1/2)`), or make the base dimensionless"),
            UnitsError::Init { name, coord, value, bare } => {
                let d = Diagnostic::error(value.span, message.clone())
                    .with_label(value.span, is(value, "this value"))
                    .with_label(coord.span, is(coord, &format!("`{name}`")));
                let wanted = coord.dimension.unit_text(false);
                if *bare && !coord.dimension.is_dimensionless() {
                    d.with_hint(format!(
                        "a number alone is dimensionless; write it with its unit, in {wanted} or a multiple"
                    ))
                } else if coord.dimension.is_dimensionless() {
                    d.with_hint("give the value as a pure number, or in rad or deg")
                } else {
                    d.with_hint(format!("give the value in {wanted} or a multiple of it"))
                }
            }
            UnitsError::Set { name, target, value } => {
                pair((target, is(target, &format!("`{name}`"))), (value, is(value, "this value")))
            }
            UnitsError::Domain { name, coord, end } => {
                pair((coord, is(coord, &format!("`{name}`"))), (end, is(end, "this end")))
            }
            UnitsError::GeneralizedForce { name, coord, force } => pair(
                (coord, format!("a force on `{name}` is {}", coord.dimension.describe())),
                (force, is(force, "this")),
            ),
            UnitsError::PointForce { point, force } => {
                let wanted = Side { span: force.span, dimension: Dimension::ENERGY.div(point.dimension) };
                let d = Diagnostic::error(force.span, message.clone())
                    .with_label(force.span, is(force, "this force"))
                    .with_label(point.span, is(point, "this point"));
                match force.dimension.fix_towards(wanted.dimension) {
                    Some(hint) => d.with_hint(hint),
                    None => d,
                }
            }
            UnitsError::Particle { mass, position, .. }
            | UnitsError::Rotation { inertia: mass, angle: position, .. } => {
                let rate = position.dimension.div(Dimension::TIME).powi(2);
                let wanted = Dimension::ENERGY.div(rate);
                let d = Diagnostic::error(mass.span, message.clone())
                    .with_label(mass.span, is(mass, "this"))
                    .with_label(position.span, is(position, "this"));
                match mass.dimension.fix_towards(wanted) {
                    Some(hint) => {
                        d.with_hint(format!("{} (for the mass or inertia)", hint.trim_end_matches('?')) + "?")
                    }
                    None => d,
                }
            }
            UnitsError::Gravity { field, mass, position, .. } => {
                let wanted = Dimension::ENERGY.div(mass.dimension.mul(position.dimension));
                let d = Diagnostic::error(field.span, message.clone())
                    .with_label(field.span, is(field, "the field"))
                    .with_label(mass.span, is(mass, "this mass"))
                    .with_label(position.span, is(position, "this position"));
                match field.dimension.fix_towards(wanted) {
                    Some(hint) => d.with_hint(format!("the field should be {}; {hint}", wanted.describe())),
                    None => d,
                }
            }
        };
        d.with_code(self.code())
    }
}
