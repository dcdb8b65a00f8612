//! Inertia tensors (SPEC §9): the stdlib shapes, each with its centre of
//! mass at the origin and its symmetry axis along z, point masses, a
//! rotation of the shape, and the parallel-axis shift to any point.
//!
//! For a mass M with centre of mass c and tensor I_c about c, the tensor
//! about a point P is I_P = I_c + M (|d|² E − d dᵀ) with d = c − P (the
//! parallel-axis theorem); a shape turned by a rotation R has R I_c Rᵀ.

use crate::symbolic::{ExprArena, ExprId, Number};
use crate::syntax::ast::{Expr, Ident, Inertia, InertiaSource};
use crate::syntax::span::Span;

use super::error::{ModelError, suggest};
use super::lower::{Locals, Lowerer, scalar};
use super::matrix::{Rows, mat_mul, mat_vec, transpose};
use super::ty::{Ty, Value};

/// The stdlib shapes, as written after `inertia`.
pub const SHAPE_NAMES: &[&str] =
    &["rod", "hoop", "disk", "sphere", "shell", "cylinder", "cone", "hemisphere", "cuboid", "cube", "plate"];

/// An inertia tensor with the parts it was made from.
#[derive(Clone, Debug)]
pub struct InertiaParts {
    /// The total mass.
    pub mass: ExprId,
    /// The centre of mass (3 components).
    pub centre: Vec<ExprId>,
    /// The tensor about the centre of mass.
    pub about_centre: Rows,
    /// The point the tensor is about (the origin unless `about` is given).
    pub point: Vec<ExprId>,
    /// The parallel-axis shift M (|d|² E − d dᵀ), d = centre − point.
    pub shift: Rows,
    /// The tensor about the point: `about_centre + shift`.
    pub tensor: Rows,
}

/// How one size of a shape is written.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Size {
    /// A scalar (`length l`).
    Scalar,
    /// A vector of this many components (`sides (a, b, c)`).
    Vector(usize),
}

/// The sizes a shape takes, in the order its formula reads them.
fn sizes_of(shape: &str) -> &'static [(&'static str, Size)] {
    match shape {
        "rod" => &[("length", Size::Scalar)],
        "hoop" | "disk" | "sphere" | "shell" | "hemisphere" => &[("radius", Size::Scalar)],
        "cylinder" | "cone" => &[("radius", Size::Scalar), ("height", Size::Scalar)],
        "cuboid" => &[("sides", Size::Vector(3))],
        "plate" => &[("sides", Size::Vector(2))],
        _ => &[("size", Size::Scalar)],
    }
}

/// How a shape is written, for hints.
fn usage(shape: &str) -> String {
    let sizes: Vec<String> = sizes_of(shape)
        .iter()
        .map(|(word, size)| match (shape, size) {
            (_, Size::Vector(2)) => format!("{word} (a, b)"),
            (_, Size::Vector(_)) => format!("{word} (a, b, c)"),
            ("rod", _) => format!("{word} l"),
            ("cube", _) => format!("{word} a"),
            (_, _) if *word == "height" => format!("{word} h"),
            _ => format!("{word} R"),
        })
        .collect();
    format!("inertia {shape} mass M {}", sizes.join(" "))
}

/// Lowers an `inertia` expression to its tensor and parts.
pub(super) fn lower_inertia(
    lw: &mut Lowerer<'_>,
    inertia: &Inertia,
    locals: &Locals,
) -> Result<InertiaParts, ModelError> {
    let rotation = match &inertia.rotated {
        Some(r) => Some(rotation_matrix(lw, r, locals)?),
        None => None,
    };
    let point = match &inertia.about {
        Some(p) => position(lw, p, locals)?,
        None => vec![lw.arena.zero(); 3],
    };
    let (mass, centre, about_centre) = match &inertia.source {
        InertiaSource::Shape { shape, mass, sizes } => {
            let m = lw.lower_in(mass, locals)?;
            let m = scalar(&m, mass.span)?;
            let values = shape_sizes(lw, shape, sizes, locals)?;
            let moments = principal_moments(lw.arena, &shape.name, m, &values);
            let zero = lw.arena.zero();
            let mut diagonal = vec![vec![zero; 3]; 3];
            for (k, moment) in moments.into_iter().enumerate() {
                diagonal[k][k] = moment;
            }
            let about_centre = match &rotation {
                Some(r) => {
                    let turned = mat_mul(lw.arena, r, &diagonal);
                    mat_mul(lw.arena, &turned, &transpose(r))
                }
                None => diagonal,
            };
            (m, vec![zero; 3], about_centre)
        }
        InertiaSource::Particles(points) => {
            let mut masses = Vec::with_capacity(points.len());
            let mut positions = Vec::with_capacity(points.len());
            for (m, p) in points {
                let mv = lw.lower_in(m, locals)?;
                masses.push(scalar(&mv, m.span)?);
                let r = position(lw, p, locals)?;
                positions.push(match &rotation {
                    Some(rot) => mat_vec(lw.arena, rot, &r),
                    None => r,
                });
            }
            let ar = &mut *lw.arena;
            let total = ar.add(&masses);
            let centre: Vec<ExprId> = (0..3)
                .map(|k| {
                    let moments: Vec<ExprId> = masses.iter().zip(&positions).map(|(&m, r)| ar.mul2(m, r[k])).collect();
                    let sum = ar.add(&moments);
                    ar.div(sum, total)
                })
                .collect();
            let mut about_centre = zeros(ar);
            for (&m, r) in masses.iter().zip(&positions) {
                let d: Vec<ExprId> = r.iter().zip(&centre).map(|(&x, &c)| ar.sub(x, c)).collect();
                let own = point_tensor(ar, m, &d);
                about_centre = add(ar, &about_centre, &own);
            }
            (total, centre, about_centre)
        }
    };
    let ar = &mut *lw.arena;
    let d: Vec<ExprId> = centre.iter().zip(&point).map(|(&c, &p)| ar.sub(c, p)).collect();
    let shift = point_tensor(ar, mass, &d);
    let tensor = add(ar, &about_centre, &shift);
    Ok(InertiaParts { mass, centre, about_centre, point, shift, tensor })
}

/// The principal moments about the centre of mass, in the shape's axes
/// (z the symmetry axis), from the textbook tables.
fn principal_moments(ar: &mut ExprArena, shape: &str, m: ExprId, sizes: &[Vec<ExprId>]) -> [ExprId; 3] {
    // c · M · x² for a rational c.
    let term = |ar: &mut ExprArena, p: i64, q: i64, x: ExprId| {
        let c = ar.num(Number::ratio(p, q));
        let x2 = ar.powi(x, 2);
        ar.mul(&[c, m, x2])
    };
    let first = sizes.first().map_or_else(|| ar.zero(), |s| s[0]);
    match shape {
        "rod" => {
            let side = term(ar, 1, 12, first);
            [side, side, ar.zero()]
        }
        "hoop" => [term(ar, 1, 2, first), term(ar, 1, 2, first), term(ar, 1, 1, first)],
        "disk" => [term(ar, 1, 4, first), term(ar, 1, 4, first), term(ar, 1, 2, first)],
        "sphere" => [term(ar, 2, 5, first); 3],
        "shell" => [term(ar, 2, 3, first); 3],
        "hemisphere" => [term(ar, 83, 320, first), term(ar, 83, 320, first), term(ar, 2, 5, first)],
        "cylinder" | "cone" => {
            let h = sizes.get(1).map_or_else(|| ar.zero(), |s| s[0]);
            // Cylinder: M(3R² + h²)/12 across, MR²/2 along; cone about its
            // centre of mass: 3MR²/20 + 3Mh²/80 across, 3MR²/10 along.
            let (radial, axial, along) =
                if shape == "cylinder" { ((1, 4), (1, 12), (1, 2)) } else { ((3, 20), (3, 80), (3, 10)) };
            let r_part = term(ar, radial.0, radial.1, first);
            let h_part = term(ar, axial.0, axial.1, h);
            let side = ar.add2(r_part, h_part);
            [side, side, term(ar, along.0, along.1, first)]
        }
        "cube" => [term(ar, 1, 6, first); 3],
        _ => {
            // Cuboid sides (a, b, c) or plate sides (a, b) (c = 0).
            let sides = sizes.first().cloned().unwrap_or_default();
            let side = |k: usize, ar: &mut ExprArena| sides.get(k).copied().unwrap_or_else(|| ar.zero());
            let (a, b, c) = (side(0, ar), side(1, ar), side(2, ar));
            let pair = |ar: &mut ExprArena, x: ExprId, y: ExprId| {
                let tx = term(ar, 1, 12, x);
                let ty = term(ar, 1, 12, y);
                ar.add2(tx, ty)
            };
            [pair(ar, b, c), pair(ar, a, c), pair(ar, a, b)]
        }
    }
}

/// Checks a shape's name and sizes and lowers the sizes, in the order of [`sizes_of`].
fn shape_sizes(
    lw: &mut Lowerer<'_>,
    shape: &Ident,
    sizes: &[(Ident, Expr)],
    locals: &Locals,
) -> Result<Vec<Vec<ExprId>>, ModelError> {
    let name = shape.name.as_str();
    if !SHAPE_NAMES.contains(&name) {
        return Err(ModelError::UnknownShape {
            name: name.to_string(),
            span: shape.span,
            suggestion: suggest(name, SHAPE_NAMES.iter().copied()),
        });
    }
    let wanted = sizes_of(name);
    let size_error = |message: String, span: Span| ModelError::ShapeSize { message, span, usage: usage(name) };
    for (k, (word, _)) in sizes.iter().enumerate() {
        if !wanted.iter().any(|(w, _)| *w == word.name) {
            return Err(size_error(format!("a {name} has no `{}`", word.name), word.span));
        }
        if sizes[..k].iter().any(|(w, _)| w.name == word.name) {
            return Err(size_error(format!("`{}` is given twice", word.name), word.span));
        }
    }
    let mut out = Vec::with_capacity(wanted.len());
    for (word, kind) in wanted {
        let Some((_, e)) = sizes.iter().find(|(w, _)| w.name == *word) else {
            return Err(size_error(format!("a {name} needs its `{word}`"), shape.span));
        };
        let v = lw.lower_in(e, locals)?;
        out.push(match (kind, v) {
            (Size::Scalar, Value::Scalar(x)) => vec![x],
            (Size::Vector(n), Value::Vector(v)) if v.len() == *n => v,
            (Size::Scalar, other) => {
                return Err(ModelError::TypeMismatch {
                    expected: format!("a scalar `{word}`"),
                    found: other.ty(),
                    span: e.span,
                });
            }
            (Size::Vector(n), other) => {
                return Err(ModelError::TypeMismatch {
                    expected: format!("{} `{word}`", if *n == 2 { Ty::Vec2 } else { Ty::Vec3 }),
                    found: other.ty(),
                    span: e.span,
                });
            }
        });
    }
    Ok(out)
}

/// A position as three components (a 2-vector gains z = 0).
fn position(lw: &mut Lowerer<'_>, e: &Expr, locals: &Locals) -> Result<Vec<ExprId>, ModelError> {
    match lw.lower_in(e, locals)? {
        Value::Vector(mut v) => {
            if v.len() == 2 {
                v.push(lw.arena.zero());
            }
            Ok(v)
        }
        other => {
            Err(ModelError::TypeMismatch { expected: "a point (a vector)".into(), found: other.ty(), span: e.span })
        }
    }
}

/// A 3 × 3 matrix for `rotated`.
fn rotation_matrix(lw: &mut Lowerer<'_>, e: &Expr, locals: &Locals) -> Result<Rows, ModelError> {
    match lw.lower_in(e, locals)? {
        Value::Matrix(rows) if rows.len() == 3 && rows[0].len() == 3 => Ok(rows),
        other => {
            Err(ModelError::TypeMismatch { expected: "a 3×3 rotation matrix".into(), found: other.ty(), span: e.span })
        }
    }
}

/// The 3 × 3 zero matrix.
fn zeros(ar: &mut ExprArena) -> Rows {
    vec![vec![ar.zero(); 3]; 3]
}

/// `a + b`, entry by entry.
fn add(ar: &mut ExprArena, a: &Rows, b: &Rows) -> Rows {
    a.iter().zip(b).map(|(x, y)| x.iter().zip(y).map(|(&p, &q)| ar.add2(p, q)).collect()).collect()
}

/// The tensor of a point mass m at d: m (|d|² E − d dᵀ).
fn point_tensor(ar: &mut ExprArena, m: ExprId, d: &[ExprId]) -> Rows {
    let squares: Vec<ExprId> = d.iter().map(|&x| ar.powi(x, 2)).collect();
    let norm2 = ar.add(&squares);
    (0..3)
        .map(|i| {
            (0..3)
                .map(|j| {
                    let outer = ar.mul2(d[i], d[j]);
                    let entry = if i == j { ar.sub(norm2, outer) } else { ar.neg(outer) };
                    ar.mul2(m, entry)
                })
                .collect()
        })
        .collect()
}
