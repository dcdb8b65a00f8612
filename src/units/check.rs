//! Inference and checking of dimensions over a model's statements (after
//! `use` is expanded): every expression's dimension from its parts, with
//! the rules of SPEC §13. Works on the syntax tree, where every
//! subexpression still has its span, so each mismatch points at both sides.
//!
//! What has which dimension:
//! - a coordinate has its declared unit's, or none (`: angle` or no unit);
//!   `q'` is dim(q)/s, `q''` dim(q)/s², `t` is a time, `T`, `V`, `L` are energies;
//! - a parameter has the dimension of its value times its unit: `2 kg` is a
//!   mass, `sqrt(k/m)` a frequency, a plain number is dimensionless;
//! - the literal `0` fits any dimension, and so do inputs and multipliers,
//!   whose dimensions are not declared;
//! - a `let` has its value's dimension; a `fn` is checked at each call with
//!   its arguments' dimensions.

use std::collections::HashMap;

use crate::symbolic::{Func, Number};
use crate::syntax::ast::{BinOp, Energy, Expr, ExprKind, FrameMotion, Ident, Item, ItemKind, Orientation, UnitExpr};
use crate::syntax::span::Span;

use super::dimension::Dimension;
use super::error::{Expectation, Side, UnitsError};
use super::table::Unit;
use super::{Dimensions, energy_expectation};

/// The dimension of an expression: a definite one, or any (the literal 0,
/// an input, a multiplier: they agree with everything).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Dim {
    /// A definite dimension.
    Of(Dimension),
    /// Fits any dimension.
    Any,
}

impl Dim {
    /// A binary operation when both are definite, else any.
    fn zip(self, other: Dim, op: impl Fn(Dimension, Dimension) -> Dimension) -> Dim {
        match (self, other) {
            (Dim::Of(a), Dim::Of(b)) => Dim::Of(op(a, b)),
            _ => Dim::Any,
        }
    }

    /// The dimension when definite.
    fn known(self) -> Option<Dimension> {
        match self {
            Dim::Of(d) => Some(d),
            Dim::Any => None,
        }
    }
}

/// How deeply `fn` calls may nest while checking (deeper is left unchecked).
const MAX_CALL_DEPTH: usize = 64;

/// The checker's names and what it has found.
#[derive(Default)]
struct Checker<'a> {
    coords: HashMap<&'a str, Dimension>,
    params: HashMap<&'a str, Dim>,
    lets: HashMap<&'a str, &'a Expr>,
    fns: HashMap<&'a str, (&'a [Ident], &'a Expr)>,
    /// Dimensions of the `let`s already inferred (`Any` while one is being inferred).
    let_dims: HashMap<&'a str, Dim>,
    /// The arguments of the `fn` calls being inlined, innermost last.
    locals: Vec<HashMap<&'a str, Dim>>,
    errors: Vec<UnitsError>,
    /// The model is `along` a variable: its `L` is an integrand, of no fixed dimension.
    path: bool,
    /// The variable of `along x: UNIT` and its unit's dimension: `y'` is
    /// then dim(y)/dim(x). Without a unit x carries none, and a derivative
    /// fits any dimension.
    along: Option<(&'a str, Dimension)>,
    /// The statement `L = …`, whose dimension `L` has along x (in time it is an energy).
    integrand: Option<&'a Expr>,
}

/// Checks the statements of a model with units; every error found.
pub fn check(items: &[Item]) -> Result<Dimensions, Vec<UnitsError>> {
    let mut checker = Checker::default();
    checker.declare(items);
    let mut dimensions = Dimensions::default();
    for item in items {
        if let ItemKind::Coord(defs) = &item.kind {
            for d in defs {
                let dimension = checker.coords.get(d.name.name.as_str()).copied().unwrap_or(Dimension::NONE);
                let angle = d.angle || d.unit.as_ref().and_then(|u| Unit::resolve(u).ok()).is_some_and(|u| u.angle);
                dimensions.coords.push((d.name.name.clone(), dimension, angle));
                if let Some((unit, resolved)) = d.unit.as_ref().and_then(|u| Unit::resolve(u).ok().map(|r| (u, r))) {
                    if !resolved.scale.is_one() {
                        dimensions.declared.push((d.name.name.clone(), unit.written(), 1.0 / resolved.scale.to_f64()));
                    }
                }
            }
        }
        if let ItemKind::Param(defs) = &item.kind {
            for d in defs {
                let dim = checker.params.get(d.name.name.as_str()).and_then(|d| d.known());
                dimensions.params.push((d.name.name.clone(), dim));
            }
        }
    }
    dimensions.rate = match (checker.path, checker.along) {
        (false, _) => Some(Dimension::TIME),
        (true, along) => along.map(|(_, d)| d),
    };
    checker.statements(items);
    dimensions.statements = items.to_vec();
    if checker.errors.is_empty() { Ok(dimensions) } else { Err(checker.errors) }
}

/// The dimension of an expression over the names of `items` (`None` when
/// it fits any), or the first mismatch inside it.
pub(super) fn dimension_of(items: &[Item], e: &Expr) -> Result<Option<Dimension>, UnitsError> {
    let mut checker = Checker::default();
    checker.declare(items);
    Ok(checker.infer(e)?.known())
}

/// The dimension of ∫L dx for a model `along x: UNIT` whose integrand has
/// a definite dimension.
pub(super) fn functional_dimension(items: &[Item]) -> Option<Dimension> {
    let mut checker = Checker::default();
    checker.declare(items);
    let (_, x) = checker.along?;
    let l = checker.integrand?;
    Some(checker.infer(l).ok()?.known()?.mul(x))
}

/// The value's span with its unit's.
fn with_unit(value: &Expr, unit: Option<&UnitExpr>) -> Span {
    unit.map_or(value.span, |u| value.span.to(u.span))
}

/// An exponent that is a constant number, as a ratio (`2`, `-1`, `1/2`, `0.5`).
fn constant_ratio(e: &Expr) -> Option<(i64, i64)> {
    let as_pair = |n: Number| match n {
        Number::Rational(p, q) => Some((p, q)),
        Number::Float(_) => None,
    };
    let number = |(p, q): (i64, i64)| Number::ratio(p, q);
    match &e.kind {
        ExprKind::Number { text, .. } => as_pair(Number::parse_decimal(text)?),
        ExprKind::Neg(inner) => as_pair(number(constant_ratio(inner)?).neg()),
        ExprKind::Binary(op, a, b) => {
            let (a, b) = (number(constant_ratio(a)?), number(constant_ratio(b)?));
            as_pair(match op {
                BinOp::Add => a.add(b),
                BinOp::Sub => a.add(b.neg()),
                BinOp::Mul => a.mul(b),
                BinOp::Div if !b.is_zero() => a.mul(b.recip()),
                _ => return None,
            })
        }
        _ => None,
    }
}

impl<'a> Checker<'a> {
    /// Records every name's dimension (parameters in order, each over the earlier ones).
    fn declare(&mut self, items: &'a [Item]) {
        for item in items {
            match &item.kind {
                ItemKind::Coord(defs) => {
                    for d in defs {
                        let dimension = match &d.unit {
                            Some(unit) => self.unit(unit).map_or(Dimension::NONE, |u| u.dimension),
                            None => Dimension::NONE,
                        };
                        self.coords.insert(&d.name.name, dimension);
                    }
                }
                ItemKind::Input(names) => {
                    for name in names {
                        self.params.insert(&name.name, Dim::Any);
                    }
                }
                ItemKind::Energy { which: Energy::Lagrangian, value, .. } => self.integrand = Some(value),
                ItemKind::Along { variable, unit } => {
                    self.path = true;
                    if let Some(u) = unit.as_ref().and_then(|u| self.unit(u)) {
                        self.along = Some((&variable.name, u.dimension));
                    }
                }
                ItemKind::Let { name, value } => {
                    self.lets.insert(&name.name, value);
                }
                ItemKind::Fn { name, params, body } => {
                    self.fns.insert(&name.name, (params, body));
                }
                _ => {}
            }
        }
        for item in items {
            let ItemKind::Param(defs) = &item.kind else { continue };
            for d in defs {
                let dim = self.valued(&d.value, d.unit.as_ref());
                self.params.insert(&d.name.name, dim);
            }
        }
    }

    /// A unit as written, resolved; an unknown unit is reported once.
    fn unit(&mut self, unit: &UnitExpr) -> Option<Unit> {
        match Unit::resolve(unit) {
            Ok(u) => Some(u),
            Err(e) => {
                self.report(e);
                None
            }
        }
    }

    /// Records an error unless the same one is known already.
    fn report(&mut self, e: UnitsError) {
        if !self.errors.contains(&e) {
            self.errors.push(e);
        }
    }

    /// The dimension of `value unit` (a parameter's or an initial value).
    fn valued(&mut self, value: &'a Expr, unit: Option<&UnitExpr>) -> Dim {
        let dim = self.infer_reported(value);
        let Some(unit) = unit else { return dim };
        match (dim, self.unit(unit)) {
            (_, None) => Dim::Any,
            (Dim::Any, Some(u)) => Dim::Of(u.dimension),
            (Dim::Of(d), Some(u)) => Dim::Of(d.mul(u.dimension)),
        }
    }

    /// [`Checker::infer`], its error reported and the dimension then any.
    fn infer_reported(&mut self, e: &'a Expr) -> Dim {
        self.infer(e).unwrap_or_else(|error| {
            self.report(error);
            Dim::Any
        })
    }

    /// Checks every statement.
    fn statements(&mut self, items: &'a [Item]) {
        let mut gravity: Option<Side> = None;
        // (name, mass, position) of every particle and body, for gravity.
        let mut masses: Vec<(String, Side, Side)> = Vec::new();
        for item in items {
            if let Err(e) = self.statement(item, &mut gravity, &mut masses) {
                self.report(e);
            }
        }
        let Some(field) = gravity else { return };
        for (name, mass, position) in masses {
            if field.dimension.mul(mass.dimension).mul(position.dimension) != Dimension::ENERGY {
                self.report(UnitsError::Gravity { name, field, mass, position });
                return;
            }
        }
    }

    /// The side of an expression with a definite dimension, if it has one.
    fn side(&mut self, e: &'a Expr) -> Result<Option<Side>, UnitsError> {
        Ok(self.infer(e)?.known().map(|dimension| Side { span: e.span, dimension }))
    }

    /// Checks one statement.
    fn statement(
        &mut self,
        item: &'a Item,
        gravity: &mut Option<Side>,
        masses: &mut Vec<(String, Side, Side)>,
    ) -> Result<(), UnitsError> {
        match &item.kind {
            // Along x the integrand has no fixed dimension, but its parts must agree.
            ItemKind::Energy { value, .. } if self.path => self.infer(value).map(|_| ()),
            ItemKind::Energy { which, target_span, value } => {
                let what = energy_expectation(*which);
                self.expect(what, *target_span, value)
            }
            ItemKind::Dissipation(value) => {
                // The statement starts with its keyword.
                let keyword = Span::new(item.span.source, item.span.start as usize, item.span.start as usize + 11);
                self.expect(Expectation::Dissipation, keyword, value)
            }
            ItemKind::Particle { name, mass, position, .. } => {
                let (Some(m), Some(r)) = (self.side(mass)?, self.side(position)?) else { return Ok(()) };
                masses.push((name.name.clone(), m, r));
                self.kinetic(&name.name, m, r, false)
            }
            ItemKind::Body { name, mass, position, inertia, orientation, .. } => {
                if let (Some(m), Some(r)) = (self.side(mass)?, self.side(position)?) {
                    masses.push((name.name.clone(), m, r));
                    self.kinetic(&name.name, m, r, false)?;
                }
                let angle = match orientation {
                    Orientation::Angle(a) => self.side(a)?,
                    Orientation::Euler(angles, _) => {
                        let [a, b, c] = &**angles;
                        self.agree(&[a, b, c], |first, other| UnitsError::Components { first, other })?;
                        self.side(a)?
                    }
                    // A quaternion's components are pure numbers.
                    Orientation::Rotation(q) => Some(Side { span: q.span, dimension: Dimension::NONE }),
                };
                match (self.side(inertia)?, angle) {
                    (Some(i), Some(a)) => self.kinetic(&name.name, i, a, true),
                    _ => Ok(()),
                }
            }
            ItemKind::Gravity { field, .. } => {
                *gravity = self.side(field)?;
                Ok(())
            }
            ItemKind::Constraint { lhs, rhs, .. } => {
                self.agree(&[lhs, rhs], |lhs, rhs| UnitsError::ConstraintSides { lhs, rhs }).map(|_| ())
            }
            ItemKind::ForceOn { coord, value } => {
                let Some(&q) = self.coords.get(coord.name.as_str()) else { return Ok(()) };
                let wanted = Dimension::ENERGY.div(q);
                match self.side(value)? {
                    Some(force) if force.dimension != wanted => Err(UnitsError::GeneralizedForce {
                        name: coord.name.clone(),
                        coord: Side { span: coord.span, dimension: wanted },
                        force,
                    }),
                    _ => Ok(()),
                }
            }
            // A torque's dimension (an energy per angle) is inferred, not checked.
            ItemKind::Torque { value, .. } => self.side(value).map(|_| ()),
            ItemKind::ForceAt { point, force } => match (self.side(point)?, self.side(force)?) {
                (Some(point), Some(force)) if point.dimension.mul(force.dimension) != Dimension::ENERGY => {
                    Err(UnitsError::PointForce { point, force })
                }
                _ => Ok(()),
            },
            ItemKind::Init(assigns) => {
                for a in assigns {
                    let Some(&q) = self.coords.get(a.name.name.as_str()) else { continue };
                    let wanted = if a.velocity { q.div(Dimension::TIME) } else { q };
                    let Dim::Of(found) = self.valued(&a.value, a.unit.as_ref()) else { continue };
                    if found != wanted {
                        let name = if a.velocity { format!("{}'", a.name.name) } else { a.name.name.clone() };
                        let bare = a.unit.is_none() && matches!(a.value.kind, ExprKind::Number { .. });
                        let value = Side { span: with_unit(&a.value, a.unit.as_ref()), dimension: found };
                        let coord = Side { span: a.name.span, dimension: wanted };
                        self.report(UnitsError::Init { name, coord, value, bare });
                    }
                }
                Ok(())
            }
            ItemKind::Coord(defs) => {
                for d in defs {
                    let Some(domain) = &d.domain else { continue };
                    let q = self.coords.get(d.name.name.as_str()).copied().unwrap_or(Dimension::NONE);
                    for end in [&domain.lo, &domain.hi].into_iter().flatten() {
                        match self.side(end)? {
                            Some(end) if end.dimension != q => {
                                let coord = Side { span: d.name.span, dimension: q };
                                self.report(UnitsError::Domain { name: d.name.name.clone(), coord, end });
                            }
                            _ => {}
                        }
                    }
                }
                Ok(())
            }
            ItemKind::Let { name, .. } => {
                self.let_dim(&name.name);
                Ok(())
            }
            // A frame turns at an angular velocity about an axis of any
            // length (only its direction counts; its components agree)
            // through a point; a translating frame's origin is a position.
            ItemKind::Frame { name, motion: FrameMotion::Rotating { rate, axis, at } } => {
                self.expect(Expectation::FrameRate, name.span, rate)?;
                self.infer(axis)?;
                match at {
                    Some(at) => self.expect(Expectation::FrameOrigin, name.span, at),
                    None => Ok(()),
                }
            }
            ItemKind::Frame { name, motion: FrameMotion::Accelerating(origin) } => {
                self.expect(Expectation::FrameOrigin, name.span, origin)
            }
            ItemKind::Param(_)
            | ItemKind::Fn { .. }
            | ItemKind::Use(_)
            | ItemKind::Input(_)
            | ItemKind::Along { .. } => Ok(()),
        }
    }

    /// `what` (given at `target`) is `value`, which must have `what`'s dimension.
    fn expect(&mut self, what: Expectation, target: Span, value: &'a Expr) -> Result<(), UnitsError> {
        match self.side(value)? {
            Some(found) if found.dimension != what.dimension() => Err(UnitsError::Expected { what, target, found }),
            _ => Ok(()),
        }
    }

    /// ½ m |r'|² (or ½ I φ'² for `rotation`) must be an energy.
    fn kinetic(&mut self, name: &str, mass: Side, position: Side, rotation: bool) -> Result<(), UnitsError> {
        let energy = mass.dimension.mul(position.dimension.div(Dimension::TIME).powi(2));
        if energy == Dimension::ENERGY {
            return Ok(());
        }
        let name = name.to_string();
        Err(if rotation {
            UnitsError::Rotation { name, inertia: mass, angle: position }
        } else {
            UnitsError::Particle { name, mass, position }
        })
    }

    /// The common dimension of expressions that must agree, or the error
    /// `mismatch(first, other)` for the first one that does not.
    fn agree(&mut self, exprs: &[&'a Expr], mismatch: impl Fn(Side, Side) -> UnitsError) -> Result<Dim, UnitsError> {
        let mut first: Option<Side> = None;
        for e in exprs {
            let Some(side) = self.side(e)? else { continue };
            match first {
                None => first = Some(side),
                Some(f) if f.dimension != side.dimension => return Err(mismatch(f, side)),
                Some(_) => {}
            }
        }
        Ok(first.map_or(Dim::Any, |f| Dim::Of(f.dimension)))
    }

    /// The dimension of a `let`, inferred once.
    fn let_dim(&mut self, name: &'a str) -> Option<Dim> {
        if let Some(d) = self.let_dims.get(name) {
            return Some(*d);
        }
        let value = *self.lets.get(name)?;
        self.let_dims.insert(name, Dim::Any);
        // A `let` sees the model's names, not the arguments of a call it is used in.
        let locals = std::mem::take(&mut self.locals);
        let dim = self.infer_reported(value);
        self.locals = locals;
        self.let_dims.insert(name, dim);
        Some(dim)
    }

    /// The dimension of a name.
    fn name(&mut self, name: &'a str) -> Dim {
        if let Some(d) = self.locals.last().and_then(|frame| frame.get(name)) {
            return *d;
        }
        if let Some(q) = self.coords.get(name) {
            return Dim::Of(*q);
        }
        if let Some(p) = self.params.get(name) {
            return *p;
        }
        if let Some(d) = self.let_dim(name) {
            return d;
        }
        if let Some((_, d)) = self.along.filter(|(x, _)| *x == name) {
            return Dim::Of(d);
        }
        if let (true, "L", Some(value)) = (self.path, name, self.integrand) {
            return self.infer(value).unwrap_or(Dim::Any);
        }
        match name {
            "t" => Dim::Of(Dimension::TIME),
            "pi" => Dim::Of(Dimension::NONE),
            "T" | "V" | "L" => Dim::Of(Dimension::ENERGY),
            _ => Dim::Any,
        }
    }

    /// The dimension of an expression, or the first mismatch inside it.
    fn infer(&mut self, e: &'a Expr) -> Result<Dim, UnitsError> {
        Ok(match &e.kind {
            ExprKind::Number { value, .. } => {
                if *value == 0.0 {
                    Dim::Any
                } else {
                    Dim::Of(Dimension::NONE)
                }
            }
            ExprKind::Name(name) => self.name(name),
            ExprKind::BodyQuantity { .. } => Dim::Any,
            ExprKind::Neg(inner) | ExprKind::Component(inner, _) | ExprKind::Abs(inner) => self.infer(inner)?,
            ExprKind::Prime(inner, order) if self.path => match self.along {
                Some((_, x)) => self.infer(inner)?.zip(Dim::Of(x.powi(i32::from(*order))), Dimension::div),
                // Along x with no unit, x carries none: a derivative fits any dimension.
                None => {
                    self.infer(inner)?;
                    Dim::Any
                }
            },
            ExprKind::Prime(inner, order) => {
                self.infer(inner)?.zip(Dim::Of(Dimension::TIME.powi(i32::from(*order))), Dimension::div)
            }
            ExprKind::Binary(BinOp::Add | BinOp::Sub, ..) => {
                let mut terms = Vec::new();
                collect_terms(e, &mut terms);
                self.agree(&terms, |first, other| UnitsError::Terms { first, other })?
            }
            ExprKind::Binary(BinOp::Mul, a, b) => self.infer(a)?.zip(self.infer(b)?, Dimension::mul),
            ExprKind::Binary(BinOp::Div, a, b) => self.infer(a)?.zip(self.infer(b)?, Dimension::div),
            ExprKind::Binary(BinOp::Pow, base, exponent) => self.power(base, exponent)?,
            ExprKind::Vector(components) => {
                let components: Vec<&Expr> = components.iter().collect();
                self.agree(&components, |first, other| UnitsError::Components { first, other })?
            }
            ExprKind::Call { func, args } => self.call(func, args)?,
            ExprKind::Matrix(rows) => {
                let entries: Vec<&Expr> = rows.iter().flatten().collect();
                self.agree(&entries, |first, other| UnitsError::Components { first, other })?
            }
            ExprKind::Index(inner, index) => {
                self.infer(index)?;
                self.infer(inner)?
            }
            ExprKind::Inertia(inertia) => self.inertia(inertia)?,
        })
    }

    /// A tensor of inertia: mass × length², its sizes (or the particles'
    /// positions) and the point it is about agreeing, its masses too.
    fn inertia(&mut self, inertia: &'a crate::syntax::ast::Inertia) -> Result<Dim, UnitsError> {
        use crate::syntax::ast::InertiaSource;
        let (masses, mut lengths): (Vec<&Expr>, Vec<&Expr>) = match &inertia.source {
            InertiaSource::Shape { mass, sizes, .. } => (vec![mass], sizes.iter().map(|(_, e)| e).collect()),
            InertiaSource::Particles(points) => points.iter().map(|(m, p)| (m, p)).unzip(),
        };
        lengths.extend(inertia.about.iter());
        if let Some(r) = &inertia.rotated {
            self.infer(r)?;
        }
        let mass = self.agree(&masses, |first, other| UnitsError::Components { first, other })?;
        let length = self.agree(&lengths, |first, other| UnitsError::Components { first, other })?;
        Ok(mass.zip(length, |m, l| m.mul(l.powi(2))))
    }

    /// `base ^ exponent`: the exponent is a pure number, and a constant one
    /// when the base has a dimension.
    fn power(&mut self, base: &'a Expr, exponent: &'a Expr) -> Result<Dim, UnitsError> {
        let b = self.infer(base)?;
        if let Dim::Of(d) = self.infer(exponent)?
            && !d.is_dimensionless()
        {
            let base = Side { span: base.span, dimension: b.known().unwrap_or(Dimension::NONE) };
            return Err(UnitsError::Exponent { base, exponent: Side { span: exponent.span, dimension: d } });
        }
        let Dim::Of(d) = b else { return Ok(Dim::Any) };
        if d.is_dimensionless() {
            return Ok(b);
        }
        match constant_ratio(exponent) {
            Some((p, q)) => Ok(d.pow_ratio(p, q).map_or(Dim::Any, Dim::Of)),
            None => {
                Err(UnitsError::VariablePower { base: Side { span: base.span, dimension: d }, exponent: exponent.span })
            }
        }
    }

    /// A call of a built-in function or a `fn`.
    fn call(&mut self, func: &'a Ident, args: &'a [Expr]) -> Result<Dim, UnitsError> {
        let name = func.name.as_str();
        if let Some(&(params, body)) = self.fns.get(name) {
            if params.len() != args.len() || self.locals.len() >= MAX_CALL_DEPTH {
                return Ok(Dim::Any);
            }
            let mut frame = HashMap::new();
            for (p, a) in params.iter().zip(args) {
                frame.insert(p.name.as_str(), self.infer(a)?);
            }
            self.locals.push(frame);
            let result = self.infer(body);
            self.locals.pop();
            return result;
        }
        let both = |checker: &mut Checker<'a>| -> Result<Dim, UnitsError> {
            let refs: Vec<&Expr> = args.iter().collect();
            checker.agree(&refs, |first, other| UnitsError::Arguments { function: name.to_string(), first, other })
        };
        match (name, args) {
            ("sqrt", [x]) => {
                return Ok(self.infer(x)?.known().map_or(Dim::Any, |d| d.pow_ratio(1, 2).map_or(Dim::Any, Dim::Of)));
            }
            ("dot" | "cross", [a, b]) => return Ok(self.infer(a)?.zip(self.infer(b)?, Dimension::mul)),
            _ => {}
        }
        let Some(f) = Func::from_name(name) else {
            for a in args {
                self.infer(a)?;
            }
            return Ok(Dim::Any);
        };
        match f {
            Func::Sin
            | Func::Cos
            | Func::Tan
            | Func::Asin
            | Func::Acos
            | Func::Atan
            | Func::Sinh
            | Func::Cosh
            | Func::Tanh
            | Func::Exp
            | Func::Log => {
                for a in args {
                    if let Some(argument) = self.side(a)?
                        && !argument.dimension.is_dimensionless()
                    {
                        return Err(UnitsError::NotDimensionless {
                            function: name.to_string(),
                            function_span: func.span,
                            argument,
                        });
                    }
                }
                Ok(Dim::Of(Dimension::NONE))
            }
            Func::Atan2 => both(self).map(|_| Dim::Of(Dimension::NONE)),
            Func::Min | Func::Max => both(self),
            Func::Abs => both(self),
            Func::Sign => {
                both(self)?;
                Ok(Dim::Of(Dimension::NONE))
            }
        }
    }
}

/// The terms of a chain of `+` and `-`, left to right.
fn collect_terms<'a>(e: &'a Expr, terms: &mut Vec<&'a Expr>) {
    match &e.kind {
        ExprKind::Binary(BinOp::Add | BinOp::Sub, a, b) => {
            collect_terms(a, terms);
            collect_terms(b, terms);
        }
        _ => terms.push(e),
    }
}

/// The parameters written as a plain number with no unit (so pure numbers)
/// that are used by name inside `span`: the likely culprits of a mismatch there.
pub fn unitless_parameters_within(items: &[Item], span: Span) -> Vec<String> {
    let unitless: Vec<&str> = items
        .iter()
        .filter_map(|item| match &item.kind {
            ItemKind::Param(defs) => Some(defs),
            _ => None,
        })
        .flatten()
        .filter(|d| d.unit.is_none() && matches!(d.value.kind, ExprKind::Number { value, .. } if value != 0.0))
        .map(|d| d.name.name.as_str())
        .collect();
    let mut found: Vec<String> = Vec::new();
    let mut visit = |e: &Expr| {
        if let ExprKind::Name(name) = &e.kind
            && e.span.source == span.source
            && span.start <= e.span.start
            && e.span.end <= span.end
            && unitless.contains(&name.as_str())
            && !found.contains(name)
        {
            found.push(name.clone());
        }
    };
    for item in items {
        for e in item_exprs(&item.kind) {
            walk(e, &mut visit);
        }
    }
    found
}

/// Calls `visit` on `e` and every subexpression.
fn walk<'a>(e: &'a Expr, visit: &mut impl FnMut(&'a Expr)) {
    visit(e);
    match &e.kind {
        ExprKind::Number { .. } | ExprKind::Name(_) => {}
        ExprKind::Neg(inner) | ExprKind::Component(inner, _) | ExprKind::Abs(inner) | ExprKind::Prime(inner, _) => {
            walk(inner, visit)
        }
        ExprKind::Binary(_, a, b) => {
            walk(a, visit);
            walk(b, visit);
        }
        ExprKind::Call { args: many, .. } | ExprKind::Vector(many) => many.iter().for_each(|x| walk(x, visit)),
        ExprKind::Matrix(..) | ExprKind::Index(..) | ExprKind::Inertia(..) | ExprKind::BodyQuantity { .. } => {
            e.children().into_iter().for_each(|x| walk(x, visit))
        }
    }
}

/// The expressions a statement writes.
fn item_exprs(kind: &ItemKind) -> Vec<&Expr> {
    match kind {
        ItemKind::Param(defs) => defs.iter().map(|d| &d.value).collect(),
        ItemKind::Coord(defs) => {
            defs.iter().filter_map(|d| d.domain.as_ref()).flat_map(|d| d.lo.iter().chain(d.hi.iter())).collect()
        }
        ItemKind::Let { value, .. } | ItemKind::Energy { value, .. } | ItemKind::ForceOn { value, .. } => vec![value],
        ItemKind::Fn { body, .. } => vec![body],
        ItemKind::Particle { mass, position, .. } => vec![mass, position],
        ItemKind::Gravity { field: e, .. } | ItemKind::Dissipation(e) | ItemKind::Torque { value: e, .. } => vec![e],
        ItemKind::Frame { motion: FrameMotion::Rotating { rate, axis, at }, .. } => {
            let mut v = vec![rate, axis];
            v.extend(at);
            v
        }
        ItemKind::Frame { motion: FrameMotion::Accelerating(r), .. } => vec![r],
        ItemKind::Body { mass, position, inertia, orientation, .. } => {
            let mut v = vec![mass, position, inertia];
            match orientation {
                Orientation::Angle(a) => v.push(a),
                Orientation::Euler(angles, _) => v.extend(angles.iter()),
                Orientation::Rotation(_) => {}
            }
            v
        }
        ItemKind::Constraint { lhs, rhs, .. } => vec![lhs, rhs],
        ItemKind::ForceAt { point, force } => vec![point, force],
        ItemKind::Init(assigns) => assigns.iter().map(|a| &a.value).collect(),
        ItemKind::Use(_) | ItemKind::Input(_) | ItemKind::Along { .. } => Vec::new(),
    }
}
