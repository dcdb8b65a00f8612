//! The Cranelift module: target and flags, host symbols, and the one [`Jit`]
//! that compiles kernels and finalizes them together.
//!
//! Every import a kernel can call is a row of [`func::FUNCTIONS`] (under the
//! symbol `mech_<name>`, e.g. `mech_tan`), [`func::mech_pow`] (under
//! [`func::POW_SYMBOL`]) or [`func::SINCOS`] (under
//! [`func::SINCOS_SYMBOL`]), registered with its address. Nothing is looked
//! up with `dlsym`: before finalizing, every import is checked against the
//! registered names (an unknown import would panic inside
//! `finalize_definitions`), and each compiled function is checked for
//! library calls Cranelift might have inserted on its own.
//!
//! The functions of a kernel (see `emit`) are compiled by [`Jit`] itself
//! and handed to the module as finished code, so that each can be compiled
//! with the settings that suit its size, and the parts of a large kernel on
//! several threads at once.

use std::collections::HashSet;

use cranelift_codegen::control::ControlPlane;
use cranelift_codegen::ir::{ExternalName, Function};
use cranelift_codegen::isa::{OwnedTargetIsa, TargetIsa};
use cranelift_codegen::settings::{self, Configurable};
use cranelift_codegen::{Context, FinalizedRelocTarget};
use cranelift_frontend::FunctionBuilderContext;
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{FuncId, Linkage, Module, ModuleError, ModuleReloc, default_libcall_names};

use super::KernelPlan;
use super::KernelSpec;
use super::abi::{kernel_signature, part_signature};
use super::emit::{Imports, Piece, emit_entry, emit_piece, host_signature};
use super::error::JitError;
use crate::symbolic::func::{self, FUNCTIONS, Func, Implementation};

/// Cranelift settings for every function, set in [`native_isa`] only.
///
/// - `opt_level = none`: the tape is value-numbered and scheduled already
///   (`tape`, `schedule`); Cranelift's mid-end would only merge the loads
///   the schedule places at each use back into long-lived registers, and
///   cost a third of the compile time.
/// - `use_colocated_libcalls = false`, `is_pic = false`: what `cranelift-jit`
///   requires (it asserts `is_pic = false`).
/// - `enable_probestack` with the inline strategy: a kernel with a large
///   scratch buffer has a frame larger than a page; inline probes touch
///   every page so a too-small thread stack faults on its guard page instead
///   of being jumped over, and need no `__cranelift_probestack` symbol.
///
/// The register allocator is chosen per function ([`Regalloc`]).
///
/// The IR verifier ([`VERIFY`]) turns an emission bug into a
/// [`JitError::Codegen`] instead of wrong machine code, but costs a good
/// share of the compile time of a large kernel, so it runs where emission
/// bugs are hunted: debug builds and this crate's own unit tests, whose
/// random DAGs exercise every node kind.
const FLAGS: &[(&str, &str)] = &[
    ("opt_level", "none"),
    ("use_colocated_libcalls", "false"),
    ("is_pic", "false"),
    ("enable_probestack", "true"),
    ("probestack_strategy", "inline"),
];

/// Whether Cranelift verifies the IR of every kernel (see [`FLAGS`]).
const VERIFY: bool = cfg!(any(test, debug_assertions));

/// Cranelift's register allocators (the `regalloc_algorithm` setting).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Regalloc {
    /// `backtracking`: the better code, in time that grows faster than the
    /// function.
    Backtracking,
    /// `single_pass`: linear time, more moves and spills.
    SinglePass,
}

impl Regalloc {
    /// The setting's value.
    fn name(self) -> &'static str {
        match self {
            Regalloc::Backtracking => "backtracking",
            Regalloc::SinglePass => "single_pass",
        }
    }

    /// The allocator for a function of `ops` tape operations: the
    /// backtracking one while it is cheap, the single-pass one beyond.
    fn for_size(ops: usize) -> Regalloc {
        if ops <= BACKTRACKING_OPS { Regalloc::Backtracking } else { Regalloc::SinglePass }
    }
}

/// The largest function (in tape operations) compiled with the
/// backtracking register allocator.
const BACKTRACKING_OPS: usize = 1000;

/// A host function that generated code may call.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) enum HostFunction {
    /// A row of [`func::FUNCTIONS`].
    Table(Func),
    /// [`func::mech_pow`], for exponents that are not expanded.
    Pow,
    /// [`func::SINCOS`]: `fn(x, *mut sin, *mut cos)`, for every `sin` and
    /// `cos`.
    SinCos,
}

impl HostFunction {
    /// Number of host functions.
    pub(super) const COUNT: usize = FUNCTIONS.len() + 2;

    /// Every host function, in [`HostFunction::index`] order.
    pub(super) fn all() -> impl Iterator<Item = HostFunction> {
        FUNCTIONS.iter().map(|row| HostFunction::Table(row.func)).chain([HostFunction::Pow, HostFunction::SinCos])
    }

    /// A dense index in `0..COUNT`.
    pub(super) fn index(self) -> usize {
        match self {
            HostFunction::Table(f) => f as usize,
            HostFunction::Pow => FUNCTIONS.len(),
            HostFunction::SinCos => FUNCTIONS.len() + 1,
        }
    }

    /// The symbol the module imports it under.
    pub(super) fn symbol_name(self) -> String {
        match self {
            HostFunction::Table(f) => format!("mech_{}", f.name()),
            HostFunction::Pow => func::POW_SYMBOL.to_string(),
            HostFunction::SinCos => func::SINCOS_SYMBOL.to_string(),
        }
    }

    /// Number of `f64` arguments (all but [`HostFunction::SinCos`] return
    /// one `f64`; it takes the addresses of the sine and the cosine as
    /// well).
    pub(super) fn arity(self) -> usize {
        match self {
            HostFunction::Table(f) => f.info().arity(),
            HostFunction::Pow => 2,
            HostFunction::SinCos => 1,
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
            HostFunction::SinCos => func::SINCOS as *const u8,
        }
    }
}

/// One function compiled to machine code, not yet in the module.
struct Compiled {
    /// The module's id of the function.
    id: FuncId,
    /// The machine code.
    bytes: Vec<u8>,
    /// The code's alignment.
    alignment: u64,
    /// Where the code refers to other functions.
    relocs: Vec<ModuleReloc>,
    /// Number of host calls in it.
    host_calls: usize,
}

/// What compiling one function needs besides its own data; shared by the
/// threads that compile the parts of a kernel.
struct Target<'a> {
    /// The target for functions of each [`Regalloc`].
    isas: &'a [OwnedTargetIsa; 2],
    /// The module's id of each host function, by [`HostFunction::index`].
    imports: &'a [FuncId],
}

impl Target<'_> {
    /// The target for a function of `ops` tape operations.
    fn isa(&self, ops: usize) -> &dyn TargetIsa {
        match Regalloc::for_size(ops) {
            Regalloc::Backtracking => &*self.isas[0],
            Regalloc::SinglePass => &*self.isas[1],
        }
    }

    /// Compiles piece `piece` of `plan`'s kernel as function `id`.
    fn compile_piece(
        &self,
        ctx: &mut Context,
        builder_ctx: &mut FunctionBuilderContext,
        plan: &KernelPlan,
        piece: Piece,
        id: FuncId,
        name: &str,
    ) -> Result<Compiled, JitError> {
        let ops = match piece {
            Piece::Whole => plan.schedule.order.len(),
            Piece::Part(k) => plan.schedule.parts.get(k).map_or(0, |range| range.len()),
        };
        let isa = self.isa(ops);
        ctx.clear();
        ctx.func.signature = match piece {
            Piece::Whole => kernel_signature(isa),
            Piece::Part(_) => part_signature(isa),
        };
        let imports = Imports { ids: self.imports };
        let host_calls = emit_piece(&mut ctx.func, builder_ctx, isa, &imports, &plan.tape, &plan.schedule, piece)?;
        let mut compiled = compile_function(ctx, isa, id, name)?;
        compiled.host_calls = host_calls;
        Ok(compiled)
    }
}

/// Compiles the function in `ctx` for `isa` as module function `id`.
fn compile_function(ctx: &mut Context, isa: &dyn TargetIsa, id: FuncId, name: &str) -> Result<Compiled, JitError> {
    let codegen_error = |error: ModuleError| JitError::Codegen { kernel: name.to_string(), source: Box::new(error) };
    ctx.compile(isa, &mut ControlPlane::default())
        .map_err(|error| codegen_error(ModuleError::Compilation(error.inner)))?;
    let code =
        ctx.compiled_code().ok_or_else(|| JitError::Internal(format!("kernel `{name}` has no compiled code")))?;
    for reloc in code.buffer.relocs() {
        if let FinalizedRelocTarget::ExternalName(ExternalName::LibCall(libcall)) = &reloc.target {
            return Err(JitError::Internal(format!("kernel `{name}` needs the runtime library call {libcall:?}")));
        }
    }
    let relocs = code.buffer.relocs().iter().map(|reloc| ModuleReloc::from_mach_reloc(reloc, &ctx.func, id)).collect();
    Ok(Compiled {
        id,
        bytes: code.code_buffer().to_vec(),
        alignment: u64::from(code.buffer.alignment),
        relocs,
        host_calls: 0,
    })
}

/// Builds one module, defines kernels in it one at a time and finalizes them
/// together. The contexts are reused from kernel to kernel.
pub(super) struct Jit {
    /// The module every kernel is defined in, freed on drop unless
    /// [`Jit::finalize`] hands it on.
    code: CodeMemory,
    /// The targets, by [`Regalloc`] (backtracking, single pass).
    isas: [OwnedTargetIsa; 2],
    /// The function being compiled; cleared before each function.
    ctx: Context,
    /// The frontend's scratch state, reused across functions.
    builder_ctx: FunctionBuilderContext,
    /// The declared import of each host function, by [`HostFunction::index`].
    imports: Vec<FuncId>,
    /// The symbol names registered with the `JITBuilder`.
    registered: HashSet<String>,
    /// The kernels defined so far, in definition order (their entry
    /// functions).
    defined: Vec<FuncId>,
    /// For each kernel defined so far, the host calls in its code (each
    /// shared call should appear once).
    call_sites: Vec<usize>,
}

impl Jit {
    /// Sets up the target, the flags, the symbol table and the imports.
    pub(super) fn new() -> Result<Jit, JitError> {
        let isas = [native_isa(Regalloc::Backtracking)?, native_isa(Regalloc::SinglePass)?];
        let mut builder = JITBuilder::with_isa(isas[0].clone(), default_libcall_names());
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
            let signature = host_signature(&*isas[0], host);
            let id = module.declare_function(&host.symbol_name(), Linkage::Import, &signature).map_err(module_error)?;
            imports.push(id);
        }
        Ok(Jit {
            code: CodeMemory { module: Some(module) },
            isas,
            ctx: Context::new(),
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
    pub(super) fn define_kernel(&mut self, spec: &KernelSpec<'_>, plan: &KernelPlan) -> Result<(), JitError> {
        let codegen_error = |source| JitError::Codegen { kernel: spec.name.to_string(), source: Box::new(source) };
        let module = self.code.module_mut();
        let entry_signature = kernel_signature(module.isa());
        let entry = module.declare_anonymous_function(&entry_signature).map_err(codegen_error)?;
        let target = Target { isas: &self.isas, imports: &self.imports };
        let n_parts = plan.schedule.parts.len();
        let mut functions = Vec::with_capacity(n_parts + 1);
        if n_parts <= 1 {
            functions.push(target.compile_piece(
                &mut self.ctx,
                &mut self.builder_ctx,
                plan,
                Piece::Whole,
                entry,
                spec.name,
            )?);
        } else {
            let signature = part_signature(module.isa());
            let parts = (0..n_parts)
                .map(|_| module.declare_anonymous_function(&signature).map_err(codegen_error))
                .collect::<Result<Vec<_>, _>>()?;
            functions.extend(compile_parts(&target, plan, &parts, spec.name)?);
            self.ctx.clear();
            self.ctx.func.signature = entry_signature;
            let isa = target.isa(0);
            emit_entry(
                &mut self.ctx.func,
                &mut self.builder_ctx,
                isa,
                &parts,
                &signature,
                plan.schedule.scratch_slots,
            )?;
            functions.push(compile_function(&mut self.ctx, isa, entry, spec.name)?);
        }
        let mut host_calls = 0;
        for function in functions {
            module
                .define_function_bytes(function.id, function.alignment, &function.bytes, &function.relocs)
                .map_err(codegen_error)?;
            host_calls += function.host_calls;
        }
        self.defined.push(entry);
        self.call_sites.push(host_calls);
        Ok(())
    }

    /// Compiles one function with the kernel signature
    /// ([`super::abi::kernel_signature`]), its body emitted by `emit`, into
    /// the module as the next kernel; `ops` sizes it for the choice of
    /// register allocator. It may call no host function.
    pub(super) fn define_function(
        &mut self,
        name: &str,
        ops: usize,
        emit: impl FnOnce(&mut Function, &mut FunctionBuilderContext, &dyn TargetIsa) -> Result<(), JitError>,
    ) -> Result<(), JitError> {
        let codegen_error = |source| JitError::Codegen { kernel: name.to_string(), source: Box::new(source) };
        let module = self.code.module_mut();
        let id = module.declare_anonymous_function(&kernel_signature(module.isa())).map_err(codegen_error)?;
        let isa: &dyn TargetIsa = match Regalloc::for_size(ops) {
            Regalloc::Backtracking => &*self.isas[0],
            Regalloc::SinglePass => &*self.isas[1],
        };
        self.ctx.clear();
        self.ctx.func.signature = kernel_signature(isa);
        emit(&mut self.ctx.func, &mut self.builder_ctx, isa)?;
        let function = compile_function(&mut self.ctx, isa, id, name)?;
        self.code
            .module_mut()
            .define_function_bytes(function.id, function.alignment, &function.bytes, &function.relocs)
            .map_err(codegen_error)?;
        self.defined.push(id);
        self.call_sites.push(0);
        Ok(())
    }

    /// For each kernel defined so far, the number of host calls in its code.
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

/// Compiles the parts of a split kernel, on as many threads as there are
/// cores (at most one per part), each with contexts of its own.
fn compile_parts(
    target: &Target<'_>,
    plan: &KernelPlan,
    ids: &[FuncId],
    name: &str,
) -> Result<Vec<Compiled>, JitError> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = cores.min(ids.len()).max(1);
    let work = |first: usize| -> Result<Vec<Compiled>, JitError> {
        let (mut ctx, mut builder_ctx) = (Context::new(), FunctionBuilderContext::new());
        (first..ids.len())
            .step_by(threads)
            .map(|k| target.compile_piece(&mut ctx, &mut builder_ctx, plan, Piece::Part(k), ids[k], name))
            .collect()
    };
    let mut compiled: Vec<Compiled> = if threads == 1 {
        work(0)?
    } else {
        let results = std::thread::scope(|scope| {
            let workers: Vec<_> = (1..threads).map(|first| scope.spawn(move || work(first))).collect();
            let mut results = vec![work(0)];
            results.extend(workers.into_iter().map(|worker| {
                worker.join().unwrap_or_else(|_| Err(JitError::Internal("a compile thread panicked".to_string())))
            }));
            results
        });
        let mut all = Vec::with_capacity(ids.len());
        for result in results {
            all.extend(result?);
        }
        all
    };
    compiled.sort_unstable_by_key(|function| function.id);
    Ok(compiled)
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

/// The host's ISA with [`FLAGS`] and the given register allocator; the
/// only place flags are set.
fn native_isa(regalloc: Regalloc) -> Result<OwnedTargetIsa, JitError> {
    let mut flags = settings::builder();
    let verifier = ("enable_verifier", if VERIFY { "true" } else { "false" });
    let allocator = ("regalloc_algorithm", regalloc.name());
    for &(name, value) in FLAGS.iter().chain([&verifier, &allocator]) {
        flags.set(name, value).map_err(|error| JitError::Internal(format!("flag {name}={value}: {error}")))?;
    }
    let isa_builder = cranelift_native::builder().map_err(|message| JitError::UnsupportedHost(message.to_string()))?;
    isa_builder.finish(settings::Flags::new(flags)).map_err(|error| JitError::UnsupportedHost(error.to_string()))
}

/// A module-wide Cranelift failure.
fn module_error(source: ModuleError) -> JitError {
    JitError::Codegen { kernel: "<module>".to_string(), source: Box::new(source) }
}
