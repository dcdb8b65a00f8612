//! Expression DAG → tape: one kernel's arithmetic as a flat list of scalar
//! operations in SSA form, each computed once.
//!
//! The tape is what `symbolic::eval` computes, operation for operation:
//! `Add`/`Mul` nodes fold left to right in operand order, numeric exponents
//! follow [`pow_plan`], calls go to the functions of `symbolic::func`. On
//! the way it makes three kinds of rewrite, each exact in IEEE arithmetic
//! (NaN payloads and NaN signs aside, which the JIT does not promise):
//!
//! - **Value numbering.** Equal operations on equal operands are one value,
//!   so the left folds of `a*b*c` and `a*b*d` share `a*b`. Operands of `+`
//!   and `*` are put in a canonical order first: IEEE addition and
//!   multiplication are commutative.
//! - **Signs.** A product whose first factor is −1 is the negation of the
//!   product of the others (`(−1·x)·y = −(x·y)`, rounding being symmetric),
//!   and adding a negation is a subtraction (`a + (−p)` is `a − p` by
//!   definition), so `a − 2·b·c` costs one multiplication less than as
//!   written and no `fmul` by −1 is left.
//! - **Sine and cosine.** `sin x` and `cos x` are the two halves of one
//!   [`HostFunction::SinCos`] call, as in the evaluator (`symbolic::func`).
//!
//! Nothing here knows about registers or Cranelift: `schedule` orders the
//! tape and decides where each value lives, `emit` writes the IR.

use std::collections::hash_map::Entry;

use super::FastMap;
use super::abi::{InputLayout, InputSlot};
use super::error::JitError;
use super::module::HostFunction;
use crate::symbolic::arena::ExprArena;
use crate::symbolic::eval::{PowPlan, pow_plan};
use crate::symbolic::func::Func;
use crate::symbolic::node::{ExprId, Node};

/// A value of the tape: the index of the operation that computes it.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(super) struct Val(u32);

impl std::fmt::Debug for Val {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "v{}", self.0)
    }
}

impl Val {
    /// The value computed by `ops[index]`.
    pub(super) fn new(index: usize) -> Val {
        Val(u32::try_from(index).expect("a tape has fewer than 2^32 operations"))
    }

    /// The index into [`Tape::ops`].
    pub(super) fn index(self) -> usize {
        self.0 as usize
    }
}

/// One scalar operation. Operands always precede the operation.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub(super) enum Op {
    /// A symbol's value, read from its buffer slot.
    Input(InputSlot),
    /// A constant, by its bits.
    Const(u64),
    /// `a + b`.
    Add(Val, Val),
    /// `a − b`.
    Sub(Val, Val),
    /// `a · b`.
    Mul(Val, Val),
    /// `a / b`.
    Div(Val, Val),
    /// `−a` (flips the sign bit).
    Neg(Val),
    /// `√a`, correctly rounded.
    Sqrt(Val),
    /// `|a|`.
    Abs(Val),
    /// `sign(a)`, as `symbolic::func::sign` defines it.
    Sign(Val),
    /// `min(a, b)`, as `symbolic::func::min` defines it (Cranelift's `fmin`).
    Min(Val, Val),
    /// `max(a, b)`, as `symbolic::func::max` defines it (Cranelift's `fmax`).
    Max(Val, Val),
    /// A host function of one argument.
    Call1(HostFunction, Val),
    /// A host function of two arguments.
    Call2(HostFunction, Val, Val),
    /// [`HostFunction::SinCos`] of `a`: not a number itself, but the pair
    /// that [`Op::Sin`] and [`Op::Cos`] read.
    SinCos(Val),
    /// The sine half of a [`Op::SinCos`].
    Sin(Val),
    /// The cosine half of a [`Op::SinCos`].
    Cos(Val),
}

impl Op {
    /// The operands, in order.
    pub(super) fn operands(&self) -> impl Iterator<Item = Val> {
        let (first, second) = match *self {
            Op::Input(_) | Op::Const(_) => (None, None),
            Op::Neg(a)
            | Op::Sqrt(a)
            | Op::Abs(a)
            | Op::Sign(a)
            | Op::Call1(_, a)
            | Op::SinCos(a)
            | Op::Sin(a)
            | Op::Cos(a) => (Some(a), None),
            Op::Add(a, b)
            | Op::Sub(a, b)
            | Op::Mul(a, b)
            | Op::Div(a, b)
            | Op::Min(a, b)
            | Op::Max(a, b)
            | Op::Call2(_, a, b) => (Some(a), Some(b)),
        };
        first.into_iter().chain(second)
    }

    /// Whether the operation calls a host function.
    pub(super) fn is_call(&self) -> bool {
        matches!(self, Op::Call1(..) | Op::Call2(..) | Op::SinCos(_))
    }
}

/// One kernel as a tape.
pub(super) struct Tape {
    /// The operations; [`Val`] `i` is computed by `ops[i]`.
    pub(super) ops: Vec<Op>,
    /// The value of each output slot.
    pub(super) outputs: Vec<Val>,
}

impl Tape {
    /// The tape of `outputs`, whose reachable nodes are `order` (children
    /// first) and whose symbols all have a slot in `layout`.
    pub(super) fn new(
        arena: &ExprArena,
        layout: &InputLayout,
        order: &[ExprId],
        outputs: &[ExprId],
    ) -> Result<Tape, JitError> {
        let mut builder = Builder { ops: Vec::with_capacity(2 * order.len()), memo: FastMap::default() };
        let mut values: FastMap<ExprId, Val> = FastMap::default();
        values.reserve(order.len());
        for &id in order {
            let value = builder.node(arena, layout, id, &values)?;
            values.insert(id, value);
        }
        let outputs = outputs
            .iter()
            .map(|id| {
                values.get(id).copied().ok_or_else(|| JitError::Internal(format!("output {id:?} was not lowered")))
            })
            .collect::<Result<_, _>>()?;
        Ok(Tape { ops: builder.ops, outputs })
    }

    /// The operation computing `v`.
    pub(super) fn op(&self, v: Val) -> Op {
        self.ops[v.index()]
    }
}

/// The tape under construction, with its value-numbering memo.
struct Builder {
    ops: Vec<Op>,
    memo: FastMap<Op, Val>,
}

impl Builder {
    /// The value of `op`, appended unless an equal operation exists.
    fn push(&mut self, op: Op) -> Val {
        let op = match op {
            // Commutative: one order for the memo.
            Op::Add(a, b) if b < a => Op::Add(b, a),
            Op::Mul(a, b) if b < a => Op::Mul(b, a),
            // −(−a) is a.
            Op::Neg(a) => {
                if let Op::Neg(inner) = self.ops[a.index()] {
                    return inner;
                }
                op
            }
            _ => op,
        };
        match self.memo.entry(op) {
            Entry::Occupied(entry) => *entry.get(),
            Entry::Vacant(entry) => {
                let value = Val::new(self.ops.len());
                self.ops.push(op);
                *entry.insert(value)
            }
        }
    }

    /// `a + b`, or `a − p` when `b` is the negation `−p`.
    fn add(&mut self, a: Val, b: Val) -> Val {
        match self.ops[b.index()] {
            Op::Neg(p) => self.push(Op::Sub(a, p)),
            _ => self.push(Op::Add(a, b)),
        }
    }

    fn constant(&mut self, x: f64) -> Val {
        self.push(Op::Const(x.to_bits()))
    }

    /// Lowers one node whose children are already lowered.
    fn node(
        &mut self,
        arena: &ExprArena,
        layout: &InputLayout,
        id: ExprId,
        values: &FastMap<ExprId, Val>,
    ) -> Result<Val, JitError> {
        let value = |child: &ExprId| {
            values
                .get(child)
                .copied()
                .ok_or_else(|| JitError::Internal(format!("node {child:?} used before it was lowered")))
        };
        let node = arena.node(id);
        let empty = || JitError::Internal(format!("node {id:?} has no operands"));
        Ok(match node {
            Node::Num(number) => self.constant(number.to_f64()),
            Node::Sym(symbol) => self.push(Op::Input(layout.slot(*symbol)?)),
            Node::Add(terms) => {
                let (first, rest) = terms.split_first().ok_or_else(empty)?;
                let mut acc = value(first)?;
                let mut rest = rest.iter();
                // −p + b is b − p (addition commutes).
                if let (Op::Neg(p), Some(second)) = (self.ops[acc.index()], rest.clone().next()) {
                    let b = value(second)?;
                    if !matches!(self.ops[b.index()], Op::Neg(_)) {
                        acc = self.push(Op::Sub(b, p));
                        rest.next();
                    }
                }
                for term in rest {
                    let term = value(term)?;
                    acc = self.add(acc, term);
                }
                acc
            }
            Node::Mul(factors) => {
                let (first, rest) = factors.split_first().ok_or_else(empty)?;
                let negated = matches!(arena.node(*first), Node::Num(n) if n.to_f64() == -1.0) && !rest.is_empty();
                let operands = if negated { rest } else { &factors[..] };
                let mut acc = value(&operands[0])?;
                for factor in &operands[1..] {
                    let factor = value(factor)?;
                    acc = self.push(Op::Mul(acc, factor));
                }
                if negated { self.push(Op::Neg(acc)) } else { acc }
            }
            Node::Pow([base, exponent]) => {
                let plan = match arena.node(*exponent) {
                    Node::Num(number) => pow_plan(*number),
                    _ => PowPlan::General,
                };
                let base = value(base)?;
                match plan {
                    PowPlan::Integer(k) => self.power_chain(base, k),
                    PowPlan::HalfInteger(k) => {
                        let root = self.push(Op::Sqrt(base));
                        self.power_chain(root, k)
                    }
                    PowPlan::General => {
                        let exponent = value(exponent)?;
                        self.push(Op::Call2(HostFunction::Pow, base, exponent))
                    }
                }
            }
            Node::Call(function, args) => {
                let host = HostFunction::Table(*function);
                if args.len() != host.arity() {
                    return Err(JitError::Internal(format!(
                        "node {id:?} calls `{}` with {} arguments",
                        function.name(),
                        args.len()
                    )));
                }
                let x = value(&args[0])?;
                match function {
                    Func::Abs => self.push(Op::Abs(x)),
                    Func::Sign => self.push(Op::Sign(x)),
                    Func::Min | Func::Max => {
                        let y = value(&args[1])?;
                        self.push(if *function == Func::Min { Op::Min(x, y) } else { Op::Max(x, y) })
                    }
                    Func::Sin => {
                        let pair = self.push(Op::SinCos(x));
                        self.push(Op::Sin(pair))
                    }
                    Func::Cos => {
                        let pair = self.push(Op::SinCos(x));
                        self.push(Op::Cos(pair))
                    }
                    _ if args.len() == 2 => {
                        let y = value(&args[1])?;
                        self.push(Op::Call2(host, x, y))
                    }
                    _ => self.push(Op::Call1(host, x)),
                }
            }
        })
    }

    /// `x^k` as `eval::powi_chain` computes it: `|k| − 1` multiplications,
    /// then a reciprocal when `k < 0`.
    fn power_chain(&mut self, x: Val, k: i64) -> Val {
        let mut result = x;
        for _ in 1..k.unsigned_abs() {
            result = self.push(Op::Mul(result, x));
        }
        if k < 0 {
            let one = self.constant(1.0);
            result = self.push(Op::Div(one, result));
        }
        result
    }
}
