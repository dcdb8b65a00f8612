//! Values of expressions in the model language: scalars, 2- or 3-vectors,
//! with the rule that a 2-vector meets a 3-vector as `(x, y, 0)`, and
//! matrices (by rows, at most 3×3: inertia tensors, rotations).

use crate::symbolic::{ExprArena, ExprId};

/// The value of a lowered expression.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A scalar expression.
    Scalar(ExprId),
    /// A vector of 2 or 3 component expressions.
    Vector(Vec<ExprId>),
    /// A matrix, by rows, every row as long (at most 3 × 3).
    Matrix(Vec<Vec<ExprId>>),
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
    /// A matrix of `rows` rows and `cols` columns.
    Matrix {
        /// Its rows.
        rows: usize,
        /// Its columns.
        cols: usize,
    },
}

impl std::fmt::Display for Ty {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Ty::Scalar => f.write_str("a scalar"),
            Ty::Vec2 => f.write_str("a 2-vector"),
            Ty::Vec3 => f.write_str("a 3-vector"),
            Ty::Matrix { rows, cols } => write!(f, "a {rows}×{cols} matrix"),
        }
    }
}

impl Value {
    /// The type.
    pub fn ty(&self) -> Ty {
        match self {
            Value::Scalar(_) => Ty::Scalar,
            Value::Vector(v) if v.len() == 2 => Ty::Vec2,
            Value::Vector(_) => Ty::Vec3,
            Value::Matrix(rows) => Ty::Matrix { rows: rows.len(), cols: rows.first().map_or(0, Vec::len) },
        }
    }

    /// The scalar, if this is one.
    pub fn as_scalar(&self) -> Option<ExprId> {
        match self {
            Value::Scalar(e) => Some(*e),
            Value::Vector(_) | Value::Matrix(_) => None,
        }
    }

    /// Every component expression (one for a scalar; a matrix's entries row by row).
    pub fn components(&self) -> Vec<ExprId> {
        match self {
            Value::Scalar(e) => vec![*e],
            Value::Vector(v) => v.clone(),
            Value::Matrix(rows) => rows.iter().flatten().copied().collect(),
        }
    }

    /// The number of columns of a matrix (`None` for a scalar or a vector).
    pub fn columns(&self) -> Option<usize> {
        match self {
            Value::Matrix(rows) => rows.first().map(Vec::len),
            Value::Scalar(_) | Value::Vector(_) => None,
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

/// A 2- or 3-vector as a 3-vector (z = 0 for a plane).
pub fn padded(arena: &mut ExprArena, v: &[ExprId]) -> [ExprId; 3] {
    let zero = arena.zero();
    [v[0], v.get(1).copied().unwrap_or(zero), v.get(2).copied().unwrap_or(zero)]
}

/// a × b.
pub fn cross(arena: &mut ExprArena, a: &[ExprId; 3], b: &[ExprId; 3]) -> [ExprId; 3] {
    let mut c = |i: usize, j: usize| {
        let p = arena.mul2(a[i], b[j]);
        let q = arena.mul2(a[j], b[i]);
        arena.sub(p, q)
    };
    [c(1, 2), c(2, 0), c(0, 1)]
}
