//! Safe handles to compiled kernels; the crate's only `unsafe` transmute.

use std::fmt;
use std::sync::{Arc, Mutex};

use super::KernelSpec;
use super::abi::KernelFn;
use super::module::{CodeMemory, FinalizedCode};

/// One compiled kernel: `out[i] = outputs[i](vars, params)`.
///
/// Cloning is cheap and shares the machine code, which stays valid as long
/// as any clone (or the [`super::Compiled`] it came from) is alive.
///
/// `Kernel` is `Send` and `Sync`: the generated code keeps no state, reads
/// only `vars` and `params`, writes only `out` (exclusively borrowed for the
/// call), and calls only the pure functions of `symbolic::func`, so any
/// number of threads may call one kernel at once.
#[derive(Clone)]
pub struct Kernel {
    name: Arc<str>,
    function: KernelFn,
    n_vars: usize,
    n_params: usize,
    n_outputs: usize,
    /// Number of functions the kernel's work is split into.
    n_parts: usize,
    /// Keeps `function` alive. The `Mutex` is never locked: it only makes
    /// the owner `Sync` (a `Mutex<T>` is `Sync` for any `T: Send`) without
    /// an `unsafe impl`.
    _code: Arc<Mutex<CodeMemory>>,
}

impl Kernel {
    /// Computes every output: `out[i]` is the value of the kernel's output
    /// `i` with `vars[j]` the value of its `j`-th variable and `params[k]` of
    /// its `k`-th parameter. Allocates nothing.
    ///
    /// # Panics
    ///
    /// If a slice's length differs from [`Kernel::n_vars`],
    /// [`Kernel::n_params`] or [`Kernel::n_outputs`].
    pub fn call(&self, vars: &[f64], params: &[f64], out: &mut [f64]) {
        assert_eq!(vars.len(), self.n_vars, "kernel `{}`: wrong number of vars", self.name);
        assert_eq!(params.len(), self.n_params, "kernel `{}`: wrong number of params", self.name);
        assert_eq!(out.len(), self.n_outputs, "kernel `{}`: wrong number of outputs", self.name);
        // SAFETY: `function` was compiled with the signature of `KernelFn`
        // and is alive (`_code`). It reads slots `0..n_vars` of `vars` and
        // `0..n_params` of `params` and writes slots `0..n_outputs` of `out`
        // (`abi` module docs), all in bounds by the asserts above; `out` is
        // borrowed exclusively, so it aliases neither input.
        unsafe { (self.function)(vars.as_ptr(), params.as_ptr(), out.as_mut_ptr()) }
    }

    /// The name given in the [`KernelSpec`].
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of variables (`vars.len()` of [`Kernel::call`]).
    pub fn n_vars(&self) -> usize {
        self.n_vars
    }

    /// Number of parameters (`params.len()` of [`Kernel::call`]).
    pub fn n_params(&self) -> usize {
        self.n_params
    }

    /// Number of outputs (`out.len()` of [`Kernel::call`]).
    pub fn n_outputs(&self) -> usize {
        self.n_outputs
    }

    /// Number of parts the kernel was split into, each compiled as a
    /// function of its own (1 for a kernel that was not split; see
    /// [`super::CompileOptions`]).
    pub fn n_parts(&self) -> usize {
        self.n_parts
    }
}

impl fmt::Debug for Kernel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Kernel")
            .field("name", &self.name)
            .field("n_vars", &self.n_vars)
            .field("n_params", &self.n_params)
            .field("n_outputs", &self.n_outputs)
            .field("n_parts", &self.n_parts)
            .finish_non_exhaustive()
    }
}

/// The one kernel of `code`, named `name`, reading `n_vars` vars and
/// `n_params` parameters and writing `n_outputs` outputs.
pub(super) fn kernel_of(code: FinalizedCode, name: &str, n_vars: usize, n_params: usize, n_outputs: usize) -> Kernel {
    let (memory, addresses) = code.into_parts();
    assert_eq!(addresses.len(), 1, "one finalized kernel");
    assert!(!addresses[0].is_null(), "kernel `{name}` has no address");
    // SAFETY: as in `kernels_of`: the entry of a finalized function with
    // `KernelFn`'s signature inside `memory`, which the `Kernel` keeps alive.
    let function = unsafe { std::mem::transmute::<*const u8, KernelFn>(addresses[0]) };
    Kernel {
        name: Arc::from(name),
        function,
        n_vars,
        n_params,
        n_outputs,
        n_parts: 1,
        _code: Arc::new(Mutex::new(memory)),
    }
}

/// Wraps the kernels of a finalized module, `specs[i]` describing the `i`-th
/// kernel defined in it and `parts[i]` its number of parts.
pub(super) fn kernels_of(code: FinalizedCode, specs: &[KernelSpec<'_>], parts: &[usize]) -> Vec<Kernel> {
    let (memory, addresses) = code.into_parts();
    assert_eq!(addresses.len(), specs.len(), "one finalized kernel per spec");
    let memory = Arc::new(Mutex::new(memory));
    specs
        .iter()
        .zip(addresses)
        .zip(parts)
        .map(|((spec, address), &n_parts)| {
            assert!(!address.is_null(), "kernel `{}` has no address", spec.name);
            // SAFETY: by the invariant of `FinalizedCode`, `address` is the
            // entry of a finalized function with `KernelFn`'s signature (three
            // pointers in, nothing out, the C calling convention) inside
            // `memory`, which the returned `Kernel` keeps alive.
            let function = unsafe { std::mem::transmute::<*const u8, KernelFn>(address) };
            Kernel {
                name: Arc::from(spec.name),
                function,
                n_vars: spec.vars.len(),
                n_params: spec.params.len(),
                n_outputs: spec.outputs.len(),
                n_parts,
                _code: Arc::clone(&memory),
            }
        })
        .collect()
}
