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
    /// Operands whose shapes do not fit: a sum of matrices of two shapes, a
    /// product whose inner sizes differ.
    #[error("cannot {operation} {left} and {right}")]
    ShapeMismatch {
        /// `add`, `subtract` or `multiply`.
        operation: &'static str,
        /// The left operand's type.
        left: Ty,
        /// The right operand's type.
        right: Ty,
        /// The whole operation.
        span: Span,
        /// The left operand.
        left_span: Span,
        /// The right operand.
        right_span: Span,
    },
    /// An index outside its vector or matrix.
    #[error("index {index} is out of range for {of}")]
    IndexOutOfRange {
        /// The index as written.
        index: i64,
        /// What is indexed.
        of: Ty,
        /// How many entries (or rows) it has.
        len: usize,
        /// The index.
        span: Span,
    },
    /// An index that is not a constant whole number.
    #[error("an index is a whole number written as a constant")]
    BadIndex {
        /// The index.
        span: Span,
    },
    /// `inertia NAME …` with a shape the stdlib does not have.
    #[error("unknown shape `{name}`")]
    UnknownShape {
        /// The name as written.
        name: String,
        /// Where.
        span: Span,
        /// A shape with a similar name.
        suggestion: Option<String>,
    },
    /// A shape given a size it does not have, or missing one it needs.
    #[error("{message}")]
    ShapeSize {
        /// What is wrong, in words.
        message: String,
        /// The size (or the shape) at fault.
        span: Span,
        /// How the shape is written.
        usage: String,
    },
    /// A body's inertia tensor that is not symmetric.
    #[error("the inertia tensor is not symmetric: entry ({i}, {j}) differs from entry ({j}, {i})")]
    NotSymmetric {
        /// The row of the first entry, from 1.
        i: usize,
        /// Its column, from 1.
        j: usize,
        /// The tensor.
        span: Span,
    },
    /// `torque on NAME` where no body is called NAME.
    #[error("no body is called `{name}`")]
    UnknownBody {
        /// The name.
        name: String,
        /// Where.
        span: Span,
        /// A body with a similar name.
        suggestion: Option<String>,
    },
    /// `torque on A … from A`: a torque between a body and itself.
    #[error("a torque between `{name}` and itself")]
    TorqueOnItself {
        /// The body's name.
        name: String,
        /// The name after `from`.
        span: Span,
    },
    /// A quaternion's name used on its own, where a number is needed.
    #[error("`{name}` is a quaternion, not a value")]
    QuaternionValue {
        /// The quaternion's name.
        name: String,
        /// Where it is used.
        span: Span,
    },
    /// `.w` of something that is not a quaternion.
    #[error("a vector has no component `.w`")]
    NotAQuaternion {
        /// The `….w`.
        span: Span,
    },
    /// `init NAME.WORD = …` with a word a body does not take.
    #[error("`{body}.{member}` cannot be given an initial value")]
    BodyInitTarget {
        /// The body's name.
        body: String,
        /// The word after the point.
        member: String,
        /// The word.
        span: Span,
    },
    /// `init NAME.omega` or `NAME.orientation` for a body without a quaternion.
    #[error("`{body}` has no quaternion orientation")]
    NotARotationBody {
        /// The body's name.
        body: String,
        /// Where it is named.
        span: Span,
    },
    /// An orientation that is none of the forms `init` takes.
    #[error("expected an orientation")]
    OrientationForm {
        /// The value.
        span: Span,
    },
    /// An orientation whose quaternion is zero (no rotation at all).
    #[error("this orientation is the zero quaternion")]
    ZeroQuaternion {
        /// The value.
        span: Span,
    },
    /// `euler (…) order WORD` with a word that is not one of the 12 sequences.
    #[error("unknown Euler sequence `{found}`")]
    EulerOrder {
        /// The word as written.
        found: String,
        /// Where.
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
    /// A frame's axis, fixed point or origin that is not a vector of the right size.
    #[error("{what} of a frame must be a 2- or 3-vector")]
    FrameVector {
        /// What it is.
        what: String,
        /// The expression.
        span: Span,
    },
    /// A rotating frame's axis: not a 3-vector, or of zero length.
    #[error("{}", if *zero { "the axis of a rotating frame has zero length" } else { "the axis of a rotating frame must be a 3-vector" })]
    FrameAxis {
        /// The axis.
        span: Span,
        /// Whether it has zero length (else it has the wrong size).
        zero: bool,
    },
    /// `in NAME` where no frame has that name.
    #[error("unknown frame `{name}`")]
    UnknownFrame {
        /// The name.
        name: String,
        /// Where it is used.
        span: Span,
        /// The frames there are.
        frames: Vec<String>,
    },
    /// A gravity that cannot act on a particle as written.
    #[error("{}", match frame {
        Some(f) => format!("gravity is fixed in frame `{f}`, but `{particle}` is not in it"),
        None => format!("gravity acts across the axis of the frame of `{particle}`, whose rate changes in time"),
    })]
    FrameGravity {
        /// The particle.
        particle: String,
        /// The frame gravity is fixed in, if any.
        frame: Option<String>,
        /// The gravity statement.
        span: Span,
        /// The particle's statement.
        particle_span: Span,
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
            ModelError::FrameVector { .. } | ModelError::FrameAxis { .. } => "bad-frame",
            ModelError::UnknownFrame { .. } => "unknown-frame",
            ModelError::FrameGravity { .. } => "frame-gravity",
            ModelError::ShapeMismatch { .. } => "shape-mismatch",
            ModelError::IndexOutOfRange { .. } => "index-out-of-range",
            ModelError::BadIndex { .. } => "bad-index",
            ModelError::UnknownShape { .. } => "unknown-shape",
            ModelError::ShapeSize { .. } => "shape-size",
            ModelError::NotSymmetric { .. } => "not-symmetric",
            ModelError::EulerOrder { .. } => "unknown-euler-sequence",
            ModelError::UnknownBody { .. } => "unknown-body",
            ModelError::TorqueOnItself { .. } => "torque-on-itself",
            ModelError::QuaternionValue { .. } | ModelError::NotAQuaternion { .. } => "quaternion-component",
            ModelError::BodyInitTarget { .. } | ModelError::NotARotationBody { .. } => "bad-body-init",
            ModelError::OrientationForm { .. } | ModelError::ZeroQuaternion { .. } => "bad-orientation",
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
                } else if matches!(found, Ty::Matrix { .. }) {
                    d.with_hint("take an entry (`I[1][2]`), `det`, `trace`, or multiply by a vector (`I * w`)")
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
            ModelError::FrameVector { span, .. } => located(*span),
            ModelError::FrameAxis { span, .. } => {
                located(*span).with_hint("the axis is a direction in space: `about (0, 0, 1)` turns about z")
            }
            ModelError::UnknownFrame { span, frames, .. } => located(*span).with_hint(if frames.is_empty() {
                "declare it first: `frame spin rotating w about (0, 0, 1)`".to_string()
            } else {
                format!("the frames are {}", frames.iter().map(|f| format!("`{f}`")).collect::<Vec<_>>().join(", "))
            }),
            ModelError::FrameGravity { span, particle_span, frame, .. } => {
                located(*span).with_label(*particle_span, "this particle").with_hint(match frame {
                    Some(f) => format!("place the particle `in {f}`, or give gravity in inertial axes"),
                    None => "a field fixed in the frame is written `gravity (…) in FRAME`; an inertial one \
                             across the axis needs a constant rate"
                        .to_string(),
                })
            }
            ModelError::ShapeMismatch { operation, left_span, right_span, left, right, .. } => {
                let hint = if *operation == "multiply" {
                    "a product `A * B` needs as many columns in A as rows in B (a vector is a column)"
                } else {
                    "matrices add entry by entry, so both have the same shape"
                };
                Diagnostic::error(*right_span, message)
                    .with_label(*left_span, format!("this is {left}"))
                    .with_label(*right_span, format!("this is {right}"))
                    .with_hint(hint)
            }
            ModelError::IndexOutOfRange { span, len, .. } => {
                located(*span).with_hint(format!("indices count from 1: here from 1 to {len}"))
            }
            ModelError::BadIndex { span } => located(*span).with_hint("write `I[1][2]`: row 1, column 2, from 1"),
            ModelError::UnknownShape { span, suggestion, .. } => {
                let d = located(*span);
                match suggestion {
                    Some(s) => d.with_hint(format!("did you mean `{s}`?")),
                    None => d.with_hint(format!("the shapes are {}", super::inertia::SHAPE_NAMES.join(", "))),
                }
            }
            ModelError::ShapeSize { span, usage, .. } => located(*span).with_hint(format!("write `{usage}`")),
            ModelError::UnknownBody { span, suggestion, .. } => match suggestion {
                Some(s) => located(*span).with_hint(format!("did you mean `{s}`?")),
                None => located(*span).with_hint("name a `body` of the model"),
            },
            ModelError::TorqueOnItself { span, .. } => {
                located(*span).with_hint("`from` names the other body, on which the opposite torque acts")
            }
            ModelError::QuaternionValue { span, name } => {
                located(*span).with_hint(format!("write its components `{name}.w`, `{name}.x`, `{name}.y`, `{name}.z`"))
            }
            ModelError::NotAQuaternion { span } => located(*span)
                .with_hint("`.w` is the scalar part of a quaternion declared with `rotation q`; a vector has `.x`, `.y`, `.z`"),
            ModelError::BodyInitTarget { span, body, .. } => located(*span).with_hint(format!(
                "a `rotation` body takes `{body}.omega = (w1, w2, w3)` (body axes) and `{body}.orientation = …`"
            )),
            ModelError::NotARotationBody { span, .. } => located(*span).with_hint(
                "only a body declared with `rotation q` takes `.omega` and `.orientation` in `init`; give Euler angles and their rates instead",
            ),
            ModelError::OrientationForm { span } => located(*span).with_hint(
                "write `euler_zxz(phi, theta, psi)`, `quaternion(w, x, y, z)` or `axis_angle((nx, ny, nz), alpha)`",
            ),
            ModelError::ZeroQuaternion { span } => {
                located(*span).with_hint("a unit quaternion is cos(a/2) + sin(a/2) n: `quaternion(1, 0, 0, 0)` is no turn")
            }
            ModelError::EulerOrder { span, .. } => located(*span).with_hint(format!(
                "the sequences are {} (the body axes of the three turns, in order; no axis twice in a row)",
                super::bodies::SEQUENCES.join(", ")
            )),
            ModelError::NotSymmetric { span, .. } => {
                located(*span).with_hint("an inertia tensor equals its transpose: entry (i, j) is entry (j, i)")
            }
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
