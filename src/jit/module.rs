//! The Cranelift module: target and flags, host symbols, and the one [`Jit`]
//! that defines kernels and finalizes them together.
//!
//! Every import a kernel can call is a row of [`func::FUNCTIONS`] (under the
//! symbol `mech_<name>`, e.g. `mech_sin`) or [`func::mech_pow`] (under
//! [`func::POW_SYMBOL`]), registered with its address. Nothing is looked up
//! with `dlsym`: before finalizing, every import is checked against the
//! registered names (an unknown import would panic inside
//! `finalize_definitions`), and each compiled function is checked for
//! library calls Cranelift might have inserted on its own.

use std::collections::HashSet;

use cranelift_codegen::ir::{AbiParam, ExternalName, Function, Opcode, Signature, types};
use cranelift_codegen::isa::OwnedTargetIsa;
use cranelift_codegen::settings::{self, Configurable};
use cranelift_codegen::{Context, FinalizedRelocTarget};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{FuncId, Linkage, Module, ModuleError, default_libcall_names};

use super::KernelSpec;
use super::abi::kernel_signature;
use super::emit::{KernelPlan, emit_kernel};
use super::error::JitError;
use crate::symbolic::arena::ExprArena;
use crate::symbolic::func::{self, FUNCTIONS, Func, Implementation};

/// Cranelift settings for every module, set in [`native_isa`] only.
///
/// - `opt_level = speed`: GVN, constant folding and the other mid-end
///   rewrites, all of which keep `f64` results bit-exact (no reassociation,
///   no fused multiply-add).
/// - `use_colocated_libcalls = false`, `is_pic = false`: what `cranelift-jit`
///   requires (it asserts `is_pic = false`).
/// - `enable_probestack` with the inline strategy: a kernel with thousands of
///   spilled values has a frame far larger than a page; inline probes touch
///   every page so a too-small thread stack faults on its guard page instead
///   of being jumped over, and need no `__cranelift_probestack` symbol.
///
/// The IR verifier ([`VERIFY`]) turns an emission bug into a
/// [`JitError::Codegen`] instead of wrong machine code, but costs about a
/// third of the compile time of a large kernel (the 20-link chain), so it
/// runs where emission bugs are hunted: debug builds and this crate's own
/// unit tests, whose random DAGs exercise every node kind.
const FLAGS: &[(&str, &str)] = &[
    ("opt_level", "speed"),
    ("use_colocated_libcalls", "false"),
    ("is_pic", "false"),
    ("enable_probestack", "true"),
    ("probestack_strategy", "inline"),
];

/// Whether Cranelift verifies the IR of every kernel (see [`FLAGS`]).
const VERIFY: bool = cfg!(any(test, debug_assertions));

/// A host function that generated code may call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum HostFunction {
    /// A row of [`func::FUNCTIONS`].
    Table(Func),
    /// [`func::mech_pow`], for exponents that are not expanded.
    Pow,
}

impl HostFunction {
    /// Number of host functions.
    pub(super) const COUNT: usize = FUNCTIONS.len() + 1;

    /// Every host function, in [`HostFunction::index`] order.
    pub(super) fn all() -> impl Iterator<Item = HostFunction> {
        FUNCTIONS.iter().map(|row| HostFunction::Table(row.func)).chain([HostFunction::Pow])
    }

    /// A dense index in `0..COUNT`.
    pub(super) fn index(self) -> usize {
        match self {
            HostFunction::Table(f) => f as usize,
            HostFunction::Pow => FUNCTIONS.len(),
        }
    }

    /// The symbol the module imports it under.
    pub(super) fn symbol_name(self) -> String {
        match self {
            HostFunction::Table(f) => format!("mech_{}", f.name()),
            HostFunction::Pow => func::POW_SYMBOL.to_string(),
        }
    }

    /// Number of `f64` arguments (it returns one `f64`).
    pub(super) fn arity(self) -> usize {
        match self {
            HostFunction::Table(f) => f.info().arity(),
            HostFunction::Pow => 2,
        }
    }

    /// The address of its `extern "C"` implementation.
    fn address(self) -> *const u8 {
        match self {
            HostFunction::Table(f) => match f.info().implementation {
                Implementation::Unary(f) => f as *const u8,
                Implementation::Binary(f) => f as *const u8,
            },
            HostFunction::Pow => func::mech_pow as *const u8,
        }
    }
}

/// Builds one module, defines kernels in it one at a time and finalizes them
/// together. The contexts are reused from kernel to kernel.
pub(super) struct Jit {
    /// The module every kernel is defined in, freed on drop unless
    /// [`Jit::finalize`] hands it on.
    code: CodeMemory,
    /// The function being compiled; cleared after each kernel.
    ctx: Context,
    /// The frontend's scratch state, reused across kernels.
    builder_ctx: FunctionBuilderContext,
    /// The declared import of each host function, by [`HostFunction::index`].
    imports: Vec<FuncId>,
    /// The symbol names registered with the `JITBuilder`.
    registered: HashSet<String>,
    /// The kernels defined so far, in definition order.
    defined: Vec<FuncId>,
    /// For each kernel defined so far, the calls left in it after
    /// Cranelift's optimizations (each shared call should appear once).
    call_sites: Vec<usize>,
}

impl Jit {
    /// Sets up the target, the flags, the symbol table and the imports.
    pub(super) fn new() -> Result<Jit, JitError> {
        let mut builder = JITBuilder::with_isa(native_isa()?, default_libcall_names());
        let mut registered = HashSet::new();
        for host in HostFunction::all() {
            let name = host.symbol_name();
            if !registered.insert(name.clone()) {
                return Err(JitError::Internal(format!("host symbol `{name}` registered twice")));
            }
            builder.symbol(name, host.address());
        }
        let mut module = JITModule::new(builder);
        let mut imports = Vec::with_capacity(HostFunction::COUNT);
        for host in HostFunction::all() {
            let signature = host_signature(&module, host.arity());
            let id = module.declare_function(&host.symbol_name(), Linkage::Import, &signature).map_err(module_error)?;
            imports.push(id);
        }
        let ctx = module.make_context();
        Ok(Jit {
            code: CodeMemory { module: Some(module) },
            ctx,
            builder_ctx: FunctionBuilderContext::new(),
            imports,
            registered,
            defined: Vec::new(),
            call_sites: Vec::new(),
        })
    }

    /// Compiles one kernel into the module (not yet callable: see
    /// [`Jit::finalize`]). After an error the `Jit` is only fit to be
    /// dropped.
    pub(super) fn define_kernel(
        &mut self,
        arena: &ExprArena,
        spec: &KernelSpec<'_>,
        plan: &KernelPlan,
    ) -> Result<(), JitError> {
        let codegen_error = |source| JitError::Codegen { kernel: spec.name.to_string(), source: Box::new(source) };
        let module = self.code.module_mut();
        let signature = kernel_signature(module);
        let id = module.declare_anonymous_function(&signature).map_err(codegen_error)?;
        self.ctx.func.signature = signature;
        let builder = FunctionBuilder::new(&mut self.ctx.func, &mut self.builder_ctx);
        let emitted = emit_kernel(builder, module, &self.imports, arena, spec.outputs, plan);
        let defined = emitted.and_then(|()| {
            module.define_function(id, &mut self.ctx).map_err(codegen_error)?;
            check_no_libcalls(&self.ctx, spec.name)
        });
        let call_sites = count_calls(&self.ctx.func);
        module.clear_context(&mut self.ctx);
        defined?;
        self.defined.push(id);
        self.call_sites.push(call_sites);
        Ok(())
    }

    /// For each kernel defined so far, the number of calls in its optimized
    /// IR.
    #[cfg(test)]
    pub(super) fn call_sites(&self) -> &[usize] {
        &self.call_sites
    }

    /// Resolves every import and makes the defined kernels executable.
    pub(super) fn finalize(mut self) -> Result<FinalizedCode, JitError> {
        let module = self.code.module_mut();
        for (_, declaration) in module.declarations().get_functions() {
            if declaration.linkage == Linkage::Import {
                let name = declaration.name.as_deref().unwrap_or("<anonymous>");
                if !self.registered.contains(name) {
                    return Err(JitError::Internal(format!("import `{name}` is not registered")));
                }
            }
        }
        module.finalize_definitions().map_err(module_error)?;
        let kernel_addresses = self.defined.iter().map(|&id| module.get_finalized_function(id)).collect();
        Ok(FinalizedCode { memory: self.code, kernel_addresses })
    }
}

/// The kernels of one finalized module.
///
/// Invariant: `kernel_addresses[i]` is the entry point, inside `memory`, of
/// the `i`-th kernel [`Jit::define_kernel`] compiled, a function with the
/// signature of [`super::abi::KernelFn`]. Only [`Jit::finalize`] builds it.
pub(super) struct FinalizedCode {
    memory: CodeMemory,
    kernel_addresses: Vec<*const u8>,
}

impl FinalizedCode {
    /// The code memory and the kernel entry points, in definition order.
    pub(super) fn into_parts(self) -> (CodeMemory, Vec<*const u8>) {
        (self.memory, self.kernel_addresses)
    }
}

/// Owns a `JITModule` and frees its code memory when dropped.
///
/// It offers no access to the module through `&self`, and after
/// finalization none at all: keeping it alive is its only job.
pub(super) struct CodeMemory {
    /// Always `Some` until dropped.
    module: Option<JITModule>,
}

impl CodeMemory {
    fn module_mut(&mut self) -> &mut JITModule {
        self.module.as_mut().expect("CodeMemory holds its module until dropped")
    }
}

impl Drop for CodeMemory {
    fn drop(&mut self) {
        if let Some(module) = self.module.take() {
            // SAFETY: function pointers into this module exist only inside
            // `Kernel`s, and each holds an `Arc` to this `CodeMemory`, so none
            // is left to be called or to be running once it is dropped.
            unsafe { module.free_memory() };
        }
    }
}

/// The host's ISA with [`FLAGS`]; the only place flags are set.
fn native_isa() -> Result<OwnedTargetIsa, JitError> {
    let mut flags = settings::builder();
    let verifier = ("enable_verifier", if VERIFY { "true" } else { "false" });
    for &(name, value) in FLAGS.iter().chain([&verifier]) {
        flags.set(name, value).map_err(|error| JitError::Internal(format!("flag {name}={value}: {error}")))?;
    }
    let isa_builder = cranelift_native::builder().map_err(|message| JitError::UnsupportedHost(message.to_string()))?;
    isa_builder.finish(settings::Flags::new(flags)).map_err(|error| JitError::UnsupportedHost(error.to_string()))
}

/// `fn(f64, …) -> f64` with `arity` arguments, in the C calling convention.
fn host_signature(module: &JITModule, arity: usize) -> Signature {
    let mut signature = module.make_signature();
    signature.params.extend((0..arity).map(|_| AbiParam::new(types::F64)));
    signature.returns.push(AbiParam::new(types::F64));
    signature
}

/// Fails if Cranelift lowered an instruction to a runtime library call (such
/// a call would be resolved by `dlsym` or panic at finalization).
fn check_no_libcalls(ctx: &Context, kernel: &str) -> Result<(), JitError> {
    let compiled =
        ctx.compiled_code().ok_or_else(|| JitError::Internal(format!("kernel `{kernel}` has no compiled code")))?;
    for reloc in compiled.buffer.relocs() {
        if let FinalizedRelocTarget::ExternalName(ExternalName::LibCall(libcall)) = &reloc.target {
            return Err(JitError::Internal(format!("kernel `{kernel}` needs the runtime library call {libcall:?}")));
        }
    }
    Ok(())
}

/// Number of `call` instructions in a function.
fn count_calls(function: &Function) -> usize {
    let layout = &function.layout;
    layout
        .blocks()
        .flat_map(|block| layout.block_insts(block))
        .filter(|&inst| function.dfg.insts[inst].opcode() == Opcode::Call)
        .count()
}

/// A module-wide Cranelift failure.
fn module_error(source: ModuleError) -> JitError {
    JitError::Codegen { kernel: "<module>".to_string(), source: Box::new(source) }
}
