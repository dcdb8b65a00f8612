//! The calling convention of generated kernels: three flat `f64` buffers.
//!
//! A kernel is `unsafe extern "C" fn(vars, params, out)`: slot `j` of `vars`
//! holds the value of `KernelSpec::vars[j]`, slot `k` of `params` the value of
//! `KernelSpec::params[k]`, and the kernel writes output `i` to slot `i` of
//! `out`. Slots are consecutive `f64`s, so slot `i` sits at byte offset
//! `8 * i`. The kernel reads `vars` and `params`, writes `out`, keeps no state
//! between calls and allocates nothing.
//!
//! Inside, a kernel may be split into parts (see `schedule`): each part is a
//! function `fn(vars, params, out, scratch)` that the kernel calls in turn,
//! with `scratch` pointing into the kernel's own stack frame, where values
//! pass from one part to the next.

use std::collections::hash_map::Entry;

use cranelift_codegen::ir::{AbiParam, Signature};
use cranelift_codegen::isa::TargetIsa;

use super::FastMap;
use super::JitError;
use super::KernelSpec;
use crate::symbolic::arena::ExprArena;
use crate::symbolic::node::{ExprId, Node};
use crate::symbolic::symbol::SymbolId;

/// The machine type of a compiled kernel (see the module docs for the
/// meaning of the three buffers).
pub(super) type KernelFn = unsafe extern "C" fn(vars: *const f64, params: *const f64, out: *mut f64);

/// Position of the `vars` pointer among the kernel's arguments.
pub(super) const VARS_ARG: usize = 0;
/// Position of the `params` pointer among the kernel's arguments.
pub(super) const PARAMS_ARG: usize = 1;
/// Position of the `out` pointer among the kernel's arguments.
pub(super) const OUT_ARG: usize = 2;
/// Position of the `scratch` pointer among a part's arguments.
pub(super) const SCRATCH_ARG: usize = 3;

/// Byte offset of slot `index` in a buffer of `f64`s.
pub(super) fn slot_offset(index: usize) -> Result<i32, JitError> {
    index
        .checked_mul(size_of::<f64>())
        .and_then(|bytes| i32::try_from(bytes).ok())
        .ok_or_else(|| JitError::Internal(format!("buffer slot {index} is beyond a 2 GiB offset")))
}

/// The Cranelift signature of [`KernelFn`] on the target: three pointers
/// in, nothing out, the platform's C calling convention.
pub(super) fn kernel_signature(isa: &dyn TargetIsa) -> Signature {
    pointer_signature(isa, 3)
}

/// The signature of one part of a split kernel: [`kernel_signature`] plus
/// the `scratch` pointer.
pub(super) fn part_signature(isa: &dyn TargetIsa) -> Signature {
    pointer_signature(isa, 4)
}

/// `n` pointers in, nothing out.
fn pointer_signature(isa: &dyn TargetIsa, n: usize) -> Signature {
    let mut signature = Signature::new(isa.default_call_conv());
    signature.params.extend((0..n).map(|_| AbiParam::new(isa.pointer_type())));
    signature
}

/// Which buffer a symbol is read from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) enum InputBuffer {
    /// The `vars` buffer.
    Vars,
    /// The `params` buffer.
    Params,
}

/// Where one symbol's value is read from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) struct InputSlot {
    /// The buffer.
    pub(super) buffer: InputBuffer,
    /// Byte offset inside that buffer.
    pub(super) offset: i32,
}

/// The input slots of one kernel, checked against the symbols its outputs
/// use: every such symbol has exactly one slot.
pub(super) struct InputLayout {
    slots: FastMap<SymbolId, InputSlot>,
}

impl InputLayout {
    /// Assigns slots to `spec.vars` and `spec.params` and checks that every
    /// symbol node in `order` (the nodes reachable from the outputs) has one.
    pub(super) fn new(arena: &ExprArena, spec: &KernelSpec<'_>, order: &[ExprId]) -> Result<InputLayout, JitError> {
        let mut slots = FastMap::default();
        slots.reserve(spec.vars.len() + spec.params.len());
        let inputs = (spec.vars.iter().enumerate().map(|(j, &s)| (InputBuffer::Vars, j, s)))
            .chain(spec.params.iter().enumerate().map(|(k, &s)| (InputBuffer::Params, k, s)));
        for (buffer, index, symbol) in inputs {
            match slots.entry(symbol) {
                Entry::Occupied(_) => {
                    return Err(JitError::DuplicateInput {
                        kernel: spec.name.to_string(),
                        name: arena.symbol_name(symbol).to_string(),
                    });
                }
                Entry::Vacant(slot) => {
                    slot.insert(InputSlot { buffer, offset: slot_offset(index)? });
                }
            }
        }
        for &id in order {
            if let Node::Sym(symbol) = arena.node(id)
                && !slots.contains_key(symbol)
            {
                return Err(JitError::UnboundSymbol {
                    kernel: spec.name.to_string(),
                    name: arena.symbol_name(*symbol).to_string(),
                });
            }
        }
        Ok(InputLayout { slots })
    }

    /// The slot of a symbol that [`InputLayout::new`] checked.
    pub(super) fn slot(&self, symbol: SymbolId) -> Result<InputSlot, JitError> {
        self.slots
            .get(&symbol)
            .copied()
            .ok_or_else(|| JitError::Internal(format!("symbol {symbol:?} has no input slot")))
    }
}
