//! Evaluation in double-double arithmetic: each value is an unevaluated sum
//! hi + lo of two `f64`s (about 32 significant digits), formed with the
//! error-free transformations of Dekker and Knuth (two-sum, two-product by
//! splitting).
//!
//! It is for expressions whose terms cancel: a sum of terms of size T that
//! comes to R loses T/R of the `f64` precision, and in double-double only
//! (T/R)·10⁻³² of it. Sums, products, integer and half-integer powers,
//! square roots and `abs` are double-double; every other function is
//! evaluated in `f64` at the leading part of its argument (its rounding is
//! then that of `f64`), as are general powers.
//!
//! A [`DoubleTape`] is built once from the roots: the nodes in topological
//! order, each reading the values of earlier ones.

use super::arena::ExprArena;
use super::eval::{MAX_EXPANDED_POWER, PowPlan, pow_plan};
use super::func::{self, Func};
use super::node::{ExprId, Node};
use super::rational::Number;
use super::symbol::SymbolId;

/// A double-double number hi + lo, |lo| ≤ ulp(hi)/2.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Double {
    /// The leading part (the value rounded to `f64`).
    pub hi: f64,
    /// The trailing part.
    pub lo: f64,
}

impl Double {
    /// An `f64`, exactly.
    pub fn from_f64(x: f64) -> Double {
        Double { hi: x, lo: 0.0 }
    }

    /// The exact sum a + b of two `f64`s (Knuth's two-sum).
    fn two_sum(a: f64, b: f64) -> Double {
        let s = a + b;
        let bb = s - a;
        Double { hi: s, lo: (a - (s - bb)) + (b - bb) }
    }

    /// The exact sum when |a| ≥ |b| (Dekker's fast two-sum).
    fn fast_two_sum(a: f64, b: f64) -> Double {
        let s = a + b;
        Double { hi: s, lo: b - (s - a) }
    }

    /// The exact product a·b of two `f64`s (Dekker's two-product by splitting).
    fn two_prod(a: f64, b: f64) -> Double {
        let p = a * b;
        let (ah, al) = split(a);
        let (bh, bl) = split(b);
        Double { hi: p, lo: ((ah * bh - p) + ah * bl + al * bh) + al * bl }
    }

    /// The square root (one Newton correction of the `f64` root).
    pub fn sqrt(self) -> Double {
        let q = func::sqrt(self.hi);
        if !(q.is_finite() && q > 0.0) {
            return Double::from_f64(q);
        }
        let r = self - Double::two_prod(q, q);
        Double::fast_two_sum(q, r.hi / (2.0 * q))
    }

    /// x^k by the chain of multiplications of `eval`, then the reciprocal
    /// when k < 0.
    fn powi(self, k: i64) -> Double {
        let mut r = self;
        for _ in 1..k.unsigned_abs() {
            r = r * self;
        }
        if k < 0 { Double::from_f64(1.0) / r } else { r }
    }
}

impl std::ops::Add for Double {
    type Output = Double;

    /// The sum.
    fn add(self, y: Double) -> Double {
        let s = Double::two_sum(self.hi, y.hi);
        let t = Double::two_sum(self.lo, y.lo);
        let s = Double::fast_two_sum(s.hi, s.lo + t.hi);
        Double::fast_two_sum(s.hi, s.lo + t.lo)
    }
}

impl std::ops::Neg for Double {
    type Output = Double;

    /// The negation.
    fn neg(self) -> Double {
        Double { hi: -self.hi, lo: -self.lo }
    }
}

impl std::ops::Sub for Double {
    type Output = Double;

    /// The difference.
    fn sub(self, y: Double) -> Double {
        self + -y
    }
}

impl std::ops::Mul for Double {
    type Output = Double;

    /// The product.
    fn mul(self, y: Double) -> Double {
        let p = Double::two_prod(self.hi, y.hi);
        Double::fast_two_sum(p.hi, p.lo + (self.hi * y.lo + self.lo * y.hi))
    }
}

impl std::ops::Div for Double {
    type Output = Double;

    /// The quotient (two steps of long division: the second digit's
    /// quotient, from the exact remainder of the first, is good to about
    /// 2⁻¹⁰⁰ of the whole).
    fn div(self, y: Double) -> Double {
        let q1 = self.hi / y.hi;
        if !q1.is_finite() || q1 == 0.0 {
            return Double::from_f64(q1);
        }
        let r = self - y * Double::from_f64(q1);
        Double::fast_two_sum(q1, r.hi / y.hi)
    }
}

/// The halves of Dekker's split: a = hi + lo, each with 26 significant bits.
fn split(a: f64) -> (f64, f64) {
    let c = 134_217_729.0 * a;
    let hi = c - (c - a);
    (hi, a - hi)
}

/// A number of the DAG, as exactly as double-double holds it.
fn number(n: Number) -> Double {
    match n {
        Number::Rational(p, q) if p.unsigned_abs() < 1 << 53 && q < 1 << 53 => {
            Double::from_f64(p as f64) / Double::from_f64(q as f64)
        }
        n => Double::from_f64(n.to_f64()),
    }
}

/// One step of a [`DoubleTape`]: the value of a node from earlier slots.
#[derive(Clone, Debug)]
enum Step {
    Constant(Double),
    Input(usize),
    Missing,
    Add(Box<[usize]>),
    Mul(Box<[usize]>),
    Power(usize, i64),
    HalfPower(usize, i64),
    GeneralPower(usize, usize),
    Abs(usize),
    Call(Func, Box<[usize]>),
}

/// Expressions compiled to double-double steps over numbered inputs.
#[derive(Clone, Debug)]
pub struct DoubleTape {
    steps: Vec<Step>,
    roots: Vec<usize>,
}

impl DoubleTape {
    /// The tape of `roots`, the symbol `inputs[i]` reading input i (any
    /// other symbol is NaN).
    pub fn new(arena: &ExprArena, roots: &[ExprId], inputs: &[SymbolId]) -> DoubleTape {
        let order = arena.topological_order(roots);
        let mut slot = std::collections::HashMap::with_capacity(order.len());
        let mut steps = Vec::with_capacity(order.len());
        for &id in &order {
            let of = |ids: &[ExprId]| -> Box<[usize]> { ids.iter().map(|c| slot[c]).collect() };
            let step = match arena.node(id) {
                Node::Num(n) => Step::Constant(number(*n)),
                Node::Sym(s) => inputs.iter().position(|i| i == s).map_or(Step::Missing, Step::Input),
                Node::Add(xs) => Step::Add(of(xs)),
                Node::Mul(xs) => Step::Mul(of(xs)),
                Node::Pow([b, e]) => {
                    let plan = match arena.node(*e) {
                        Node::Num(n) => pow_plan(*n),
                        _ => PowPlan::General,
                    };
                    match plan {
                        PowPlan::Integer(k) if k.unsigned_abs() <= MAX_EXPANDED_POWER => Step::Power(slot[b], k),
                        PowPlan::HalfInteger(k) => Step::HalfPower(slot[b], k),
                        _ => Step::GeneralPower(slot[b], slot[e]),
                    }
                }
                Node::Call(Func::Abs, args) => Step::Abs(slot[&args[0]]),
                Node::Call(f, args) => Step::Call(*f, of(args)),
            };
            slot.insert(id, steps.len());
            steps.push(step);
        }
        DoubleTape { steps, roots: roots.iter().map(|r| slot[r]).collect() }
    }

    /// The roots at `inputs`, rounded to `f64` into `out`; `values` is
    /// scratch space, reused between calls.
    pub fn eval(&self, inputs: &[f64], values: &mut Vec<Double>, out: &mut [f64]) {
        values.clear();
        for step in &self.steps {
            let v = |i: usize| values[i];
            let value = match step {
                Step::Constant(c) => *c,
                Step::Input(i) => Double::from_f64(inputs[*i]),
                Step::Missing => Double::from_f64(f64::NAN),
                Step::Add(xs) => xs[1..].iter().fold(v(xs[0]), |acc, &x| acc + v(x)),
                Step::Mul(xs) => xs[1..].iter().fold(v(xs[0]), |acc, &x| acc * v(x)),
                Step::Power(b, k) => v(*b).powi(*k),
                Step::HalfPower(b, k) => v(*b).sqrt().powi(*k),
                Step::GeneralPower(b, e) => Double::from_f64(func::mech_pow(v(*b).hi, v(*e).hi)),
                Step::Abs(x) => {
                    let x = v(*x);
                    if x.hi < 0.0 { -x } else { x }
                }
                Step::Call(f, args) => {
                    let mut hi = [0.0; 2];
                    for (h, &a) in hi.iter_mut().zip(args.iter()) {
                        *h = v(a).hi;
                    }
                    Double::from_f64(f.apply(&hi[..args.len().min(2)]))
                }
            };
            values.push(value);
        }
        for (o, &r) in out.iter_mut().zip(&self.roots) {
            *o = values[r].hi + values[r].lo;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cancelling_terms_keep_their_digits() {
        // (1 + x)² − 1 − 2x = x² at x = 10⁻¹⁰: in f64 every digit is lost.
        let mut arena = ExprArena::new();
        let xs = arena.symbol("x");
        let x = arena.sym(xs);
        let one = arena.one();
        let sum = arena.add2(one, x);
        let square = arena.powi(sum, 2);
        let two = arena.int(2);
        let twice = arena.mul2(two, x);
        let minus = arena.neg(twice);
        let minus_one = arena.neg(one);
        let e = arena.add(&[square, minus_one, minus]);
        let tape = DoubleTape::new(&arena, &[e], &[xs]);
        let mut values = Vec::new();
        let mut out = [0.0];
        tape.eval(&[1e-10], &mut values, &mut out);
        assert!((out[0] - 1e-20).abs() < 1e-30, "{}", out[0]);
    }

    #[test]
    fn quotients_and_roots_are_exact_to_double_double() {
        let two = Double::from_f64(2.0);
        let root = two.sqrt();
        let back = root * root - two;
        assert!(back.hi.abs() < 1e-30, "{back:?}");
        let third = Double::from_f64(1.0) / Double::from_f64(3.0);
        let one = third * Double::from_f64(3.0) - Double::from_f64(1.0);
        assert!(one.hi.abs() < 1e-30, "{one:?}");
    }
}
