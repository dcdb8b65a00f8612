//! Errors found while resolving and typing a model. Each carries its span
//! and becomes a [`Diagnostic`] in the house style.

use crate::syntax::diagnostic::{Code, Diagnostic, edit_distance};
use crate::syntax::span::Span;

use super::ty::Ty;

/// A problem with the meaning of a model (as opposed to its syntax).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A name is used but never defined.
    #[error("unknown name `{name}`")]
    UnknownName {
        /// The name.
        name: String,
        /// Where it is used.
        span: Span,
        /// A defined name that is spelled similarly.
        suggestion: Option<String>,
    },
    /// A function that is neither built in nor defined with `fn`.
    #[error("unknown function `{name}`")]
    UnknownFunction {
        /// The name.
        name: String,
        /// Where it is called.
        span: Span,
        /// A function with a similar name.
        suggestion: Option<String>,
    },
    /// A name defined twice.
    #[error("`{name}` is defined twice")]
    Duplicate {
        /// The name.
        name: String,
        /// The second definition.
        span: Span,
        /// The first definition.
        previous: Span,
    },
    /// A reserved name used as a definition.
    #[error("`{name}` is reserved and cannot be defined")]
    Reserved {
        /// The name.
        name: String,
        /// Where.
        span: Span,
    },
    /// A value of the wrong type.
    #[error("expected {expected}, found {found}")]
    TypeMismatch {
        /// What was needed.
        expected: String,
        /// What the expression is.
        found: Ty,
        /// The expression.
        span: Span,
    },
    /// A call with the wrong number of arguments.
    #[error("`{name}` takes {expected} argument{}, found {found}", if *expected == 1 { "" } else { "s" })]
    Arity {
        /// Function name.
        name: String,
        /// Parameters it has.
        expected: usize,
        /// Arguments given.
        found: usize,
        /// The call.
        span: Span,
    },
    /// `L` given together with `T`, `V`, particles or bodies.
    #[error("`L` is given together with {other}")]
    LagrangianAndEnergies {
        /// The `L = …` statement.
        span: Span,
        /// What else contributes energy.
        other: String,
        /// Where that is.
        other_span: Span,
    },
    /// A model with no generalized coordinate.
    #[error("the model has no coordinates")]
    NoCoordinates {
        /// Where to point (start of the model), if anywhere.
        span: Option<Span>,
    },
    /// A model with neither `L` nor any energy.
    #[error("the model has no Lagrangian")]
    NoLagrangian {
        /// Where to point.
        span: Option<Span>,
    },
    /// An acceleration where only positions and velocities may appear.
    #[error("accelerations cannot appear in {place}")]
    Acceleration {
        /// Which statement (`the Lagrangian`, `a force`).
        place: String,
        /// The expression.
        span: Span,
    },
    /// A parameter or initial value that is not a constant.
    #[error("{what} must be a constant, but it depends on `{name}`")]
    NotConstant {
        /// What must be constant.
        what: String,
        /// A non-constant name it depends on.
        name: String,
        /// The expression.
        span: Span,
    },
    /// A name that must be a coordinate but is not.
    #[error("`{name}` is not a coordinate")]
    NotACoordinate {
        /// The name.
        name: String,
        /// Where.
        span: Span,
    },
    /// `let` definitions that refer to each other in a cycle.
    #[error("`{name}` is defined in terms of itself")]
    Cycle {
        /// The name.
        name: String,
        /// Where.
        span: Span,
    },
    /// A `use` path that names no file.
    #[error("cannot load `{path}`: {reason}")]
    Use {
        /// The path as written.
        path: String,
        /// Why.
        reason: String,
        /// The string literal.
        span: Span,
    },
    /// A literal that is not a finite number.
    #[error("number `{text}` is not finite")]
    NonFinite {
        /// The literal.
        text: String,
        /// Where.
        span: Span,
    },
    /// A constraint multiplier used inside the model, where it is not known.
    #[error("the multiplier `{name}` cannot appear in the model")]
    MultiplierInModel {
        /// The multiplier's name.
        name: String,
        /// The expression that uses it.
        span: Span,
    },
    /// `t` in a model `along` another variable, where it means nothing.
    #[error("`t` is not defined in a model along `{independent}`")]
    TimeInPath {
        /// The independent variable.
        independent: String,
        /// Where `t` was written.
        span: Span,
    },
    /// A second `along`.
    #[error("the independent variable is given twice")]
    AlongTwice {
        /// The second `along`.
        span: Span,
        /// The first.
        previous: Span,
    },
    /// Language that parses but whose meaning arrives in a later version.
    #[error("{what} is not supported yet")]
    NotSupported {
        /// What.
        what: String,
        /// Where.
        span: Span,
    },
}

impl ModelError {
    /// No coordinate is declared (a model typed line by line is unfinished).
    pub const NO_COORDINATES: Code = Code("no-coordinates");
    /// No Lagrangian, energy or particle is given yet.
    pub const NO_LAGRANGIAN: Code = Code("no-lagrangian");

    /// The stable code of this kind of error.
    pub fn code(&self) -> Code {
        Code(match self {
            ModelError::UnknownName { .. } => "unknown-name",
            ModelError::UnknownFunction { .. } => "unknown-function",
            ModelError::Duplicate { .. } => "duplicate-name",
            ModelError::Reserved { .. } => "reserved-name",
            ModelError::TypeMismatch { .. } => "type-mismatch",
            ModelError::Arity { .. } => "wrong-argument-count",
            ModelError::LagrangianAndEnergies { .. } => "lagrangian-and-energies",
            ModelError::NoCoordinates { .. } => return ModelError::NO_COORDINATES,
            ModelError::NoLagrangian { .. } => return ModelError::NO_LAGRANGIAN,
            ModelError::Acceleration { .. } => "acceleration-in-model",
            ModelError::NotConstant { .. } => "not-constant",
            ModelError::NotACoordinate { .. } => "not-a-coordinate",
            ModelError::Cycle { .. } => "definition-cycle",
            ModelError::Use { .. } => "use-failed",
            ModelError::NonFinite { .. } => "not-finite",
            ModelError::MultiplierInModel { .. } => "multiplier-in-model",
            ModelError::TimeInPath { .. } => "time-in-path",
            ModelError::AlongTwice { .. } => "along-twice",
            ModelError::NotSupported { .. } => "not-supported",
        })
    }

    /// The diagnostic for this error.
    pub fn to_diagnostic(&self) -> Diagnostic {
        self.diagnostic().with_code(self.code())
    }

    fn diagnostic(&self) -> Diagnostic {
        let message = self.to_string();
        let located = |span: Span| Diagnostic::error(span, message.clone());
        match self {
            ModelError::UnknownName { span, suggestion, .. } | ModelError::UnknownFunction { span, suggestion, .. } => {
                let d = located(*span);
                match suggestion {
                    Some(s) => d.with_hint(format!("did you mean `{s}`?")),
                    None => d,
                }
            }
            ModelError::Duplicate { span, previous, .. } => located(*span).with_label(*previous, "first defined here"),
            ModelError::Reserved { span, .. } => {
                located(*span).with_hint("`t`, `pi`, `L`, `T` and `V` have fixed meanings; choose another name")
            }
            ModelError::TypeMismatch { span, found, .. } => {
                let d = located(*span);
                if *found == Ty::Scalar {
                    d
                } else {
                    d.with_hint("take a component (`r.x`), a norm (`|r|`) or a `dot` product")
                }
            }
            ModelError::Arity { span, .. } => located(*span),
            ModelError::LagrangianAndEnergies { span, other_span, .. } => located(*span)
                .with_label(*other_span, "this also contributes to T or V")
                .with_hint("give either `L`, or `T`/`V`/particles/bodies (then L = T - V)"),
            ModelError::NoCoordinates { span } => match span {
                Some(s) => located(*s),
                None => Diagnostic::error_unlocated(message),
            }
            .with_hint("declare the generalized coordinates, e.g. `coord theta: angle`"),
            ModelError::NoLagrangian { span } => match span {
                Some(s) => located(*s),
                None => Diagnostic::error_unlocated(message),
            }
            .with_hint("give `L = …`, or `T`/`V`, or `particle … mass … at …`"),
            ModelError::Acceleration { span, place } => located(*span).with_hint(if place == "a constraint" {
                "a constraint relates coordinates (`x^2 + y^2 = l^2`) or, linearly, velocities (`x' = a*phi'`)"
            } else {
                "L depends on coordinates, velocities and t only"
            }),
            ModelError::NotConstant { span, .. } => located(*span),
            ModelError::NotACoordinate { span, .. } => located(*span),
            ModelError::Cycle { span, .. } => located(*span),
            ModelError::Use { span, .. } => {
                let files: Vec<String> = super::stdlib::STDLIB.iter().map(|(name, _)| format!("`{name}`")).collect();
                located(*span).with_hint(format!(
                    "the stdlib files are {}; other paths are relative to the file",
                    files.join(", ")
                ))
            }
            ModelError::NonFinite { span, .. } => located(*span),
            ModelError::MultiplierInModel { span, .. } => located(*span).with_hint(
                "a multiplier is the constraint force found while solving the motion; use it in a `force` \
                 (friction `-mu*|ground|*sign(x')`) or in commands (`print`, `export`) after the model",
            ),
            ModelError::TimeInPath { span, independent } => located(*span).with_hint(format!(
                "the model is a functional of paths `along {independent}`: `{independent}` is the independent \
                 variable, and `'` means d/d{independent}"
            )),
            ModelError::AlongTwice { span, previous } => located(*span)
                .with_label(*previous, "first given here")
                .with_hint("a model has one independent variable: keep one `along`"),
            ModelError::NotSupported { span, .. } => located(*span),
        }
    }
}

/// The closest of `candidates` to `name` by edit distance, if close enough
/// (the first in alphabetical order among equally close ones, so the hint
/// does not depend on the order names are stored in).
pub fn suggest<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Option<String> {
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        let d = edit_distance(name, c);
        if d <= (name.chars().count() / 3).max(1) && best.is_none_or(|(bd, bc)| d < bd || (d == bd && c < bc)) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c.to_string())
}
