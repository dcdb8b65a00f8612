//! Values of expressions in the model language: scalars and 2- or
//! 3-vectors, with the rule that a 2-vector meets a 3-vector as `(x, y, 0)`.

use crate::symbolic::{ExprArena, ExprId};

/// The value of a lowered expression.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A scalar expression.
    Scalar(ExprId),
    /// A vector of 2 or 3 component expressions.
    Vector(Vec<ExprId>),
}

/// The type of a [`Value`], for messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    /// A scalar.
    Scalar,
    /// A 2-vector.
    Vec2,
    /// A 3-vector.
    Vec3,
}

impl std::fmt::Display for Ty {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Ty::Scalar => "a scalar",
            Ty::Vec2 => "a 2-vector",
            Ty::Vec3 => "a 3-vector",
        })
    }
}

impl Value {
    /// The type.
    pub fn ty(&self) -> Ty {
        match self {
            Value::Scalar(_) => Ty::Scalar,
            Value::Vector(v) if v.len() == 2 => Ty::Vec2,
            Value::Vector(_) => Ty::Vec3,
        }
    }

    /// The scalar, if this is one.
    pub fn as_scalar(&self) -> Option<ExprId> {
        match self {
            Value::Scalar(e) => Some(*e),
            Value::Vector(_) => None,
        }
    }

    /// Every component expression (one for a scalar).
    pub fn components(&self) -> Vec<ExprId> {
        match self {
            Value::Scalar(e) => vec![*e],
            Value::Vector(v) => v.clone(),
        }
    }
}

/// Pads two vectors to a common length (a 2-vector gains a zero `z`).
pub fn common_length(arena: &mut ExprArena, a: &[ExprId], b: &[ExprId]) -> (Vec<ExprId>, Vec<ExprId>) {
    let n = a.len().max(b.len());
    let pad = |arena: &mut ExprArena, v: &[ExprId]| {
        let mut v = v.to_vec();
        while v.len() < n {
            v.push(arena.zero());
        }
        v
    };
    (pad(arena, a), pad(arena, b))
}

/// `dot(a, b)`.
pub fn dot(arena: &mut ExprArena, a: &[ExprId], b: &[ExprId]) -> ExprId {
    let (a, b) = common_length(arena, a, b);
    let terms: Vec<ExprId> = a.iter().zip(&b).map(|(&x, &y)| arena.mul2(x, y)).collect();
    arena.add(&terms)
}
