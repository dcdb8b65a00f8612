//! The JIT stage: expression DAGs → native kernels, via Cranelift.
//!
//! A kernel is a list of output expressions over two flat `f64` buffers of
//! inputs, `vars` (state, time, …) and `params`; calling it writes every
//! output to a third buffer (layout in `abi`). [`compile`] builds several
//! kernels into one Cranelift module, finalized together, and returns them
//! as safe [`Kernel`] handles.
//!
//! Guarantees:
//! - each kernel computes exactly what `symbolic::eval::eval_many` computes
//!   for its outputs, bit for bit (NaN payloads aside), because both follow
//!   the rules of `symbolic::eval` and call the same functions of
//!   `symbolic::func`;
//! - each node reachable from a kernel's outputs is computed once per call,
//!   and a call allocates nothing;
//! - a symbol that is neither a variable nor a parameter of its kernel is a
//!   [`JitError::UnboundSymbol`], found before any code is generated;
//! - code generation walks the DAG with a loop, never recursively, so size
//!   is limited by memory and compile time only;
//! - a kernel's compile time grows in proportion to its size: a large
//!   kernel is split into parts compiled separately (on several threads),
//!   and the values it keeps in registers live a few operations at most.
//!
//! Layout: `tape` lowers one kernel's DAG to a flat list of scalar
//! operations (value-numbered, with the exact rewrites it documents),
//! `schedule` orders it, splits it into parts and decides where each value
//! lives, `emit` writes the Cranelift IR of each part, `module` sets
//! Cranelift up, compiles and owns the module, `abi` fixes the buffers and
//! the machine signatures, `kernel` wraps the finalized code, `error` says
//! what can fail.

mod abi;
mod emit;
mod error;
mod hash;
mod kernel;
mod module;
mod schedule;
mod series;
mod tape;
#[cfg(test)]
mod tests;

pub use error::JitError;
pub use hash::{FastHasher, FastMap};
pub use kernel::Kernel;
pub use series::{MAX_SERIES_WORK, compile_series, series_work};

use crate::symbolic::arena::ExprArena;
use crate::symbolic::node::ExprId;
use crate::symbolic::symbol::SymbolId;
use abi::InputLayout;
use module::Jit;
use schedule::{Schedule, Tuning};
use tape::Tape;

/// One kernel to compile: `out[i]` is the value of `outputs[i]`, with slot
/// `j` of `vars` holding the value of symbol `vars[j]` and slot `k` of
/// `params` the value of `params[k]`.
#[derive(Clone, Copy, Debug)]
pub struct KernelSpec<'a> {
    /// A name for messages and debugging (need not be unique).
    pub name: &'a str,
    /// The symbols read from the `vars` buffer, by slot.
    pub vars: &'a [SymbolId],
    /// The symbols read from the `params` buffer, by slot.
    pub params: &'a [SymbolId],
    /// The expressions written to `out`, by slot (may repeat, may be empty).
    pub outputs: &'a [ExprId],
}

/// Compiles `specs` into one module; kernel `i` of the result is `specs[i]`.
///
/// Every spec is checked before any code is generated, so an unbound or
/// repeated input symbol is reported without compiling anything.
///
/// # Errors
///
/// [`JitError::UnboundSymbol`] and [`JitError::DuplicateInput`] for a spec
/// whose inputs do not match its outputs, [`JitError::UnsupportedHost`] on a
/// machine Cranelift cannot target, and [`JitError::Codegen`] or
/// [`JitError::Internal`] for bugs in mech.
pub fn compile(arena: &ExprArena, specs: &[KernelSpec<'_>]) -> Result<Compiled, JitError> {
    compile_with(arena, specs, &CompileOptions::default())
}

/// How [`compile_with`] lays a kernel out. The default suits every kernel;
/// the results never depend on it (every layout computes the same bits).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CompileOptions {
    /// The most operations in one part: a kernel with more is split into
    /// parts compiled as separate functions (see [`Kernel::n_parts`]).
    pub max_part_ops: usize,
}

impl Default for CompileOptions {
    fn default() -> CompileOptions {
        CompileOptions { max_part_ops: Tuning::default().max_part_ops }
    }
}

/// [`compile`] with the given [`CompileOptions`].
///
/// # Errors
///
/// As for [`compile`].
pub fn compile_with(
    arena: &ExprArena,
    specs: &[KernelSpec<'_>],
    options: &CompileOptions,
) -> Result<Compiled, JitError> {
    let tuning = Tuning { max_part_ops: options.max_part_ops, ..Tuning::default() };
    compile_tuned(arena, specs, tuning)
}

/// [`compile`] with every knob of the schedule.
fn compile_tuned(arena: &ExprArena, specs: &[KernelSpec<'_>], tuning: Tuning) -> Result<Compiled, JitError> {
    let plans = specs.iter().map(|spec| KernelPlan::with_tuning(arena, spec, tuning)).collect::<Result<Vec<_>, _>>()?;
    let mut jit = Jit::new()?;
    for (spec, plan) in specs.iter().zip(&plans) {
        jit.define_kernel(spec, plan)?;
    }
    let code = jit.finalize()?;
    let parts: Vec<usize> = plans.iter().map(|plan| plan.schedule.parts.len().max(1)).collect();
    Ok(Compiled { kernels: kernel::kernels_of(code, specs, &parts) })
}

/// Everything about one kernel that is decided before code is generated:
/// its inputs checked, its tape and the tape's schedule.
struct KernelPlan {
    /// The kernel's arithmetic.
    tape: Tape,
    /// Its order, parts and scratch.
    schedule: Schedule,
}

impl KernelPlan {
    /// Checks the kernel's inputs and plans it with the default [`Tuning`].
    #[cfg(test)]
    fn new(arena: &ExprArena, spec: &KernelSpec<'_>) -> Result<KernelPlan, JitError> {
        KernelPlan::with_tuning(arena, spec, Tuning::default())
    }

    /// Checks the kernel's inputs and plans it with the given [`Tuning`].
    fn with_tuning(arena: &ExprArena, spec: &KernelSpec<'_>, tuning: Tuning) -> Result<KernelPlan, JitError> {
        let order = arena.topological_order(spec.outputs);
        let layout = InputLayout::new(arena, spec, &order)?;
        let tape = Tape::new(arena, &layout, &order, spec.outputs)?;
        let schedule = Schedule::new(&tape, tuning);
        Ok(KernelPlan { tape, schedule })
    }
}

/// The kernels of one [`compile`] call. They share one block of machine
/// code, freed when the `Compiled` and every [`Kernel`] cloned from it are
/// dropped.
#[derive(Clone, Debug)]
pub struct Compiled {
    kernels: Vec<Kernel>,
}

impl Compiled {
    /// The kernel compiled from `specs[i]`.
    ///
    /// # Panics
    ///
    /// If `i` is not less than [`Compiled::len`].
    pub fn kernel(&self, i: usize) -> &Kernel {
        &self.kernels[i]
    }

    /// All kernels, in the order of the specs.
    pub fn kernels(&self) -> &[Kernel] {
        &self.kernels
    }

    /// Number of kernels.
    pub fn len(&self) -> usize {
        self.kernels.len()
    }

    /// True when compiled from no specs.
    pub fn is_empty(&self) -> bool {
        self.kernels.is_empty()
    }
}
