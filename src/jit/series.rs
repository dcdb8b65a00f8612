//! A compiled Taylor expansion: one function that computes orders 1 to
//! p − 1 of every operation of a [`SeriesTape`] and, after each order k,
//! coefficient k + 1 of its variables from [`DerivativeRow`]s, exactly as
//! [`SeriesTape::compute`] and [`SeriesTape::advance`] do (the same
//! operations in the same order, so the results are the same bits).
//!
//! Every order is unrolled and every sum written out, so the function is
//! straight-line code with the orders, weights and constants as
//! immediates; every coefficient is stored to the buffer and loaded where
//! it is used. The kernel's `out` buffer is the tape's
//! coefficient buffer (read and written); it takes no vars or parameters.
//! Order 0 (which calls libm) and the first `advance` are the caller's.

use cranelift_codegen::ir::condcodes::FloatCC;
use cranelift_codegen::ir::{Function, InstBuilder, MemFlagsData, Value, types};
use cranelift_codegen::isa::TargetIsa;
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};

use super::abi::{OUT_ARG, slot_offset};
use super::error::JitError;
use super::kernel::{Kernel, kernel_of};
use super::module::Jit;
use crate::symbolic::series::{DerivativeRow, Op, SeriesOutput, SeriesTape};

/// Loads and stores of the coefficient buffer: aligned and in bounds.
const FLAGS: MemFlagsData = MemFlagsData::trusted();

/// The most multiply-adds a compiled expansion may take; a larger tape is
/// left to the interpreter (compile time grows with the code).
pub const MAX_SERIES_WORK: usize = 40_000;

/// The multiply-adds of orders 1 to p − 1 of `tape`: the size of the code
/// [`compile_series`] emits.
pub fn series_work(tape: &SeriesTape, order: usize) -> usize {
    let per_order: usize = tape
        .ops()
        .iter()
        .map(|op| match op {
            Op::Sum { start, end, .. } => (end - start) as usize,
            Op::Scale(..) | Op::Abs(_) | Op::Sign(_) | Op::Select { .. } => 1,
            _ => order,
        })
        .sum();
    per_order * order
}

/// Compiles orders 1 to `order` − 1 of `tape` with `rows` (see the module
/// documentation). Call it with `&[]`, `&[]` and the tape's coefficient
/// buffer, after order 0 and its `advance`.
///
/// # Errors
///
/// [`JitError`] when code generation fails.
pub fn compile_series(tape: &SeriesTape, rows: &[DerivativeRow], order: usize) -> Result<Kernel, JitError> {
    let width = order + 1;
    let n_slots = tape.n_vars() + tape.ops().len();
    let mut jit = Jit::new()?;
    jit.define_function("taylor_series", 0, |func, builder_ctx, isa| emit(func, builder_ctx, isa, tape, rows, order))?;
    Ok(kernel_of(jit.finalize()?, "taylor_series", 0, 0, n_slots * width))
}

/// Emits the function body.
fn emit(
    func: &mut Function,
    builder_ctx: &mut FunctionBuilderContext,
    isa: &dyn TargetIsa,
    tape: &SeriesTape,
    rows: &[DerivativeRow],
    order: usize,
) -> Result<(), JitError> {
    let mut builder = FunctionBuilder::new(func, builder_ctx);
    let block = builder.create_block();
    builder.append_block_params_for_function_params(block);
    builder.switch_to_block(block);
    builder.seal_block(block);
    let buffer = builder.block_params(block)[OUT_ARG];
    let mut e = Emitter { builder, buffer, width: order + 1 };
    let n_vars = tape.n_vars() as u32;
    for k in 1..order {
        for (i, op) in tape.ops().iter().enumerate() {
            let slot = n_vars + i as u32;
            let value = e.op(op, k, slot, tape.terms())?;
            e.set(slot, k, value)?;
        }
        e.advance(k, rows)?;
    }
    e.builder.ins().return_(&[]);
    e.builder.finalize(isa.frontend_config());
    Ok(())
}

/// The function being built, with the coefficients it has in SSA values.
struct Emitter<'a> {
    /// The builder.
    builder: FunctionBuilder<'a>,
    /// The coefficient buffer.
    buffer: Value,
    /// Coefficients per slot.
    width: usize,
}

impl Emitter<'_> {
    /// The buffer offset of coefficient `k` of `slot`.
    fn offset(&self, slot: u32, k: usize) -> Result<i32, JitError> {
        slot_offset(slot as usize * self.width + k)
    }

    /// Coefficient `k` of `slot`, loaded where it is used: values live
    /// only inside one coefficient's arithmetic, which keeps the register
    /// allocator's problem small however long the function is.
    fn get(&mut self, slot: u32, k: usize) -> Result<Value, JitError> {
        let offset = self.offset(slot, k)?;
        Ok(self.builder.ins().load(types::F64, FLAGS, self.buffer, offset))
    }

    /// Sets coefficient `k` of `slot` to `value`.
    fn set(&mut self, slot: u32, k: usize, value: Value) -> Result<(), JitError> {
        let offset = self.offset(slot, k)?;
        self.builder.ins().store(FLAGS, value, self.buffer, offset);
        Ok(())
    }

    /// A constant.
    fn constant(&mut self, c: f64) -> Value {
        self.builder.ins().f64const(c)
    }

    /// a + b.
    fn add(&mut self, a: Value, b: Value) -> Value {
        self.builder.ins().fadd(a, b)
    }

    /// a · b.
    fn mul(&mut self, a: Value, b: Value) -> Value {
        self.builder.ins().fmul(a, b)
    }

    /// a / b.
    fn div(&mut self, a: Value, b: Value) -> Value {
        self.builder.ins().fdiv(a, b)
    }

    /// `convolution(a, b, k, from, to)` of the tape.
    fn convolution(&mut self, a: u32, b: u32, k: usize, from: usize, to: usize) -> Result<Value, JitError> {
        // reversed_dot over x = a[from..=to], y = b[k − to..=k − from]:
        // pairs (x_i, y_{n−1−i}) = (a_{from+i}, b_{k−from−i}).
        let n = to + 1 - from;
        let pair = |e: &mut Self, i: usize| -> Result<Value, JitError> {
            let (x, y) = (e.get(a, from + i)?, e.get(b, k - from - i)?);
            Ok(e.mul(x, y))
        };
        let whole = n / 4 * 4;
        let mut tail = self.constant(0.0);
        for i in whole..n {
            let p = pair(self, i)?;
            tail = self.add(tail, p);
        }
        let zero = self.constant(0.0);
        let mut partial = [zero; 4];
        for start in (0..whole).step_by(4) {
            for (lane, sum) in partial.iter_mut().enumerate() {
                let p = pair(self, start + lane)?;
                *sum = self.add(*sum, p);
            }
        }
        let left = self.add(partial[0], partial[1]);
        let right = self.add(partial[2], partial[3]);
        let lanes = self.add(left, right);
        Ok(self.add(tail, lanes))
    }

    /// `integrated(a, b, k)` of the tape: (1/k) Σ_{j=1}^{k} j a_j b_{k−j}.
    fn integrated(&mut self, a: u32, b: u32, k: usize) -> Result<Value, JitError> {
        let mut sum = self.constant(0.0);
        for j in 0..k {
            let (x, y) = (self.get(a, j + 1)?, self.get(b, k - 1 - j)?);
            let weight = self.constant((j + 1) as f64);
            let wx = self.mul(weight, x);
            let term = self.mul(wx, y);
            sum = self.add(sum, term);
        }
        let kk = self.constant(k as f64);
        Ok(self.div(sum, kk))
    }

    /// Coefficient `k` (≥ 1) of `op`, which writes `slot`.
    fn op(&mut self, op: &Op, k: usize, slot: u32, terms: &[(f64, u32)]) -> Result<Value, JitError> {
        Ok(match *op {
            Op::Sum { start, end, .. } => {
                let mut sum = self.constant(0.0);
                for &(w, j) in &terms[start as usize..end as usize] {
                    let (w, x) = (self.constant(w), self.get(j, k)?);
                    let term = self.mul(w, x);
                    sum = self.add(sum, term);
                }
                sum
            }
            Op::Scale(c, a) => {
                let (c, x) = (self.constant(c), self.get(a, k)?);
                self.mul(c, x)
            }
            Op::Product(a, b) => self.convolution(a, b, k, 0, k)?,
            Op::Square(a) => {
                let two = self.constant(2.0);
                if k % 2 == 1 {
                    let half = self.convolution(a, a, k, 0, (k - 1) / 2)?;
                    self.mul(two, half)
                } else {
                    let half = self.convolution(a, a, k, 0, k / 2 - 1)?;
                    let doubled = self.mul(two, half);
                    let middle = self.get(a, k / 2)?;
                    let square = self.mul(middle, middle);
                    self.add(doubled, square)
                }
            }
            Op::Reciprocal(a) => {
                let sum = self.convolution(a, slot, k, 1, k)?;
                let negated = self.builder.ins().fneg(sum);
                let a0 = self.get(a, 0)?;
                self.div(negated, a0)
            }
            Op::Sqrt(a) => {
                let cross = if k >= 2 { self.convolution(slot, slot, k, 1, k - 1)? } else { self.constant(0.0) };
                let ak = self.get(a, k)?;
                let difference = self.builder.ins().fsub(ak, cross);
                let (two, own0) = (self.constant(2.0), self.get(slot, 0)?);
                let denominator = self.mul(two, own0);
                self.div(difference, denominator)
            }
            Op::Power(a, alpha) => {
                let mut sum = self.constant(0.0);
                for j in 0..k {
                    let weight = self.constant(alpha * (k - j) as f64 - j as f64);
                    let (x, own) = (self.get(a, k - j)?, self.get(slot, j)?);
                    let wx = self.mul(weight, x);
                    let term = self.mul(wx, own);
                    sum = self.add(sum, term);
                }
                let (kk, a0) = (self.constant(k as f64), self.get(a, 0)?);
                let denominator = self.mul(kk, a0);
                self.div(sum, denominator)
            }
            Op::Exp(a) => self.integrated(a, slot, k)?,
            Op::Log(a) => {
                let mut sum = self.constant(0.0);
                for j in 1..k {
                    let weight = self.constant(j as f64);
                    let (own, x) = (self.get(slot, j)?, self.get(a, k - j)?);
                    let wo = self.mul(weight, own);
                    let term = self.mul(wo, x);
                    sum = self.add(sum, term);
                }
                let kk = self.constant(k as f64);
                let mean = self.div(sum, kk);
                let ak = self.get(a, k)?;
                let difference = self.builder.ins().fsub(ak, mean);
                let a0 = self.get(a, 0)?;
                self.div(difference, a0)
            }
            Op::Sin { arg, partner } | Op::Sinh { arg, partner } | Op::Cosh { arg, partner } => {
                self.integrated(arg, partner, k)?
            }
            Op::Cos { arg, partner } => {
                let value = self.integrated(arg, partner, k)?;
                self.builder.ins().fneg(value)
            }
            Op::Antiderivative { terms: pairs, count, .. } => {
                let mut sum = self.constant(0.0);
                for &(a, g) in &pairs[..count as usize] {
                    let term = self.integrated(a, g, k)?;
                    sum = self.add(sum, term);
                }
                sum
            }
            Op::Abs(a) => {
                let (a0, ak) = (self.get(a, 0)?, self.get(a, k)?);
                let zero = self.constant(0.0);
                let negative = self.builder.ins().fcmp(FloatCC::LessThan, a0, zero);
                let negated = self.builder.ins().fneg(ak);
                self.builder.ins().select(negative, negated, ak)
            }
            Op::Sign(_) => self.constant(0.0),
            Op::Select { a, b, smaller } => {
                let (a0, b0) = (self.get(a, 0)?, self.get(b, 0)?);
                let condition = if smaller { FloatCC::LessThanOrEqual } else { FloatCC::GreaterThanOrEqual };
                let take_a = self.builder.ins().fcmp(condition, a0, b0);
                let (ak, bk) = (self.get(a, k)?, self.get(b, k)?);
                self.builder.ins().select(take_a, ak, bk)
            }
        })
    }

    /// `SeriesTape::advance(k, rows)`.
    fn advance(&mut self, k: usize, rows: &[DerivativeRow]) -> Result<(), JitError> {
        let next = self.constant((k + 1) as f64);
        for row in rows {
            let mut sum = self.constant(0.0);
            for &(w, output) in &row.terms {
                let value = match output {
                    SeriesOutput::Constant(_) => self.constant(0.0),
                    SeriesOutput::Slot(slot) => self.get(slot as u32, k)?,
                };
                let w = self.constant(w);
                let term = self.mul(w, value);
                sum = self.add(sum, term);
            }
            let value = self.div(sum, next);
            self.set(row.var as u32, k + 1, value)?;
        }
        Ok(())
    }
}
