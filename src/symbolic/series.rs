//! Taylor series of expressions (automatic differentiation in Taylor mode):
//! given the series of the variables to order k, the series of every node
//! to order k, one order at a time, by the classical recurrences (Moore;
//! Jorba and Zou). This is what the Taylor integrator sums over a step.
//!
//! A [`SeriesTape`] is built once from the expressions: every node free of
//! the variables is folded to a number (with the parameters' values), the
//! rest become operations on series, in topological order. Division is a
//! product with a [`Op::Reciprocal`]; `tan`, `tanh` and the inverse
//! functions are built from the elementary recurrences (an inverse function
//! f(a) by f' = g(a) a', its antiderivative). Coefficients are normalised:
//! slot s holds c₀…c_p with x(t₀ + τ) = Σ c_k τ^k.

use std::collections::HashMap;

use super::arena::ExprArena;
use super::eval::{PowPlan, pow_plan, pow_value};
use super::func::{self, Func};
use super::node::{ExprId, Node};
use super::symbol::SymbolId;

/// Why expressions have no series tape.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SeriesError {
    /// A symbol is neither a variable nor has a value.
    #[error("the symbol {0:?} has no value")]
    UnknownSymbol(SymbolId),
}

/// An operand at build time: a number, or a multiple of the series in a
/// slot (the factor is applied where the operand is used: folded into a
/// sum's weights or a product's factor, else by an [`Op::Scale`]).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Operand {
    /// A value the same at every t.
    Constant(f64),
    /// `factor` times the series in `slot`.
    Series { slot: u32, factor: f64 },
}

impl Operand {
    /// The series in `slot` itself.
    fn slot(slot: u32) -> Operand {
        Operand::Series { slot, factor: 1.0 }
    }
}

/// How the 0th coefficient of an antiderivative op is computed.
#[derive(Clone, Copy, Debug)]
pub enum Zeroth {
    /// f(a₀) of a one-argument function.
    Unary(Func, u32),
    /// atan2(y₀, x₀).
    Atan2(u32, u32),
}

/// One operation; operation i writes slot `n_vars + i`, and reads lower
/// slots (and the lower orders of its partner, for a sine or a cosine).
/// [`SeriesTape::compute`] gives each one's recurrence; the JIT emits the
/// same arithmetic in the same order.
#[allow(missing_docs)]
#[derive(Clone, Debug)]
pub enum Op {
    /// `offset + Σ wᵢ sᵢ` over the weighted terms `args[start..end]`.
    Sum { offset: f64, start: u32, end: u32 },
    /// c · a.
    Scale(f64, u32),
    /// a · b.
    Product(u32, u32),
    /// a².
    Square(u32),
    /// 1 / a.
    Reciprocal(u32),
    /// √a.
    Sqrt(u32),
    /// a^α for a real α (a₀ ≠ 0).
    Power(u32, f64),
    /// eᵃ.
    Exp(u32),
    /// ln a.
    Log(u32),
    /// sin a, with the slot of cos a (the next one).
    Sin { arg: u32, partner: u32 },
    /// cos a, with the slot of sin a (the one before).
    Cos { arg: u32, partner: u32 },
    /// sinh a, with the slot of cosh a (the next one).
    Sinh { arg: u32, partner: u32 },
    /// cosh a, with the slot of sinh a (the one before).
    Cosh { arg: u32, partner: u32 },
    /// f with f' = Σ gᵢ aᵢ' over one or two (aᵢ, gᵢ) pairs.
    Antiderivative { terms: [(u32, u32); 2], count: u8, zeroth: Zeroth },
    /// |a|, with the sign of a₀.
    Abs(u32),
    /// sign(a₀), constant.
    Sign(u32),
    /// The operand smaller (`min`) or larger at order 0.
    Select { a: u32, b: u32, smaller: bool },
}

/// The derivative of one variable as a combination of outputs (see
/// [`SeriesTape::advance`]).
#[derive(Clone, Debug, PartialEq)]
pub struct DerivativeRow {
    /// The variable's index.
    pub var: usize,
    /// Its derivative: Σ weight · output.
    pub terms: Vec<(f64, SeriesOutput)>,
}

/// What an output is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SeriesOutput {
    /// The same value at every t: its series is (c, 0, 0, …).
    Constant(f64),
    /// The series in this slot ([`SeriesTape::coefficients`]).
    Slot(usize),
}

/// The series of some expressions in some variables (see the module
/// documentation).
#[derive(Clone, Debug)]
pub struct SeriesTape {
    /// Number of variables: slots `0..n_vars`.
    n_vars: usize,
    /// The operations, in order.
    ops: Vec<Op>,
    /// The weighted terms of the sums.
    args: Vec<(f64, u32)>,
    /// The outputs, one per root.
    outputs: Vec<SeriesOutput>,
    /// Coefficients per slot (order + 1 of them).
    width: usize,
    /// Every slot's coefficients, slot after slot.
    coefficients: Vec<f64>,
}

impl SeriesTape {
    /// The tape of `roots` over the variables `vars`; every other symbol
    /// takes the value `constant` gives it.
    ///
    /// # Errors
    ///
    /// [`SeriesError::UnknownSymbol`] for a symbol that is neither.
    pub fn new(
        arena: &ExprArena,
        roots: &[ExprId],
        vars: &[SymbolId],
        constant: &dyn Fn(SymbolId) -> Option<f64>,
    ) -> Result<SeriesTape, SeriesError> {
        let mut builder = Builder {
            n_vars: vars.len(),
            ops: Vec::new(),
            args: Vec::new(),
            trig: HashMap::new(),
            hyperbolic: HashMap::new(),
        };
        let var_slot: HashMap<SymbolId, u32> = vars.iter().enumerate().map(|(i, &s)| (s, i as u32)).collect();
        let mut operands: HashMap<ExprId, Operand> = HashMap::new();
        for id in arena.topological_order(roots) {
            let of = |e: &ExprId| operands[e];
            let operand = match arena.node(id) {
                Node::Num(n) => Operand::Constant(n.to_f64()),
                Node::Sym(s) => match var_slot.get(s) {
                    Some(&slot) => Operand::slot(slot),
                    None => Operand::Constant(constant(*s).ok_or(SeriesError::UnknownSymbol(*s))?),
                },
                Node::Add(xs) => builder.sum(&xs.iter().map(of).collect::<Vec<_>>()),
                Node::Mul(xs) => builder.product(&xs.iter().map(of).collect::<Vec<_>>()),
                Node::Pow([b, e]) => {
                    let plan = match arena.node(*e) {
                        Node::Num(n) => pow_plan(*n),
                        _ => PowPlan::General,
                    };
                    builder.power(of(b), of(e), plan)
                }
                Node::Call(f, xs) => {
                    let args: Vec<Operand> = xs.iter().map(of).collect();
                    builder.call(*f, &args)
                }
            };
            operands.insert(id, operand);
        }
        let outputs = roots
            .iter()
            .map(|r| match operands[r] {
                Operand::Constant(c) => SeriesOutput::Constant(c),
                series => SeriesOutput::Slot(builder.plain(series) as usize),
            })
            .collect();
        Ok(SeriesTape {
            n_vars: vars.len(),
            ops: builder.ops,
            args: builder.args,
            outputs,
            width: 0,
            coefficients: Vec::new(),
        })
    }

    /// Makes room for coefficients 0 to `order` (and clears them).
    pub fn set_order(&mut self, order: usize) {
        self.width = order + 1;
        self.coefficients.clear();
        self.coefficients.resize((self.n_vars + self.ops.len()) * self.width, 0.0);
    }

    /// Output i of [`SeriesTape::new`]'s roots.
    pub fn output(&self, i: usize) -> SeriesOutput {
        self.outputs[i]
    }

    /// The coefficients of slot `slot` (orders 0 to p).
    pub fn coefficients(&self, slot: usize) -> &[f64] {
        &self.coefficients[slot * self.width..(slot + 1) * self.width]
    }

    /// The coefficients of variable `var`, for the caller to fill order by order.
    pub fn variable_mut(&mut self, var: usize) -> &mut [f64] {
        debug_assert!(var < self.n_vars);
        &mut self.coefficients[var * self.width..(var + 1) * self.width]
    }

    /// Every slot's coefficients, slot after slot ([`SeriesTape::width`]
    /// each): the variables' to fill, the operations' to read.
    pub fn all_coefficients_mut(&mut self) -> &mut [f64] {
        &mut self.coefficients
    }

    /// Coefficients per slot: the order + 1.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of variables (the first slots).
    pub fn n_vars(&self) -> usize {
        self.n_vars
    }

    /// The operations, in order (operation i writes slot `n_vars + i`).
    pub fn ops(&self) -> &[Op] {
        &self.ops
    }

    /// The weighted terms the sums index.
    pub fn terms(&self) -> &[(f64, u32)] {
        &self.args
    }

    /// Sets coefficient k + 1 of each variable `var` of `rows` to
    /// (Σ w · coefficient k of the output) / (k + 1): the variables of
    /// y' = f(y) with each fᵢ a fixed combination of outputs.
    pub fn advance(&mut self, k: usize, rows: &[DerivativeRow]) {
        let width = self.width;
        let next = (k + 1) as f64;
        for row in rows {
            let sum = row.terms.iter().fold(0.0, |acc, &(w, output)| {
                let value = match output {
                    SeriesOutput::Constant(c) => {
                        if k == 0 {
                            c
                        } else {
                            0.0
                        }
                    }
                    SeriesOutput::Slot(slot) => self.coefficients[slot * width + k],
                };
                acc + w * value
            });
            self.coefficients[row.var * width + k + 1] = sum / next;
        }
    }

    /// Computes coefficient `k` of every operation, from coefficients 0 to
    /// k of the variables and 0 to k − 1 of the operations.
    pub fn compute(&mut self, k: usize) {
        let width = self.width;
        for (i, op) in self.ops.iter().enumerate() {
            let slot = self.n_vars + i;
            let value = coefficient(op, k, Slots { all: &self.coefficients, width }, &self.args, slot);
            self.coefficients[slot * width + k] = value;
        }
    }
}

/// Every slot's coefficients, read while one coefficient is computed.
#[derive(Clone, Copy)]
struct Slots<'a> {
    /// The coefficients, slot after slot.
    all: &'a [f64],
    /// Coefficients per slot.
    width: usize,
}

impl<'a> Slots<'a> {
    /// The coefficients of slot `j`.
    #[inline]
    fn get(self, j: u32) -> &'a [f64] {
        let j = j as usize;
        &self.all[j * self.width..(j + 1) * self.width]
    }
}

/// Σ_{j=from}^{to} a_j b_{k−j}.
#[inline]
fn convolution(a: &[f64], b: &[f64], k: usize, from: usize, to: usize) -> f64 {
    reversed_dot(&a[from..=to], &b[k - to..=k - from])
}

/// Σᵢ xᵢ y_{n−1−i} over slices of one length n, in four interleaved
/// partial sums: a recurrence of high order is a chain of such sums, and
/// with one accumulator each add would wait for the one before.
#[inline]
fn reversed_dot(x: &[f64], y: &[f64]) -> f64 {
    let (xs, ys) = (x.chunks_exact(4), y.rchunks_exact(4));
    let tail = xs.remainder().iter().zip(ys.remainder().iter().rev()).fold(0.0, |acc, (a, b)| acc + a * b);
    let mut partial = [0.0; 4];
    for (a, b) in xs.zip(ys) {
        partial[0] += a[0] * b[3];
        partial[1] += a[1] * b[2];
        partial[2] += a[2] * b[1];
        partial[3] += a[3] * b[0];
    }
    tail + ((partial[0] + partial[1]) + (partial[2] + partial[3]))
}

/// (1/k) Σ_{j=1}^{k} j a_j b_{k−j}: the k-th coefficient of c with
/// c' = b a' (k ≥ 1).
#[inline]
fn integrated(a: &[f64], b: &[f64], k: usize) -> f64 {
    let sum =
        a[1..=k].iter().zip(b[..k].iter().rev()).enumerate().fold(0.0, |acc, (j, (x, y))| acc + (j + 1) as f64 * x * y);
    sum / k as f64
}

/// Coefficient k of `op`, which writes `slot`.
#[inline]
fn coefficient(op: &Op, k: usize, slots: Slots<'_>, args: &[(f64, u32)], slot: usize) -> f64 {
    let s = |j: u32| slots.get(j);
    let own = slots.get(slot as u32);
    match *op {
        Op::Sum { offset, start, end } => {
            let terms = args[start as usize..end as usize].iter().fold(0.0, |acc, &(w, j)| acc + w * s(j)[k]);
            if k == 0 { offset + terms } else { terms }
        }
        Op::Scale(c, a) => c * s(a)[k],
        Op::Product(a, b) => convolution(s(a), s(b), k, 0, k),
        Op::Square(a) => {
            let a = s(a);
            if k % 2 == 1 {
                2.0 * convolution(a, a, k, 0, (k - 1) / 2)
            } else if k == 0 {
                a[0] * a[0]
            } else {
                2.0 * convolution(a, a, k, 0, k / 2 - 1) + a[k / 2] * a[k / 2]
            }
        }
        Op::Reciprocal(a) => {
            let a = s(a);
            if k == 0 { 1.0 / a[0] } else { -convolution(a, own, k, 1, k) / a[0] }
        }
        Op::Sqrt(a) => {
            let a = s(a);
            if k == 0 {
                func::sqrt(a[0])
            } else {
                let cross = if k >= 2 { convolution(own, own, k, 1, k - 1) } else { 0.0 };
                (a[k] - cross) / (2.0 * own[0])
            }
        }
        Op::Power(a, alpha) => {
            let a = s(a);
            if k == 0 {
                func::mech_pow(a[0], alpha)
            } else {
                let mut sum = 0.0;
                for j in 0..k {
                    sum += (alpha * (k - j) as f64 - j as f64) * a[k - j] * own[j];
                }
                sum / (k as f64 * a[0])
            }
        }
        Op::Exp(a) => {
            let a = s(a);
            if k == 0 { Func::Exp.apply(&[a[0]]) } else { integrated(a, own, k) }
        }
        Op::Log(a) => {
            let a = s(a);
            if k == 0 {
                Func::Log.apply(&[a[0]])
            } else {
                let mut sum = 0.0;
                for j in 1..k {
                    sum += j as f64 * own[j] * a[k - j];
                }
                (a[k] - sum / k as f64) / a[0]
            }
        }
        Op::Sin { arg, partner } => {
            if k == 0 {
                Func::Sin.apply(&[s(arg)[0]])
            } else {
                integrated(s(arg), s(partner), k)
            }
        }
        Op::Cos { arg, partner } => {
            if k == 0 {
                Func::Cos.apply(&[s(arg)[0]])
            } else {
                -integrated(s(arg), s(partner), k)
            }
        }
        Op::Sinh { arg, partner } => {
            if k == 0 {
                Func::Sinh.apply(&[s(arg)[0]])
            } else {
                integrated(s(arg), s(partner), k)
            }
        }
        Op::Cosh { arg, partner } => {
            if k == 0 {
                Func::Cosh.apply(&[s(arg)[0]])
            } else {
                integrated(s(arg), s(partner), k)
            }
        }
        Op::Antiderivative { terms, count, zeroth } => {
            if k == 0 {
                match zeroth {
                    Zeroth::Unary(f, a) => f.apply(&[s(a)[0]]),
                    Zeroth::Atan2(y, x) => Func::Atan2.apply(&[s(y)[0], s(x)[0]]),
                }
            } else {
                terms[..count as usize].iter().fold(0.0, |acc, &(a, g)| acc + integrated(s(a), s(g), k))
            }
        }
        Op::Abs(a) => {
            let a = s(a);
            if a[0] < 0.0 { -a[k] } else { a[k] }
        }
        Op::Sign(a) => {
            if k == 0 {
                func::sign(s(a)[0])
            } else {
                0.0
            }
        }
        Op::Select { a, b, smaller } => {
            let (a, b) = (s(a), s(b));
            let take_a = if smaller { a[0] <= b[0] } else { a[0] >= b[0] };
            if take_a { a[k] } else { b[k] }
        }
    }
}

/// Builds the operations of a tape.
struct Builder {
    /// Number of variables (the first slots).
    n_vars: usize,
    /// The operations so far.
    ops: Vec<Op>,
    /// The weighted terms of the sums so far.
    args: Vec<(f64, u32)>,
    /// The (sin, cos) slots of each argument slot.
    trig: HashMap<u32, (u32, u32)>,
    /// The (sinh, cosh) slots of each argument slot.
    hyperbolic: HashMap<u32, (u32, u32)>,
}

impl Builder {
    /// Appends `op`; its slot.
    fn push(&mut self, op: Op) -> u32 {
        self.ops.push(op);
        (self.n_vars + self.ops.len() - 1) as u32
    }

    /// A sum op over weighted terms.
    fn push_sum(&mut self, offset: f64, terms: &[(f64, u32)]) -> u32 {
        let start = self.args.len() as u32;
        self.args.extend(terms);
        let end = self.args.len() as u32;
        self.push(Op::Sum { offset, start, end })
    }

    /// The slot holding exactly `operand`'s series (a scale or a constant
    /// series is made when needed).
    fn plain(&mut self, operand: Operand) -> u32 {
        match operand {
            Operand::Series { slot, factor: 1.0 } => slot,
            Operand::Series { slot, factor } => self.push(Op::Scale(factor, slot)),
            Operand::Constant(c) => self.push_sum(c, &[]),
        }
    }

    /// Σ operands.
    fn sum(&mut self, operands: &[Operand]) -> Operand {
        let mut offset = 0.0;
        let mut terms = Vec::new();
        for &operand in operands {
            match operand {
                Operand::Constant(c) => offset += c,
                Operand::Series { slot, factor } => terms.push((factor, slot)),
            }
        }
        match terms.as_slice() {
            [] => Operand::Constant(offset),
            &[(factor, slot)] if offset == 0.0 => Operand::Series { slot, factor },
            _ => Operand::slot(self.push_sum(offset, &terms)),
        }
    }

    /// Π operands.
    fn product(&mut self, operands: &[Operand]) -> Operand {
        let mut factor = 1.0;
        let mut chain: Option<u32> = None;
        for &operand in operands {
            match operand {
                Operand::Constant(c) => factor *= c,
                Operand::Series { slot, factor: f } => {
                    factor *= f;
                    chain = Some(match chain {
                        None => slot,
                        Some(c) if c == slot => self.push(Op::Square(slot)),
                        Some(c) => self.push(Op::Product(c, slot)),
                    });
                }
            }
        }
        match chain {
            None => Operand::Constant(factor),
            Some(slot) => Operand::Series { slot, factor },
        }
    }

    /// base ^ exponent, computed as [`pow_value`] plans it.
    fn power(&mut self, base: Operand, exponent: Operand, plan: PowPlan) -> Operand {
        match (base, exponent) {
            (Operand::Constant(b), Operand::Constant(e)) => Operand::Constant(pow_value(b, e, plan)),
            (Operand::Constant(b), Operand::Series { slot, factor }) => {
                // bᵉ = e^(e ln b).
                let scaled = Operand::Series { slot, factor: factor * Func::Log.apply(&[b]) };
                let exponent = self.plain(scaled);
                Operand::slot(self.push(Op::Exp(exponent)))
            }
            (Operand::Series { .. }, Operand::Series { .. }) => {
                let (b, e) = (self.plain(base), self.plain(exponent));
                let log = self.push(Op::Log(b));
                let product = self.push(Op::Product(e, log));
                Operand::slot(self.push(Op::Exp(product)))
            }
            (Operand::Series { slot, factor }, Operand::Constant(e)) => match plan {
                PowPlan::Integer(k) => {
                    let power = self.integer_power(slot, k);
                    Operand::Series { slot: power, factor: pow_value(factor, e, plan) }
                }
                PowPlan::HalfInteger(k) => {
                    let b = self.plain(base);
                    let root = self.push(Op::Sqrt(b));
                    Operand::slot(self.integer_power(root, k))
                }
                PowPlan::General => {
                    let b = self.plain(base);
                    Operand::slot(self.push(Op::Power(b, e)))
                }
            },
        }
    }

    /// The slot of a^k for an integer k ≠ 0, by squaring.
    fn integer_power(&mut self, a: u32, k: i64) -> u32 {
        let mut result: Option<u32> = None;
        let mut square = a;
        let mut rest = k.unsigned_abs();
        while rest > 0 {
            if rest & 1 == 1 {
                result = Some(match result {
                    None => square,
                    Some(r) => self.push(Op::Product(r, square)),
                });
            }
            rest >>= 1;
            if rest > 0 {
                square = self.push(Op::Square(square));
            }
        }
        let positive = result.unwrap_or(a);
        if k < 0 { self.push(Op::Reciprocal(positive)) } else { positive }
    }

    /// The (sin, cos) slots of `a`.
    fn sin_cos(&mut self, a: u32) -> (u32, u32) {
        if let Some(&pair) = self.trig.get(&a) {
            return pair;
        }
        let sin = (self.n_vars + self.ops.len()) as u32;
        self.ops.push(Op::Sin { arg: a, partner: sin + 1 });
        self.ops.push(Op::Cos { arg: a, partner: sin });
        self.trig.insert(a, (sin, sin + 1));
        (sin, sin + 1)
    }

    /// The (sinh, cosh) slots of `a`.
    fn sinh_cosh(&mut self, a: u32) -> (u32, u32) {
        if let Some(&pair) = self.hyperbolic.get(&a) {
            return pair;
        }
        let sinh = (self.n_vars + self.ops.len()) as u32;
        self.ops.push(Op::Sinh { arg: a, partner: sinh + 1 });
        self.ops.push(Op::Cosh { arg: a, partner: sinh });
        self.hyperbolic.insert(a, (sinh, sinh + 1));
        (sinh, sinh + 1)
    }

    /// The slot of 1 + sign·a²: under a reciprocal the derivative factor of
    /// atan (sign 1), under a square root that of asin and acos (sign −1).
    fn one_plus_square(&mut self, a: u32, sign: f64) -> u32 {
        let square = self.push(Op::Square(a));
        self.push_sum(1.0, &[(sign, square)])
    }

    /// f(args) of a function.
    fn call(&mut self, f: Func, args: &[Operand]) -> Operand {
        let values: Option<Vec<f64>> =
            args.iter().map(|a| if let Operand::Constant(c) = a { Some(*c) } else { None }).collect();
        if let Some(values) = values {
            return Operand::Constant(f.apply(&values));
        }
        let a = self.plain(args[0]);
        let slot = match f {
            Func::Sin => self.sin_cos(a).0,
            Func::Cos => self.sin_cos(a).1,
            Func::Tan => {
                let (sin, cos) = self.sin_cos(a);
                let secant = self.push(Op::Reciprocal(cos));
                self.push(Op::Product(sin, secant))
            }
            Func::Sinh => self.sinh_cosh(a).0,
            Func::Cosh => self.sinh_cosh(a).1,
            Func::Tanh => {
                let (sinh, cosh) = self.sinh_cosh(a);
                let reciprocal = self.push(Op::Reciprocal(cosh));
                self.push(Op::Product(sinh, reciprocal))
            }
            Func::Exp => self.push(Op::Exp(a)),
            Func::Log => self.push(Op::Log(a)),
            Func::Atan => {
                let denominator = self.one_plus_square(a, 1.0);
                let g = self.push(Op::Reciprocal(denominator));
                self.push(Op::Antiderivative { terms: [(a, g); 2], count: 1, zeroth: Zeroth::Unary(f, a) })
            }
            Func::Asin | Func::Acos => {
                let inside = self.one_plus_square(a, -1.0);
                let root = self.push(Op::Sqrt(inside));
                let reciprocal = self.push(Op::Reciprocal(root));
                let g = if f == Func::Acos { self.push(Op::Scale(-1.0, reciprocal)) } else { reciprocal };
                self.push(Op::Antiderivative { terms: [(a, g); 2], count: 1, zeroth: Zeroth::Unary(f, a) })
            }
            Func::Atan2 => {
                // θ' = (x y' − y x') / (x² + y²).
                let (y, x) = (a, self.plain(args[1]));
                let (xx, yy) = (self.push(Op::Square(x)), self.push(Op::Square(y)));
                let radius = self.push_sum(0.0, &[(1.0, xx), (1.0, yy)]);
                let inverse = self.push(Op::Reciprocal(radius));
                let g_y = self.push(Op::Product(x, inverse));
                let y_over = self.push(Op::Product(y, inverse));
                let g_x = self.push(Op::Scale(-1.0, y_over));
                self.push(Op::Antiderivative { terms: [(y, g_y), (x, g_x)], count: 2, zeroth: Zeroth::Atan2(y, x) })
            }
            Func::Abs => self.push(Op::Abs(a)),
            Func::Sign => self.push(Op::Sign(a)),
            Func::Min | Func::Max => {
                let b = self.plain(args[1]);
                self.push(Op::Select { a, b, smaller: f == Func::Min })
            }
        };
        Operand::slot(slot)
    }
}
