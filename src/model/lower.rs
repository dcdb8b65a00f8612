//! Lowering expressions: AST → [`Value`] over the arena, with names
//! resolved through a [`Scope`], component-wise vector algebra, matrices
//! (`matrix.rs`) and inertia tensors (`inertia.rs`), type checking, `fn`
//! inlining and `'` as the total time derivative.

use std::collections::HashMap;

use crate::symbolic::{ExprArena, ExprId, Func, Number, SymbolId};
use crate::syntax::ast::{Axis, BinOp, BodyQuantity, Expr, ExprKind, Ident};
use crate::syntax::span::Span;

use super::error::{ModelError, suggest};
use super::matrix::{self, MATRIX_FUNCTIONS};
use super::ty::{Ty, Value, common_length, cross, dot, padded};

/// Names the language gives a fixed meaning.
pub const RESERVED: &[&str] = &["t", "pi", "L", "T", "V"];

/// Functions built into the language besides the table in `symbolic::func`.
pub const BUILTINS: &[&str] = &["sqrt", "dot", "cross", "transpose", "det", "trace", "inverse"];

/// What a name stands for.
#[derive(Clone, Debug)]
pub enum Binding {
    /// Coordinate number `index` (its position, velocity and acceleration symbols).
    Coord {
        /// Index into the model's coordinates.
        index: usize,
        /// Position symbol.
        q: SymbolId,
        /// Velocity symbol.
        velocity: SymbolId,
        /// Acceleration symbol.
        acceleration: SymbolId,
    },
    /// A parameter symbol.
    Param(SymbolId),
    /// A `let`, lowered on first use.
    Let(Box<Expr>),
    /// A `fn`, inlined at each call.
    Fn {
        /// Parameter names.
        params: Vec<Ident>,
        /// Body.
        body: Box<Expr>,
    },
    /// A value known outright (`T`, `V`, `L` once the model is built, multipliers).
    Known(Value),
    /// The quaternion `q` of `body … rotation q`: its components `q.w`,
    /// `q.x`, `q.y`, `q.z` are coordinates (their position symbols, in order).
    Quaternion {
        /// The position symbols of `q.w`, `q.x`, `q.y`, `q.z`.
        components: [SymbolId; 4],
    },
    /// A body, for `NAME.omega`, `NAME.L` and `NAME.axis(k)`.
    Body(Box<super::bodies::BodyView>),
}

/// The names visible in a model, with where each was defined.
#[derive(Clone, Debug, Default)]
pub struct Scope {
    bindings: HashMap<String, (Binding, Span)>,
    lets_done: HashMap<String, Value>,
    /// Every body's quantities by its name, for `NAME.omega`, `NAME.L` and
    /// `NAME.axis(k)`: found even where the name also means something
    /// else (a body called `disk` beside the stdlib's `fn disk`).
    bodies: HashMap<String, super::bodies::BodyView>,
}

impl Scope {
    /// Defines a name, or reports the earlier definition.
    pub fn define(&mut self, name: &Ident, binding: Binding) -> Result<(), ModelError> {
        if RESERVED.contains(&name.name.as_str())
            || BUILTINS.contains(&name.name.as_str())
            || Func::from_name(&name.name).is_some()
        {
            return Err(ModelError::Reserved { name: name.name.clone(), span: name.span });
        }
        if let Some((_, previous)) = self.bindings.get(&name.name) {
            return Err(ModelError::Duplicate { name: name.name.clone(), span: name.span, previous: *previous });
        }
        self.bindings.insert(name.name.clone(), (binding, name.span));
        Ok(())
    }

    /// Defines or replaces a name without checks (for `T`, `V`, `L` and multipliers).
    pub fn set_known(&mut self, name: &str, value: Value, span: Span) {
        self.bindings.insert(name.to_string(), (Binding::Known(value), span));
    }

    /// Binds a body's name for `NAME.omega`; on its own the name keeps
    /// what it means already, if anything (a body's binding is replaced).
    pub fn bind_body(&mut self, name: &Ident, view: super::bodies::BodyView) {
        self.bodies.insert(name.name.clone(), view.clone());
        match self.bindings.get_mut(&name.name) {
            None => {
                self.bindings.insert(name.name.clone(), (Binding::Body(Box::new(view)), name.span));
            }
            Some((binding @ Binding::Body(_), _)) => *binding = Binding::Body(Box::new(view)),
            Some(_) => {}
        }
    }

    /// The binding of a name.
    pub fn get(&self, name: &str) -> Option<&Binding> {
        self.bindings.get(name).map(|(b, _)| b)
    }

    /// Where a name was defined.
    pub fn span(&self, name: &str) -> Option<Span> {
        self.bindings.get(name).map(|(_, s)| *s)
    }

    /// Every defined name.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.bindings.keys().map(String::as_str)
    }
}

/// Lowers expressions of one model.
pub struct Lowerer<'a> {
    /// Where nodes go.
    pub arena: &'a mut ExprArena,
    /// Names.
    pub scope: &'a mut Scope,
    /// The time symbol.
    pub time: SymbolId,
    /// `(symbol, rate)` pairs for the total time derivative.
    pub rates: Vec<(SymbolId, ExprId)>,
    /// Lets being lowered right now (cycle detection).
    in_progress: Vec<String>,
    /// Fns being inlined right now (recursion detection).
    calls: Vec<String>,
}

/// The arguments of the `fn` being inlined, by parameter name.
pub(super) type Locals = HashMap<String, Value>;

impl<'a> Lowerer<'a> {
    /// A lowerer over a scope; `rates` drive `'`.
    pub fn new(
        arena: &'a mut ExprArena,
        scope: &'a mut Scope,
        time: SymbolId,
        rates: Vec<(SymbolId, ExprId)>,
    ) -> Lowerer<'a> {
        Lowerer { arena, scope, time, rates, in_progress: Vec::new(), calls: Vec::new() }
    }

    /// Lowers an expression to a value.
    pub fn lower(&mut self, e: &Expr) -> Result<Value, ModelError> {
        self.lower_in(e, &Locals::new())
    }

    /// Lowers an expression that must be a scalar.
    pub fn lower_scalar(&mut self, e: &Expr) -> Result<ExprId, ModelError> {
        let v = self.lower(e)?;
        scalar(&v, e.span)
    }

    /// Lowers an expression that must be a vector.
    pub fn lower_vector(&mut self, e: &Expr) -> Result<Vec<ExprId>, ModelError> {
        match self.lower(e)? {
            Value::Vector(v) => Ok(v),
            other => Err(mismatch("a vector", &other, e.span)),
        }
    }

    /// Lowers a position: a vector, or a scalar on a line.
    pub fn lower_point(&mut self, e: &Expr) -> Result<Vec<ExprId>, ModelError> {
        match self.lower(e)? {
            Value::Vector(v) => Ok(v),
            Value::Scalar(x) => Ok(vec![x]),
            other => Err(mismatch("a position (a vector)", &other, e.span)),
        }
    }

    /// Lowers with the arguments of the `fn` being inlined in scope.
    pub(super) fn lower_in(&mut self, e: &Expr, locals: &Locals) -> Result<Value, ModelError> {
        match &e.kind {
            ExprKind::Number { text, value } => {
                if !value.is_finite() {
                    return Err(ModelError::NonFinite { text: text.clone(), span: e.span });
                }
                let n = Number::parse_decimal(text).unwrap_or(Number::float(*value));
                Ok(Value::Scalar(self.arena.num(n)))
            }
            ExprKind::Name(name) => self.lookup(name, e.span, locals),
            ExprKind::Neg(x) => {
                let v = self.lower_in(x, locals)?;
                Ok(self.map(v, |a, c| a.neg(c)))
            }
            ExprKind::Binary(op, a, b) => {
                let va = self.lower_in(a, locals)?;
                let vb = self.lower_in(b, locals)?;
                self.binary(*op, va, vb, a.span, b.span)
            }
            ExprKind::Call { func, args } => self.call(func, args, e.span, locals),
            ExprKind::Vector(items) => {
                let mut comps = Vec::with_capacity(items.len());
                for item in items {
                    let v = self.lower_in(item, locals)?;
                    comps.push(scalar(&v, item.span)?);
                }
                Ok(Value::Vector(comps))
            }
            ExprKind::Matrix(rows) => {
                let mut lowered = Vec::with_capacity(rows.len());
                for row in rows {
                    let mut entries = Vec::with_capacity(row.len());
                    for entry in row {
                        let v = self.lower_in(entry, locals)?;
                        entries.push(scalar(&v, entry.span)?);
                    }
                    lowered.push(entries);
                }
                Ok(Value::Matrix(lowered))
            }
            ExprKind::Index(x, index) => {
                let v = self.lower_in(x, locals)?;
                let i = self.lower_in(index, locals)?;
                let i = scalar(&i, index.span)?;
                let Some(i) = self.arena.as_number(i).and_then(|n| n.as_integer()) else {
                    return Err(ModelError::BadIndex { span: index.span });
                };
                let of = v.ty();
                let out_of_range = |len: usize| ModelError::IndexOutOfRange { index: i, of, len, span: index.span };
                let at = |len: usize| usize::try_from(i).ok().filter(|&i| (1..=len).contains(&i)).map(|i| i - 1);
                match v {
                    Value::Vector(comps) => {
                        at(comps.len()).map(|k| Value::Scalar(comps[k])).ok_or_else(|| out_of_range(comps.len()))
                    }
                    Value::Matrix(rows) => {
                        let n = rows.len();
                        at(n).map(|k| Value::Vector(rows[k].clone())).ok_or_else(|| out_of_range(n))
                    }
                    Value::Scalar(_) => Err(ModelError::TypeMismatch {
                        expected: "a vector or a matrix (to index)".into(),
                        found: Ty::Scalar,
                        span: x.span,
                    }),
                }
            }
            ExprKind::Inertia(inertia) => {
                let parts = super::inertia::lower_inertia(self, inertia, locals)?;
                Ok(Value::Matrix(parts.tensor))
            }
            ExprKind::Component(x, axis) => {
                if let ExprKind::Name(name) = &x.kind
                    && !locals.contains_key(name)
                    && let Some(Binding::Quaternion { components }) = self.scope.get(name)
                {
                    let i = match axis {
                        Axis::W => 0,
                        Axis::X => 1,
                        Axis::Y => 2,
                        Axis::Z => 3,
                    };
                    return Ok(Value::Scalar(self.arena.sym(components[i])));
                }
                let v = self.lower_in(x, locals)?;
                match v {
                    Value::Vector(comps) => {
                        let i = match axis {
                            Axis::X => 0,
                            Axis::Y => 1,
                            Axis::Z => 2,
                            Axis::W => return Err(ModelError::NotAQuaternion { span: e.span }),
                        };
                        Ok(Value::Scalar(comps.get(i).copied().unwrap_or_else(|| self.arena.zero())))
                    }
                    other => Err(mismatch("a vector (to take a component of)", &other, x.span)),
                }
            }
            ExprKind::BodyQuantity { body, quantity } => self.body_quantity(body, quantity, locals),
            ExprKind::Abs(x) => match self.lower_in(x, locals)? {
                Value::Scalar(s) => Ok(Value::Scalar(self.arena.call(Func::Abs, &[s]))),
                Value::Vector(v) => {
                    let d = dot(self.arena, &v, &v);
                    Ok(Value::Scalar(self.arena.sqrt(d)))
                }
                other => Err(mismatch(
                    "a scalar or a vector (for `|…|`; `det(A)` is a matrix's determinant)",
                    &other,
                    x.span,
                )),
            },
            ExprKind::Prime(x, order) => {
                let mut v = self.lower_in(x, locals)?;
                for _ in 0..*order {
                    let rates = self.rates.clone();
                    v = self.map(v, |a, c| a.chain(c, &rates));
                }
                Ok(v)
            }
        }
    }

    fn map(&mut self, v: Value, mut f: impl FnMut(&mut ExprArena, ExprId) -> ExprId) -> Value {
        match v {
            Value::Scalar(s) => Value::Scalar(f(self.arena, s)),
            Value::Vector(cs) => Value::Vector(cs.into_iter().map(|c| f(self.arena, c)).collect()),
            Value::Matrix(rows) => {
                Value::Matrix(rows.into_iter().map(|r| r.into_iter().map(|c| f(self.arena, c)).collect()).collect())
            }
        }
    }

    fn lookup(&mut self, name: &str, span: Span, locals: &Locals) -> Result<Value, ModelError> {
        if let Some(v) = locals.get(name) {
            return Ok(v.clone());
        }
        match name {
            "t" if self.arena.symbol_name(self.time) == "t" => return Ok(Value::Scalar(self.arena.sym(self.time))),
            "t" => {
                let independent = self.arena.symbol_name(self.time).to_string();
                return Err(ModelError::TimeInPath { independent, span });
            }
            "pi" => return Ok(Value::Scalar(self.arena.num(Number::Float(std::f64::consts::PI)))),
            _ => {}
        }
        let Some(binding) = self.scope.get(name).cloned() else {
            let mut candidates: Vec<&str> = self.scope.names().collect();
            candidates.extend(locals.keys().map(String::as_str));
            return Err(ModelError::UnknownName {
                name: name.to_string(),
                span,
                suggestion: suggest(name, candidates.into_iter()),
            });
        };
        match binding {
            Binding::Coord { q, .. } => Ok(Value::Scalar(self.arena.sym(q))),
            Binding::Param(s) => Ok(Value::Scalar(self.arena.sym(s))),
            Binding::Known(v) => Ok(v),
            Binding::Quaternion { .. } => Err(ModelError::QuaternionValue { name: name.to_string(), span }),
            Binding::Body(_) => Err(ModelError::TypeMismatch {
                expected: "a value (a body has `.omega`, `.L` and `.axis(k)`)".into(),
                found: Ty::Scalar,
                span,
            }),
            Binding::Fn { .. } => Err(ModelError::TypeMismatch {
                expected: "a value (call the function with arguments)".into(),
                found: Ty::Scalar,
                span,
            }),
            Binding::Let(expr) => {
                if let Some(v) = self.scope.lets_done.get(name) {
                    return Ok(v.clone());
                }
                if self.in_progress.iter().any(|n| n == name) {
                    return Err(ModelError::Cycle { name: name.to_string(), span });
                }
                self.in_progress.push(name.to_string());
                let v = self.lower_in(&expr, &Locals::new());
                self.in_progress.pop();
                let v = v?;
                self.scope.lets_done.insert(name.to_string(), v.clone());
                Ok(v)
            }
        }
    }

    /// `NAME.omega`, `NAME.L`, `NAME.axis(k)` of a body.
    fn body_quantity(&mut self, body: &Ident, quantity: &BodyQuantity, locals: &Locals) -> Result<Value, ModelError> {
        let Some(view) = self.scope.bodies.get(&body.name).cloned() else {
            return Err(ModelError::UnknownBody {
                name: body.name.clone(),
                span: body.span,
                suggestion: suggest(&body.name, self.scope.bodies.keys().map(String::as_str)),
            });
        };
        // Inside its own statement only a body's axes are known.
        if view.omega.is_empty() && !matches!(quantity, BodyQuantity::Axis(_)) {
            return Err(ModelError::NotSupported {
                what: format!("`{}`'s angular velocity or momentum inside its own `body` statement", body.name),
                span: body.span,
            });
        }
        match quantity {
            BodyQuantity::Omega => Ok(Value::Vector(view.omega.clone())),
            BodyQuantity::AngularMomentum => Ok(Value::Vector(view.momentum.clone())),
            BodyQuantity::Axis(k) => {
                let v = self.lower_in(k, locals)?;
                let i = scalar(&v, k.span)?;
                let Some(i) = self.arena.as_number(i).and_then(|n| n.as_integer()) else {
                    return Err(ModelError::BadIndex { span: k.span });
                };
                match usize::try_from(i).ok().filter(|i| (1..=3).contains(i)) {
                    Some(i) => Ok(Value::Vector(view.rotation.iter().map(|row| row[i - 1]).collect())),
                    None => Err(ModelError::IndexOutOfRange {
                        index: i,
                        of: Ty::Matrix { rows: 3, cols: 3 },
                        len: 3,
                        span: k.span,
                    }),
                }
            }
        }
    }

    fn binary(&mut self, op: BinOp, a: Value, b: Value, sa: Span, sb: Span) -> Result<Value, ModelError> {
        use Value::{Matrix, Scalar, Vector};
        let ar = &mut *self.arena;
        if matches!(a, Matrix(_)) || matches!(b, Matrix(_)) {
            return matrix::binary(ar, op, a, b, sa, sb);
        }
        Ok(match (op, a, b) {
            (BinOp::Add, Scalar(x), Scalar(y)) => Scalar(ar.add2(x, y)),
            (BinOp::Sub, Scalar(x), Scalar(y)) => Scalar(ar.sub(x, y)),
            (BinOp::Mul, Scalar(x), Scalar(y)) => Scalar(ar.mul2(x, y)),
            (BinOp::Div, Scalar(x), Scalar(y)) => Scalar(ar.div(x, y)),
            (BinOp::Pow, Scalar(x), Scalar(y)) => Scalar(ar.pow(x, y)),
            (BinOp::Add | BinOp::Sub, Vector(x), Vector(y)) => {
                let (x, y) = common_length(ar, &x, &y);
                Vector(
                    x.iter()
                        .zip(&y)
                        .map(|(&p, &q)| if op == BinOp::Add { ar.add2(p, q) } else { ar.sub(p, q) })
                        .collect(),
                )
            }
            (BinOp::Mul, Scalar(s), Vector(v)) | (BinOp::Mul, Vector(v), Scalar(s)) => {
                Vector(v.iter().map(|&c| ar.mul2(s, c)).collect())
            }
            (BinOp::Div, Vector(v), Scalar(s)) => Vector(v.iter().map(|&c| ar.div(c, s)).collect()),
            (BinOp::Add | BinOp::Sub, Scalar(_), v @ Vector(_)) => {
                return Err(mismatch("a scalar (to add to a scalar)", &v, sb));
            }
            (BinOp::Add | BinOp::Sub, Vector(_), Scalar(_)) => {
                return Err(ModelError::TypeMismatch {
                    expected: "a vector (to add to a vector)".into(),
                    found: Ty::Scalar,
                    span: sb,
                });
            }
            (BinOp::Mul, v @ Vector(_), Vector(_)) => {
                return Err(ModelError::TypeMismatch {
                    expected: "a scalar (vectors multiply with `dot` or `cross`)".into(),
                    found: v.ty(),
                    span: sa,
                });
            }
            (BinOp::Div, _, v @ Vector(_)) => return Err(mismatch("a scalar divisor", &v, sb)),
            (BinOp::Pow, v @ Vector(_), _) => return Err(mismatch("a scalar base", &v, sa)),
            (BinOp::Pow, _, v @ Vector(_)) => return Err(mismatch("a scalar exponent", &v, sb)),
            (_, Matrix(_), _) | (_, _, Matrix(_)) => unreachable!("matrix operands are handled by `matrix::binary`"),
        })
    }

    fn call(&mut self, func: &Ident, args: &[Expr], span: Span, locals: &Locals) -> Result<Value, ModelError> {
        let name = func.name.as_str();
        let arity = |expected: usize| {
            if args.len() == expected {
                Ok(())
            } else {
                Err(ModelError::Arity { name: name.to_string(), expected, found: args.len(), span })
            }
        };
        if let Some(f) = Func::from_name(name) {
            arity(f.info().arity())?;
            let mut xs = Vec::with_capacity(args.len());
            for a in args {
                let v = self.lower_in(a, locals)?;
                xs.push(scalar(&v, a.span)?);
            }
            return Ok(Value::Scalar(self.arena.call(f, &xs)));
        }
        match name {
            "sqrt" => {
                arity(1)?;
                let v = self.lower_in(&args[0], locals)?;
                let x = scalar(&v, args[0].span)?;
                return Ok(Value::Scalar(self.arena.sqrt(x)));
            }
            "dot" | "cross" => {
                arity(2)?;
                let mut vs = Vec::with_capacity(2);
                for a in args {
                    match self.lower_in(a, locals)? {
                        Value::Vector(v) => vs.push(v),
                        other => return Err(mismatch("a vector", &other, a.span)),
                    }
                }
                if name == "dot" {
                    return Ok(Value::Scalar(dot(self.arena, &vs[0], &vs[1])));
                }
                let (u, w) = (padded(self.arena, &vs[0]), padded(self.arena, &vs[1]));
                return Ok(Value::Vector(cross(self.arena, &u, &w).to_vec()));
            }
            _ if MATRIX_FUNCTIONS.contains(&name) => {
                arity(1)?;
                let v = self.lower_in(&args[0], locals)?;
                let span = args[0].span;
                let ar = &mut *self.arena;
                return Ok(match name {
                    "transpose" => match v {
                        Value::Matrix(rows) => Value::Matrix(matrix::transpose(&rows)),
                        other => return Err(mismatch("a matrix (the argument of `transpose`)", &other, span)),
                    },
                    "det" => Value::Scalar(matrix::det(ar, &matrix::square(v, name, span)?)),
                    "trace" => Value::Scalar(matrix::trace(ar, &matrix::square(v, name, span)?)),
                    _ => Value::Matrix(matrix::inverse(ar, &matrix::square(v, name, span)?)),
                });
            }
            _ => {}
        }
        match self.scope.get(name).cloned() {
            Some(Binding::Fn { params, body }) => {
                arity(params.len())?;
                if self.calls.iter().any(|n| n == name) {
                    return Err(ModelError::Cycle { name: name.to_string(), span });
                }
                let mut inner = Locals::new();
                for (p, a) in params.iter().zip(args) {
                    inner.insert(p.name.clone(), self.lower_in(a, locals)?);
                }
                self.calls.push(name.to_string());
                let v = self.lower_in(&body, &inner);
                self.calls.pop();
                v
            }
            Some(_) => Err(ModelError::UnknownFunction { name: name.to_string(), span: func.span, suggestion: None }),
            None => {
                let mut candidates: Vec<&str> = crate::symbolic::func::FUNCTIONS.iter().map(|f| f.name).collect();
                candidates.extend(BUILTINS);
                let fns: Vec<String> = self
                    .scope
                    .names()
                    .filter(|n| matches!(self.scope.get(n), Some(Binding::Fn { .. })))
                    .map(str::to_string)
                    .collect();
                candidates.extend(fns.iter().map(String::as_str));
                Err(ModelError::UnknownFunction {
                    name: name.to_string(),
                    span: func.span,
                    suggestion: suggest(name, candidates.into_iter()),
                })
            }
        }
    }
}

fn mismatch(expected: &str, v: &Value, span: Span) -> ModelError {
    ModelError::TypeMismatch { expected: expected.into(), found: v.ty(), span }
}

/// The scalar of a value, or a type error at `span`.
pub fn scalar(v: &Value, span: Span) -> Result<ExprId, ModelError> {
    v.as_scalar().ok_or_else(|| mismatch("a scalar", v, span))
}
