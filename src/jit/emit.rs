//! Tape → Cranelift IR: the functions of one kernel.
//!
//! A kernel whose [`Schedule`] has one part is one function with the
//! kernel's signature, its scratch buffer a slot of its own stack frame. A
//! kernel of several parts is one function per part (with the extra
//! `scratch` argument) and an entry function that owns the scratch slot and
//! calls the parts in order. Either way each function is a single basic
//! block, emitted in the schedule's order, and each operation of the tape
//! is one instruction (a `+` of a variable is an `fadd` with a load that
//! x86 folds into it), so the arithmetic is exactly the tape's, and through
//! it `symbolic::eval`'s.
//!
//! The functions are meant for `opt_level = none`: the tape is already
//! value-numbered, and the schedule's placement of loads and spills would be
//! undone by Cranelift's own value numbering and scheduling.

use cranelift_codegen::ir::condcodes::FloatCC;
use cranelift_codegen::ir::{
    AbiParam, ExtFuncData, ExternalName, FuncRef, Function, InstBuilder, MemFlagsData, Signature, StackSlotData,
    StackSlotKind, UserExternalName, Value, types,
};
use cranelift_codegen::isa::TargetIsa;
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_module::FuncId;

use super::FastMap;
use super::abi::{InputBuffer, OUT_ARG, PARAMS_ARG, SCRATCH_ARG, VARS_ARG, slot_offset};
use super::error::JitError;
use super::module::HostFunction;
use super::schedule::{Home, Schedule};
use super::tape::{Op, Tape, Val};

/// Loads from `vars` and `params`: aligned, in bounds (the safe wrapper
/// checks the lengths) and not written while the kernel runs (`out` is a
/// distinct, exclusively borrowed buffer).
const INPUT_FLAGS: MemFlagsData = MemFlagsData::trusted().with_readonly();

/// Stores to `out`, and loads and stores of scratch: aligned and in bounds.
const BUFFER_FLAGS: MemFlagsData = MemFlagsData::trusted();

/// Which function of a kernel to emit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Piece {
    /// The whole kernel as one function (a schedule of at most one part).
    Whole,
    /// Part `k` of a split kernel.
    Part(usize),
}

/// The host functions a kernel may call: their declarations in the
/// module, by [`HostFunction::index`].
pub(super) struct Imports<'a> {
    /// The module's `FuncId` of each host function.
    pub(super) ids: &'a [FuncId],
}

/// Emits one piece of a kernel into `func`, whose signature must be
/// [`super::abi::kernel_signature`] for [`Piece::Whole`] and
/// [`super::abi::part_signature`] for a part. Returns the number of host
/// calls emitted.
pub(super) fn emit_piece(
    func: &mut Function,
    builder_ctx: &mut FunctionBuilderContext,
    isa: &dyn TargetIsa,
    imports: &Imports<'_>,
    tape: &Tape,
    schedule: &Schedule,
    piece: Piece,
) -> Result<usize, JitError> {
    let mut builder = FunctionBuilder::new(func, builder_ctx);
    let block = builder.create_block();
    builder.append_block_params_for_function_params(block);
    builder.switch_to_block(block);
    builder.seal_block(block);
    let args = builder.block_params(block).to_vec();
    let pointer = isa.pointer_type();
    let (range, scratch, last) = match piece {
        Piece::Whole => {
            let range = schedule.parts.first().cloned().unwrap_or(0..0);
            let scratch = if schedule.scratch_slots > 0 {
                let slot = builder.create_sized_stack_slot(StackSlotData::new(
                    StackSlotKind::ExplicitSlot,
                    scratch_bytes(schedule.scratch_slots)?,
                    3,
                ));
                Some(builder.ins().stack_addr(pointer, slot, 0))
            } else {
                None
            };
            (range, scratch, true)
        }
        Piece::Part(k) => {
            let range = schedule.parts.get(k).cloned().ok_or_else(|| JitError::Internal(format!("no part {k}")))?;
            (range, Some(args[SCRATCH_ARG]), k + 1 == schedule.parts.len())
        }
    };
    let mut emitter = Emitter {
        builder,
        isa,
        imports,
        tape,
        schedule,
        func_refs: [None; HostFunction::COUNT],
        registers: FastMap::default(),
        vars: args[VARS_ARG],
        params: args[PARAMS_ARG],
        out: args[OUT_ARG],
        scratch,
        calls: 0,
    };
    let mut stores: Vec<(Val, usize)> = tape.outputs.iter().enumerate().map(|(slot, &v)| (v, slot)).collect();
    stores.sort_unstable();
    let outputs_of = |v: Val| {
        let start = stores.partition_point(|&(w, _)| w < v);
        stores[start..].iter().take_while(move |&&(w, _)| w == v).map(|&(_, slot)| slot)
    };
    for p in range {
        let v = schedule.order[p];
        if let Some(value) = emitter.operation(v, p)? {
            if let Home::Scratch(slot) = schedule.home(v) {
                let scratch = emitter.scratch()?;
                emitter.builder.ins().store(BUFFER_FLAGS, value, scratch, slot_offset(slot)?);
            }
            emitter.registers.insert(v, value);
            for slot in outputs_of(v) {
                emitter.builder.ins().store(BUFFER_FLAGS, value, emitter.out, slot_offset(slot)?);
            }
        }
    }
    if last {
        // Outputs that are inputs, constants or halves of a pair.
        for &(v, slot) in &stores {
            if schedule.home(v) == Home::Remat {
                let value = emitter.operand(v, usize::MAX)?;
                emitter.builder.ins().store(BUFFER_FLAGS, value, emitter.out, slot_offset(slot)?);
            }
        }
    }
    emitter.builder.ins().return_(&[]);
    let calls = emitter.calls;
    emitter.builder.finalize(isa.frontend_config());
    Ok(calls)
}

/// Emits the entry function of a split kernel into `func` (whose signature
/// must be [`super::abi::kernel_signature`]): it reserves the scratch
/// buffer and calls `parts` in order.
pub(super) fn emit_entry(
    func: &mut Function,
    builder_ctx: &mut FunctionBuilderContext,
    isa: &dyn TargetIsa,
    parts: &[FuncId],
    part_signature: &Signature,
    scratch_slots: usize,
) -> Result<(), JitError> {
    let mut builder = FunctionBuilder::new(func, builder_ctx);
    let block = builder.create_block();
    builder.append_block_params_for_function_params(block);
    builder.switch_to_block(block);
    builder.seal_block(block);
    let mut args = builder.block_params(block).to_vec();
    let slot = builder.create_sized_stack_slot(StackSlotData::new(
        StackSlotKind::ExplicitSlot,
        scratch_bytes(scratch_slots.max(1))?,
        3,
    ));
    args.push(builder.ins().stack_addr(isa.pointer_type(), slot, 0));
    for &part in parts {
        let func_ref = import(&mut builder, part, part_signature.clone());
        builder.ins().call(func_ref, &args);
    }
    builder.ins().return_(&[]);
    builder.finalize(isa.frontend_config());
    Ok(())
}

/// The size in bytes of `slots` scratch slots.
fn scratch_bytes(slots: usize) -> Result<u32, JitError> {
    u32::try_from(slots * size_of::<f64>())
        .map_err(|_| JitError::Internal(format!("a scratch buffer of {slots} slots is beyond 4 GiB")))
}

/// A reference to module function `id` from the function being built,
/// called through its absolute address (the JIT places functions anywhere
/// in memory, so no relative call is assumed to reach).
fn import(builder: &mut FunctionBuilder<'_>, id: FuncId, signature: Signature) -> FuncRef {
    let signature = builder.import_signature(signature);
    let name = builder.func.declare_imported_user_function(UserExternalName { namespace: 0, index: id.as_u32() });
    builder.import_function(ExtFuncData {
        name: ExternalName::user(name),
        signature,
        colocated: false,
        patchable: false,
    })
}

/// The signature of a host function in the C calling convention.
pub(super) fn host_signature(isa: &dyn TargetIsa, host: HostFunction) -> Signature {
    let mut signature = Signature::new(isa.default_call_conv());
    match host {
        HostFunction::SinCos => {
            signature.params.push(AbiParam::new(types::F64));
            signature.params.push(AbiParam::new(isa.pointer_type()));
            signature.params.push(AbiParam::new(isa.pointer_type()));
        }
        _ => {
            signature.params.extend((0..host.arity()).map(|_| AbiParam::new(types::F64)));
            signature.returns.push(AbiParam::new(types::F64));
        }
    }
    signature
}

/// The state of one function's emission.
struct Emitter<'a, 'f> {
    builder: FunctionBuilder<'f>,
    isa: &'a dyn TargetIsa,
    imports: &'a Imports<'a>,
    tape: &'a Tape,
    schedule: &'a Schedule,
    /// Each host function's reference inside this function, once used.
    func_refs: [Option<FuncRef>; HostFunction::COUNT],
    /// The register value of each operation computed in this function.
    registers: FastMap<Val, Value>,
    vars: Value,
    params: Value,
    out: Value,
    /// The scratch buffer, when the kernel has one.
    scratch: Option<Value>,
    /// Host calls emitted so far.
    calls: usize,
}

impl Emitter<'_, '_> {
    /// Emits operation `v` at position `p` of the order; its value, unless
    /// it is a sine–cosine pair (which lives in scratch).
    fn operation(&mut self, v: Val, p: usize) -> Result<Option<Value>, JitError> {
        let op = self.tape.op(v);
        let value = match op {
            Op::Add(a, b) => {
                let (x, y) = self.commutative(a, b, p)?;
                self.builder.ins().fadd(x, y)
            }
            Op::Mul(a, b) => {
                let (x, y) = self.commutative(a, b, p)?;
                self.builder.ins().fmul(x, y)
            }
            Op::Sub(a, b) => {
                let (x, y) = (self.operand(a, p)?, self.operand(b, p)?);
                self.builder.ins().fsub(x, y)
            }
            Op::Div(a, b) => {
                let (x, y) = (self.operand(a, p)?, self.operand(b, p)?);
                self.builder.ins().fdiv(x, y)
            }
            Op::Neg(a) => {
                let x = self.operand(a, p)?;
                self.builder.ins().fneg(x)
            }
            Op::Sqrt(a) => {
                let x = self.operand(a, p)?;
                self.builder.ins().sqrt(x)
            }
            Op::Abs(a) => {
                let x = self.operand(a, p)?;
                self.builder.ins().fabs(x)
            }
            Op::Sign(a) => {
                // `symbolic::func::sign`: 1 above zero, −1 below, else x − x
                // (+0 for either zero, NaN for NaN).
                let x = self.operand(a, p)?;
                let zero = self.builder.ins().f64const(0.0);
                let one = self.builder.ins().f64const(1.0);
                let minus_one = self.builder.ins().f64const(-1.0);
                let rest = self.builder.ins().fsub(x, x);
                let below = self.builder.ins().fcmp(FloatCC::LessThan, x, zero);
                let not_above = self.builder.ins().select(below, minus_one, rest);
                let above = self.builder.ins().fcmp(FloatCC::GreaterThan, x, zero);
                self.builder.ins().select(above, one, not_above)
            }
            Op::Min(a, b) => {
                let (x, y) = (self.operand(a, p)?, self.operand(b, p)?);
                self.builder.ins().fmin(x, y)
            }
            Op::Max(a, b) => {
                let (x, y) = (self.operand(a, p)?, self.operand(b, p)?);
                self.builder.ins().fmax(x, y)
            }
            Op::Call1(host, a) => {
                let x = self.operand(a, p)?;
                self.call_for_result(host, &[x])?
            }
            Op::Call2(host, a, b) => {
                let (x, y) = (self.operand(a, p)?, self.operand(b, p)?);
                self.call_for_result(host, &[x, y])?
            }
            Op::SinCos(a) => {
                let Home::Pair(slot) = self.schedule.home(v) else {
                    return Err(JitError::Internal(format!("sine–cosine pair {v:?} has no scratch slots")));
                };
                let x = self.operand(a, p)?;
                let scratch = self.scratch()?;
                let sin = self.builder.ins().iadd_imm_s(scratch, i64::from(slot_offset(slot)?));
                let cos = self.builder.ins().iadd_imm_s(scratch, i64::from(slot_offset(slot + 1)?));
                self.call(HostFunction::SinCos, &[x, sin, cos])?;
                return Ok(None);
            }
            Op::Input(_) | Op::Const(_) | Op::Sin(_) | Op::Cos(_) => {
                return Err(JitError::Internal(format!("{v:?} is recomputed at its uses, not scheduled")));
            }
        };
        Ok(Some(value))
    }

    /// The operands of a commutative operation, in the order x86 likes: a
    /// value already in a register first, then one loaded from a buffer,
    /// and a constant last (x86 takes the second operand from memory, and a
    /// constant there is an operand in the constant pool, where first it
    /// would have to be built in a register).
    fn commutative(&mut self, a: Val, b: Val, p: usize) -> Result<(Value, Value), JitError> {
        let rank = |v: Val| match self.tape.op(v) {
            Op::Const(_) => 2,
            _ if self.schedule.home(v) == Home::Remat || !self.registers.contains_key(&v) => 1,
            _ => 0,
        };
        let (a, b) = if rank(a) > rank(b) { (b, a) } else { (a, b) };
        Ok((self.operand(a, p)?, self.operand(b, p)?))
    }

    /// The value of operand `v` for the operation at position `p`.
    fn operand(&mut self, v: Val, p: usize) -> Result<Value, JitError> {
        match self.schedule.home(v) {
            Home::Remat => match self.tape.op(v) {
                Op::Input(slot) => {
                    let base = match slot.buffer {
                        InputBuffer::Vars => self.vars,
                        InputBuffer::Params => self.params,
                    };
                    Ok(self.builder.ins().load(types::F64, INPUT_FLAGS, base, slot.offset))
                }
                Op::Const(bits) => Ok(self.builder.ins().f64const(f64::from_bits(bits))),
                Op::Sin(pair) | Op::Cos(pair) => {
                    let Home::Pair(slot) = self.schedule.home(pair) else {
                        return Err(JitError::Internal(format!("{v:?} is not half of a pair")));
                    };
                    let half = if matches!(self.tape.op(v), Op::Sin(_)) { slot } else { slot + 1 };
                    let scratch = self.scratch()?;
                    Ok(self.builder.ins().load(types::F64, BUFFER_FLAGS, scratch, slot_offset(half)?))
                }
                op => Err(JitError::Internal(format!("{op:?} is not recomputed at its uses"))),
            },
            Home::Register => self
                .registers
                .get(&v)
                .copied()
                .ok_or_else(|| JitError::Internal(format!("{v:?} used outside its window"))),
            Home::Scratch(slot) => {
                let near = p
                    .checked_sub(self.schedule.position[v.index()])
                    .is_some_and(|d| d <= self.schedule.register_window);
                match self.registers.get(&v) {
                    Some(&value) if near => Ok(value),
                    _ => {
                        let scratch = self.scratch()?;
                        Ok(self.builder.ins().load(types::F64, BUFFER_FLAGS, scratch, slot_offset(slot)?))
                    }
                }
            }
            Home::Pair(_) => Err(JitError::Internal(format!("the pair {v:?} used as a number"))),
        }
    }

    /// The scratch buffer's address.
    fn scratch(&self) -> Result<Value, JitError> {
        self.scratch.ok_or_else(|| JitError::Internal("the kernel has no scratch buffer".to_string()))
    }

    /// Calls a host function that returns a number.
    fn call_for_result(&mut self, host: HostFunction, args: &[Value]) -> Result<Value, JitError> {
        self.call(host, args)?.ok_or_else(|| JitError::Internal(format!("host function {host:?} returns nothing")))
    }

    /// Calls a host function, importing it into this function on first use;
    /// its result, if it returns one.
    fn call(&mut self, host: HostFunction, args: &[Value]) -> Result<Option<Value>, JitError> {
        let func_ref = match self.func_refs[host.index()] {
            Some(func_ref) => func_ref,
            None => {
                let id = *self
                    .imports
                    .ids
                    .get(host.index())
                    .ok_or_else(|| JitError::Internal(format!("host function {host:?} is not imported")))?;
                let func_ref = import(&mut self.builder, id, host_signature(self.isa, host));
                self.func_refs[host.index()] = Some(func_ref);
                func_ref
            }
        };
        let call = self.builder.ins().call(func_ref, args);
        self.calls += 1;
        Ok(self.builder.inst_results(call).first().copied())
    }
}
