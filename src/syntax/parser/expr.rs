//! Lowering of expressions: precedence is in the grammar's rule structure
//! (`expr` → `term` → `unary` → `power` → `postfix` → `primary`); this file
//! folds each level's flat list into the tree, left-associative except `^`,
//! and keeps every tree within [`MAX_EXPR_DEPTH`] levels.

use pest::iterators::Pair;

use super::super::ast::{Axis, BinOp, BodyQuantity, Expr, ExprKind, Ident};
use super::super::diagnostic::Diagnostic;
use super::super::span::Span;
use super::{Lower, Lowered, MAX_EXPR_DEPTH, MAX_NESTING, Rule, child, parts};

/// An expression under construction, with the depth of its tree.
pub(super) struct Deep {
    /// The expression.
    pub(super) expr: Expr,
    /// Levels in its tree (a leaf is 1).
    pub(super) depth: usize,
}

/// Builds an expression node, refusing trees deeper than [`MAX_EXPR_DEPTH`].
pub(super) fn node(kind: ExprKind, span: Span, depth: usize) -> Lowered<Deep> {
    if depth > MAX_EXPR_DEPTH {
        return Err(Diagnostic::error(span, "expression is nested too deeply")
            .with_hint("an expression tree may be at most 1024 levels deep; split it with `let`"));
    }
    Ok(Deep { expr: Expr { kind, span }, depth })
}

impl Lower {
    /// An `expr` as a finished [`Expr`].
    pub(super) fn lower_value(&self, pair: Pair<'_, Rule>) -> Lowered<Expr> {
        Ok(self.lower_expr(pair)?.expr)
    }

    /// A binary node over two operands.
    fn binary(op: BinOp, lhs: Deep, rhs: Deep) -> Lowered<Deep> {
        let (span, depth) = (lhs.expr.span.to(rhs.expr.span), lhs.depth.max(rhs.depth) + 1);
        node(ExprKind::Binary(op, Box::new(lhs.expr), Box::new(rhs.expr)), span, depth)
    }

    /// Wraps an operand in the unary minuses written before it (innermost last).
    fn negate(&self, minuses: Vec<Pair<'_, Rule>>, operand: Deep) -> Lowered<Deep> {
        if minuses.len() > MAX_NESTING {
            let span = self.span(&minuses[0]).to(operand.expr.span);
            return Err(Diagnostic::error(span, "expression is nested too deeply")
                .with_hint("more than 256 minus signs in a row"));
        }
        minuses.iter().rev().try_fold(operand, |inner, minus| {
            let span = self.span(minus).to(inner.expr.span);
            node(ExprKind::Neg(Box::new(inner.expr)), span, inner.depth + 1)
        })
    }

    /// `expr`: terms joined by `add_op`, left-associative.
    pub(super) fn lower_expr(&self, pair: Pair<'_, Rule>) -> Lowered<Deep> {
        let mut parts = parts(pair);
        let mut acc = self.lower_term(child(&mut parts, "grammar: expr starts with a term"))?;
        while let Some(op) = parts.next() {
            let rhs = self.lower_term(child(&mut parts, "grammar: add_op is followed by a term"))?;
            acc = Self::binary(self.lower_add_op(&op)?, acc, rhs)?;
        }
        Ok(acc)
    }

    /// `add_op`.
    fn lower_add_op(&self, pair: &Pair<'_, Rule>) -> Lowered<BinOp> {
        match pair.as_str() {
            "+" => Ok(BinOp::Add),
            "-" => Ok(BinOp::Sub),
            _ => Err(self.internal(pair)),
        }
    }

    /// `term`: factors joined by `mul_op`, left-associative.
    fn lower_term(&self, pair: Pair<'_, Rule>) -> Lowered<Deep> {
        let mut parts = parts(pair);
        let mut acc = self.lower_unary(child(&mut parts, "grammar: term starts with a factor"))?;
        while let Some(op) = parts.next() {
            let rhs = self.lower_unary(child(&mut parts, "grammar: mul_op is followed by a factor"))?;
            acc = Self::binary(self.lower_mul_op(&op)?, acc, rhs)?;
        }
        Ok(acc)
    }

    /// `mul_op`.
    fn lower_mul_op(&self, pair: &Pair<'_, Rule>) -> Lowered<BinOp> {
        match pair.as_str() {
            "*" => Ok(BinOp::Mul),
            "/" => Ok(BinOp::Div),
            _ => Err(self.internal(pair)),
        }
    }

    /// `unary`: minuses, then a power; `-x^2` is `-(x^2)`.
    fn lower_unary(&self, pair: Pair<'_, Rule>) -> Lowered<Deep> {
        let (minuses, power): (Vec<_>, Vec<_>) = parts(pair).partition(|p| p.as_rule() == Rule::neg);
        let power = child(&mut power.into_iter(), "grammar: unary ends with a power");
        let power = self.lower_power(power)?;
        self.negate(minuses, power)
    }

    /// `power`: a base and exponents, folded from the right.
    fn lower_power(&self, pair: Pair<'_, Rule>) -> Lowered<Deep> {
        let mut parts = parts(pair);
        let base = self.lower_postfix(child(&mut parts, "grammar: power starts with a base"))?;
        let mut operands = vec![(Vec::new(), base)];
        for exponent in parts {
            operands.push(self.lower_exponent(exponent)?);
        }
        let (minuses, last) = operands.pop().expect("grammar: a power has at least its base");
        let mut acc = self.negate(minuses, last)?;
        while let Some((minuses, base)) = operands.pop() {
            let power = Self::binary(BinOp::Pow, base, acc)?;
            acc = self.negate(minuses, power)?;
        }
        Ok(acc)
    }

    /// `exponent`: its minuses (applied by [`Lower::lower_power`]) and operand.
    fn lower_exponent<'i>(&self, pair: Pair<'i, Rule>) -> Lowered<(Vec<Pair<'i, Rule>>, Deep)> {
        let (minuses, operand): (Vec<_>, Vec<_>) = pair.into_inner().partition(|p| p.as_rule() == Rule::neg);
        let operand = child(&mut operand.into_iter(), "grammar: exponent ends with an operand");
        Ok((minuses, self.lower_postfix(operand)?))
    }

    /// `postfix`: primes and components, applied left to right.
    fn lower_postfix(&self, pair: Pair<'_, Rule>) -> Lowered<Deep> {
        let mut parts = parts(pair).peekable();
        let mut acc = self.lower_primary(child(&mut parts, "grammar: postfix starts with a primary"))?;
        while let Some(suffix) = parts.next() {
            let span = acc.expr.span.to(self.span(&suffix));
            let inner = Box::new(acc.expr);
            let kind = match suffix.as_rule() {
                Rule::primes => ExprKind::Prime(inner, self.lower_primes(&suffix)?),
                Rule::component => {
                    let argument = parts.next_if(|p| p.as_rule() == Rule::member_argument);
                    let span = argument.as_ref().map_or(span, |a| span.to(self.span(a)));
                    let argument = match argument {
                        Some(a) => {
                            Some(self.lower_expr(child(&mut super::parts(a), "grammar: `(k)` holds an expression"))?)
                        }
                        None => None,
                    };
                    let depth = acc.depth.max(argument.as_ref().map_or(0, |a| a.depth)) + 1;
                    let kind = self.lower_member(*inner, &suffix, argument.map(|a| a.expr))?;
                    acc = node(kind, span, depth)?;
                    continue;
                }
                Rule::index => {
                    let index =
                        self.lower_expr(child(&mut super::parts(suffix), "grammar: an index holds an expression"))?;
                    let depth = acc.depth.max(index.depth) + 1;
                    acc = node(ExprKind::Index(inner, Box::new(index.expr)), span, depth)?;
                    continue;
                }
                _ => return Err(self.internal(&suffix)),
            };
            acc = node(kind, span, acc.depth + 1)?;
        }
        Ok(acc)
    }

    /// `primes`: `'` or `''`.
    fn lower_primes(&self, pair: &Pair<'_, Rule>) -> Lowered<u8> {
        match pair.as_str().len() {
            1 => Ok(1),
            2 => Ok(2),
            n => Err(Diagnostic::error(self.span(pair), format!("too many primes: {n} time derivatives"))
                .with_hint("only `x'` (velocity) and `x''` (acceleration) exist")),
        }
    }

    /// `component` with its `member_argument`: `.x`, `.y`, `.z`, `.w` of a
    /// vector or quaternion, or `.omega`, `.L`, `.axis(k)` after a body's name.
    fn lower_member(&self, inner: Expr, pair: &Pair<'_, Rule>, argument: Option<Expr>) -> Lowered<ExprKind> {
        let span = self.span(pair);
        let word = &pair.as_str()[1..];
        let no_argument = || match &argument {
            Some(a) => Err(Diagnostic::error(a.span, format!("`.{word}` takes no argument"))
                .with_hint("only a body's `.axis(k)` takes one")),
            None => Ok(()),
        };
        let axis = match word {
            "x" => Some(Axis::X),
            "y" => Some(Axis::Y),
            "z" => Some(Axis::Z),
            "w" => Some(Axis::W),
            _ => None,
        };
        if let Some(axis) = axis {
            no_argument()?;
            return Ok(ExprKind::Component(Box::new(inner), axis));
        }
        let quantity = match word {
            "omega" | "L" => {
                no_argument()?;
                if word == "omega" { BodyQuantity::Omega } else { BodyQuantity::AngularMomentum }
            }
            "axis" => match argument {
                Some(k) => BodyQuantity::Axis(Box::new(k)),
                None => {
                    return Err(Diagnostic::error(span, "`.axis` needs the axis's number")
                        .with_hint("write `top.axis(3)` for the body's third axis in space axes"));
                }
            },
            other => {
                return Err(Diagnostic::error(span, format!("unknown component `.{other}`")).with_hint(
                    "the components of a vector are `.x`, `.y` and `.z`, a quaternion's `.w`, `.x`, `.y`, `.z`; a body has `.omega`, `.L` and `.axis(k)`",
                ));
            }
        };
        let ExprKind::Name(name) = &inner.kind else {
            return Err(Diagnostic::error(inner.span, format!("`.{word}` follows a body's name"))
                .with_hint(format!("write `NAME.{word}` with the name of a `body`")));
        };
        Ok(ExprKind::BodyQuantity { body: Ident { name: name.clone(), span: inner.span }, quantity })
    }

    /// `primary`: one operand.
    fn lower_primary(&self, pair: Pair<'_, Rule>) -> Lowered<Deep> {
        let operand = child(&mut parts(pair), "grammar: primary has one operand");
        let span = self.span(&operand);
        match operand.as_rule() {
            Rule::number => self.lower_number(&operand),
            Rule::ident => node(ExprKind::Name(operand.as_str().to_string()), span, 1),
            Rule::call => self.lower_call(operand),
            Rule::paren => self.lower_paren(operand),
            Rule::abs => self.lower_abs(operand),
            Rule::matrix => self.lower_matrix(operand),
            Rule::inertia_expr => self.lower_inertia_expr(operand),
            _ => Err(self.internal(&operand)),
        }
    }

    /// `number`: keeps the text; overflowing literals are refused.
    fn lower_number(&self, pair: &Pair<'_, Rule>) -> Lowered<Deep> {
        let text = pair.as_str();
        let span = self.span(pair);
        match text.parse::<f64>() {
            Ok(value) if value.is_finite() => node(ExprKind::Number { text: text.to_string(), value }, span, 1),
            Ok(_) => Err(Diagnostic::error(span, format!("number `{text}` is too large"))
                .with_hint("the largest number is about 1.8e308")),
            Err(_) => Err(self.internal(pair)),
        }
    }

    /// `call`: `f(a, b)`.
    fn lower_call(&self, pair: Pair<'_, Rule>) -> Lowered<Deep> {
        let span = self.span(&pair);
        let mut parts = parts(pair);
        let func = self.lower_ident(&child(&mut parts, "grammar: call starts with its name"));
        let (mut args, mut depth) = (Vec::new(), 1);
        for arg in parts {
            let arg = self.lower_expr(arg)?;
            depth = depth.max(arg.depth + 1);
            args.push(arg.expr);
        }
        node(ExprKind::Call { func, args }, span, depth)
    }

    /// `paren`: `(a)` is `a` (its span widened to the parentheses); two or
    /// three elements make a vector.
    fn lower_paren(&self, pair: Pair<'_, Rule>) -> Lowered<Deep> {
        let span = self.span(&pair);
        let mut elements = parts(pair).map(|e| self.lower_expr(e)).collect::<Lowered<Vec<_>>>()?;
        match elements.len() {
            1 => {
                let mut group = elements.pop().expect("grammar: paren has one element here");
                group.expr.span = span;
                Ok(group)
            }
            2 | 3 => {
                let depth = elements.iter().map(|e| e.depth).max().unwrap_or(0) + 1;
                node(ExprKind::Vector(elements.into_iter().map(|e| e.expr).collect()), span, depth)
            }
            n => Err(Diagnostic::error(span, format!("a vector has 2 or 3 components, found {n}"))
                .with_hint("mech works in the plane or in space: write `(x, y)` or `(x, y, z)`")),
        }
    }

    /// `abs`: `|e|`.
    fn lower_abs(&self, pair: Pair<'_, Rule>) -> Lowered<Deep> {
        let span = self.span(&pair);
        let inner = self.lower_expr(child(&mut parts(pair), "grammar: abs holds an expression"))?;
        node(ExprKind::Abs(Box::new(inner.expr)), span, inner.depth + 1)
    }
}
