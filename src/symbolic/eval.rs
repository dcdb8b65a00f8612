//! The reference evaluator: computes expressions over `f64` in the same
//! order and with the same rules as the JIT, so the two can be compared
//! tightly (usually bit for bit).
//!
//! Rules both follow:
//! - `Add`/`Mul` fold their operands left to right in stored order;
//! - `Pow` with an integer exponent `k`, `1 ≤ |k| ≤ 16`, is the chain
//!   `r = x; r = r*x …` (`|k| − 1` multiplications), then `1/r` if `k < 0`;
//! - `Pow` with a half-integer exponent `k/2` is `sqrt(x)` raised to `k` by
//!   the rule above;
//! - any other `Pow` calls [`func::mech_pow`];
//! - calls go through the table in `func.rs`.

use super::arena::ExprArena;
use super::func;
use super::node::{ExprId, Node};
use super::rational::Number;
use super::symbol::SymbolId;

/// Largest |integer exponent| expanded into multiplications.
pub const MAX_EXPANDED_POWER: u64 = 16;

/// How a numeric exponent is computed (shared with the JIT).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PowPlan {
    /// `x^k` by `|k| − 1` multiplications, reciprocal when `k < 0`.
    Integer(i64),
    /// `sqrt(x)^k`.
    HalfInteger(i64),
    /// `mech_pow(x, e)`.
    General,
}

/// Decides how `x ^ exponent` is computed for a numeric exponent.
pub fn pow_plan(exponent: Number) -> PowPlan {
    match exponent {
        Number::Rational(k, 1) if k != 0 && k.unsigned_abs() <= MAX_EXPANDED_POWER => PowPlan::Integer(k),
        Number::Rational(k, 2) if k.unsigned_abs() <= MAX_EXPANDED_POWER => PowPlan::HalfInteger(k),
        _ => PowPlan::General,
    }
}

/// `x^k` by the chain rule of [`PowPlan::Integer`].
pub fn powi_chain(x: f64, k: i64) -> f64 {
    let mut r = x;
    for _ in 1..k.unsigned_abs() {
        r *= x;
    }
    if k < 0 { 1.0 / r } else { r }
}

/// Evaluates numeric exponents and bases the way the JIT does.
pub fn pow_value(base: f64, exponent: f64, plan: PowPlan) -> f64 {
    match plan {
        PowPlan::Integer(k) => powi_chain(base, k),
        PowPlan::HalfInteger(k) => powi_chain(func::sqrt(base), k),
        PowPlan::General => func::mech_pow(base, exponent),
    }
}

/// Evaluates `roots` with symbol values from `value_of`. Nodes shared by
/// several roots are computed once.
pub fn eval_many(arena: &ExprArena, roots: &[ExprId], value_of: &mut dyn FnMut(SymbolId) -> f64) -> Vec<f64> {
    let order = arena.topological_order(roots);
    let mut values = vec![0.0; order.last().map_or(0, |id| id.index() + 1)];
    for &id in &order {
        values[id.index()] = eval_node(arena, arena.node(id), &values, value_of);
    }
    roots.iter().map(|r| values[r.index()]).collect()
}

/// Evaluates one expression.
pub fn eval(arena: &ExprArena, root: ExprId, value_of: &mut dyn FnMut(SymbolId) -> f64) -> f64 {
    eval_many(arena, &[root], value_of)[0]
}

fn eval_node(arena: &ExprArena, node: &Node, values: &[f64], value_of: &mut dyn FnMut(SymbolId) -> f64) -> f64 {
    let v = |id: &ExprId| values[id.index()];
    match node {
        Node::Num(n) => n.to_f64(),
        Node::Sym(s) => value_of(*s),
        Node::Add(xs) => xs[1..].iter().fold(v(&xs[0]), |acc, x| acc + v(x)),
        Node::Mul(xs) => xs[1..].iter().fold(v(&xs[0]), |acc, x| acc * v(x)),
        Node::Pow([b, e]) => {
            let plan = match arena.node(*e) {
                Node::Num(n) => pow_plan(*n),
                _ => PowPlan::General,
            };
            pow_value(v(b), v(e), plan)
        }
        Node::Call(f, args) => match args.len() {
            2 => f.apply(&[v(&args[0]), v(&args[1])]),
            _ => f.apply(&[v(&args[0])]),
        },
    }
}
