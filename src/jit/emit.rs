//! Expression DAG → Cranelift IR, one kernel per function.
//!
//! The nodes reachable from the outputs are visited once, in the arena's
//! topological order (children first), in a loop: no recursion, so a kernel
//! of 10⁵ nodes is as safe as one of ten. Each node's result is kept in an
//! `ExprId → Value` map and used directly by its parents; there are no
//! Cranelift `Variable`s and the whole kernel is one basic block. A node
//! shared by several parents or outputs is computed once, calls included
//! (Cranelift's GVN merges duplicate arithmetic, but not calls).
//!
//! The arithmetic is exactly that of `symbolic::eval` (see its module docs),
//! so that the evaluator is an oracle bit for bit: `Add`/`Mul` fold left in
//! operand order, numeric exponents follow [`pow_plan`], and calls go to the
//! same `extern "C"` functions. `abs` is the `fabs` instruction and square
//! roots the `sqrt` instruction, both exact like their Rust counterparts.

use cranelift_codegen::ir::{FuncRef, InstBuilder, MemFlagsData, Value, types};
use cranelift_frontend::FunctionBuilder;
use cranelift_jit::JITModule;
use cranelift_module::{FuncId, Module};

use super::KernelSpec;
use super::abi::{InputBuffer, InputLayout, OUT_ARG, PARAMS_ARG, VARS_ARG, slot_offset};
use super::error::JitError;
use super::module::HostFunction;
use crate::symbolic::arena::ExprArena;
use crate::symbolic::eval::{PowPlan, pow_plan};
use crate::symbolic::func::Func;
use crate::symbolic::node::{ExprId, Node};

/// What [`emit_kernel`] needs to know about one kernel beyond its outputs,
/// computed (and checked) before any code is generated.
pub(super) struct KernelPlan {
    /// Every node reachable from the outputs, children first.
    order: Vec<ExprId>,
    /// Where each symbol is read from.
    layout: InputLayout,
}

impl KernelPlan {
    /// Orders the kernel's nodes and checks its inputs.
    pub(super) fn new(arena: &ExprArena, spec: &KernelSpec<'_>) -> Result<KernelPlan, JitError> {
        let order = arena.topological_order(spec.outputs);
        let layout = InputLayout::new(arena, spec, &order)?;
        Ok(KernelPlan { order, layout })
    }
}

/// Emits the body of one kernel into `builder`'s function (whose signature
/// is already [`super::abi::kernel_signature`]) and finalizes it.
/// `imports` holds the module's import of each host function, by
/// [`HostFunction::index`].
pub(super) fn emit_kernel(
    mut builder: FunctionBuilder<'_>,
    module: &mut JITModule,
    imports: &[FuncId],
    arena: &ExprArena,
    outputs: &[ExprId],
    plan: &KernelPlan,
) -> Result<(), JitError> {
    let block = builder.create_block();
    builder.append_block_params_for_function_params(block);
    builder.switch_to_block(block);
    builder.seal_block(block);
    let params = builder.block_params(block);
    let buffers = [params[VARS_ARG], params[PARAMS_ARG], params[OUT_ARG]];
    let mut emitter = Emitter {
        builder,
        module,
        imports,
        func_refs: [None; HostFunction::COUNT],
        values: vec![None; plan.order.last().map_or(0, |id| id.index() + 1)],
        vars: buffers[0],
        params: buffers[1],
    };
    // Each output is stored as soon as its node is computed rather than all
    // at the end: a value then stays live only while later nodes use it,
    // which spares spills around calls (every `f64` register is
    // caller-saved) and work for the register allocator.
    let mut stores: Vec<(ExprId, usize)> = outputs.iter().enumerate().map(|(index, &id)| (id, index)).collect();
    stores.sort_unstable();
    let mut next_store = 0;
    for &id in &plan.order {
        let value = emitter.node(arena, &plan.layout, id)?;
        emitter.values[id.index()] = Some(value);
        while let Some(&(output, index)) = stores.get(next_store)
            && output == id
        {
            emitter.builder.ins().store(OUTPUT_FLAGS, value, buffers[2], slot_offset(index)?);
            next_store += 1;
        }
    }
    if next_store != stores.len() {
        return Err(JitError::Internal("an output was not among the kernel's nodes".to_string()));
    }
    emitter.builder.ins().return_(&[]);
    let config = emitter.module.target_config();
    emitter.builder.finalize(config);
    Ok(())
}

/// Loads from `vars` and `params`: aligned, in bounds (the safe wrapper
/// checks the lengths) and not written while the kernel runs (`out` is a
/// distinct, exclusively borrowed buffer).
const INPUT_FLAGS: MemFlagsData = MemFlagsData::trusted().with_readonly();

/// Stores to `out`: aligned and in bounds.
const OUTPUT_FLAGS: MemFlagsData = MemFlagsData::trusted();

/// The operation an `Add` or `Mul` node folds with.
#[derive(Clone, Copy)]
enum Fold {
    Add,
    Mul,
}

/// The state of one kernel's emission.
struct Emitter<'a, 'f> {
    builder: FunctionBuilder<'f>,
    module: &'a mut JITModule,
    /// The module's imports, by [`HostFunction::index`].
    imports: &'a [FuncId],
    /// Each host function's reference inside this function, once used.
    func_refs: [Option<FuncRef>; HostFunction::COUNT],
    /// The value of each node emitted so far, by [`ExprId::index`].
    values: Vec<Option<Value>>,
    /// The `vars` pointer.
    vars: Value,
    /// The `params` pointer.
    params: Value,
}

impl Emitter<'_, '_> {
    /// Emits one node whose children are already emitted.
    fn node(&mut self, arena: &ExprArena, layout: &InputLayout, id: ExprId) -> Result<Value, JitError> {
        match arena.node(id) {
            Node::Num(number) => Ok(self.builder.ins().f64const(number.to_f64())),
            Node::Sym(symbol) => {
                let slot = layout.slot(*symbol)?;
                let base = match slot.buffer {
                    InputBuffer::Vars => self.vars,
                    InputBuffer::Params => self.params,
                };
                Ok(self.builder.ins().load(types::F64, INPUT_FLAGS, base, slot.offset))
            }
            Node::Add(terms) => self.fold(id, terms, Fold::Add),
            Node::Mul(factors) => self.fold(id, factors, Fold::Mul),
            Node::Pow([base, exponent]) => {
                let plan = match arena.node(*exponent) {
                    Node::Num(number) => pow_plan(*number),
                    _ => PowPlan::General,
                };
                let base = self.value(*base)?;
                match plan {
                    PowPlan::Integer(k) => Ok(self.power_chain(base, k)),
                    PowPlan::HalfInteger(k) => {
                        let root = self.builder.ins().sqrt(base);
                        Ok(self.power_chain(root, k))
                    }
                    PowPlan::General => {
                        let exponent = self.value(*exponent)?;
                        Ok(self.call(HostFunction::Pow, &[base, exponent]))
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
                let args = args.iter().map(|&arg| self.value(arg)).collect::<Result<Vec<_>, _>>()?;
                match function {
                    Func::Abs => Ok(self.builder.ins().fabs(args[0])),
                    _ => Ok(self.call(host, &args)),
                }
            }
        }
    }

    /// The value of an emitted node.
    fn value(&self, id: ExprId) -> Result<Value, JitError> {
        self.values
            .get(id.index())
            .copied()
            .flatten()
            .ok_or_else(|| JitError::Internal(format!("node {id:?} used before it was emitted")))
    }

    /// `((x₀ ∘ x₁) ∘ x₂) ∘ …`, left to right in operand order.
    fn fold(&mut self, id: ExprId, operands: &[ExprId], fold: Fold) -> Result<Value, JitError> {
        let (first, rest) =
            operands.split_first().ok_or_else(|| JitError::Internal(format!("node {id:?} has no operands")))?;
        let mut acc = self.value(*first)?;
        for &operand in rest {
            let operand = self.value(operand)?;
            acc = match fold {
                Fold::Add => self.builder.ins().fadd(acc, operand),
                Fold::Mul => self.builder.ins().fmul(acc, operand),
            };
        }
        Ok(acc)
    }

    /// `x^k` as `eval::powi_chain` computes it: `|k| − 1` multiplications,
    /// then a reciprocal when `k < 0`.
    fn power_chain(&mut self, x: Value, k: i64) -> Value {
        let mut result = x;
        for _ in 1..k.unsigned_abs() {
            result = self.builder.ins().fmul(result, x);
        }
        if k < 0 {
            let one = self.builder.ins().f64const(1.0);
            result = self.builder.ins().fdiv(one, result);
        }
        result
    }

    /// Calls a host function, importing it into this function on first use.
    fn call(&mut self, host: HostFunction, args: &[Value]) -> Value {
        let func_ref = *self.func_refs[host.index()]
            .get_or_insert_with(|| self.module.declare_func_in_func(self.imports[host.index()], self.builder.func));
        let call = self.builder.ins().call(func_ref, args);
        self.builder.inst_results(call)[0]
    }
}
