//! Matrices in the model language (SPEC §9): products with scalars,
//! vectors and matrices, sums, `transpose`, `det`, `trace`, `inverse` (by
//! the adjugate, for 2 × 2 and 3 × 3) and indexing from 1, all symbolic,
//! entry by entry, with the shape errors located at the operand at fault.

use crate::symbolic::{ExprArena, ExprId};
use crate::syntax::ast::BinOp;
use crate::syntax::span::Span;

use super::error::ModelError;
use super::ty::{Ty, Value};

/// The functions of matrices, besides those of `symbolic::func`.
pub const MATRIX_FUNCTIONS: &[&str] = &["transpose", "det", "trace", "inverse"];

/// Rows of expressions.
pub type Rows = Vec<Vec<ExprId>>;

/// A binary operation with at least one matrix operand (`a` at `sa`, `b` at `sb`).
pub fn binary(ar: &mut ExprArena, op: BinOp, a: Value, b: Value, sa: Span, sb: Span) -> Result<Value, ModelError> {
    use Value::{Matrix, Scalar, Vector};
    let (ta, tb) = (a.ty(), b.ty());
    let shape = |operation: &'static str| ModelError::ShapeMismatch {
        operation,
        left: ta,
        right: tb,
        span: sa.to(sb),
        left_span: sa,
        right_span: sb,
    };
    Ok(match (op, a, b) {
        (BinOp::Add | BinOp::Sub, Matrix(x), Matrix(y)) => {
            if ta != tb {
                return Err(shape(if op == BinOp::Add { "add" } else { "subtract" }));
            }
            Matrix(
                x.iter()
                    .zip(&y)
                    .map(|(p, q)| {
                        p.iter()
                            .zip(q)
                            .map(|(&u, &v)| if op == BinOp::Add { ar.add2(u, v) } else { ar.sub(u, v) })
                            .collect()
                    })
                    .collect(),
            )
        }
        (BinOp::Mul, Scalar(s), Matrix(m)) | (BinOp::Mul, Matrix(m), Scalar(s)) => {
            Matrix(m.iter().map(|row| row.iter().map(|&c| ar.mul2(s, c)).collect()).collect())
        }
        (BinOp::Div, Matrix(m), Scalar(s)) => {
            Matrix(m.iter().map(|row| row.iter().map(|&c| ar.div(c, s)).collect()).collect())
        }
        (BinOp::Mul, Matrix(m), Vector(v)) => {
            let cols = m.first().map_or(0, Vec::len);
            // A 2-vector meets a 3×3 matrix as (x, y, 0).
            let mut v = v;
            if v.len() == 2 && cols == 3 {
                v.push(ar.zero());
            }
            if v.len() != cols {
                return Err(shape("multiply"));
            }
            Vector(mat_vec(ar, &m, &v))
        }
        (BinOp::Mul, Matrix(x), Matrix(y)) => {
            if x.first().map_or(0, Vec::len) != y.len() {
                return Err(shape("multiply"));
            }
            Matrix(mat_mul(ar, &x, &y))
        }
        (BinOp::Mul, v @ Vector(_), Matrix(_)) => {
            return Err(ModelError::TypeMismatch {
                expected:
                    "a matrix or a scalar on the left of `*` (a matrix multiplies a vector on its right: `I * w`)"
                        .into(),
                found: v.ty(),
                span: sa,
            });
        }
        (BinOp::Add | BinOp::Sub, Matrix(_), other) => {
            return Err(ModelError::TypeMismatch {
                expected: format!("{ta} (to add to a matrix)"),
                found: other.ty(),
                span: sb,
            });
        }
        (BinOp::Add | BinOp::Sub, other, Matrix(_)) => {
            return Err(ModelError::TypeMismatch {
                expected: format!("{} (to add to {})", other.ty(), other.ty()),
                found: tb,
                span: sb,
            });
        }
        (BinOp::Div, _, Matrix(_)) => {
            return Err(ModelError::TypeMismatch {
                expected: "a scalar divisor (`inverse(A)` inverts a matrix)".into(),
                found: tb,
                span: sb,
            });
        }
        (BinOp::Div, Matrix(_), v) => {
            return Err(ModelError::TypeMismatch { expected: "a scalar divisor".into(), found: v.ty(), span: sb });
        }
        (BinOp::Pow, Matrix(_), _) => {
            return Err(ModelError::TypeMismatch {
                expected: "a scalar base (multiply matrices with `*`)".into(),
                found: ta,
                span: sa,
            });
        }
        (BinOp::Pow, _, Matrix(_)) => {
            return Err(ModelError::TypeMismatch { expected: "a scalar exponent".into(), found: tb, span: sb });
        }
        (_, a, b) => {
            return Err(ModelError::TypeMismatch {
                expected: "a matrix operand".into(),
                found: a.ty().max_of(b.ty()),
                span: sa.to(sb),
            });
        }
    })
}

/// `m v`.
pub fn mat_vec(ar: &mut ExprArena, m: &Rows, v: &[ExprId]) -> Vec<ExprId> {
    m.iter()
        .map(|row| {
            let terms: Vec<ExprId> = row.iter().zip(v).map(|(&a, &b)| ar.mul2(a, b)).collect();
            ar.add(&terms)
        })
        .collect()
}

/// `x y`.
pub fn mat_mul(ar: &mut ExprArena, x: &Rows, y: &Rows) -> Rows {
    let cols = y.first().map_or(0, Vec::len);
    x.iter()
        .map(|row| {
            (0..cols)
                .map(|j| {
                    let terms: Vec<ExprId> = row.iter().zip(y).map(|(&a, yrow)| ar.mul2(a, yrow[j])).collect();
                    ar.add(&terms)
                })
                .collect()
        })
        .collect()
}

/// The transpose.
pub fn transpose(m: &Rows) -> Rows {
    let cols = m.first().map_or(0, Vec::len);
    (0..cols).map(|j| m.iter().map(|row| row[j]).collect()).collect()
}

/// The trace of a square matrix.
pub fn trace(ar: &mut ExprArena, m: &Rows) -> ExprId {
    let diagonal: Vec<ExprId> = (0..m.len()).map(|i| m[i][i]).collect();
    ar.add(&diagonal)
}

/// The determinant of a square matrix (cofactor expansion along the first row).
pub fn det(ar: &mut ExprArena, m: &Rows) -> ExprId {
    match m.len() {
        0 => ar.one(),
        1 => m[0][0],
        n => {
            let mut terms = Vec::with_capacity(n);
            for j in 0..n {
                let minor = minor(m, 0, j);
                let d = det(ar, &minor);
                let term = ar.mul2(m[0][j], d);
                terms.push(if j % 2 == 0 { term } else { ar.neg(term) });
            }
            ar.add(&terms)
        }
    }
}

/// The inverse of a square matrix: the adjugate over the determinant.
pub fn inverse(ar: &mut ExprArena, m: &Rows) -> Rows {
    let n = m.len();
    let d = det(ar, m);
    let mut inv = vec![vec![ar.zero(); n]; n];
    for (i, row) in m.iter().enumerate() {
        for j in 0..row.len() {
            // (adj m)[j][i] = (−1)^(i+j) det(minor(i, j)).
            let cofactor = if n == 1 { ar.one() } else { det(ar, &minor(m, i, j)) };
            let signed = if (i + j) % 2 == 0 { cofactor } else { ar.neg(cofactor) };
            inv[j][i] = ar.div(signed, d);
        }
    }
    inv
}

/// `m` without row `i` and column `j`.
fn minor(m: &Rows, i: usize, j: usize) -> Rows {
    m.iter()
        .enumerate()
        .filter(|&(r, _)| r != i)
        .map(|(_, row)| row.iter().enumerate().filter(|&(c, _)| c != j).map(|(_, &x)| x).collect())
        .collect()
}

/// The square matrix `value` is, or a type error at `span` naming `function`.
pub fn square(value: Value, function: &str, span: Span) -> Result<Rows, ModelError> {
    match value {
        Value::Matrix(rows) if rows.first().is_some_and(|r| r.len() == rows.len()) => Ok(rows),
        other => Err(ModelError::TypeMismatch {
            expected: format!("a square matrix (the argument of `{function}`)"),
            found: other.ty(),
            span,
        }),
    }
}

impl Ty {
    /// The more structured of two types (for messages about a pair).
    fn max_of(self, other: Ty) -> Ty {
        if matches!(self, Ty::Matrix { .. }) { self } else { other }
    }
}
